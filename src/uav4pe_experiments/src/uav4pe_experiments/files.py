"""Atomic file output: write to a temporary file in the target folder, then rename over the target.

A reader (or a resumed campaign) sees either the old file or the complete new one, never a truncated one; on any
error, Ctrl-C included, the temporary file is removed and the target is left as it was.
"""
from __future__ import annotations

import contextlib
import os
import tempfile
from pathlib import Path
from typing import IO, Iterator, Union


@contextlib.contextmanager
def atomic_output(path: Union[str, os.PathLike], binary: bool = False, suffix: str = '') -> Iterator[IO]:
    """``with atomic_output(path) as out: out.write(...)``; the file appears under ``path`` only on success.

    ``suffix`` ends the temporary name (some writers, e.g. matplotlib, choose the format from it).
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    handle, temp_name = tempfile.mkstemp(prefix='.' + path.name + '.', suffix=suffix, dir=path.parent)
    try:
        with os.fdopen(handle, 'wb' if binary else 'w', **({} if binary else {'encoding': 'utf-8',
                                                                               'newline': ''})) as out:
            yield out
            out.flush()
            os.fsync(out.fileno())
        os.replace(temp_name, path)
    except BaseException:
        if os.path.exists(temp_name):
            os.unlink(temp_name)
        raise


def write_text(path: Union[str, os.PathLike], text: str) -> Path:
    with atomic_output(path) as out:
        out.write(text)
    return Path(path)


def write_bytes(path: Union[str, os.PathLike], data: bytes) -> Path:
    with atomic_output(path, binary=True) as out:
        out.write(data)
    return Path(path)


def save_png(figure, path: Union[str, os.PathLike], dpi: int) -> Path:
    """Save a matplotlib figure as PNG at ``path`` atomically, then close it (on error too); returns the path."""
    import matplotlib.pyplot as plt
    path = Path(path)
    try:
        with atomic_output(path, binary=True, suffix='.png') as out:
            figure.savefig(out, format='png', dpi=dpi, bbox_inches='tight')
    finally:
        plt.close(figure)
    return path
