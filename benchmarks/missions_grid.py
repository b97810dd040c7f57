"""Mission grid: how the AUV command handles missions it was not tuned for.

Twelve user-style missions — 0.2 to 8 m/s, radii 3 to 150 m, 2 to 6 waypoints, the
default vehicle and CyberShip II, initial errors scaled to the vehicle — run through
``python -m auv_example``'s pipeline (``run_mission`` + ``summary``).  For each: the
verdict, or 'refused' (by the physical or the design pre-check, with the time it took),
the final position error against the initial offset, the time in saturation, the box
scale the sizing certified, the junction speed flown (``mission.junction_speed =
"auto"``: the constant speed first, slower at the junctions if the guarantee was
lost), and whether it meets the acceptance of issue 11 (certified; or converged —
final position error below half the initial offset — without saturation; or refused
in under 5 s).

With ``--random N`` the grid is followed by N random missions (:func:`random_missions`,
reproducible from ``--seed``): the two vehicles in turn, a speed, turning radius, 2 to 4
legs and an initial error drawn from ranges scaled to the vehicle, none of them chosen
from the grid.  The shares are printed for the grid, the random missions and both.

Usage: ``python benchmarks/missions_grid.py [--path dubins|continuous_curvature]
[--random N] [--seed S]`` (``--path`` sets ``[mission] path`` of every mission; it prints
the share of each verdict and the time per mission).
"""

import argparse
import copy
import os
import sys
import time
import warnings

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))

import tsfuzzy  # noqa: E402
from auv_example.config import load_config  # noqa: E402
from auv_example.mission import MissionRefused, run_mission, summary  # noqa: E402

SHIP_E0 = [-0.3, 0.3, 5, -0.05, 0, 0]
AUV_E0 = [-3, 3, 5, -0.5, 0, 0]
ZIGZAG = [[0, 0, 0], [300, 120, 45], [600, -80, -30]]
LOOP = [[0, 0, 0], [250, 200, 90], [0, 400, 180], [-200, 200, -90]]
GRID = [   # (vehicle, v_ref, radii, waypoints, e0)
    ('cybership2', 0.2, [3.0, 4.0], [[0, 0, 0], [15, 6, 45], [30, -4, -30]], SHIP_E0),
    ('cybership2', 0.2, [15.0] * 4, [[0, 0, 0], [20, 8, 45], [40, -5, -30], [60, 5, 0],
                                     [80, 0, 0]], [-0.2, 0.2, 3, -0.03, 0, 0]),
    ('cybership2', 0.5, [30.0], [[0, 0, 0], [60, 20, 30]], [-0.5, 0.5, 5, -0.1, 0, 0]),
    ('cybership2', 1.0, [3.0] * 2, [[0, 0, 0], [15, 6, 45], [30, -4, -30]], SHIP_E0),
    ('literature', 0.5, [30.0] * 2, ZIGZAG, AUV_E0),
    ('literature', 2.0, [70.0] * 3, LOOP, AUV_E0),
    ('literature', 2.0, [150.0], [[0, 0, 0], [800, 300, 0]], [-2, 2, 5, -0.3, 0, 0]),
    ('literature', 5.0, [30.0] * 2, ZIGZAG, AUV_E0),
    ('literature', 5.0, [70.0] * 5, [[0, 0, 0], [300, 100, 30], [600, -100, -30],
                                     [900, 100, 30], [1200, -100, -30], [1500, 0, 0]], AUV_E0),
    ('literature', 5.0, [150.0] * 3, LOOP, AUV_E0),
    ('literature', 8.0, [150.0] * 2, [[0, 0, 0], [600, 240, 45], [1200, -160, -30]], AUV_E0),
    ('literature', 8.0, [50.0] * 2, ZIGZAG, AUV_E0),
]


def mission_config(vehicle, v, radii, wp, e0, path='dubins') -> dict:
    """The mission file of one grid entry: the defaults with its legs, vehicle and e0."""
    cfg = copy.deepcopy(load_config())
    cfg['mission'].update(waypoints=wp, radii=radii, v_ref=v, dt=0.5, path=path)
    cfg['vehicle'] = {'preset': vehicle}
    cfg['initial']['error'] = e0
    return cfg


#: Ranges of the random missions, per vehicle: speed [m/s], turning radius [m] (at least
#: ``radius_per_speed * v``), and the scale of the initial error (times ``e0``).
RANDOM_RANGES = {
    'literature': {'v': (0.5, 6.0), 'radius': (20.0, 150.0), 'radius_per_speed': 10.0,
                   'e0': AUV_E0},
    'cybership2': {'v': (0.1, 1.0), 'radius': (2.0, 30.0), 'radius_per_speed': 5.0,
                   'e0': SHIP_E0},
}


def random_missions(count: int, seed: int) -> list:
    """`count` missions as GRID entries, drawn with ``numpy.random.default_rng(seed)``.

    Each leg is 4 to 10 turning radii long, its heading change up to 90 degrees and the
    heading at the waypoint up to 60 degrees off the leg's direction; the initial error
    is the vehicle's ``e0`` times a factor in [0.3, 1.2] with its heading error's sign
    drawn.
    """
    rng = np.random.default_rng(seed)
    out = []
    for i in range(count):
        vehicle = ('literature', 'cybership2')[i % 2]
        rr = RANDOM_RANGES[vehicle]
        v = float(rng.uniform(*rr['v']))
        radius = float(rng.uniform(max(rr['radius'][0], rr['radius_per_speed'] * v),
                                   max(rr['radius'][1], 2 * rr['radius_per_speed'] * v)))
        wp, course = [[0.0, 0.0, 0.0]], 0.0
        for _ in range(int(rng.integers(2, 5)) - 1):
            course += float(rng.uniform(-90.0, 90.0))
            length = float(rng.uniform(4.0, 10.0)) * radius
            x, y, _ = wp[-1]
            wp.append([round(float(x + length * np.cos(np.deg2rad(course))), 1),
                       round(float(y + length * np.sin(np.deg2rad(course))), 1),
                       round(course + float(rng.uniform(-60.0, 60.0)), 1)])
        e0 = (np.array(rr['e0']) * rng.uniform(0.3, 1.2)).round(3)
        e0[2] *= rng.choice([-1.0, 1.0])
        out.append((vehicle, round(v, 2), [round(radius, 1)] * (len(wp) - 1), wp, e0.tolist()))
    return out


def _shares(label: str, outcomes: list, times: list) -> str:
    counts = {}
    for o in outcomes:
        counts[o] = counts.get(o, 0) + 1
    return (f"{label}: " + ", ".join(f"{k} {n} of {len(outcomes)}" for k, n in
                                      sorted(counts.items())) +
            f"; time per mission median {np.median(times):.1f} s, max {max(times):.1f} s")


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--path', default='dubins', choices=['dubins', 'continuous_curvature'])
    parser.add_argument('--random', type=int, default=0, help="random missions after the grid")
    parser.add_argument('--seed', type=int, default=1, help="seed of the random missions")
    args = parser.parse_args()
    warnings.simplefilter('ignore')
    missions = GRID + random_missions(args.random, args.seed)
    counts, accepted, times, outcomes = {}, 0, [], []
    for vehicle, v, radii, wp, e0 in missions:
        cfg = mission_config(vehicle, v, radii, wp, e0, args.path)
        t0 = time.perf_counter()
        try:
            s = summary(run_mission(cfg, log=lambda *a: None))
        except MissionRefused as exc:
            took = time.perf_counter() - t0
            outcome, ok, detail = 'refused', took < 5.0, str(exc)[:70]
        except (tsfuzzy.InfeasibleError, tsfuzzy.CertificateError) as exc:
            took = time.perf_counter() - t0
            outcome, ok, detail = 'no design', False, str(exc)[:70]
        else:
            took = time.perf_counter() - t0
            act = s['actuators']
            sat = act['saturated_Fu_s'] + act['saturated_Fr_s']
            final = s['tracking']['final_position_error_m']
            outcome = s['verdict']
            ok = outcome.startswith('certified') or (
                final < 0.5 * np.hypot(e0[0], e0[1]) and sat == 0)
            detail = (f"final {final:.3g} m (offset {np.hypot(e0[0], e0[1]):.3g}), saturated "
                      f"{sat:.3g} s, box scale {s['sizing']['box_scale']}, junction speed "
                      f"{s['mission']['junction_speed']:g} v_ref")
        counts[outcome] = counts.get(outcome, 0) + 1
        accepted += ok
        times.append(took)
        outcomes.append(outcome)
        print(f"{vehicle:10s} v={v:4.2f} R={radii[0]:5.1f} n={len(wp)}  {outcome:24s} "
              f"{'meets' if ok else 'FAILS'}  {took:5.1f} s  {detail}", flush=True)
    g = len(GRID)
    print(f"path {args.path}; {accepted} of {len(missions)} meet the acceptance")
    print(_shares("grid", outcomes[:g], times[:g]))
    if args.random:
        print(_shares(f"random (seed {args.seed})", outcomes[g:], times[g:]))
        print(_shares("all", outcomes, times))


if __name__ == '__main__':
    main()
