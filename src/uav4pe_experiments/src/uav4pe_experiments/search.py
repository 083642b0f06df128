"""Configuration search (the paper's future work): rewards, discount and solver settings tuned with Optuna.

Each trial takes a base configuration, replaces the searched parameters with the sampler's values, and runs a
small campaign (the trial configuration x the chosen maps x ``runs``, with the chosen navigation settings and
vision) through the same backends as ``run`` (process pool or Dask). The objective is the mean exploredRatio (targetFound x exploredArea /
actionsTotal) over all runs, or the success rate (share of runs that explored 100 %). Every trial uses the same
base seed, so trials are compared on the same random streams (common random numbers).

The study lives in SQLite (``--study-db``): run the same command again to continue an interrupted study (trials
that were cut off are marked failed and sampled anew) or with a larger ``--trials`` to extend it. The best
configuration is written as a YAML file that ``uav4pe-experiments run --conf FILE`` accepts (it is loaded back
with the planner's ``load_config`` before being put in place).

Search space: by default ``SEARCH_SPACE`` (ranges cover every value of the paper's Tables A1/A2): discount
0.1..0.99, rewards.inspecting 0..50, rewards.exploring 0..100, rewards.landed -20..5, rewards.landing -20..0,
rewards.hovering -20..0, rewards.illegal_move_penalty -100..0. ``--space FILE`` gives another, as YAML: one key
per searched parameter, with ``[low, high]`` or ``{low: L, high: H, int: true, log: true}``::

    discount: [0.5, 0.99]
    rewards.exploring: [0, 100]
    max_depth: {low: 5, high: 40, int: true}             # the POMCP tree depth
    solver.tree_queries: {low: 200, high: 4000, int: true, log: true}
    solver.exploration_constant: {low: 0.1, high: 100, log: true}

The keys are ``SEARCHABLE`` (the planner configuration's names); parameters not listed keep the base
configuration's values. A bad file is one error naming the file and key.
"""
from __future__ import annotations

import argparse
import dataclasses
import datetime
import json
import math
import sys
from pathlib import Path
from typing import Any, Callable, Dict, List, Optional, Sequence, Tuple

import yaml

from uav4pe_environments.output_paths import check_output_file

from uav4pe_experiments import backends, campaign
from uav4pe_experiments.arguments import non_negative_int, positive_int, positive_seconds
from uav4pe_experiments.campaign import CampaignError
from uav4pe_experiments.files import write_text

@dataclasses.dataclass(frozen=True)
class Param:
    """One searched parameter: a configuration key and its range."""

    key: str
    low: float
    high: float
    integer: bool = False
    log: bool = False

    def suggest(self, trial) -> float:
        if self.integer:
            return trial.suggest_int(self.key, int(self.low), int(self.high), log=self.log)
        return trial.suggest_float(self.key, self.low, self.high, log=self.log)

    def describe(self) -> Dict[str, Any]:
        return dataclasses.asdict(self)


REWARD_KEYS = ('inspecting', 'exploring', 'landed', 'landing', 'hovering', 'illegal_move_penalty')
#: the parameters a search may vary: (is an integer, lowest allowed value)
SEARCHABLE: Dict[str, Tuple[bool, Optional[float]]] = {
    'discount': (False, 0.0), 'max_depth': (True, 1), 'n_steps': (True, 1),
    **{f'rewards.{key}': (False, None) for key in REWARD_KEYS},
    'solver.tree_queries': (True, 1), 'solver.exploration_constant': (False, 0.0),
}
SEARCH_SPACE: Dict[str, Tuple[float, float]] = {
    'discount': (0.1, 0.99),
    'rewards.inspecting': (0.0, 50.0),
    'rewards.exploring': (0.0, 100.0),
    'rewards.landed': (-20.0, 5.0),
    'rewards.landing': (-20.0, 0.0),
    'rewards.hovering': (-20.0, 0.0),
    'rewards.illegal_move_penalty': (-100.0, 0.0),
}


def default_space() -> List[Param]:
    return [Param(key, low, high) for key, (low, high) in SEARCH_SPACE.items()]


def load_search_space(path: Path) -> List[Param]:
    """The search space of a YAML file (see the module docstring); errors name the file and key."""
    path = Path(path)
    try:
        data = yaml.safe_load(path.read_text(encoding='utf-8'))
    except OSError as exc:
        raise CampaignError(f'{path}: cannot read the search space: {exc.strerror}')
    except yaml.YAMLError as exc:
        raise CampaignError(f'{path}: invalid YAML: {str(exc).splitlines()[0]}')
    if not isinstance(data, dict) or not data:
        raise CampaignError(f'{path}: the search space must be a mapping of parameter keys to ranges')
    space = []
    for key, value in data.items():
        if key not in SEARCHABLE:
            raise CampaignError(f'{path}: key {key!r} cannot be searched (known: {", ".join(SEARCHABLE)})')
        integer, lowest = SEARCHABLE[key]
        if isinstance(value, list) and len(value) == 2:
            value = {'low': value[0], 'high': value[1]}
        if (not isinstance(value, dict) or set(value) - {'low', 'high', 'int', 'log'}
                or not {'low', 'high'} <= set(value)):
            raise CampaignError(f'{path}: key {key}: give [low, high] or {{low: L, high: H, int: true, log: true}}')
        low, high = value['low'], value['high']
        if not all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in (low, high)):
            raise CampaignError(f'{path}: key {key}: low and high must be numbers, got {low!r} and {high!r}')
        is_int = bool(value.get('int', integer))
        if integer and not is_int:
            raise CampaignError(f'{path}: key {key}: an integer parameter (int: true)')
        if not low < high:
            raise CampaignError(f'{path}: key {key}: low ({low}) must be below high ({high})')
        if lowest is not None and low < lowest:
            raise CampaignError(f'{path}: key {key}: low must be at least {lowest}, got {low}')
        if key == 'discount' and high > 1:
            raise CampaignError(f'{path}: key discount: high must be at most 1, got {high}')
        if value.get('log') and low <= 0:
            raise CampaignError(f'{path}: key {key}: a log range needs low > 0, got {low}')
        space.append(Param(key, float(low), float(high), is_int, bool(value.get('log', False))))
    return space
OBJECTIVES = ('explored_ratio', 'success_rate')
SAMPLERS = ('tpe', 'nsga2')
MAX_FAILED_TRIALS_IN_A_ROW = 3


def objective_value(rows: Sequence[Dict[str, Any]], objective: str) -> float:
    """Mean exploredRatio, or the success rate, of a trial's result rows."""
    if not rows:
        raise CampaignError('a trial produced no results')
    if objective == 'success_rate':
        return sum(1.0 for r in rows if r['exploredArea'] == 100) / len(rows)
    return sum(r['targetFound'] * r['exploredArea'] / r['actionsTotal'] if r['actionsTotal'] else 0.0
               for r in rows) / len(rows)


def rounded(params: Dict[str, float], space: Sequence[Param]) -> Dict[str, float]:
    """Trial values as they go into a configuration: integers whole, discounts to 4 and others to 3 decimals."""
    kinds = {p.key: p for p in space}
    out = {}
    for key, value in params.items():
        param = kinds.get(key)
        if (param is not None and param.integer) or SEARCHABLE.get(key, (False,))[0]:
            out[key] = int(round(value))
        else:
            out[key] = round(float(value), 4 if key == 'discount' else 3)
    return out


def config_document(config, name: str, params: Dict[str, float], notes: str) -> Dict[str, Any]:
    """A YAML-ready mapping in the planner's configuration schema: a base MissionConfig with ``params`` (keys of
    ``SEARCHABLE``: ``discount``, ``max_depth``, ``rewards.<name>``, ``solver.<name>``) replaced."""
    unknown = [key for key in params if key not in SEARCHABLE]
    if unknown:
        raise CampaignError(f'cannot set {", ".join(unknown)} in a configuration (known: {", ".join(SEARCHABLE)})')
    rewards = {key: float(getattr(config.rewards, key)) for key in REWARD_KEYS}
    solver = dataclasses.asdict(config.solver)
    document: Dict[str, Any] = {
        'name': name,
        'policy': config.policy,
        'discount': float(config.discount),
        'n_steps': int(config.n_steps),
        'max_depth': int(config.max_depth),
        'max_run_time_s': [float(t) for t in config.max_run_time_s],
    }
    for key, value in params.items():
        section, _, field = key.partition('.')
        if section == 'rewards':
            rewards[field] = float(value)
        elif section == 'solver':
            solver[field] = value
        else:
            document[key] = value
    if config.map_name:
        document['map'] = config.map_name
    document['rewards'] = rewards
    document['solver'] = solver
    if config.legacy:
        document['legacy'] = dict(config.legacy)
    document['notes'] = notes
    return document


def write_config(document: Dict[str, Any], path: Path) -> Path:
    """Write the YAML atomically after checking the planner loads it (so ``run`` accepts it)."""
    from uav4pe_mission_planner.config import ConfigError, load_config
    path = Path(path)
    text = yaml.safe_dump(document, sort_keys=False, default_flow_style=None)
    probe = path.with_name(f'.{path.stem}.check.yaml')
    path.parent.mkdir(parents=True, exist_ok=True)
    probe.write_text(text, encoding='utf-8')
    try:
        load_config(probe)
    except ConfigError as exc:  # a bug here, not bad user input: say so plainly
        raise CampaignError(f'generated configuration does not load: {exc}')
    finally:
        probe.unlink()
    write_text(path, text)
    return path


@dataclasses.dataclass
class SearchSettings:
    base_conf: str
    maps: List[str]
    runs: int
    trials: int
    objective: str
    study_db: Path
    study_name: str
    work_dir: Path
    best_out: Path
    best_name: str
    seed: int
    max_run_time_s: Optional[float]
    sampler: str = 'tpe'
    mode: str = 'sim'
    navigation: str = campaign.DEFAULT_NAVIGATION
    vision: bool = False
    space: Optional[List[Param]] = None   # None: SEARCH_SPACE


def _sampler(name: str, seed: int):
    import optuna
    if name == 'tpe':
        return optuna.samplers.TPESampler(seed=seed)
    if name == 'nsga2':
        return optuna.samplers.NSGAIISampler(seed=seed)
    raise CampaignError(f'--sampler {name!r}: expected one of {", ".join(SAMPLERS)}')


SQLITE_HEADER = b'SQLite format 3\x00'


def _check_study_db(path: Path) -> None:
    """An existing study file must be an SQLite database (Optuna would otherwise fail deep inside SQLAlchemy)."""
    if not path.exists():
        return
    if not path.is_file():
        raise CampaignError(f'--study-db {path}: is not a file')
    try:
        with open(path, 'rb') as handle:
            header = handle.read(len(SQLITE_HEADER))
    except OSError as exc:
        raise CampaignError(f'--study-db {path}: cannot read it: {exc.strerror}')
    if header and header != SQLITE_HEADER:
        raise CampaignError(f'--study-db {path}: not an SQLite database (give a new file name, or the study file '
                            f'an earlier search wrote)')


def run_search(settings: SearchSettings, make_backend: Callable[[], Any],
               on_trial: Callable[[int, int, float, Optional[float]], None] = lambda *a: None,
               now: Callable[[], datetime.datetime] = datetime.datetime.now):
    """Run trials until the study holds ``settings.trials`` completed ones; write the best configuration."""
    import optuna
    from optuna.trial import TrialState
    if settings.objective not in OBJECTIVES:
        raise CampaignError(f'--objective {settings.objective!r}: expected one of {", ".join(OBJECTIVES)}')
    if settings.trials < 1 or settings.runs < 1:
        raise CampaignError('--trials and --runs must be at least 1')
    campaign.mode_spec(settings.mode)
    base_config, _ = campaign.resolve_conf(settings.base_conf)
    maps = campaign.resolve_maps(settings.maps)
    campaign.resolve_navigation(settings.navigation)   # checked once, before any trial
    navigation = str(settings.navigation)
    space = settings.space if settings.space is not None else default_space()
    optuna.logging.set_verbosity(optuna.logging.WARNING)
    _check_study_db(settings.study_db)
    settings.study_db.parent.mkdir(parents=True, exist_ok=True)
    try:
        study = optuna.create_study(storage=f'sqlite:///{settings.study_db}', study_name=settings.study_name,
                                    direction='maximize', load_if_exists=True,
                                    sampler=_sampler(settings.sampler, settings.seed))
    except Exception as exc:  # SQLAlchemy and Optuna errors of a database that is not a study (or is damaged)
        raise CampaignError(f'{settings.study_db}: cannot open it as an Optuna study: '
                            f'{str(exc).splitlines()[0] if str(exc) else type(exc).__name__}')
    recorded = study.user_attrs.get('setup')
    setup = {'base_conf': base_config.name, 'maps': maps, 'runs': settings.runs, 'objective': settings.objective,
             'seed': settings.seed, 'max_run_time_s': settings.max_run_time_s, 'navigation': navigation,
             'vision': bool(settings.vision), 'space': [p.describe() for p in space]}
    if recorded is None:
        study.set_user_attr('setup', setup)
    elif recorded != setup:
        raise CampaignError(f'{settings.study_db}: study {settings.study_name!r} was set up as {json.dumps(recorded)}; '
                            f'use the same options or another --study-name')
    for trial in study.get_trials(deepcopy=False, states=(TrialState.RUNNING,)):
        study._storage.set_trial_state_values(trial._trial_id, TrialState.FAIL)  # cut off by an interruption
    # a continued study must not replay the random start-up samples of the first session
    study.sampler = _sampler(settings.sampler, settings.seed + len(study.trials))

    def completed() -> int:
        return len(study.get_trials(deepcopy=False, states=(TrialState.COMPLETE,)))

    backend = make_backend()
    failures_in_a_row = 0
    try:
        while completed() < settings.trials:
            trial = study.ask()
            values = rounded({param.key: param.suggest(trial) for param in space}, space)
            name = f'{settings.best_name}-trial{trial.number}'
            trial_dir = settings.work_dir / f'trial-{trial.number:04d}'
            conf_path = write_config(config_document(base_config, name, values,
                                                     f'search trial {trial.number} from {base_config.name}'),
                                     trial_dir / f'{name}.yaml')
            manifest = campaign.plan_campaign(trial_dir, [str(conf_path)], settings.maps, settings.runs,
                                              settings.mode, settings.seed, settings.max_run_time_s, now(),
                                              seed_name=settings.study_name, navigation=settings.navigation,
                                              vision=settings.vision)
            progress = campaign.run_campaign(manifest, backend, close_when_done=False)
            if progress.failed:
                study.tell(trial, state=TrialState.FAIL)
                failures_in_a_row += 1
                if failures_in_a_row >= MAX_FAILED_TRIALS_IN_A_ROW:
                    raise CampaignError(f'{failures_in_a_row} trials in a row had failed runs (last: '
                                        f'{progress.errors[0]}); stopping the search')
                continue
            failures_in_a_row = 0
            value = objective_value(list(campaign.result_rows(trial_dir)), settings.objective)
            study.tell(trial, value)
            on_trial(completed(), settings.trials, value, study.best_value)
    finally:
        backend.close()
    best = study.best_trial
    params = best.params
    document = config_document(
        base_config, settings.best_name, rounded(params, space),
        f'best of {completed()} search trials (study {settings.study_name!r}, trial {best.number}) from '
        f'{base_config.name} on {", ".join(maps)}, {settings.runs} runs per map, navigation {navigation}, vision '
        f'{"on" if settings.vision else "off"}; {settings.objective} = {best.value:.4f}')
    write_config(document, settings.best_out)
    return study


# ------------------------------------------------------------------------------------------------ CLI

def add_search_parser(sub) -> None:
    p = sub.add_parser('search', help='tune rewards, discount and solver settings with Optuna; writes the best '
                                      'configuration')
    p.add_argument('--base', default='conf7.1', help='configuration to start from (name or file; default conf7.1)')
    p.add_argument('--maps', nargs='+', default=['all'], help="maps to evaluate on: names, .map files or all "
                   "(default all)")
    p.add_argument('--space', metavar='FILE', help='search space YAML (default: the discount and the six rewards; '
                   'also max_depth, solver.tree_queries, solver.exploration_constant)')
    p.add_argument('--navigation', default='navigation', metavar='PRESET|FILE',
                   help='navigation settings of every trial (preset or YAML file; default navigation)')
    p.add_argument('--vision', action='store_true', help='the camera and vision detector find the target')
    p.add_argument('--runs', type=positive_int, default=2, help='runs per map and trial (default 2)')
    p.add_argument('--trials', type=positive_int, default=30,
                   help='completed trials the study should hold (default 30)')
    p.add_argument('--objective', default='explored_ratio', choices=OBJECTIVES)
    p.add_argument('--sampler', default='tpe', choices=SAMPLERS, help='Optuna sampler (TPE or genetic NSGA-II)')
    p.add_argument('--study-db', default='search/study.db', help='SQLite file of the study (default search/study.db)')
    p.add_argument('--study-name', default='uav4pe-search')
    p.add_argument('--name', default='conf-search-best', help='name of the best configuration')
    p.add_argument('--out', help='best configuration YAML (default: <name>.yaml beside the study)')
    p.add_argument('--max-run-time', type=positive_seconds, metavar='S',
                   help="mission seconds per run (default: the base configuration's longest)")
    p.add_argument('--seed', type=non_negative_int, default=0,
                   help='sampler seed and base seed of every trial campaign')
    p.add_argument('--workers', type=positive_int, help='local worker processes (default: the number of CPUs)')
    p.add_argument('--scheduler', metavar='tcp://HOST:PORT', help='run the trials on this Dask scheduler')
    p.add_argument('--mode', default='sim', help='how trials run (as for run; default sim)')
    p.add_argument('--quiet', action='store_true')
    p.set_defaults(func=cmd_search)


def cmd_search(args: argparse.Namespace) -> int:
    from tqdm import tqdm

    study_db = check_output_file(args.study_db, '--study-db')
    if args.out:
        check_output_file(args.out)
    settings = SearchSettings(
        base_conf=args.base, maps=args.maps, runs=args.runs, trials=args.trials, objective=args.objective,
        study_db=study_db, study_name=args.study_name, work_dir=study_db.parent / f'{args.study_name}-trials',
        best_out=Path(args.out) if args.out else study_db.parent / f'{args.name}.yaml', best_name=args.name,
        seed=args.seed, max_run_time_s=args.max_run_time, sampler=args.sampler, mode=args.mode,
        navigation=args.navigation, vision=args.vision,
        space=load_search_space(Path(args.space)) if args.space else None)
    bar = tqdm(total=args.trials, desc='trials', unit=' trials', file=sys.stderr, disable=args.quiet)

    def on_trial(done: int, total: int, value: float, best: Optional[float]) -> None:
        bar.n = done
        bar.set_postfix_str(f'last {value:.4f}, best {best:.4f}' if best is not None and math.isfinite(best)
                            else f'last {value:.4f}')

    try:
        study = run_search(settings, lambda: backends.make_backend(args.workers, args.scheduler), on_trial)
    except KeyboardInterrupt:
        bar.close()
        print(f'interrupted; the study is kept in {study_db}: run the same command to continue', file=sys.stderr)
        return 130
    bar.close()
    best = study.best_trial
    print(f'best trial {best.number}: {settings.objective} = {best.value:.4f} with '
          + ', '.join(f'{k} {v:g}' for k, v in best.params.items()))
    print(f'best configuration -> {settings.best_out} (use: uav4pe-experiments run --conf {settings.best_out})')
    return 0
