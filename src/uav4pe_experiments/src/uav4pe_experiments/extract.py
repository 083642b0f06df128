"""Build the paper's results CSV (Table 3 columns) from navigation logs or from our own run records.

Two sources:

* ``--legacy``: the original 2022 navigation logs (a ``.tar.gz`` of the original ``data/`` tree, or that tree
  unpacked). Each log is parsed with the rules of the original ``process_experiments.py`` (see
  ``parse_navigation_log``), so the rows reproduce the stored CSVs, including the original's blind spots (lines
  glued together by two threads writing one file are missed, exactly as the original missed them; they are
  reported as warnings naming the file and line).
* our data folders written by ``uav4pe-experiments run``: every run's JSON result file already carries the
  columns, so the CSV is a projection of those records.

The CSV is TAB-separated with a header line, like the original.
"""
from __future__ import annotations

import dataclasses
import json
import re
import tarfile
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable, Dict, Iterable, Iterator, List, Optional, Sequence, Tuple, Union

from uav4pe_experiments.errors import InputError
from uav4pe_experiments.files import atomic_output

CSV_COLUMNS: Tuple[str, ...] = (
    'type', 'conf', 'expFolder', 'map', 'expNumber', 'targetFound', 'exploredArea', 'takeoffsCount',
    'actionsTotal', 'actionsCount', 'actionSequence')

# Columns our own campaigns add after the Table 3 columns (the 2022 CSVs do not have them): the run length, the
# harness, the navigation settings, whether vision found the target, the map file, and the metrics the 2022 logs
# cannot give (flight time, emergency landings, unsafe events). Empty where not known.
EXTRA_COLUMNS: Tuple[str, ...] = (
    'maxRunTime', 'mode', 'navigation', 'vision', 'mapFile', 'flightTime', 'emergencyLandings', 'unsafeEvents')

# Order of the POMDP actions; the index is the action code used in actionSequence.
ACTION_PREFIXES: Tuple[str, ...] = ('Stay', 'Hover', 'Explore', 'Inspect', 'Land')
EXPERIMENT_TYPES: Tuple[str, ...] = ('simulation', 'emulation', 'real')

_SIM_LOG_NAME = re.compile(r'^(?P<map>.+)_logRun_N(?P<k>\d+)_\.txt$')
# Strings that start a line in a well-formed log; found in the middle of a line they mean two writers collided.
_MERGE_MARKERS: Tuple[str, ...] = ('received: ', 'Take-off complete!', 'Explored: ', 'Exploration Completed.')


class ExtractError(InputError):
    """Bad input for extraction; the message names the file (and line) at fault."""


@dataclass
class RunRecord:
    """One row of the results CSV."""

    type: str
    conf: str
    expFolder: str
    map: str
    expNumber: int
    targetFound: int
    exploredArea: Union[int, float]
    takeoffsCount: int
    actionsTotal: int
    actionsCount: List[int]
    actionSequence: List[Optional[int]]
    extra: Dict[str, object] = field(default_factory=dict, compare=False)  # EXTRA_COLUMNS values, when known

    def to_row(self) -> List[str]:
        """The CSV cells, formatted as the original wrote them (Python ``str`` of each value)."""
        return [str(getattr(self, name)) for name in CSV_COLUMNS]

    def extra_cells(self, columns: Sequence[str]) -> List[str]:
        return ['' if self.extra.get(name) is None else str(self.extra[name]) for name in columns]


@dataclass
class LogSummary:
    """What the original post-processing takes from one navigation log."""

    target_found: int
    explored_area: Union[int, float]
    takeoffs: int
    action_sequence: List[Optional[int]]
    merged_lines: List[int] = field(default_factory=list)  # 1-based numbers of lines with glued messages

    @property
    def actions_count(self) -> List[int]:
        return [sum(1 for a in self.action_sequence if a == code) for code in range(len(ACTION_PREFIXES))]


def decode_action(token: str) -> Optional[int]:
    """Action index of a ``received:`` command word by prefix, as the original did; None if unknown."""
    for code, prefix in enumerate(ACTION_PREFIXES):
        if token.startswith(prefix):
            return code
    return None


_MERGED = re.compile(r'[^\n](?=' + '|'.join(re.escape(m) for m in _MERGE_MARKERS) + ')')


def parse_navigation_log(text: str, source: str = '<log>') -> LogSummary:
    """Apply the original line rules to one log's text (original-framework.md 6.5).

    Running values n, takeoffs, explored and found; the file is read up to the first ``Exploration Completed.``
    that follows a 100 % ``Explored:`` line. Lines with two messages glued together are listed in
    ``merged_lines`` (up to the stop) but otherwise treated exactly as the original treated them: only the
    message at the start of a line counts.
    """
    sequence: List[Optional[int]] = []
    takeoffs = 0
    explored: Union[int, float] = 0
    found = 0
    lines = text.split('\n')
    stop = len(lines)
    for number, line in enumerate(lines):
        first = line[:1]
        if first == 'X':  # map print (the most frequent line)
            if 'T' in line:
                found = 0
        elif first == 'r':
            if line.startswith('received: '):
                tokens = line.split()
                sequence.append(decode_action(tokens[1]) if len(tokens) > 1 else None)
        elif first == 'R':
            if line.startswith('Reached cell'):
                found = 1
        elif first == 'E':
            if line.startswith('Explored: '):
                tokens = line.split()
                try:
                    explored = float(tokens[1])
                except (IndexError, ValueError):
                    raise ExtractError(f'{source}:{number + 1}: malformed "Explored:" line (merged lines?): '
                                       f'{line[:80]!r}')
            elif line.startswith('Exploration Completed.') and explored == 100:
                stop = number
                break
        elif first == 'T':
            if line.startswith('Take-off complete!'):
                takeoffs += 1
    end = sum(len(line) + 1 for line in lines[:stop + 1]) if stop < len(lines) else len(text)
    merged = sorted({text.count('\n', 0, match.start()) + 1 for match in _MERGED.finditer(text, 0, end)})
    return LogSummary(found, explored, takeoffs, sequence, merged)


# ----------------------------------------------------------------------------------------------- legacy tree

@dataclass
class _LogFile:
    relpath: Tuple[str, ...]  # (type, conf, expFolder, map, filename)
    mtime: float
    summary: LogSummary


def _iter_tree_texts(root: Path) -> Iterator[Tuple[Tuple[str, ...], float, Callable[[], str]]]:
    """(path parts below the data folder, mtime, line opener) of every map-level ``.txt`` in an unpacked tree."""
    data = root / 'data' if (root / 'data').is_dir() else root
    if not any((data / kind).is_dir() for kind in EXPERIMENT_TYPES):
        raise ExtractError(f'{root}: not an original data tree (no simulation/, emulation/ or real/ folder)')
    for path in sorted(data.glob('*/*/*/*/*.txt')):
        parts = path.relative_to(data).parts
        yield parts, path.stat().st_mtime, lambda p=path: p.read_text(encoding='utf-8')


def _iter_tar_texts(archive: Path) -> Iterator[Tuple[Tuple[str, ...], float, Callable[[], str]]]:
    """Same as ``_iter_tree_texts`` but streamed from the archive, without unpacking it."""
    try:
        tar = tarfile.open(archive, mode='r|*')
    except (tarfile.TarError, OSError) as exc:
        raise ExtractError(f'{archive}: cannot open as a tar archive: {exc}')
    with tar:
        for member in tar:
            parts = tuple(p for p in member.name.split('/') if p not in ('', '.'))
            if parts and parts[0] == 'data':
                parts = parts[1:]
            if not member.isfile() or len(parts) != 5 or not parts[-1].endswith('.txt'):
                continue
            handle = tar.extractfile(member)
            text = handle.read().decode('utf-8')
            yield parts, float(member.mtime), lambda t=text: t


def read_legacy_logs(source: Path, on_warning: Callable[[str], None] = lambda message: None,
                     include: Callable[[Tuple[str, ...]], bool] = lambda folder: True,
                     on_log: Callable[[str], None] = lambda name: None) -> List[RunRecord]:
    """Parse every navigation log of the original data tree and number the runs as the original did.

    Simulation/emulation run numbers come from the file names (``<map>_logRun_N<k>_.txt``, k = 0..count-1; a
    gap is an error because the original rebuilt those names from the count). Real flights are numbered in
    modification-time order (ties broken by name, since a checkout or unpack gives every file the same mtime).
    ``include`` selects map folders by (type, conf, expFolder, map); ``on_log`` is called after each log (progress).
    """
    source = Path(source)
    if not source.exists():
        raise ExtractError(f'{source}: no such file or folder')
    texts = _iter_tree_texts(source) if source.is_dir() else _iter_tar_texts(source)
    folders: Dict[Tuple[str, ...], List[_LogFile]] = {}
    for parts, mtime, opener in texts:
        if parts[0] not in EXPERIMENT_TYPES or not include(parts[:4]):
            continue
        name = '/'.join(parts)
        summary = parse_navigation_log(opener(), source=f'{source}:{name}')
        for number in summary.merged_lines:
            on_warning(f'{source}:{name}:{number}: two log messages on one line; only the first one counts '
                       f'(as in the original post-processing)')
        folders.setdefault(parts[:4], []).append(_LogFile(parts, mtime, summary))
        on_log(name)
    if not folders:
        raise ExtractError(f'{source}: no navigation logs found (expected data/<type>/<conf>/<Exp-...>/<map>/*.txt)')
    records: List[RunRecord] = []
    for key in sorted(folders):
        kind, conf, exp_folder, map_name = key
        logs = folders[key]
        if kind == 'real':
            ordered = sorted(logs, key=lambda log: (log.mtime, log.relpath[-1]))
        else:
            by_index = {}
            for log in logs:
                match = _SIM_LOG_NAME.match(log.relpath[-1])
                if not match or match.group('map') != map_name:
                    raise ExtractError(f'{source}:{"/".join(log.relpath)}: not a run log name '
                                       f'(<map>_logRun_N<k>_.txt with map {map_name})')
                by_index[int(match.group('k'))] = log
            missing = sorted(set(range(len(logs))) - set(by_index))
            if missing:
                raise ExtractError(f'{source}:{"/".join(key)}: run logs are not numbered 0..{len(logs) - 1} '
                                   f'(missing N{missing[0]})')
            ordered = [by_index[k] for k in range(len(logs))]
        for number, log in enumerate(ordered):
            records.append(_record(kind, conf, exp_folder, map_name, number, log.summary))
    return records


def _record(kind: str, conf: str, exp_folder: str, map_name: str, number: int, summary: LogSummary) -> RunRecord:
    return RunRecord(kind, conf, exp_folder, map_name, number, summary.target_found, summary.explored_area,
                     summary.takeoffs, len(summary.action_sequence), summary.actions_count,
                     list(summary.action_sequence))


_MAX_RUN_TIME = re.compile(r'^Experiment\s+maxRunTime:\s*([0-9.]+)\s*$', re.MULTILINE)
RUN_LENGTH_COLUMNS: Tuple[str, ...] = ('type', 'conf', 'expFolder', 'maxRunTime', 'evidence')


def legacy_run_lengths(source: Path) -> List[Tuple[str, str, str, Optional[float], str]]:
    """The run length (``maxRunTime``, s) of every experiment folder of the original data tree or archive.

    The original's ``times.txt`` names it from 18 Sep 2022 on; older files lack the line and real flights have no
    ``times.txt``, so their length is unknown (None), with the reason as ``evidence``. Rows are
    (type, conf, expFolder, maxRunTime or None, evidence), sorted.
    """
    source = Path(source)
    folders: Dict[Tuple[str, str, str], Tuple[Optional[float], str]] = {}

    def note(parts: Tuple[str, ...], read_text: Optional[Callable[[], str]]) -> None:
        if len(parts) < 4 or parts[0] not in EXPERIMENT_TYPES:
            return
        key = (parts[0], parts[1], parts[2])
        folders.setdefault(key, (None, 'no times.txt'))
        if len(parts) == 4 and parts[3] == 'times.txt' and read_text is not None:
            match = _MAX_RUN_TIME.search(read_text())
            folders[key] = ((float(match.group(1)), 'times.txt') if match
                            else (None, 'times.txt without maxRunTime'))

    if source.is_dir():
        data = source / 'data' if (source / 'data').is_dir() else source
        for path in sorted(data.glob('*/*/*/*')):
            parts = path.relative_to(data).parts
            note(parts, (lambda p=path: p.read_text(encoding='utf-8')) if path.is_file() else None)
    else:
        try:
            tar = tarfile.open(source, mode='r|*')
        except (tarfile.TarError, OSError) as exc:
            raise ExtractError(f'{source}: cannot open as a tar archive: {exc}')
        with tar:
            for member in tar:
                parts = tuple(p for p in member.name.split('/') if p not in ('', '.'))
                if parts and parts[0] == 'data':
                    parts = parts[1:]
                if len(parts) < 4:
                    continue
                if member.isfile() and len(parts) == 4 and parts[3] == 'times.txt':
                    text = tar.extractfile(member).read().decode('utf-8')
                    note(parts, lambda t=text: t)
                else:
                    note(parts, None)
    if not folders:
        raise ExtractError(f'{source}: no experiment folders found (expected data/<type>/<conf>/<Exp-...>/)')
    return [key + value for key, value in sorted(folders.items())]


def write_run_lengths(rows: Sequence[Tuple[str, str, str, Optional[float], str]], path: Path) -> Path:
    """The run-length table as a TAB-separated file (maxRunTime empty where unknown)."""
    with atomic_output(path) as out:
        out.write('\t'.join(RUN_LENGTH_COLUMNS) + '\n')
        for kind, conf, folder, seconds, evidence in rows:
            out.write('\t'.join((kind, conf, folder, '' if seconds is None else f'{seconds:g}', evidence)) + '\n')
    return Path(path)


# ----------------------------------------------------------------------------------------------- our data

RESULT_SUFFIX = '_result.json'


def read_campaign_results(data_dir: Path) -> Iterator[RunRecord]:
    """Rows from a data folder written by ``uav4pe-experiments run`` (any level: data root, type, conf or Exp).

    Each run's ``<map>_run<k>_result.json`` (see ``campaign``) holds a ``csv_row`` object with the columns.
    """
    data_dir = Path(data_dir)
    if not data_dir.is_dir():
        raise ExtractError(f'{data_dir}: not a folder')
    found = False
    for path in sorted(data_dir.rglob('*' + RESULT_SUFFIX)):
        found = True
        try:
            document = json.loads(path.read_text(encoding='utf-8'))
            row = document['csv_row']
            record = RunRecord(**{name: row[name] for name in CSV_COLUMNS},
                               extra={name: row[name] for name in EXTRA_COLUMNS if name in row})
        except OSError as exc:
            raise ExtractError(f'{path}: cannot read the result file: {exc.strerror}')
        except UnicodeDecodeError:
            raise ExtractError(f'{path}: not a result file (not UTF-8 text)')
        except json.JSONDecodeError as exc:
            raise ExtractError(f'{path}:{exc.lineno}: invalid JSON: {exc.msg}')
        except (KeyError, TypeError) as exc:
            raise ExtractError(f'{path}: result file lacks csv_row key {exc}')
        problem = _record_problem(record)
        if problem:
            raise ExtractError(f'{path}: csv_row {problem}')
        yield record
    if not found:
        raise ExtractError(f'{data_dir}: not a campaign data folder (no *{RESULT_SUFFIX} files below it)')


def _record_problem(record: RunRecord) -> str:
    """What is wrong with the types or values of a result's csv_row ('' when nothing), so that garbage never
    reaches the CSV."""
    def is_int(value):
        return isinstance(value, int) and not isinstance(value, bool)
    for name in ('type', 'conf', 'expFolder', 'map'):
        value = getattr(record, name)
        if not isinstance(value, str) or not value or any(c in value for c in '\t\n\r'):
            return f'key {name!r}: expected a non-empty one-line text, got {value!r}'
    for name in ('expNumber', 'takeoffsCount', 'actionsTotal'):
        value = getattr(record, name)
        if not is_int(value) or value < 0:
            return f'key {name!r}: expected an integer >= 0, got {value!r}'
    if record.targetFound not in (0, 1) or isinstance(record.targetFound, bool):
        return f'key \'targetFound\': expected 0 or 1, got {record.targetFound!r}'
    area = record.exploredArea
    if isinstance(area, bool) or not isinstance(area, (int, float)) or not 0 <= area <= 100:
        return f'key \'exploredArea\': expected a percentage 0..100, got {area!r}'
    counts, sequence = record.actionsCount, record.actionSequence
    if not isinstance(counts, list) or len(counts) != len(ACTION_PREFIXES) or not all(is_int(c) for c in counts):
        return f'key \'actionsCount\': expected {len(ACTION_PREFIXES)} integers, got {counts!r}'
    if not isinstance(sequence, list) or not all(a is None or (is_int(a) and 0 <= a < len(ACTION_PREFIXES))
                                                 for a in sequence):
        return f'key \'actionSequence\': expected a list of action codes 0..4, got {str(sequence)[:80]}'
    return ''


# ----------------------------------------------------------------------------------------------- CSV I/O

def write_csv(records: Iterable[RunRecord], path: Path, extra_columns: Sequence[str] = ()) -> int:
    """Write the TAB-separated CSV atomically (streamed to a temp file, then renamed); returns the row count.

    ``extra_columns`` (some of EXTRA_COLUMNS) follow the Table 3 columns; the 2022 extraction writes none."""
    count = 0
    with atomic_output(path) as out:
        out.write('\t'.join(CSV_COLUMNS + tuple(extra_columns)) + '\n')
        for record in records:
            out.write('\t'.join(record.to_row() + record.extra_cells(extra_columns)) + '\n')
            count += 1
    return count


def read_csv_rows(path: Path) -> List[List[str]]:
    """Raw rows (strings) of a results CSV, header checked; errors name the file and line."""
    path = Path(path)
    try:
        text = path.read_text(encoding='utf-8')
    except OSError as exc:
        raise ExtractError(f'{path}: cannot read: {exc.strerror}')
    lines = text.splitlines()
    if not lines or lines[0].split('\t') != list(CSV_COLUMNS):
        raise ExtractError(f'{path}:1: header is not the TAB-separated columns {", ".join(CSV_COLUMNS)}')
    rows = []
    for number, line in enumerate(lines[1:], start=2):
        cells = line.split('\t')
        if len(cells) != len(CSV_COLUMNS):
            raise ExtractError(f'{path}:{number}: {len(cells)} TAB-separated cells, expected {len(CSV_COLUMNS)}')
        rows.append(cells)
    return rows


@dataclass
class RowComparison:
    """Row-by-row match of extracted records against a stored CSV, keyed by (type, conf, expFolder, map, run)."""

    stored: int
    extracted: int
    exact: int
    differing: List[Tuple[Tuple[str, ...], List[str]]]  # key, names of differing columns
    only_stored: List[Tuple[str, ...]]
    only_extracted: List[Tuple[str, ...]]
    # Differing rows whose values equal another run of the same map folder: only the run numbering differs.
    renumbered: int = 0


def compare_rows(records: Sequence[RunRecord], stored_rows: Sequence[Sequence[str]]) -> RowComparison:
    def key(cells: Sequence[str]) -> Tuple[str, ...]:
        return tuple(cells[:5])

    ours = {key(r.to_row()): r.to_row() for r in records}
    theirs = {key(cells): list(cells) for cells in stored_rows}
    exact = 0
    differing = []
    for k, cells in theirs.items():
        if k in ours:
            if ours[k] == cells:
                exact += 1
            else:
                differing.append((k, [name for name, a, b in zip(CSV_COLUMNS, ours[k], cells) if a != b]))
    renumbered = 0
    for folder in sorted({k[:4] for k, _ in differing}):
        ours_values = sorted(tuple(c[5:]) for k, c in ours.items() if k[:4] == folder)
        theirs_values = sorted(tuple(c[5:]) for k, c in theirs.items() if k[:4] == folder)
        if ours_values == theirs_values:
            renumbered += sum(1 for k, _ in differing if k[:4] == folder)
    return RowComparison(len(stored_rows), len(records), exact, sorted(differing),
                         sorted(set(theirs) - set(ours)), sorted(set(ours) - set(theirs)), renumbered)


def record_as_dict(record: RunRecord) -> Dict[str, object]:
    return dataclasses.asdict(record)
