"""Robust against nominal design over the same campaign: which robust designs exist on the
default mission's box, and how each design flies the same sampled vehicles.

The default mission is designed as ``python -m auv_example`` does; on its box and envelope
the robust design of ``[design] robust = true`` (``auv_example.sizing.robust_design``: the
``[campaign]`` mass and damping ranges, ``DecayRate`` at ``alpha`` or 0.4 ``alpha``, the
mission's input bound from e0 and the corners of the campaign's initial errors, no cost) is
made (with the ``[campaign]``'s largest current as a bounded disturbance, as the command
does), and the same with the input bound from e0 alone.  The nominal design and each robust
design that exists then fly ``--runs`` campaign missions on the same seed; the shares
(certified, converged, saturated) and the final position errors are printed.

``--scale LO HI`` replaces the ``[campaign]`` ranges of the masses and the damping (the robust
design covers them and the campaign draws from them), ``--current MAX`` the largest current,
``--path`` the mission's path (``dubins`` or ``continuous_curvature``), ``--junction-speed``
the mission's ``junction_speed`` (a share of v_ref, or ``auto``), ``--designs`` which designs
fly (default all three).  Each summary line
also gives the share of sampled vehicles that can fly the mission within their thrust limits
at all (``share_flyable``, ``auv_example.actuators.flyable``).

Usage: ``python benchmarks/robust_campaign.py [--runs N] [--seed S] [--alpha A] [--scale LO HI]
[--current MAX] [--path PATH] [--junction-speed F] [--designs nominal corners e0]``
"""

import argparse
import dataclasses
import json
import os
import sys
import time
import warnings

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))

import tsfuzzy  # noqa: E402
from auv_example.campaign import prepare, run_campaign  # noqa: E402
from auv_example.config import PATHS, campaign_corners, load_config  # noqa: E402
from auv_example.mission import run_mission  # noqa: E402
from auv_example.sizing import robust_design  # noqa: E402

#: The designs that can fly: the nominal one, and the robust ones with the input bound from
#: e0 and the campaign's corners or from e0 alone.
DESIGNS = ('nominal', 'corners', 'e0')


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--runs', type=int, default=40)
    parser.add_argument('--seed', type=int, default=0)
    parser.add_argument('--alpha', type=float, default=0.02)
    parser.add_argument('--scale', type=float, nargs=2, default=None, metavar=('LO', 'HI'))
    parser.add_argument('--current', type=float, default=None, metavar='MAX')
    parser.add_argument('--path', default='dubins', choices=PATHS)
    parser.add_argument('--junction-speed', default=None, metavar='F')
    parser.add_argument('--designs', nargs='+', default=list(DESIGNS), choices=DESIGNS)
    args = parser.parse_args()
    warnings.simplefilter('ignore')
    cfg = load_config()
    cfg['mission']['path'] = args.path
    if args.junction_speed is not None:
        cfg['mission']['junction_speed'] = args.junction_speed if args.junction_speed == 'auto' \
            else float(args.junction_speed)
    if args.scale is not None:
        cfg['campaign'].update(mass_scale=list(args.scale), damping_scale=list(args.scale))
    if args.current is not None:
        cfg['campaign']['current_speed'] = [0.0, args.current]
    quiet = dict(log=lambda *a: None)
    sized = run_mission(cfg, **quiet).sizing
    nominal = prepare(cfg, **quiet)
    camp = cfg['campaign']
    scales = (tuple(camp['mass_scale']), tuple(camp['damping_scale']))
    e0 = np.asarray(cfg['initial']['error'], dtype=float)
    e0[2] = np.deg2rad(e0[2])
    print(json.dumps({'ranges': {k: camp[k] for k in ('mass_scale', 'damping_scale',
                                                       'current_speed')},
                      'box': sized.error_box, 'mu': sized.mu.tolist()}), flush=True)
    flown = [('nominal', nominal)] if 'nominal' in args.designs else []
    for key, label, starts in (
            ('corners', 'robust, input bound from e0 and the campaign corners',
             campaign_corners(camp)), ('e0', 'robust, input bound from e0', None)):
        if key not in args.designs:
            continue
        t0 = time.perf_counter()
        try:
            robust = robust_design(sized, nominal.params, e0, args.alpha, scales, starts,
                                   current=float(camp['current_speed'][1]))
            outcome = f"{robust.design.controller!r}: {robust.proof.split(';')[0]}"
            flown.append((label, dataclasses.replace(nominal,
                                                     controller=robust.design.controller)))
        except (tsfuzzy.InfeasibleError, tsfuzzy.CertificateError) as err:
            outcome = f"{type(err).__name__}: {str(err)[:300]}"
        print(json.dumps({'design': label, 'outcome': outcome,
                          'time_s': round(time.perf_counter() - t0, 1)}), flush=True)
    for label, design in flown:
        t0 = time.perf_counter()
        out = run_campaign(cfg, runs=args.runs, seed=args.seed, design=design,
                           progress=False, **quiet)
        print(label, json.dumps(dict(out['summary'], time_s=time.perf_counter() - t0)),
              flush=True)


if __name__ == "__main__":
    main()
