"""A new campaign's data folder through analyze and compare (against the 2022 simulation CSV when present)."""
import datetime

import pandas as pd
import pytest

from uav4pe_experiments import analyze, backends, campaign, cli, compare, extract, paths


@pytest.fixture(scope='module')
def conf0_campaign(tmp_path_factory):
    root = tmp_path_factory.mktemp('campaign')
    manifest = campaign.plan_campaign(root, ['conf0'], ['map-16A', 'map-16B'], 2, 'sim', 0, None,
                                      datetime.datetime(2023, 3, 1, 12, 0, 0))
    assert campaign.run_campaign(manifest, backends.LocalBackend(1)).present == 4
    return root


def test_campaign_folder_analysis_equals_its_extracted_csv(conf0_campaign, tmp_path):
    csv_path = tmp_path / 'new.csv'
    extract.write_csv(extract.read_campaign_results(conf0_campaign), csv_path)
    from_csv = analyze.load_results([csv_path])
    from_folder = analyze.frame_from_records(extract.read_campaign_results(conf0_campaign), 'folder')
    columns = list(extract.CSV_COLUMNS[:9]) + ['exploredRatio']
    pd.testing.assert_frame_equal(from_csv[columns], from_folder[columns], check_dtype=False)
    assert (from_folder['exploredArea'] == 100).all()  # Explore-only always completes at 720 s


def test_side_by_side_states_differences():
    new = pd.DataFrame({'conf': ['conf8'] * 2, 'map': ['map-16A'] * 2, 'type': ['simulation'] * 2,
                        'exploredArea': [100.0, 50.0], 'targetFound': [1, 1], 'actionsTotal': [40, 50]})
    old = pd.DataFrame({'conf': ['conf8'] * 4, 'map': ['map-16A'] * 4, 'type': ['simulation'] * 4,
                        'exploredArea': [100.0, 20.0, 20.0, 0.0], 'targetFound': [1, 0, 0, 0],
                        'actionsTotal': [60, 60, 60, 3]})
    for frame in (new, old):
        frame['exploredRatio'] = analyze.explored_ratio(frame)
    table = compare.side_by_side(new, old)
    row = table.loc[('conf8', 'map-16A')]
    assert row['runs_2022'] == 3  # the exploredArea = 0 run is the paper's filtered glitch
    assert row['success_rate_diff'] == pytest.approx(0.5 - 1 / 3)
    assert row['mean_actions_diff'] == pytest.approx(45 - 60)
    [sentence] = compare.statements(table)
    assert sentence.startswith('- conf8 map-16A (2 new vs 3 runs in 2022): success 50 % vs 33 % (+17 points); '
                               'target found 100 % vs 33 % (+67 points); actions 45.00 vs 60.00 (-15.00)')


SIM_2022 = [p for p in paths.legacy_csvs() if p.name.startswith('simulation_')]


@pytest.mark.skipif(not SIM_2022, reason='the 2022 simulation CSV is not beside the workspace')
def test_compare_command_against_2022(conf0_campaign, tmp_path, capsys):
    out = tmp_path / 'comparison'
    assert cli.main(['compare', str(conf0_campaign), '--baseline', str(SIM_2022[0]), '--out', str(out)]) == 0
    text = (out / 'comparison.md').read_text()
    assert '- conf0 map-16A (2 new vs 12 runs in 2022): success 100 % vs 100 % (+0 points)' in text
    table = pd.read_csv(out / 'comparison_by_conf_map.csv')
    assert table.loc[table['map'] == 'map-16A', 'mean_actions_2022'].item() == pytest.approx(52.25)
    assert (out / 'compare_success.png').is_file()
    analysis = tmp_path / 'analysis'
    assert cli.main(['analyze', str(conf0_campaign), '--out', str(analysis)]) == 0
    assert '4 rows, 4 analysed' in capsys.readouterr().out
