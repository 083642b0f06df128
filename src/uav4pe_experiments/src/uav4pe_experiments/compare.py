"""Studies: two or more campaigns (or results CSVs) compared per configuration, map and type, like with like.

Each input is a *side* (a campaign data folder, a results CSV, or the 2022 data). The first side is the
reference; every other side is compared with it, group by group:

* groups are (conf, map, type) by default (``by``; also pooled over maps), and always split by run length
  (``maxRunTime``): runs are only ever compared with runs of the same length. The 2022 data mix 360, 600 and
  720 s runs, and the run length drives the action count (one decision every 10 s), so pooling them would report a
  run-length effect as a planner effect. Rows whose run length is unknown (the 2022 folders before 18 Sep 2022, the
  real flights) are left out of every test and counted in the report;
* rates (success = 100 % explored, partial success = target found with less than 100 % explored, runs with an
  emergency landing, runs with an unsafe event) get a Wilson score 95 % interval and Fisher's exact test
  (two-sided) of the difference;
* counts and amounts (explored area, total actions, flight time) get the mean with a Student-t 95 % interval and
  the Mann-Whitney U test (two-sided) of the difference;
* the p-values of one table are also given Holm-adjusted (family: every test in the table), and a difference is
  called significant when the adjusted p is below 0.05.

A metric a side cannot measure (the 2022 CSVs hold no flight times, emergency landings or unsafe events) is n/a
for that side and not tested. The 2022 data, when it is a side, drop their exploredArea = 0 rows (the paper's
filter: runs where the tooling failed before take-off); a new campaign keeps every run.

Outputs (``comparison_report``): ``comparison.md`` and ``comparison.html`` (the same, self-contained),
``summary_by_<groups>.csv`` (n, value and interval per side), ``tests_by_<groups>.csv`` (difference, test,
statistic, p and Holm-adjusted p) and one figure per metric (bars with 95 % intervals for rates and means of
every group, zero-height bars marked n=0 where a side has no runs; box plots of the distributions, a single run
drawn as a point).
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Dict, List, Optional, Sequence, Tuple

import numpy as np
import pandas as pd
from scipy import stats

from uav4pe_experiments import analyze, mission_success, report
from uav4pe_experiments.errors import InputError
from uav4pe_experiments.files import write_text

CONFIDENCE = 0.95
ALPHA = 0.05
DEFAULT_BY = ('conf', 'map', 'type')
GROUP_COLUMNS = ('conf', 'map', 'type', 'mode', 'navigation', 'vision', 'mapFile')


@dataclass(frozen=True)
class Metric:
    name: str
    label: str
    kind: str      # 'rate' (Fisher's exact test) or 'amount' (Mann-Whitney U)
    unit: str = ''


METRICS: Tuple[Metric, ...] = (
    Metric('success', 'success (100 % explored)', 'rate'),
    Metric('partial', 'partial success (target found, < 100 %)', 'rate'),
    Metric('exploredArea', 'explored area', 'amount', '%'),
    Metric('actionsTotal', 'actions', 'amount'),
    Metric('flightTime', 'flight time', 'amount', 's'),
    Metric('emergency', 'runs with an emergency landing', 'rate'),
    Metric('unsafe', 'runs with an unsafe event (unsafe landing or over a boundary)', 'rate'),
)
METRIC_BY_NAME = {metric.name: metric for metric in METRICS}
TESTS = {'rate': "Fisher's exact test, two-sided", 'amount': 'Mann-Whitney U test, two-sided'}


class StudyError(InputError):
    """Inputs that cannot be compared (the message says which and why)."""


@dataclass
class Side:
    label: str
    data: pd.DataFrame
    sources: List[str]


# ------------------------------------------------------------------------------------------------ statistics

def wilson_interval(successes: int, n: int, confidence: float = CONFIDENCE) -> Tuple[float, float]:
    """Wilson score interval of a binomial proportion (``mission_success.wilson_interval``); NaN for n = 0, where
    a study has nothing to show."""
    if n <= 0:
        return (math.nan, math.nan)
    return mission_success.wilson_interval(successes, n, float(stats.norm.ppf(0.5 + confidence / 2)))


def mean_interval(values: Sequence[float], confidence: float = CONFIDENCE) -> Tuple[float, float]:
    """Student-t interval of the mean (NaN for fewer than two values; a point when all values are equal)."""
    values = np.asarray(values, dtype=float)
    n = len(values)
    if n < 2:
        return (math.nan, math.nan)
    mean = float(values.mean())
    half = float(stats.t.ppf(0.5 + confidence / 2, n - 1) * values.std(ddof=1) / math.sqrt(n))
    return (mean - half, mean + half)


def fisher_test(k1: int, n1: int, k2: int, n2: int) -> Tuple[float, float]:
    """(sample odds ratio, two-sided p of Fisher's exact test, ``mission_success.fisher_exact_p``) of two
    proportions; the odds ratio is inf or NaN where a cell of the 2x2 table is 0."""
    with np.errstate(divide='ignore', invalid='ignore'):
        odds = np.float64(k1 * (n2 - k2)) / np.float64((n1 - k1) * k2)
    return float(odds), mission_success.fisher_exact_p(k1, n1, k2, n2)


def mann_whitney_test(a: Sequence[float], b: Sequence[float]) -> Tuple[float, float]:
    """(U of the first sample, two-sided p) of the Mann-Whitney U test; p = 1 when both samples are one value."""
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    if len(np.unique(np.concatenate([a, b]))) == 1:
        return (len(a) * len(b) / 2.0, 1.0)
    result = stats.mannwhitneyu(a, b, alternative='two-sided')
    return float(result.statistic), float(result.pvalue)


def holm_adjust(p_values: Sequence[float]) -> List[float]:
    """Holm-Bonferroni adjusted p-values (NaN entries stay NaN and do not count in the family)."""
    indexed = [(p, i) for i, p in enumerate(p_values) if not math.isnan(p)]
    indexed.sort()
    adjusted = [math.nan] * len(p_values)
    running = 0.0
    m = len(indexed)
    for rank, (p, i) in enumerate(indexed):
        running = max(running, min(1.0, (m - rank) * p))
        adjusted[i] = running
    return adjusted


# ------------------------------------------------------------------------------------------------ tables

def metric_values(data: pd.DataFrame, metric: Metric) -> pd.Series:
    """The per-run values of a metric (0/1 for rates); NaN where the run does not have it."""
    if metric.name == 'success':
        return (data['exploredArea'] == 100).astype(float)
    if metric.name == 'partial':
        return ((data['targetFound'] == 1) & (data['exploredArea'] < 100)).astype(float)
    if metric.name == 'emergency':
        return (data['emergencyLandings'] > 0).astype(float).where(data['emergencyLandings'].notna())
    if metric.name == 'unsafe':
        return (data['unsafeEvents'] > 0).astype(float).where(data['unsafeEvents'].notna())
    return pd.to_numeric(data[metric.name], errors='coerce').astype(float)


def _describe(values: np.ndarray, metric: Metric) -> Dict[str, float]:
    n = len(values)
    if metric.kind == 'rate':
        k = int(values.sum())
        low, high = wilson_interval(k, n)
        return {'n': n, 'count': k, 'value': k / n if n else math.nan, 'ci_low': low, 'ci_high': high}
    low, high = mean_interval(values)
    return {'n': n, 'count': math.nan, 'value': float(values.mean()) if n else math.nan, 'ci_low': low,
            'ci_high': high}


def _group_key(by: Sequence[str]) -> List[str]:
    return list(by) + ['maxRunTime']


def study_tables(sides: Sequence[Side], by: Sequence[str] = DEFAULT_BY,
                 metrics: Sequence[Metric] = METRICS) -> Tuple[pd.DataFrame, pd.DataFrame]:
    """(summary, tests) of the sides per group of ``by`` and run length.

    summary: one row per (group, run length, side, metric) with n, count (rates), value and the 95 % interval, for
    the groups that a side other than the reference ran.
    tests: one row per (group, run length, metric, side other than the reference) where both sides have runs of
    that metric: difference (side minus reference), test, statistic, p and Holm-adjusted p.
    """
    if len(sides) < 2:
        raise StudyError('a study needs at least two sides (campaigns, CSVs or the 2022 data)')
    keys = _group_key(by)
    summary_rows, test_rows = [], []
    values: Dict[Tuple, Dict[str, Dict[str, np.ndarray]]] = {}
    for side in sides:
        known = side.data[side.data['maxRunTime'].notna()]
        for key, group in known.groupby(keys, sort=False):
            key = key if isinstance(key, tuple) else (key,)
            per_metric = values.setdefault(key, {})
            for metric in metrics:
                series = metric_values(group, metric).dropna().to_numpy()
                per_metric.setdefault(metric.name, {})[side.label] = series
    # the groups some side other than the reference ran: the reference is the yardstick, not the subject
    order = [key for key in _sorted_keys(list(values), by)
             if any(len(per_side.get(side.label, ())) for per_side in values[key].values() for side in sides[1:])]
    for key in order:
        for metric in metrics:
            per_side = values[key].get(metric.name, {})
            for side in sides:
                series = per_side.get(side.label, np.array([]))
                summary_rows.append(dict(zip(keys, key), side=side.label, metric=metric.name,
                                         **_describe(series, metric)))
            reference = per_side.get(sides[0].label, np.array([]))
            for side in sides[1:]:
                series = per_side.get(side.label, np.array([]))
                if not len(series) or not len(reference):
                    continue
                if metric.kind == 'rate':
                    statistic, p = fisher_test(int(series.sum()), len(series), int(reference.sum()), len(reference))
                else:
                    statistic, p = mann_whitney_test(series, reference)
                test_rows.append(dict(zip(keys, key), metric=metric.name, side=side.label,
                                      reference=sides[0].label, n=len(series), n_reference=len(reference),
                                      value=float(series.mean()), value_reference=float(reference.mean()),
                                      difference=float(series.mean() - reference.mean()),
                                      test=TESTS[metric.kind], statistic=statistic, p=p))
    summary = pd.DataFrame(summary_rows, columns=keys + ['side', 'metric', 'n', 'count', 'value', 'ci_low',
                                                         'ci_high'])
    tests = pd.DataFrame(test_rows, columns=keys + ['metric', 'side', 'reference', 'n', 'n_reference', 'value',
                                                    'value_reference', 'difference', 'test', 'statistic', 'p'])
    tests['p_holm'] = holm_adjust(list(tests['p'])) if len(tests) else []
    tests['significant'] = tests['p_holm'] < ALPHA
    return summary, tests


def _sorted_keys(keys: List[Tuple], by: Sequence[str]) -> List[Tuple]:
    conf_index = list(by).index('conf') if 'conf' in by else None
    conf_order = analyze.conf_sort_key({k[conf_index] for k in keys}) if conf_index is not None else []

    def sort_key(key: Tuple):
        parts = []
        for i, value in enumerate(key):
            if i == conf_index:
                parts.append((conf_order.index(value), ''))
            elif isinstance(value, (int, float)):
                parts.append((float(value), ''))
            else:
                parts.append((0, str(value)))
        return parts
    return sorted(keys, key=sort_key)


def unmatched(sides: Sequence[Side], by: Sequence[str] = DEFAULT_BY) -> List[str]:
    """Sentences about what is not compared: runs of unknown length, and groups whose sides ran other lengths."""
    lines = []
    for side in sides:
        unknown = side.data['maxRunTime'].isna()
        if unknown.any():
            lines.append(f'{side.label}: {int(unknown.sum())} of {len(side.data)} runs have no recorded run length '
                         f'and are left out of every comparison.')
    lengths: Dict[Tuple, Dict[str, List[float]]] = {}
    for side in sides:
        known = side.data[side.data['maxRunTime'].notna()]
        for key, group in known.groupby(list(by), sort=False):
            key = key if isinstance(key, tuple) else (key,)
            lengths.setdefault(key, {})[side.label] = sorted(group['maxRunTime'].unique())
    for key in _sorted_keys(list(lengths), by):
        per_side = lengths[key]
        reference = per_side.get(sides[0].label)
        for side in sides[1:]:
            theirs = per_side.get(side.label)
            if reference and theirs and not set(reference) & set(theirs):
                lines.append(f'{" ".join(map(str, key))}: not compared, the run lengths differ ({sides[0].label} '
                             f'{_seconds(reference)}, {side.label} {_seconds(theirs)}).')
    return lines


def _seconds(values: Sequence[float]) -> str:
    return ', '.join(f'{v:g} s' for v in values)


# ------------------------------------------------------------------------------------------------ text

def _format(metric: Metric, value: float) -> str:
    if value is None or (isinstance(value, float) and math.isnan(value)):
        return 'n/a'
    if metric.kind == 'rate':
        return f'{100 * value:.0f} %'
    return f'{value:.2f}'


def _interval(metric: Metric, row) -> str:
    if row['n'] == 0:
        return 'no runs'
    text = _format(metric, row['value'])
    if not math.isnan(row['ci_low']):
        if metric.kind == 'rate':
            text += f' [{100 * row["ci_low"]:.0f}, {100 * row["ci_high"]:.0f}]'
        else:
            text += f' [{row["ci_low"]:.2f}, {row["ci_high"]:.2f}]'
    return f'{text} (n={int(row["n"])})'


def _difference(metric: Metric, diff: float) -> str:
    return f'{100 * diff:+.0f} points' if metric.kind == 'rate' else f'{diff:+.2f}'


def _label(key: Sequence) -> str:
    parts = []
    for value in key:
        if isinstance(value, float):
            parts.append(f'{value:g} s')
        else:
            parts.append(str(value).replace('map-', ''))
    return ' '.join(parts)


def metric_table(summary: pd.DataFrame, tests: pd.DataFrame, metric: Metric, sides: Sequence[Side],
                 by: Sequence[str]) -> pd.DataFrame:
    """One row per group: each side's value with its interval, and per other side the difference and p."""
    keys = _group_key(by)
    rows = []
    chosen = summary[summary['metric'] == metric.name]
    for key, group in chosen.groupby(keys, sort=False):
        key = key if isinstance(key, tuple) else (key,)
        if not (group['n'] > 0).any():
            continue
        row = {'group': _label(key)}
        for side in sides:
            side_row = group[group['side'] == side.label].iloc[0]
            row[side.label] = _interval(metric, side_row)
        for side in sides[1:]:
            match = tests[(tests['metric'] == metric.name) & (tests['side'] == side.label)]
            for name, value in zip(keys, key):
                match = match[match[name] == value]
            if len(match):
                test = match.iloc[0]
                row[f'{side.label} - {sides[0].label}'] = _difference(metric, test['difference'])
                row[f'p ({side.label})'] = f'{test["p"]:.3g}'
                row[f'Holm p ({side.label})'] = f'{test["p_holm"]:.3g}' + (' *' if test['significant'] else '')
            else:
                row[f'{side.label} - {sides[0].label}'] = 'not tested'
                row[f'p ({side.label})'] = ''
                row[f'Holm p ({side.label})'] = ''
        rows.append(row)
    return pd.DataFrame(rows)


def statements(tests: pd.DataFrame, by: Sequence[str]) -> List[str]:
    """One sentence per significant difference (Holm-adjusted p < 0.05), with its test."""
    keys = _group_key(by)
    lines = []
    for _, test in tests[tests['significant']].iterrows():
        metric = METRIC_BY_NAME[test['metric']]
        lines.append(f'- {_label([test[k] for k in keys])}: {metric.label} {_format(metric, test["value"])} in '
                     f'{test["side"]} vs {_format(metric, test["value_reference"])} in {test["reference"]} '
                     f'({_difference(metric, test["difference"])}; {test["test"]}, p = {test["p"]:.3g}, '
                     f'Holm-adjusted {test["p_holm"]:.3g}).')
    return lines


# ------------------------------------------------------------------------------------------------ figures

def _plot_metric(summary: pd.DataFrame, sides: Sequence[Side], metric: Metric, by: Sequence[str],
                 path: Path) -> Path:
    """Bars of each side's value with its 95 % interval for every group (n=0 marked where a side has no run)."""
    import matplotlib.pyplot as plt
    keys = _group_key(by)
    chosen = summary[summary['metric'] == metric.name]
    groups = [k if isinstance(k, tuple) else (k,) for k, g in chosen.groupby(keys, sort=False) if (g['n'] > 0).any()]
    labels = [_label(k) for k in groups]
    width = 0.8 / len(sides)
    scale = 100.0 if metric.kind == 'rate' else 1.0
    figure, axis = plt.subplots(figsize=(min(20.0, max(6.0, 0.55 * len(groups) * len(sides))), 4.0))
    for s_index, side in enumerate(sides):
        xs, heights, low_err, high_err = [], [], [], []
        for g_index, key in enumerate(groups):
            row = chosen[(chosen['side'] == side.label)]
            for name, value in zip(keys, key):
                row = row[row[name] == value]
            row = row.iloc[0]
            x = g_index - 0.4 + width * (s_index + 0.5)
            xs.append(x)
            if row['n'] == 0:
                heights.append(0.0)
                low_err.append(0.0)
                high_err.append(0.0)
                axis.annotate('n=0', (x, 0), xytext=(0, 2), textcoords='offset points', ha='center', fontsize=6,
                              rotation=90, color='#777777')
                continue
            value = scale * row['value']
            heights.append(value)
            has_ci = not math.isnan(row['ci_low'])
            low_err.append(max(0.0, value - scale * row['ci_low']) if has_ci else 0.0)
            high_err.append(max(0.0, scale * row['ci_high'] - value) if has_ci else 0.0)
        axis.bar(xs, heights, width * 0.9, yerr=[low_err, high_err], capsize=2, label=side.label)
    axis.set_xticks(range(len(groups)))
    axis.set_xticklabels(labels, rotation=60, ha='right', fontsize=7)
    unit = '%' if metric.kind == 'rate' else metric.unit
    axis.set_ylabel(f'{metric.label}' + (f' ({unit})' if unit else ''), fontsize=8)
    axis.set_title(f'{metric.label}: value and 95 % interval per group', fontsize=9)
    axis.legend(fontsize=7)
    return report.save_figure(figure, path)


def _plot_distribution(summary: pd.DataFrame, sides: Sequence[Side], metric: Metric, by: Sequence[str],
                       path: Path) -> Optional[Path]:
    """Box plots of a metric per group (those of the summary) and side; one run is a point, a side without runs is
    marked n=0."""
    import matplotlib.pyplot as plt
    keys = _group_key(by)
    chosen = summary[summary['metric'] == metric.name]
    ordered = [_label(k if isinstance(k, tuple) else (k,)) for k, g in chosen.groupby(keys, sort=False)
               if (g['n'] > 0).any()]
    groups: Dict[str, Dict[str, List[float]]] = {}
    for side in sides:
        known = side.data[side.data['maxRunTime'].notna()]
        for key, group in known.groupby(keys, sort=False):
            label = _label(key if isinstance(key, tuple) else (key,))
            values = metric_values(group, metric).dropna().tolist()
            if values and label in ordered:
                groups.setdefault(label, {})[side.label] = values
    if not groups:
        return None
    figure, axis = plt.subplots(figsize=(min(20.0, max(6.0, 0.55 * len(ordered) * len(sides))), 4.0))
    report.grouped_distributions(axis, groups, ordered, [s.label for s in sides])
    axis.set_xticklabels(ordered, rotation=60, ha='right', fontsize=7)
    axis.set_ylabel(metric.label + (f' ({metric.unit})' if metric.unit else ''), fontsize=8)
    axis.set_title(f'{metric.label}: distribution per group (a diamond: a single run)', fontsize=9)
    return report.save_figure(figure, path)


# ------------------------------------------------------------------------------------------------ report

def check_by(by: Sequence[str]) -> List[str]:
    by = list(by)
    unknown = [name for name in by if name not in GROUP_COLUMNS]
    if unknown or not by:
        raise StudyError(f'--by {" ".join(by)}: group by some of {", ".join(GROUP_COLUMNS)}')
    return by


def comparison_report(sides: Sequence[Side], out_dir: Path, by: Sequence[str] = DEFAULT_BY) -> Path:
    """Write the study (see the module docstring) to ``out_dir``; returns the path of comparison.md."""
    out_dir = Path(out_dir)
    by = check_by(by)
    labels = [side.label for side in sides]
    if len(set(labels)) != len(labels):
        raise StudyError(f'two inputs have the same label ({", ".join(labels)}); give --labels')
    levels = [by] + ([[name for name in by if name != 'map']] if 'map' in by and len(by) > 1 else [])
    document = report.Document('UAV4PE study: ' + ' vs '.join(labels))
    document.paragraph('Inputs: ' + '; '.join(
        f'{side.label} = ' + ', '.join(f'`{report.source_label(s)}`' for s in side.sources)
        + f' ({len(side.data)} runs)' for side in sides))
    document.paragraph(
        f'Reference: {labels[0]}; every other input is compared with it. Runs are compared only with runs of the '
        f'same length (maxRunTime). Rates: Wilson 95 % interval and {TESTS["rate"]}. Explored area, actions and '
        f'flight time: mean, Student-t 95 % interval and {TESTS["amount"]}. p-values are given raw and '
        f'Holm-adjusted over all tests of a table; * marks a Holm-adjusted p below {ALPHA}.')
    notes = unmatched(sides, by)
    if notes:
        document.heading('Not compared').bullets(notes)
    for level in levels:
        summary, tests = study_tables(sides, level)
        suffix = '_'.join(level)
        write_text(out_dir / f'summary_by_{suffix}.csv', summary.to_csv(index=False))
        write_text(out_dir / f'tests_by_{suffix}.csv', tests.to_csv(index=False))
        document.heading(f'By {", ".join(level)} and run length')
        significant = statements(tests, level)
        document.paragraph(f'{len(tests)} tests; {len(significant)} significant differences after Holm '
                           f'adjustment' + (':' if significant else '.'))
        if significant:
            document.bullets(significant)
        for metric in METRICS:
            table = metric_table(summary, tests, metric, sides, level)
            if table.empty:
                continue
            document.heading(f'{metric.label} ({TESTS[metric.kind]})', 3)
            document.table(table)
            figures = [(_plot_metric(summary, sides, metric, level, out_dir / f'{metric.name}_by_{suffix}.png'),
                        f'{metric.label} by {", ".join(level)}: value and 95 % interval')]
            if metric.kind == 'amount':
                boxes = _plot_distribution(summary, sides, metric, level,
                                           out_dir / f'{metric.name}_by_{suffix}_box.png')
                if boxes is not None:
                    figures.append((boxes, f'{metric.label} by {", ".join(level)}: distributions'))
            document.figures(*figures)
    markdown, _page = document.write(out_dir, 'comparison')
    return markdown
