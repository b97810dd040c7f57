"""Synthesis benchmark: tsfuzzy.pdc against a plain cvxpy transcription of Eq. (24).

Prints one JSON document with, for every case, the medians over repeated
runs of the build (problem assembly), solve and total times, the time of the
back-off solve and its share of the total, the solver's iterations, the
certified ``eta`` beside the solver's optimum ``eta_solver``, the solves
made (``stages``), the problem size, and the ratio to the baseline measured
in the same run.

Cases
-----
* ``auv``: the AUV error model of the equations sheet (paper's reference
  envelope, error box re in [-1.5, 1.5], psie in [-pi/4, pi/4] and ue in
  [-1, 1]: the paper's ue in [-10, 10] is infeasible with the default vehicle),
  r = 32, common B, ``DecayRate(0.05) + GuaranteedCost(0.1 I, 0.03 I, e0)``,
  with relaxations "single" (auto: eliminated formulation), "single" in the
  general formulation, "pairwise" (pair LMIs implied for a common B are
  dropped), against the paper's Eq. (24) as printed in plain cvxpy (all 496
  pairs, blocks of size 2n+m and 3n+2m) solved by Clarabel.
* ``sweep``: synthetic models with q = 1..7 premises (r = 2..128 rules),
  n = 6, m = 2, common B, same criteria, tsfuzzy "single" (eliminated and
  general) against the diagonal blocks of Eq. (24) in plain cvxpy.
* ``pairwise_sweep``: the same models with a different B per rule (scaled
  by 1 +- 10 %), q = 1..4, where the pair conditions are genuinely needed:
  tsfuzzy "pairwise" against Eq. (24) with all pairs in plain cvxpy (one
  run each: these are slow).

Usage: ``python benchmarks/synthesis.py [--repeat N] [--quick]``
"""

import argparse
import json
import os
import platform
import statistics
import sys
import time

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))

from baseline_eq24 import solve_eq24  # noqa: E402

import tsfuzzy  # noqa: E402
from auv_example.tracking import PAPER_ENVELOPE, error_tssystem  # noqa: E402

E0 = np.array([1.0, 1.0, 0.1, 0.5, 0.0, 0.0])
Q, R = 0.1 * np.eye(6), 0.03 * np.eye(2)


def criteria(x0=E0):
    return tsfuzzy.DecayRate(0.05), tsfuzzy.GuaranteedCost(Q, R, x0)


def median_runs(fn, repeat):
    runs = [fn() for _ in range(repeat)]
    keys = [k for k in runs[0] if isinstance(runs[0][k], (int, float))]
    out = {k: statistics.median(r[k] for r in runs) for k in keys}
    out.update({k: v for k, v in runs[0].items() if k not in keys})
    out['repeats'] = repeat
    return out


def run_pdc(ts, **kw):
    def fn():
        t0 = time.perf_counter()
        ctrl = tsfuzzy.pdc(ts, *criteria(), **kw)
        total = time.perf_counter() - t0
        s = ctrl.solver_stats
        return dict(total_s=total, build_s=s['build_time'], solve_s=s['solve_time'],
                    backoff_s=s['backoff_time'], backoff_share=s['backoff_time'] / total,
                    certify_s=total - s['build_time'] - s['solve_time'],
                    iterations=s['iterations'], eta=ctrl.eta, eta_solver=s['eta_solver'],
                    stages=[f"{x['stage']}:{x['status']}:{x['iterations']}"
                            for x in s['stages']], n_lmis=s['n_lmis'],
                    n_variables=s['n_variables'], formulation=s['formulation'],
                    relaxation=ctrl.relaxation, certified=ctrl.certificate.passed)
    return fn


def run_baseline(ts, pairs):
    def fn():
        t0 = time.perf_counter()
        out = solve_eq24(ts.A, ts.B, Q, R, E0, alpha=0.05, pairs=pairs)
        return dict(total_s=time.perf_counter() - t0, build_s=out['build'],
                    solve_s=out['solve'], eta=out.get('eta'), status=out['status'],
                    n_lmis=out['n_lmis'])
    return fn


def synthetic(q, seed=0, distinct_B=False):
    """A stabilisable 6-state, 2-input TS model with q premises (common B by default)."""
    rng = np.random.default_rng(seed)
    base = error_tssystem(error_box={'re': (-0.5, 0.5), 'ue': (-1, 1),
                                     'psie': (-np.pi / 8, np.pi / 8)})
    A0 = base.A.mean(axis=0)
    dirs = rng.normal(size=(q, 6, 6)) * (0.1 / q)   # polytope of comparable size for every q
    ends = tsfuzzy.rule_ends(q) * 2.0 - 1.0
    A = A0[None] + np.einsum('ki,iab->kab', ends, dirs)
    prem = [tsfuzzy.Premise(f"s{i}", bounds=(-1, 1)) for i in range(q)]
    B = base.B[0] if not distinct_B else \
        base.B[0][None] * (1 + 0.1 * rng.uniform(-1, 1, (2 ** q, 1, 1)))
    return tsfuzzy.TSSystem.from_vertices(A, B, prem, scheduling=[f"s{i}" for i in range(q)])


def ratio(a, b):
    return None if not a or not b else b / a


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--repeat', type=int, default=5)
    parser.add_argument('--quick', action='store_true',
                        help="skip the all-pairs baseline (about a minute per run)")
    args = parser.parse_args()
    box = {'re': (-1.5, 1.5), 'ue': (-1.0, 1.0), 'psie': (-np.pi / 4, np.pi / 4)}
    ts = error_tssystem(error_box=box, envelope=PAPER_ENVELOPE)
    report = {'machine': {'python': platform.python_version(), 'cpus': os.cpu_count(),
                          'numpy': np.__version__},
              'auv': {'error_box': {k: list(v) for k, v in box.items()},
                      'envelope': PAPER_ENVELOPE, 'e0': E0.tolist()}}
    auv = report['auv']
    auv['tsfuzzy_single_eliminated'] = median_runs(run_pdc(ts), args.repeat)
    auv['tsfuzzy_single_general'] = median_runs(run_pdc(ts, formulation='general'),
                                                args.repeat)
    auv['tsfuzzy_pairwise'] = median_runs(run_pdc(ts, relaxation='pairwise'), args.repeat)
    auv['baseline_eq24_diagonal_cvxpy'] = median_runs(run_baseline(ts, pairs=False),
                                                      args.repeat)
    if not args.quick:
        auv['baseline_eq24_all_pairs_cvxpy'] = median_runs(run_baseline(ts, pairs=True), 1)
    base_pairs = auv.get('baseline_eq24_all_pairs_cvxpy', {}).get('total_s')
    base_diag = auv['baseline_eq24_diagonal_cvxpy']['total_s']
    auv['speedup'] = {
        'single_eliminated_vs_eq24_diagonal': ratio(
            auv['tsfuzzy_single_eliminated']['total_s'], base_diag),
        'single_eliminated_vs_eq24_all_pairs': ratio(
            auv['tsfuzzy_single_eliminated']['total_s'], base_pairs),
        'pairwise_vs_eq24_all_pairs': ratio(auv['tsfuzzy_pairwise']['total_s'], base_pairs),
    }
    sweep = []
    for q in range(1, 8):
        sys_q = synthetic(q)
        rep = max(1, args.repeat if q < 6 else args.repeat // 2)
        row = {'q': q, 'rules': sys_q.nrules,
               'tsfuzzy_single_eliminated': median_runs(run_pdc(sys_q), rep),
               'tsfuzzy_single_general': median_runs(run_pdc(sys_q, formulation='general'),
                                                     rep),
               'baseline_eq24_diagonal_cvxpy': median_runs(run_baseline(sys_q, False), rep)}
        row['speedup_eliminated'] = ratio(row['tsfuzzy_single_eliminated']['total_s'],
                                          row['baseline_eq24_diagonal_cvxpy']['total_s'])
        row['speedup_general'] = ratio(row['tsfuzzy_single_general']['total_s'],
                                       row['baseline_eq24_diagonal_cvxpy']['total_s'])
        sweep.append(row)
    report['sweep'] = sweep
    pair_sweep = []
    for q in range(1, 5):
        sys_q = synthetic(q, distinct_B=True)
        row = {'q': q, 'rules': sys_q.nrules,
               'tsfuzzy_pairwise': median_runs(run_pdc(sys_q, relaxation='pairwise'), 1),
               'baseline_eq24_all_pairs_cvxpy': median_runs(run_baseline(sys_q, True), 1)}
        row['speedup'] = ratio(row['tsfuzzy_pairwise']['total_s'],
                               row['baseline_eq24_all_pairs_cvxpy']['total_s'])
        pair_sweep.append(row)
    report['pairwise_sweep'] = pair_sweep
    print(json.dumps(report, indent=1, default=float))


if __name__ == '__main__':
    main()
