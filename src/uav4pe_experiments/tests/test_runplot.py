"""A picture of every run: the traced series agree with the result, the PNG is written, bad files are named."""
import json

import pytest

from uav4pe_environments.maps import load_map
from uav4pe_navigation.recorder import MissionRecorder

from uav4pe_experiments import cli, runplot, sim_cli
from uav4pe_experiments.simulator import run_mission

PNG = b'\x89PNG\r\n\x1a\n'


@pytest.fixture(scope='module')
def flown(tmp_path_factory):
    out = tmp_path_factory.mktemp('run')
    result = run_mission(conf='conf7.1', map_name='map-16AD', seed=4, out_dir=out, max_run_time_s=400.0)
    return out / result.eventLog.replace('.events.jsonl', '.result.json'), result


def test_trace_agrees_with_the_result(flown):
    path, result = flown
    record, events, _log = runplot.read_run(path)
    grid = load_map('map-16AD')
    trace = runplot.trace_run(record, events, grid)
    assert [d['action'] for d in trace.decisions] == result.actionSequence
    assert len(trace.takeoffs) == result.takeoffsCount
    assert len(trace.emergencies) == result.emergencyLandings
    assert 100.0 * len(trace.explored_cells) / grid.explorable_count == pytest.approx(result.exploredArea, abs=0.01)
    assert trace.explored[-1] == (result.missionTime_s, result.exploredArea)
    assert trace.end_t == result.missionTime_s
    rows, cols = grid.shape
    assert ((trace.path_rc >= -0.5) & (trace.path_rc <= [rows - 0.5, cols - 0.5])).all()
    assert trace.path_from_track and trace.battery_from_track  # the mission loop logs track events
    assert min(b for _, b in trace.battery) == pytest.approx(result.lowestBattery, abs=0.01)
    track_times = [e['t'] for e in events if e['event'] == 'track']
    assert all(later - earlier >= 1.0 - 1e-9 for earlier, later in zip(track_times, track_times[1:]))


def test_plot_is_written_beside_the_result(flown, tmp_path):
    path, _result = flown
    png = runplot.plot_run(path)
    assert png == path.with_name(path.name.replace('.result.json', '.plot.png'))
    assert png.read_bytes()[:8] == PNG and png.stat().st_size > 20000
    other = runplot.plot_run(path, tmp_path / 'elsewhere.png')
    assert other.read_bytes()[:8] == PNG


def test_sim_plot_flag_on_a_custom_map(tmp_path, capsys):
    custom = tmp_path / 'ring.map'
    custom.write_text('name: ring\ncell_size_m: 0.25\nstart_cell: 2 3\ngrid:\n'
                      'XXXXXXXX\nXUUUUUUX\nXUGGGUTX\nXUUUUUUX\nXXXXXXXX\n')
    assert sim_cli.main(['--conf', 'conf0', '--map', str(custom), '--out', str(tmp_path / 'out'),
                         '--max-run-time', '80', '--plot']) == 0
    out = capsys.readouterr().out
    png = tmp_path / 'out' / 'conf0_ring_seed0_80s.plot.png'
    assert f'plot: {png}' in out and png.read_bytes()[:8] == PNG
    assert f"files: {tmp_path / 'out' / 'conf0_ring_seed0_80s.events.jsonl'} and" in out


def test_an_old_log_without_track_events_still_gives_a_picture(flown, tmp_path):
    path, result = flown
    record, events, _log = runplot.read_run(path)
    old = [e for e in events if e['event'] != 'track']
    (tmp_path / 'old.events.jsonl').write_text(''.join(json.dumps(e) + '\n' for e in old))
    (tmp_path / 'old.result.json').write_text(json.dumps(dict(record, eventLog='old.events.jsonl')))
    trace = runplot.trace_run(record, old, load_map('map-16AD'))
    assert not trace.path_from_track and len(trace.path_rc) == 1 + sum(e['event'] == 'cell_reached' for e in old)
    assert runplot.plot_run(tmp_path / 'old.result.json').read_bytes()[:8] == PNG


def test_a_result_without_its_log_is_named(flown, tmp_path):
    path, _result = flown
    lonely = tmp_path / 'lonely.result.json'
    lonely.write_text(path.read_text())
    with pytest.raises(runplot.RunPlotError, match=r'cannot read the event log named by lonely.result.json'):
        runplot.plot_run(lonely)
    broken = tmp_path / 'broken.result.json'
    broken.write_text('{"actionSequence": [1], "eventLog": "broken.events.jsonl"}')
    (tmp_path / 'broken.events.jsonl').write_text('{"t": 0, "event": "run_start"}\nnot json\n')
    with pytest.raises(runplot.RunPlotError, match=r'broken.events.jsonl:2: not a JSON event'):
        runplot.plot_run(broken)
    assert not list(tmp_path.glob('*.png'))


def test_recorder_tracks_at_its_period_and_only_changes():
    recorder = MissionRecorder('c', 'm', 0, 10.0, 'paper', 'draining', 'navigation', 10.0, track_period_s=1.0)
    for tick in range(26):  # 5 Hz for 5 s; parked with a full battery after 2 s
        recorder.sample((0.1 * min(tick, 10), 0.0, 1.0), 1.0 - 0.01 * min(tick, 10), now_s=0.2 * tick)
    track = [e for e in recorder.log.events if e['event'] == 'track']
    assert [e['t'] for e in track] == [0.0, 1.0, 2.0]
    assert track[1]['position_enu_m'] == [0.5, 0.0, 1.0] and track[1]['battery'] == 0.95
    recorder.sample((0.0, 0.0, 0.0), 1.0)  # without the time: accounted, not tracked
    assert len([e for e in recorder.log.events if e['event'] == 'track']) == 3


def test_report_plots_every_run_of_a_campaign(tmp_path):
    import datetime

    from uav4pe_experiments import backends, campaign
    manifest = campaign.plan_campaign(tmp_path / 'data', ['conf0'], ['map-16A'], 2, 'sim', 0, 60.0,
                                      datetime.datetime(2024, 1, 2, 3, 4, 5))
    campaign.run_campaign(manifest, backends.LocalBackend(1))
    assert cli.main(['report', str(tmp_path / 'data'), '--plots', '--quiet', '--out', str(tmp_path / 'r')]) == 0
    pngs = sorted((tmp_path / 'r' / 'runs').rglob('*_plot.png'))
    assert [p.name for p in pngs] == ['map-16A_logRun_N0_plot.png', 'map-16A_logRun_N1_plot.png']
    assert all(p.read_bytes()[:8] == PNG for p in pngs)
    assert cli.main(['extract', str(tmp_path / 'data'), '--out', str(tmp_path / 'rows.csv')]) == 0
    assert cli.main(['report', str(tmp_path / 'rows.csv'), '--plots', '--out', str(tmp_path / 'r2')]) == 2
    assert not (tmp_path / 'r2').exists()
    result = json.loads(sorted((tmp_path / 'data').rglob('*_result.json'))[0].read_text())
    assert result['csv_row']['maxRunTime'] == 60.0


def test_report_plots_the_runs_of_a_users_map(tmp_path):
    import datetime

    from uav4pe_experiments import backends, campaign
    ring = tmp_path / 'ring.map'
    ring.write_text('name: ring\ncell_size_m: 0.25\nstart_cell: 2 3\ngrid:\nXXXXXXXX\nXUUUUUUX\nXUGGGUTX\n'
                    'XUUUUUUX\nXXXXXXXX\n')
    manifest = campaign.plan_campaign(tmp_path / 'data', ['conf0'], [str(ring)], 1, 'sim', 0, 40.0,
                                      datetime.datetime(2024, 1, 2, 3, 4, 5))
    campaign.run_campaign(manifest, backends.LocalBackend(1))
    ring.unlink()  # the campaign's copy is what the picture uses
    assert cli.main(['report', str(tmp_path / 'data'), '--plots', '--quiet', '--out', str(tmp_path / 'r')]) == 0
    assert [p.name for p in (tmp_path / 'r' / 'runs').rglob('*_plot.png')] == ['ring_logRun_N0_plot.png']
