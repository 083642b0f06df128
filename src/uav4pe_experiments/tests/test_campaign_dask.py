"""The Dask backend on a local cluster of 2 workers, one of them killed mid-campaign."""
import json
import os
import signal

import pytest

from uav4pe_experiments import backends, campaign, cli

distributed = pytest.importorskip('distributed')


def _results(root):
    documents = {}
    for path in sorted(root.rglob('*_result.json')):
        document = json.loads(path.read_text())
        del document['mission']['timing']  # wall-clock seconds: the one non-deterministic key
        documents[str(path.relative_to(root))] = document
    return documents


# Closing the cluster waits for its worker processes to end; on a loaded machine (load above 10 on 2 cores)
# distributed's default timeout ran out in the teardown, so it gets as long as a test may take.
CLUSTER_TIMEOUT_S = 300


@pytest.fixture(scope='module')
def cluster():
    local_cluster = distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                             dashboard_address=None, host='127.0.0.1', silence_logs=40)
    try:
        yield local_cluster
    finally:
        local_cluster.close(timeout=CLUSTER_TIMEOUT_S)


def _plan(root):
    import datetime
    return campaign.plan_campaign(root, ['conf7.1', 'conf8'], ['map-16A', 'map-16BD'], 2, 'sim', 3, 240.0,
                                  datetime.datetime(2022, 10, 9, 22, 47, 57))


def test_dask_campaign_survives_a_killed_worker_and_matches_local(tmp_path, cluster):
    local_root, dask_root = tmp_path / 'local', tmp_path / 'dask'
    campaign.run_campaign(_plan(local_root), backends.LocalBackend(1))

    backend = backends.DaskBackend(cluster.scheduler_address)
    killed = []

    def kill_one_worker(progress):
        if progress.done >= 2 and not killed:
            pids = backend.client.run(os.getpid)
            victim = sorted(pids.values())[0]
            os.kill(victim, signal.SIGKILL)
            killed.append(victim)

    progress = campaign.run_campaign(_plan(dask_root), backend, kill_one_worker)
    assert killed, 'the campaign ended before a worker could be killed'
    assert (progress.present, progress.failed) == (8, 0)
    assert _results(dask_root) == _results(local_root)


def test_cli_run_with_scheduler(tmp_path, cluster, capsys):
    out = tmp_path / 'data'
    assert cli.main(['run', '--conf', 'conf0', '--maps', 'map-16B', '--runs', '2', '--scheduler',
                     cluster.scheduler_address, '--out', str(out), '--quiet']) == 0
    assert '2 of 2 runs present' in capsys.readouterr().out
    assert len(list(out.rglob('*_result.json'))) == 2


def test_unreachable_scheduler_is_a_clear_error():
    with pytest.raises(campaign.CampaignError, match='tcp://127.0.0.1:9: cannot connect to a Dask scheduler'):
        backends.DaskBackend('tcp://127.0.0.1:9', connect_timeout_s=1.0)
