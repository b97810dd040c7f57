# sizing.py - the error box and the input bound chosen for the mission
"""Mission-driven sizing of the tracking design: error box and input bound.

The TS model of the error dynamics is exact only inside a validity box of the
errors ``re``, ``ue``, ``psie``, and the input bound shares the actuators
with the feed-forward of the reference.  Neither is a constant of the
vehicle: a 0.2 m/s model ship needs a box a hundred times smaller than a
5 m/s AUV, and a mission with tight turns leaves less yaw moment to the
feedback.  This module chooses both from the mission:

* **headroom** (:func:`headroom`): per actuator, the limit minus the largest
  thrust the reference alone needs (Eqs. 5-7, the jumps at the junctions
  included), in N and N m;
* **input bound**: the virtual inputs may use ``input_fraction`` of that
  headroom, ``|Fu_bar| <= fraction (Fu_max - max|Fu_d|) / m11`` and
  ``|Fr_bar| <= fraction (Fr_max - max|Fr_d|) / m33``; the terms of Eqs. 5-7
  that couple the errors are not part of the bound (saturation is checked
  on the simulation, and reported).  The bound is certified on a Lyapunov
  level set that holds ``e0`` and every jump of the reference at its
  junctions (:func:`~auv_example.reference.junction_jumps`: the error each
  segment starts from once the previous one has settled), or ``e0`` alone
  if no level admits the jumps;
* **candidate box** (:func:`mission_box`): half-widths ``ue: max(0.3 v_ref,
  2 |ue0|)``, ``re: max(5 max|r_d|, 0.05 v_ref, 2 |re0|)`` (five times the
  largest turn rate of the reference; the second term for straight
  missions), ``psie: max(45 deg, 2 |psie0|)`` (at most 80 deg); on the
  default mission this is the box that was tuned for it (re +-0.5, ue +-1.5, psie +-45 deg);
* **search** (:func:`size_design`): the design (decay rate, cost, input bound
  on a Lyapunov level, :func:`~auv_example.tracking.design_controller`) is
  tried on the candidate box, then on the box shrunk by the factors of
  ``SHRINK`` (never below 1.25 |e0| per dimension): a smaller box makes the
  LMIs easier (the feasibility envelope, ``python -m auv_example.envelope``)
  but the guarantee then asks the trajectory to stay in less room, which the
  mission's verdict checks.  The first certified design is taken; every
  attempt is recorded.  Before the search, :func:`design_refusal` proves in
  about a second when it cannot succeed (the decay rate alone, then with the
  input bound from ``e0``, infeasible on the smallest box).

The mission command then simulates the design; if the tracking error left an
automatic dimension of the box, that dimension is grown to 1.2 times the peak
seen and the design made again on that box alone, the other dimensions at the
scale that was certified, until the error stays inside (at most
``auv_example.mission.REGROW`` = 3 rounds, each recorded); if a grown box has
no certified design, the previous one is kept and the verdict says the
guarantee was lost.  Before it flies, every design is handed to
:func:`prove_mission`, which keeps it if it proves the whole mission a
priori, or looks on the same box for one that does (a lower decay rate,
the region holding ``e0`` and the jumps, the thrust of Eq. (10) bounded with the
coupling terms).

Dimensions given in the mission file's ``[error_box]`` are kept as given.

"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

import tsfuzzy

from .actuators import feedforward_peaks, headroom, input_bound  # noqa: F401  (old path)
from .evaluation import ERROR_INDEX
from .guarantee import mission_guarantee
from .reference import Reference, junction_jumps
from .tracking import (
    SCHEDULING,
    TrackingDesign,
    cost_lower_bound,
    cost_weights,
    design_controller,
    error_tssystem,
    thrust_map,
)
from .vehicle import AUVParameters

__all__ = ['decay_rate', 'mission_box',
           'size_design', 'prove_mission', 'proof_points', 'product_caps', 'contain_start',
           'robust_design', 'box_text',
           'ROBUST_ALPHA_SHARES',
           'design_refusal', 'MissionDesign',
           'SHRINK', 'PROOF_MIN_SHARE', 'PROOF_SHARES']

#: Index of the sway error ``ve`` in ``e = (xe, ye, psie, ue, ve, re)``.
SWAY = 4

#: Scales of the candidate box tried in turn by :func:`size_design`.
SHRINK = (1.0, 0.7, 0.5, 0.35, 0.25)

#: Smallest decay rate :func:`prove_mission` tries, as a share of the design's.
PROOF_MIN_SHARE = 1.0 / 16.0

#: The paper's decay rate, used where the vehicle allows it.
PAPER_ALPHA = 0.05


def decay_rate(params: AUVParameters) -> float:
    """The decay rate of ``design.alpha = "auto"``: ``min(0.05, d22 / (2 m22))``.

    The sway error is not actuated: it decays through its own damping,
    ``d22 / m22``, and through couplings with the surge and yaw errors whose
    signs vary over the error box, which a common Lyapunov function cannot
    rely on.  A decay rate above ``d22 / m22`` is then out of reach (measured:
    CyberShip II, ``d22 / m22 = 0.026``, has no design at the paper's 0.05);
    half of it leaves room for the cost and the input bound.  The paper's
    0.05 is kept where the vehicle allows it (the default vehicle: 0.19).

    Examples
    --------
    >>> decay_rate(AUVParameters())
    0.05
    >>> round(decay_rate(AUVParameters.preset('cybership2')), 4)
    0.0132
    """
    return float(min(PAPER_ALPHA, 0.5 * params.d22 / params.m22))


def mission_box(ref: Reference, e0, fixed: dict | None = None, scale: float = 1.0,
                floor: dict | None = None) -> dict:
    """The candidate error box of a mission (rules in the module docstring), scaled.

    Parameters
    ----------
    ref : Reference
        The mission's reference.
    e0 : array_like
        Initial error (psie in rad).
    fixed : dict, optional
        Dimensions kept as given (``re``, ``ue``, ``psie`` bounds).
    scale : float
        Factor on the automatic half-widths, floored at 1.25 |e0_i|.
    floor : dict, optional
        Observed peaks of |error| per dimension: the half-width is at least
        1.2 times them (the box grown to cover a simulated trajectory).

    Examples
    --------
    >>> from auv_example.config import load_config
    >>> from auv_example.dubins import plan
    >>> from auv_example.reference import reference
    >>> cfg = load_config()
    >>> wp = np.array(cfg['mission']['waypoints']); wp[:, 2] = np.deg2rad(wp[:, 2])
    >>> ref = reference(plan(wp, cfg['mission']['radii']), 5.0, AUVParameters())
    >>> e0 = np.array([-3.0, 3.0, np.deg2rad(5.0), -0.5, 0.0, 0.0])
    >>> {k: round(v[1], 4) for k, v in mission_box(ref, e0).items()}
    {'re': 0.5, 'ue': 1.5, 'psie': 0.7854}
    """
    e0 = np.abs(np.asarray(e0, dtype=float))
    env = ref.envelope()
    rmax = max(abs(env['r_d'][0]), abs(env['r_d'][1]))
    speed = max(abs(env['u_d'][0]), abs(env['u_d'][1]))
    half = {'re': max(5.0 * rmax, 0.05 * speed), 'ue': 0.3 * speed, 'psie': np.pi / 4}
    box = {}
    for key, h in half.items():
        if fixed and key in fixed:
            box[key] = tuple(float(v) for v in fixed[key])
            continue
        h = max(scale * max(h, 2.0 * e0[ERROR_INDEX[key]]), 1.25 * e0[ERROR_INDEX[key]],
                1.2 * (floor or {}).get(key, 0.0))
        if key == 'psie':
            h = min(h, np.deg2rad(80.0))
        box[key] = (-float(h), float(h))
    return box


def design_refusal(ref: Reference, params: AUVParameters, e0, fixed: dict | None,
                   alpha: float, input_fraction: float = 0.9) -> str | None:
    """Why no design can exist for this mission, or None (two phase-I solves, ~1 s).

    The decay rate is tried on the smallest box of the search (scale
    ``min(SHRINK)``): the LMIs only get harder on larger boxes, so a proven
    infeasibility there (a verified certificate, :func:`tsfuzzy.is_feasible`)
    means the search cannot succeed.  Then the decay rate with the input
    bound sized from the headroom, ``InputBound(mu, e0)``, without the cost:
    those LMIs are homogeneous in ``(P^-1, level)``, so one level decides every level
    the search would try, and a cost only adds constraints.  Undecided problems are
    left to the search.

    Examples
    --------
    >>> from auv_example.dubins import plan
    >>> from auv_example.reference import reference
    >>> ref = reference(plan(np.array([[0.0, 0.0, 0.0], [200.0, 0.0, 0.0]]), [50.0]), 5.0)
    >>> print(design_refusal(ref, AUVParameters(), np.array([-1.0, 1, 0, 0, 0, 0]), None, 0.05))
    None
    """
    box = mission_box(ref, e0, fixed, min(SHRINK))
    env = ref.envelope()
    ts = error_tssystem(params, box, env)
    where = (f"even on the smallest error box (re +-{box['re'][1]:.3g} rad/s, ue "
             f"+-{box['ue'][1]:.3g} m/s, psie +-{np.rad2deg(box['psie'][1]):.3g} deg)")
    decay = tsfuzzy.DecayRate(alpha)
    if tsfuzzy.is_feasible(ts, decay) is False:
        vd = max(abs(v) for v in env['v_d'])
        rd = max(abs(v) for v in env['r_d'])
        return (f"no TS design exists for this mission: DecayRate({alpha:.3g}) is proven "
                f"infeasible for the error model {where}, over this reference's envelope: "
                f"sway velocity |v_d| up to {vd:.3g} m/s at u_d >= {env['u_d'][0]:.3g} m/s, "
                f"turn rate |r_d| up to {rd:.3g} rad/s; {_slower_decay(ts, alpha)}")
    room, mu = input_bound(ref, params, input_fraction)
    if tsfuzzy.is_feasible(ts, decay, tsfuzzy.InputBound(mu, e0)) is False:
        return (f"no input-bounded design exists for this mission: DecayRate({alpha:.3g}) "
                f"with the feedback bounded by mu = ({mu[0]:.3g} m/s^2, {mu[1]:.3g} rad/s^2) "
                f"(input_fraction {input_fraction:g} of the headroom {room[0]:.4g} N, "
                f"{room[1]:.4g} N m left by the feed-forward) is proven infeasible from "
                f"this initial error {where}; try a smaller initial error, a smaller decay "
                "rate (design.alpha), a larger input_fraction, or actuators with more "
                "headroom")
    return None


#: Share of the decay rate :func:`design_refusal` checks before it suggests a smaller one.
SLOWER_DECAY = 1.0 / 16.0


def _slower_decay(ts: tsfuzzy.TSSystem, alpha: float) -> str:
    """What a refused decay rate leaves to try, checked on the same model (one or two
    phase-I solves): the proof that even Stability fails, or a smaller decay rate
    (:data:`SLOWER_DECAY` of it) that passes."""
    if tsfuzzy.is_feasible(ts, tsfuzzy.Stability()) is False:
        return ("even Stability (any decay rate) is proven infeasible there with one "
                "quadratic Lyapunov function, so no smaller design.alpha helps; larger radii "
                "or a lower v_ref shrink the sway drift v_d / u_d (about m11 v_ref / (d22 R) "
                "in a steady turn), which may (not checked here)")
    slower = SLOWER_DECAY * alpha
    if tsfuzzy.is_feasible(ts, tsfuzzy.DecayRate(slower)):
        return (f"design.alpha = {slower:.3g} passes this check (feasible on the same box); "
                "or try larger radii, a lower v_ref or a smaller initial error")
    return (f"Stability is feasible on the same box but DecayRate({slower:.3g}) is not shown "
            "to be: try a smaller design.alpha, larger radii, a lower v_ref or a smaller "
            "initial error")


@dataclass
class MissionDesign:
    """Result of :func:`size_design`.

    Attributes
    ----------
    ts : tsfuzzy.TSSystem
        The TS model of the error dynamics on the chosen box.
    design : TrackingDesign
        The certified design.
    error_box : dict
        The chosen box (rad/s, m/s, rad).
    headroom : ndarray
        Actuator headroom (N, N m).
    mu : ndarray
        Bounds of the virtual inputs (m/s^2, rad/s^2).
    attempts : list of (float, str)
        Box scales tried and their outcome.
    proof : str
        How the design relates to the a-priori proof of the whole mission
        (:func:`prove_mission`): empty until it was sought.
    """

    ts: tsfuzzy.TSSystem
    design: TrackingDesign
    error_box: dict
    headroom: np.ndarray
    mu: np.ndarray
    attempts: list
    proof: str = ''


def size_design(ref: Reference, params: AUVParameters, e0, fixed: dict | None = None,
                input_fraction: float = 0.9, shrink=SHRINK, floor: dict | None = None,
                hints: bool = True, **design_kw) -> MissionDesign:
    """The first certified design over the candidate box and its shrunk versions.

    Parameters
    ----------
    ref : Reference
        The mission's reference.
    params : AUVParameters
        The vehicle (masses and actuator limits).
    e0 : array_like
        Initial error (psie in rad).
    fixed : dict, optional
        Error-box dimensions kept as given.
    input_fraction : float
        Share of the actuator headroom given to the feedback.
    shrink : sequence of float
        Box scales tried in turn.
    floor : dict, optional
        Smallest half-widths, as for :func:`mission_box`.
    hints : bool
        Search what would work when the last box is refused (several more solves;
        False where the refusal is caught and the previous design kept).
    **design_kw
        Passed to :func:`~auv_example.tracking.design_controller` (alpha,
        Q, R, relaxation, contain_e0, pole_radius).

    Returns
    -------
    MissionDesign

    Raises
    ------
    tsfuzzy.InfeasibleError
        If no scale gives a certified design (the message lists them).
    """
    room, mu = input_bound(ref, params, input_fraction)
    boxes = []
    for scale in shrink:
        box = mission_box(ref, e0, fixed, scale, floor)
        if all(box != b for _, b in boxes):
            boxes.append((scale, box))
    env, restarts = ref.envelope(), junction_jumps(ref)

    def attempt(item):
        i, (scale, box) = item
        ts = error_tssystem(params, box, env)
        return ts, design_controller(ts, params, e0, mu=mu, hints=hints and i == len(boxes) - 1,
                                     restarts=restarts, **design_kw)

    run = tsfuzzy.first_certified(enumerate(boxes), attempt)
    attempts = [(scale, 'certified' if not isinstance(out, BaseException) else
                 f"{type(out).__name__}: {out}") for (_, (scale, _)), out in run.tried]
    if run.found:
        (_, (_, box)), (ts, design) = run.candidate, run.value
        return MissionDesign(ts, design, box, room, mu, attempts)
    raise tsfuzzy.InfeasibleError(
        f"no certified design on the mission's error box at scales {list(shrink)} (headroom "
        f"{room[0]:.4g} N, {room[1]:.4g} N m; input bound mu = {np.round(mu, 4).tolist()}): "
        f"{attempts[-1][1] if attempts else ''}; try a smaller initial error, a smaller "
        "decay rate (design.alpha), a larger input_fraction, or actuators with more "
        "headroom")


#: Shares of the decay rate tried by :func:`robust_design` (the first that is feasible).
ROBUST_ALPHA_SHARES = (1.0, 0.4, 0.16)


def robust_design(sized: MissionDesign, params: AUVParameters, e0, alpha: float,
                  scales: tuple, starts=None, relaxation: str = 'auto',
                  current: float = 0.0, shares=ROBUST_ALPHA_SHARES) -> MissionDesign:
    """The sized design made again for every vehicle whose masses and damping lie in
    `scales` times the nominal ones (:func:`auv_example.tracking.robust_error_model`).

    Same box, envelope and input bound ``mu``; the gains are scheduled on the five measured
    premises, the conditions hold at every vertex of the unmeasured ones (a model of 2048
    rules), so the certificate holds for every vehicle in the ranges: ``DecayRate`` at the
    first of the `shares` of `alpha` (default :data:`ROBUST_ALPHA_SHARES`) that is feasible,
    and ``InputBound(mu, [e0, starts], 1)``: the feedback within ``mu`` on a certified level
    set that holds ``e0`` and the `starts` (e.g. the corners of the campaign's initial
    errors).  With a `current`, ``BoundedDisturbance`` at that rate replaces ``DecayRate``:
    the current enters the position errors (``xe, ye``) with at most its speed, and the
    level set stays invariant under every current up to `current` (so the feedback stays
    within ``mu`` from those starts, while the error stays in the box), the decay rate
    holding without it.  No cost: with it every solve of the 2048-rule model takes minutes
    (measured: a design with the cost's level search ran for more than 35 min), without it
    6-7 s by constraint generation (:mod:`tsfuzzy.generation`; 7-8 s on every vertex at
    once), and a refused rate 1.5-2 s (10-12 s on every vertex;
    ``benchmarks/generation.py``).  The feed-forward's mismatch (the parts of the error
    dynamics that do not vanish with the error) is not in the model: its bound over the box
    makes the design infeasible (measured on the default mission at +-2 %: the yaw part
    alone reaches 1.1 rad/s^2, 40 % of ``mu``), and the verdict on a perturbed vehicle
    rests on its simulation.

    Parameters
    ----------
    sized : MissionDesign
        The nominal design (its box, envelope and ``mu`` are kept).
    params : AUVParameters
        The nominal vehicle.
    e0 : array_like, shape (6,)
    alpha : float
        The nominal decay rate.
    scales : (mass_scale, damping_scale)
        Ranges of the true values over the nominal ones.
    starts : array_like, shape (N, 6), optional
        Further initial errors the input bound covers.
    relaxation : str
        Passed to :func:`tsfuzzy.pdc`.
    current : float
        The largest current speed [m/s] the design covers (0: none).
    shares : sequence of float
        Shares of `alpha` tried in turn.

    Returns
    -------
    MissionDesign
        Its ``design.eta_unconstrained`` is None (no cost).

    Raises
    ------
    tsfuzzy.InfeasibleError, tsfuzzy.CertificateError
        If no share of the decay rate gives a design.

    Examples
    --------
    >>> ROBUST_ALPHA_SHARES
    (1.0, 0.4, 0.16)
    """
    domain = sized.ts.domain
    envelope = {str(s): tuple(domain[s]) for s in SCHEDULING}
    ts = error_tssystem(params, sized.error_box, envelope, robust=scales)
    points = np.atleast_2d(np.asarray(e0, dtype=float))
    if starts is not None and np.size(starts):
        points = np.vstack([points, np.asarray(starts, dtype=float)])
    bound = tsfuzzy.InputBound(sized.mu, points, 1.0)
    (mlo, mhi), (dlo, dhi) = scales
    tried = []
    drift = np.zeros((6, 2))
    drift[0, 0] = drift[1, 1] = 1.0          # the current moves xe, ye by at most its speed

    def decay(rate: float) -> tsfuzzy.Criterion:
        return tsfuzzy.BoundedDisturbance(drift, current, rate) if current > 0 else \
            tsfuzzy.DecayRate(rate)
    for share in shares:
        try:
            ctrl = tsfuzzy.pdc(ts, decay(share * alpha), bound, relaxation=relaxation,
                               hints=False)
        except (tsfuzzy.InfeasibleError, tsfuzzy.CertificateError) as caught:
            tried.append(f"decay rate {share * alpha:.3g}: {type(caught).__name__}")
            err = caught
            continue
        design = TrackingDesign(ctrl, None, 1.0, sized.mu, [(1.0, "robust design")])
        return MissionDesign(
            ts, design, sized.error_box, sized.headroom, sized.mu, sized.attempts,
            proof=f"robust design (masses x [{mlo:g}, {mhi:g}], damping x [{dlo:g}, {dhi:g}]"
                  f", box {box_text(sized.error_box)}, decay rate {share * alpha:.3g}, "
                  f"feedback within mu from {len(points)} initial errors"
                  f"{_under_current(current)}, no cost); nominal design: {sized.proof}")
    message = (f"no robust design for masses x [{mlo:g}, {mhi:g}] and damping x [{dlo:g}, "
               f"{dhi:g}] with the feedback within mu = {np.round(sized.mu, 4).tolist()} from "
               f"{len(points)} initial errors{_under_current(current)} ({'; '.join(tried)}): "
               f"try narrower [campaign] ranges, a weaker current or [design] robust = false. "
               f"Last: {err}")
    if isinstance(err, tsfuzzy.InfeasibleError):
        raise tsfuzzy.InfeasibleError(message, getattr(err, 'certificate', None)) from err
    raise tsfuzzy.CertificateError(message) from err


def box_text(box: dict) -> str:
    """An error box's half-widths in words.

    Examples
    --------
    >>> box_text({'re': (-0.36, 0.36), 'ue': (-1.8, 1.8), 'psie': (-np.pi / 8, np.pi / 8)})
    'ue +-1.8 m/s, re +-0.36 rad/s, psie +-22.5 deg'
    """
    return (f"ue +-{box['ue'][1]:.3g} m/s, re +-{box['re'][1]:.3g} rad/s, "
            f"psie +-{np.rad2deg(box['psie'][1]):.3g} deg")


def _under_current(current: float) -> str:
    return f" under every current up to {current:g} m/s (invariant level set)" if current > 0 \
        else ""


def prove_mission(sized: MissionDesign, ref: Reference, params: AUVParameters, e0,
                  alpha: float, **design_kw) -> MissionDesign:
    """The sized design, or one on the same box that proves the whole mission a priori.

    The proof (:func:`auv_example.guarantee.mission_guarantee`) needs ``sqrt(V)``
    within ``sqrt(c)`` at the start and after every junction jump ``Delta_j``, through
    ``rho_j = rho_{j-1} exp(-alpha T_{j-1}) + |Delta_j|_P``, and the commanded thrust
    on the level set ``{V <= c}`` within the limits.  With budgets ``|e0|_P <= s w_0``,
    ``|Delta_j|_P <= s w_j`` (``w`` the sizes relative to the extents of
    :func:`product_caps`, ``s`` the largest that keeps the recursion within 1: a jump
    after a long segment gets what the decay has freed since the previous one, not only
    its own segment's), the points ``e0 / (s w_0)`` and ``Delta_j / (s w_j)`` in ``{V <=
    1}`` prove it.  The thrust of Eq. (10) beyond the feed-forward is the feedback plus
    coupling terms that grow with the sway error, not part of the validity box: the
    part linear in the error is one output of every gain and reference vertex
    (:func:`~auv_example.tracking.thrust_map`, bounded by :class:`tsfuzzy.OutputBound`,
    so the feedback may offset the coupling), the products ``ve re``, ``ve ue`` are
    given a share of :data:`PROOF_SHARES` of the headroom, bounded on the level set
    itself (two ``OutputBound`` rows each, :func:`product_caps`), and the linear part
    the rest.  At a fixed decay rate all of it is LMIs (``RegionContains`` of the
    points in the validity box, the two ``OutputBound`` on the same level set),
    homogeneous without the cost, so one solve decides a decay rate.  Before it, the
    points alone in a level set decaying at that rate (``RegionContains``, a phase-I
    solve in a fraction of the time) are checked: a proof of infeasibility there skips
    the rate.  The rates from `alpha` down to ``PROOF_MIN_SHARE * alpha`` by factors
    :data:`PROOF_RATE_TOL` are tried in turn (with jumps a slower decay eases the decay
    condition but enlarges the points, so feasibility is not monotone in the rate), the
    first feasible kept; without jumps (a continuous-curvature path, or
    :func:`contain_start`) the points do not depend on the rate, feasibility is
    monotone, and the edge is bisected :data:`PROOF_REFINE` times.  If the jumps leave
    the validity box over any budgets at `alpha` (their sizes relative to it, which
    bound ``|Delta_j|_P`` from below), the proof is refused in numpy.  The cost is then
    minimised at
    ``1 / COST_RATE_MARGIN`` of that rate with the level left to the solver
    (:class:`tsfuzzy.LevelCost`, one solve), and the result kept
    only if the whole proof holds (:func:`~auv_example.guarantee.mission_guarantee`,
    the reference's residual included).  On a continuous-curvature path with the dynamic
    reference there are no jumps: only ``e0`` is contained.

    Parameters
    ----------
    sized : MissionDesign
        The design of :func:`size_design` (its box is kept).
    ref : Reference
    params : AUVParameters
    e0 : array_like
        Initial error.
    alpha : float
        The design's decay rate (the largest tried).
    **design_kw
        Q, R, relaxation, pole_radius, as for :func:`size_design`.

    Returns
    -------
    MissionDesign
        `sized` itself if it already proves the mission or no proof was found
        (``proof`` says which, and why), else the proving design.
    """
    e0 = np.asarray(e0, dtype=float)
    first = mission_guarantee(sized.design.controller, ref, e0, params, sized.design.level,
                              sized.mu)
    if first.holds:
        sized.proof = "the design proves the mission as it is"
        return sized
    jumps = junction_jumps(ref)
    moving = _moving(jumps)
    what = "e0" + (f" and {int(moving.sum())} junction jumps" if moving.any() else "")
    reasons = []
    for share in PROOF_SHARES:
        found = _proof_design(sized, ref, params, e0, alpha, share, jumps,
                              np.diff(ref.breakpoints)[:-1], design_kw)
        if isinstance(found, str):
            reasons.append(f"products share {share:g}: {found}")
            continue
        design, rate, note = found
        proof = mission_guarantee(design.controller, ref, e0, params, design.level, design.mu)
        if proof.holds:
            return MissionDesign(sized.ts, design, sized.error_box, sized.headroom, design.mu,
                                 sized.attempts, proof=(
                                     f"proven a priori at decay rate {rate:.3g} (asked "
                                     f"{alpha:.3g}), {share:g} of the headroom to the "
                                     f"products of errors: {what} inside the certified "
                                     f"region{note}"))
        reasons.append(f"products share {share:g}, decay rate {rate:.3g}: {proof.reason}")
    sized.proof = f"not proven a priori ({first.reason}); " + "; ".join(reasons)
    return sized


def contain_start(sized: MissionDesign, ref: Reference, params: AUVParameters, e0,
                  alpha: float, **design_kw) -> MissionDesign | None:
    """A design on the same box whose certified region holds ``e0``: the start proven.

    The design of :func:`prove_mission` with ``e0`` alone inside the certified level
    set (no junction jump): until the first junction the error stays in that set,
    so inside the box and within the input bound; after a junction the mission
    rests on its simulation.  For a mission whose simulated error left every box
    that has a design (the transient from ``e0`` is what leaves it), this is the
    design that keeps the transient inside by construction.  It is the fallback of a
    mission that has no proof: the cost is not minimised (that solve took 14-17 s on
    CyberShip II at 0.5 m/s, near the edge of the feasible set, and its gains were
    then 600 times faster than the design's without it), and the decay rate is the
    largest feasible within a factor of ``PROOF_RATE_TOL ** (1 / 2 ** PROOF_REFINE)``.

    Parameters
    ----------
    sized, ref, params, e0, alpha, **design_kw
        As for :func:`prove_mission`.

    Returns
    -------
    MissionDesign or None
        None if no share of :data:`PROOF_SHARES` gives a design (``sized.proof`` is
        left as it is).

    Examples
    --------
    >>> PROOF_SHARES
    (0.25, 0.1)
    """
    e0 = np.asarray(e0, dtype=float)
    for share in PROOF_SHARES:
        found = _proof_design(sized, ref, params, e0, alpha, share, np.empty((0, e0.size)),
                              np.empty(0), design_kw, cost=False)
        if isinstance(found, str):
            continue
        design, rate, note = found
        return MissionDesign(sized.ts, design, sized.error_box, sized.headroom, design.mu,
                             sized.attempts, proof=(
                                 f"e0 inside the certified region at decay rate {rate:.3g}, "
                                 f"{share:g} of the headroom to the products of errors{note}: "
                                 "the start is proven, the junction jumps are not"))
    return None


#: Shares of the actuator headroom left by :func:`prove_mission` to the products of errors
#: in Eq. (10), ``ve re`` and ``ve ue``, in turn (they bound the sway error; the rest bounds
#: the feedback and the coupling linear in the error together).
PROOF_SHARES = (0.25, 0.1)


def _proof_design(sized, ref, params, e0, alpha, share, jumps, durations, design_kw,
                  cost: bool = True):
    """One share of :func:`prove_mission`: ``(design, decay rate, note)`` or the reason."""
    ts, p = sized.ts, params
    room = sized.headroom
    if np.any(room <= 0):
        return "the feed-forward alone leaves no thrust to the feedback"
    validity = tsfuzzy.validity_box(ts)
    C, D = thrust_map(p, ref.envelope())
    pole = design_kw.get('pole_radius')
    extra = () if not pole else (tsfuzzy.PoleRegion(radius=pole),)
    relaxation = design_kw.get('relaxation', 'auto')

    valid = _inverse_halves(ts, validity, e0.size)
    beta = _product_room(p, room, share)       # |ve re|, |ve ue| within the share

    def region(a: float) -> tuple[dict, np.ndarray]:
        """The sizes the budgets are measured in at decay rate `a` (:func:`product_caps`)
        and the points."""
        caps = product_caps(p, room, share, validity, e0, jumps, durations, a)
        return caps, proof_points(e0, jumps, durations, _inverse_halves(ts, caps, e0.size), a)

    def proof(caps: dict, pts: np.ndarray) -> tuple:
        rows = []     # |(a'x)(b'x)| <= ((sqrt(t) a +- b / sqrt(t))'x)^2 / 4, t = b's / a's
        for other in ('re', 'ue'):
            t = caps[other][1] / caps['ve'][1]
            for sign in (1.0, -1.0):
                row = np.zeros(e0.size)
                row[SWAY] = np.sqrt(t)
                row[ERROR_INDEX[other]] = sign / np.sqrt(t)
                rows.append(row)
        return (tsfuzzy.RegionContains(pts, 1.0, validity),
                tsfuzzy.OutputBound(np.array(rows), None, 2.0 * np.sqrt(np.repeat(beta, 2)),
                                    pts, 1.0),
                tsfuzzy.OutputBound(C, D, (1.0 - share) * room, pts, 1.0), *extra)

    def outside(pts: np.ndarray) -> str:
        """A point outside the validity box (then no level set holds it; numpy)."""
        for i, name, b_lo, b_hi in ts.state_bounds(validity):
            if np.any((pts[:, i] <= b_lo) | (pts[:, i] >= b_hi)):
                return f"|{name}| up to {np.abs(pts[:, i]).max():.3g} against " \
                       f"{min(-b_lo, b_hi):.3g}"
        return ""

    # whatever the budgets, |Delta_j|_P is at least Delta_j's size relative to the validity
    # box (the level set lies inside it), and the points shrink as the decay rate grows
    far = outside(proof_points(e0, jumps, durations, valid, alpha))
    if far:
        return ("e0 and the junction jumps, over any budgets, leave the validity box at "
                f"every decay rate up to {alpha:.3g}: {far}")

    tried = []

    def witness(a: float):
        caps, pts = region(a)
        if outside(pts):
            tried.append(f"{a:.3g} a point outside the box")
            return None
        # the points in a level set of V decaying at `a`, alone: a fraction of the solve's
        # time, and a proof (phase I) that the whole proof fails at this rate
        held = tsfuzzy.RegionContains(pts, 1.0, validity)
        if tsfuzzy.is_feasible(ts, tsfuzzy.DecayRate(a), held, *extra,
                               relaxation=relaxation) is False:
            tried.append(f"{a:.3g} no decaying level set holds them (proven)")
            return None
        try:
            return tsfuzzy.pdc(ts, tsfuzzy.DecayRate(a), *proof(caps, pts),
                               relaxation=relaxation, hints=False)
        except (tsfuzzy.InfeasibleError, tsfuzzy.CertificateError) as err:
            tried.append(f"{a:.3g} " + ("proven infeasible" if isinstance(
                err, tsfuzzy.InfeasibleError) else "undecided"))
            return None

    # from alpha down by factors PROOF_RATE_TOL: with jumps a slower decay eases the decay
    # condition but enlarges the points, so the rate is scanned, not bisected
    rates = alpha / PROOF_RATE_TOL ** np.arange(
        int(np.floor(np.log(1.0 / PROOF_MIN_SHARE) / np.log(PROOF_RATE_TOL) + 1e-9)) + 1)
    plain = None
    for rate in rates:
        plain = witness(float(rate))
        if plain is not None:
            break
    if plain is None:
        return ("no design holds them in the validity box with the products of errors "
                "within their share and the thrust within the limits (decay rates: "
                f"{', '.join(tried)})")
    rate = float(rate)
    if rate < alpha and not _moving(jumps).any():
        # e0 alone: the points do not depend on the rate, so feasibility is monotone in it
        # and the edge between the scan's last two rates is bisected (in log scale)
        top = rate * PROOF_RATE_TOL
        for _ in range(PROOF_REFINE):
            mid = float(np.sqrt(rate * top))
            found = witness(mid)
            if found is None:
                top = mid
            else:
                rate, plain = mid, found
    Q, R = cost_weights(design_kw.get('Q'), design_kw.get('R'))
    slower = rate / COST_RATE_MARGIN     # inside the feasible set, not on its edge
    decay = tsfuzzy.DecayRate(slower)
    costed = None
    if cost:
        try:
            costed = tsfuzzy.pdc(ts, decay, tsfuzzy.LevelCost(Q, R, e0),
                                 *proof(*region(slower)), relaxation=relaxation, hints=False)
        except (tsfuzzy.InfeasibleError, tsfuzzy.CertificateError) as err:
            costed = err
    gentle = plain.spectral_radius * GAIN_GROWTH
    if isinstance(costed, tsfuzzy.PDCController) and costed.spectral_radius <= gentle:
        ctrl, note, rate = costed, "", slower
        free = cost_lower_bound(ts, decay, Q, R, e0, extra, relaxation)
    elif costed is None:
        ctrl, free, note = plain, None, " (no cost bound: not minimised in this fallback)"
    else:
        ctrl, free = plain, None
        note = (" (the cost could not be added: " + (
            f"{type(costed).__name__}" if isinstance(costed, BaseException) else
            f"a closed-loop spectral radius of {costed.spectral_radius:.3g} against "
            f"{plain.spectral_radius:.3g}") + "; no cost bound)")
    # the virtual inputs' peak on the level set (reported as the design's input bound)
    mu = tsfuzzy.OutputBound(np.zeros((2, e0.size)), np.eye(2), 1.0, e0, 1.0).bound(ctrl)
    return TrackingDesign(ctrl, free, 1.0, mu, [(1.0, f"proof at decay rate {rate:.3g}")]), \
        rate, note


def product_caps(params: AUVParameters, room, share: float, box: dict, e0, jumps,
                 durations, rate: float) -> dict:
    """The sizes the proof's budgets are measured in: `box` with the ``ve``, ``ue``,
    ``re`` extents the products of errors in Eq. (10) can share.

    On a level set of ``V`` whose extents are ``A`` in ``ve`` and ``B`` in ``re``, the
    peak of ``ve re`` is ``(|X_vr| + A B) / 2`` (``X = P^-1``); the proof bounds it by
    ``((sqrt(t) ve +- re / sqrt(t))^2) / 4`` with ``t = B / A`` (two
    :class:`tsfuzzy.OutputBound` rows, exact where ``X_vr = 0``).  So an extent ``v`` of
    ``ve`` leaves ``re`` about ``2 share room_Fu / (m22 v)`` and ``ue`` about ``2 share
    room_Fr / (|m11 - m22| v)`` (each at most the box's).  A large jump of the sway error
    asks for a large ``v``, a large ``ue`` of ``e0`` for a small one: ``v`` is the point of
    a log grid from the largest that leaves the box's ``re`` and ``ue`` up to a thousand
    times it where the largest relative size of :func:`proof_points` (``1 / s``) is
    smallest.  The extents set the budgets and the ratios ``t``; they are not constraints.

    Parameters
    ----------
    params : AUVParameters
    room : array_like, shape (2,)
        Actuator headroom (N, N m).
    share : float
        Share of the headroom given to the products.
    box : dict
        The validity box (``re``, ``ue``, ``psie`` bounds, symmetric).
    e0, jumps, durations, rate
        As for :func:`proof_points`; the states are ``(xe, ye, psie, ue, ve, re)``.

    Returns
    -------
    dict
        `box` with the extents of ``re`` and ``ue`` narrowed and of ``ve`` added.

    Examples
    --------
    A jump of the sway error alone: ``ve`` gets the room, ``re`` and ``ue`` give it.

    >>> box = {'re': (-0.5, 0.5), 'ue': (-1.5, 1.5), 'psie': (-0.785, 0.785)}
    >>> jump = np.array([[0.0, 0.0, 0.0, 0.0, 2.0, 0.0]])
    >>> caps = product_caps(AUVParameters(), [1630.0, 248.0], 0.25, box,
    ...                     np.zeros(6), jump, [60.0], 0.05)
    >>> bool(caps['ve'][1] > 2.0), bool(caps['ue'][1] < 1.5), caps['psie'] == box['psie']
    (True, True, True)
    """
    grow, bend = 2.0 * _product_room(params, room, share)
    re, ue = box['re'][1], box['ue'][1]
    best = None
    for v in min(grow / re, bend / ue) * np.geomspace(1.0, 1e3, 241):
        half = np.array([np.inf, np.inf, box['psie'][1], min(ue, bend / v), v,
                         min(re, grow / v)])
        scale = 1.0 / half
        pts = proof_points(e0, jumps, durations, scale, rate)
        size = float(np.max(np.abs(pts) * scale))
        if best is None or size < best[0]:
            best = (size, half)
    half = best[1]
    return {**box, 'ue': (-half[3], half[3]), 've': (-half[4], half[4]),
            're': (-half[5], half[5])}


def _moving(jumps: np.ndarray) -> np.ndarray:
    """Which junction jumps move the error at all (rows of `jumps` not zero)."""
    return np.linalg.norm(jumps, axis=1) > 1e-9


def _product_room(params: AUVParameters, room, share: float) -> np.ndarray:
    """``beta``: the bounds on ``|ve re|`` and ``|ve ue|`` that keep ``m22 |ve re|`` and
    ``|m11 - m22| |ve ue|`` in Eq. (10) within `share` of the headroom `room`."""
    return share * np.asarray(room, dtype=float) / np.array(
        [params.m22, max(abs(params.m11 - params.m22), 1e-300)])


def _inverse_halves(ts: tsfuzzy.TSSystem, box: dict, n: int) -> np.ndarray:
    """``1 / half-width`` per state of `box` (0 for a state it leaves unbounded)."""
    scale = np.zeros(n)
    for i, _, lo, hi in ts.state_bounds(box):
        scale[i] = 1.0 / min(-lo, hi)
    return scale


def proof_points(e0, jumps, durations, scale, rate: float) -> np.ndarray:
    """The points a level set ``{V <= 1}`` must hold to prove a mission with junction jumps.

    Along the mission ``sqrt(V)`` obeys ``rho_0 = |e0|_P`` and ``rho_j = rho_{j-1}
    exp(-rate T_{j-1}) + |Delta_j|_P`` (the decay between junctions, then the jump).
    With budgets ``|e0|_P <= s w_0`` and ``|Delta_j|_P <= s w_j``, ``w`` the sizes
    ``max_i scale_i |x_i|`` (relative to a box), every ``rho_j <= s r_j`` where ``r`` is
    the recursion run on the sizes; ``s = 1 / max r`` keeps it within 1.  So the points
    ``e0 / (s w_0)`` and ``Delta_j / (s w_j)`` inside ``{V <= 1}`` prove ``V <= 1`` all
    along; their largest relative size, ``1 / s``, is the smallest any budgets give (a
    jump after a long segment gets what the decay freed since the previous jump).

    Parameters
    ----------
    e0 : array_like, shape (n,)
        Initial error.
    jumps : array_like, shape (J, n)
        The jump at every junction, in order (zero rows allowed).
    durations : array_like, shape (J,)
        The duration of the segment before each junction.
    scale : array_like, shape (n,)
        ``1 / half-width`` of the box per state (0 for an unbounded state).
    rate : float
        The decay rate of ``sqrt(V)``.

    Returns
    -------
    ndarray, shape (1 + number of nonzero jumps, n)

    Examples
    --------
    No jumps: e0 itself; one jump after a long segment: both at the same relative size.

    >>> e0 = np.array([0.5, 0.0]); scale = np.array([1.0, 1.0])
    >>> proof_points(e0, np.zeros((0, 2)), np.zeros(0), scale, 0.1).tolist()
    [[0.5, 0.0]]
    >>> proof_points(e0, np.array([[0.0, 0.5]]), np.array([100.0]), scale, 0.1).round(3)
    array([[0.5, 0. ],
           [0. , 0.5]])
    """
    e0 = np.asarray(e0, dtype=float)
    jumps = np.asarray(jumps, dtype=float).reshape(-1, e0.size)
    size = np.max(np.abs(jumps) * scale, axis=1) if len(jumps) else np.empty(0)
    moving = _moving(jumps)
    size[moving] = np.maximum(size[moving], 1e-9)   # a jump in unbounded states only
    w0 = float(np.max(np.abs(e0) * scale))
    r = peak = w0
    for w, T in zip(size, np.asarray(durations, dtype=float), strict=True):
        r = r * np.exp(-rate * T) + w
        peak = max(peak, r)
    if peak <= 0:
        return e0[None]
    s = 1.0 / peak
    return np.vstack([e0 / (s * w0) if w0 > 0 else e0,
                      jumps[moving] / (s * size[moving])[:, None]])


#: Factor between the decay rates :func:`prove_mission` tries, from the design's down.
PROOF_RATE_TOL = 4.0

#: Bisections of the decay rate between the scan's last infeasible and first feasible
#: rate when only ``e0`` is held (:func:`contain_start`, continuous-curvature paths):
#: then feasibility is monotone in the rate.
PROOF_REFINE = 2

#: The cost of the proof design is minimised at the largest proven decay rate over this
#: factor: at the edge of the feasible set the cost's solve is slow and ends inaccurate
#: (measured on the default route on clothoids: 16-27 s and a cost bound of 8e3 at the
#: edge 0.0031, 2.8 s and 2.5e3 at 0.0019).
COST_RATE_MARGIN = 1.5

#: Largest growth of the closed loop's spectral radius a cost bound may buy in the proof
#: design (measured: 961 against 26 on a 2 m/s clothoid mission, a stiff loop that took
#: three times as long to simulate); beyond it the design without the cost is kept.
GAIN_GROWTH = 10.0
