"""Mission success of campaigns side by side, with 95 % confidence intervals (formulation against formulation).

    python -m uav4pe_experiments.mission_success DATA [DATA ...] [--by-map] [--out comparison.md]

A run is a *success* when the map was fully explored, the target found, and there was no unsafe event and no
emergency landing (the planner README's campaign criterion, stricter than the paper's 100 % explored). Every
``*_result.json`` below the given campaign data folders is read (``uav4pe-experiments run`` writes them); runs are
grouped by configuration (and map with ``--by-map``). Per group: runs, successes, the success rate with its Wilson
95 % interval, runs that explored everything, that found the target, with an emergency landing, with an unsafe
event, emergency landings in all, and the mean mission time. For each pair of configurations the success rates
and the shares of runs with an emergency landing are compared with Fisher's exact test (two-sided), and the
ratio of success rates is stated. Bad input: one line naming the folder or file, exit status 2, nothing written.
"""
from __future__ import annotations

import argparse
import itertools
import json
import math
import sys
from dataclasses import dataclass, field
from pathlib import Path
from typing import Dict, Iterable, List, Optional, Sequence, Tuple

from uav4pe_experiments.errors import InputError
from uav4pe_experiments.extract import RESULT_SUFFIX
from uav4pe_experiments.files import write_text

Z_95 = 1.959963984540054


def wilson_interval(successes: int, runs: int, z: float = Z_95) -> Tuple[float, float]:
    """The Wilson score interval of a binomial proportion (95 % by default); (0, 1) for no runs."""
    if runs == 0:
        return 0.0, 1.0
    p = successes / runs
    denominator = 1.0 + z * z / runs
    centre = (p + z * z / (2 * runs)) / denominator
    half = z * math.sqrt(p * (1 - p) / runs + z * z / (4 * runs * runs)) / denominator
    return max(0.0, centre - half), min(1.0, centre + half)


def fisher_exact_p(a_yes: int, a_runs: int, b_yes: int, b_runs: int) -> float:
    """Two-sided p-value of Fisher's exact test for the 2x2 table of two groups' yes/no counts."""
    from scipy.stats import fisher_exact
    return float(fisher_exact([[a_yes, a_runs - a_yes], [b_yes, b_runs - b_yes]], alternative="two-sided")[1])


def is_success(mission: Dict) -> bool:
    return bool(mission["fullyExplored"]) and bool(mission["targetFound"]) and int(mission["unsafeEvents"]) == 0 \
        and int(mission["emergencyLandings"]) == 0


@dataclass
class Group:
    """The counts of one configuration (and map)."""
    runs: int = 0
    successes: int = 0
    explored: int = 0
    target: int = 0
    with_emergency: int = 0
    with_unsafe: int = 0
    emergency_landings: int = 0
    mission_time_s: List[float] = field(default_factory=list)

    def add(self, mission: Dict) -> None:
        self.runs += 1
        self.successes += is_success(mission)
        self.explored += bool(mission["fullyExplored"])
        self.target += bool(mission["targetFound"])
        self.with_emergency += int(mission["emergencyLandings"]) > 0
        self.with_unsafe += int(mission["unsafeEvents"]) > 0
        self.emergency_landings += int(mission["emergencyLandings"])
        self.mission_time_s.append(float(mission["missionTime_s"]))

    @property
    def rate(self) -> float:
        return self.successes / self.runs if self.runs else 0.0


def read_missions(folders: Iterable[Path]) -> Iterable[Tuple[Path, Dict]]:
    """(result file, mission record) of every run below the folders."""
    for folder in folders:
        folder = Path(folder)
        if not folder.is_dir():
            raise InputError(f'{folder}: not a folder')
        paths = sorted(folder.rglob('*' + RESULT_SUFFIX))
        if not paths:
            raise InputError(f'{folder}: not a campaign data folder (no *{RESULT_SUFFIX} files below it)')
        for path in paths:
            try:
                mission = json.loads(path.read_text(encoding='utf-8'))['mission']
                for key in ('conf', 'map', 'fullyExplored', 'targetFound', 'unsafeEvents', 'emergencyLandings',
                            'missionTime_s'):
                    mission[key]
            except json.JSONDecodeError as exc:
                raise InputError(f'{path}:{exc.lineno}: invalid JSON: {exc.msg}')
            except (KeyError, TypeError) as exc:
                raise InputError(f'{path}: result file lacks key {exc} (mission.{exc.args[0] if exc.args else ""})')
            yield path, mission


def group_missions(missions: Iterable[Tuple[Path, Dict]], by_map: bool) -> Dict[Tuple[str, ...], Group]:
    groups: Dict[Tuple[str, ...], Group] = {}
    for _path, mission in missions:
        key = (str(mission['conf']), str(mission['map'])) if by_map else (str(mission['conf']),)
        groups.setdefault(key, Group()).add(mission)
    return dict(sorted(groups.items()))


def _pct(value: float) -> str:
    return f'{100.0 * value:.1f} %'


def _interval(successes: int, runs: int) -> str:
    low, high = wilson_interval(successes, runs)
    return f'[{100.0 * low:.1f}, {100.0 * high:.1f}] %'


def report(groups: Dict[Tuple[str, ...], Group], sources: Sequence[str], by_map: bool) -> str:
    heading = '| configuration | ' + ('map | ' if by_map else '') + (
        'runs | successes | success rate | 95 % interval | fully explored | target found | runs with an emergency '
        'landing | runs with an unsafe event | emergency landings | mean mission time |')
    rule = '|' + '---|' * (heading.count('|') - 1)
    lines = ['# Mission success side by side', '',
             'Success: the map fully explored, the target found, no unsafe event and no emergency landing. '
             'Intervals: Wilson 95 %.', '', 'Data: ' + ', '.join(f'`{s}`' for s in sources), '', heading, rule]
    for key, g in groups.items():
        mean_time = sum(g.mission_time_s) / g.runs
        lines.append('| ' + ' | '.join(key) + f' | {g.runs} | {g.successes} | {_pct(g.rate)} | '
                     f'{_interval(g.successes, g.runs)} | {g.explored} | {g.target} | {g.with_emergency} | '
                     f'{g.with_unsafe} | {g.emergency_landings} | {mean_time:.0f} s |')
    totals: Dict[str, Group] = {}
    for key, g in groups.items():
        total = totals.setdefault(key[0], Group())
        for name in ('runs', 'successes', 'explored', 'target', 'with_emergency', 'with_unsafe', 'emergency_landings'):
            setattr(total, name, getattr(total, name) + getattr(g, name))
    if len(totals) > 1:
        lines += ['', '## Pairs of configurations (all maps)', '']
        for (a_name, a), (b_name, b) in itertools.combinations(totals.items(), 2):
            ratio = 'n/a (no success of ' + a_name + ')' if a.successes == 0 else f'{b.rate / a.rate:.2f}'
            lines.append(
                f'- {b_name} vs {a_name}: success {_pct(b.rate)} {_interval(b.successes, b.runs)} vs '
                f'{_pct(a.rate)} {_interval(a.successes, a.runs)} (ratio {ratio}; Fisher exact p = '
                f'{fisher_exact_p(b.successes, b.runs, a.successes, a.runs):.2g}); runs with an emergency landing '
                f'{b.with_emergency} of {b.runs} vs {a.with_emergency} of {a.runs} (p = '
                f'{fisher_exact_p(b.with_emergency, b.runs, a.with_emergency, a.runs):.2g}); runs with an unsafe '
                f'event {b.with_unsafe} vs {a.with_unsafe}.')
    return '\n'.join(lines) + '\n'


def main(argv: Optional[Sequence[str]] = None) -> int:
    parser = argparse.ArgumentParser(prog='python -m uav4pe_experiments.mission_success',
                                     description=__doc__.split('\n')[0])
    parser.add_argument('data', nargs='+', help='campaign data folders (the --out of uav4pe-experiments run)')
    parser.add_argument('--by-map', action='store_true', help='one row per configuration and map')
    parser.add_argument('--out', help='also write the Markdown report to this file')
    args = parser.parse_args(argv)
    try:
        groups = group_missions(read_missions(Path(d) for d in args.data), args.by_map)
    except InputError as exc:
        print(f'mission_success: error: {exc}', file=sys.stderr)
        return 2
    text = report(groups, args.data, args.by_map)
    print(text, end='')
    if args.out:
        write_text(Path(args.out), text)
    return 0


if __name__ == '__main__':
    sys.exit(main())
