"""Campaigns: layout, seeds, mode dispatch, bad names, resume after an interruption, worker-count independence."""
import datetime
import json
import os
import signal
import subprocess
import sys
import time

import pytest

from uav4pe_environments import resources

from uav4pe_experiments import backends, campaign, cli, extract, paths
from uav4pe_experiments.campaign import CampaignError

NOW = datetime.datetime(2022, 9, 24, 18, 15, 45)
SHORT_S = 120.0  # 12 decisions per run: enough to differ between seeds, fast enough for tests


def _plan(tmp_path, **overrides):
    options = dict(confs=['conf7.1'], maps=['map-16A', 'map-16BD'], runs=2, mode='sim', base_seed=7,
                   max_run_time_s=SHORT_S, now=NOW)
    options.update(overrides)
    return campaign.plan_campaign(tmp_path, **options)


def _results(root):
    """{run key: result document without the wall-clock timing}, and a check that nothing else is there."""
    documents = {}
    for path in sorted(root.rglob('*_result.json')):
        document = json.loads(path.read_text())
        del document['mission']['timing']
        documents[str(path.relative_to(root))] = document
    leftovers = [p for p in root.rglob('.*')]
    assert not leftovers, leftovers
    return documents


def test_seeds_depend_only_on_base_conf_map_run():
    seed = campaign.derive_seed(0, 'conf7.1', 'map-16A', 3)
    assert seed == campaign.derive_seed(0, 'conf7.1', 'map-16A', 3)
    assert 0 <= seed < 2 ** 31
    others = {campaign.derive_seed(*key) for key in [(1, 'conf7.1', 'map-16A', 3), (0, 'conf8', 'map-16A', 3),
                                                     (0, 'conf7.1', 'map-16B', 3), (0, 'conf7.1', 'map-16A', 4)]}
    assert seed not in others and len(others) == 4


def test_layout_manifest_and_rows(tmp_path):
    manifest = _plan(tmp_path)
    exp = tmp_path / 'simulation' / 'conf7.1' / 'Exp-22-09-24T18-15-45'
    assert (exp / 'conf7.1.yaml').is_file()
    assert manifest.path == tmp_path / 'campaign-22-09-24T18-15-45.json'
    assert campaign.load_manifest(tmp_path) == manifest
    progress = campaign.run_campaign(manifest, backends.LocalBackend(1))
    assert (progress.present, progress.done, progress.failed) == (4, 4, 0)
    for map_name in ('map-16A', 'map-16BD'):
        for k in range(2):
            assert (exp / map_name / f'{map_name}_logRun_N{k}_.jsonl').stat().st_size > 0
            assert (exp / map_name / f'{map_name}_logRun_N{k}_result.json').is_file()
    assert 'Experiment  maxRunTime:  120' in (exp / 'times.txt').read_text()
    rows = [r.to_row() for r in extract.read_campaign_results(tmp_path)]
    assert [row[:5] for row in rows] == [['simulation', 'conf7.1', 'Exp-22-09-24T18-15-45', m, str(k)]
                                         for m in ('map-16A', 'map-16BD') for k in range(2)]
    for row in rows:
        sequence = json.loads(row[10])
        assert int(row[8]) == len(sequence) == 12 and json.loads(row[9]) == [sequence.count(a) for a in range(5)]
    # a second campaign started in the same second gets the next free time stamp, never the same folder
    assert _plan(tmp_path).confs[0].exp_dir.endswith('Exp-22-09-24T18-15-46')


def test_resume_after_stop_gives_every_run_once_and_the_same_results(tmp_path):
    reference = tmp_path / 'reference'
    campaign.run_campaign(_plan(reference), backends.LocalBackend(1))
    interrupted = tmp_path / 'interrupted'
    manifest = _plan(interrupted)
    calls = {'n': 0}

    def stop_after_first_run():
        calls['n'] += 1
        return calls['n'] > 1

    first = campaign.run_campaign(manifest, backends.LocalBackend(1), should_stop=stop_after_first_run)
    assert first.present == 1
    assert not list(interrupted.rglob('times.txt'))  # only a complete campaign gets its times.txt
    resumed = campaign.run_campaign(campaign.load_manifest(interrupted), backends.LocalBackend(1))
    assert (resumed.already_done, resumed.done, resumed.present) == (1, 3, 4)
    assert _results(interrupted) == _results(reference)
    again = campaign.run_campaign(campaign.load_manifest(interrupted), backends.LocalBackend(1))
    assert (again.already_done, again.done) == (4, 0)


def test_worker_count_does_not_change_results(tmp_path):
    serial, pooled = tmp_path / 'serial', tmp_path / 'pooled'
    campaign.run_campaign(_plan(serial, runs=1), backends.LocalBackend(1))
    campaign.run_campaign(_plan(pooled, runs=1), backends.LocalBackend(2))
    assert _results(serial) == _results(pooled)
    different_seed = tmp_path / 'seed8'
    campaign.run_campaign(_plan(different_seed, runs=1, base_seed=8), backends.LocalBackend(1))
    assert _results(different_seed) != _results(serial)


def test_modes_are_a_dispatch_table(tmp_path):
    assert set(campaign.MODES) >= {'sim', 'ros-sim', 'emulation'}
    for name in ('sim', 'ros-sim', 'emulation'):
        assert callable(campaign.mode_spec(name).resolve())
    with pytest.raises(CampaignError, match="unknown mode 'gazebo': expected one of sim, ros-sim, emulation"):
        _plan(tmp_path, mode='gazebo')
    campaign.register_mode(campaign.ModeSpec('broken-test', 'simulation', 'uav4pe_experiments.nothere:run'))
    try:
        with pytest.raises(CampaignError, match='mode broken-test: cannot load its runner'):
            _plan(tmp_path, mode='broken-test')
    finally:
        del campaign.MODES['broken-test']
    assert not list(tmp_path.iterdir())


@pytest.mark.parametrize('overrides, message', [
    ({'confs': ['conf99']}, "unknown configuration 'conf99'"),
    ({'confs': ['missing.yaml']}, 'missing.yaml: no such configuration file'),
    ({'maps': ['map-99']}, "unknown map 'map-99'"),
    ({'runs': 0}, '--runs must be at least 1'),
    ({'confs': ['conf7.1', 'conf7.1']}, 'configuration names repeat'),
    ({'navigation': 'navigation_fast'}, "--navigation: unknown navigation settings 'navigation_fast'"),
])
def test_bad_names_fail_before_anything_is_written(tmp_path, overrides, message):
    with pytest.raises(CampaignError, match=message):
        _plan(tmp_path, **overrides)
    assert not list(tmp_path.iterdir())


def test_a_bad_manifest_is_named(tmp_path, capsys):
    bad = tmp_path / 'campaign-22-01-01T00-00-00.json'
    bad.write_text('{"format": "something else"}')
    assert cli.main(['run', '--resume', str(bad)]) == cli.EXIT_BAD_INPUT
    assert 'campaign-22-01-01T00-00-00.json: not a campaign manifest' in capsys.readouterr().err
    assert cli.main(['run', '--conf', 'conf7.1', '--mode', 'gazebo', '--out', str(tmp_path / 'x')]) == 2
    assert "unknown mode 'gazebo'" in capsys.readouterr().err


def _wait_for(condition, timeout_s, what):
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        if condition():
            return
        time.sleep(0.05)
    pytest.fail(f'timed out waiting for {what}')


def _signal_after_results(proc, out, count, stop_signal, timeout_s):
    """Send ``stop_signal`` to the campaign's process group once ``count`` results exist, while runs are still to
    do however loaded the machine is: the group is stopped (SIGSTOP) while the results are counted, so it can only
    progress during the short gaps between two looks, never between the count and the signal."""
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        os.killpg(proc.pid, signal.SIGSTOP)
        present = len(list(out.rglob('*_result.json')))
        if present >= count:
            os.killpg(proc.pid, stop_signal)  # delivered when the group continues (SIGKILL: at once)
            os.killpg(proc.pid, signal.SIGCONT)
            return present
        os.killpg(proc.pid, signal.SIGCONT)
        time.sleep(0.05)
    pytest.fail(f'timed out waiting for {count} results')


@pytest.mark.parametrize('stop_signal', [signal.SIGINT, signal.SIGKILL])
def test_cli_run_interrupted_then_resumed(tmp_path, stop_signal):
    """Ctrl-C (SIGINT to the process group, as a terminal sends it) or kill -9; --resume completes the set."""
    out = tmp_path / 'data'
    command = [sys.executable, '-m', 'uav4pe_experiments.cli', 'run', '--conf', 'conf7.1', '--maps', 'map-16A',
               'map-16B', '--runs', '6', '--max-run-time', '720', '--workers', '2', '--out', str(out), '--quiet']
    # Ctrl-C as a terminal's foreground job gets it: a test command started as a background job (by a shell
    # without job control) has SIGINT ignored, and a child keeps that
    proc = subprocess.Popen(command, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            start_new_session=True, preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    try:
        at_signal = _signal_after_results(proc, out, 2, stop_signal, 120)
        assert at_signal < 12, 'every run was done when the signal was sent'
        _, err = proc.communicate(timeout=60)
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait()
    if stop_signal == signal.SIGINT:
        assert proc.returncode == 130, 'results at the signal: %d; stderr: %s' % (at_signal, err[-2000:])
        assert 'Continue with: uav4pe-experiments run --resume' in err
    else:
        assert proc.returncode == -signal.SIGKILL
    present = len(list(out.rglob('*_result.json')))
    assert 2 <= present < 12
    assert cli.main(['run', '--resume', '--out', str(out), '--workers', '2', '--quiet']) == 0
    results = sorted(p.name for p in out.rglob('*_result.json'))
    assert results == sorted(f'{m}_logRun_N{k}_result.json' for m in ('map-16A', 'map-16B') for k in range(6))
    assert len(list(out.rglob('*_.jsonl'))) == 12
    assert not [p for p in out.rglob('*') if p.name.startswith('.')]


class _InterruptedFinalizer:
    """Ctrl-C handled while a finalizer runs: the handler's KeyboardInterrupt is raised inside ``__del__``, where
    Python prints it ("Exception ignored in") and drops it."""

    def __del__(self):
        os.kill(os.getpid(), signal.SIGINT)
        deadline = time.monotonic() + 10.0
        while time.monotonic() < deadline:  # bytecode runs here, so the handler runs here
            pass


@pytest.fixture
def default_sigint():
    """SIGINT handled as Python does by default (a test worker may have it ignored), restored afterwards."""
    previous = signal.signal(signal.SIGINT, signal.default_int_handler)
    yield
    signal.signal(signal.SIGINT, previous)


def _record_dropped(monkeypatch):
    dropped = []
    monkeypatch.setattr(sys, 'unraisablehook', lambda unraisable: dropped.append(unraisable.exc_type))
    return dropped


def test_a_ctrl_c_dropped_by_a_finalizer_is_still_recorded(monkeypatch, default_sigint):
    dropped = _record_dropped(monkeypatch)
    with campaign.ctrl_c_recorded() as stop:
        _InterruptedFinalizer()   # finalized at once; no KeyboardInterrupt comes out of it
        assert dropped == [KeyboardInterrupt] and stop.is_set()
    assert signal.getsignal(signal.SIGINT) is signal.default_int_handler   # the previous handler is back


def test_an_ignored_sigint_stays_ignored():
    previous = signal.signal(signal.SIGINT, signal.SIG_IGN)
    try:
        with campaign.ctrl_c_recorded() as stop:
            assert signal.getsignal(signal.SIGINT) is signal.SIG_IGN
            os.kill(os.getpid(), signal.SIGINT)
        assert not stop.is_set() and signal.getsignal(signal.SIGINT) is signal.SIG_IGN
    finally:
        signal.signal(signal.SIGINT, previous)


def test_a_campaign_stops_on_a_ctrl_c_whose_interrupt_was_dropped(tmp_path, monkeypatch, default_sigint):
    """The Ctrl-C arrives while the first progress report runs (a finalizer drops its KeyboardInterrupt): no run
    starts after it, and run_campaign raises KeyboardInterrupt at the end, as for any Ctrl-C."""
    dropped = _record_dropped(monkeypatch)
    manifest = _plan(tmp_path, maps=['map-16A'])
    reports = []

    def on_progress(progress):
        reports.append(progress.present)
        if len(reports) == 1:
            _InterruptedFinalizer()

    with pytest.raises(KeyboardInterrupt):
        campaign.run_campaign(manifest, backends.LocalBackend(1), on_progress)
    assert dropped == [KeyboardInterrupt] and not list(tmp_path.rglob('*_result.json'))
    assert signal.getsignal(signal.SIGINT) is signal.default_int_handler
    assert campaign.run_campaign(manifest, backends.LocalBackend(1)).present == 2   # resumed: the same runs


def test_cli_run_stops_on_a_ctrl_c_whose_interrupt_was_dropped(tmp_path, monkeypatch, capsys, default_sigint):
    """The command ends as interrupted (exit 130, the resume line) and --resume completes it."""
    dropped = _record_dropped(monkeypatch)
    real = cli.progress_printer

    def printer_that_drops_an_interrupt(quiet, description):
        update, close = real(quiet, description)

        def update_once(progress):
            update(progress)
            if not dropped:
                _InterruptedFinalizer()
        return update_once, close

    monkeypatch.setattr(cli, 'progress_printer', printer_that_drops_an_interrupt)
    out = tmp_path / 'data'
    assert cli.main(['run', '--conf', 'conf7.1', '--maps', 'map-16A', '--runs', '2', '--max-run-time', '120',
                     '--workers', '1', '--out', str(out), '--quiet']) == 130
    assert 'Continue with: uav4pe-experiments run --resume' in capsys.readouterr().err
    assert dropped == [KeyboardInterrupt] and not list(out.rglob('*_result.json'))
    monkeypatch.setattr(cli, 'progress_printer', real)
    assert cli.main(['run', '--resume', '--out', str(out), '--workers', '1', '--quiet']) == 0
    assert len(list(out.rglob('*_result.json'))) == 2


_FAILURES = {'left': 0}


def _fail_once_on_run_1(spec, config, grid_map, workdir):
    if spec.run_index == 1 and _FAILURES['left'] > 0:
        _FAILURES['left'] -= 1
        raise RuntimeError('simulated crash')
    return campaign.MODES['sim'].resolve()(spec, config, grid_map, workdir)


def test_a_failing_run_is_reported_and_retried_by_resume(tmp_path):
    campaign.register_mode(campaign.ModeSpec('flaky-test', 'simulation', _fail_once_on_run_1))
    try:
        _FAILURES['left'] = 1
        manifest = _plan(tmp_path, mode='flaky-test', maps=['map-16A'])
        progress = campaign.run_campaign(manifest, backends.LocalBackend(1))
        assert (progress.done, progress.failed) == (1, 1)
        assert 'RuntimeError: simulated crash' in progress.errors[0]
        exp = tmp_path / manifest.confs[0].exp_dir / 'map-16A'
        assert (exp / 'map-16A_logRun_N1_error.txt').is_file()
        assert not (exp / 'map-16A_logRun_N1_result.json').exists()
        resumed = campaign.run_campaign(campaign.load_manifest(tmp_path), backends.LocalBackend(1))
        assert (resumed.already_done, resumed.done, resumed.failed) == (1, 1, 0)
        assert not (exp / 'map-16A_logRun_N1_error.txt').exists()
    finally:
        del campaign.MODES['flaky-test']


ORIGINAL_CFG = paths.legacy_data_dir() / 'configurations' / 'conf7.2.cfg'


@pytest.mark.skipif(not ORIGINAL_CFG.is_file(), reason='the original configuration files are not beside the workspace')
def test_an_original_ini_configuration_runs(tmp_path):
    manifest = _plan(tmp_path, confs=[str(ORIGINAL_CFG)], maps=['map-16B'], runs=1)
    assert manifest.confs[0].copy.endswith('conf7.2/Exp-22-09-24T18-15-45/conf7.2.cfg')
    assert campaign.run_campaign(manifest, backends.LocalBackend(1)).present == 1


class _RecordingBackend:
    """Completes each run at once with a made-up result; records how many runs were ever in flight together."""

    window = 3

    def __init__(self):
        import concurrent.futures
        self._futures = concurrent.futures
        self.pending = []
        self.most_in_flight = 0

    def submit(self, spec):
        future = self._futures.Future()
        self.pending.append((future, spec))
        self.most_in_flight = max(self.most_in_flight, len(self.pending))
        return future

    def wait_any(self, futures):
        future, spec = self.pending.pop(0)
        mission = {'targetFound': 1, 'exploredArea': 100.0 if spec.run_index % 2 else 50.0, 'takeoffsCount': 1,
                   'actionSequence': [2, 2, 4]}
        row = campaign.csv_row(spec, 'Exp', mission)
        document = {'format': campaign.RESULT_FORMAT, 'csv_row': row, 'mission': dict(mission, timing={})}
        future.set_result(campaign.RunPayload(spec.key, json.dumps(document), b'x\x9c\x03\x00\x00\x00\x00\x01',
                                              row['exploredArea'] == 100))
        return {future}

    def close(self, cancel=False):
        pass


def test_runs_stream_through_a_bounded_window(tmp_path):
    manifest = _plan(tmp_path, runs=10)
    backend = _RecordingBackend()
    seen = []
    progress = campaign.run_campaign(manifest, backend, lambda p: seen.append((p.present, p.successes)))
    assert backend.most_in_flight == backend.window
    assert (progress.present, progress.successes) == (20, 10)
    assert seen[-1] == (20, 10) and [p for p, _ in seen] == sorted(p for p, _ in seen)


def test_ros_sim_mode_runs_the_same_missions_as_sim(tmp_path):
    """A small campaign through roslaunch (ros-sim) gives the headless simulator's Table 3 results, run for run."""
    plans = {}
    for mode in ('sim', 'ros-sim'):
        plans[mode] = _plan(tmp_path / mode, confs=['conf7.1'], maps=['map-16AD'], runs=2, mode=mode)
        campaign.run_campaign(plans[mode], backends.LocalBackend(1))
    rows = {}
    for mode in plans:
        paths = sorted((tmp_path / mode).rglob('*_result.json'))
        assert len(paths) == 2
        rows[mode] = [json.loads(p.read_text())['csv_row'] for p in paths]
    for ros, headless in zip(rows['ros-sim'], rows['sim']):
        for key in ('targetFound', 'exploredArea', 'takeoffsCount', 'actionsTotal', 'actionsCount',
                    'actionSequence'):
            assert ros[key] == headless[key], key
    assert rows['sim'][0]['actionSequence'] != rows['sim'][1]['actionSequence'], "the two seeds should differ"


def test_a_campaign_runs_with_the_navigation_preset_it_records(tmp_path, capsys):
    out = tmp_path / 'data'
    assert cli.main(['run', '--conf', 'conf0', '--maps', 'map-16A', '--runs', '1', '--workers', '1', '--quiet',
                     '--max-run-time', '60', '--navigation', 'navigation_as_run', '--out', str(out)]) == 0
    assert 'navigation navigation_as_run' in capsys.readouterr().err
    manifest = campaign.load_manifest(out)
    assert manifest.navigation == 'navigation_as_run'
    copy = out / manifest.confs[0].navigation_copy
    assert copy.name == 'navigation-settings.yaml' and 'execution: as_run' in copy.read_text()
    (spec,) = list(manifest.specs())
    assert spec.navigation == 'navigation_as_run' and spec.navigation_config().execution == 'as_run'
    (document,) = _results(out).values()
    mission = document['mission']
    assert mission['navigationSettings'] == 'navigation_as_run' and mission['strategy'] == 'as_run'
    assert mission['batteryModel'] == 'constant' and document['run']['navigation'] == 'navigation_as_run'
    # the default is the published behaviour, and a resumed campaign keeps what it was planned with
    default = _plan(tmp_path / 'default')
    assert default.navigation == 'navigation' and 'strategy: paper' in (
        tmp_path / 'default' / default.confs[0].navigation_copy).read_text()
    assert cli.main(['run', '--resume', '--out', str(out), '--navigation', 'navigation']) == cli.EXIT_BAD_INPUT
    assert 'do not give --conf or --navigation' in capsys.readouterr().err


def test_a_campaign_on_a_users_map_and_navigation_file(tmp_path):
    """Map and navigation files travel to the workers as text; manifest, rows and results record them, and the
    runs are those of the simulator with the same settings."""
    import yaml

    from uav4pe_experiments.simulator import run_mission
    ring = tmp_path / 'inputs' / 'ring.map'
    ring.parent.mkdir()
    ring.write_text('name: ring\ncell_size_m: 0.25\nstart_cell: 2 3\ngrid:\nXXXXXXXXX\nXUUUUUUUX\nXUGGGUUTX\n'
                    'XUUUUUUUX\nXXXXXXXXX\n')
    nav = tmp_path / 'inputs' / 'slow.yaml'
    settings = yaml.safe_load(resources.find('uav4pe_navigation', 'config', 'navigation.yaml').read_text())
    settings['flight_goals']['velocity_horizontal_m_s'] = 0.4
    nav.write_text(yaml.safe_dump(settings))
    manifest = campaign.plan_campaign(tmp_path / 'data', ['conf7.1'], [str(ring), 'map-16A'], 1, 'sim', 0, 60.0,
                                      datetime.datetime(2024, 2, 3, 4, 5, 6), navigation=str(nav))
    ring.unlink()  # the campaign keeps its own copies
    nav.unlink()
    loaded = campaign.load_manifest(manifest.path)
    assert (loaded.maps, loaded.navigation, loaded.vision) == (['ring', 'map-16A'], str(nav), False)
    assert (tmp_path / 'data' / loaded.map_files['ring']).is_file()
    assert campaign.run_campaign(loaded, backends.LocalBackend(1)).present == 2
    rows = {row['map']: row for row in campaign.result_rows(tmp_path / 'data')}
    assert rows['ring']['mapFile'] == str(ring) and rows['map-16A']['mapFile'] == ''
    assert {row['navigation'] for row in rows.values()} == {str(nav)}
    spec = next(s for s in loaded.specs() if s.map_name == 'ring')
    direct = run_mission('conf7.1', campaign._load_map('ring', spec.map_text), spec.seed, max_run_time_s=60.0,
                         navigation=spec.navigation_config())
    assert rows['ring']['actionSequence'] == direct.actionSequence
    assert rows['ring']['exploredArea'] == direct.exploredArea
    default = run_mission('conf7.1', campaign._load_map('ring', spec.map_text), spec.seed, max_run_time_s=60.0)
    assert default.pathLength_m != direct.pathLength_m  # the settings file changed the flight


def test_bad_navigation_and_map_names_leave_nothing(tmp_path):
    for options, message in ((dict(navigation='warp'), "--navigation: unknown navigation settings 'warp'"),
                             (dict(maps=['nowhere.map']), '--maps: nowhere.map: map file not found')):
        args = dict(out=tmp_path / 'data', confs=['conf0'], maps=['map-16A'], runs=1, mode='sim', base_seed=0,
                    max_run_time_s=None, now=datetime.datetime(2023, 1, 1))
        args.update(options)
        with pytest.raises(CampaignError, match=message):
            campaign.plan_campaign(**args)
        assert not (tmp_path / 'data').exists()
