# guarantee.py - what a design proves about a whole mission, junctions included
"""The a-priori guarantee of a tracking design over a whole mission.

Between junctions the certified design makes ``V = e'Pe`` decay,
``V(t) <= V(t_j) exp(-2 alpha (t - t_j))``, as long as the error stays in
the certified region ``{V <= c}`` (inside the validity box, where the TS
model is exact).  At a junction the reference jumps (Remark 2) while the
vehicle's state does not, so the error jumps by a vector that depends on the
reference only (:func:`auv_example.reference.junction_jumps`):
``e+ = e- + Delta_j``.  In the norm of ``P`` (``|x|_P = sqrt(x'Px)``) the
triangle inequality gives, from ``rho_0 = |e0|_P``,

    rho_{j+1} = rho_j exp(-alpha T_j) + |Delta_{j+1}|_P ,

a bound on ``sqrt(V)`` at the start of every segment (``T_j`` its duration).
Where the reference is not exactly a trajectory of the vehicle (a slowdown,
a steady reference on a clothoid: :func:`~auv_example.reference.reference_residual`)
the error obeys ``edot = F e + B uc + d(t)``, so ``d sqrt(V)/dt <= -alpha sqrt(V)
+ |d|_P`` and the integral of ``|d|_P``, weighted by the decay, is added along
every segment (midpoint rule, :data:`RESIDUAL_STEPS` steps); the largest
bound within each segment is kept.  If every bound is within ``c`` the error
provably never leaves the region on the whole mission: the guarantee holds
*a priori*, junctions included.  On a continuous-curvature path with the
dynamic reference nothing jumps and ``d = 0``: the proof is ``V(e0) <= c``
and the thrust bound.

The level ``c`` is the smaller of the certified region's (the box) and the
input bound's.  On it the commanded thrusts of Eq. (10) are bounded
(:attr:`MissionGuarantee.thrust_bound`): the feed-forward's peak, the products of
errors ``ve re``, ``ve ue`` (``c max|eig(P^-1/2 S P^-1/2)|``), and the part linear in
the error, bounded either apart (``|Fu_bar|, |Fr_bar| <= mu`` plus the linear coupling,
``sqrt(c a'P^-1 a)`` at the envelope's vertices) or together (the feedback and the
linear coupling as one output of every gain, :func:`~auv_example.tracking.thrust_map`,
``OutputBound.bound``), whichever is smaller; the a-priori verdict asks them to be
within the actuator limits.

"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

import tsfuzzy

from .actuators import feedforward_peaks
from .reference import Reference, junction_jumps, reference_residual
from .tracking import thrust_map
from .vehicle import AUVParameters

__all__ = ['MissionGuarantee', 'mission_guarantee', 'thrust_bound', 'RESIDUAL_STEPS']

#: Steps per segment of the integral of the reference's residual (midpoint rule).
RESIDUAL_STEPS = 200


@dataclass(frozen=True)
class MissionGuarantee:
    """Result of :func:`mission_guarantee`.

    Attributes
    ----------
    level : float
        ``c``: the smaller of the certified region's and the input bound's level.
    segment_bounds : ndarray
        Bound on ``V`` over every segment (from its start, after its junction's jump,
        with the reference's residual).
    thrust_bound : ndarray
        Bound on the commanded ``|Fu|`` [N], ``|Fr|`` [N m] while ``V <= c``.
    holds : bool
        Every segment bound within ``c`` and the thrust bound within the limits.
    reason : str
        Why it holds or fails, in words.
    final_position_bound : float
        Bound on the position error ``sqrt(xe^2 + ye^2)`` [m] at the end of the mission:
        ``rho`` at the end of the last segment times the largest position extent of the
        level set ``{V <= 1}``, ``sqrt(max eig of P^-1's position block)``.  A bound only
        where `holds` (then V never leaves the certified region); it says whether the
        certified decay is fast enough for the mission's length.
    """

    level: float
    segment_bounds: np.ndarray
    thrust_bound: np.ndarray
    holds: bool
    reason: str
    final_position_bound: float = float('nan')


def mission_guarantee(ctrl: tsfuzzy.PDCController, ref: Reference, e0,
                      params: AUVParameters, input_level: float,
                      mu) -> MissionGuarantee:
    """Whether the design proves, before any simulation, the whole mission from `e0`.

    Parameters
    ----------
    ctrl : tsfuzzy.PDCController
        The certified design (its ``ts`` holds the validity box).
    ref : Reference
        The mission's reference.
    e0 : array_like
        Initial error.
    params : AUVParameters
        The vehicle (masses and actuator limits).
    input_level : float
        Lyapunov level on which the input bound `mu` was certified.
    mu : array_like
        Bounds of the virtual inputs (m/s^2, rad/s^2).

    Returns
    -------
    MissionGuarantee
    """
    region = tsfuzzy.certified_region(ctrl)
    level = float(min(region.level, input_level))
    norm = lambda x: float(np.sqrt(max(ctrl.lyapunov(x), 0.0)))  # noqa: E731
    durations = np.diff(ref.breakpoints)
    jumps = junction_jumps(ref)
    rho, peaks = norm(e0), []
    for j, T in enumerate(durations):
        if j > 0:
            rho += norm(jumps[j - 1])
        peak = rho
        if T > 0:   # the residual of the reference, integrated with the decay
            dt = T / RESIDUAL_STEPS
            mid = ref.breakpoints[j] + dt * (np.arange(RESIDUAL_STEPS) + 0.5)
            d = reference_residual(ref, mid, j)
            size = np.sqrt(np.maximum(np.einsum('ni,ij,nj->n', d, ctrl.P, d), 0.0))
            for step in dt * np.exp(-0.5 * ctrl.alpha * dt) * size:
                rho = rho * np.exp(-ctrl.alpha * dt) + step
                peak = max(peak, rho)
        peaks.append(peak)
    bounds = np.square(peaks)
    Pinv = np.linalg.inv(ctrl.P)
    final = float(rho * np.sqrt(np.linalg.eigvalsh(Pinv[:2, :2]).max()))
    thrust = thrust_bound(ctrl, ref.envelope(), feedforward_peaks(ref).max(axis=0), params,
                          level, mu)
    p = params
    limits = np.array([p.Fu_max, p.Fr_max])
    worst = int(np.argmax(bounds))
    if bounds[worst] > level:
        where = "from the start" if worst == 0 else f"after junction {worst}"
        reason = (f"V may reach {bounds[worst]:.4g} {where}, above the certified level "
                  f"{level:.4g}")
        holds = False
    elif np.any(thrust > limits):
        reason = (f"on the certified level set the commanded thrust may reach "
                  f"{thrust[0]:.4g} N, {thrust[1]:.4g} N m (limits {limits[0]:.4g}, "
                  f"{limits[1]:.4g})")
        holds = False
    else:
        reason = (f"V stays below the certified level {level:.4g} from e0 and after every "
                  f"junction (largest bound {bounds[worst]:.4g}), the thrust within the "
                  f"limits; the position error ends within {final:.3g} m")
        holds = True
    return MissionGuarantee(level, bounds, thrust, holds, reason, final)


def thrust_bound(ctrl: tsfuzzy.PDCController, envelope: dict, feedforward, params: AUVParameters,
                 level: float, mu=None) -> np.ndarray:
    """Bound on the commanded ``|Fu|`` [N], ``|Fr|`` [N m] of Eq. (10) while ``V <= level``.

    The feed-forward's peak, the products of errors ``ve re``, ``ve ue``
    (``level max|eig(P^-1/2 S P^-1/2)|``) and the part linear in the error, bounded
    apart (``|Fu_bar|, |Fr_bar| <= mu`` plus the linear coupling at the vertices of the
    `envelope`) or together (one output of every gain, ``OutputBound.bound``), the
    smaller of the two.

    Parameters
    ----------
    ctrl : tsfuzzy.PDCController
        The design (``ctrl.P`` the Lyapunov matrix).
    envelope : dict
        Bounds of ``u_d``, ``v_d``, ``r_d``.
    feedforward : array_like, shape (2,)
        Peak ``|Fu_d|``, ``|Fr_d|`` of the reference.
    params : AUVParameters
    level : float
        The Lyapunov level.
    mu : array_like, shape (2,), optional
        Bounds of the virtual inputs on that level (default: computed, the peak of every
        gain's input on the level set).

    Returns
    -------
    ndarray, shape (2,)

    Examples
    --------
    >>> from auv_example.tracking import PAPER_ENVELOPE, error_tssystem
    >>> ts = error_tssystem(error_box={'re': (-0.3, 0.3), 'ue': (-1.0, 1.0),
    ...                                'psie': (-0.6, 0.6)})
    >>> ctrl = tsfuzzy.pdc(ts, tsfuzzy.DecayRate(0.05))
    >>> peak = thrust_bound(ctrl, PAPER_ENVELOPE, [100.0, 10.0], AUVParameters(), 1e-4)
    >>> peak.shape, bool(np.all(peak > [100.0, 10.0]))
    ((2,), True)
    """
    p = params
    n = ctrl.P.shape[0]
    if mu is None:
        mu = tsfuzzy.OutputBound(np.zeros((2, n)), np.eye(2), 1.0, np.zeros(n),
                                 level).bound(ctrl)
    Pinv = np.linalg.inv(ctrl.P)
    products = np.array([p.m22 * _product_bound(ctrl.P, level, 4, 5),
                         abs(p.m11 - p.m22) * _product_bound(ctrl.P, level, 4, 3)])
    linear = [_linear_bound(Pinv, level, 4, 5, 'r_d', envelope),
              _linear_bound(Pinv, level, 4, 3, 'u_d', envelope)]
    apart = np.array([p.m11 * mu[0] + p.m22 * linear[0],
                      p.m33 * mu[1] + abs(p.m11 - p.m22) * linear[1]])
    C, D = thrust_map(p, envelope)
    together = tsfuzzy.OutputBound(C, D, 1.0, np.zeros(n), level).bound(ctrl)
    return np.asarray(feedforward, dtype=float) + products + np.minimum(apart, together)


def _product_bound(P: np.ndarray, level: float, i: int, j: int) -> float:
    """Largest ``|x_i x_j|`` over ``x'Px <= level``: ``level * max|eig(P^-1/2 S P^-1/2)|``
    (``S`` the symmetric matrix of ``x_i x_j``)."""
    n = P.shape[0]
    w, V = np.linalg.eigh(P)
    half = V @ np.diag(w ** -0.5) @ V.T
    S = np.zeros((n, n))
    S[i, j] = S[j, i] = 0.5
    return level * float(np.max(np.abs(np.linalg.eigvalsh(half @ S @ half))))


def _linear_bound(Pinv: np.ndarray, level: float, i: int, j: int, sched: str,
                  env: dict) -> float:
    """Largest ``|d x_i + v_d x_j|`` over ``x'Px <= level`` (``Pinv = P^-1``) and the
    envelope of the scheduling ``d`` (`sched`) and ``v_d``: the coupling terms of Eq. (10)
    linear in the error (``i`` the sway error, ``j`` the yaw-rate or surge error);
    ``sqrt(level a'P^-1 a)``, largest at a vertex of the envelope (convex in ``a``)."""
    n = Pinv.shape[0]
    out = 0.0
    for d in env[sched]:
        for vd in env['v_d']:
            a = np.zeros(n)
            a[i] += d
            a[j] += vd
            out = max(out, float(np.sqrt(level * a @ Pinv @ a)))
    return out
