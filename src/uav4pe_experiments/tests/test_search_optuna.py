"""Configuration search: objective, resumable SQLite study, best configuration accepted by run."""
import datetime
import re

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
    assert best.rewards.exploring == pytest.approx(study.best_params['rewards.exploring'], abs=1e-3)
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


def test_a_search_over_solver_settings_on_a_users_map_and_navigation(tmp_path):
    space = tmp_path / 'space.yaml'
    space.write_text('max_depth: {low: 3, high: 12, int: true}\nsolver.tree_queries: {low: 50, high: 400, int: true, '
                     'log: true}\nsolver.exploration_constant: [0.5, 20]\n')
    ring = tmp_path / 'ring.map'
    ring.write_text('name: ring\ncell_size_m: 0.25\nstart_cell: 2 3\ngrid:\nXXXXXXXX\nXUUUUUUX\nXUGGGUTX\n'
                    'XUUUUUUX\nXXXXXXXX\n')
    settings = _settings(tmp_path, 2, maps=[str(ring)], navigation='navigation_as_run',
                         space=search.load_search_space(space))
    study = search.run_search(settings, lambda: backends.LocalBackend(1))
    assert all(set(t.params) == {'max_depth', 'solver.tree_queries', 'solver.exploration_constant'}
               for t in study.trials)
    documents = _documents(tmp_path / 'trials')
    assert {d['csv_row']['map'] for d in documents} == {'ring'}
    assert {d['csv_row']['navigation'] for d in documents} == {'navigation_as_run'}
    assert {d['mission']['treeQueriesTotal'] // d['csv_row']['actionsTotal'] for d in documents} == \
        {t.params['solver.tree_queries'] for t in study.trials}
    from uav4pe_mission_planner.config import load_config
    best = load_config(tmp_path / 'best.yaml')
    assert best.max_depth == study.best_params['max_depth']
    assert best.solver.tree_queries == study.best_params['solver.tree_queries']
    assert best.rewards.exploring == 50.0  # not searched: the base configuration's


@pytest.mark.parametrize('text, message', [
    ('rewards.speed: [0, 1]\n', "key 'rewards.speed' cannot be searched"),
    ('discount: [0.9, 0.5]\n', 'key discount: low (0.9) must be below high (0.5)'),
    ('max_depth: {low: 1.5, high: 3, int: false}\n', 'key max_depth: an integer parameter'),
    ('solver.exploration_constant: {low: 0, high: 3, log: true}\n', 'a log range needs low > 0'),
    ('- discount\n', 'must be a mapping'),
])
def test_bad_search_space_files_are_named(tmp_path, text, message):
    path = tmp_path / 'space.yaml'
    path.write_text(text)
    with pytest.raises(CampaignError, match=re.escape(f'{path}: ') + '.*' + re.escape(message)):
        search.load_search_space(path)
