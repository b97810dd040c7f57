# envelope.py - which error boxes make the AUV LMIs feasible
"""Feasibility envelope of the AUV tracking design (``python -m auv_example.envelope``).

Scales the paper's error box (re in [-1.5, 1.5] rad/s, ue in [-10, 10] m/s,
psie in [-pi/4, pi/4]) by a factor c in [0, 1] and finds by bisection the
largest feasible c, with the default vehicle and the default mission's
reference envelope, for (a) quadratic stabilisation and (b) the paper's
criteria DecayRate(0.05) + GuaranteedCost(0.1 I, 0.03 I, e0); then, for (b),
each dimension alone (the others at the default mission box).

``--family fuzzy`` does the same with a fuzzy Lyapunov function
(``tsfuzzy.FuzzyLyapunov(phi)``, ``--phi``, default 0.1 1/s) and the non-PDC law,
without the per-dimension searches.  Slow: one decision of the 32-rule fuzzy
design takes about a minute (Clarabel), a bisection several.  The
membership-dependent relaxation is not offered: its cells of the six premise
variables (two each: 64 cells of up to 32 weight vertices, some 33,000 pair
blocks) are far beyond a solve of this size.

"""

from __future__ import annotations

import argparse
import json
import time
import warnings

import numpy as np

import tsfuzzy

from .config import load_config, vehicle_parameters
from .reference import reference
from .sizing import decay_rate
from .tracking import PAPER_ERROR_BOX, error_tssystem

__all__ = ['mission_envelope', 'main']


def mission_envelope(cfg: dict | None = None, tol: float = 0.01,
                     lyapunov: str | tsfuzzy.LyapunovFamily = 'quadratic') -> dict:
    """Feasibility envelopes as a dictionary (see the module docstring)."""
    from .dubins import plan

    cfg = load_config() if cfg is None else cfg
    params = vehicle_parameters(cfg)
    wp = np.asarray(cfg['mission']['waypoints'], dtype=float)
    wp[:, 2] = np.deg2rad(wp[:, 2])
    env = reference(plan(wp, cfg['mission']['radii']), cfg['mission']['v_ref'],
                    params).envelope()
    default = {'re': tuple(cfg['error_box']['re']), 'ue': tuple(cfg['error_box']['ue']),
               'psie': tuple(np.deg2rad(cfg['error_box']['psie_deg']))}
    e0 = np.asarray(cfg['initial']['error'], dtype=float)
    e0[2] = np.deg2rad(e0[2])

    def build(c, dim=None):
        box = {k: (c * lo, c * hi) for k, (lo, hi) in PAPER_ERROR_BOX.items()} \
            if dim is None else dict(default, **{dim: tuple(c * v for v in PAPER_ERROR_BOX[dim])})
        return error_tssystem(params, box, env)

    d = cfg['design']
    alpha = decay_rate(params) if d['alpha'] == 'auto' else float(d['alpha'])
    cost = (tsfuzzy.DecayRate(alpha),
            tsfuzzy.GuaranteedCost(0.1 * np.eye(6), 0.03 * np.eye(2), e0))
    family = tsfuzzy.resolve_lyapunov(lyapunov)
    quadratic = family.name == 'quadratic'
    out = {'paper_box': {k: list(v) for k, v in PAPER_ERROR_BOX.items()},
           'default_box': {k: list(v) for k, v in default.items()}, 'envelope': env,
           'lyapunov': repr(family)}
    with warnings.catch_warnings():
        warnings.simplefilter('ignore')
        for name, crit, dims in (('stability', (tsfuzzy.Stability(),), None),
                                 ('decay_and_cost', cost,
                                  ['re', 'ue', 'psie'] if quadratic else None)):
            t0 = time.perf_counter()
            res = tsfuzzy.feasibility_envelope(build, crit, (0.0, 1.0), tol=tol,
                                               dimensions=dims, lyapunov=family)
            out[name] = {'scale': res.scale, 'infeasible_above': res.infeasible_above,
                         'largest_box': {k: [res.scale * lo, res.scale * hi]
                                         for k, (lo, hi) in PAPER_ERROR_BOX.items()},
                         'seconds': time.perf_counter() - t0}
            if dims:
                out[name]['per_dimension'] = {
                    k: {'scale': r.scale, 'largest_bound': r.scale * PAPER_ERROR_BOX[k][1]}
                    for k, r in res.per_dimension.items()}
    return out


def main(argv: list[str] | None = None) -> int:
    """Print the envelopes of the default mission as JSON."""
    parser = argparse.ArgumentParser(prog='python -m auv_example.envelope',
                                     description=__doc__.splitlines()[0])
    parser.add_argument('--family', choices=('quadratic', 'fuzzy'), default='quadratic')
    parser.add_argument('--phi', type=float, default=0.1,
                        help="bound of |dw_k/dt| of the fuzzy Lyapunov function [1/s]")
    parser.add_argument('--tol', type=float, default=0.01)
    args = parser.parse_args(argv)
    family = 'quadratic' if args.family == 'quadratic' else tsfuzzy.FuzzyLyapunov(args.phi)
    print(json.dumps(mission_envelope(tol=args.tol, lyapunov=family), indent=1,
                     default=float))
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
