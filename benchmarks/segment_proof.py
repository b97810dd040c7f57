"""Segment-scheduled proofs: which missions one design per segment proves a priori.

For every mission, ``python -m auv_example``'s pipeline (``run_mission`` + ``summary``) is
run twice in the same process, one after the other: with ``[design] segments = false``
(the baseline: one design for the whole mission and its proof,
:mod:`auv_example.guarantee`) and with the default ``segments = true`` (when that design
proves nothing a priori, one design per reference segment and the chain of
:mod:`auv_example.segments`).  It prints both verdicts, the segment where the chain stops
(or its largest level), and the time of each run.

Missions: the default mission (5 m/s), the default route at 2 m/s, the two-leg 2 m/s
mission of README's table (radii 40 and 30 m); with ``--grid`` also the twelve missions of
``benchmarks/missions_grid.py``.

Usage: ``python benchmarks/segment_proof.py [--grid]``
"""

import argparse
import copy
import os
import sys
import time
import warnings

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))

from missions_grid import GRID, mission_config  # noqa: E402

import tsfuzzy  # noqa: E402
from auv_example.config import load_config  # noqa: E402
from auv_example.mission import MissionRefused, run_mission, summary  # noqa: E402


def _missions(grid: bool) -> list:
    default = load_config()
    slow = copy.deepcopy(default)
    slow['mission']['v_ref'] = 2.0
    two = copy.deepcopy(slow)
    two['mission'].update(waypoints=[[0.0, 0.0, 0.0], [300.0, 100.0, 45.0],
                                     [500.0, -50.0, -30.0]], radii=[40.0, 30.0])
    out = [("default (5 m/s)", default), ("default route at 2 m/s", slow),
           ("two legs, 2 m/s, radii 40 and 30 m", two)]
    if grid:
        out += [(f"grid: {veh} {v} m/s radii {radii[0]:g} m, {len(wp) - 1} legs",
                 mission_config(veh, v, radii, wp, e0)) for veh, v, radii, wp, e0 in GRID]
    return out


def _run(cfg: dict) -> tuple:
    t0 = time.perf_counter()
    try:
        s = summary(run_mission(cfg, log=lambda *a: None))
    except (MissionRefused, tsfuzzy.InfeasibleError, tsfuzzy.CertificateError) as exc:
        return f"refused ({type(exc).__name__})", "", time.perf_counter() - t0
    seg = s['segments']
    if not seg['tried']:
        note = "chain not tried"
    elif seg['holds']:
        note = (f"chain holds: {len(seg['levels'])} segments, largest V_k "
                f"{max(seg['levels']):.3g}, simulated {max(seg['simulated_peak_levels']):.3g}")
    else:
        note = f"chain stops: {seg['reason'][:60]}"
    return s['verdict'], note, time.perf_counter() - t0


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--grid', action='store_true', help="also the twelve grid missions")
    args = parser.parse_args()
    warnings.simplefilter('ignore')
    gained = 0
    missions = _missions(args.grid)
    for name, cfg in missions:
        base = copy.deepcopy(cfg)
        base['design']['segments'] = False
        b_verdict, _, b_time = _run(base)
        verdict, note, took = _run(cfg)
        gained += verdict == 'certified a priori' != b_verdict
        print(f"{name}: baseline {b_verdict} ({b_time:.1f} s); with segments {verdict} "
              f"({took:.1f} s; {note})", flush=True)
    print(f"{gained} of {len(missions)} missions proven a priori only by the segment chain")


if __name__ == '__main__':
    main()
