"""Interior-point benchmark: tsfuzzy's structured IPM against Clarabel called directly.

Same designs as ``benchmarks/synthesis.py``: the AUV error model (r = 32,
common B; eliminated and general formulations) and the genuine pairwise
problems (a different B per rule, relaxation "pairwise") at r = 4, 8, 16 and
32, with DecayRate(0.05) + GuaranteedCost.  For each, ``tsfuzzy.pdc`` with
``solver=None`` (Clarabel) and ``solver="ipm"``: the median total time, the
iterations and time per iteration of the optimising solve, the certified
eta and whether the controller is certified.  Clarabel at r = 32 pairwise
takes minutes and is skipped unless ``--all``.  The growth exponent of the
IPM's time against r is fitted over the pairwise cases.

Usage: ``python benchmarks/ipm.py [--repeat N] [--all]``
"""

import argparse
import json
import os
import statistics
import sys
import time
import warnings

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))

from synthesis import criteria, synthetic  # noqa: E402

import tsfuzzy  # noqa: E402
from auv_example.tracking import PAPER_ENVELOPE, error_tssystem  # noqa: E402


def run(ts, solver, repeat, **kw):
    times, ctrl = [], None
    for _ in range(repeat):
        t0 = time.perf_counter()
        ctrl = tsfuzzy.pdc(ts, *criteria(), solver=solver, **kw)
        times.append(time.perf_counter() - t0)
    first = next(s for s in ctrl.solver_stats['stages'] if s['stage'] == 'optimise')
    return dict(total_s=statistics.median(times), iterations=first['iterations'],
                per_iteration_s=first['solve_time'] / max(first['iterations'], 1),
                eta=ctrl.eta, certified=ctrl.certificate.passed,
                stages=[f"{s['stage']}:{s['status']}:{s['iterations']}"
                        for s in ctrl.solver_stats['stages']])


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--repeat', type=int, default=3)
    parser.add_argument('--all', action='store_true', help="Clarabel at r = 32 pairwise too")
    args = parser.parse_args()
    warnings.simplefilter('ignore')
    box = {'re': (-1.5, 1.5), 'ue': (-1.0, 1.0), 'psie': (-np.pi / 4, np.pi / 4)}
    auv = error_tssystem(error_box=box, envelope=PAPER_ENVELOPE)
    report = {}
    for label, kw in [('auv_single_eliminated', {}), ('auv_single_general',
                                                      {'formulation': 'general'})]:
        row = {s: run(auv, s, args.repeat, **kw) for s in ('clarabel', 'ipm')}
        row['speedup'] = row['clarabel']['total_s'] / row['ipm']['total_s']
        report[label] = row
    sizes, ipm_times = [], []
    for q in (2, 3, 4, 5):
        ts = synthetic(q, distinct_B=True)
        rep = args.repeat if q < 4 else 1
        row = {'ipm': run(ts, 'ipm', rep, relaxation='pairwise')}
        if q < 5 or args.all:
            row['clarabel'] = run(ts, 'clarabel', rep, relaxation='pairwise')
            row['speedup'] = row['clarabel']['total_s'] / row['ipm']['total_s']
        report[f'pairwise_r{2 ** q}'] = row
        sizes.append(2 ** q)
        ipm_times.append(row['ipm']['total_s'])
    slope = np.polyfit(np.log(sizes), np.log(ipm_times), 1)[0]
    report['ipm_pairwise_growth_exponent'] = float(slope)
    print(json.dumps(report, indent=1, default=float))


if __name__ == '__main__':
    main()
