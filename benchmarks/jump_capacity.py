"""How much of each junction jump any quadratic proof of a Dubins mission can hold.

A proof of the mission by sublevel sets (``auv_example.guarantee``: the error in a level
set of ``V`` until the junction, then ``e + Delta_j`` in the next set) needs, after junction
``j``, a set invariant under the next segment's dynamics that holds ``e + Delta_j`` for
every ``e`` of the decayed set before it.  That set is centred on the origin, so it holds
``Delta_j`` itself: whatever ``V`` is used before the junction, whether ``V`` is common or
switched per segment, and however fast it decays, the set after the junction must hold the
jump.  So the largest share ``s`` of ``Delta_j`` that some quadratic ``V`` holds in a level
set invariant under the next segment alone, with the thrust beyond the feed-forward within
the actuators there (``tsfuzzy.OutputBound`` over ``auv_example.tracking.thrust_map``, the
products of errors left out, which only makes the test easier), bounds every such proof:
``s < 1`` at one junction means none exists.

For each junction the TS model is made for the next segment alone (its own reference
envelope, a point on an arc or a line at constant speed, and the mission's sized error
box), and ``s`` is bisected with ``tsfuzzy.is_feasible`` (plain stability: no decay asked;
each answer a certified design or a verified proof of infeasibility) between the largest
share proven feasible and the smallest proven infeasible.  The thrust room is the limit
minus the segment's largest feed-forward (both signs alike, as a level set centred on the
origin needs); the last column repeats the test with the room on the side the jump pushes
the thrust to (at most ``limit + |feed-forward|``), which is easier still.

Usage: ``python benchmarks/jump_capacity.py [--config FILE] [--steps N]``
"""

import argparse
import json
import os
import sys
import time
import warnings

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))

import tsfuzzy  # noqa: E402
from auv_example.actuators import feedforward_peaks  # noqa: E402
from auv_example.config import load_config, vehicle_parameters  # noqa: E402
from auv_example.mission import _design_settings, planner  # noqa: E402
from auv_example.reference import junction_jumps, reference  # noqa: E402
from auv_example.sizing import size_design  # noqa: E402
from auv_example.tracking import SCHEDULING, error_tssystem, thrust_map  # noqa: E402


def capacity(ts, jump, C, D, room, steps: int) -> tuple:
    """``(lo, hi)``: the largest share of `jump` proven to fit and the smallest proven not
    to (None where undecided)."""
    validity = tsfuzzy.validity_box(ts)

    def fits(s: float):
        pts = s * jump[None, :]
        return tsfuzzy.is_feasible(ts, tsfuzzy.Stability(),
                                   tsfuzzy.RegionContains(pts, 1.0, validity),
                                   tsfuzzy.OutputBound(C, D, room, pts, 1.0))
    whole = fits(1.0)
    if whole is not False:
        return (1.0, None) if whole else (0.0, None)
    lo, hi, s = 0.0, 1.0, 0.5
    for _ in range(steps):
        answer = fits(s)
        if answer is None:
            return lo, hi
        lo, hi = (s, hi) if answer else (lo, s)
        s = 0.5 * (lo + hi)
    return lo, hi


def sized_mission(cfg: dict) -> tuple:
    """``(params, ref, settings, sized)``: a configuration's vehicle, reference at constant
    speed, design settings and the design sized to its error box
    (``auv_example.sizing.size_design``)."""
    params = vehicle_parameters(cfg)
    m = cfg['mission']
    wp = np.asarray(m['waypoints'], dtype=float)
    wp[:, 2] = np.deg2rad(wp[:, 2])
    planned, sway = planner(cfg)
    ref = reference(planned(wp, m['radii']), float(m['v_ref']), params, sway=sway)
    ds = _design_settings(cfg, params)
    sized = size_design(ref, params, ds.e0, ds.fixed, input_fraction=ds.input_fraction,
                        alpha=ds.alpha, Q=ds.Q, R=ds.R)
    return params, ref, ds, sized


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--config', default=None)
    parser.add_argument('--steps', type=int, default=5)
    args = parser.parse_args()
    warnings.simplefilter('ignore')
    params, ref, _, sized = sized_mission(load_config(args.config))
    box = sized.error_box
    jumps, peaks = junction_jumps(ref), feedforward_peaks(ref)
    limits = np.array([params.Fu_max, params.Fr_max])
    print(json.dumps({'box': {k: v[1] for k, v in box.items()},
                      'junctions': len(jumps)}), flush=True)
    rows = []
    for j, jump in enumerate(jumps):
        if np.linalg.norm(jump) < 1e-9:
            continue
        k = j + 1
        t = np.linspace(ref.breakpoints[k], ref.breakpoints[k + 1], 64)
        r = ref.at(t, segment=k)
        env = {str(s): (float(np.min(r[str(s)])), float(np.max(r[str(s)])))
               for s in SCHEDULING}
        t0 = time.perf_counter()
        ts = error_tssystem(params, box, env)
        C, D = thrust_map(params, env)
        room = limits - peaks[k]
        share = capacity(ts, jump, C, D, room, args.steps)
        side = capacity(ts, jump, C, D, limits + peaks[k], args.steps) if share[0] < 1 \
            else share
        rows.append({'junction': j + 1, 'jump (psie, ue, ve, re)': np.round(jump[2:], 3).tolist(),
                     'room': np.round(room).tolist(), 'share': share,
                     'share, the larger side': side,
                     'time_s': round(time.perf_counter() - t0, 1)})
        print(json.dumps(rows[-1]), flush=True)
    worst = min(rows, key=lambda row: row['share'][0]) if rows else None
    print(json.dumps({'smallest share proven to fit': worst['share'] if worst else None,
                      'at junction': worst['junction'] if worst else None,
                      'a quadratic proof possible': bool(worst is None
                                                         or worst['share'][0] >= 1)}))


if __name__ == '__main__':
    main()
