"""Configuration search (the paper's future work): rewards and discount tuned with Optuna.

Each trial takes a base configuration, replaces the six rewards and the discount factor with the sampler's values,
and runs a small campaign (the trial configuration x the chosen maps x ``runs``) through the same backends as
``run`` (process pool or Dask). The objective is the mean exploredRatio (targetFound x exploredArea /
actionsTotal) over all runs, or the success rate (share of runs that explored 100 %). Every trial uses the same
base seed, so trials are compared on the same random streams (common random numbers).

The study lives in SQLite (``--study-db``): run the same command again to continue an interrupted study (trials
that were cut off are marked failed and sampled anew) or with a larger ``--trials`` to extend it. The best
configuration is written as a YAML file that ``uav4pe-experiments run --conf FILE`` accepts (it is loaded back
with the planner's ``load_config`` before being put in place).

Search space (``SEARCH_SPACE``; ranges cover every value of the paper's Tables A1/A2):
discount 0.1..0.99, inspecting 0..50, exploring 0..100, landed -20..5, landing -20..0, hovering -20..0,
illegal_move_penalty -100..0.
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

from uav4pe_experiments import backends, campaign
from uav4pe_experiments.campaign import CampaignError
from uav4pe_experiments.files import write_text

SEARCH_SPACE: Dict[str, Tuple[float, float]] = {
    'discount': (0.1, 0.99),
    'inspecting': (0.0, 50.0),
    'exploring': (0.0, 100.0),
    'landed': (-20.0, 5.0),
    'landing': (-20.0, 0.0),
    'hovering': (-20.0, 0.0),
    'illegal_move_penalty': (-100.0, 0.0),
}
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


def config_document(config, name: str, discount: float, rewards: Dict[str, float], notes: str) -> Dict[str, Any]:
    """A YAML-ready mapping in the planner's configuration schema, from a base MissionConfig with changes."""
    document: Dict[str, Any] = {
        'name': name,
        'policy': config.policy,
        'discount': float(discount),
        'n_steps': int(config.n_steps),
        'max_depth': int(config.max_depth),
        'max_run_time_s': [float(t) for t in config.max_run_time_s],
    }
    if config.map_name:
        document['map'] = config.map_name
    document['rewards'] = {key: float(value) for key, value in rewards.items()}
    document['solver'] = dataclasses.asdict(config.solver)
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


def _sampler(name: str, seed: int):
    import optuna
    if name == 'tpe':
        return optuna.samplers.TPESampler(seed=seed)
    if name == 'nsga2':
        return optuna.samplers.NSGAIISampler(seed=seed)
    raise CampaignError(f'--sampler {name!r}: expected one of {", ".join(SAMPLERS)}')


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
    optuna.logging.set_verbosity(optuna.logging.WARNING)
    settings.study_db.parent.mkdir(parents=True, exist_ok=True)
    study = optuna.create_study(storage=f'sqlite:///{settings.study_db}', study_name=settings.study_name,
                                direction='maximize', load_if_exists=True,
                                sampler=_sampler(settings.sampler, settings.seed))
    recorded = study.user_attrs.get('setup')
    setup = {'base_conf': base_config.name, 'maps': maps, 'runs': settings.runs, 'objective': settings.objective,
             'seed': settings.seed, 'max_run_time_s': settings.max_run_time_s}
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
            values = {key: trial.suggest_float(key, low, high) for key, (low, high) in SEARCH_SPACE.items()}
            name = f'{settings.best_name}-trial{trial.number}'
            rewards = {k: round(v, 3) for k, v in values.items() if k != 'discount'}
            discount = round(values['discount'], 4)
            trial_dir = settings.work_dir / f'trial-{trial.number:04d}'
            conf_path = write_config(config_document(base_config, name, discount, rewards,
                                                     f'search trial {trial.number} from {base_config.name}'),
                                     trial_dir / f'{name}.yaml')
            manifest = campaign.plan_campaign(trial_dir, [str(conf_path)], maps, settings.runs, settings.mode, settings.seed,
                                              settings.max_run_time_s, now(), seed_name=settings.study_name)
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
        base_config, settings.best_name, round(params['discount'], 4),
        {k: round(v, 3) for k, v in params.items() if k != 'discount'},
        f'best of {completed()} search trials (study {settings.study_name!r}, trial {best.number}) from '
        f'{base_config.name} on {", ".join(maps)}, {settings.runs} runs per map; {settings.objective} = '
        f'{best.value:.4f}')
    write_config(document, settings.best_out)
    return study


# ------------------------------------------------------------------------------------------------ CLI

def add_search_parser(sub) -> None:
    p = sub.add_parser('search', help='tune rewards and discount with Optuna; writes the best configuration')
    p.add_argument('--base', default='conf7.1', help='configuration to start from (name or file; default conf7.1)')
    p.add_argument('--maps', nargs='+', default=['all'], help="maps to evaluate on (default all)")
    p.add_argument('--runs', type=int, default=2, help='runs per map and trial (default 2)')
    p.add_argument('--trials', type=int, default=30, help='completed trials the study should hold (default 30)')
    p.add_argument('--objective', default='explored_ratio', choices=OBJECTIVES)
    p.add_argument('--sampler', default='tpe', choices=SAMPLERS, help='Optuna sampler (TPE or genetic NSGA-II)')
    p.add_argument('--study-db', default='search/study.db', help='SQLite file of the study (default search/study.db)')
    p.add_argument('--study-name', default='uav4pe-search')
    p.add_argument('--name', default='conf-search-best', help='name of the best configuration')
    p.add_argument('--out', help='best configuration YAML (default: <name>.yaml beside the study)')
    p.add_argument('--max-run-time', type=float, metavar='S', help='mission seconds per run (default: the base '
                   "configuration's longest)")
    p.add_argument('--seed', type=int, default=0, help='sampler seed and base seed of every trial campaign')
    p.add_argument('--workers', type=int, help='local worker processes (default: the number of CPUs)')
    p.add_argument('--scheduler', metavar='tcp://HOST:PORT', help='run the trials on this Dask scheduler')
    p.add_argument('--mode', default='sim', help='how trials run (as for run; default sim)')
    p.add_argument('--quiet', action='store_true')
    p.set_defaults(func=cmd_search)


def cmd_search(args: argparse.Namespace) -> int:
    from tqdm import tqdm

    study_db = Path(args.study_db)
    settings = SearchSettings(
        base_conf=args.base, maps=args.maps, runs=args.runs, trials=args.trials, objective=args.objective,
        study_db=study_db, study_name=args.study_name, work_dir=study_db.parent / f'{args.study_name}-trials',
        best_out=Path(args.out) if args.out else study_db.parent / f'{args.name}.yaml', best_name=args.name,
        seed=args.seed, max_run_time_s=args.max_run_time, sampler=args.sampler, mode=args.mode)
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
          + ', '.join(f'{k} {v:.3f}' for k, v in best.params.items()))
    print(f'best configuration -> {settings.best_out} (use: uav4pe-experiments run --conf {settings.best_out})')
    return 0
