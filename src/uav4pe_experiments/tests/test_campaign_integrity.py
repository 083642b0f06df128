"""Campaign integrity: one process at a time runs a campaign (the second refuses, naming the holder), and local
pool workers die with the campaign process when it is SIGKILLed."""
import os
import signal
import subprocess
import sys
import time

import psutil
import pytest

from uav4pe_experiments import campaign, cli

RUN = [sys.executable, '-m', 'uav4pe_experiments.cli', 'run']


def _wait_for(condition, timeout_s, what):
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        value = condition()
        if value:
            return value
        time.sleep(0.05)
    pytest.fail(f'timed out after {timeout_s} s waiting for {what}')


def _start(argv):
    return subprocess.Popen(RUN + argv, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            start_new_session=True)


def _stop(proc):
    if proc.poll() is None:
        os.killpg(proc.pid, signal.SIGKILL)
    proc.communicate()


def test_a_second_resume_of_a_running_campaign_refuses_and_names_the_holder(tmp_path):
    out = tmp_path / 'data'
    first = _start(['--conf', 'conf7.1', '--maps', 'map-16A', 'map-16B', '--runs', '6', '--max-run-time', '720',
                    '--workers', '1', '--out', str(out), '--quiet'])
    try:
        lock = _wait_for(lambda: next(iter(out.glob('campaign-*.json.lock')), None), 60, 'the campaign lock')
        _wait_for(lambda: lock.is_file() and f'pid {first.pid} ' in lock.read_text(), 30, 'the holder in the lock')
        # Frozen while the second one tries, so that however loaded the machine is the first cannot finish first.
        os.killpg(first.pid, signal.SIGSTOP)
        try:
            second = subprocess.run(RUN + ['--resume', '--out', str(out), '--quiet', '--workers', '1'],
                                    capture_output=True, text=True, timeout=120)
        finally:
            os.killpg(first.pid, signal.SIGCONT)
        lines = second.stderr.strip().splitlines()
        assert second.returncode == 2 and len(lines) == 1, second.stderr
        assert 'this campaign is being run by pid %d on ' % first.pid in lines[0] and 'lock' in lines[0]
        _, err = first.communicate(timeout=600)
        assert first.returncode == 0, err
    finally:
        _stop(first)
    results = sorted(p.name for p in out.rglob('*_result.json'))
    assert results == sorted(f'{m}_logRun_N{k}_result.json' for m in ('map-16A', 'map-16B') for k in range(6))
    assert not list(out.glob('*.lock'))  # released and removed at the end
    # free again: a resume now finds every run done and exits 0
    assert cli.main(['run', '--resume', '--out', str(out), '--quiet', '--workers', '1']) == 0


def test_a_killed_holder_releases_the_lock(tmp_path):
    manifest = campaign.plan_campaign(tmp_path, ['conf0'], ['map-16A'], 1, 'sim', 0, 20.0,
                                      __import__('datetime').datetime(2026, 1, 1))
    holder = subprocess.Popen([sys.executable, '-c', 'import sys, time; from pathlib import Path; '
                               'from uav4pe_experiments.campaign import CampaignLock; '
                               'lock = CampaignLock(Path(sys.argv[1])).acquire(); print("held", flush=True); time.sleep(600)',
                               str(manifest.path)], stdout=subprocess.PIPE, text=True, start_new_session=True)
    try:
        assert holder.stdout.readline().strip() == 'held'
        with pytest.raises(campaign.CampaignError, match='being run by pid %d' % holder.pid):
            campaign.CampaignLock(manifest.path).acquire()
        os.killpg(holder.pid, signal.SIGKILL)
        holder.wait(timeout=30)
        with campaign.CampaignLock(manifest.path):  # the kernel released the dead holder's lock
            pass
    finally:
        _stop(holder)


def test_pool_workers_die_with_a_killed_campaign(tmp_path):
    out = tmp_path / 'data'
    proc = _start(['--conf', 'conf7.1', '--maps', 'map-16A', 'map-16B', '--runs', '6', '--max-run-time', '720',
                   '--workers', '2', '--out', str(out), '--quiet'])
    try:
        parent = psutil.Process(proc.pid)
        workers = _wait_for(lambda: [c for c in parent.children() if c.is_running()]
                            if len(parent.children()) >= 2 else None, 60, 'two pool workers')
        assert proc.poll() is None
        os.kill(proc.pid, signal.SIGKILL)  # the parent alone, as the OOM killer or `kill -9 PID` does
        proc.wait(timeout=30)

        def all_gone():
            return all(not w.is_running() or w.status() == psutil.STATUS_ZOMBIE for w in workers)
        _wait_for(all_gone, 15, 'the orphaned workers to exit')
    finally:
        for worker in locals().get('workers', []) or []:
            try:
                worker.kill()
            except psutil.NoSuchProcess:
                pass
        _stop(proc)
