"""Mission grid: how the AUV command handles missions it was not tuned for.

Runs ``python -m auv_example``'s pipeline (``run_mission`` + ``summary``) on a
grid of user-style missions — speeds 0.5 to 8 m/s, radii 30 to 150 m, two
waypoint sets, the default vehicle and error box — and prints, for each, the
outcome: the verdict ('certified a priori', 'certified a posteriori',
'guarantee lost'), 'refused' (by the physical pre-check, with the time it
took), or 'no design' (the synthesis refused, with its reason), beside the
final position error and the wall time.

Usage: ``python benchmarks/missions_grid.py``
"""

import copy
import os
import sys
import time
import warnings

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))

import tsfuzzy  # noqa: E402
from auv_example.config import load_config  # noqa: E402
from auv_example.mission import MissionRefused, run_mission, summary  # noqa: E402

WAYPOINTS = {
    'zigzag': [[0.0, 0.0, 0.0], [300.0, 120.0, 45.0], [600.0, -80.0, -30.0]],
    'loop': [[0.0, 0.0, 0.0], [250.0, 200.0, 90.0], [0.0, 400.0, 180.0], [-200.0, 200.0, -90.0]],
}


def main():
    warnings.simplefilter('ignore')
    rows = []
    for name, wp in WAYPOINTS.items():
        for v in (0.5, 2.0, 5.0, 8.0):
            for radius in (30.0, 70.0, 150.0):
                cfg = copy.deepcopy(load_config())
                cfg['mission'].update(waypoints=wp, radii=[radius] * (len(wp) - 1), v_ref=v,
                                      dt=0.5)
                t0 = time.perf_counter()
                try:
                    s = summary(run_mission(cfg, log=lambda *a: None))
                    outcome = s['verdict']
                    err = f"{s['tracking']['final_position_error_m']:.3g} m"
                except MissionRefused as exc:
                    outcome, err = 'refused', str(exc)[:60]
                except (tsfuzzy.InfeasibleError, tsfuzzy.CertificateError, ValueError) as exc:
                    outcome, err = 'no design', str(exc)[:60]
                rows.append((name, v, radius, outcome, err, time.perf_counter() - t0))
                print(f"{name:7s} v={v:4.1f} R={radius:5.0f}  {outcome:24s} "
                      f"{rows[-1][5]:6.1f} s  {err}", flush=True)
    counts = {}
    for r in rows:
        counts[r[3]] = counts.get(r[3], 0) + 1
    print("outcomes:", counts)


if __name__ == '__main__':
    main()
