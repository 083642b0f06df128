"""Studies of two or more campaigns: intervals, tests, like with like (run length), plots, HTML."""
import math
import re

import matplotlib

matplotlib.use('Agg')
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402
import pytest  # noqa: E402
from scipy import stats  # noqa: E402

from uav4pe_experiments import analyze, cli, compare, extract, paths, report  # noqa: E402


def _rows(conf, map_name, lengths, areas, actions, found=None, emergency=None, kind='simulation'):
    found = found if found is not None else [1] * len(areas)
    frame = pd.DataFrame({
        'type': kind, 'conf': conf, 'expFolder': 'Exp', 'map': map_name, 'expNumber': range(len(areas)),
        'targetFound': found, 'exploredArea': areas, 'takeoffsCount': 1, 'actionsTotal': actions,
        'actionsCount': '[0, 0, 0, 0, 0]', 'actionSequence': '[]', 'maxRunTime': lengths,
        'emergencyLandings': emergency if emergency is not None else [0] * len(areas)})
    return analyze._complete(frame)


def test_intervals_and_tests_are_the_textbook_ones():
    low, high = compare.wilson_interval(0, 10)
    assert low == 0.0 and high == pytest.approx(0.2775, abs=1e-4)
    low, high = compare.wilson_interval(5, 10)
    assert (low, high) == pytest.approx((0.2366, 0.7634), abs=1e-4)
    assert all(math.isnan(v) for v in compare.wilson_interval(0, 0))
    values = [1.0, 2.0, 3.0, 4.0]
    low, high = compare.mean_interval(values)
    half = stats.t.ppf(0.975, 3) * np.std(values, ddof=1) / 2
    assert (low, high) == pytest.approx((2.5 - half, 2.5 + half))
    assert math.isnan(compare.mean_interval([3.0])[0])
    _odds, p = compare.fisher_test(10, 10, 0, 10)
    assert p == pytest.approx(1.0825e-05, rel=1e-3)
    assert compare.mann_whitney_test([5, 5], [5, 5, 5]) == (3.0, 1.0)
    assert compare.holm_adjust([0.01, 0.04, math.nan, 0.03]) == pytest.approx([0.03, 0.06, math.nan, 0.06],
                                                                              nan_ok=True)


def test_runs_are_only_compared_with_runs_of_the_same_length():
    reference = compare.Side('old', pd.concat([
        _rows('conf7.1', 'map-16A', [600.0] * 6, [60.0] * 6, [58] * 6),
        _rows('conf7.1', 'map-16A', [720.0] * 6, [100.0] * 6, [70, 71, 70, 69, 71, 70]),
        _rows('conf7.1', 'map-16A', [np.nan] * 3, [50.0] * 3, [35] * 3)], ignore_index=True), ['old.csv'])
    new = compare.Side('new', _rows('conf7.1', 'map-16A', [720.0] * 5, [100.0, 100.0, 100.0, 90.0, 100.0],
                                    [60, 61, 62, 60, 59]), ['new/'])
    summary, tests = compare.study_tables([reference, new])
    assert set(summary['maxRunTime']) == {720.0}  # the 600 s runs have no partner; the unknown ones are out
    actions = tests[tests['metric'] == 'actionsTotal'].iloc[0]
    assert (actions['n'], actions['n_reference']) == (5, 6)
    assert actions['difference'] == pytest.approx(60.4 - 70.1667, abs=1e-3)  # not 60.4 - pooled 64.1
    assert actions['test'] == 'Mann-Whitney U test, two-sided'
    assert actions['p'] == pytest.approx(stats.mannwhitneyu([60, 61, 62, 60, 59], [70, 71, 70, 69, 71, 70],
                                                            alternative='two-sided').pvalue)
    success = tests[tests['metric'] == 'success'].iloc[0]
    assert success['test'] == "Fisher's exact test, two-sided" and success['difference'] == pytest.approx(-0.2)
    assert 'flightTime' not in set(tests['metric'])  # neither side measured it: n/a, not tested
    notes = compare.unmatched([reference, new])
    assert notes == ['old: 3 of 15 runs have no recorded run length and are left out of every comparison.']
    other = compare.Side('short', _rows('conf7.1', 'map-16A', [360.0] * 2, [40.0] * 2, [34] * 2), ['s.csv'])
    assert compare.unmatched([new, other])[-1] == ('conf7.1 map-16A simulation: not compared, the run lengths '
                                                   'differ (new 720 s, short 360 s).')
    assert compare.study_tables([new, other])[1].empty


def test_one_run_is_a_point_and_an_empty_group_keeps_its_place():
    figure, axis = plt.subplots()
    report.grouped_distributions(axis, {'a': {'x': [1.0, 2.0, 3.0], 'y': [2.0]}, 'b': {'x': [4.0, 5.0]}},
                                 ['a', 'b'], ['x', 'y'])
    boxes = [patch for patch in axis.patches]
    points = [line for line in axis.lines if line.get_marker() == 'D' and len(line.get_xdata())]
    assert len(boxes) == 2 and len(points) == 1  # no box of the single value
    assert [t.get_text() for t in axis.texts] == ['n=0']  # b has no y runs
    assert [t.get_text() for t in axis.get_xticklabels()] == ['a', 'b']
    plt.close(figure)


def test_share_figure_shows_every_category_with_bars_and_a_pie(monkeypatch, tmp_path):
    drawn = {}
    monkeypatch.setattr(report, 'save_figure', lambda figure, path: drawn.setdefault('figure', figure) and path)
    rows = pd.DataFrame({'map': ['map-16A', 'map-16A', 'map-16BD']})
    report._share_figure(rows, 'map', ['map-16A', 'map-16AD', 'map-16B', 'map-16BD'], 'x', tmp_path / 'x.png')
    bar_axis, pie_axis = drawn['figure'].axes
    assert [t.get_text() for t in bar_axis.get_xticklabels()] == ['16A', '16AD', '16B', '16BD']
    assert [round(p.get_height()) for p in bar_axis.patches] == [2, 0, 0, 1]
    assert [t.get_text() for t in pie_axis.get_legend().get_texts()] == ['16A: 2', '16AD: 0', '16B: 0', '16BD: 1']
    plt.close(drawn['figure'])


@pytest.fixture(scope='module')
def two_campaigns(tmp_path_factory):
    import datetime

    from uav4pe_experiments import backends, campaign
    root = tmp_path_factory.mktemp('study')
    for name, seed, length in (('first', 0, 120.0), ('second', 1, 120.0)):
        manifest = campaign.plan_campaign(root / name, ['conf0', 'conf7.1'], ['map-16A'], 3, 'sim', seed, length,
                                          datetime.datetime(2024, 5, 6, 7, 8, 9))
        campaign.run_campaign(manifest, backends.LocalBackend(2))
    return root


def test_compare_two_campaigns_writes_markdown_html_tables_and_figures(two_campaigns, tmp_path, monkeypatch):
    monkeypatch.chdir(two_campaigns)
    out = tmp_path / 'study'
    assert cli.main(['compare', 'first', 'second', '--out', str(out)]) == 0
    text = (out / 'comparison.md').read_text()
    assert text.startswith('# UAV4PE study: first vs second')
    assert 'first = `first` (6 runs); second = `second` (6 runs)' in text  # relative, as given
    assert str(two_campaigns) not in text and str(tmp_path) not in text
    assert "Fisher's exact test" in text and 'Mann-Whitney U test' in text
    assert '| conf7.1 16A simulation 120 s |' in text
    tests = pd.read_csv(out / 'tests_by_conf_map_type.csv')
    assert set(tests['metric']) == {'success', 'partial', 'exploredArea', 'actionsTotal', 'flightTime',
                                    'emergency', 'unsafe'}
    assert (tests['p_holm'] >= tests['p']).all()
    page = (out / 'comparison.html').read_text()
    images = re.findall(r'<img [^>]*src="([^"]*)"', page)
    assert images and all(src.startswith('data:image/png;base64,') for src in images)
    for name in re.findall(r'\]\(([^)]+\.png)\)', text):
        assert (out / name).read_bytes()[:4] == b'\x89PNG'
    assert cli.main(['compare', 'first', 'second', '--labels', 'a', '--out', str(tmp_path / 'bad')]) == 2
    assert cli.main(['compare', 'first', 'second', '--by', 'colour', '--out', str(tmp_path / 'bad')]) == 2
    assert not (tmp_path / 'bad').exists()


SIM_2022 = [p for p in paths.legacy_csvs() if p.name.startswith('simulation_')]


@pytest.mark.skipif(not SIM_2022, reason='the 2022 simulation CSV is not found')
def test_one_campaign_against_2022_uses_only_its_720_s_runs(two_campaigns, tmp_path):
    data = analyze.load_results(SIM_2022)
    conf71 = analyze.analysed(data)
    conf71 = conf71[(conf71['conf'] == 'conf7.1') & (conf71['map'] == 'map-16A')]
    assert set(conf71['maxRunTime'].dropna()) == {600.0, 720.0} and conf71['maxRunTime'].isna().any()
    new = analyze.frame_from_records(extract.read_campaign_results(two_campaigns / 'first'), 'first')
    new['maxRunTime'] = 720.0  # as if the campaign had run 720 s missions
    sides = [compare.Side('2022', analyze.analysed(data), [str(SIM_2022[0])]), compare.Side('new', new, ['first'])]
    _summary, tests = compare.study_tables(sides)
    actions = tests[(tests['metric'] == 'actionsTotal') & (tests['conf'] == 'conf7.1')].iloc[0]
    same_length = conf71[conf71['maxRunTime'] == 720.0]['actionsTotal']
    assert actions['n_reference'] == len(same_length) == 12
    assert actions['value_reference'] == pytest.approx(same_length.mean())
    assert abs(same_length.mean() - conf71['actionsTotal'].mean()) > 10  # what pooling would have mixed in
