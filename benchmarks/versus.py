"""Mission times of this tree against another checkout of the project, interleaved.

Each mission is run through ``python -m auv_example``'s pipeline (``run_mission`` +
``summary``) in a fresh process, alternately with this tree and with the baseline tree
(e.g. ``git worktree add /tmp/base <commit>``), ``--repeat`` times each; the verdicts, the
median wall time of each and their ratio are printed.  A fresh process per run keeps the
caches of one run (segment models, drift tables) from speeding up the next.

Missions: the default mission (5 m/s), the default route at 2 m/s, the two-leg 2 m/s
mission of README's table, and the grid's 8 m/s continuous-curvature mission on 150 m
radii (``benchmarks/missions_grid.py --path continuous_curvature``), the slowest to decide.

Usage: ``python benchmarks/versus.py BASELINE_TREE [--repeat N] [--only NAME]``
"""

import argparse
import json
import os
import subprocess
import sys

import numpy as np

HERE = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..")

#: One run in a child process: the mission's configuration from the tree's own defaults
#: and grid, its verdict and wall time printed as JSON.
CHILD = r"""
import copy, json, sys, time, warnings
sys.path.insert(0, sys.argv[1]); sys.path.insert(0, sys.argv[1] + '/benchmarks')
warnings.simplefilter('ignore')
from auv_example.config import load_config
from auv_example.mission import MissionRefused, run_mission, summary
from missions_grid import AUV_E0, mission_config
name = sys.argv[2]
cfg = copy.deepcopy(load_config())
if name != 'default':
    cfg['mission']['v_ref'] = 2.0
if name == 'two legs 2 m/s':
    cfg['mission'].update(waypoints=[[0.0, 0.0, 0.0], [300.0, 100.0, 45.0],
                                     [500.0, -50.0, -30.0]], radii=[40.0, 30.0])
if name == 'cc 8 m/s R150':
    cfg = mission_config('literature', 8.0, [150.0] * 2, [[0, 0, 0], [600, 240, 45],
                         [1200, -160, -30]], AUV_E0, 'continuous_curvature')
t0 = time.perf_counter()
try:
    verdict = summary(run_mission(cfg, log=lambda *a: None))['verdict']
except MissionRefused:
    verdict = 'refused'
print(json.dumps({'verdict': verdict, 'time_s': time.perf_counter() - t0}))
"""

MISSIONS = ('default', 'default route 2 m/s', 'two legs 2 m/s', 'cc 8 m/s R150')


def _run(tree: str, name: str) -> dict:
    out = subprocess.run([sys.executable, '-c', CHILD, tree, name], capture_output=True,
                         text=True, check=True)
    return json.loads(out.stdout.strip().splitlines()[-1])


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('baseline', help="the other checkout's top directory")
    parser.add_argument('--repeat', type=int, default=1)
    parser.add_argument('--only', choices=MISSIONS, default=None)
    args = parser.parse_args()
    if not os.path.isdir(os.path.join(args.baseline, 'auv_example')):
        parser.error(f"{args.baseline!r} holds no auv_example: give a checkout's top directory")
    for name in MISSIONS if args.only is None else (args.only,):
        runs = {'this tree': [], 'baseline': []}
        for _ in range(args.repeat):
            for label, tree in (('baseline', args.baseline), ('this tree', HERE)):
                runs[label].append(_run(tree, name))
        med = {k: float(np.median([r['time_s'] for r in v])) for k, v in runs.items()}
        print(json.dumps({'mission': name,
                          'verdict': runs['this tree'][0]['verdict'],
                          'baseline verdict': runs['baseline'][0]['verdict'],
                          'median s': round(med['this tree'], 1),
                          'baseline median s': round(med['baseline'], 1),
                          'ratio': round(med['this tree'] / med['baseline'], 2),
                          'runs': args.repeat}), flush=True)


if __name__ == '__main__':
    main()
