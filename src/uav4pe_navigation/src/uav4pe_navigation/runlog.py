"""Run files written atomically: the event log (JSON Lines, one event object per line) and JSON records.

A file is first written to a temporary file in the same folder and then renamed over the final name, so a
reader never sees half a file and a failed run leaves nothing behind.
"""
from __future__ import annotations

import json
import math
import os
import pathlib
import tempfile
from typing import Any, Dict, Iterable, List, Union

PathLike = Union[str, os.PathLike]


def _clean(value: Any) -> Any:
    """JSON cannot hold NaN or infinities: write them as null."""
    if isinstance(value, float) and not math.isfinite(value):
        return None
    if isinstance(value, dict):
        return {k: _clean(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_clean(v) for v in value]
    return value


def write_text_atomic(path: PathLike, text: str) -> pathlib.Path:
    path = pathlib.Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix="." + path.name + ".", suffix=".tmp", dir=str(path.parent))
    try:
        with os.fdopen(fd, "w", encoding="utf-8") as handle:
            handle.write(text)
        os.chmod(tmp, 0o666 & ~_umask())  # mkstemp creates 0600; give the file the usual permissions
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise
    return path


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def write_json_atomic(path: PathLike, record: Dict[str, Any]) -> pathlib.Path:
    """One key per line, each value compact (lists stay on their line)."""
    clean = _clean(record)
    body = ",\n".join(" %s: %s" % (json.dumps(key), json.dumps(value, allow_nan=False, separators=(", ", ": ")))
                      for key, value in clean.items())
    return write_text_atomic(path, "{\n" + body + "\n}\n")


def write_jsonl_atomic(path: PathLike, events: Iterable[Dict[str, Any]]) -> pathlib.Path:
    return write_text_atomic(path, "".join(json.dumps(_clean(e), allow_nan=False, separators=(",", ":")) + "\n"
                                           for e in events))


def read_jsonl(path: PathLike) -> List[Dict[str, Any]]:
    with open(path, encoding="utf-8") as handle:
        return [json.loads(line) for line in handle if line.strip()]


class EventLog:
    """Collects a run's events in memory (cheap in the hot loop); :meth:`write` saves them atomically."""

    def __init__(self):
        self.events: List[Dict[str, Any]] = []

    def __call__(self, event: Dict[str, Any]) -> None:
        self.events.append(event)

    def add(self, t: float, event: str, **fields) -> None:
        record = {"t": round(t, 3), "event": event}
        record.update(fields)
        self.events.append(record)

    def write(self, path: PathLike) -> pathlib.Path:
        return write_jsonl_atomic(path, self.events)
