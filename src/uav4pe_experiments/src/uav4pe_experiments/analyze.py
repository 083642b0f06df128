"""The paper's analysis of a results CSV (section 6 and Appendix A): tables as pandas DataFrames.

Definitions, as in the paper and its notebook:

* rows with ``exploredArea == 0`` are dropped (runs where the UAV never took off);
* a mission is *successful* when ``exploredArea == 100``; *partially successful* when the target was found but less
  than 100 % was explored;
* the baseline conf0 (Explore only, successful by construction) is left out of the success analysis (Table A3,
  Figures 15 to 18) but kept in the descriptive tables (Tables 4 and 5);
* ``exploredRatio = targetFound * exploredArea / actionsTotal``.

Nothing here draws or writes files; ``report`` does that.
"""
from __future__ import annotations

import ast
from dataclasses import dataclass
from pathlib import Path
from typing import Dict, Iterable, List, Optional, Sequence, Tuple

import numpy as np
import pandas as pd

from uav4pe_experiments.extract import CSV_COLUMNS, EXTRA_COLUMNS, ExtractError, RunRecord

NUMERIC_COLUMNS = ('expNumber', 'targetFound', 'exploredArea', 'takeoffsCount', 'actionsTotal')
# Extra columns of our campaigns' CSVs that hold numbers (NaN where a row does not know them).
NUMERIC_EXTRA_COLUMNS = ('maxRunTime', 'flightTime', 'emergencyLandings', 'unsafeEvents')
# The run length of every 2022 experiment folder (from its times.txt; empty where the original did not record it).
RUN_LENGTHS_2022 = 'data/uav4pe-2022/run_lengths.csv'
BASELINE_CONF = 'conf0'
# Table 4 and Table 5 column headings in the paper.
PAPER_HEADINGS = {'expNumber': 'Experiment Number', 'targetFound': 'Target Found', 'exploredArea': 'Area Explored',
                  'takeoffsCount': 'Takeoffs Count', 'actionsTotal': 'Actions Count'}


class AnalysisError(ExtractError):
    """A CSV that cannot be analysed; the message names the file and line."""


def load_results(paths: Iterable[Path]) -> pd.DataFrame:
    """Concatenate results CSVs (TAB-separated, Table 3 columns), checking every cell the analysis uses.

    Adds ``source`` (file name) and ``line`` (1-based line in that file) columns for error messages.
    """
    frames = []
    for path in paths:
        path = Path(path)
        try:
            frame = pd.read_csv(path, sep='\t', dtype=str, keep_default_na=False)
        except FileNotFoundError:
            raise AnalysisError(f'{path}: no such file')
        except (pd.errors.ParserError, UnicodeDecodeError) as exc:
            raise AnalysisError(f'{path}: not a TAB-separated results CSV: {exc}')
        except pd.errors.EmptyDataError:
            raise AnalysisError(f'{path}:1: empty file (expected a header line)')
        missing = [name for name in CSV_COLUMNS if name not in frame.columns]
        if missing:
            raise AnalysisError(f'{path}:1: missing column(s) {", ".join(missing)} '
                                f'(the header must be the TAB-separated Table 3 columns)')
        if frame.empty:
            raise AnalysisError(f'{path}:2: no result rows (the file holds only the header line)')
        frame['source'] = path.name
        frame['line'] = np.arange(2, len(frame) + 2)
        for name in NUMERIC_COLUMNS:
            values = pd.to_numeric(frame[name], errors='coerce')
            bad = values.isna()
            if bad.any():
                row = frame[bad].iloc[0]
                raise AnalysisError(f'{path}:{row["line"]}: column {name} is not a number: {row[name]!r}')
            frame[name] = values
        for name in ('actionsCount', 'actionSequence'):
            for line, text in zip(frame['line'], frame[name]):
                try:
                    value = ast.literal_eval(text)
                except (ValueError, SyntaxError):
                    value = None
                if not isinstance(value, list):
                    raise AnalysisError(f'{path}:{line}: column {name} is not a list: {text[:60]!r}')
        for name in ('type', 'conf', 'map'):
            empty = frame[name] == ''
            if empty.any():
                raise AnalysisError(f'{path}:{frame[empty]["line"].iloc[0]}: column {name} is empty')
        for name in NUMERIC_EXTRA_COLUMNS:
            if name in frame.columns:
                values = pd.to_numeric(frame[name].replace('', np.nan), errors='coerce')
                bad = values.isna() & (frame[name] != '')
                if bad.any():
                    row = frame[bad].iloc[0]
                    raise AnalysisError(f'{path}:{row["line"]}: column {name} is not a number: {row[name]!r}')
                frame[name] = values
        frames.append(frame)
    if not frames:
        raise AnalysisError('no results CSV given')
    return _complete(pd.concat(frames, ignore_index=True))


def _complete(data: pd.DataFrame) -> pd.DataFrame:
    """Add the derived and optional columns every frame has: exploredRatio, the EXTRA_COLUMNS (NaN or '' where
    unknown; ``mode`` defaults to the type), and the run length of 2022 rows from the shipped table."""
    for name in EXTRA_COLUMNS:
        if name not in data.columns:
            data[name] = np.nan if name in NUMERIC_EXTRA_COLUMNS else ''
        elif name not in NUMERIC_EXTRA_COLUMNS:
            data[name] = data[name].fillna('').astype(str)
    data['mode'] = data['mode'].where(data['mode'] != '', data['type'])
    data['exploredRatio'] = explored_ratio(data)
    return attach_run_lengths(data)


def run_lengths_2022() -> pd.DataFrame:
    """(type, conf, expFolder) -> maxRunTime of the 2022 experiment folders (NaN where not recorded)."""
    from uav4pe_environments import resources
    path = resources.find('uav4pe_experiments', RUN_LENGTHS_2022)
    table = pd.read_csv(path, sep='\t', dtype={'type': str, 'conf': str, 'expFolder': str})
    table['maxRunTime'] = pd.to_numeric(table['maxRunTime'], errors='coerce')
    return table


def attach_run_lengths(data: pd.DataFrame) -> pd.DataFrame:
    """Fill an unknown ``maxRunTime`` from the 2022 run-length table for rows of a 2022 experiment folder."""
    unknown = data['maxRunTime'].isna()
    if not unknown.any():
        return data
    table = run_lengths_2022().set_index(['type', 'conf', 'expFolder'])['maxRunTime']
    keys = pd.MultiIndex.from_frame(data.loc[unknown, ['type', 'conf', 'expFolder']].astype(str))
    data.loc[unknown, 'maxRunTime'] = table.reindex(keys).to_numpy()
    return data


def frame_from_records(records: Iterable[RunRecord], source: str) -> pd.DataFrame:
    """A results frame (as ``load_results`` returns) built from run records, e.g. of a campaign folder."""
    rows = []
    for record in records:
        row = {name: getattr(record, name) for name in CSV_COLUMNS}
        row.update({name: record.extra.get(name) for name in EXTRA_COLUMNS})
        rows.append(row)
    frame = pd.DataFrame(rows, columns=list(CSV_COLUMNS) + list(EXTRA_COLUMNS))
    for name in NUMERIC_COLUMNS + NUMERIC_EXTRA_COLUMNS:
        frame[name] = pd.to_numeric(frame[name])
    for name in set(EXTRA_COLUMNS) - set(NUMERIC_EXTRA_COLUMNS):
        frame[name] = frame[name].fillna('').astype(str)
    frame['source'] = source
    frame['line'] = 0
    return _complete(frame)


def explored_ratio(data: pd.DataFrame) -> pd.Series:
    """targetFound x exploredArea / actionsTotal (0 where no action was taken)."""
    actions = data['actionsTotal'].where(data['actionsTotal'] > 0)
    return (data['targetFound'] * data['exploredArea'] / actions).fillna(0.0)


def analysed(data: pd.DataFrame) -> pd.DataFrame:
    """The paper's first filter: drop runs that explored nothing."""
    return data[data['exploredArea'] > 0]


def successful(data: pd.DataFrame, include_baseline: bool = False) -> pd.DataFrame:
    rows = analysed(data)
    rows = rows[rows['exploredArea'] == 100]
    return rows if include_baseline else rows[rows['conf'] != BASELINE_CONF]


def partially_successful(data: pd.DataFrame, include_baseline: bool = False) -> pd.DataFrame:
    rows = analysed(data)
    rows = rows[(rows['targetFound'] == 1) & (rows['exploredArea'] < 100)]
    return rows if include_baseline else rows[rows['conf'] != BASELINE_CONF]


def table4(data: pd.DataFrame) -> pd.DataFrame:
    """Descriptive statistics of the numerical columns (count, mean, std, min, quartiles, max)."""
    return analysed(data)[list(NUMERIC_COLUMNS)].describe()


def table5(data: pd.DataFrame) -> pd.DataFrame:
    """Mean of the numerical columns grouped by map and type."""
    return analysed(data).groupby(['map', 'type'])[list(NUMERIC_COLUMNS)].mean()


def tableA3(data: pd.DataFrame) -> pd.DataFrame:
    """actionsTotal statistics of the successful missions by (conf, type), sorted by mean as in the paper."""
    table = successful(data).groupby(['conf', 'type'])['actionsTotal'].describe()
    return table.sort_values(['mean', 'count'], kind='stable')


def success_rates(data: pd.DataFrame, by: Sequence[str]) -> pd.DataFrame:
    """Runs, successes, partial successes and their rates per group (conf0 excluded)."""
    rows = analysed(data)
    rows = rows[rows['conf'] != BASELINE_CONF]
    success = rows['exploredArea'] == 100
    partial = (rows['targetFound'] == 1) & ~success
    grouped = pd.DataFrame({'runs': 1, 'successes': success.astype(int), 'partial': partial.astype(int)},
                           index=rows.index).join(rows[list(by)]).groupby(list(by)).sum()
    grouped['success_rate'] = grouped['successes'] / grouped['runs']
    grouped['partial_rate'] = grouped['partial'] / grouped['runs']
    return grouped


def explored_ratio_table(data: pd.DataFrame) -> pd.DataFrame:
    """exploredRatio of the successful missions by (conf, map), best first (baseline kept as the upper bound)."""
    rows = successful(data, include_baseline=True)
    table = rows.groupby(['conf', 'map'])['exploredRatio'].agg(['count', 'mean', 'std'])
    return table.sort_values('mean', ascending=False, kind='stable')


# The experiment folders the 2022 notebook chose for its cross-platform comparison (Figure 19): conf7.1 and conf8,
# one or two folders per type (original-framework.md 6.6). Its printed means come from these folders only.
PAPER_FIGURE19_FOLDERS: Dict[str, Tuple[str, ...]] = {
    'emulation': ('Exp-22-10-09T22-47-57', 'Exp-22-09-06T07-38-11'),
    'real': ('Exp-22-09-08',),
    'simulation': ('Exp-22-11-04T18-12-26', 'Exp-22-09-18T22-37-00'),
}


def figure19_rows(data: pd.DataFrame, folders: Optional[Dict[str, Sequence[str]]] = None) -> pd.DataFrame:
    """The rows Figure 19 is drawn from: those of the paper's folders when the data holds them (the 2022 data),
    else every row (a user's own campaigns)."""
    folders = PAPER_FIGURE19_FOLDERS if folders is None else folders
    chosen = pd.Series(False, index=data.index)
    for kind, names in folders.items():
        chosen |= (data['type'] == kind) & data['expFolder'].isin(list(names))
    return data[chosen] if chosen.any() else data


def cross_platform(data: pd.DataFrame, confs: Sequence[str] = ('conf7.1', 'conf8'),
                   folders: Optional[Dict[str, Sequence[str]]] = None) -> pd.DataFrame:
    """Mean and std of actionsTotal to success for the configurations flown on every platform, by type and map,
    over the rows of ``figure19_rows`` (the notebook's five folders in the 2022 data)."""
    rows = successful(figure19_rows(data, folders))
    rows = rows[rows['conf'].isin(confs)]
    return rows.groupby(['conf', 'type', 'map'])['actionsTotal'].agg(['count', 'mean', 'std'])


def cross_platform_by_type(data: pd.DataFrame, confs: Sequence[str] = ('conf7.1', 'conf8'),
                           folders: Optional[Dict[str, Sequence[str]]] = None) -> pd.DataFrame:
    """The notebook's headline of Figure 19: mean actionsTotal to success per configuration and type."""
    rows = successful(figure19_rows(data, folders))
    rows = rows[rows['conf'].isin(confs)]
    return rows.groupby(['conf', 'type'])['actionsTotal'].agg(['count', 'mean', 'std'])


@dataclass
class Summary:
    """Headline counts of section 6."""

    rows: int
    analysed: int
    by_type: Dict[str, int]
    successful_all: int
    successful_without_baseline: int
    partially_successful: int


def summary(data: pd.DataFrame) -> Summary:
    rows = analysed(data)
    return Summary(len(data), len(rows), {k: int(v) for k, v in rows['type'].value_counts().items()},
                   len(successful(data, include_baseline=True)), len(successful(data)),
                   len(partially_successful(data)))


def campaign_metrics(data: pd.DataFrame, by: Sequence[str] = ('conf', 'map')) -> pd.DataFrame:
    """Per-group metrics used to compare campaigns: runs, success rate, target found, mean actions, exploredRatio.

    Unlike the success tables this keeps every row (a run that explored nothing is a failure of the new system,
    not a tool glitch to filter out) and every configuration.
    """
    grouped = data.groupby(list(by))
    table = pd.DataFrame({
        'runs': grouped.size(),
        'success_rate': grouped['exploredArea'].apply(lambda s: float((s == 100).mean())),
        'target_found': grouped['targetFound'].mean(),
        'mean_actions': grouped['actionsTotal'].mean(),
        'mean_explored_area': grouped['exploredArea'].mean(),
        'explored_ratio': grouped['exploredRatio'].mean(),
    })
    return table


def conf_sort_key(names: Iterable[str]) -> List[str]:
    """Configuration names in numeric order (conf2 before conf10, conf7 before conf7.1)."""
    def key(name: str):
        digits = name[4:] if name.startswith('conf') else name
        parts = []
        for part in digits.split('.'):
            parts.append((0, int(part), '') if part.isdigit() else (1, 0, part))
        return (0 if name.startswith('conf') else 1, parts, name)
    return sorted(names, key=key)
