"""Configuration search: objective, resumable SQLite study, best configuration accepted by run."""
import datetime

import pytest

from uav4pe_experiments import backends, campaign, cli, search
from uav4pe_experiments.campaign import CampaignError

pytest.importorskip('optuna')


def test_objectives():
    rows = [{'targetFound': 1, 'exploredArea': 100.0, 'actionsTotal': 50},
            {'targetFound': 0, 'exploredArea': 80.0, 'actionsTotal': 40},
            {'targetFound': 1, 'exploredArea': 60.0, 'actionsTotal': 0}]
    assert search.objective_value(rows, 'explored_ratio') == pytest.approx(2.0 / 3)
    assert search.objective_value(rows, 'success_rate') == pytest.approx(1.0 / 3)
    with pytest.raises(CampaignError, match='no results'):
        search.objective_value([], 'success_rate')


def _settings(tmp_path, trials, **overrides):
    options = dict(base_conf='conf7.1', maps=['map-16A'], runs=1, trials=trials, objective='explored_ratio',
                   study_db=tmp_path / 'study.db', study_name='t', work_dir=tmp_path / 'trials',
                   best_out=tmp_path / 'best.yaml', best_name='conf-best', seed=5, max_run_time_s=60.0)
    options.update(overrides)
    return search.SearchSettings(**options)


def test_study_resumes_and_writes_a_config_run_accepts(tmp_path):
    study = search.run_search(_settings(tmp_path, 2), lambda: backends.LocalBackend(1))
    assert len(study.trials) == 2
    first_params = [t.params for t in study.trials]
    study = search.run_search(_settings(tmp_path, 3), lambda: backends.LocalBackend(1))  # continue: one more
    assert len(study.trials) == 3
    assert [t.params for t in study.trials[:2]] == first_params
    assert study.trials[2].params != study.trials[0].params  # the resumed sampler does not replay trial 0
    # every trial ran on the same seeds (common random numbers)
    seeds = {row['run']['seed'] for row in _documents(tmp_path / 'trials')}
    assert len(seeds) == 1

    from uav4pe_mission_planner.config import load_config
    best = load_config(tmp_path / 'best.yaml')
    assert best.name == 'conf-best'
    assert best.discount == pytest.approx(study.best_params['discount'], abs=1e-4)
    assert best.rewards.exploring == pytest.approx(study.best_params['exploring'], abs=1e-3)
    for key, (low, high) in search.SEARCH_SPACE.items():
        assert low <= study.best_params[key] <= high
    manifest = campaign.plan_campaign(tmp_path / 'data', [str(tmp_path / 'best.yaml')], ['map-16B'], 1, 'sim', 0,
                                      60.0, datetime.datetime(2023, 1, 1))
    assert campaign.run_campaign(manifest, backends.LocalBackend(1)).present == 1

    with pytest.raises(CampaignError, match="study 't' was set up as"):
        search.run_search(_settings(tmp_path, 4, maps=['map-16B']), lambda: backends.LocalBackend(1))


def _documents(root):
    import json
    return [json.loads(p.read_text()) for p in root.rglob('*_result.json')]


def test_search_command_line(tmp_path, capsys):
    db = tmp_path / 's' / 'study.db'
    assert cli.main(['search', '--maps', 'map-16BD', '--runs', '1', '--trials', '1', '--max-run-time', '60',
                     '--study-db', str(db), '--workers', '1', '--quiet', '--objective', 'success_rate']) == 0
    out = capsys.readouterr().out
    assert 'best trial 0: success_rate = ' in out
    assert (tmp_path / 's' / 'conf-search-best.yaml').is_file()
    assert cli.main(['search', '--base', 'conf99', '--study-db', str(tmp_path / 'x.db'), '--quiet']) == 2
    assert "unknown configuration 'conf99'" in capsys.readouterr().err


def _always_crash(spec, config, grid_map, workdir):
    raise RuntimeError('simulator crashed')


def test_a_search_whose_trials_keep_failing_stops_with_the_reason(tmp_path):
    campaign.register_mode(campaign.ModeSpec('crash-test', 'simulation', _always_crash))
    try:
        with pytest.raises(CampaignError, match='3 trials in a row had failed runs .*simulator crashed'):
            search.run_search(_settings(tmp_path, 5, mode='crash-test'), lambda: backends.LocalBackend(1))
    finally:
        del campaign.MODES['crash-test']
