"""Checks of the places a command will write to, made before it does any work.

Every command that writes files (``sim``, ``experiments run/extract/analyze/compare/search``, ``preflight``)
calls one of these on its ``--out`` first, so that an output that is a file, read-only, or under ``/proc`` is one
line naming the option and the path, instead of a traceback after the work (or a half-made campaign folder).

Writability is probed, not guessed from permission bits (which root ignores and which do not show read-only or
virtual file systems): the missing folders are created, a probe file is written and removed, and every folder
the probe created is removed again, so a failed check leaves nothing behind and a passed one changes nothing.
"""
from __future__ import annotations

import os
import tempfile
from pathlib import Path
from typing import List, Union

PathLike = Union[str, os.PathLike]


class OutputPathError(ValueError):
    """An output path that cannot be written; the message names the option and the path."""


def _existing_ancestor(path: Path) -> Path:
    ancestor = path
    while not os.path.lexists(ancestor):
        if ancestor.parent == ancestor:
            break
        ancestor = ancestor.parent
    return ancestor


def _probe(folder: Path, option: str, shown: PathLike) -> None:
    ancestor = _existing_ancestor(folder)
    if not ancestor.is_dir():
        raise OutputPathError("%s %s: %s is a file, not a folder" % (option, shown, ancestor))
    missing: List[Path] = []
    part = folder
    while part != ancestor:
        missing.append(part)
        part = part.parent
    created: List[Path] = []
    try:
        for path in reversed(missing):
            os.mkdir(path)
            created.append(path)
        handle, name = tempfile.mkstemp(prefix=".uav4pe-write-probe-", dir=folder)
        os.close(handle)
        os.unlink(name)
    except OSError as exc:
        raise OutputPathError("%s %s: cannot write there (%s)" % (option, shown, exc.strerror or exc)) from None
    finally:
        for path in reversed(created):
            try:
                os.rmdir(path)
            except OSError:
                pass


def check_output_folder(path: PathLike, option: str = "--out") -> Path:
    """``path`` is, or can be made, a folder this process can write files in."""
    folder = Path(path)
    if os.path.lexists(folder) and not folder.is_dir():
        raise OutputPathError("%s %s: is a file, expected a folder" % (option, path))
    _probe(folder, option, path)
    return folder


def check_output_file(path: PathLike, option: str = "--out", allow_folder: bool = False) -> Path:
    """``path`` can be written as a file (its folder made if needed); with ``allow_folder`` an existing folder is
    accepted too (the command then writes a file of its own name inside it)."""
    target = Path(path)
    if target.is_dir():
        if not allow_folder:
            raise OutputPathError("%s %s: is a folder, expected a file name" % (option, path))
        _probe(target, option, path)
        return target
    if os.path.lexists(target) and not target.is_file():
        raise OutputPathError("%s %s: exists and is not a regular file" % (option, path))
    _probe(target.parent if str(target.parent) else Path("."), option, path)
    return target
