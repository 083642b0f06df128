"""A new campaign side by side with the 2022 data, per configuration and map, with the differences stated.

Metrics per (conf, map): runs, success rate (100 % explored), target found rate, mean actionsTotal, mean
exploredArea and mean exploredRatio. The 2022 side drops its exploredArea = 0 rows (the paper's filter: tool
glitches); the new side keeps every run (a run that explores nothing is a failure of the new system).
"""
from __future__ import annotations

import math
from pathlib import Path
from typing import List, Sequence

import pandas as pd

from uav4pe_experiments import analyze, report
from uav4pe_experiments.files import write_text

METRICS = ('success_rate', 'target_found', 'mean_actions', 'explored_ratio')
_PERCENT = {'success_rate', 'target_found'}


def side_by_side(new: pd.DataFrame, old: pd.DataFrame, by: Sequence[str] = ('conf', 'map')) -> pd.DataFrame:
    """Metrics of both data sets on the groups present in the new one; ``*_2022`` NaN where 2022 has no data."""
    ours = analyze.campaign_metrics(new, by)
    theirs = analyze.campaign_metrics(analyze.analysed(old), by)
    table = ours.join(theirs, rsuffix='_2022', how='left')
    for metric in METRICS:
        table[f'{metric}_diff'] = table[metric] - table[f'{metric}_2022']
    order = analyze.conf_sort_key(table.index.get_level_values('conf').unique())
    return table.sort_index(level=list(by), key=lambda idx: idx.map(order.index) if idx.name == 'conf' else idx)


def _format(metric: str, value: float) -> str:
    if isinstance(value, float) and math.isnan(value):
        return 'n/a'
    return f'{100 * value:.0f} %' if metric in _PERCENT else f'{value:.2f}'


def _difference(metric: str, diff: float) -> str:
    if math.isnan(diff):
        return 'no 2022 data'
    if metric in _PERCENT:
        return f'{100 * diff:+.0f} points'
    return f'{diff:+.2f}'


def statements(table: pd.DataFrame) -> List[str]:
    """One sentence per group: each metric new vs 2022 and the difference."""
    lines = []
    for key, row in table.iterrows():
        label = ' '.join(key) if isinstance(key, tuple) else str(key)
        if math.isnan(row['success_rate_2022']):
            lines.append(f'- {label}: {int(row["runs"])} new runs; no 2022 runs to compare with.')
            continue
        parts = [f'{name} {_format(metric, row[metric])} vs {_format(metric, row[metric + "_2022"])} '
                 f'({_difference(metric, row[metric + "_diff"])})'
                 for metric, name in zip(METRICS, ('success', 'target found', 'actions', 'exploredRatio'))]
        lines.append(f'- {label} ({int(row["runs"])} new vs {int(row["runs_2022"])} runs in 2022): '
                     + '; '.join(parts) + '.')
    return lines


def _plot(table: pd.DataFrame, metric: str, title: str, path: Path) -> Path:
    import matplotlib.pyplot as plt
    labels = [' '.join(k).replace('map-', '') for k in table.index]
    positions = range(len(labels))
    figure, axis = plt.subplots(figsize=(max(6.0, 0.45 * len(labels)), 3.8))
    axis.bar([p - 0.2 for p in positions], table[metric], 0.4, label='new')
    axis.bar([p + 0.2 for p in positions], table[f'{metric}_2022'].fillna(0.0), 0.4, label='2022')
    axis.set_xticks(list(positions))
    axis.set_xticklabels(labels, rotation=60, ha='right', fontsize=8)
    axis.set_title(title)
    axis.legend(fontsize=8)
    return report.save_figure(figure, path)


def comparison_report(new: pd.DataFrame, old: pd.DataFrame, new_sources: Sequence[str],
                      old_sources: Sequence[str], out_dir: Path, baseline_type: str = 'simulation') -> Path:
    """Write ``comparison.md``, ``comparison_by_conf_map.csv``, ``comparison_by_conf.csv`` and two figures."""
    out_dir = Path(out_dir)
    if baseline_type != 'all':
        old = old[old['type'] == baseline_type]
    by_conf_map = side_by_side(new, old)
    by_conf = side_by_side(new, old, by=('conf',))
    write_text(out_dir / 'comparison_by_conf_map.csv', by_conf_map.to_csv())
    write_text(out_dir / 'comparison_by_conf.csv', by_conf.to_csv())
    success_png = _plot(by_conf_map, 'success_rate', 'Success rate: new vs 2022', out_dir / 'compare_success.png')
    ratio_png = _plot(by_conf_map, 'explored_ratio', 'Mean exploredRatio: new vs 2022',
                      out_dir / 'compare_explored_ratio.png')
    columns = ['runs', 'runs_2022'] + [c for m in METRICS for c in (m, f'{m}_2022', f'{m}_diff')]
    lines = [
        '# New campaign vs the 2022 data', '',
        'New: ' + ', '.join(f'`{s}`' for s in new_sources), '',
        f'2022 ({baseline_type} rows, exploredArea > 0): ' + ', '.join(f'`{s}`' for s in old_sources), '',
        'The 2022 runs had run lengths of 360, 600 or 720 s depending on the date (34 to 71 actions); compare '
        'campaigns run at the same maximum run time.', '',
        '## By configuration', '', report.markdown_table(by_conf[columns], 3), '', *statements(by_conf), '',
        '## By configuration and map', '', report.markdown_table(by_conf_map[columns], 3), '',
        *statements(by_conf_map), '',
        f'![success]({success_png.name})', '', f'![explored ratio]({ratio_png.name})', '',
    ]
    path = out_dir / 'comparison.md'
    write_text(path, '\n'.join(lines))
    return path
