"""Mission benchmark: tsfuzzy's simulation path against control.interconnect.

Both simulate the same closed loop of the default mission (nonlinear AUV,
feed-forward of Eq. (10), certified PDC feedback) with the same method
(LSODA) and tolerances, in the same run:

* ``tsfuzzy``: :func:`tsfuzzy.simulate`, segment by segment between the
  reference junctions, right-hand side as one function;
* ``baseline``: the vehicle (``auv_iosys``) and a static controller system
  joined with ``control.interconnect`` and simulated with
  ``control.input_output_response`` over the whole horizon.

It also times the whole pipeline (plan, reference, TS model, synthesis,
simulation, figures, summary) as ``python -m auv_example`` runs it.
Prints JSON with medians and ratios.

Usage: ``python benchmarks/mission.py [--repeat N]``
"""

import argparse
import json
import os
import statistics
import sys
import tempfile
import time

import control
import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))

import tsfuzzy  # noqa: E402
from auv_example.mission import closed_loop, load_config, run_mission, write_outputs  # noqa: E402
from auv_example.tracking import feedforward, tracking_error  # noqa: E402
from auv_example.vehicle import auv_iosys  # noqa: E402


def baseline_system(result, calls=None):
    """Vehicle and static controller joined by control.interconnect; `calls` counts."""
    ref, ctrl, params = result.reference, result.controller, result.params
    calls = [0] if calls is None else calls

    def out(t, x, u, p):
        calls[0] += 1
        rd = {k: float(v) for k, v in ref.at(min(t, ref.duration)).items()}
        e = tracking_error(u, rd)
        uc = ctrl.control(e, np.array([rd['u_d'], rd['v_d'], rd['r_d']]))
        return feedforward(e, rd, uc, params)

    vehicle = auv_iosys(params)
    controller = control.nlsys(None, out, inputs=['x', 'y', 'psi', 'u', 'v', 'r'],
                               outputs=['Fu', 'Fr'], name='pdc_feedforward')
    return control.interconnect([vehicle, controller], inplist=[], outlist=vehicle.output_labels,
                                name='auv_closed_loop')


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--repeat', type=int, default=3)
    args = parser.parse_args()
    cfg = load_config()
    sim = cfg['simulation']

    def pipeline():
        t0 = time.perf_counter()
        result = run_mission(cfg, log=lambda *a: None)
        with tempfile.TemporaryDirectory() as d:
            write_outputs(result, d, log=lambda *a: None)
        return time.perf_counter() - t0, result

    runs = [pipeline() for _ in range(args.repeat)]
    result = runs[0][1]
    x0 = result.states[:, 0]
    timepts = result.timepts
    Qm, Rm = np.diag(cfg['design']['Q']), np.diag(cfg['design']['R'])
    rhs = closed_loop(result.reference, result.controller, result.params, Qm, Rm)

    def ours():
        t0 = time.perf_counter()
        resp = tsfuzzy.simulate(rhs, timepts, np.concatenate([x0, [0.0]]),
                                breakpoints=result.reference.breakpoints[1:-1],
                                method=sim['method'], rtol=sim['rtol'], atol=sim['atol'])
        return time.perf_counter() - t0, resp

    calls = [0]
    clsys = baseline_system(result, calls)

    def theirs():
        t0 = time.perf_counter()
        resp = control.input_output_response(
            clsys, timepts, 0, x0, solve_ivp_method=sim['method'],
            solve_ivp_kwargs=dict(rtol=sim['rtol'], atol=sim['atol']))
        return time.perf_counter() - t0, resp

    a = [ours() for _ in range(args.repeat)]
    b = [theirs() for _ in range(args.repeat)]
    baseline_calls = calls[0] // args.repeat
    ta = statistics.median(t for t, _ in a)
    tb = statistics.median(t for t, _ in b)
    diff = np.max(np.abs(a[0][1].states[:6] - b[0][1].states), axis=1)
    report = {
        'pipeline_s': {'median': statistics.median(t for t, _ in runs),
                       'runs': [t for t, _ in runs], 'stages_first_run': result.timings},
        'simulation': {
            'tsfuzzy_s': ta, 'baseline_interconnect_s': tb, 'speedup': tb / ta,
            'tsfuzzy_nfev': a[0][1].nfev, 'baseline_controller_calls': baseline_calls,
            'method': sim['method'], 'rtol': sim['rtol'],
            'atol': sim['atol'], 'horizon_s': float(timepts[-1]), 'output_points': timepts.size,
            'max_state_difference': diff.tolist(), 'repeats': args.repeat},
    }
    print(json.dumps(report, indent=1, default=float))


if __name__ == '__main__':
    main()
