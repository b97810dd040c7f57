# mission.py - the AUV Dubins mission end to end, and its command line
"""The whole pipeline of Kladis et al. (2025) on one mission.

Stages: plan the Dubins legs; generate the reference (Eqs. 3-6); build the
TS model of the error dynamics over the error box and the mission's own
reference envelope; synthesise the certified PDC controller (decay rate,
guaranteed cost, input bound); simulate the *nonlinear* vehicle under
feed-forward plus PDC feedback, segment by segment; evaluate and plot.
If a thruster saturates at the paper's constant speed, or the simulated error
leaves the validity box (even if it converges), the mission is flown again with
a reference that slows down at the junctions (``mission.junction_speed``, :data:`JUNCTION_SPEEDS`,
:func:`auv_example.reference.junction_slowdown`): the reference's jumps there
grow with the speed, and slowing down shrinks them without changing the path.
The first slower flight that holds (in the box, unsaturated) is kept, else the
best of all (in the box, least saturated, closest at the end): a flight that
converged but left the box has no guarantee, and a slower one may keep it
(measured: CyberShip II at 0.5 m/s on 30 m radii, certified a posteriori at 0.7
v_ref where the constant speed converged outside the box).

Run it with ``python -m auv_example [--config FILE] [--out DIR]``.

Defaults (embedded, see :data:`DEFAULT_CONFIG`): they are this project's
choices, not the paper's (the paper publishes neither its waypoints nor its
vehicle parameters).  The error box differs from the paper's: with the
default vehicle the paper's box (re in [-1.5, 1.5], ue in [-10, 10]) makes the
LMIs infeasible; see README.md for the feasible boxes.

"""

from __future__ import annotations

import argparse
import contextlib
import dataclasses
import itertools
import time
import warnings
from dataclasses import dataclass

import numpy as np

import tsfuzzy

from .actuators import flyable, input_bound
from .cli import EXIT_CODES, fail, output_dir
from .closed_loop import closed_loop, initial_state, saturate  # noqa: F401  (old path)
from .config import (
    DEFAULT_CONFIG,
    MAX_SAMPLES,
    campaign_corners,
    load_config,
    vehicle_parameters,
)
from .dubins import cc_plan, plan
from .evaluation import (
    commanded_thrust,
    converged,
    first_saturation,
    in_box,
    outside_box,
    saturated_seconds,
    weight_matrix,
)
from .guarantee import mission_guarantee
from .reference import Reference, junction_slowdown, reference, segment_index
from .report import SUMMARY_KEYS, summary, write_outputs  # noqa: F401  (the old import path)
from .segments import SegmentProof, prove_segments
from .sizing import (
    ROBUST_ALPHA_SHARES,
    SHRINK,
    MissionDesign,
    box_text,
    contain_start,
    decay_rate,
    design_refusal,
    feedforward_peaks,
    mission_box,
    prove_mission,
    robust_design,
    size_design,
)
from .tracking import tracking_error
from .vehicle import AUVParameters

__all__ = ['DEFAULT_CONFIG', 'load_config', 'MissionResult', 'MissionRefused', 'run_mission',
           'planner',
           'DesignSettings', 'Flight', 'StageTimes', 'fly', 'REGROW_DECAY_SHARES',
           'closed_loop', 'saturate', 'feedforward_peaks', 'precheck', 'robust_precheck',
           'summary', 'write_outputs',
           'EXIT_CODES', 'SUMMARY_KEYS', 'main']

@dataclass
class MissionResult:
    """Everything the mission computed (arrays are (signals, time))."""

    config: dict
    params: AUVParameters
    waypoints: np.ndarray
    plan: object
    reference: Reference
    path_samples: np.ndarray
    ts: tsfuzzy.TSSystem
    design: object
    sizing: object                 # the MissionDesign: headroom, input bound, box search
    controller: tsfuzzy.PDCController
    error_box: dict
    timepts: np.ndarray
    states: np.ndarray
    ref_states: np.ndarray
    ref_thrusts: np.ndarray
    errors: np.ndarray
    thrusts: np.ndarray            # applied (saturated) thrusts
    commanded: np.ndarray          # commanded thrusts, before saturation
    premises: np.ndarray
    weights: np.ndarray
    lyapunov: np.ndarray
    cost: np.ndarray
    timings: dict
    nfev: int
    junction_speed: float = 1.0    # speed at the junctions as a share of v_ref
    junction_attempts: list | None = None   # (factor, outcome) of every speed tried
    regrowth: list | None = None   # the box search of the kept flight, round by round
    # the segment-scheduled proof tried (on the constant-speed flight) when the single design
    # proves nothing a priori; where it holds, its controllers are flown (segments_flown;
    # controller and design stay the search's)
    segments: SegmentProof | None = None
    segments_flown: bool = False


class MissionRefused(ValueError):
    """The mission is refused before any synthesis: the feed-forward alone exceeds an
    actuator limit (the message names the leg and what would fit), a robust design's
    ranges hold a vehicle that cannot fly it (:func:`robust_precheck`), or no TS design can
    exist for it (:func:`auv_example.sizing.design_refusal`)."""


def planner(cfg: dict):
    """The path planner and the reference's sway of a configuration's ``mission.path``:
    ``(plan(waypoints, radii), sway)``.

    Examples
    --------
    >>> from auv_example.config import load_config
    >>> planner(load_config())[1]
    'steady'
    """
    m = cfg['mission']
    if m['path'] == 'continuous_curvature':
        share = float(m['clothoid'])
        return (lambda wp, radii: cc_plan(wp, radii, share)), 'dynamic'
    return plan, 'steady'


def precheck(mission, waypoints, radii, v_ref: float, params: AUVParameters,
             plan=plan, sway: str = 'steady') -> None:
    """Refuse, before any synthesis, a mission whose feed-forward exceeds the actuators.

    Raises
    ------
    MissionRefused
        Naming the leg, the thrust it needs and the limit, and what would
        fit: the largest v_ref for these radii and the radius scaling needed
        at this v_ref (bisection on the reference, Eqs. 3-7).
    """
    limits = np.array([params.Fu_max, params.Fr_max])

    def fits(path, v) -> bool:
        return bool(np.all(feedforward_peaks(reference(path, v, params, sway=sway)) <= limits))

    peaks = feedforward_peaks(reference(mission, v_ref, params, sway=sway))
    bad = np.argwhere(peaks > limits)
    if bad.size == 0:
        return
    legs = np.concatenate([[i] * len(leg.segments) for i, leg in enumerate(mission.legs)])
    seg, ch = bad[np.argmax(peaks[bad[:, 0], bad[:, 1]] / limits[bad[:, 1]])]
    name = ('Fu', 'N', 'Fu_max') if ch == 0 else ('Fr', 'N m', 'Fr_max')
    lo = tsfuzzy.bisect(lambda v: fits(mission, v), 0.0, v_ref, v_ref * 1e-3) or 0.0
    scale = _radius_scale(waypoints, radii, v_ref, fits, plan)
    fit_r = "no radius scaling up to 64x fits" if scale is None else \
        f"radii x {scale:.3g} (smallest {scale * min(radii):.3g} m) at {v_ref:g} m/s"
    raise MissionRefused(
        f"the reference alone needs |{name[0]}_d| = {peaks[seg, ch]:.4g} {name[1]} on leg "
        f"{legs[seg] + 1} ({mission.legs[legs[seg]].word}), above {name[2]} = "
        f"{limits[ch]:.4g} {name[1]}: what fits is v_ref <= {lo:.3g} m/s with these radii, "
        f"or {fit_r}")


def robust_precheck(ref: Reference, params: AUVParameters, scales: tuple) -> None:
    """Refuse a robust design whose ranges hold a vehicle that cannot fly the mission.

    Each of the 64 corner vehicles of the ``(mass_scale, damping_scale)`` ranges is checked
    with :func:`~auv_example.actuators.flyable` (its own feed-forward along the mission's
    path and speed against its thrust limits).  A vehicle that fails needs more thrust than
    it has with zero tracking error, so no controller keeps it unsaturated, and a design
    for every vehicle of the ranges cannot hold.

    Raises
    ------
    MissionRefused
        Naming the corner vehicle that needs most over its limits, the thrust it needs and
        the limit, and how many corners fail.

    Examples
    --------
    >>> from auv_example.dubins import plan
    >>> ref = reference(plan(np.array([[0.0, 0, 0], [200.0, 100, 0]]), [50.0]), 5.0)
    >>> robust_precheck(ref, AUVParameters(), ((0.95, 1.05), (0.95, 1.05)))
    >>> robust_precheck(ref, AUVParameters(), ((0.8, 1.2), (0.8, 1.2)))  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    auv_example.mission.MissionRefused: the [campaign] ranges hold vehicles that cannot fly ...
    """
    (mlo, mhi), (dlo, dhi) = scales
    limits = np.array([params.Fu_max, params.Fr_max])
    worst, failing = None, 0
    for corner in itertools.product((mlo, mhi), (mlo, mhi), (mlo, mhi), (dlo, dhi), (dlo, dhi),
                                    (dlo, dhi)):
        ok, peaks = flyable(ref, params.scaled(corner[:3], corner[3:]))
        if ok:
            continue
        failing += 1
        over = peaks / limits
        if worst is None or over.max() > worst[2].max():
            worst = (corner, peaks, over)
    if worst is None:
        return
    corner, peaks, over = worst
    ch = int(np.argmax(over))
    name, unit = ('Fu', 'N') if ch == 0 else ('Fr', 'N m')
    raise MissionRefused(
        f"the [campaign] ranges hold vehicles that cannot fly this mission within their thrust "
        f"limits ({failing} of the 64 corners of masses x [{mlo:g}, {mhi:g}], damping x "
        f"[{dlo:g}, {dhi:g}]): masses x {list(corner[:3])}, damping x {list(corner[3:])} need "
        f"|{name}| = {peaks[ch]:.4g} {unit} with zero tracking error, above {name}_max = "
        f"{limits[ch]:.4g} {unit}, so no controller keeps them unsaturated; narrow the ranges, "
        f"lower v_ref or widen the radii")


def _radius_scale(waypoints, radii, v_ref, fits, plan=plan) -> float | None:
    """Smallest factor on all radii whose plan fits at v_ref (None if none up to 64): the
    bracket found by doubling from 1, then bisected in log to 1 % (the plans of large
    factors are long, and their references slow to build on a continuous-curvature path:
    3.5 s at 64 times the radii of the grid's 8 m/s, 50 m mission against 0.15 s at 2)."""
    def ok(k):
        try:
            return fits(plan(waypoints, [k * r for r in radii]), v_ref)
        except ValueError:
            return False
    lo = 1.0
    for k in 2.0 ** np.arange(1, 7):
        if ok(k):
            return float(np.exp(tsfuzzy.bisect(lambda t: ok(np.exp(t)), np.log(lo), np.log(k),
                                               np.log(1.01), largest=False)))
        lo = k
    return None


@dataclass
class DesignSettings:
    """What every flight of a mission designs and simulates with (from the mission file)."""

    params: AUVParameters
    e0: np.ndarray
    fixed: dict
    alpha: float
    Q: np.ndarray
    R: np.ndarray
    input_fraction: float
    relaxation: str
    contain_e0: bool
    pole_radius: float | None
    simulation: dict
    dt: float
    robust: tuple | None = None     # (mass_scale, damping_scale) of a robust design
    starts: np.ndarray | None = None    # initial errors the robust design's input bound covers
    current: float = 0.0            # the largest current the robust design covers [m/s]
    segments: bool = True           # try a design per segment when one proves nothing


@dataclass
class Flight:
    """One flight of the mission: the sized design on a reference and its simulation."""

    ref: Reference
    sized: object                  # the MissionDesign
    resp: object
    timepts: np.ndarray
    refd: dict
    errors: np.ndarray
    commanded: np.ndarray
    inside: bool
    saturated_s: float
    converged: bool
    regrowth: list | None = None   # every round of the box search: box and outcome
    segments: SegmentProof | None = None   # the segment-scheduled proof (flown if it holds)

    @property
    def held(self) -> bool:
        """The error stayed in the box and no thruster saturated."""
        return self.inside and self.saturated_s == 0

    @property
    def enough(self) -> bool:
        """Unsaturated, and in the box or converged (the outcome 'converged, unsaturated')."""
        return self.saturated_s == 0 and (self.inside or self.converged)

    @property
    def rank(self) -> tuple:
        """The best flight has the smallest rank: in the box, least saturated, closest."""
        return (not self.inside, self.saturated_s, float(np.hypot(*self.errors[:2, -1])))

    @property
    def outcome(self) -> str:
        return 'held' if self.held else 'converged, unsaturated' if self.enough else \
            'guarantee lost'


class StageTimes:
    """Wall time of every stage of the mission [s] (``done(name)`` closes a stage)."""

    def __init__(self) -> None:
        self.timings: dict[str, float] = {}
        self.clock = time.perf_counter()

    def done(self, name: str) -> None:
        now = time.perf_counter()
        self.timings[name] = self.timings.get(name, 0.0) + now - self.clock
        self.clock = now


@contextlib.contextmanager
def _region_reported():
    """Silence the warning that e0 lies outside the certified region: a mission reports it
    in summary.json (``validity.a_priori_holds``) instead."""
    with warnings.catch_warnings():
        warnings.filterwarnings('ignore', message='.*outside the certified region')
        yield


def _size(ref: Reference, ds: DesignSettings, observed: dict, shrink,
          alpha: float | None = None) -> object:
    """The mission-sized design on `ref` (the box floored at the `observed` errors; a
    regrown box, refused, searches no hints: the previous design is kept), at the decay
    rate `alpha` (default ``ds.alpha``).  Each box costs one or two solves
    (:func:`~auv_example.tracking.design_controller`), a refused one included."""
    with _region_reported():
        return size_design(ref, ds.params, ds.e0, ds.fixed, floor=observed, shrink=shrink,
                           input_fraction=ds.input_fraction,
                           alpha=ds.alpha if alpha is None else alpha, Q=ds.Q, R=ds.R,
                           relaxation=ds.relaxation, contain_e0=ds.contain_e0,
                           pole_radius=ds.pole_radius, hints=not observed)


#: Shares of the design's decay rate a grown box is tried at, in turn: a larger box
#: admits a smaller decay rate only (the feasibility envelope shrinks as alpha grows;
#: measured: CyberShip II at 0.2 m/s on 15 m radii, re grown to +-0.14 rad/s, is
#: infeasible at 0.0132 and certified at a quarter of it).
REGROW_DECAY_SHARES = (1.0, 0.5, 0.25)


def _regrow_rates(alpha: float, below: float) -> list:
    """The decay rates a grown box is tried at: :data:`REGROW_DECAY_SHARES` times the
    design's `alpha`, none above `below` (the previous box's rate: the LMIs of a larger
    box are harder, so it never admits a faster decay)."""
    return [share * alpha for share in REGROW_DECAY_SHARES
            if share * alpha <= below * (1.0 + 1e-12)]


def _regrown(ref: Reference, ds: DesignSettings, observed: dict, scale: float,
             rates: list) -> tuple:
    """The design on the box grown to the `observed` errors at the first of the decay
    `rates` that is certified: ``(design, alpha, refusals)``, the refusals of the faster
    rates as ``(alpha, error name)``; raises the slowest rate's error if none is.

    After the fastest rate, the slowest is tried: a design feasible at a decay rate is
    feasible at every slower one, so a refusal there (one phase-I solve, proven) refuses
    the rates between without trying them."""
    refusals = []
    try:
        return _size(ref, ds, observed, (scale,), rates[0]), rates[0], refusals
    except (tsfuzzy.InfeasibleError, tsfuzzy.CertificateError) as err:
        if len(rates) == 1:
            raise
        refusals.append((rates[0], type(err).__name__))
    slowest = _size(ref, ds, observed, (scale,), rates[-1])
    for alpha in rates[1:-1]:
        try:
            return _size(ref, ds, observed, (scale,), alpha), alpha, refusals
        except (tsfuzzy.InfeasibleError, tsfuzzy.CertificateError) as err:
            refusals.append((alpha, type(err).__name__))
    return slowest, rates[-1], refusals


def fly(ref: Reference, ds: DesignSettings, stages: StageTimes, log=print) -> Flight:
    """Size, certify and simulate on `ref`; the box grown while the error leaves it.

    The box grows to 1.2 times the peaks seen, at most :data:`REGROW` times,
    until the simulated error stays inside or no design exists on the grown box
    (tried at the decay rates of :data:`REGROW_DECAY_SHARES`, the largest certified kept).
    If the error left every box flown, the design on the first box whose certified
    region holds ``e0`` (:func:`~auv_example.sizing.contain_start`: the transient
    from ``e0`` kept inside by construction) is flown last, and kept if its error
    stays inside (otherwise the last design is kept); every round is recorded.
    With ``[design] robust = true`` that last round is the robust design instead, on the
    largest box of the search where it exists (:func:`_robust_round`), flown on the
    nominal vehicle.

    With ``ds.segments`` set (nominal designs only), a design that proves nothing a priori
    (:func:`~auv_example.guarantee.mission_guarantee`) is followed by one design per
    reference segment on its box (:func:`~auv_example.segments.prove_segments`).  This is
    tried on the first box before any flight: where that chain proves the mission, its gains
    are flown (``Flight.segments``) and the search ends there.  Otherwise it is tried again
    at the end if the search kept another box and its design proves nothing a priori.

    Raises
    ------
    tsfuzzy.InfeasibleError, tsfuzzy.CertificateError
        If no design is certified on the first box search.
    """
    grid = np.arange(0.0, ref.duration, ds.dt)
    timepts = np.unique(np.concatenate([grid, ref.breakpoints]))
    x0 = np.concatenate([initial_state(ds.e0, ref.at(0.0)), [0.0]])
    refd = ref.at(timepts)
    sim = ds.simulation
    observed, sized, regrowth, flown = {}, None, [], ds.alpha
    certified = []                 # the design of every round flown

    def simulate(ctrl, box):
        resp = tsfuzzy.simulate(
            closed_loop(ref, ctrl, ds.params, ds.Q, ds.R), timepts, x0,
            breakpoints=ref.breakpoints[1:-1], method=sim['method'], rtol=sim['rtol'],
            atol=sim['atol'], states=['x', 'y', 'psi', 'u', 'v', 'r', 'J'])
        stages.done('simulation')
        errors = tracking_error(resp.states[:6], refd)
        return resp, errors, outside_box(errors, box, ds.fixed)

    def unproven(design) -> bool:
        """The chain is wanted: one nominal design that proves nothing a priori."""
        return ds.segments and ds.robust is None and not mission_guarantee(
            design.design.controller, ref, ds.e0, ds.params, design.design.level,
            design.mu).holds

    def simulate_chain(chain, box):
        log("[5/6] simulating the nonlinear vehicle with the segment-scheduled gains ...")
        return simulate(chain.controllers, box)

    def flight(sized, resp, errors, chain) -> Flight:
        law = chain.controllers if chain is not None and chain.holds else \
            sized.design.controller
        commanded = commanded_thrust(law, refd, errors, ds.params,
                                     segment_index(ref.breakpoints, timepts))
        return Flight(ref, sized, resp, timepts, refd, errors, commanded,
                      inside=in_box(errors, sized.error_box),
                      saturated_s=sum(saturated_seconds(commanded, ds.params, timepts)),
                      converged=converged(errors, ds.e0), regrowth=regrowth, segments=chain)

    chain = None
    for rounds in range(1 + REGROW):
        alpha, refusals = ds.alpha, []
        try:
            if sized is None:
                candidate = _size(ref, ds, observed, SHRINK)
            else:
                rates = _regrow_rates(ds.alpha, flown)
                candidate, alpha, refusals = _regrown(ref, ds, observed, sized.attempts[-1][0],
                                                      rates)
        except (tsfuzzy.InfeasibleError, tsfuzzy.CertificateError) as err:
            if sized is None:
                raise
            tried = [float(f"{a:.3g}") for a in rates]
            log(f"      no certified design on the grown box at decay rates {tried} "
                f"({type(err).__name__}); the previous design is kept")
            regrowth.append({'round': rounds,
                             'grown_to': {k: 1.2 * v for k, v in observed.items()},
                             'outcome': f"no certified design at decay rates {tried} "
                                        f"({type(err).__name__})"})
            break
        if refusals:
            log("      grown box refused at decay rate " + ", ".join(
                f"{a:.3g} ({name})" for a, name in refusals) + f"; certified at {alpha:.3g}")
        sized = prove_mission(candidate, ref, ds.params, ds.e0, alpha, Q=ds.Q, R=ds.R,
                              relaxation=ds.relaxation, pole_radius=ds.pole_radius)
        certified.append(sized)
        _log_design(sized, log)
        stages.done('synthesis')
        if rounds == 0 and unproven(sized):       # a proof first: no flight to search
            chain = _segment_proof(sized, ref, ds, log)
            stages.done('synthesis')
            if chain.holds:
                resp, errors, grown = simulate_chain(chain, sized.error_box)
                regrowth.append({'round': rounds, 'box': _half_widths(sized.error_box),
                                 'decay_rate': alpha, 'outcome': 'proven a priori by a '
                                 'design per segment, ' + _box_outcome(grown)})
                return flight(sized, resp, errors, chain)
        log("[5/6] simulating the nonlinear vehicle, segment by segment ...")
        resp, errors, grown = simulate(sized.design.controller, sized.error_box)
        regrowth.append({'round': rounds, 'box': _half_widths(sized.error_box),
                         'decay_rate': alpha, 'outcome': _box_outcome(grown)})
        flown = alpha
        if not grown or rounds == REGROW:
            break
        observed = {**observed, **{k: max(observed.get(k, 0.0), v)
                                   for k, v in grown.items()}}
        log("      the tracking error left the box (" + ", ".join(
            f"|{k}| up to {v:.3g}" for k, v in grown.items()) + "): the box is grown to "
            "cover it and the design made again")
    if ds.robust is not None:
        sized, record = _robust_round(certified, ref, ds, log)
        _log_design(sized, log)
        stages.done('synthesis')
        log("[5/6] simulating the nonlinear vehicle with the robust design ...")
        resp, errors, grown = simulate(sized.design.controller, sized.error_box)
        regrowth.append({**record, 'outcome': _box_outcome(grown)})
    elif grown:
        record, contained = _contain_start(certified[0], ref, ds, simulate, log)
        regrowth.append(record)
        if contained is not None:
            sized, (resp, errors, grown) = contained
    if unproven(sized) and (chain is None or sized.error_box != certified[0].error_box):
        chain = _segment_proof(sized, ref, ds, log)    # on the box the search ended with
        stages.done('synthesis')
        if chain.holds:
            resp, errors, grown = simulate_chain(chain, sized.error_box)
    return flight(sized, resp, errors, chain)


def _segment_proof(sized, ref: Reference, ds: DesignSettings, log) -> SegmentProof:
    """The proof :func:`fly` tries when its design proves nothing a priori: one design per
    reference segment on the same box (:func:`~auv_example.segments.prove_segments`)."""
    log("      not proven a priori by one design: a design per reference segment, the "
        "mission proven in a chain (auv_example.segments) ...")
    chain = prove_segments(ref, ds.params, ds.e0, sized.error_box, relaxation=ds.relaxation,
                           log=log)
    log(f"      {'proven a priori' if chain.holds else 'no segment-scheduled proof'}: "
        f"{chain.reason}")
    return chain


def _log_design(sized, log) -> None:
    """The lines of :func:`fly`'s log on one design: input bound, box, certificate, proof."""
    box, ctrl = sized.error_box, sized.design.controller
    # mu: the input bound the headroom gives, or a proof design's peak feedback on its set
    log(f"      headroom {sized.headroom[0]:.4g} N, {sized.headroom[1]:.4g} N m; feedback "
        f"within mu = ({sized.mu[0]:.4g}, {sized.mu[1]:.4g}) on the certified level set; "
        f"box re +-{box['re'][1]:.4g} "
        f"rad/s, ue +-{box['ue'][1]:.4g} m/s, psie +-{np.rad2deg(box['psie'][1]):.3g} "
        f"deg (scales tried: {[a for a, _ in sized.attempts]})")
    log(f"      {ctrl.certificate}; eta = {_bound(ctrl.eta)} (without input bound "
        f"{_bound(sized.design.eta_unconstrained)}); spectral radius "
        f"{ctrl.spectral_radius:.3g}")
    log(f"      whole mission: {sized.proof}")


def _robust_round(certified: list, ref: Reference, ds: DesignSettings, log) -> tuple:
    """The last round of :func:`fly` with ``[design] robust = true``: the robust design
    (:func:`~auv_example.sizing.robust_design`) on the largest box where it exists:
    ``(design, record)``.

    The boxes of the nominal search are tried from the last round's back to the first, then
    the first box shrunk by the :data:`~auv_example.sizing.SHRINK` scales below its own,
    each at the shares :data:`~auv_example.sizing.ROBUST_ALPHA_SHARES` of the mission's
    decay rate (not of the round's: the robust design has no cost, and a grown box that
    needed a slower nominal decay may still admit a faster robust one).  The largest box
    first: a perturbed vehicle tracks worse than the nominal one, and a campaign run is
    certified only while its error stays in the box (measured on ``robust_dubins.toml``, 100
    runs: the robust design on the first box, ue +-0.75 m/s, 57 % certified; on the box the
    nominal flight grew to, ue +-1.8 m/s, 96 %).  Each box is first tried at the slowest
    share (one solve: a refusal there refuses the faster ones), the faster shares only on
    the box that passes.

    The input bound is the mission's (:func:`~auv_example.actuators.input_bound`), not a
    proof design's: :func:`~auv_example.sizing.prove_mission` gives part of the headroom to
    the products of errors, which the robust design does not budget (its verdicts rest on
    the simulation), and on that smaller ``mu`` the continuous-curvature mission
    (``robust.toml``) has no robust design on its first box.

    Raises
    ------
    tsfuzzy.InfeasibleError, tsfuzzy.CertificateError
        The error on the smallest box, if no box admits a robust design.
    """
    log("      robust design for every mass and damping of the [campaign] ranges"
        + (f" and every current up to {ds.current:g} m/s" if ds.current else "")
        + ", on the largest box where it exists ...")
    first = certified[0]
    scale = first.attempts[-1][0]
    _, mu = input_bound(ref, ds.params, ds.input_fraction)
    boxes = [dataclasses.replace(nominal, mu=mu) for nominal in reversed(certified)] + [
        dataclasses.replace(first, error_box=mission_box(ref, ds.e0, ds.fixed, s), mu=mu,
                            attempts=[*first.attempts, (s, 'robust design only')],
                            proof="none made on this box (the first box shrunk)")
        for s in SHRINK if s < scale]
    *faster, slowest = ROBUST_ALPHA_SHARES
    refused = []

    def robust_on(nominal, shares) -> MissionDesign:
        with _region_reported():
            return robust_design(nominal, ds.params, ds.e0, ds.alpha, ds.robust, ds.starts,
                                 relaxation=ds.relaxation, current=ds.current, shares=shares)
    for i, nominal in enumerate(boxes):
        try:
            robust = robust_on(nominal, (slowest,))
        except (tsfuzzy.InfeasibleError, tsfuzzy.CertificateError) as err:
            refused.append(f"{box_text(nominal.error_box)} ({type(err).__name__})")
            log(f"      no robust design on the box {refused[-1]}")
            if i == len(boxes) - 1:
                raise
            continue
        try:
            robust = robust_on(nominal, faster)
        except (tsfuzzy.InfeasibleError, tsfuzzy.CertificateError):
            pass                       # the slowest share's design stands
        return robust, {'round': 'robust', 'box': _half_widths(robust.error_box),
                        'boxes_refused': refused}


def _contain_start(sized, ref: Reference, ds: DesignSettings, simulate, log) -> tuple:
    """The last round of :func:`fly`: :func:`~auv_example.sizing.contain_start` on the first
    box, flown: ``(record, (design, flight) or None)``, the flight kept only if its error
    stayed inside."""
    start = contain_start(sized, ref, ds.params, ds.e0, ds.alpha, Q=ds.Q, R=ds.R,
                          relaxation=ds.relaxation, pole_radius=ds.pole_radius)
    record = {'round': 'start contained', 'box': _half_widths(sized.error_box),
              'outcome': "no design holds e0 in its certified region on this box"}
    if start is None:
        return record, None
    log(f"      the error left every box: the design whose certified region holds e0 on the "
        f"first box is flown ({start.proof})")
    flight = simulate(start.design.controller, start.error_box)
    record['outcome'] = _box_outcome(flight[2])
    return record, None if flight[2] else (start, flight)


def _half_widths(box: dict) -> dict:
    """The upper bounds of an error box (its half-widths), as ``sizing.regrowth`` records."""
    return {k: v[1] for k, v in box.items()}


def _box_outcome(grown: dict) -> str:
    """A flight's round in ``sizing.regrowth``: where its error left the box, or not."""
    return ('left the box: ' + ", ".join(f"|{k}| up to {v:.3g}" for k, v in grown.items())
            if grown else 'stayed inside')


def _design_settings(cfg: dict, params: AUVParameters) -> DesignSettings:
    d = cfg['design']
    e0 = np.asarray(cfg['initial']['error'], dtype=float)
    e0[2] = np.deg2rad(e0[2])
    box_cfg = cfg['error_box']
    fixed = {key: tuple(np.deg2rad(box_cfg[cfg_key]) if key == 'psie' else box_cfg[cfg_key])
             for key, cfg_key in (('re', 're'), ('ue', 'ue'), ('psie', 'psie_deg'))
             if cfg_key in box_cfg}
    alpha = decay_rate(params) if d['alpha'] == 'auto' else float(d['alpha'])
    return DesignSettings(
        params, e0, fixed, alpha, weight_matrix(d['Q']), weight_matrix(d['R']),
        float(d['input_fraction']), d['relaxation'], bool(d['contain_e0']),
        float(d['pole_radius']) or None, cfg['simulation'], float(cfg['mission']['dt']),
        (tuple(cfg['campaign']['mass_scale']), tuple(cfg['campaign']['damping_scale']))
        if d['robust'] else None, campaign_corners(cfg['campaign']) if d['robust'] else None,
        float(cfg['campaign']['current_speed'][1]) if d['robust'] else 0.0, d['segments'])


def run_mission(cfg: dict | None = None, log=print) -> MissionResult:
    """Run the whole pipeline on a configuration (default: :data:`DEFAULT_CONFIG`).

    Parameters
    ----------
    cfg : dict, optional
        A configuration as returned by :func:`load_config`.
    log : callable
        Progress messages (one per stage).

    Returns
    -------
    MissionResult
    """
    cfg = load_config() if cfg is None else cfg
    stages = StageTimes()
    params = vehicle_parameters(cfg)
    m = cfg['mission']
    wp = np.asarray(m['waypoints'], dtype=float)
    wp[:, 2] = np.deg2rad(wp[:, 2])
    planned, sway = planner(cfg)
    log(f"[1/6] planning {wp.shape[0] - 1} "
        + ("Dubins legs ..." if sway == 'steady' else "continuous-curvature legs (clothoid "
           f"transitions of {m['clothoid']:g} x radius) ..."))
    mission = planned(wp, m['radii'])
    stages.done('plan')
    log(f"      words {[leg.word for leg in mission.legs]}, length {mission.length:.1f} m")

    log(f"[2/6] reference at v_ref = {m['v_ref']} m/s (Eqs. 3-6) ...")
    v_ref = float(m['v_ref'])
    ref = reference(mission, v_ref, params, sway=sway)
    speeds = (1.0,) if sway == 'dynamic' else JUNCTION_SPEEDS \
        if m['junction_speed'] == 'auto' else (float(m['junction_speed']),)
    samples = ref.duration / min(speeds) / float(m['dt'])
    if samples > MAX_SAMPLES:
        raise ValueError(f"mission.dt = {m['dt']} gives {samples:.3g} output samples over the "
                         f"{ref.duration / min(speeds):.1f} s mission (limit {MAX_SAMPLES:g}); "
                         f"use dt >= {ref.duration / min(speeds) / MAX_SAMPLES:.3g} s")
    precheck(mission, wp, m['radii'], v_ref, params, planned, sway)
    env = ref.envelope()
    stages.done('reference')
    log(f"      duration {ref.duration:.1f} s; envelope " +
        ", ".join(f"{k} in [{lo:.4g}, {hi:.4g}]" for k, (lo, hi) in env.items()))

    ds = _design_settings(cfg, params)
    if ds.robust is not None:
        robust_precheck(ref, params, ds.robust)
    e0 = ds.e0
    log("[3/6] error box and input bound for this mission, TS model (sector nonlinearity);")
    reason = design_refusal(ref, params, e0, ds.fixed, ds.alpha, ds.input_fraction)
    if reason:
        raise MissionRefused(reason)

    ramp = JUNCTION_RAMP * params.m22 / params.d22 * v_ref

    def flown(factor: float, again: bool) -> Reference:
        if factor >= 1:
            log(f"[4/6] certified PDC synthesis: DecayRate({ds.alpha:.4g}) + LevelCost "
                "+ InputBound, on the mission's box or a shrunk one ...")
            return ref
        log(f"[4/6] {'again, ' if again else ''}slowing to {factor:g} v_ref at the "
            f"junctions (over {ramp:.3g} m each side; auv_example.reference."
            "junction_slowdown) ...")
        return reference(mission, junction_slowdown(mission, v_ref, factor, ramp), params,
                         eq7=True)

    def slower(factor: float) -> Flight:
        try:
            slowed = flown(factor, True)
            refusal = design_refusal(slowed, params, e0, ds.fixed, ds.alpha, ds.input_fraction)
            if refusal:                 # two phase-I solves prove what a box search would find
                raise tsfuzzy.InfeasibleError(refusal)
            # the chain of designs per segment is tried on the constant-speed flight only: a
            # slowed reference is not a trajectory of the vehicle, and its residual (up to a
            # few per second in the norm of a segment's V) leaves no proof
            return fly(slowed, dataclasses.replace(ds, segments=False), stages, log)
        except (tsfuzzy.InfeasibleError, tsfuzzy.CertificateError) as err:
            log(f"      no certified design at this speed ({type(err).__name__})")
            raise

    flights = [(speeds[0], fly(flown(speeds[0], False), ds, stages, log))]
    first = flights[0][1]
    onset = first_saturation(first.commanded, params, first.timepts)
    before = None if len(ref.breakpoints) < 3 else ref.breakpoints[1] - ramp / v_ref
    if not first.held and onset is not None and (before is None or onset < before):
        log(f"      a thruster saturates at t = {onset:.3g} s, before the first junction "
            "slowdown begins: slowing down at the junctions cannot help (the initial error "
            "asks for more thrust than the actuators have); no slower flight")
    elif not first.held:
        run = tsfuzzy.first_certified(speeds[1:], slower, accept=lambda f: f.held)
        flights += [(f, None if isinstance(v, BaseException) else v) for f, v in run.tried]
    attempts = [(f, 'no design' if fl is None else fl.outcome) for f, fl in flights]
    factor, best = min(((f, fl) for f, fl in flights if fl is not None),
                       key=lambda item: item[1].rank)
    ref, sized, resp, timepts, refd, errors, commanded = (
        best.ref, best.sized, best.resp, best.timepts, best.refd, best.errors, best.commanded)
    box, ctrl = sized.error_box, sized.design.controller
    if len(flights) > 1:
        log(f"      junction speeds tried {attempts}: kept {factor:g} v_ref")
    ts, design = sized.ts, sized.design
    log(f"      {len(ts.premises)} premises, {ts.nrules} rules, exactness "
        f"{ts.check_exact(samples=500).A:.1e}; {resp.nfev} right-hand-side evaluations")
    stages.done('retries')
    # the chain is tried on the constant-speed flight: reported even where a slower one is kept
    scheduled = best.segments is not None and best.segments.holds
    chain = best.segments if best.segments is not None else first.segments
    if scheduled:
        log(f"      flown with a design per segment ({len(chain.controllers)} segments, decay "
            f"rates {chain.rates.min():.3g} to {chain.rates.max():.3g}): V_k = e'P_k e "
            f"stays within {chain.levels.max():.3g} of the box's level 1 (summary.json: "
            "segments)")
    else:
        region = tsfuzzy.certified_region(ctrl)
        log(f"      certified region x'Px <= {region.level:.4g} (binding: {region.binding}); "
            f"V(e0) = {float(ctrl.lyapunov(e0)):.4g}: e0 is "
            + ("inside" if region.contains(e0) else "outside") + " (the whole-mission "
            "proof, junctions included, is in summary.json: validity.a_priori_holds)")

    states = resp.states[:6]
    ref_states = np.array([refd[k] for k in ('x_d', 'y_d', 'psi_d', 'u_d', 'v_d', 'r_d')])
    sched = ref_states[3:].T
    thrusts = saturate(commanded, params)
    stages.done('evaluation')
    return MissionResult(
        config=cfg, params=params, waypoints=wp, plan=mission, reference=ref,
        path_samples=mission.sample(1.0), ts=ts, design=design, sizing=sized, controller=ctrl,
        error_box=box, timepts=timepts, states=states, ref_states=ref_states,
        ref_thrusts=np.array([refd['Fu_d'], refd['Fr_d']]), errors=errors, thrusts=thrusts,
        commanded=commanded,
        premises=ts.premise_values(errors.T, sched), weights=ts.weights(errors.T, sched),
        lyapunov=chain.lyapunov(errors.T, timepts) if scheduled else ctrl.lyapunov(errors.T),
        cost=resp.states[6], timings=stages.timings,
        nfev=resp.nfev, junction_speed=factor, junction_attempts=attempts,
        regrowth=best.regrowth, segments=chain, segments_flown=scheduled)


def _bound(eta) -> str:
    """A cost bound for the log ('none': a proof design without the cost)."""
    return 'none' if eta is None else f"{eta:.4g}"


#: Times the error box may be grown to cover a simulated trajectory that left it (each
#: round recorded in summary.json, ``sizing.regrowth``).
REGROW = 3

#: Junction speeds (shares of v_ref) of ``mission.junction_speed = "auto"``, tried in turn
#: until no thruster saturates and the simulated error either stays in the validity box or
#: converges (:func:`converged`); if none does, the best run is kept (in the box, then
#: least saturated, then smallest final position error).
JUNCTION_SPEEDS = (1.0, 0.7, 0.5, 0.35)

#: Ramp of a junction slowdown on each side, in sway time constants m22 / d22 at v_ref.
JUNCTION_RAMP = 4.0



def main(argv: list[str] | None = None) -> int:
    """Command line: ``python -m auv_example [--config FILE] [--out DIR]``."""
    parser = argparse.ArgumentParser(
        prog="python -m auv_example",
        description="AUV Dubins mission with a certified optimal TS-PDC tracking controller.",
        epilog="Mission files: auv_example/mission.toml documents every key with its default. "
               "Exit codes: 0 certified a priori (the design proves the whole mission from e0, "
               "junctions included) or a posteriori "
               "(the trajectory stayed in the validity box, no saturation); 2 bad input or a "
               "mission refused up front (the message says why); 3 guarantee lost (the error "
               "left the box, or a thruster saturated). With mission.junction_speed = "
               "\"auto\" (the default) a mission that saturates or leaves the box at constant "
               "speed is flown again slowing down at the junctions "
               "(0.7, 0.5, 0.35 of v_ref); summary.json says which speed was kept "
               "(mission.junction_speed).")
    parser.add_argument('--config', help="TOML mission file (default: embedded mission)")
    parser.add_argument('--out', default='results', help="output directory (default: results)")
    args = parser.parse_args(argv)
    t0 = time.perf_counter()
    try:
        out = output_dir(args.out)
        cfg = load_config(args.config)
        result = run_mission(cfg)
        print(f"[6/6] figures and summary -> {args.out}/ ...")
        summ = write_outputs(result, out)
    except (ValueError, OSError, tsfuzzy.CertificateError) as err:
        return fail(err)
    tr, act, cost = summ['tracking'], summ['actuators'], summ['cost']
    print(f"      final position error {tr['final_position_error_m']:.3g} m, rms "
          f"{tr['rms_position_error_m']:.3g} m; error box respected: "
          f"{summ['validity']['error_box_respected']} (max premise use "
          f"{summ['validity']['max_premise_use']:.3f})")
    print(f"      peak Fu {act['peak_commanded_Fu_N']:.4g} commanded, {act['peak_Fu_N']:.4g} "
          f"applied / {act['Fu_max_N']:.4g} N; peak Fr {act['peak_commanded_Fr_Nm']:.4g} "
          f"commanded, {act['peak_Fr_Nm']:.4g} applied / {act['Fr_max_Nm']:.4g} N m; "
          f"J = {cost['J']:.4g}, " + ("no cost bound (the designs per segment)"
                                      if summ['segments']['flown'] else
                                      f"eta = {_bound(cost['eta'])}"))
    print(f"done in {time.perf_counter() - t0:.2f} s")
    print(f"verdict: {summ['verdict']} ({summ['verdict_reason']})")
    return EXIT_CODES[summ['verdict']]


