"""Benchmark: the paper's whole simulation campaign in headless mode, printing runs per second.

Every shipped configuration x the four maps x 12 runs, each at its configuration's longest maximum run time,
through the same code path as ``uav4pe-experiments run`` (a campaign folder in a temporary directory, deleted
afterwards unless ``--keep``). Prints runs/s, the wall time, and the resident memory of this (the writing)
process at each quarter of the campaign, which stays flat because results are streamed to files.

    python -m uav4pe_experiments.bench_campaign [--workers N] [--runs 12] [--conf all] [--scheduler tcp://...]
"""
from __future__ import annotations

import argparse
import datetime
import os
import shutil
import sys
import tempfile
import time
from pathlib import Path

from uav4pe_experiments import backends, campaign


def _rss_mb() -> float:
    """Current resident set size of this process in MB (Linux /proc)."""
    try:
        with open('/proc/self/statm') as handle:
            pages = int(handle.read().split()[1])
        return pages * os.sysconf('SC_PAGE_SIZE') / 1e6
    except (OSError, ValueError):
        return float('nan')


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog='python -m uav4pe_experiments.bench_campaign', description=__doc__)
    parser.add_argument('--conf', nargs='+', default=['all'])
    parser.add_argument('--maps', nargs='+', default=['all'])
    parser.add_argument('--runs', type=int, default=12)
    parser.add_argument('--workers', type=int, help='local worker processes (default: the number of CPUs)')
    parser.add_argument('--scheduler', help='Dask scheduler address instead of the local pool')
    parser.add_argument('--seed', type=int, default=0)
    parser.add_argument('--keep', metavar='DIR', help='write the campaign to DIR and keep it')
    args = parser.parse_args(argv)
    out = Path(args.keep) if args.keep else Path(tempfile.mkdtemp(prefix='uav4pe-bench-'))
    try:
        manifest = campaign.plan_campaign(out, args.conf, args.maps, args.runs, 'sim', args.seed, None,
                                          datetime.datetime.now())
        backend = backends.make_backend(args.workers, args.scheduler)
        workers = getattr(backend, 'workers', None) or getattr(backend, '_workers', '?')
        total = manifest.total_runs
        quarters = {}

        def on_progress(progress):
            for q in (1, 2, 3, 4):
                if q not in quarters and progress.present >= q * total / 4:
                    quarters[q] = _rss_mb()

        start = time.perf_counter()
        progress = campaign.run_campaign(manifest, backend, on_progress)
        elapsed = time.perf_counter() - start
    except campaign.CampaignError as exc:
        print(f'error: {exc}', file=sys.stderr)
        return 2
    finally:
        if not args.keep:
            shutil.rmtree(out, ignore_errors=True)
    print(f'campaign: {len(manifest.confs)} configurations x {len(manifest.maps)} maps x {manifest.runs} runs = '
          f'{total} runs, {workers} workers')
    print(f'wall time {elapsed:.1f} s, {progress.done / elapsed:.2f} runs/s, success rate '
          f'{100 * progress.success_rate:.1f} %, failed {progress.failed}')
    print('writer RSS at 25/50/75/100 %: ' + ', '.join(f'{quarters.get(q, float("nan")):.0f} MB' for q in (1, 2, 3, 4)))
    return 0 if progress.failed == 0 else 1


if __name__ == '__main__':
    sys.exit(main())
