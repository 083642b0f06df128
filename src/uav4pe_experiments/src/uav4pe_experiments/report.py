"""Figures (PNG) and reports (Markdown and one self-contained HTML file) for ``analyze``, ``report`` and ``compare``.

The figures are the counterparts of the paper's Figures 15 to 19:

* ``fig15_success_by_map.png`` / ``fig15_success_by_type.png``: the successful missions per map / type, as a bar
  chart and, beside it, the pie chart the paper prints;
* ``fig16_partial_by_map.png`` / ``fig16_partial_by_type.png``: the same for partially successful missions;
* ``fig17_actions_successful.png``: total actions of the successful missions per configuration, split by type;
* ``fig18_explored_ratio.png``: exploredRatio of the successful missions per configuration and map;
* ``fig19_cross_platform.png``: actions to success of conf7.1 and conf8 across types, by map (in the 2022 data,
  from the five experiment folders the original notebook chose, so the values match the paper's).

Every category (map, type) of the data is shown even when its count is zero; a group with a single value is drawn
as a point, never as a box. A report is a :class:`Document` (headings, paragraphs, tables, figures) written both
as ``<name>.md`` (figures as PNG files beside it) and ``<name>.html`` (one file: tables as HTML, figures embedded
as data URIs), so the two always say the same. Sources are named by path relative to the folder the command was
run in. Every file is written to a temporary name and renamed, so an interrupted report never leaves a truncated
file.
"""
from __future__ import annotations

import base64
import html
import math
import os
import re
from pathlib import Path
from typing import Callable, Dict, List, Sequence, Tuple, Union

import matplotlib

matplotlib.use('Agg')  # headless: no display is ever needed
import matplotlib.pyplot as plt  # noqa: E402  (the backend must be chosen first)
import pandas as pd  # noqa: E402

from uav4pe_experiments import analyze  # noqa: E402
from uav4pe_experiments.files import save_png, write_text  # noqa: E402

MAP_LABELS = {'map-16A': '16A', 'map-16AD': '16AD', 'map-16B': '16B', 'map-16BD': '16BD'}
TYPE_ORDER = ('simulation', 'emulation', 'real')


def source_label(source: Union[str, os.PathLike], start: Union[str, os.PathLike, None] = None) -> str:
    """A source path as a report names it: relative to ``start`` (default: the current folder)."""
    path = Path(source)
    if not path.is_absolute():
        return str(source)
    return os.path.relpath(path.resolve(), Path(start or os.getcwd()).resolve())


# ------------------------------------------------------------------------------------------------ documents

class Document:
    """A report as blocks, rendered to Markdown and to self-contained HTML (the same content)."""

    def __init__(self, title: str):
        self.title = title
        self.blocks: List[Tuple[str, object]] = []

    def heading(self, text: str, level: int = 2) -> 'Document':
        self.blocks.append(('heading', (level, text)))
        return self

    def paragraph(self, text: str) -> 'Document':
        self.blocks.append(('paragraph', text))
        return self

    def bullets(self, lines: Sequence[str]) -> 'Document':
        self.blocks.append(('bullets', [line[2:] if line.startswith('- ') else line for line in lines]))
        return self

    def table(self, frame: pd.DataFrame, digits: int = 2) -> 'Document':
        self.blocks.append(('table', (frame, digits)))
        return self

    def figures(self, *figures: Tuple[Path, str]) -> 'Document':
        """One or more (PNG path, alt text) shown side by side."""
        self.blocks.append(('figures', list(figures)))
        return self

    def to_markdown(self) -> str:
        lines = [f'# {self.title}', '']
        for kind, value in self.blocks:
            if kind == 'heading':
                level, text = value
                lines += ['#' * level + ' ' + text, '']
            elif kind == 'paragraph':
                lines += [value, '']
            elif kind == 'bullets':
                lines += [f'- {line}' for line in value] + ['']
            elif kind == 'table':
                frame, digits = value
                lines += [markdown_table(frame, digits), '']
            elif kind == 'figures':
                lines += [' '.join(f'![{alt}]({Path(path).name})' for path, alt in value), '']
        return '\n'.join(lines)

    def to_html(self) -> str:
        body = [f'<h1>{_inline_html(self.title)}</h1>']
        for kind, value in self.blocks:
            if kind == 'heading':
                level, text = value
                body.append(f'<h{level}>{_inline_html(text)}</h{level}>')
            elif kind == 'paragraph':
                body.append(f'<p>{_inline_html(value)}</p>')
            elif kind == 'bullets':
                body.append('<ul>' + ''.join(f'<li>{_inline_html(line)}</li>' for line in value) + '</ul>')
            elif kind == 'table':
                frame, digits = value
                body.append(html_table(frame, digits))
            elif kind == 'figures':
                body.append('<div class="figures">' + ''.join(
                    f'<figure><img alt="{html.escape(alt)}" src="data:image/png;base64,'
                    f'{base64.b64encode(Path(path).read_bytes()).decode("ascii")}"><figcaption>'
                    f'{html.escape(alt)}</figcaption></figure>' for path, alt in value) + '</div>')
        return ('<!DOCTYPE html>\n<html lang="en"><head><meta charset="utf-8">'
                f'<title>{html.escape(self.title)}</title><style>{_CSS}</style></head><body>\n'
                + '\n'.join(body) + '\n</body></html>\n')

    def write(self, out_dir: Path, stem: str) -> Tuple[Path, Path]:
        """``<out_dir>/<stem>.md`` and ``<stem>.html``; returns both paths."""
        out_dir = Path(out_dir)
        markdown = write_text(out_dir / f'{stem}.md', self.to_markdown())
        page = write_text(out_dir / f'{stem}.html', self.to_html())
        return markdown, page


_CSS = ('body{font-family:sans-serif;max-width:1200px;margin:1em auto;padding:0 1em;color:#222}'
        'table{border-collapse:collapse;margin:0.5em 0 1em;font-size:0.85em}'
        'th,td{border:1px solid #bbb;padding:2px 6px;text-align:right}th{background:#eee}'
        'td.text{text-align:left}.figures{display:flex;flex-wrap:wrap;gap:1em}'
        'figure{margin:0}img{max-width:100%}figcaption{font-size:0.8em;color:#555}code{background:#f3f3f3}')


def _inline_html(text: str) -> str:
    """Escape text; `code` spans become <code>."""
    parts = re.split(r'`([^`]*)`', str(text))
    return ''.join(f'<code>{html.escape(p)}</code>' if i % 2 else html.escape(p) for i, p in enumerate(parts))


def _cells(frame: pd.DataFrame, digits: int) -> Tuple[List[str], List[List[str]]]:
    frame = frame.reset_index() if not isinstance(frame.index, pd.RangeIndex) else frame
    header = [str(c) for c in frame.columns]
    rows = []
    for row in frame.itertuples(index=False):
        cells = []
        for value in row:
            if isinstance(value, float):
                cells.append('' if math.isnan(value) else f'{value:.{digits}f}')
            else:
                cells.append(str(value))
        rows.append(cells)
    return header, rows


def markdown_table(frame: pd.DataFrame, digits: int = 2) -> str:
    """A DataFrame as a GitHub Markdown table (index levels become the first columns)."""
    header, rows = _cells(frame, digits)
    lines = ['| ' + ' | '.join(header) + ' |', '|' + '---|' * len(header)]
    lines += ['| ' + ' | '.join(cells) + ' |' for cells in rows]
    return '\n'.join(lines)


def html_table(frame: pd.DataFrame, digits: int = 2) -> str:
    header, rows = _cells(frame, digits)

    def cell(text: str) -> str:
        numeric = re.fullmatch(r'[-+]?[\d.]+(e[-+]?\d+)?( %)?|', text) is not None
        return f'<td>{html.escape(text)}</td>' if numeric else f'<td class="text">{html.escape(text)}</td>'
    return ('<table><thead><tr>' + ''.join(f'<th>{html.escape(h)}</th>' for h in header) + '</tr></thead><tbody>'
            + ''.join('<tr>' + ''.join(cell(c) for c in cells) + '</tr>' for cells in rows) + '</tbody></table>')


# ------------------------------------------------------------------------------------------------ figures

def save_figure(figure, path: Path) -> Path:
    return save_png(figure, path, dpi=110)


def _ordered(values: Sequence[str], preferred: Sequence[str]) -> List[str]:
    """The preferred names that occur, in that order, then any others sorted."""
    present = list(dict.fromkeys(values))
    return [v for v in preferred if v in present] + sorted(v for v in present if v not in preferred)


def _share_figure(rows: pd.DataFrame, column: str, categories: Sequence[str], title: str, path: Path) -> Path:
    """How a set of missions splits over a column: a bar chart (count and percentage on each bar) and, beside
    it, the pie chart the paper draws. Every category is shown, with 0 where no mission falls in it."""
    counts = rows[column].value_counts()
    labels = list(categories) + sorted(v for v in counts.index if v not in categories)
    values = [int(counts.get(label, 0)) for label in labels]
    names = [MAP_LABELS.get(label, label) for label in labels]
    total = sum(values)
    colours = plt.rcParams['axes.prop_cycle'].by_key()['color']
    figure, (bar_axis, pie_axis) = plt.subplots(1, 2, figsize=(9.5, 3.8), gridspec_kw={'width_ratios': (1.2, 1)})
    bars = bar_axis.bar(names, values, color=[colours[i % len(colours)] for i in range(len(names))])
    for bar, value in zip(bars, values):
        share = 100.0 * value / total if total else 0.0
        bar_axis.annotate(f'{value} ({share:.1f} %)', (bar.get_x() + bar.get_width() / 2, value),
                          ha='center', va='bottom', fontsize=8)
    bar_axis.set_ylabel('missions')
    bar_axis.set_ylim(0, max(values + [1]) * 1.15)
    if total:
        wedges, _texts, _autotexts = pie_axis.pie(
            values, colors=[colours[i % len(colours)] for i in range(len(names))], startangle=90,
            counterclock=False, autopct=lambda pct: f'{pct:.1f} %' if pct > 0 else '', pctdistance=0.7,
            textprops={'fontsize': 8}, wedgeprops={'edgecolor': 'white'})
        pie_axis.legend(wedges, [f'{n}: {v}' for n, v in zip(names, values)], fontsize=7, loc='center left',
                        bbox_to_anchor=(0.95, 0.5), frameon=False)
    else:
        pie_axis.text(0.5, 0.5, 'no missions', ha='center', va='center', transform=pie_axis.transAxes)
    pie_axis.set_aspect('equal')
    pie_axis.axis('off')
    figure.suptitle(f'{title} (n = {total})')
    return save_figure(figure, path)


def grouped_distributions(axis, groups: Dict[str, Dict[str, Sequence[float]]], categories: Sequence[str],
                          hues: Sequence[str], hue_labels: Dict[str, str] = None) -> None:
    """Box plots per category (x) and hue side by side, like seaborn's ``hue``. A group of one value is a point
    (never a one-sample box), an empty group an 'n=0' mark, so every category and hue keeps its place."""
    hue_labels = hue_labels or {}
    width = 0.8 / max(len(hues), 1)
    colours = plt.rcParams['axes.prop_cycle'].by_key()['color']
    for h_index, hue in enumerate(hues):
        colour = colours[h_index % len(colours)]
        boxes, positions = [], []
        for c_index, category in enumerate(categories):
            values = list(groups.get(category, {}).get(hue, []))
            x = c_index - 0.4 + width * (h_index + 0.5)
            if len(values) >= 2:
                boxes.append(values)
                positions.append(x)
            elif len(values) == 1:
                axis.plot([x], values, 'D', color=colour, markeredgecolor='k', markersize=5)
            else:
                axis.annotate('n=0', (x, 0), xycoords=('data', 'axes fraction'), ha='center', va='bottom',
                              fontsize=6, color='#777777', rotation=90)
        if boxes:
            parts = axis.boxplot(boxes, positions=positions, widths=width * 0.9, patch_artist=True,
                                 manage_ticks=False)
            for box in parts['boxes']:
                box.set_facecolor(colour)
        axis.plot([], [], 's', color=colour, label=hue_labels.get(hue, MAP_LABELS.get(hue, hue)))
    axis.set_xticks(range(len(categories)))
    axis.set_xticklabels(categories, rotation=45, ha='right')
    if hues:
        axis.legend(fontsize=8)


def _grouped_boxes(groups: Dict[str, Dict[str, pd.Series]], hues: Sequence[str], ylabel: str, title: str,
                   path: Path) -> Path:
    categories = list(groups)
    figure, axis = plt.subplots(figsize=(min(18.0, max(6.0, 0.3 * len(categories) * max(len(hues), 1))), 4.0))
    grouped_distributions(axis, {c: {h: list(v) for h, v in g.items()} for c, g in groups.items()}, categories,
                          hues)
    axis.set_ylabel(ylabel)
    axis.set_title(f'{title} (a diamond: a single mission)')
    return save_figure(figure, path)


def plot_figures(data: pd.DataFrame, out_dir: Path) -> Dict[str, Path]:
    """Draw Figures 15 to 19; returns {figure id: PNG path}. Empty selections still give a (labelled) figure."""
    out_dir = Path(out_dir)
    maps = _ordered(data['map'], list(MAP_LABELS))
    types = _ordered(data['type'], TYPE_ORDER)
    success = analyze.successful(data)
    partial = analyze.partially_successful(data)
    figures = {
        'fig15_by_map': _share_figure(success, 'map', maps, 'Successful missions by map',
                                      out_dir / 'fig15_success_by_map.png'),
        'fig15_by_type': _share_figure(success, 'type', types, 'Successful missions by type',
                                       out_dir / 'fig15_success_by_type.png'),
        'fig16_by_map': _share_figure(partial, 'map', maps, 'Partially successful missions by map',
                                      out_dir / 'fig16_partial_by_map.png'),
        'fig16_by_type': _share_figure(partial, 'type', types, 'Partially successful missions by type',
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
    """Bars of mean actions to success (std as error bar) per map and type; a missing (conf, type, map) is a
    zero-height bar marked n=0, so every map and type keeps its place."""
    confs = list(dict.fromkeys(table.index.get_level_values('conf'))) or ['conf7.1', 'conf8']
    figure, axes = plt.subplots(1, len(confs), figsize=(5.0 * len(confs), 3.8), squeeze=False, sharey=True)
    width = 0.8 / max(len(types), 1)
    for axis, conf in zip(axes[0], confs):
        for t_index, kind in enumerate(types):
            means, errors, xs = [], [], []
            for m_index, map_name in enumerate(maps):
                key = (conf, kind, map_name)
                x = m_index - 0.4 + width * (t_index + 0.5)
                xs.append(x)
                if key in table.index:
                    means.append(table.loc[key, 'mean'])
                    std = table.loc[key, 'std']
                    errors.append(0.0 if math.isnan(std) else std)
                    axis.annotate(f"n={int(table.loc[key, 'count'])}", (x, 0), xytext=(0, 2),
                                  textcoords='offset points', ha='center', fontsize=6, rotation=90, color='white')
                else:
                    means.append(0.0)
                    errors.append(0.0)
                    axis.annotate('n=0', (x, 0), xytext=(0, 2), textcoords='offset points', ha='center',
                                  fontsize=6, rotation=90, color='#777777')
            axis.bar(xs, means, width * 0.9, yerr=errors, capsize=3, label=kind)
        axis.set_xticks(range(len(maps)))
        axis.set_xticklabels([MAP_LABELS.get(m, m) for m in maps])
        axis.set_title(f'{conf}: actions to success')
        axis.legend(fontsize=8)
    axes[0][0].set_ylabel('actionsTotal (mean, std)')
    return save_figure(figure, path)


# ------------------------------------------------------------------------------------------------ reports

def analysis_document(data: pd.DataFrame, sources: Sequence[str], out_dir: Path,
                      plot: Callable[[pd.DataFrame, Path], Dict[str, Path]] = plot_figures) -> Document:
    """The analysis as a Document; writes its tables (CSV) and figures (PNG) to ``out_dir``."""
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
        'cross_platform_by_type': analyze.cross_platform_by_type(data),
    }
    for name, table in tables.items():
        write_text(out_dir / f'{name}.csv', table.to_csv())
    by_type = ', '.join(f'{k} {v}' for k, v in stats.by_type.items())
    fig19_rows = analyze.figure19_rows(data)
    if len(fig19_rows) < len(data):
        chosen = '; '.join(f'{kind} {", ".join(names)}' for kind, names in analyze.PAPER_FIGURE19_FOLDERS.items())
        fig19_note = (f'As in the 2022 notebook, from the experiment folders it selected ({chosen}): '
                      f'{len(fig19_rows)} of {len(data)} rows.')
    else:
        fig19_note = 'From every row (the data holds none of the folders the 2022 notebook selected).'
    document = Document('UAV4PE results analysis')
    document.paragraph('Sources: ' + ', '.join(f'`{source_label(s)}`' for s in sources))
    document.paragraph(
        f'{stats.rows} rows; {stats.analysed} analysed after dropping exploredArea = 0 ({by_type}). '
        f'Successful missions (100 % explored): {stats.successful_all}, {stats.successful_without_baseline} '
        f'without the baseline conf0; partially successful (target found, < 100 %): '
        f'{stats.partially_successful} (conf0 excluded).')
    document.heading('Table 4: descriptive statistics').table(tables['table4_descriptive'])
    document.heading('Table 5: means by map and type').table(tables['table5_means_by_map_type'])
    document.heading('Table A3: total actions of successful missions by configuration and type (conf0 excluded)')
    document.table(tables['tableA3_actions_successful'])
    document.heading('Success and partial success (conf0 excluded; Figures 15 and 16)')
    document.table(tables['success_by_map'], 3).table(tables['success_by_type'], 3)
    document.figures((figures['fig15_by_map'], 'Figure 15a: successful missions by map'),
                     (figures['fig15_by_type'], 'Figure 15b: successful missions by type'))
    document.figures((figures['fig16_by_map'], 'Figure 16a: partially successful missions by map'),
                     (figures['fig16_by_type'], 'Figure 16b: partially successful missions by type'))
    document.table(tables['success_by_conf_type'], 3)
    document.heading('Total actions of successful missions (Figure 17)')
    document.figures((figures['fig17'], 'Figure 17: actions of the successful missions'))
    document.heading('exploredRatio of successful missions by configuration and map (Figure 18)')
    document.paragraph('exploredRatio = targetFound x exploredArea / actionsTotal; conf0 (Explore only) is the '
                       'upper bound.')
    document.table(tables['explored_ratio_by_conf_map'], 3)
    document.figures((figures['fig18'], 'Figure 18: exploredRatio of the successful missions'))
    document.heading('conf7.1 and conf8 across types (Figure 19)')
    document.paragraph(fig19_note)
    document.table(tables['cross_platform_by_type']).table(tables['cross_platform_conf7.1_conf8'])
    document.figures((figures['fig19'], 'Figure 19: actions to success across types'))
    return document


def analysis_report(data: pd.DataFrame, sources: Sequence[str], out_dir: Path,
                    plot: Callable[[pd.DataFrame, Path], Dict[str, Path]] = plot_figures) -> Path:
    """Write the tables (CSV), the figures, ``report.md`` and ``report.html`` to ``out_dir``; returns report.md."""
    markdown, _page = analysis_document(data, sources, out_dir, plot).write(Path(out_dir), 'report')
    return markdown
