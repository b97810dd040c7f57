# segments.py - a PDC per reference segment, the whole mission proven in a chain
"""Segment-scheduled tracking designs and their whole-mission proof.

The single design of :mod:`auv_example.sizing` covers the whole reference envelope with
one Lyapunov function, and its proof (:mod:`auv_example.guarantee`) adds every junction
jump to a bound that decays at one worst-case rate.  Here every segment ``k`` of the
reference (an arc or a line of the Dubins path, between two junctions) gets a design of
its own: the TS model of the error on the segment's own range of ``u_d, v_d, r_d``
(:func:`segment_model`: on a Dubins segment flown at constant speed the reference is
constant, so the model's reference premises are pinned and its polytope is much
smaller), a decay rate ``a_k``, its own Lyapunov matrix ``P_k`` and gains.  The gains
switch at the junctions, when the reference does.

The proof is a chain of ellipsoids.  The error enters segment ``k`` inside
``E_k = {c_k + L_k u : |u| <= 1}`` (``e0`` for the first; for the others, the set the
previous segment ended in, shifted by the junction's jump ``Delta``).  The design of
segment ``k`` holds ``E_k`` in ``{V_k <= t_k}`` (:class:`tsfuzzy.EllipsoidContains`, the
S-lemma, exact), with ``{V_k <= 1}`` inside the validity box (:class:`tsfuzzy.RegionContains`)
and ``t_k`` minimised.  Along the segment ``sqrt(V_k)`` decays at ``a_k`` and grows at
most by the reference's residual ``|d|_{P_k}`` (zero on a constant-speed Dubins segment,
integrated as in :func:`~auv_example.guarantee.mission_guarantee`); so the error stays in
``{V_k <= peak_k}`` and ends in ``{V_k <= end_k}``, which with the next jump is
``E_{k+1}``.  Every level is recomputed in numpy from the certified ``P_k``
(:meth:`tsfuzzy.EllipsoidContains.peak`, the exact trust-region maximum), and the
commanded thrust on ``{V_k <= peak_k}`` is bounded by
:func:`~auv_example.guarantee.thrust_bound`.  If every ``peak_k <= 1`` and every thrust
bound within the limits, the error never leaves the validity box and no thruster
saturates on the whole mission, before any simulation.

If ``e0`` or a junction jump alone leaves the box, the chain is refused in numpy before any
solve (every entry set holds that point).  Each segment looks for the decay rate of
:data:`SEGMENT_RATES` whose end level is smallest: a greedy chain, leaving the next segment
the smallest set to hold.  The rates with a design are the smallest ones (the decay
condition only tightens with the rate), so the search starts at the previous segment's
rate, goes down past rates without a design until one has one (the segment is refused if
the slowest has none), then walks up while the end level shrinks, or else down while it
does (a faster decay holds the entry set at a higher level, and may gain less from the
decay than it loses); on the last segment the first rate with a design is kept, its end
level being of no use.  The thrust bound is part of the design: the coupling linear in
the error and the feedback together on ``{V_k <= 1}`` (:class:`tsfuzzy.OutputBound`,
the headroom the segment's feed-forward leaves, less :data:`PRODUCT_SHARE` of it), the
products of errors checked after.

"""

from __future__ import annotations

import functools
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

import tsfuzzy

from .actuators import feedforward_peaks
from .evaluation import ERROR_INDEX
from .guarantee import RESIDUAL_STEPS, thrust_bound
from .reference import Reference, junction_jumps, reference_residual, segment_index
from .tracking import (
    ERROR_STATES,
    SCHEDULING,
    error_model,
    error_tssystem,
    paper_premises,
    thrust_map,
)
from .vehicle import AUVParameters

__all__ = ['SegmentProof', 'prove_segments', 'segment_envelope', 'segment_model',
           'SEGMENT_RATES', 'PRODUCT_SHARE', 'CONSTANT_TOL']

#: Decay rates tried on every segment [1/s], largest first.
SEGMENT_RATES = (0.3, 0.1, 0.05, 0.02, 0.01, 0.005)
#: Share of each segment's thrust headroom left to the products of errors ``ve re``,
#: ``ve ue`` of Eq. (10); the rest bounds the feedback and the coupling linear in the error
#: (:class:`tsfuzzy.OutputBound` on ``{V_k <= 1}``, :func:`~auv_example.tracking.thrust_map`).
PRODUCT_SHARE = 0.25


@dataclass(frozen=True)
class SegmentProof:
    """Result of :func:`prove_segments`.

    Attributes
    ----------
    controllers : list of tsfuzzy.PDCController
        One certified design per segment proven (on :func:`segment_model`); the chain
        stops at the first segment without one.
    rates : ndarray
        Decay rate of every segment proven.
    levels : ndarray
        ``peak_k``: bound on ``V_k = e'P_k e`` over segment ``k`` (at most 1: inside the
        validity box).
    ends : ndarray
        ``end_k``: bound on ``V_k`` at the end of segment ``k``.
    thrust_bounds : ndarray, shape (segments proven, 2)
        Bound on the commanded ``|Fu|`` [N], ``|Fr|`` [N m] over each segment.
    holds : bool
        Every segment proven: the error stays in the validity box and the thrust within
        the limits on the whole mission.
    reason : str
        Why it holds or where the chain stops, in words.
    breakpoints : ndarray
        The reference's segment times: segment ``k`` is flown with ``controllers[k]`` from
        ``breakpoints[k]`` to ``breakpoints[k + 1]``.
    """

    controllers: list
    rates: np.ndarray
    levels: np.ndarray
    ends: np.ndarray
    thrust_bounds: np.ndarray
    holds: bool
    reason: str
    breakpoints: np.ndarray

    def segment_of(self, t) -> np.ndarray:
        """The segment of every time `t` (a junction time belongs to the segment that
        starts there, as in :meth:`~auv_example.reference.Reference.at`)."""
        return segment_index(self.breakpoints, t)

    def lyapunov(self, errors, t) -> np.ndarray:
        """``V_k(e) = e'P_k e`` of the segment of every time: `errors` of shape (N, 6)."""
        errors = np.atleast_2d(np.asarray(errors, dtype=float))
        k = self.segment_of(t)
        P = np.array([c.P for c in self.controllers])[k]
        return np.einsum('ni,nij,nj->n', errors, P, errors)


def segment_envelope(ref: Reference, k: int, npoints: int = 201, pad: float = 1e-6) -> dict:
    """Range of ``u_d``, ``v_d``, ``r_d`` over segment `k` of `ref` (ends included).

    Sampled at `npoints` times, widened by ``pad (1 + |value|)`` on each side (so that a
    constant reference, as on a Dubins segment at constant speed, gives an interval).

    Parameters
    ----------
    ref : Reference
    k : int
        Segment index (``0 <= k < len(ref.breakpoints) - 1``).
    npoints : int
        Samples over the segment.
    pad : float
        Relative widening (0: the sampled range itself).

    Returns
    -------
    dict
        ``{name: (lo, hi)}``.

    Examples
    --------
    >>> from auv_example.dubins import plan
    >>> from auv_example.reference import reference
    >>> ref = reference(plan(np.array([[0.0, 0, 0], [200.0, 100, 0]]), [50.0]), 5.0)
    >>> env = segment_envelope(ref, 0)
    >>> lo, hi = env['r_d']
    >>> bool(hi - lo < 1e-5), round(0.5 * (lo + hi), 4)
    (True, 0.1)
    """
    if not 0 <= k < len(ref.breakpoints) - 1:
        raise ValueError(f"segment {k} is not a segment of the reference (0 to "
                         f"{len(ref.breakpoints) - 2})")
    t = np.linspace(ref.breakpoints[k], ref.breakpoints[k + 1], npoints)
    d = ref.at(t, segment=k)
    out = {}
    for s in SCHEDULING:
        lo, hi = float(np.min(d[s.name])), float(np.max(d[s.name]))
        out[s.name] = (lo - pad * (1 + abs(lo)), hi + pad * (1 + abs(hi)))
    return out


def segment_model(ref: Reference, k: int, params: AUVParameters,
                  box: dict) -> tsfuzzy.TSSystem:
    """The TS model of the tracking error on segment `k`: the error `box`, the segment's
    own reference range (:func:`segment_envelope`).

    Where the reference is constant on the segment (an arc or a line flown at constant
    speed: its sampled range within :data:`CONSTANT_TOL` relative), its values are put
    into the error dynamics of Eq. (12): the premises are the paper's less the pinned
    ``r_d``, 16 rules, exact for that reference.  Otherwise the model is
    :func:`~auv_example.tracking.error_tssystem` on the segment's envelope (32 rules).

    Parameters
    ----------
    ref : Reference
    k : int
    params : AUVParameters
    box : dict
        Bounds of ``re``, ``ue``, ``psie``.

    Returns
    -------
    tsfuzzy.TSSystem

    Examples
    --------
    >>> from auv_example.dubins import plan
    >>> from auv_example.reference import reference
    >>> from auv_example.tracking import PAPER_ERROR_BOX
    >>> ref = reference(plan(np.array([[0.0, 0, 0], [200.0, 100, 0]]), [50.0]), 5.0)
    >>> segment_model(ref, 0, AUVParameters(), PAPER_ERROR_BOX).nrules
    16
    """
    raw = segment_envelope(ref, k, pad=0.0)
    constant = all(hi - lo <= CONSTANT_TOL * (1 + abs(lo)) for lo, hi in raw.values())
    env = segment_envelope(ref, k)
    key = lambda d: tuple(sorted((n, tuple(map(float, b))) for n, b in d.items()))  # noqa: E731
    return _model(params, key(box), key(env),
                  tuple(0.5 * (lo + hi) for lo, hi in raw.values()) if constant else None)


#: Relative width below which a segment's reference is taken as constant.
CONSTANT_TOL = 1e-9


@functools.lru_cache(maxsize=32)
def _model(params: AUVParameters, box: tuple, envelope: tuple,
           constant: tuple | None) -> tsfuzzy.TSSystem:
    """The segment's model, kept per parameters, box and envelope (the segments of one
    curvature share it)."""
    if constant is None:
        return error_tssystem(params, dict(box), dict(envelope))
    F, B = error_model(params)
    values = dict(zip(SCHEDULING, constant, strict=True))
    premises = [z for z in (z.subs(values) for z in paper_premises()) if z.free_symbols]
    return tsfuzzy.tssys(F.subs(values), B, ERROR_STATES, ['Fu_bar', 'Fr_bar'],
                         {**dict(box), **dict(envelope)}, premises=premises,
                         scheduling=SCHEDULING, name='auv_error_segment')


def prove_segments(ref: Reference, params: AUVParameters, e0, box: dict,
                   rates: Sequence[float] = SEGMENT_RATES, relaxation: str = 'auto',
                   log=None) -> SegmentProof:
    """A design per segment of `ref` proving the whole mission from `e0` (module docstring).

    Parameters
    ----------
    ref : Reference
        The mission's reference.
    params : AUVParameters
        The vehicle (its thrust limits bound the commanded thrust).
    e0 : array_like, shape (6,)
        Initial error.
    box : dict
        The validity box: bounds of ``re``, ``ue``, ``psie``, symmetric about 0.
    rates : sequence of float
        Decay rates tried on every segment.
    relaxation : str
        As for :func:`tsfuzzy.pdc`.
    log : callable, optional
        Called with one line per segment.

    Returns
    -------
    SegmentProof

    Examples
    --------
    A leg of 60 m radius (three segments: arc, line, arc) at 2 m/s, from a 0.5 m offset:

    >>> from auv_example.dubins import plan
    >>> from auv_example.reference import reference
    >>> ref = reference(plan(np.array([[0.0, 0, 0], [60.0, 60, 90]]), [60.0]), 2.0)
    >>> box = {'re': (-0.3, 0.3), 'ue': (-1.0, 1.0), 'psie': (-0.6, 0.6)}
    >>> proof = prove_segments(ref, AUVParameters(), [0.5, 0, 0, 0, 0, 0], box,
    ...                        rates=(0.02, 0.05))
    >>> proof.holds, len(proof.controllers), bool(np.all(proof.levels <= 1))
    (True, 3, True)
    """
    e0 = np.asarray(e0, dtype=float)
    if e0.shape != (6,):
        raise ValueError(f"e0 must have the 6 entries (xe, ye, psie, ue, ve, re), got shape "
                         f"{e0.shape}")
    for name in ERROR_INDEX:
        if name not in box or not box[name][0] < 0 < box[name][1]:
            raise ValueError(f"box must bound {name} on both sides of 0, got "
                             f"{box.get(name)!r}")
    durations = np.diff(ref.breakpoints)
    jumps = junction_jumps(ref)
    far = _outside(e0, jumps, box)
    if far:      # every set the chain must hold contains that point: no solve can help
        return SegmentProof([], np.empty(0), np.empty(0), np.empty(0), np.empty((0, 2)),
                            False, far, np.asarray(ref.breakpoints, dtype=float))
    ff = feedforward_peaks(ref)
    limits = np.array([params.Fu_max, params.Fr_max])
    center, shape = e0, np.zeros((6, 0))
    grid, start = sorted(float(a) for a in rates), 0
    found: list = []
    reason = ""
    for k, T in enumerate(durations):
        ts = segment_model(ref, k, params, box)
        env = segment_envelope(ref, k, pad=0.0)
        mid = ref.breakpoints[k] + T / RESIDUAL_STEPS * (np.arange(RESIDUAL_STEPS) + 0.5)
        residual = reference_residual(ref, mid, k)
        room = limits - ff[k]
        if np.any(room <= 0):
            reason = f"segment {k}: the feed-forward alone leaves no thrust to the feedback"
            break
        C, D = thrust_map(params, env)
        # Fu's row depends on (v_d, r_d), Fr's on (u_d, v_d): each row bounded over its own
        # distinct vertices (one where the reference is constant)
        outputs = [tsfuzzy.OutputBound(np.unique(C[:, [i]], axis=0), D[[i]],
                                       (1.0 - PRODUCT_SHARE) * room[i], np.zeros(6), 1.0)
                   for i in range(2)]

        attempt = functools.partial(_rate_attempt, (ts, center, shape, box, residual, T,
                                                    relaxation, outputs), env, ff[k], params,
                                    limits)
        best, refusals = _rate_search(attempt, grid, start, last=k == len(durations) - 1)
        if best is None:
            reason = (f"segment {k} ({ref.breakpoints[k]:.4g} to {ref.breakpoints[k + 1]:.4g}"
                      f" s) has no design holding the error it may enter with (decay rates "
                      + "; ".join(refusals) + ")")
            break
        found.append(best)
        start = grid.index(best[0])
        if log is not None:
            log(f"      segment {k}: decay rate {best[0]:g}, V_k up to {best[2]:.3g}, "
                f"{best[3]:.3g} at its end")
        if k < len(jumps):
            a, ctrl, _, end, _ = best
            w, V = np.linalg.eigh(np.linalg.inv(ctrl.P))
            center, shape = jumps[k], V * np.sqrt(np.maximum(w, 0.0) * end)
    holds = len(found) == len(durations)
    if holds:
        reason = (f"one design per reference segment: every one of the {len(durations)} "
                  "segments holds the error it may enter with inside the validity box, the "
                  f"thrust within the limits (largest V_k {max(f[2] for f in found):.3g} of "
                  "1)")
    return SegmentProof([f[1] for f in found], np.array([f[0] for f in found]),
                        np.array([f[2] for f in found]), np.array([f[3] for f in found]),
                        np.array([f[4] for f in found]).reshape(-1, 2), holds, reason,
                        np.asarray(ref.breakpoints, dtype=float))


def _rate_attempt(step: tuple, env: dict, feedforward, params: AUVParameters, limits,
                  a: float):
    """Segment design at decay rate `a` (`step` the other arguments of :func:`_segment_step`),
    its thrust bounded within `limits` (``Fu_max``, ``Fr_max``): ``(a, ctrl, peak, end,
    thrust)`` or the reason it fails."""
    ts, *rest = step
    out = _segment_step(ts, a, *rest)
    if isinstance(out, str):
        return out
    ctrl, peak, end = out
    thrust = thrust_bound(ctrl, env, feedforward, params, peak)
    if np.any(thrust > limits):
        return f"thrust up to {thrust[0]:.4g} N, {thrust[1]:.4g} N m"
    return a, ctrl, peak, end, thrust


def _rate_search(attempt, grid: list, start: int, last: bool) -> tuple:
    """The greedy choice of one segment's decay rate: ``(best, refusals)``.

    `attempt(a)` returns ``(a, ctrl, peak, end, thrust)`` or the reason rate ``a`` fails.
    The feasible rates are a prefix of the ascending `grid` (the decay condition only
    tightens with the rate), so the search starts at `grid[start]` (the previous segment's
    rate), goes down past rates that fail until one does not, then walks towards the
    smaller end level: up while it shrinks, else down while it shrinks (only down if it
    came down past failures).  On the `last` segment the end level is of no use: the first
    rate that holds is taken.
    """
    refusals: list = []

    def tried(i: int):
        out = attempt(grid[i])
        if isinstance(out, str):
            refusals.append(f"{grid[i]:g}: {out}")
            return None
        return out

    i = start
    best = tried(i)
    while best is None and i > 0:        # the rates above a failure fail too
        i -= 1
        best = tried(i)
    if best is None or last:
        return best, refusals
    for step in (-1,) if i < start else (1, -1):
        j, moved = i + step, False
        while 0 <= j < len(grid):
            out = tried(j)
            if out is None or out[3] >= best[3]:
                break
            best, moved, j = out, True, j + step
        if moved:
            break
    return best, refusals


def _outside(e0: np.ndarray, jumps: np.ndarray, box: dict) -> str:
    """Where ``e0`` or a junction jump alone leaves the validity box (numpy), or "".

    The entry set of segment ``k + 1`` holds the jump itself (the end set of segment ``k``
    is a level set of ``V_k``, so it holds the origin); a level set inside the box cannot
    hold a point outside it."""
    for j, x in enumerate([e0, *jumps]):
        for name, i in ERROR_INDEX.items():
            lo, hi = box[name]
            if not lo < x[i] < hi:
                what = "e0" if j == 0 else f"the jump at junction {j}"
                return (f"{what} alone leaves the validity box (|{name}| {abs(x[i]):.3g} "
                        f"against {min(-lo, hi):.3g}): no level set inside it holds it")
    return ""


def _segment_step(ts, a: float, center, shape, box: dict, residual, T: float,
                  relaxation: str, outputs: list):
    """One segment at decay rate `a`: ``(ctrl, peak, end)`` or the reason it fails."""
    held = tsfuzzy.EllipsoidContains(center, shape)
    try:
        ctrl = tsfuzzy.pdc(ts, tsfuzzy.DecayRate(a), tsfuzzy.RegionContains(
            np.zeros(6), 1.0, box), held, *outputs, relaxation=relaxation, hints=False)
    except (tsfuzzy.InfeasibleError, tsfuzzy.CertificateError) as err:
        return "proven infeasible" if isinstance(err, tsfuzzy.InfeasibleError) else \
            "undecided"
    start = held.peak(ctrl.P)          # numpy, from the certified P
    if start > 1.0:
        return f"the entry set reaches V = {start:.4g}"
    # sqrt(V) decays at a and grows by |d|_P (midpoint rule, as mission_guarantee)
    dt = T / len(residual)
    size = np.sqrt(np.maximum(np.einsum('ni,ij,nj->n', residual, ctrl.P, residual), 0.0))
    rho = peak = float(np.sqrt(max(start, 0.0)))
    for step in dt * np.exp(-0.5 * a * dt) * size:
        rho = rho * np.exp(-a * dt) + step
        peak = max(peak, rho)
    if peak ** 2 > 1.0:
        return f"the reference's residual takes V to {peak ** 2:.4g}"
    return ctrl, peak ** 2, rho ** 2
