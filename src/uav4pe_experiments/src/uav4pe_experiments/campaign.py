"""Campaigns: configurations x maps x repetitions, run on a backend, resumable and loss-free.

Layout (as the original's ``run_experiment.py``)::

    <out>/<type>/<conf>/Exp-<yy-mm-ddTHH-MM-SS>/
        <conf>.yaml                          copy of the configuration the runs used
        navigation-settings.yaml             copy of the navigation settings preset (``--navigation``)
        times.txt                            start, end, duration and maxRunTime (written when complete)
        <map>/<map>_logRun_N<k>_.jsonl       each run's event log
        <map>/<map>_logRun_N<k>_result.json  each run's result (with the results-CSV row under "csv_row")
    <out>/campaign-<yy-mm-ddTHH-MM-SS>.json  the manifest: what the campaign is, used by --resume
    <out>/inputs-<yy-mm-ddTHH-MM-SS>/        copies of the user's own map files

What a campaign runs with is chosen once and recorded in the manifest and in every result row (``csv_row``):
configurations (shipped names or files), maps (shipped names or ``.map`` files: the file's text travels to the
workers, so they need no shared file system), the navigation settings (a preset such as ``navigation`` or
``navigation_as_run``, or a YAML file) and whether the camera and the vision detector find the target
(``vision``; without it reaching the target cell finds it).

Guarantees:

* **Seeds** derive from (base seed, configuration name, map name, run index) only, so results do not depend on
  the worker count, the backend or the order runs finish in.
* **Atomic results**: workers return the log and the result to this process, which writes each to a temporary
  file and renames it (log first, result last). A run is done exactly when its result file exists; a run
  interrupted half-way leaves nothing that looks done.
* **Resume**: the manifest rebuilds the same runs; those with a result are skipped, so after any interruption
  (Ctrl-C, kill) ``--resume`` ends with every run present exactly once. A run executed twice (a Dask task retried
  after its worker died) writes identical bytes to the same file.
* **Flat memory**: runs are generated lazily and submitted through a bounded window; only counters are kept.
* **One runner per campaign**: while a campaign runs, ``campaign-<stamp>.json.lock`` beside its manifest is locked
  (``flock``, released by the kernel however the holder ends); a second ``run --resume`` of it refuses with a
  message naming the holder's process, host and start time.
* **No orphans**: local pool workers die with the campaign process, even when it is SIGKILLed (Linux's
  parent-death signal; elsewhere a thread in each worker watches its parent).

Modes are a dispatch table (``MODES``): ``sim`` (the headless mission simulator, here), ``sim-vision`` (the same with
the emulated camera and the vision detector in the loop), ``ros-sim`` (the ROS
nodes with the uavasr-style emulator, ``uav4pe_experiments.sim_runner``) and ``emulation`` (the ROS nodes with the
PX4-behaving emulator over MAVLink, ``uav4pe_experiments.emulation_runner``).
"""
from __future__ import annotations

import contextlib
import dataclasses
import datetime
import functools
import hashlib
import importlib
import json
import os
import shutil
import signal
import tempfile
import threading
import time
import zlib
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable, Dict, Iterable, Iterator, List, Optional, Sequence, Tuple, Union

from uav4pe_experiments.errors import InputError
from uav4pe_experiments.extract import ACTION_PREFIXES, RESULT_SUFFIX
from uav4pe_experiments.files import write_bytes

MANIFEST_FORMAT = 'uav4pe-experiments/campaign/1'
DEFAULT_NAVIGATION = 'navigation'
RESULT_FORMAT = 'uav4pe-experiments/run-result/1'
LOG_SUFFIX = '_.jsonl'


class CampaignError(InputError):
    """A campaign that cannot be planned or resumed (unknown names, bad manifest, ...)."""


# ------------------------------------------------------------------------------------------------ modes

@dataclass(frozen=True)
class ModeSpec:
    """A way to run one mission. ``runner(spec, config, grid_map, workdir) -> (result dict, log path)``.

    The result dict follows the metrics schema (``uav4pe_navigation.metrics``: at least targetFound,
    exploredArea, takeoffsCount and actionSequence); the log is any file in ``workdir``. ``runner`` is a
    callable or an import path ``'package.module:function'``, resolved on the worker: a Dask worker or a spawned
    process sees the modes of this table, not ones registered at run time, so a new mode goes in the table as a
    path.
    """

    name: str
    experiment_type: str  # the data/<type>/ folder and the CSV's type column
    runner: Union[Callable[..., Tuple[Dict[str, Any], Path]], str, None]
    unavailable: str = ''  # why the mode cannot run yet (shown as the error)
    vision: bool = False   # the mode always runs the camera and the vision detector (recorded as the runs' vision)

    def resolve(self) -> Callable[..., Tuple[Dict[str, Any], Path]]:
        if not isinstance(self.runner, str):
            return self.runner
        module_name, _, function = self.runner.partition(':')
        try:
            return getattr(importlib.import_module(module_name), function)
        except (ImportError, AttributeError) as exc:
            raise CampaignError(f'mode {self.name}: cannot load its runner {self.runner}: {exc}')


def _run_sim(spec: 'RunSpec', config, grid_map, workdir: Path, vision: bool = False) -> Tuple[Dict[str, Any], Path]:
    """Headless lock-step mission simulation (uav4pe_experiments.simulator) with the configuration's policy."""
    from uav4pe_mission_planner.policy import make_policy

    from uav4pe_experiments import simulator
    result = simulator.run_mission(conf=spec.conf, map_name=grid_map, seed=spec.seed, out_dir=workdir,
                                   max_run_time_s=spec.max_run_time_s, policy=make_policy(config, spec.seed),
                                   run_name='run', vision=vision or spec.vision, navigation=spec.navigation_config())
    record = result.to_record()
    # the preset's name, not "custom" (it travelled as text); execute_run does the same for the ROS modes
    record['navigationSettings'] = dataclasses.replace(spec, vision=vision or spec.vision).navigation_label
    return record, workdir / str(result.eventLog)


def _run_sim_vision(spec: 'RunSpec', config, grid_map, workdir: Path) -> Tuple[Dict[str, Any], Path]:
    """The headless simulation with the emulated camera and the vision detector in the loop (the camera finds
    the target; ``uav4pe-sim --vision``)."""
    return _run_sim(spec, config, grid_map, workdir, vision=True)


MODES: Dict[str, ModeSpec] = {
    'sim': ModeSpec('sim', 'simulation', 'uav4pe_experiments.campaign:_run_sim'),
    'ros-sim': ModeSpec('ros-sim', 'simulation', 'uav4pe_experiments.sim_runner:run_ros_simulation'),
    'emulation': ModeSpec('emulation', 'emulation', 'uav4pe_experiments.emulation_runner:run_emulation'),
    'sim-vision': ModeSpec('sim-vision', 'simulation', 'uav4pe_experiments.campaign:_run_sim_vision', vision=True),
}


def register_mode(mode: ModeSpec) -> None:
    """Install (or replace) a mode; the runner must be importable by workers (a module-level function)."""
    MODES[mode.name] = mode


def mode_spec(name: str) -> ModeSpec:
    if name not in MODES:
        raise CampaignError(f'unknown mode {name!r}: expected one of {", ".join(MODES)}')
    mode = MODES[name]
    if mode.runner is None:
        raise CampaignError(mode.unavailable or f'mode {name} is not available')
    mode.resolve()
    return mode


# ------------------------------------------------------------------------------------------------ runs

def derive_seed(base_seed: int, conf: str, map_name: str, run_index: int) -> int:
    """A 31-bit seed from (base seed, conf, map, run): stable across processes, machines and Python versions, and
    small enough for a ROS integer parameter, so the ROS modes run with exactly the seed the headless mode uses."""
    digest = hashlib.sha256(f'{int(base_seed)}|{conf}|{map_name}|{int(run_index)}'.encode('utf-8')).digest()
    return int.from_bytes(digest[:8], 'big') >> 33


@dataclass(frozen=True)
class RunSpec:
    """Everything a worker needs for one run (no shared file system needed: the config travels as text)."""

    mode: str
    experiment_type: str
    conf: str
    config_text: str
    config_suffix: str
    map_name: str
    run_index: int
    seed: int
    max_run_time_s: float
    exp_dir: str  # relative to the campaign output root: <type>/<conf>/Exp-<stamp>
    navigation: str = DEFAULT_NAVIGATION  # the navigation settings preset's name (or file) as given
    navigation_text: str = ''             # its YAML (the copy in the Exp folder); '' = the shipped default
    vision: bool = False                  # camera and vision detector find the target
    map_text: str = ''                    # the map file's text for a user's own map ('' for a shipped map)
    map_file: str = ''                    # where that map file came from (for the records)

    @property
    def navigation_label(self) -> str:
        """The navigation settings as the results name them (the preset's name, not "custom" or the temporary
        file it travelled as; ``+vision`` with vision)."""
        return self.navigation + ('+vision' if self.vision else '')

    def navigation_config(self):
        """The navigation settings the run uses (parsed from the text that travelled with the spec)."""
        return _navigation_from_text(self.navigation_text, self.navigation)

    @property
    def key(self) -> str:
        return f'{self.exp_dir}/{self.map_name}/{self.run_index}'

    @property
    def stem(self) -> str:
        return f'{self.map_name}/{self.map_name}_logRun_N{self.run_index}'

    def result_path(self, root: Path) -> Path:
        return Path(root) / self.exp_dir / (self.stem + RESULT_SUFFIX)

    def log_path(self, root: Path) -> Path:
        return Path(root) / self.exp_dir / (self.stem + LOG_SUFFIX)

    def describe(self) -> Dict[str, Any]:
        fields = dataclasses.asdict(self)
        for name in ('config_text', 'navigation_text', 'map_text'):
            del fields[name]
        return fields


@dataclass
class RunPayload:
    """What a worker sends back: the result document (JSON text) and the compressed log."""

    key: str
    result_json: str
    log_zlib: bytes
    success: bool


@functools.lru_cache(maxsize=16)
def _navigation_from_text(text: str, name: str):
    from uav4pe_navigation.config import load_navigation_config, parse_navigation_config
    if not text:
        return load_navigation_config(name)
    import yaml
    return parse_navigation_config(yaml.safe_load(text), name)


@functools.lru_cache(maxsize=64)
def _load_config_text(text: str, suffix: str, name: str):
    from uav4pe_mission_planner.config import load_config
    with tempfile.TemporaryDirectory(prefix='uav4pe-conf-') as folder:
        path = Path(folder) / f'{name}{suffix}'
        path.write_text(text, encoding='utf-8')
        return load_config(path)


@functools.lru_cache(maxsize=16)
def _load_map(name: str, text: str = '', source: str = ''):
    """A shipped map by name, or a user's map from its file text (as the worker received it)."""
    from uav4pe_environments.maps import load_map, parse_map
    return parse_map(text, source=source or name) if text else load_map(name)


def csv_row(spec: RunSpec, exp_folder: str, mission: Dict[str, Any]) -> Dict[str, Any]:
    """The results-CSV row of one run, from a mode's result record (the metrics schema's Table 3 keys)."""
    sequence = [int(a) for a in mission['actionSequence']]
    return {
        'type': spec.experiment_type, 'conf': spec.conf, 'expFolder': exp_folder, 'map': spec.map_name,
        'expNumber': spec.run_index, 'targetFound': int(mission['targetFound']),
        'exploredArea': float(mission['exploredArea']), 'takeoffsCount': int(mission['takeoffsCount']),
        'actionsTotal': len(sequence),
        'actionsCount': [sequence.count(code) for code in range(len(ACTION_PREFIXES))],
        'actionSequence': sequence,
        # the extract.EXTRA_COLUMNS: what else the comparisons group and test by
        'maxRunTime': float(spec.max_run_time_s), 'mode': spec.mode, 'navigation': spec.navigation,
        'vision': bool(spec.vision), 'mapFile': spec.map_file,
        'flightTime': mission.get('flightTime_s'), 'emergencyLandings': mission.get('emergencyLandings'),
        'unsafeEvents': mission.get('unsafeEvents'),
    }


def execute_run(spec: RunSpec) -> RunPayload:
    """Run one mission in a private temporary folder and return its result and log (runs on a worker)."""
    mode = mode_spec(spec.mode)
    config = _load_config_text(spec.config_text, spec.config_suffix, spec.conf)
    grid_map = _load_map(spec.map_name, spec.map_text, spec.map_file)
    with tempfile.TemporaryDirectory(prefix='uav4pe-run-') as folder:
        mission, log_path = mode.resolve()(spec, config, grid_map, Path(folder))
        log_bytes = Path(log_path).read_bytes() if Path(log_path).is_file() else b''
    # the name the log gets in the data folder, and the settings by their campaign name (not a temporary file's)
    mission = dict(mission, eventLog=spec.log_path(Path('.')).name,
                   navigationSettings=dataclasses.replace(spec, vision=spec.vision or mode.vision).navigation_label)
    row = csv_row(spec, Path(spec.exp_dir).name, mission)
    document = {'format': RESULT_FORMAT, 'run': spec.describe(), 'csv_row': row, 'mission': mission}
    return RunPayload(spec.key, json.dumps(document, indent=1, sort_keys=True) + '\n', zlib.compress(log_bytes, 6),
                      row['exploredArea'] == 100)


def ignore_sigint() -> None:
    """Pool workers leave Ctrl-C to the parent, which cancels the campaign cleanly."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)


PR_SET_PDEATHSIG = 1  # linux/prctl.h


def init_pool_worker(parent_pid: int) -> None:
    """Pool worker start-up: leave Ctrl-C to the parent, and die with the parent even when it is SIGKILLed (no
    orphan keeps computing runs nobody will store): the kernel's parent-death signal where there is one (Linux),
    else a thread that watches the parent."""
    ignore_sigint()
    try:
        import ctypes
        libc = ctypes.CDLL(None, use_errno=True)
        armed = libc.prctl(PR_SET_PDEATHSIG, int(signal.SIGKILL), 0, 0, 0) == 0
    except (OSError, AttributeError):
        armed = False
    if os.getppid() != parent_pid:  # the parent died before the signal was armed
        os._exit(1)
    if not armed:
        def watch_parent():
            while os.getppid() == parent_pid:
                time.sleep(0.5)
            os._exit(1)
        threading.Thread(target=watch_parent, name='uav4pe-parent-watch', daemon=True).start()


class CampaignLock:
    """An exclusive lock on a campaign (``<manifest>.lock`` beside its manifest), held while its runs execute, so
    that two ``run --resume`` of one campaign never run the same runs side by side.

    ``flock`` on the file: the kernel releases it when the holder exits, even on SIGKILL, so a lock is never stale.
    The file names the holder (process, host, start time, command) for the message the second process shows.
    """

    def __init__(self, manifest_path: Path):
        self.manifest_path = Path(manifest_path)
        self.path = self.manifest_path.with_name(self.manifest_path.name + '.lock')
        self._handle = None

    def acquire(self) -> 'CampaignLock':
        import fcntl
        import socket
        import sys
        while True:
            handle = open(self.path, 'a+', encoding='utf-8')
            try:
                fcntl.flock(handle.fileno(), fcntl.LOCK_EX | fcntl.LOCK_NB)
            except BlockingIOError:
                handle.seek(0)
                holder = handle.read().strip() or 'another process'
                handle.close()
                raise CampaignError(f'{self.manifest_path}: this campaign is being run by {holder}; wait for it to '
                                    f'finish or stop it (lock {self.path})')
            try:  # a holder that released and removed the file meanwhile: lock the new file instead
                same = os.stat(self.path).st_ino == os.fstat(handle.fileno()).st_ino
            except FileNotFoundError:
                same = False
            if same:
                break
            handle.close()
        handle.seek(0)
        handle.truncate()
        handle.write(f'pid {os.getpid()} on {socket.gethostname()} since '
                     f'{datetime.datetime.now().isoformat(timespec="seconds")} ({" ".join(sys.argv)[:200]})\n')
        handle.flush()
        self._handle = handle
        return self

    def release(self) -> None:
        if self._handle is not None:
            try:
                self.path.unlink()  # while still holding the lock (see acquire)
            except FileNotFoundError:
                pass
            self._handle.close()
            self._handle = None

    def __enter__(self) -> 'CampaignLock':
        return self.acquire()

    def __exit__(self, *exc) -> None:
        self.release()


# ------------------------------------------------------------------------------------------------ files

def error_path(root: Path, spec: RunSpec) -> Path:
    """Where the error of a failed attempt is kept until a retry succeeds."""
    return Path(root) / spec.exp_dir / (spec.stem + '_error.txt')


def store_payload(root: Path, spec: RunSpec, payload: RunPayload) -> None:
    """Write the log, then the result (the result's presence is what marks the run done)."""
    write_bytes(spec.log_path(root), zlib.decompress(payload.log_zlib))
    write_bytes(spec.result_path(root), payload.result_json.encode('utf-8'))
    error_path(root, spec).unlink(missing_ok=True)


def read_done(root: Path, spec: RunSpec) -> Optional[bool]:
    """None if the run has no valid result yet, else whether it was a success."""
    path = spec.result_path(root)
    if not path.is_file():
        return None
    try:
        document = json.loads(path.read_text(encoding='utf-8'))
        return document['csv_row']['exploredArea'] == 100
    except (ValueError, KeyError, TypeError):
        return None  # cannot happen with atomic writes; a damaged file is simply run again


# ------------------------------------------------------------------------------------------------ plan

def timestamp(now: datetime.datetime) -> str:
    return now.strftime('%y-%m-%dT%H-%M-%S')


@dataclass
class ConfEntry:
    name: str
    source: str          # where the configuration was read from
    copy: str            # relative path of the copy in the Exp folder
    exp_dir: str         # relative: <type>/<conf>/Exp-<stamp>
    max_run_time_s: float
    seed_name: str = ''  # name the run seeds derive from (default: the configuration name)
    navigation_copy: str = ''  # relative path of the navigation settings copy ('' = the shipped default preset)


@dataclass
class Manifest:
    """What a campaign is; enough to regenerate every RunSpec (so --resume needs nothing else)."""

    created: str
    mode: str
    experiment_type: str
    base_seed: int
    runs: int
    maps: List[str]
    confs: List[ConfEntry]
    navigation: str = DEFAULT_NAVIGATION  # the navigation settings preset (name or file) every run uses
    path: Path = dataclasses.field(default=Path(), compare=False)
    vision: bool = False
    map_files: Dict[str, str] = dataclasses.field(default_factory=dict)  # map name -> relative path of its copy
    map_sources: Dict[str, str] = dataclasses.field(default_factory=dict)  # map name -> the file it came from

    @property
    def root(self) -> Path:
        return self.path.parent

    @property
    def total_runs(self) -> int:
        return len(self.confs) * len(self.maps) * self.runs

    def to_json(self) -> str:
        data = dataclasses.asdict(self)
        del data['path']
        data['format'] = MANIFEST_FORMAT
        return json.dumps(data, indent=1) + '\n'

    def specs(self) -> Iterator[RunSpec]:
        """Every run, in the original's loop order (run outer, map inner), one configuration after another."""
        map_texts = {}
        for name, copy in self.map_files.items():
            map_path = self.root / copy
            try:
                map_texts[name] = map_path.read_text(encoding='utf-8')
            except OSError as exc:
                raise CampaignError(f'{map_path}: map file copy unreadable: {exc.strerror}')
        for conf in self.confs:
            copy_path = self.root / conf.copy
            try:
                text = copy_path.read_text(encoding='utf-8')
            except OSError as exc:
                raise CampaignError(f'{copy_path}: configuration copy unreadable: {exc.strerror}')
            navigation_text = ''
            if conf.navigation_copy:
                nav_path = self.root / conf.navigation_copy
                try:
                    navigation_text = nav_path.read_text(encoding='utf-8')
                except OSError as exc:
                    raise CampaignError(f'{nav_path}: navigation settings copy unreadable: {exc.strerror}')
            for run_index in range(self.runs):
                for map_name in self.maps:
                    yield RunSpec(self.mode, self.experiment_type, conf.name, text, copy_path.suffix, map_name,
                                  run_index,
                                  derive_seed(self.base_seed, conf.seed_name or conf.name, map_name, run_index),
                                  conf.max_run_time_s, conf.exp_dir, self.navigation, navigation_text,
                                  self.vision, map_texts.get(map_name, ''), self.map_sources.get(map_name, ''))


def load_manifest(path: Path) -> Manifest:
    path = Path(path)
    if path.is_dir():
        candidates = sorted(path.glob('campaign-*.json'))
        if not candidates:
            raise CampaignError(f'{path}: no campaign-*.json manifest to resume')
        path = candidates[-1]
    try:
        data = json.loads(path.read_text(encoding='utf-8'))
    except OSError as exc:
        raise CampaignError(f'{path}: cannot read the campaign manifest: {exc.strerror}')
    except UnicodeDecodeError:
        raise CampaignError(f'{path}: not a campaign manifest (not UTF-8 text)')
    except json.JSONDecodeError as exc:
        raise CampaignError(f'{path}:{exc.lineno}: campaign manifest is not valid JSON: {exc.msg}')
    if not isinstance(data, dict) or data.get('format') != MANIFEST_FORMAT:
        raise CampaignError(f'{path}: not a campaign manifest (key format is not {MANIFEST_FORMAT!r})')
    problem = _manifest_problem(data)
    if problem:
        raise CampaignError(f'{path}: campaign manifest {problem}')
    confs = [ConfEntry(**entry) for entry in data['confs']]
    return Manifest(data['created'], data['mode'], data['experiment_type'], data['base_seed'], data['runs'],
                    list(data['maps']), confs, str(data.get('navigation', DEFAULT_NAVIGATION)), path,
                    bool(data.get('vision', False)), dict(data.get('map_files', {})), dict(data.get('map_sources', {})))


def _manifest_problem(data: Dict[str, Any]) -> str:
    """What is missing or mistyped in a manifest's keys ('' when nothing): a damaged manifest is refused before
    any run starts or any file is written."""
    def text(value):
        return isinstance(value, str) and bool(value)

    def count(value, low):
        return isinstance(value, int) and not isinstance(value, bool) and value >= low

    def relative(value):
        return text(value) and not Path(value).is_absolute() and '..' not in Path(value).parts

    def texts_by_name(value):
        return isinstance(value, dict) and all(text(k) and isinstance(v, str) for k, v in value.items())

    checks = (('created', text, 'a text'), ('mode', text, 'a mode name'), ('experiment_type', text, 'a text'),
              ('base_seed', lambda v: count(v, 0), 'an integer >= 0'),
              ('runs', lambda v: count(v, 1), 'an integer >= 1'),
              ('maps', lambda v: isinstance(v, list) and v and all(map(text, v)), 'a list of map names'),
              ('confs', lambda v: isinstance(v, list) and v and all(isinstance(e, dict) for e in v),
               'a list of configuration entries'))
    for key, ok, expected in checks:
        if key not in data:
            return f'lacks key {key!r}'
        if not ok(data[key]):
            return f'key {key!r}: expected {expected}, got {str(data[key])[:60]!r}'
    optional = (('navigation', text, 'a preset name or file'),
                ('vision', lambda v: isinstance(v, bool), 'true or false'),
                ('map_files', lambda v: texts_by_name(v) and all(map(relative, v.values())),
                 'map names to files inside the campaign folder'),
                ('map_sources', texts_by_name, 'map names to files'))
    for key, ok, expected in optional:
        if key in data and not ok(data[key]):
            return f'key {key!r}: expected {expected}, got {str(data[key])[:60]!r}'
    fields = {f.name for f in dataclasses.fields(ConfEntry)}
    for index, entry in enumerate(data['confs']):
        where = f'key confs[{index}]'
        unknown = set(entry) - fields
        if unknown:
            return f'{where}: unknown key {sorted(unknown)[0]!r}'
        for key in ('name', 'source', 'copy', 'exp_dir', 'max_run_time_s'):
            if key not in entry:
                return f'{where}: lacks key {key!r}'
        navigation_copy = entry.get('navigation_copy', '')
        if not (text(entry['name']) and isinstance(entry['source'], str) and relative(entry['copy'])
                and relative(entry['exp_dir']) and isinstance(entry.get('seed_name', ''), str)
                and (navigation_copy == '' or relative(navigation_copy))):
            return (f'{where}: name, source, copy, exp_dir and navigation_copy (paths inside the campaign folder) '
                    f'must be texts')
        run_time = entry['max_run_time_s']
        if isinstance(run_time, bool) or not isinstance(run_time, (int, float)) or not 0 < run_time <= 86_400:
            return f'{where}: key max_run_time_s: expected seconds in (0, 86400], got {run_time!r}'
    return ''


def is_file_argument(text: str, suffixes: Sequence[str]) -> bool:
    """Whether a command-line value names a file (a path, or a name with one of ``suffixes``) or a shipped name."""
    return os.sep in text or text.lower().endswith(tuple(suffixes))


def resolve_maps(names: Sequence[str]) -> List[str]:
    """The map names of ``--maps`` (shipped names, ``.map`` files, or all); see ``resolve_map_files``."""
    return [name for name, _path in resolve_map_files(names)]


def resolve_map_files(names: Sequence[str]) -> List[Tuple[str, Optional[Path]]]:
    """(map name, its file or None for a shipped map) of every ``--maps`` value, each loaded and checked."""
    from uav4pe_environments.maps import MapError, PUBLISHED_MAPS, load_map
    if not names or list(names) == ['all']:
        return [(name, None) for name in PUBLISHED_MAPS]
    resolved = []
    for name in names:
        try:
            grid = load_map(name)
        except MapError as exc:
            raise CampaignError(f'--maps: {exc}')
        resolved.append((grid.name, Path(name) if is_file_argument(name, ('.map',)) else None))
    seen = [name for name, _path in resolved]
    if len(set(seen)) != len(seen):
        raise CampaignError(f'--maps: two maps have the same name ({", ".join(seen)}); map files are told apart by '
                            f'the name: line inside them')
    return resolved


def resolve_conf(name_or_path: str):
    """(MissionConfig, source file) for a shipped configuration name or a YAML/INI file."""
    from uav4pe_mission_planner.config import ConfigError, config_dir, load_config, shipped_config_paths
    path = Path(name_or_path)
    is_file_name = os.sep in name_or_path or path.suffix.lower() in ('.yaml', '.yml', '.cfg', '.ini')
    if not is_file_name:
        shipped = config_dir() / f'{name_or_path}.yaml'
        if not shipped.is_file():
            names = ', '.join(p.stem for p in shipped_config_paths())
            raise CampaignError(f'--conf: unknown configuration {name_or_path!r} (shipped: {names}; or give a '
                                f'.yaml/.cfg file)')
        path = shipped
    try:
        return load_config(path), path
    except ConfigError as exc:
        raise CampaignError(str(exc))


def shipped_conf_names() -> List[str]:
    from uav4pe_mission_planner.config import shipped_config_paths
    return [p.stem for p in shipped_config_paths()]


def resolve_navigation(name_or_path: str) -> Path:
    """The YAML file of a navigation settings preset name (shipped) or file, checked by loading it."""
    from uav4pe_navigation.config import ConfigError, config_dir, load_navigation_config
    try:
        load_navigation_config(name_or_path)
    except ConfigError as exc:
        raise CampaignError(f'--navigation: {exc}')
    path = Path(name_or_path)
    return path if path.is_file() and path.suffix in ('.yaml', '.yml') else config_dir() / f'{name_or_path}.yaml'


def plan_campaign(out: Path, confs: Sequence[str], maps: Sequence[str], runs: int, mode: str, base_seed: int,
                  max_run_time_s: Optional[float], now: datetime.datetime, seed_name: str = '',
                  navigation: str = DEFAULT_NAVIGATION, vision: bool = False) -> Manifest:
    """Validate everything, create the Exp folders with the configuration copies, write the manifest.

    ``seed_name`` replaces the configuration name in the seed derivation (a search gives every trial the same
    seeds so that trials differ only by their parameters). ``navigation`` is the navigation settings preset (a
    shipped name such as ``navigation_as_run``, or a YAML file): recorded in the manifest, copied into every Exp
    folder and sent with every run. ``vision``: the camera and the vision detector find the target. Map files
    among ``maps`` are copied into ``<out>/inputs-<stamp>/`` and their text is sent with every run.
    """
    mode_info = mode_spec(mode)
    navigation = str(navigation)
    nav_source = resolve_navigation(navigation)
    if runs < 1:
        raise CampaignError(f'--runs must be at least 1, got {runs}')
    if max_run_time_s is not None and not max_run_time_s > 0:
        raise CampaignError(f'--max-run-time must be positive, got {max_run_time_s}')
    map_entries = resolve_map_files(maps)
    map_names = [name for name, _path in map_entries]
    names = shipped_conf_names() if list(confs) == ['all'] else list(confs)
    if not names:
        raise CampaignError('--conf: give at least one configuration (a shipped name, a file, or all)')
    loaded = [resolve_conf(name) for name in names]
    seen = [config.name for config, _ in loaded]
    if len(set(seen)) != len(seen):
        raise CampaignError(f'--conf: configuration names repeat: {", ".join(seen)}')
    out = Path(out)
    stamp_time = now
    while True:  # one Exp folder name per campaign; never reuse an existing one
        stamp = timestamp(stamp_time)
        manifest_path = out / f'campaign-{stamp}.json'
        clash = manifest_path.exists() or (out / f'inputs-{stamp}').exists() or any(
            (out / mode_info.experiment_type / config.name / f'Exp-{stamp}').exists() for config, _ in loaded)
        if not clash:
            break
        stamp_time += datetime.timedelta(seconds=1)
    entries = []
    for config, source in loaded:
        exp_dir = f'{mode_info.experiment_type}/{config.name}/Exp-{stamp}'
        copy = f'{exp_dir}/{config.name}{source.suffix}'
        nav_copy = f'{exp_dir}/navigation-settings{nav_source.suffix}'
        (out / exp_dir).mkdir(parents=True, exist_ok=False)
        shutil.copyfile(source, out / copy)
        shutil.copyfile(nav_source, out / nav_copy)
        run_time = max_run_time_s if max_run_time_s is not None else max(config.max_run_time_s)
        entries.append(ConfEntry(config.name, str(source), copy, exp_dir, float(run_time), seed_name, nav_copy))
    map_files, map_sources = {}, {}
    for name, path in map_entries:
        if path is not None:
            map_files[name] = f'inputs-{stamp}/{name}.map'
            map_sources[name] = str(path)
            write_bytes(out / map_files[name], path.read_bytes())
    manifest = Manifest(stamp_time.isoformat(timespec='seconds'), mode, mode_info.experiment_type, int(base_seed),
                        int(runs), map_names, entries, navigation, manifest_path, bool(vision or mode_info.vision),
                        map_files, map_sources)
    write_bytes(manifest_path, manifest.to_json().encode('utf-8'))
    return manifest


# ------------------------------------------------------------------------------------------------ loop

@dataclass
class CampaignProgress:
    """Counters shown by the progress bar and returned at the end."""

    total: int
    already_done: int = 0
    done: int = 0
    successes: int = 0
    failed: int = 0
    errors: List[str] = dataclasses.field(default_factory=list)
    started_s: float = 0.0
    elapsed_s: float = 0.0

    @property
    def present(self) -> int:
        return self.already_done + self.done

    @property
    def success_rate(self) -> float:
        return self.successes / self.present if self.present else 0.0


@contextlib.contextmanager
def ctrl_c_recorded() -> Iterator[threading.Event]:
    """While the block runs, Ctrl-C (SIGINT) both raises KeyboardInterrupt, as by default, and sets the event it
    yields. A KeyboardInterrupt that Python raises while a finalizer (``__del__``, a weakref callback) runs in the
    main thread is printed and dropped ("Exception ignored in"): the event keeps the Ctrl-C, so a caller that
    checks it cannot miss one. Outside the main thread (where signals cannot be handled), or where SIGINT is
    ignored (a job started in the background by a shell), it only yields the event and changes nothing."""
    stop = threading.Event()
    if threading.current_thread() is not threading.main_thread() or \
            signal.getsignal(signal.SIGINT) is signal.SIG_IGN:
        yield stop
        return

    def on_sigint(signum, frame):
        stop.set()
        raise KeyboardInterrupt

    previous = signal.signal(signal.SIGINT, on_sigint)
    try:
        yield stop
    finally:
        signal.signal(signal.SIGINT, previous)


def run_campaign(manifest: Manifest, backend, on_progress: Callable[[CampaignProgress], None] = lambda p: None,
                 clock: Callable[[], float] = time.monotonic, should_stop: Callable[[], bool] = lambda: False,
                 wall_clock: Callable[[], datetime.datetime] = datetime.datetime.now,
                 close_when_done: bool = True, lock: bool = True) -> CampaignProgress:
    """Run every run of the manifest that has no result yet; returns the counters.

    The backend is closed at the end unless ``close_when_done`` is false (a search reuses it across trials); on
    an exception (Ctrl-C included) it is always closed, cancelling the runs in flight.

    A run that raises is recorded in ``errors`` (and an ``_error.txt`` beside where its result would be) and
    left without a result, so ``--resume`` tries it again; the other runs go on.

    The campaign is locked (:class:`CampaignLock`) while it runs: a second process refuses with a CampaignError
    naming the holder (the backend is then closed, nothing is run or written). ``lock=False``: the caller
    already holds the campaign's lock.

    Ctrl-C raises KeyboardInterrupt; one whose KeyboardInterrupt Python dropped (:func:`ctrl_c_recorded`) stops
    the campaign all the same (no new runs, the runs in flight stored) and raises it at the end.
    """
    try:
        held = CampaignLock(manifest.path).acquire() if lock else None
    except BaseException:
        backend.close(cancel=True)
        raise
    try:
        with ctrl_c_recorded() as interrupted:
            progress = _run_locked(manifest, backend, on_progress, clock,
                                   lambda: interrupted.is_set() or should_stop(), wall_clock, close_when_done)
            if interrupted.is_set():
                raise KeyboardInterrupt
            return progress
    finally:
        if held is not None:
            held.release()


def _run_locked(manifest, backend, on_progress, clock, should_stop, wall_clock, close_when_done) -> CampaignProgress:
    root = manifest.root
    _remove_stale_temporaries(manifest)
    progress = CampaignProgress(total=manifest.total_runs, started_s=clock())
    start_time = wall_clock()
    for spec in manifest.specs():  # count what an earlier invocation finished (results are tiny JSON files)
        done = read_done(root, spec)
        if done is not None:
            progress.already_done += 1
            progress.successes += int(done)
    on_progress(progress)
    in_flight: Dict[Any, RunSpec] = {}
    todo = (spec for spec in manifest.specs() if read_done(root, spec) is None)
    exhausted = False
    try:
        while True:
            while not exhausted and len(in_flight) < backend.window and not should_stop():
                spec = next(todo, None)
                if spec is None:
                    exhausted = True
                    break
                in_flight[backend.submit(spec)] = spec
            if not in_flight:
                break
            for future in backend.wait_any(in_flight):
                spec = in_flight.pop(future)
                try:
                    payload = future.result()
                except Exception as exc:  # the run failed on the worker: keep going, report at the end
                    progress.failed += 1
                    message = f'{spec.key}: {type(exc).__name__}: {exc}'
                    progress.errors.append(message)
                    write_bytes(error_path(root, spec), (message + '\n').encode('utf-8'))
                    continue
                store_payload(root, spec, payload)
                progress.done += 1
                progress.successes += int(payload.success)
            progress.elapsed_s = clock() - progress.started_s
            on_progress(progress)
            if should_stop() and not in_flight:
                break
    except BaseException:
        backend.close(cancel=True)
        raise
    if close_when_done:
        backend.close()
    progress.elapsed_s = clock() - progress.started_s
    if progress.present == progress.total:
        _write_times(manifest, start_time, wall_clock())
    return progress


def _remove_stale_temporaries(manifest: Manifest) -> None:
    """Temporary files of writes cut short by a kill (never mistaken for results, but not worth keeping)."""
    for conf in manifest.confs:
        for map_name in manifest.maps:
            folder = manifest.root / conf.exp_dir / map_name
            if folder.is_dir():
                for path in folder.glob(f'.{map_name}_logRun_N*'):
                    path.unlink()


def _write_times(manifest: Manifest, start: datetime.datetime, end: datetime.datetime) -> None:
    """The original's times.txt in each Exp folder (of this invocation; a resumed campaign's last part)."""
    for conf in manifest.confs:
        text = (f'Experiment start time: {start}\nExperiment  end  time: {end}\n'
                f'Experiment  Duration:  {end - start}\nExperiment  maxRunTime:  {conf.max_run_time_s:g}\n')
        write_bytes(manifest.root / conf.exp_dir / 'times.txt', text.encode('utf-8'))


def result_rows(root: Path) -> Iterator[Dict[str, Any]]:
    """The csv_row of every result below ``root`` (for tests and quick looks)."""
    for path in sorted(Path(root).rglob('*' + RESULT_SUFFIX)):
        yield json.loads(path.read_text(encoding='utf-8'))['csv_row']

