"""A new campaign's data folder through analyze and compare (against the 2022 simulation CSV when present)."""
import datetime

import pandas as pd
import pytest

from uav4pe_experiments import analyze, backends, campaign, cli, extract, paths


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


SIM_2022 = [p for p in paths.legacy_csvs() if p.name.startswith('simulation_')]


@pytest.mark.skipif(not SIM_2022, reason='the 2022 simulation CSV is not beside the workspace')
def test_compare_command_against_2022(conf0_campaign, tmp_path, capsys):
    out = tmp_path / 'comparison'
    assert cli.main(['compare', str(conf0_campaign), '--baseline', str(SIM_2022[0]), '--out', str(out)]) == 0
    text = (out / 'comparison.md').read_text()
    assert '| conf0 16A simulation 720 s | 100 % [76, 100] (n=12) | 100 % [34, 100] (n=2) | +0 points | 1 |' in text
    table = pd.read_csv(out / 'summary_by_conf_map_type.csv', dtype={'side': str})
    chosen = table[(table['map'] == 'map-16A') & (table['metric'] == 'actionsTotal') & (table['side'] == 'baseline')]
    assert chosen['value'].item() == pytest.approx(52.25)
    assert (out / 'success_by_conf_map_type.png').is_file() and (out / 'comparison.html').is_file()
    analysis = tmp_path / 'analysis'
    assert cli.main(['analyze', str(conf0_campaign), '--out', str(analysis)]) == 0
    assert '4 rows, 4 analysed' in capsys.readouterr().out
