"""Conservatism benchmark: feasibility maps of the literature's examples, per method.

1. Tanaka & Wang's two-rule family (*Fuzzy Control Systems Design and Analysis*, 2001,
   the CFS examples of chapter 3): A1 = [[2, -10], [1, 0]], A2 = [[a, -10], [1, 0]],
   B1 = [1, 0]', B2 = [b, 0]', PDC stabilisation with DecayRate(alpha) over a grid of
   (a, b): pairwise (the baseline), Pólya(2), membership-dependent (cells of the
   premise x0 in [-1, 1]) and the fuzzy Lyapunov design with phi = 0.1 and 1.
2. Lee, Park & Joo (Inf. Sci. 185, 2012), example 2: A1 = [[-2, 4], [-1, -2]],
   A2 = [[-2, 4], [-(1 + lam), -2]], w1 = (1 + sin x1)/2, |x1| <= pi/2; stability
   analysis over lam for the quadratic function and fuzzy ones (phi per column), with
   the proven region (lyapunov_region) of the largest lam each proves.

Each point is decided with a proof (a certified point, or a verified infeasibility
certificate); the counts and the time per map are printed beside the baseline's.  The
published figures of these papers are not reproduced here number by number: the papers
print maps, not tables, and this script states only what it computes.

Usage: ``python benchmarks/conservatism.py [--grid 9] [--alpha 0.5]``
"""

import argparse
import time
import warnings

import numpy as np
import sympy as sp

import tsfuzzy


def textbook(a: float, b: float) -> tsfuzzy.TSSystem:
    A = np.array([[[2.0, -10.0], [1.0, 0.0]], [[a, -10.0], [1.0, 0.0]]])
    B = np.array([[[1.0], [0.0]], [[b], [0.0]]])
    return tsfuzzy.TSSystem.from_vertices(A, B, [tsfuzzy.Premise('x0', bounds=(-1, 1))],
                                          domain={'x0': (-1, 1)})


def textbook_maps(grid: int, alpha: float) -> None:
    a_values = np.linspace(-10, 10, grid)
    b_values = np.linspace(-10, 30, grid)
    methods = {                 # label: keyword arguments of is_feasible for one model
        'pairwise (baseline)': lambda ts: {'relaxation': 'pairwise'},
        'polya(2)': lambda ts: {'relaxation': tsfuzzy.polya(2)},
        'membership-dependent(8)': lambda ts: {
            'relaxation': tsfuzzy.membership_dependent(ts, 8)},
        'fuzzy Lyapunov phi=1': lambda ts: {'lyapunov': tsfuzzy.FuzzyLyapunov(1.0)},
        'fuzzy Lyapunov phi=0.1': lambda ts: {'lyapunov': tsfuzzy.FuzzyLyapunov(0.1)},
    }
    print(f"Tanaka & Wang family, DecayRate({alpha}), a in [-10, 10], b in [-10, 30], "
          f"{grid} x {grid} points")
    base = None
    for label, kwargs in methods.items():
        t0 = time.perf_counter()
        counts = {True: 0, False: 0, None: 0}
        for a in a_values:
            for b in b_values:
                ts = textbook(a, b)
                counts[tsfuzzy.is_feasible(ts, tsfuzzy.DecayRate(alpha), **kwargs(ts))] += 1
        seconds = time.perf_counter() - t0
        base = base or counts[True]
        print(f"  {label:26s} feasible {counts[True]:4d} ({counts[True] / base:5.2f} x "
              f"baseline), proven infeasible {counts[False]:4d}, undecided {counts[None]:3d}; "
              f"{seconds:6.1f} s")


def lee_park_joo() -> None:
    x1, x2 = sp.symbols('x1 x2')
    print("Lee, Park & Joo (2012) example 2: largest lam proven stable (bisection in "
          "[0, 200]), and the proven region at that lam")

    def model(value):
        w = (1 + sp.sin(x1)) / 2
        A = sp.Matrix([[-2, 4], [-1 - value * (1 - w), -2]])
        return tsfuzzy.tssys(A, sp.zeros(2, 1), [x1, x2], ['u'],
                             {x1: (-sp.pi / 2, sp.pi / 2)})

    for label, family in (('quadratic (baseline)', 'quadratic'),
                          ('fuzzy phi=0.5', tsfuzzy.FuzzyLyapunov(0.5)),
                          ('fuzzy phi=1', tsfuzzy.FuzzyLyapunov(1.0)),
                          ('fuzzy phi=2', tsfuzzy.FuzzyLyapunov(2.0))):
        t0 = time.perf_counter()
        best = tsfuzzy.bisect(lambda v, f=family: tsfuzzy.is_stable(model(v), lyapunov=f),
                              0.0, 200.0, 0.5)
        region = ""
        if best:
            res = tsfuzzy.stability_analysis(model(best), lyapunov=family)
            if res.stable:
                reg = tsfuzzy.lyapunov_region(res)
                region = ", region box " + ", ".join(
                    f"|{k}| <= {hi:.3f}" for k, (_, hi) in reg.box.items()) + \
                    f" (limited by {reg.binding})"
        print(f"  {label:22s} lam <= {best if best is not None else 'none'}{region}; "
              f"{time.perf_counter() - t0:.1f} s")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--grid', type=int, default=9)
    parser.add_argument('--alpha', type=float, default=0.5)
    args = parser.parse_args()
    warnings.simplefilter('ignore')
    textbook_maps(args.grid, args.alpha)
    lee_park_joo()


if __name__ == '__main__':
    main()
