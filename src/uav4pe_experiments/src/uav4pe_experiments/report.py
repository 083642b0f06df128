"""Figures (PNG) and one Markdown report for ``analyze`` and ``compare``.

The figures are the counterparts of the paper's Figures 15 to 19:

* ``fig15_success_by_map.png`` / ``fig15_success_by_type.png``: share of the successful missions per map / type;
* ``fig16_partial_by_map.png`` / ``fig16_partial_by_type.png``: the same for partially successful missions;
* ``fig17_actions_successful.png``: total actions of the successful missions per configuration, split by type;
* ``fig18_explored_ratio.png``: exploredRatio of the successful missions per configuration and map;
* ``fig19_cross_platform.png``: actions to success of conf7.1 and conf8 across types, by map.

Every file is written to a temporary name and renamed, so an interrupted report never leaves a truncated file.
"""
from __future__ import annotations

import math
from pathlib import Path
from typing import Callable, Dict, List, Sequence

import matplotlib

matplotlib.use('Agg')  # headless: no display is ever needed
import matplotlib.pyplot as plt  # noqa: E402  (the backend must be chosen first)
import pandas as pd  # noqa: E402

from uav4pe_experiments import analyze  # noqa: E402
from uav4pe_experiments.files import atomic_output, write_text  # noqa: E402

MAP_LABELS = {'map-16A': '16A', 'map-16AD': '16AD', 'map-16B': '16B', 'map-16BD': '16BD'}
TYPE_ORDER = ('simulation', 'emulation', 'real')


def save_figure(figure, path: Path) -> Path:
    try:
        with atomic_output(path, binary=True, suffix='.png') as out:
            figure.savefig(out, format='png', dpi=110, bbox_inches='tight')
    finally:
        plt.close(figure)
    return path


def _ordered(values: Sequence[str], preferred: Sequence[str]) -> List[str]:
    present = list(dict.fromkeys(values))
    return [v for v in preferred if v in present] + sorted(v for v in present if v not in preferred)


def _share_bars(rows: pd.DataFrame, column: str, order: Sequence[str], title: str, path: Path) -> Path:
    """Bar chart of how a set of missions splits over a column (count and percentage on each bar)."""
    counts = rows[column].value_counts()
    labels = _ordered(counts.index, order)
    values = [int(counts.get(label, 0)) for label in labels]
    total = max(sum(values), 1)
    figure, axis = plt.subplots(figsize=(5.5, 3.6))
    bars = axis.bar([MAP_LABELS.get(label, label) for label in labels], values, color='#4C72B0')
    for bar, value in zip(bars, values):
        axis.annotate(f'{value} ({100.0 * value / total:.1f} %)', (bar.get_x() + bar.get_width() / 2, value),
                      ha='center', va='bottom', fontsize=8)
    axis.set_ylabel('missions')
    axis.set_title(f'{title} (n = {sum(values)})')
    return save_figure(figure, path)


def _grouped_boxes(groups: Dict[str, Dict[str, pd.Series]], hue_order: Sequence[str], ylabel: str, title: str,
                   path: Path) -> Path:
    """Box plots per category (x) and hue, drawn side by side like seaborn's ``hue``."""
    categories = list(groups)
    hues = [h for h in hue_order if any(h in groups[c] for c in categories)]
    width = 0.8 / max(len(hues), 1)
    colours = plt.rcParams['axes.prop_cycle'].by_key()['color']
    figure, axis = plt.subplots(figsize=(min(18.0, max(6.0, 0.3 * len(categories) * max(len(hues), 1))), 4.0))
    for h_index, hue in enumerate(hues):
        positions, data = [], []
        for c_index, category in enumerate(categories):
            series = groups[category].get(hue)
            if series is not None and len(series):
                positions.append(c_index - 0.4 + width * (h_index + 0.5))
                data.append(series.to_numpy())
        if data:
            parts = axis.boxplot(data, positions=positions, widths=width * 0.9, patch_artist=True,
                                 manage_ticks=False)
            for box in parts['boxes']:
                box.set_facecolor(colours[h_index % len(colours)])
            axis.plot([], [], 's', color=colours[h_index % len(colours)], label=MAP_LABELS.get(hue, hue))
    axis.set_xticks(range(len(categories)))
    axis.set_xticklabels(categories, rotation=45, ha='right')
    axis.set_ylabel(ylabel)
    axis.set_title(title)
    if hues:
        axis.legend(fontsize=8)
    return save_figure(figure, path)


def plot_figures(data: pd.DataFrame, out_dir: Path) -> Dict[str, Path]:
    """Draw Figures 15 to 19; returns {figure id: PNG path}. Empty selections still give a (labelled) figure."""
    out_dir = Path(out_dir)
    maps = _ordered(data['map'], list(MAP_LABELS))
    types = _ordered(data['type'], TYPE_ORDER)
    success = analyze.successful(data)
    partial = analyze.partially_successful(data)
    figures = {
        'fig15_by_map': _share_bars(success, 'map', maps, 'Successful missions by map',
                                    out_dir / 'fig15_success_by_map.png'),
        'fig15_by_type': _share_bars(success, 'type', types, 'Successful missions by type',
                                     out_dir / 'fig15_success_by_type.png'),
        'fig16_by_map': _share_bars(partial, 'map', maps, 'Partially successful missions by map',
                                    out_dir / 'fig16_partial_by_map.png'),
        'fig16_by_type': _share_bars(partial, 'type', types, 'Partially successful missions by type',
                                     out_dir / 'fig16_partial_by_type.png'),
    }
    confs = analyze.conf_sort_key(success['conf'].unique())
    figures['fig17'] = _grouped_boxes(
        {c: {t: g['actionsTotal'] for t, g in success[success['conf'] == c].groupby('type')} for c in confs},
        types, 'actionsTotal', 'Total actions of successful missions', out_dir / 'fig17_actions_successful.png')
    ratio_rows = analyze.successful(data, include_baseline=True)
    ratio_confs = analyze.conf_sort_key(ratio_rows['conf'].unique())
    figures['fig18'] = _grouped_boxes(
        {c: {m: g['exploredRatio'] for m, g in ratio_rows[ratio_rows['conf'] == c].groupby('map')}
         for c in ratio_confs},
        maps, 'exploredRatio', 'exploredRatio of successful missions by map', out_dir / 'fig18_explored_ratio.png')
    figures['fig19'] = _plot_cross_platform(analyze.cross_platform(data), maps, types,
                                            out_dir / 'fig19_cross_platform.png')
    return figures


def _plot_cross_platform(table: pd.DataFrame, maps: Sequence[str], types: Sequence[str], path: Path) -> Path:
    confs = list(dict.fromkeys(table.index.get_level_values('conf'))) or ['conf7.1', 'conf8']
    figure, axes = plt.subplots(1, len(confs), figsize=(5.0 * len(confs), 3.8), squeeze=False, sharey=True)
    width = 0.8 / max(len(types), 1)
    for axis, conf in zip(axes[0], confs):
        for t_index, kind in enumerate(types):
            means, errors, xs = [], [], []
            for m_index, map_name in enumerate(maps):
                key = (conf, kind, map_name)
                if key in table.index:
                    xs.append(m_index - 0.4 + width * (t_index + 0.5))
                    means.append(table.loc[key, 'mean'])
                    std = table.loc[key, 'std']
                    errors.append(0.0 if math.isnan(std) else std)
            axis.bar(xs, means, width * 0.9, yerr=errors, capsize=3, label=kind)
        axis.set_xticks(range(len(maps)))
        axis.set_xticklabels([MAP_LABELS.get(m, m) for m in maps])
        axis.set_title(f'{conf}: actions to success')
        axis.legend(fontsize=8)
    axes[0][0].set_ylabel('actionsTotal (mean, std)')
    return save_figure(figure, path)


# ------------------------------------------------------------------------------------------------ Markdown

def markdown_table(frame: pd.DataFrame, digits: int = 2) -> str:
    """A DataFrame as a GitHub Markdown table (index levels become the first columns)."""
    frame = frame.reset_index() if not isinstance(frame.index, pd.RangeIndex) else frame
    header = [str(c) for c in frame.columns]
    lines = ['| ' + ' | '.join(header) + ' |', '|' + '---|' * len(header)]
    for row in frame.itertuples(index=False):
        cells = []
        for value in row:
            if isinstance(value, float):
                cells.append('' if math.isnan(value) else f'{value:.{digits}f}')
            else:
                cells.append(str(value))
        lines.append('| ' + ' | '.join(cells) + ' |')
    return '\n'.join(lines)


def analysis_report(data: pd.DataFrame, sources: Sequence[str], out_dir: Path,
                    plot: Callable[[pd.DataFrame, Path], Dict[str, Path]] = plot_figures) -> Path:
    """Write the tables (CSV and Markdown) and the figures to ``out_dir``; returns the report path."""
    out_dir = Path(out_dir)
    figures = plot(data, out_dir)
    stats = analyze.summary(data)
    tables = {
        'table4_descriptive': analyze.table4(data).rename(columns=analyze.PAPER_HEADINGS),
        'table5_means_by_map_type': analyze.table5(data).rename(columns=analyze.PAPER_HEADINGS),
        'tableA3_actions_successful': analyze.tableA3(data),
        'success_by_map': analyze.success_rates(data, ['map']),
        'success_by_type': analyze.success_rates(data, ['type']),
        'success_by_conf_type': analyze.success_rates(data, ['conf', 'type']),
        'explored_ratio_by_conf_map': analyze.explored_ratio_table(data),
        'cross_platform_conf7.1_conf8': analyze.cross_platform(data),
    }
    for name, table in tables.items():
        write_text(out_dir / f'{name}.csv', table.to_csv())
    by_type = ', '.join(f'{k} {v}' for k, v in stats.by_type.items())
    lines = [
        '# UAV4PE results analysis', '',
        'Sources: ' + ', '.join(f'`{s}`' for s in sources), '',
        f'{stats.rows} rows; {stats.analysed} analysed after dropping exploredArea = 0 ({by_type}). '
        f'Successful missions (100 % explored): {stats.successful_all}, {stats.successful_without_baseline} '
        f'without the baseline conf0; partially successful (target found, < 100 %): '
        f'{stats.partially_successful} (conf0 excluded).', '',
        '## Table 4: descriptive statistics', '', markdown_table(tables['table4_descriptive']), '',
        '## Table 5: means by map and type', '', markdown_table(tables['table5_means_by_map_type']), '',
        '## Table A3: total actions of successful missions by configuration and type (conf0 excluded)', '',
        markdown_table(tables['tableA3_actions_successful']), '',
        '## Success and partial success (conf0 excluded)', '',
        markdown_table(tables['success_by_map'], 3), '', markdown_table(tables['success_by_type'], 3), '',
        f'![success by map]({figures["fig15_by_map"].name}) ![success by type]({figures["fig15_by_type"].name})',
        '',
        f'![partial by map]({figures["fig16_by_map"].name}) ![partial by type]({figures["fig16_by_type"].name})',
        '', markdown_table(tables['success_by_conf_type'], 3), '',
        '## Total actions of successful missions (Figure 17)', '', f'![actions]({figures["fig17"].name})', '',
        '## exploredRatio of successful missions by configuration and map (Figure 18)', '',
        'exploredRatio = targetFound x exploredArea / actionsTotal; conf0 (Explore only) is the upper bound.', '',
        markdown_table(tables['explored_ratio_by_conf_map'], 3), '', f'![explored ratio]({figures["fig18"].name})',
        '', '## conf7.1 and conf8 across types (Figure 19)', '',
        markdown_table(tables['cross_platform_conf7.1_conf8']), '', f'![cross platform]({figures["fig19"].name})',
        '',
    ]
    report = out_dir / 'report.md'
    write_text(report, '\n'.join(lines))
    return report
