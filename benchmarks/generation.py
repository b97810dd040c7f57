"""Constraint generation against one problem on every vertex, in the same run.

Two sets of designs, each solved with ``vertices="generated"`` and with ``vertices="all"``
(the baseline), interleaved, medians of ``--repeat`` runs:

* the robust AUV error model (``auv_example.tracking.error_tssystem(..., robust=)``: 32
  measured rules, 64 vertices of the six unmeasured ratios of true parameters, 2048 rules)
  for the ranges of ``--config`` (default ``auv_example/robust_dubins.toml``, +-5 %), on
  the box its mission is sized to at constant speed, with the robust design's criteria
  (``auv_example.sizing.robust_design``: the level set invariant under a 0.3 m/s current
  at a decay rate, the feedback within mu from e0 and the campaign's corners), at the
  three shares of the decay rate the robust design tries;
* random polytopes (``TSSystem.from_vertices(..., uncertain=N)``, 2^q measured rules,
  N vertices each, a common B per vertex, ``DecayRate(0.1)``), for the threshold of
  ``vertices="auto"`` (``tsfuzzy.GENERATION_MIN_RULES``, ``GENERATION_MIN_VERTICES``).

Each row: the verdict of both (they must agree), the median seconds of each and their
ratio, and the rounds of the last generated solve.

Usage: ``python benchmarks/generation.py [--repeat N] [--config FILE] [--skip-auv]
[--skip-polytopes]``
"""

import argparse
import json
import os
import statistics
import sys
import time
import warnings

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

from jump_capacity import sized_mission  # noqa: E402

import tsfuzzy  # noqa: E402
from auv_example.actuators import input_bound  # noqa: E402
from auv_example.config import campaign_corners, load_config  # noqa: E402
from auv_example.sizing import ROBUST_ALPHA_SHARES  # noqa: E402
from auv_example.tracking import SCHEDULING, error_tssystem  # noqa: E402

#: The mission whose robust design is timed (its ranges of masses and damping, +-5 %).
ROBUST_CONFIG = os.path.join(os.path.dirname(os.path.abspath(__file__)), '..', 'auv_example',
                             'robust_dubins.toml')


def solve(ts, criteria, vertices: str) -> tuple:
    """``(verdict, seconds, rounds)`` of one pdc call."""
    t0 = time.perf_counter()
    try:
        ctrl = tsfuzzy.pdc(ts, *criteria, vertices=vertices, hints=False)
        verdict = 'certified' if ctrl.certificate.passed else 'not certified'
        rounds = [(r['constraints'], r['violated']) for r in
                  ctrl.solver_stats.get('generation', ())]
    except tsfuzzy.InfeasibleError:
        verdict, rounds = 'refused (proof)', None
    except tsfuzzy.CertificateError:
        verdict, rounds = 'undecided', None
    return verdict, time.perf_counter() - t0, rounds


def compare(label: str, ts, criteria, repeat: int) -> dict:
    """Both modes, interleaved, `repeat` times: medians, ratio, verdicts."""
    runs = {'generated': [], 'all': []}
    for _ in range(repeat):
        for mode in runs:
            runs[mode].append(solve(ts, criteria, mode))
    verdicts = {mode: {r[0] for r in rs} for mode, rs in runs.items()}
    med = {mode: statistics.median(r[1] for r in rs) for mode, rs in runs.items()}
    return {'problem': label, 'rules': ts.nrules, 'vertices': int(ts.rule_table.shape[1]),
            'verdict generated': sorted(verdicts['generated']),
            'verdict all (baseline)': sorted(verdicts['all']),
            'same verdict': verdicts['generated'] == verdicts['all'],
            'generated s': round(med['generated'], 2), 'all s': round(med['all'], 2),
            'speed-up': round(med['all'] / med['generated'], 2),
            'auto generates': tsfuzzy.generation_applies(ts),
            'rounds (LMIs, violated)': runs['generated'][-1][2]}


def auv_problems(config: str):
    """The robust AUV model on a mission's sized box and its criteria."""
    cfg = load_config(config)
    params, ref, ds, sized = sized_mission(cfg)
    camp = cfg['campaign']
    scales = (tuple(camp['mass_scale']), tuple(camp['damping_scale']))
    domain = sized.ts.domain
    envelope = {str(s): tuple(domain[s]) for s in SCHEDULING}
    ts = error_tssystem(params, sized.error_box, envelope, robust=scales)
    _, mu = input_bound(ref, params, ds.input_fraction)
    points = np.vstack([ds.e0, campaign_corners(camp)])
    drift = np.zeros((6, 2))
    drift[0, 0] = drift[1, 1] = 1.0
    current = float(camp['current_speed'][1])
    print(json.dumps({'auv box': {k: round(v[1], 4) for k, v in sized.error_box.items()},
                      'ranges': scales, 'current': current}), flush=True)
    for share in ROBUST_ALPHA_SHARES:
        rate = share * ds.alpha
        yield (f"robust AUV, decay rate {rate:.3g}", ts,
               (tsfuzzy.BoundedDisturbance(drift, current, rate),
                tsfuzzy.InputBound(mu, points, 1.0)))


def polytope(q: int, nvertices: int, seed: int):
    """2^q measured rules (q premises), `nvertices` vertices each, B common per vertex:
    chains of integrators with random last rows, the vertices differing in the last row
    (matched) and by 0.05 elsewhere, the input gain 0.7-1.3 (so most are stabilisable)."""
    rng = np.random.default_rng(seed)
    n = 4
    premises = [tsfuzzy.Premise(f'x{i}', bounds=(-1, 1)) for i in range(q)]
    shift = np.eye(n, k=1)
    base = np.array([shift + np.outer(np.eye(n)[-1], rng.normal(size=n))
                     for _ in range(2 ** q)])
    A = np.concatenate([b + 0.05 * rng.normal(size=(nvertices, n, n))
                        + np.einsum('i,vj->vij', np.eye(n)[-1], rng.normal(size=(nvertices, n)))
                        for b in base])
    Bv = np.eye(n)[:, -1:] * rng.uniform(0.7, 1.3, size=(nvertices, 1, 1))
    B = np.concatenate([Bv] * 2 ** q)
    return tsfuzzy.TSSystem.from_vertices(A, B, premises, uncertain=nvertices)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--repeat', type=int, default=3)
    parser.add_argument('--config', default=ROBUST_CONFIG)
    parser.add_argument('--skip-auv', action='store_true')
    parser.add_argument('--skip-polytopes', action='store_true')
    args = parser.parse_args()
    warnings.simplefilter('ignore')
    rows = []
    if not args.skip_auv:
        for label, ts, crit in auv_problems(args.config):
            rows.append(compare(label, ts, crit, args.repeat))
            print(json.dumps(rows[-1]), flush=True)
    if not args.skip_polytopes:
        for q, nvertices in ((1, 8), (2, 16), (3, 16), (3, 32), (4, 32), (4, 64)):
            ts = polytope(q, nvertices, seed=q * 100 + nvertices)
            rows.append(compare(f"random polytope, {2 ** q} measured rules x {nvertices}",
                                ts, (tsfuzzy.DecayRate(0.1),), args.repeat))
            print(json.dumps(rows[-1]), flush=True)
    total = {mode: sum(r[f'{mode} s'] for r in rows) for mode in ('generated', 'all')}
    print(json.dumps({'every verdict the same': all(r['same verdict'] for r in rows),
                      'sum of medians, generated s': round(total['generated'], 2),
                      'sum of medians, all s (baseline)': round(total['all'], 2)}))


if __name__ == '__main__':
    main()
