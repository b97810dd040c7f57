"""Simulation cost of a reference slowed down at its junctions: smooth s(t) against linear.

The default mission (`auv_example/mission.toml`'s embedded default) is flown with one
certified design (the sized design of the constant-speed mission, made once) on the
reference slowed to each ``--factors`` share of v_ref at the junctions
(``auv_example.reference.junction_slowdown``), as ``python -m auv_example`` simulates it
(``tsfuzzy.simulate``, LSODA at the mission's tolerances, segment by segment).  Two
arc lengths ``s(t)`` of the same speed profile are compared in the same run: the cubic
Hermite interpolant with the speed as its slope (what ``reference`` builds) and the
baseline, the piecewise linear interpolant of the same nodes (what it built before: the
speed then kinks at every node).  Printed per factor: right-hand-side evaluations, the
median wall time over ``--repeat`` runs (the two interleaved), their ratio, and the
largest difference of the simulated tracking errors between the two (they track the
same reference to the interpolation error, so it should be small against the errors).

Usage: ``python benchmarks/slowed_reference.py [--factors 0.5 0.35] [--repeat 3]``
"""

import argparse
import copy
import dataclasses
import json
import os
import statistics
import sys
import time
import warnings

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))

import tsfuzzy  # noqa: E402
from auv_example.closed_loop import closed_loop, initial_state  # noqa: E402
from auv_example.config import load_config, vehicle_parameters  # noqa: E402
from auv_example.mission import JUNCTION_RAMP, _design_settings, planner  # noqa: E402
from auv_example.reference import junction_slowdown, reference  # noqa: E402
from auv_example.sizing import size_design  # noqa: E402
from auv_example.tracking import tracking_error  # noqa: E402


class Linear:
    """The baseline: ``s(t)`` linear between the nodes of the smooth interpolant."""

    def __init__(self, smooth) -> None:
        self.x, self.y = smooth.x, smooth.y

    def __call__(self, t):
        return np.interp(t, self.x, self.y)


def fly(ref, ctrl, ds):
    """One simulation as the mission command's: (evaluations, seconds, errors)."""
    timepts = np.unique(np.concatenate([np.arange(0.0, ref.duration, ds.dt),
                                        ref.breakpoints]))
    x0 = np.concatenate([initial_state(ds.e0, ref.at(0.0)), [0.0]])
    sim = ds.simulation
    t0 = time.perf_counter()
    resp = tsfuzzy.simulate(closed_loop(ref, ctrl, ds.params, ds.Q, ds.R), timepts, x0,
                            breakpoints=ref.breakpoints[1:-1], method=sim['method'],
                            rtol=sim['rtol'], atol=sim['atol'])
    seconds = time.perf_counter() - t0
    return resp.nfev, seconds, tracking_error(resp.states[:6], ref.at(timepts))


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--factors', type=float, nargs='+', default=[0.5, 0.35])
    parser.add_argument('--repeat', type=int, default=3)
    args = parser.parse_args()
    warnings.simplefilter('ignore')
    cfg = load_config(None)
    params = vehicle_parameters(cfg)
    m = cfg['mission']
    wp = np.asarray(m['waypoints'], dtype=float)
    wp[:, 2] = np.deg2rad(wp[:, 2])
    planned, sway = planner(cfg)
    path = planned(wp, m['radii'])
    v_ref = float(m['v_ref'])
    ds = _design_settings(cfg, params)
    sized = size_design(reference(path, v_ref, params, sway=sway), params, ds.e0, ds.fixed,
                        input_fraction=ds.input_fraction, alpha=ds.alpha, Q=ds.Q, R=ds.R)
    ctrl = sized.design.controller
    ramp = JUNCTION_RAMP * params.m22 / params.d22 * v_ref
    for factor in args.factors:
        smooth = reference(path, junction_slowdown(path, v_ref, factor, ramp), params,
                           eq7=True)
        speed = smooth.v_ref
        linear_speed = copy.copy(speed)
        linear_speed.s_of_t = Linear(speed.s_of_t)
        linear = dataclasses.replace(smooth, v_ref=linear_speed,
                                     _s_of_t=Linear(smooth._s_of_t))
        times, flown = {'smooth': [], 'linear': []}, {}
        for _ in range(args.repeat):
            for name, ref in (('smooth', smooth), ('linear', linear)):
                nfev, seconds, errors = fly(ref, ctrl, ds)
                times[name].append(seconds)
                flown[name] = (nfev, errors)
        med = {k: statistics.median(v) for k, v in times.items()}
        (n_smooth, e_smooth), (n_linear, e_linear) = flown['smooth'], flown['linear']
        print(json.dumps({'factor': factor,
                          'evaluations (smooth, linear)': [n_smooth, n_linear],
                          'median s (smooth, linear)': [round(med['smooth'], 2),
                                                        round(med['linear'], 2)],
                          'speed-up': round(med['linear'] / med['smooth'], 2),
                          'largest error difference': float(np.max(np.abs(e_smooth - e_linear))),
                          'largest error': float(np.max(np.abs(e_smooth)))}), flush=True)

if __name__ == '__main__':
    main()
