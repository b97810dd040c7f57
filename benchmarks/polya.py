"""Pólya relaxation benchmark: time and largest decay rate against the degree.

A three-rule model (Tanaka & Wang's two-rule family extended by a third vertex, a
different B per rule) and ``tsfuzzy.pdc(ts, DecayRate(a), relaxation=polya(d))`` for
d = 0..12, beside the pairwise relaxation (the baseline, ``polya(0)`` by definition):
the median time of a certified design (Clarabel, ``repeat`` runs each), the number of
LMIs, and the largest feasible decay rate found by bisection (``is_feasible``).

Usage: ``python benchmarks/polya.py [--repeat 3] [--max-degree 12]``
"""

import argparse
import statistics
import time
import warnings

import numpy as np

import tsfuzzy


def model() -> tsfuzzy.TSSystem:
    A = np.array([[[2.0, -10.0], [1.0, 0.0]], [[-1.0, -10.0], [1.0, 0.0]],
                  [[0.5, -8.0], [1.0, -0.5]]])
    B = np.array([[[1.0], [0.0]], [[3.0], [0.0]], [[1.8], [0.3]]])
    return tsfuzzy.TSSystem.from_vertices(A, B, weights=lambda x, s: np.full(3, 1 / 3))


def largest_decay(ts, relaxation) -> float:
    return tsfuzzy.bisect(lambda a: tsfuzzy.is_feasible(ts, tsfuzzy.DecayRate(a),
                                                        relaxation=relaxation),
                          0.0, 20.0, 0.01) or 0.0


def timed(ts, relaxation, alpha, repeat):
    times, ctrl = [], None
    for _ in range(repeat):
        t0 = time.perf_counter()
        ctrl = tsfuzzy.pdc(ts, tsfuzzy.DecayRate(alpha), relaxation=relaxation, hints=False,
                           solver='clarabel')
        times.append(time.perf_counter() - t0)
    return statistics.median(times), ctrl


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--repeat', type=int, default=3)
    parser.add_argument('--max-degree', type=int, default=12)
    args = parser.parse_args()
    warnings.simplefilter('ignore')
    ts = model()
    base_rate = largest_decay(ts, 'pairwise')
    alpha = 0.5 * base_rate
    base_t, base = timed(ts, 'pairwise', alpha, args.repeat)
    print(f"baseline pairwise: {len(base.certificate.checks)} LMIs, design at alpha={alpha:.3g} "
          f"{base_t * 1e3:.1f} ms (median of {args.repeat}), largest decay rate "
          f"{base_rate:.3f}")
    print(f"{'d':>3} {'LMIs':>5} {'design [ms]':>12} {'x pairwise':>11} {'largest alpha':>14}")
    for d in range(args.max_degree + 1):
        relax = tsfuzzy.polya(d)
        t, ctrl = timed(ts, relax, alpha, args.repeat)
        assert ctrl.certificate.passed
        rate = largest_decay(ts, relax)
        print(f"{d:>3} {len(ctrl.certificate.checks):>5} {t * 1e3:>12.1f} {t / base_t:>11.2f} "
              f"{rate:>14.3f}")


if __name__ == '__main__':
    main()
