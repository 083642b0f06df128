"""The analysis against the paper: Tables 4, 5 and A3 recomputed from the 2022 CSVs and read from the paper text."""
import re

import pandas as pd
import pytest

from uav4pe_experiments import analyze, paths, report
from uav4pe_experiments.analyze import AnalysisError
from uav4pe_experiments.extract import CSV_COLUMNS
from paper_text import PAPER, STATS, assert_as_printed, paper_table4, paper_tokens_after

CSVS = paths.legacy_csvs()
needs_2022 = pytest.mark.skipif(len(CSVS) != 3 or PAPER is None or not PAPER.is_file(),
                                reason='the 2022 CSVs and the paper text are not beside the workspace')


@pytest.fixture(scope='module')
def data_2022():
    return analyze.load_results(CSVS)


@needs_2022
def test_table4_matches_the_paper(data_2022):
    ours = analyze.table4(data_2022)
    assert list(ours.columns) == list(analyze.NUMERIC_COLUMNS)
    printed = paper_table4()
    assert len(printed) == 40
    for (stat, column), token in printed.items():
        assert_as_printed(ours.loc[stat, column], token)


@needs_2022
def test_table5_matches_the_paper(data_2022):
    tokens = paper_tokens_after('Table 5. Summary of mean result')
    ours = analyze.table5(data_2022)
    position = tokens.index('map-16A')
    checked = 0
    current_map = None
    while checked < 12:
        if tokens[position].startswith('map-'):
            current_map = tokens[position]
            position += 1
        kind = tokens[position]
        values = tokens[position + 1: position + 6]
        for column, token in zip(analyze.NUMERIC_COLUMNS, values):
            # the paper prints 2 decimals (trailing zeros dropped; one cell, 52.222, has 3)
            assert abs(ours.loc[(current_map, kind), column] - float(token)) < 0.006, (current_map, kind, column)
        position += 6
        checked += 1
    assert len(ours) == 12


@needs_2022
def test_tableA3_matches_the_paper(data_2022):
    tokens = paper_tokens_after('Table A3. Total number of actions analysis of the configurations that yielded '
                                 'successful mission.')
    position = tokens.index('Type') + 1
    paper_rows = []
    while position + 10 <= len(tokens) and tokens[position].startswith('conf'):
        paper_rows.append(tokens[position: position + 10])
        position += 10
    ours = analyze.tableA3(data_2022)
    assert [(r[0], r[1]) for r in paper_rows] == list(ours.index)  # same groups in the same order (by mean)
    assert len(paper_rows) == 17
    for row in paper_rows:
        for stat, token in zip(STATS, row[2:]):
            assert_as_printed(ours.loc[(row[0], row[1]), stat], token)


@needs_2022
def test_section6_headline_counts(data_2022):
    text = ' '.join(PAPER.read_text(encoding='utf-8').split())
    stats = analyze.summary(data_2022)
    match = re.search(r'A total of (\d+) experiments were used for analysis, distributed into (\d+) experiments in '
                      r'simulation, (\d+) experiments in emulation and (\d+) real flights', text)
    assert (stats.analysed, stats.by_type['simulation'], stats.by_type['emulation'], stats.by_type['real']) == \
        tuple(int(g) for g in match.groups())
    assert f'just {stats.successful_all} (' in text
    assert f'{stats.successful_without_baseline} experiments were successful' in text
    assert f'the target was found in {stats.partially_successful} experiments' in text
    # conf7.1: eleven successful real flights, 32 in emulation and 20 in simulation
    a3 = analyze.tableA3(data_2022)
    assert [a3.loc[('conf7.1', kind), 'count'] for kind in ('real', 'emulation', 'simulation')] == [11, 32, 20]


@pytest.mark.skipif(len(CSVS) != 3, reason='the 2022 CSVs are missing')
def test_headline_counts_as_published(data_2022):
    """The paper's section 6 figures (facts from the publication), checked without needing its text."""
    stats = analyze.summary(data_2022)
    assert (stats.analysed, stats.by_type['simulation'], stats.by_type['emulation'], stats.by_type['real']) == \
        (2112, 1659, 409, 44)
    assert (stats.successful_all, stats.successful_without_baseline, stats.partially_successful) == (395, 299, 946)


def _csv(tmp_path, rows, name='r.csv'):
    path = tmp_path / name
    path.write_text('\t'.join(CSV_COLUMNS) + '\n' + ''.join('\t'.join(map(str, r)) + '\n' for r in rows))
    return path


def _row(conf='conf1', kind='simulation', map_name='map-16A', number=0, found=1, area=100.0, actions=50):
    return [kind, conf, 'Exp-x', map_name, number, found, area, 2, actions, [0, 0, actions, 0, 0], [2] * actions]


def test_filters_rates_and_explored_ratio(tmp_path):
    path = _csv(tmp_path, [
        _row(area=100.0, actions=50),                      # success
        _row(area=60.0, found=1, actions=40, number=1),    # partial success
        _row(area=60.0, found=0, actions=40, number=2),    # failure
        _row(area=0, found=0, actions=3, number=3),        # never took off: filtered out
        _row(conf='conf0', area=100.0, actions=48),        # baseline: not part of the success analysis
    ])
    data = analyze.load_results([path])
    assert list(data['exploredRatio']) == [2.0, 1.5, 0.0, 0.0, 100.0 / 48]
    stats = analyze.summary(data)
    assert (stats.rows, stats.analysed, stats.successful_all, stats.successful_without_baseline,
            stats.partially_successful) == (5, 4, 2, 1, 1)
    rates = analyze.success_rates(data, ['map'])
    assert rates.loc['map-16A', 'runs'] == 3
    assert rates.loc['map-16A', 'success_rate'] == pytest.approx(1 / 3)
    assert rates.loc['map-16A', 'partial_rate'] == pytest.approx(1 / 3)
    assert list(analyze.tableA3(data).index) == [('conf1', 'simulation')]


def test_bad_csvs_name_file_and_line(tmp_path):
    good = _row()
    missing = tmp_path / 'missing.csv'
    missing.write_text('\t'.join(c for c in CSV_COLUMNS if c != 'actionsTotal') + '\n')
    with pytest.raises(AnalysisError, match=r'missing.csv:1: missing column\(s\) actionsTotal'):
        analyze.load_results([missing])
    bad_number = _csv(tmp_path, [good, good[:6] + ['lots'] + good[7:]], 'number.csv')
    with pytest.raises(AnalysisError, match=r"number.csv:3: column exploredArea is not a number: 'lots'"):
        analyze.load_results([bad_number])
    bad_list = _csv(tmp_path, [good[:9] + ['[0, 1'] + good[10:]], 'list.csv')
    with pytest.raises(AnalysisError, match=r'list.csv:2: column actionsCount is not a list'):
        analyze.load_results([bad_list])
    with pytest.raises(AnalysisError, match=r'nothere.csv: no such file'):
        analyze.load_results([tmp_path / 'nothere.csv'])


def test_report_writes_tables_figures_and_markdown(tmp_path):
    rows = [_row(conf=c, kind=k, map_name=m, number=i, area=a, actions=40 + i)
            for i, (c, k, m, a) in enumerate([('conf7.1', 'simulation', 'map-16A', 100.0),
                                              ('conf7.1', 'emulation', 'map-16B', 100.0),
                                              ('conf8', 'real', 'map-16BD', 100.0),
                                              ('conf8', 'simulation', 'map-16AD', 70.0),
                                              ('conf0', 'simulation', 'map-16A', 100.0)])]
    data = analyze.load_results([_csv(tmp_path, rows)])
    out = tmp_path / 'report'
    path = report.analysis_report(data, ['r.csv'], out)
    text = path.read_text()
    for heading in ('Table 4', 'Table 5', 'Table A3', 'Figure 17', 'Figure 18', 'Figure 19'):
        assert heading in text
    pngs = sorted(p.name for p in out.glob('*.png'))
    assert len(pngs) == 7
    for name in pngs:
        assert f']({name})' in text
        assert (out / name).read_bytes()[:8] == b'\x89PNG\r\n\x1a\n'
    page = (out / 'report.html').read_text()
    assert page.count('src="data:image/png;base64,') == 7 and page.count('<table>') >= 9
    assert 'Figure 15a' in page and '<code>r.csv</code>' in page
    table = pd.read_csv(out / 'tableA3_actions_successful.csv')
    assert list(table['conf']) == ['conf7.1', 'conf7.1', 'conf8']  # by mean actions 40, 41, 42; conf0 left out
    assert not list(out.glob('.*'))  # no temporary files left


def test_conf_names_sort_numerically():
    assert analyze.conf_sort_key(['conf10', 'conf7.1', 'conf2', 'conf7', 'conf7.10', 'conf7.9', 'best']) == \
        ['conf2', 'conf7', 'conf7.1', 'conf7.9', 'conf7.10', 'conf10', 'best']


@pytest.mark.skipif(len(CSVS) != 3, reason='the 2022 CSVs are missing')
def test_figure19_comes_from_the_five_folders_the_notebook_chose(data_2022):
    """conf7.1 real 37.0 actions (the paper's value), not the 35.18 of all real folders."""
    table = analyze.cross_platform_by_type(data_2022)
    means = {key: round(value, 1) for key, value in table['mean'].items()}
    assert means == {('conf7.1', 'emulation'): 50.2, ('conf7.1', 'real'): 37.0, ('conf7.1', 'simulation'): 65.9,
                     ('conf8', 'emulation'): 35.0, ('conf8', 'real'): 42.0, ('conf8', 'simulation'): 55.4}
    every_folder = analyze.cross_platform_by_type(data_2022, folders={})
    assert round(every_folder.loc[('conf7.1', 'real'), 'mean'], 2) == 35.18
