"""Where a campaign's runs execute: a local process pool (or this process) or a Dask distributed cluster.

A backend offers ``window`` (how many runs to keep in flight), ``submit(spec)`` (a future of the run's payload),
``wait_any(futures)`` and ``close(cancel)``; ``uav4pe_experiments.campaign.run_campaign`` drives any such object.
"""
from __future__ import annotations

import hashlib
import os
from typing import Iterable, Optional

from uav4pe_experiments import campaign


def make_backend(workers: Optional[int], scheduler: Optional[str]):
    """The execution backend of ``--workers N`` (a local process pool; default: one per core) or ``--scheduler
    ADDRESS`` (a Dask cluster)."""
    if scheduler:
        return DaskBackend(scheduler)
    count = workers if workers is not None else (os.cpu_count() or 1)
    if count < 1:
        raise campaign.CampaignError(f'--workers must be at least 1, got {count}')
    return LocalBackend(count)


class LocalBackend:
    """A process pool (``workers`` > 1) or this process (``workers`` == 1, for debugging and profiling)."""

    def __init__(self, workers: int):
        import concurrent.futures
        self.workers = max(1, int(workers))
        self._futures = concurrent.futures
        self._pool = None
        if self.workers > 1:
            self._pool = concurrent.futures.ProcessPoolExecutor(self.workers, initializer=campaign.init_pool_worker,
                                                                initargs=(os.getpid(),))

    @property
    def window(self) -> int:
        return 2 * self.workers

    def submit(self, spec: campaign.RunSpec):
        if self._pool is None:
            future = self._futures.Future()
            try:
                future.set_result(campaign.execute_run(spec))
            except Exception as exc:  # reported per run by the campaign loop
                future.set_exception(exc)
            return future
        return self._pool.submit(campaign.execute_run, spec)

    def wait_any(self, futures: Iterable):
        done, _ = self._futures.wait(list(futures), return_when=self._futures.FIRST_COMPLETED)
        return done

    def close(self, cancel: bool = False) -> None:
        if self._pool is None:
            return
        if cancel:
            processes = list(getattr(self._pool, '_processes', {}).values())
            self._pool.shutdown(wait=False, cancel_futures=True)
            for process in processes:  # runs in flight are lost on purpose: --resume reruns them
                if process.is_alive():
                    process.terminate()
            for process in processes:
                process.join(timeout=5)
        else:
            self._pool.shutdown(wait=True)


class DaskBackend:
    """A Dask distributed cluster; tasks of a worker that dies are rescheduled by the scheduler, failures retried."""

    def __init__(self, address: str, retries: int = 2, connect_timeout_s: float = 10.0):
        try:
            from distributed import Client
        except ImportError:  # pragma: no cover - distributed is a pinned dependency
            raise campaign.CampaignError('--scheduler needs the distributed package (the experiments profile: ./setup.sh experiments)')
        try:
            self.client = Client(address, timeout=f'{connect_timeout_s}s')
        except (OSError, TimeoutError) as exc:
            raise campaign.CampaignError(f'--scheduler {address}: cannot connect to a Dask scheduler: {exc}')
        self.retries = retries
        self._workers = max(1, sum(self.client.nthreads().values()))

    @property
    def window(self) -> int:
        return 2 * self._workers + 2

    def submit(self, spec: campaign.RunSpec):
        # key per run: a duplicate submission (e.g. after a reconnect) is the same task
        return self.client.submit(campaign.execute_run, spec, key=f'uav4pe-run-{hashlib.sha1(spec.key.encode()).hexdigest()}',
                                  retries=self.retries, pure=False)

    def wait_any(self, futures: Iterable):
        from distributed import wait
        return wait(list(futures), return_when='FIRST_COMPLETED').done

    def close(self, cancel: bool = False) -> None:
        self.client.close()
