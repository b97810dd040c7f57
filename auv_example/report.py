# report.py - what a flown mission reports: summary.json and the figures
"""The report of a mission: the figures of merit of ``summary.json`` (every key documented
in :data:`SUMMARY_KEYS`) and the files written beside them."""

from __future__ import annotations

import json
import time
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np

import tsfuzzy

from .evaluation import in_box, mission_verdict, saturated_seconds
from .figures import mission_figures
from .guarantee import mission_guarantee
from .tracking import tracking_error

__all__ = ['summary', 'SUMMARY_KEYS', 'write_outputs']


def summary(result) -> dict:
    """The figures of merit written to ``summary.json``.

    Among them: ``verdict`` ('certified a priori': the design proves the
    whole mission from e0, junctions included, :func:`auv_example.guarantee.
    mission_guarantee`; 'certified a posteriori': the tracking error
    stayed in the validity box and no thruster saturated; 'guarantee lost'
    otherwise) and ``verdict_reason``; under ``actuators`` the applied peaks
    ``peak_Fu_N``, ``peak_Fr_Nm`` (after saturation), the commanded ones
    ``peak_commanded_Fu_N``, ``peak_commanded_Fr_Nm`` and the time spent
    saturated, ``saturated_Fu_s``, ``saturated_Fr_s``; under ``sizing`` the
    actuator headroom left by the feed-forward (``headroom_Fu_N``,
    ``headroom_Fr_Nm``), the input bound sized from it (``input_bound_mu``,
    m/s^2 and rad/s^2), the scale of the mission's error box that was
    certified (``box_scale``) and every scale tried (``attempts``).
    :data:`SUMMARY_KEYS` documents every key with its unit.
    """
    r = result
    ctrl = r.controller
    pos = np.hypot(r.errors[0], r.errors[1])
    box = r.error_box
    inside = in_box(r.errors, box)
    # Lyapunov jumps at the reference junctions (the state is continuous, the reference not)
    jumps = []
    for j, tb in enumerate(r.reference.breakpoints[1:-1], start=1):
        i = int(np.searchsorted(r.timepts, tb))
        before = tracking_error(r.states[:, i], r.reference.at(tb, segment=j - 1))
        jumps.append(float(ctrl.lyapunov(r.errors[:, i]) - ctrl.lyapunov(before)))
    first = r.reference.breakpoints[1]
    J_first = float(np.interp(first, r.timepts, r.cost))
    region = tsfuzzy.certified_region(ctrl)
    report = tsfuzzy.validity_report(ctrl, r.timepts, r.errors.T, r.ref_states[3:].T,
                                     breakpoints=r.reference.breakpoints[1:-1], region=region)
    saturated_s = saturated_seconds(r.commanded, r.params, r.timepts)
    proof = mission_guarantee(ctrl, r.reference, r.errors[:, 0], r.params, r.design.level,
                              r.sizing.mu)
    chain, scheduled = r.segments, r.segments_flown
    verdict, reason = mission_verdict(chain if scheduled else proof, bool(inside), saturated_s)
    if chain is not None and not scheduled:
        reason += (f"; nor by a design per reference segment: {chain.reason}" if not chain.holds
                   else "; the designs per segment, proven at constant speed, were not kept")
    return {
        'verdict': verdict, 'verdict_reason': reason,
        'lmi': {'status': ctrl.solver_stats['status'], 'certified': ctrl.certificate.passed,
                'relaxation': ctrl.relaxation, 'formulation': ctrl.solver_stats['formulation'],
                'alpha': ctrl.alpha, 'eta': ctrl.eta,
                'eta_without_input_bound': r.design.eta_unconstrained,
                'input_bound_level': r.design.level,
                'solve_time_s': ctrl.solver_stats['solve_time'],
                'synthesis_time_s': r.timings['synthesis'],
                'spectral_radius': ctrl.spectral_radius, 'n_rules': r.ts.nrules,
                'certificate_min_margin': ctrl.certificate.min_margin},
        'sizing': {'headroom_Fu_N': float(r.sizing.headroom[0]),
                   'headroom_Fr_Nm': float(r.sizing.headroom[1]),
                   'input_bound_mu': r.sizing.mu.tolist(),
                   'box_scale': r.sizing.attempts[-1][0],
                   'proof': r.sizing.proof,
                   'regrowth': r.regrowth or [],
                   'attempts': [{'scale': s, 'outcome': o} for s, o in r.sizing.attempts]},
        'tracking': {'rms_position_error_m': float(np.sqrt(np.mean(pos ** 2))),
                     'max_position_error_m': float(np.max(pos)),
                     'final_position_error_m': float(pos[-1]),
                     'final_heading_error_rad': float(r.errors[2, -1])},
        'validity': {'error_box_respected': bool(inside),
                     'max_premise_use': report.max_premise_use,
                     'certified_region_level': region.level,
                     'certified_region_binding': region.binding,
                     'initial_error_in_certified_region': bool(region.contains(r.errors[:, 0])),
                     'left_box_at_s': report.left_box_at,
                     'left_certified_region_at_s': report.left_region_at,
                     'decay_bound_respected_between_junctions': report.decay_respected,
                     'a_priori_holds': proof.holds, 'a_priori_reason': proof.reason,
                     'a_priori_level': proof.level,
                     'a_priori_segment_bounds': proof.segment_bounds.tolist(),
                     'a_priori_thrust_bound': proof.thrust_bound.tolist(),
                     'a_priori_final_position_bound_m': proof.final_position_bound,
                     'error_box': {k: list(v) for k, v in box.items()},
                     'envelope': r.reference.envelope()},
        'segments': _segments(r, chain, scheduled),
        'cost': {'J': float(r.cost[-1]), 'eta': ctrl.eta,
                 'J_until_first_junction': J_first,
                 'bound_with_junction_jumps': float(ctrl.lyapunov(r.errors[:, 0])
                                                    + sum(max(0.0, dv) for dv in jumps)),
                 'lyapunov_jumps': jumps},
        'mission': {'length_m': r.plan.length, 'duration_s': r.reference.duration,
                    'words': [leg.word for leg in r.plan.legs], 'v_ref': r.config['mission'][
                        'v_ref'], 'junction_speed': r.junction_speed,
                    'junction_attempts': [{'junction_speed': f, 'outcome': o}
                                          for f, o in r.junction_attempts or []]},
        'actuators': {'peak_Fu_N': float(np.max(np.abs(r.thrusts[0]))),
                      'peak_Fr_Nm': float(np.max(np.abs(r.thrusts[1]))),
                      'peak_commanded_Fu_N': float(np.max(np.abs(r.commanded[0]))),
                      'peak_commanded_Fr_Nm': float(np.max(np.abs(r.commanded[1]))),
                      'saturated_Fu_s': saturated_s[0], 'saturated_Fr_s': saturated_s[1],
                      'Fu_max_N': r.params.Fu_max, 'Fr_max_Nm': r.params.Fr_max},
        'timing_s': dict(r.timings),
        'simulation': {'nfev': r.nfev, 'method': r.config['simulation']['method']},
        'vehicle': r.params.as_dict(),
    }


def _segments(r, chain, scheduled: bool) -> dict:
    """``summary.json``'s ``segments``: the segment-scheduled proof, tried or not."""
    if chain is None:
        return {'tried': False, 'holds': False, 'flown': False,
                'reason': "not tried: the single design proves the mission a priori, the "
                          "design is robust, or design.segments is false",
                'decay_rates': [], 'levels': [], 'end_levels': [], 'thrust_bounds': [],
                'simulated_peak_levels': []}
    peaks = []
    if scheduled:
        k = chain.segment_of(r.timepts)
        peaks = [float(np.max(r.lyapunov[k == j])) if np.any(k == j) else 0.0
                 for j in range(len(chain.controllers))]
    return {'tried': True, 'holds': chain.holds, 'flown': scheduled, 'reason': chain.reason,
            'decay_rates': chain.rates.tolist(), 'levels': chain.levels.tolist(),
            'end_levels': chain.ends.tolist(), 'thrust_bounds': chain.thrust_bounds.tolist(),
            'simulated_peak_levels': peaks}


#: Every key of ``summary.json`` (nested keys joined by dots), with its meaning and unit.
SUMMARY_KEYS = {
    'verdict': "'certified a priori' (validity.a_priori_holds: proven for the whole "
               "mission, junctions included), 'certified a posteriori' (the error stayed in "
               "the validity box, no saturation) or 'guarantee lost'",
    'verdict_reason': "why, in words",
    'lmi.status': "solver status of the optimising solve",
    'lmi.certified': "every LMI re-checked with numpy at the returned P, F_k",
    'lmi.relaxation': "relaxation of the double sum (single, pairwise, tuan2001)",
    'lmi.formulation': "'eliminated' (common gain eliminated) or 'general'",
    'lmi.alpha': "certified decay rate [1/s]",
    'lmi.eta': "certified cost bound, J <= eta (null: a proof design the cost could not "
               "be added to, sizing.proof)",
    'lmi.eta_without_input_bound': "cost bound of the design without the input bound (a "
                                   "lower bound on eta)",
    'lmi.input_bound_level': "Lyapunov level on which the input bound is certified",
    'lmi.solve_time_s': "solver time of the final design [s]",
    'lmi.synthesis_time_s': "whole sizing and synthesis stage [s]",
    'lmi.spectral_radius': "largest |eigenvalue| of the vertex closed loops [1/s]",
    'lmi.n_rules': "rules of the TS model",
    'lmi.certificate_min_margin': "smallest relative margin of the re-checked LMIs "
                                  "(positive: satisfied)",
    'sizing.headroom_Fu_N': "Fu_max minus the reference's peak |Fu_d| [N]",
    'sizing.headroom_Fr_Nm': "Fr_max minus the reference's peak |Fr_d| [N m]",
    'sizing.input_bound_mu': "bounds of the virtual inputs [m/s^2, rad/s^2]",
    'sizing.box_scale': "scale of the mission's candidate error box that was certified",
    'sizing.regrowth': "every round of the box search of the flight kept: the box's "
                       "half-widths, its decay rate and whether the simulated error stayed "
                       "inside (the box grows to 1.2 times the peaks, at most mission.REGROW "
                       "times, each at the largest of mission.REGROW_DECAY_SHARES of the "
                       "decay rate that is certified there; last, if "
                       "the error left every box, round 'start contained': the design holding "
                       "e0 in its certified region on the first box, sizing.contain_start; "
                       "with design.robust, round 'robust': the robust design on the largest "
                       "box of the search where it exists, boxes_refused the larger ones "
                       "without one)",
    'sizing.proof': "how the design relates to the a-priori proof of the whole mission "
                    "(auv_example.sizing.prove_mission): proven as designed, proven at a "
                    "lower decay rate, or why not",
    'sizing.attempts': "every box scale tried, with its outcome",
    'tracking.rms_position_error_m': "rms of the position error [m]",
    'tracking.max_position_error_m': "largest position error [m]",
    'tracking.final_position_error_m': "position error at the end [m]",
    'tracking.final_heading_error_rad': "heading error at the end [rad]",
    'validity.error_box_respected': "the tracking error stayed in the validity box",
    'validity.max_premise_use': "largest |z - centre| / half-width of the premises over "
                                "the run (<= 1: the TS model was exact all along)",
    'validity.certified_region_level': "level c of the certified region x'Px <= c",
    'validity.certified_region_binding': "the bound that limits that level",
    'validity.initial_error_in_certified_region': "e0 lies in the certified region",
    'validity.left_box_at_s': "first time a premise left its bounds [s] (null: never)",
    'validity.left_certified_region_at_s': "first time V exceeded the level [s] (null: never)",
    'validity.decay_bound_respected_between_junctions': "V(t) <= V(t_j) exp(-2 alpha "
                                                        "(t - t_j)) on every segment",
    'validity.a_priori_holds': "the design proves the whole mission before simulation: the "
                               "bound on V at every segment start (junction jumps "
                               "included) stays within the certified level and the thrust "
                               "bound within the limits (auv_example.guarantee)",
    'validity.a_priori_reason': "why it holds or not, in words",
    'validity.a_priori_level': "level c both the box and the input bound cover",
    'validity.a_priori_segment_bounds': "bound on V over every segment (after its "
                                        "junction's jump, with the reference's residual)",
    'validity.a_priori_thrust_bound': "bound on the commanded |Fu| [N], |Fr| [N m] while "
                                      "V <= c",
    'validity.a_priori_final_position_bound_m': "bound on the position error at the end of "
                                                "the mission [m] from the certified decay "
                                                "(a bound only where a_priori_holds)",
    'validity.error_box.re': "yaw-rate error bounds of the box [rad/s]",
    'validity.error_box.ue': "surge error bounds of the box [m/s]",
    'validity.error_box.psie': "heading error bounds of the box [rad] (the mission file "
                               "gives degrees)",
    'validity.envelope.u_d': "range of the reference surge velocity [m/s]",
    'validity.envelope.v_d': "range of the reference sway velocity [m/s]",
    'validity.envelope.r_d': "range of the reference yaw rate [rad/s]",
    'segments.tried': "whether the segment-scheduled proof was tried (on the constant-speed "
                      "flight, when its single design proves nothing a priori, for a nominal "
                      "design: auv_example.segments)",
    'segments.holds': "one design per reference segment proves the whole mission: the "
                      "error stays in the validity box, the thrust within the limits",
    'segments.flown': "the segment-scheduled gains were flown (then the verdict rests on "
                      "them; lmi.*, validity.* but error_box_respected, and cost.* describe "
                      "the single design of the search)",
    'segments.reason': "why the chain holds, or the segment where it stops, in words",
    'segments.decay_rates': "decay rate of every segment proven [1/s]",
    'segments.levels': "bound on V_k = e'P_k e over every segment proven (<= 1: in the box)",
    'segments.end_levels': "bound on V_k at the end of every segment proven",
    'segments.thrust_bounds': "bound on the commanded |Fu| [N], |Fr| [N m] over every "
                              "segment proven",
    'segments.simulated_peak_levels': "largest V_k of the simulated error on every segment "
                                      "(flown: at most segments.levels; empty otherwise)",
    'cost.J': "simulated cost int(e'Qe + u'Ru) dt",
    'cost.eta': "certified bound (= lmi.eta)",
    'cost.J_until_first_junction': "cost up to the first reference junction (the bound "
                                   "holds there without jumps)",
    'cost.bound_with_junction_jumps': "V(e0) plus the positive jumps of V at the junctions: "
                                      "the bound that covers the whole mission",
    'cost.lyapunov_jumps': "jump of V at every junction (the reference is discontinuous)",
    'mission.length_m': "length of the planned path [m]",
    'mission.duration_s': "duration of the reference [s]",
    'mission.words': "Dubins word of every leg",
    'mission.v_ref': "path speed [m/s]",
    'mission.junction_speed': "speed at the junctions flown, as a share of v_ref (1: constant "
                              "speed, the paper's reference)",
    'mission.junction_attempts': "every junction speed tried, with its outcome ('held': in "
                                 "the box without saturation; 'converged, unsaturated'; "
                                 "'guarantee lost'; 'no design')",
    'actuators.peak_Fu_N': "largest applied |Fu| (after saturation) [N]",
    'actuators.peak_Fr_Nm': "largest applied |Fr| [N m]",
    'actuators.peak_commanded_Fu_N': "largest commanded |Fu| (before saturation) [N]",
    'actuators.peak_commanded_Fr_Nm': "largest commanded |Fr| [N m]",
    'actuators.saturated_Fu_s': "time Fu spent saturated [s]",
    'actuators.saturated_Fr_s': "time Fr spent saturated [s]",
    'actuators.Fu_max_N': "surge thrust limit [N]",
    'actuators.Fr_max_Nm': "yaw moment limit [N m]",
    'timing_s.plan': "Dubins planning [s]",
    'timing_s.reference': "reference generation and pre-check [s]",
    'timing_s.synthesis': "sizing and synthesis, all rounds [s]",
    'timing_s.simulation': "closed-loop simulations, all rounds [s]",
    'timing_s.retries': "slower junction-speed flights refused or without a design, and the "
                        "model's exactness check [s]",
    'timing_s.evaluation': "evaluation of the errors and thrusts [s]",
    'timing_s.figures': "the ten figures [s]",
    'simulation.nfev': "right-hand-side evaluations of the final simulation",
    'simulation.method': "integration method",
    **{f'vehicle.{k}': f"vehicle parameter {k} ({u})" for k, u in
       (('m11', 'kg'), ('m22', 'kg'), ('m33', 'kg m^2'), ('d11', 'kg/s'), ('d22', 'kg/s'),
        ('d33', 'kg m^2/s'), ('Fu_max', 'N'), ('Fr_max', 'N m'))},
}

def write_outputs(result, out: str | Path, log=print) -> dict:
    """Write the ten figures and ``summary.json`` into `out`; return the summary."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    t0 = time.perf_counter()
    for name, fig in mission_figures(result).items():
        fig.savefig(out / f"{name}.png", dpi=110)
        plt.close(fig)
    result.timings['figures'] = time.perf_counter() - t0
    summ = summary(result)
    (out / 'summary.json').write_text(json.dumps(summ, indent=2))
    return summ
