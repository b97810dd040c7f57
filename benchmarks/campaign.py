"""Campaign throughput: runs per second locally with 1 and 2 processes, and on a Dask
LocalCluster of 2 worker processes (the overhead of the Dask path), same runs.

The design is made once (not timed); each configuration flies the same ``--runs``
missions (seed 0, the default [campaign] ranges of the default mission), ``--repeat``
times; medians and the ratios to the 1-process pool are printed.

Usage: ``python benchmarks/campaign.py [--runs N] [--repeat K]``
"""

import argparse
import json
import os
import statistics
import sys
import time
import warnings

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))

from auv_example.campaign import prepare, run_campaign  # noqa: E402
from auv_example.config import load_config  # noqa: E402


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--runs', type=int, default=8)
    parser.add_argument('--repeat', type=int, default=1)
    args = parser.parse_args()
    warnings.simplefilter('ignore')
    cfg = load_config()
    design = prepare(cfg, log=lambda *a: None)
    quiet = dict(design=design, progress=False, log=lambda *a: None)

    def timed(**kw):
        times = []
        for _ in range(args.repeat):
            t0 = time.perf_counter()
            run_campaign(cfg, runs=args.runs, seed=0, **quiet, **kw)
            times.append(time.perf_counter() - t0)
        return statistics.median(times)

    report = {'runs': args.runs, 'repeat': args.repeat,
              'local_1_process_s': timed(workers=1), 'local_2_processes_s': timed(workers=2)}
    try:
        import distributed
        with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                      dashboard_address=None) as cluster:
            report['dask_2_workers_s'] = timed(scheduler=cluster.scheduler_address)
    except ImportError:
        report['dask_2_workers_s'] = None
    base = report['local_1_process_s']
    for key in ('local_1_process_s', 'local_2_processes_s', 'dask_2_workers_s'):
        if report[key] is not None:
            report[key.replace('_s', '_runs_per_s')] = args.runs / report[key]
            report[key.replace('_s', '_speedup_vs_1')] = base / report[key]
    if report['dask_2_workers_s'] is not None:
        report['dask_overhead_vs_local_2'] = (report['dask_2_workers_s']
                                              / report['local_2_processes_s'] - 1.0)
    print(json.dumps(report, indent=1))


if __name__ == '__main__':
    main()
