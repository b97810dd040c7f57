# reference.py - reference states and thrusts along a Dubins path (Eqs. 3-7)
"""Feasible reference trajectories for the AUV along a planned path.

Along a path with curvature ``kappa`` followed at speed ``v_ref`` the steady
reference of Sec. 2.3 is

    r_d   = kappa v_ref
    u_d   = v_ref d22 / sqrt(d22^2 + (m11 r_d)^2)            (Eq. 5)
    v_d   = -(m11 / d22) u_d r_d                              (sway steady state)
    psi_d = theta_d - atan2(v_d, u_d)                         (Eq. 3)
    Fu_d  = -m22 v_d r_d + d11 u_d                            (Eq. 6)
    Fr_d  = -(m11 - m22) u_d v_d + d33 r_d

With a time-varying speed (Remark 1, Eq. 7) ``m11 vdot_ref`` and
``m33 rdot_d`` are added to the thrusts.  Within a segment everything is
smooth; at arc/line junctions r_d, v_d and psi_d jump (Remark 2), and
:attr:`Reference.breakpoints` lists those times.

On a continuous-curvature path (:func:`auv_example.dubins.cc_plan`) the reference
can instead be an exact trajectory of the vehicle (``sway="dynamic"``):
with the drift angle ``beta = atan2(v_d, u_d)`` and ``theta_d`` the path
heading, the sway equation along the path at constant speed ``V`` is

    beta' = -(m11 theta_d' + d22 tan beta) / (m22 - m11),   theta_d' = kappa V

(stable when ``m22 > m11``, with time constant ``(m22 - m11) / d22``), and

    u_d = V cos beta,  v_d = V sin beta,  psi_d = theta_d - beta,
    r_d = theta_d' - beta',
    Fu_d = m11 u_d' - m22 v_d r_d + d11 u_d,
    Fr_d = m33 r_d' - (m11 - m22) u_d v_d + d33 r_d.

The vehicle then follows the reference exactly under the feed-forward alone, so
the error dynamics of Eq. (10) hold with no residual and nothing jumps; with
the steady reference the sway never quite settles when ``kappa`` varies.

The jumps grow with the speed (``v_d`` and the heading offset as
``v_ref^2 kappa``, ``r_d`` as ``v_ref kappa``).  :func:`junction_slowdown`
gives a path speed that slows down around every junction where the
curvature changes, which shrinks them; it is this project's remedy, not the
paper's (which flies at constant speed), and keeps the planned path exactly.

"""

from __future__ import annotations

import bisect
import functools
import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from scipy.integrate import solve_ivp

from .vehicle import AUVParameters

__all__ = ['Reference', 'reference', 'steady_reference', 'dynamic_reference',
           'junction_slowdown', 'junction_jumps', 'reference_residual', 'segment_index']

REFERENCE_STATES = ('x_d', 'y_d', 'psi_d', 'u_d', 'v_d', 'r_d')


def steady_reference(kappa, v, params: AUVParameters, vdot=0.0, eq7: bool = False):
    """Steady reference velocities, heading offset and thrusts (Eqs. 5-7).

    Parameters
    ----------
    kappa : array_like
        Path curvature (+ left).
    v : array_like
        Path speed ``v_ref``.
    params : AUVParameters
    vdot : array_like
        Derivative of the speed (Eq. 7 only).
    eq7 : bool
        Add ``m11 vdot`` and ``m33 kappa vdot`` to the thrusts (Remark 1).

    Returns
    -------
    dict of ndarray
        ``u_d, v_d, r_d, offset`` (``psi_d = theta_d - offset``) and
        ``Fu_d, Fr_d``.

    Examples
    --------
    >>> ref = steady_reference(0.0, 5.0, AUVParameters())
    >>> float(ref['u_d']), float(ref['Fu_d'])
    (5.0, 350.0)

    """
    p = params
    kappa, v, vdot = (np.asarray(a, dtype=float) for a in (kappa, v, vdot))
    r_d = kappa * v
    u_d = v * p.d22 / np.sqrt(p.d22 ** 2 + (p.m11 * r_d) ** 2)
    v_d = -(p.m11 / p.d22) * u_d * r_d
    Fu_d = -p.m22 * v_d * r_d + p.d11 * u_d
    Fr_d = -(p.m11 - p.m22) * u_d * v_d + p.d33 * r_d
    if eq7:
        Fu_d = Fu_d + p.m11 * vdot
        Fr_d = Fr_d + p.m33 * kappa * vdot
    return dict(u_d=u_d, v_d=v_d, r_d=r_d, offset=np.arctan2(v_d, u_d), Fu_d=Fu_d, Fr_d=Fr_d)


@dataclass
class Reference:
    """Reference trajectory along a planned path.

    Attributes
    ----------
    path : DubinsPlan or DubinsPath
        The planned path.
    params : AUVParameters
    v_ref : float or callable
        Path speed (constant, or a function of time).
    duration : float
        Time to travel the whole path.
    breakpoints : ndarray
        Start times of the segments and the end time: the reference is
        smooth between consecutive breakpoints.
    eq7 : bool
        Whether the thrusts include the Eq. (7) terms.
    sway : str
        ``"steady"`` (Eqs. 3-7) or ``"dynamic"`` (the exact trajectory of a
        continuous-curvature path, see the module docstring).
    """

    path: object
    params: AUVParameters
    v_ref: float | Callable
    duration: float
    breakpoints: np.ndarray
    eq7: bool = False
    _s_of_t: Callable | None = None
    sway: str = 'steady'

    def arclength(self, t) -> np.ndarray:
        """Arc length travelled at times `t`."""
        t = np.clip(np.asarray(t, dtype=float), 0.0, self.duration)
        return self.v_ref * t if self._s_of_t is None else self._s_of_t(t)

    def speed(self, t) -> tuple[np.ndarray, np.ndarray]:
        """Path speed and its derivative at times `t`."""
        t = np.asarray(t, dtype=float)
        if self._s_of_t is None:
            return np.full(t.shape, float(self.v_ref)), np.zeros(t.shape)
        h = 1e-5 * max(self.duration, 1.0)
        v = np.asarray(self.v_ref(t), dtype=float)
        return v, (np.asarray(self.v_ref(t + h)) - np.asarray(self.v_ref(t - h))) / (2 * h)

    def at(self, t, segment: int | None = None) -> dict[str, np.ndarray]:
        """Reference at times `t` (vectorised).

        Parameters
        ----------
        t : float or array_like
            Times in ``[0, duration]``.
        segment : int, optional
            Evaluate with this segment (a junction time then belongs to the
            given side); by default the segment containing each time.

        Returns
        -------
        dict
            ``x_d, y_d, psi_d, u_d, v_d, r_d, Fu_d, Fr_d, theta_d, kappa, s``.
        """
        segs = self.path.segments
        starts = self._starts
        if np.ndim(t) == 0:
            return self._at_point(float(t), segment)
        t = np.asarray(t, dtype=float)
        s = self.arclength(t)
        # the segment is found from the junction times, so that a time on a breakpoint
        # belongs to the segment that starts there (arc length s = v t may round below)
        idx = np.full(t.shape, segment) if segment is not None else \
            segment_index(self.breakpoints, t)
        pose = np.empty(t.shape + (3,))
        kappa, rate, beta = np.empty(t.shape), np.empty(t.shape), np.empty(t.shape)
        for j in np.unique(idx):
            sel = idx == j
            pose[sel] = segs[j].pose(s[sel] - starts[j])
            kappa[sel] = segs[j].curvature(s[sel] - starts[j])
            rate[sel] = segs[j].rate
            if self.sway == 'dynamic':
                beta[sel] = self._beta[j](t[sel])
        v, vdot = self.speed(t)
        ref = dynamic_reference(kappa, rate, beta, v, self.params) if self.sway == 'dynamic' \
            else steady_reference(kappa, v, self.params, vdot, self.eq7)
        return dict(x_d=pose[..., 0], y_d=pose[..., 1], theta_d=pose[..., 2],
                    psi_d=pose[..., 2] - ref['offset'], u_d=ref['u_d'], v_d=ref['v_d'],
                    r_d=ref['r_d'], Fu_d=ref['Fu_d'], Fr_d=ref['Fr_d'], kappa=kappa, s=s)

    def _at_point(self, t: float, segment: int | None) -> dict[str, float]:
        """Scalar fast path of :meth:`at`: plain floats, the same values."""
        segs = self.path.segments
        s = self.v_ref * min(max(t, 0.0), self.duration) if self._s_of_t is None else \
            float(self._s_of_t(min(max(t, 0.0), self.duration)))
        j = segment if segment is not None else \
            min(max(bisect.bisect_right(self.breakpoints, t) - 1, 0), len(segs) - 1)
        seg = segs[j]
        ds = s - self._starts[j]
        if seg.rate == 0.0:           # an arc or a line: the pose in closed form
            x0, y0, th0 = seg.start
            k = seg.kappa
            th = th0 + k * ds
            if k == 0.0:
                x, y = x0 + ds * math.cos(th0), y0 + ds * math.sin(th0)
            else:
                x = x0 + (math.sin(th) - math.sin(th0)) / k
                y = y0 - (math.cos(th) - math.cos(th0)) / k
        else:
            x, y, th = (float(v) for v in seg.pose(ds))
            k = float(seg.curvature(ds))
        if self.sway == 'dynamic':
            t = min(max(t, self.breakpoints[j]), self.breakpoints[j + 1])
            ref = _floats(dynamic_reference(k, seg.rate, float(self._beta[j](t)), self.v_ref,
                                            self.params))
        elif self._s_of_t is None and seg.rate == 0.0:
            ref = self._steady[j]                # floats already (__post_init__)
        else:
            v, vdot = self.speed(t)
            ref = _floats(steady_reference(k, v, self.params, vdot, self.eq7))
        return dict(x_d=x, y_d=y, theta_d=th, psi_d=th - ref['offset'], u_d=ref['u_d'],
                    v_d=ref['v_d'], r_d=ref['r_d'], Fu_d=ref['Fu_d'], Fr_d=ref['Fr_d'],
                    kappa=k, s=s)

    def __post_init__(self) -> None:
        segs = self.path.segments
        self._starts = np.concatenate([[0.0], np.cumsum([g.length for g in segs])])
        if self._s_of_t is None:
            self._steady = [_floats(steady_reference(g.kappa, self.v_ref, self.params))
                            for g in segs]
        if self.sway == 'dynamic':
            self._beta = _drift_angle(segs, float(self.v_ref), self.params, self.breakpoints)

    def states(self, t) -> np.ndarray:
        """Reference states ``(x_d, y_d, psi_d, u_d, v_d, r_d)``, shape (6, N)."""
        ref = self.at(t)
        return np.array([ref[k] for k in REFERENCE_STATES])

    def thrusts(self, t) -> np.ndarray:
        """Reference thrusts ``(Fu_d, Fr_d)``, shape (2, N)."""
        ref = self.at(t)
        return np.array([ref['Fu_d'], ref['Fr_d']])

    def envelope(self, npoints: int = 2001) -> dict[str, tuple[float, float]]:
        """Min and max of ``u_d, v_d, r_d`` over the mission (scheduling bounds).

        Every segment is evaluated on both sides of its junctions, so the
        extremes of piecewise-constant profiles are exact.
        """
        values = {k: [] for k in ('u_d', 'v_d', 'r_d')}
        for j in range(len(self.path.segments)):
            t = np.linspace(self.breakpoints[j], self.breakpoints[j + 1],
                            max(2, npoints // len(self.path.segments)))
            ref = self.at(t, segment=j)
            for k in values:
                values[k].append(ref[k])
        return {k: (float(np.min(np.concatenate(v))), float(np.max(np.concatenate(v))))
                for k, v in values.items()}


def junction_slowdown(path, v_ref: float, factor: float, ramp: float) -> Callable:
    """Path speed slowing to ``factor v_ref`` at every junction where the curvature changes.

    Along the arc length ``s`` the speed is

        v(s) = v_ref (1 - (1 - factor) max_j cos^2(pi |s - s_j| / (2 ramp)))

    over ``|s - s_j| < ramp`` around every such junction ``s_j`` and ``v_ref``
    elsewhere: continuous with a continuous derivative at each dip (where two
    dips overlap the slower one is kept), never below ``factor v_ref``.  The
    path itself is unchanged.  The reference (:func:`reference` with
    ``eq7=True``) then adds ``m11 vdot`` and ``m33 kappa vdot`` to the thrusts
    (Remark 1); the sway follows the slower speed quasi-statically, as in the
    paper's Remark 1, so the ramp should be long against the sway time
    constant ``m22 / d22``.

    Parameters
    ----------
    path : DubinsPlan or DubinsPath
        Planned path.
    v_ref : float
        Cruise speed [m/s].
    factor : float
        Speed at the junctions as a share of `v_ref`, in (0, 1] (1: constant speed).
    ramp : float
        Arc length over which the speed changes on each side of a junction [m].

    Returns
    -------
    callable
        ``v(t)``, vectorised, for :func:`reference`; times before 0 and after the
        end of the path take the speed at the ends.

    Examples
    --------
    >>> from auv_example.dubins import plan
    >>> mission = plan(np.array([[0.0, 0, 0], [200.0, 100, 0]]), [50.0])
    >>> v = junction_slowdown(mission, 5.0, 0.5, 20.0)
    >>> ref = reference(mission, v, eq7=True)
    >>> [round(float(v(tb)), 6) for tb in ref.breakpoints]
    [5.0, 2.5, 2.5, 5.0]

    """
    v_ref, factor, ramp = float(v_ref), float(factor), float(ramp)
    if not (np.isfinite(v_ref) and v_ref > 0):
        raise ValueError(f"v_ref must be a finite positive speed, got {v_ref!r}")
    if not 0 < factor <= 1:
        raise ValueError(f"factor must be in (0, 1], got {factor!r}")
    if not (np.isfinite(ramp) and ramp > 0):
        raise ValueError(f"ramp must be a finite positive length, got {ramp!r}")
    segs = path.segments
    starts = np.cumsum([g.length for g in segs])
    junctions = [s for s, a, b in zip(starts[:-1], segs[:-1], segs[1:], strict=True)
                 if a.kappa != b.kappa]
    return _JunctionSpeed(v_ref, factor, ramp, junctions, float(starts[-1]))


class _JunctionSpeed:
    """The speed of :func:`junction_slowdown` as an object (it pickles, so a reference
    slowed down at its junctions goes to a campaign's worker processes)."""

    def __init__(self, v_ref: float, factor: float, ramp: float, junctions: list,
                 length: float) -> None:
        self.v_ref, self.factor, self.ramp, self.junctions = v_ref, factor, ramp, junctions
        # time along the path by the trapezoidal rule on a grid much finer than the ramps
        n = int(min(2e6, max(20001, 400 * length / ramp)))
        s_grid = np.linspace(0.0, length, n)
        slowness = 1.0 / self.v_of_s(s_grid)
        t_grid = np.concatenate([[0.0], np.cumsum(0.5 * np.diff(s_grid)
                                                  * (slowness[1:] + slowness[:-1]))])
        self.s_of_t = _Hermite(t_grid, s_grid, 1.0 / slowness)

    def v_of_s(self, s):
        """The speed at arc lengths `s`."""
        ramp, dips = self.ramp, 1.0 - self.factor
        if np.ndim(s) == 0:          # one point (the simulation's): plain floats
            dip = max((math.cos(0.5 * math.pi * min(abs(s - sj) / ramp, 1.0)) ** 2
                       for sj in self.junctions), default=0.0)
            return self.v_ref * (1.0 - dips * dip)
        dip = np.zeros(np.shape(s))
        for sj in self.junctions:
            x = np.minimum(np.abs(s - sj) / ramp, 1.0)
            dip = np.maximum(dip, np.cos(0.5 * np.pi * x) ** 2)
        return self.v_ref * (1.0 - dips * dip)

    def __call__(self, t):
        s = self.s_of_t(t)
        return self.v_of_s(float(s) if np.ndim(s) == 0 else s)


def _floats(ref: dict) -> dict[str, float]:
    """A reference point's values as plain floats."""
    return {key: float(v) for key, v in ref.items()}


class _Hermite:
    """The cubic Hermite interpolant of ``y`` with slopes ``dy`` at the nodes ``x``, as an
    object (it pickles); constant beyond the ends, as ``np.interp`` is.

    Continuous with a continuous derivative (``dy`` at the nodes), so that a time-varying
    speed read through it is smooth for the simulation's integrator: a piecewise linear
    ``s(t)`` gives a speed that kinks at every node, and an integrator at the default
    tolerance then steps from node to node (measured on the default mission slowed to
    half speed at the junctions: 89 349 right-hand-side evaluations against 4726 at
    constant speed).

    Examples
    --------
    ``t^2`` from its values and slopes at 0 and 1 (a cubic reproduces it):

    >>> f = _Hermite(np.array([0.0, 1.0]), np.array([0.0, 1.0]), np.array([0.0, 2.0]))
    >>> float(f(0.5)), f(np.array([-1.0, 0.5, 2.0])).tolist()
    (0.25, [0.0, 0.25, 1.0])
    """

    def __init__(self, x: np.ndarray, y: np.ndarray, dy: np.ndarray) -> None:
        self.x, self.y, self.dy = (np.asarray(a, dtype=float) for a in (x, y, dy))

    def __call__(self, t):
        x, y, dy = self.x, self.y, self.dy
        if isinstance(t, float) or np.ndim(t) == 0:   # the simulation's one point: floats
            t = float(t)
            if t <= x.item(0) or t >= x.item(-1):
                return y.item(0) if t <= x.item(0) else y.item(-1)
            i = min(bisect.bisect_right(x, t) - 1, len(x) - 2)
            x0, h = x.item(i), x.item(i + 1) - x.item(i)
            y0, y1, d0, d1 = y.item(i), y.item(i + 1), dy.item(i), dy.item(i + 1)
        else:
            t = np.asarray(t, dtype=float)
            i = np.clip(np.searchsorted(x, t, side='right') - 1, 0, len(x) - 2)
            x0, h = x[i], x[i + 1] - x[i]
            y0, y1, d0, d1 = y[i], y[i + 1], dy[i], dy[i + 1]
            t = np.clip(t, x[0], x[-1])
        u = (t - x0) / h
        return (y0 + u * (u * (3.0 - 2.0 * u)) * (y1 - y0)
                + h * u * (1.0 - u) * ((1.0 - u) * d0 - u * d1))


def reference(path, v_ref: float | Callable, params: AUVParameters | None = None,
              eq7: bool = False, sway: str = 'steady') -> Reference:
    """Reference trajectory at speed `v_ref` along `path` (Eqs. 3-7).

    Parameters
    ----------
    path : DubinsPlan or DubinsPath
        Planned path.
    v_ref : float or callable
        Constant path speed [m/s], or a function ``v_ref(t)`` (> 0).
    params : AUVParameters, optional
    eq7 : bool
        Include the Eq. (7) acceleration terms in the thrusts (only matters
        for a time-varying speed).
    sway : {"steady", "dynamic"}
        ``"dynamic"``: the exact trajectory of the vehicle along a path of
        continuous curvature at constant speed (module docstring).

    Returns
    -------
    Reference

    Raises
    ------
    ValueError
        For a non-positive speed or an empty path; for ``sway="dynamic"``
        with a curvature that jumps, a time-varying speed, or a vehicle
        whose sway drift is unstable along the path (``m22 <= m11``).

    Examples
    --------
    >>> from auv_example.dubins import shortest_path
    >>> ref = reference(shortest_path((0, 0, 0), (100, 0, 0), 10.0), 5.0)
    >>> ref.duration, float(ref.at(10.0)['x_d'])
    (20.0, 50.0)

    """
    params = AUVParameters() if params is None else params
    if sway not in ('steady', 'dynamic'):
        raise ValueError(f"sway must be 'steady' or 'dynamic', got {sway!r}")
    if sway == 'dynamic':
        _check_dynamic(path, v_ref, params)
    starts = np.concatenate([[0.0], np.cumsum([g.length for g in path.segments])])
    if callable(v_ref):
        # arc length by adaptive integration; invert for the junction times
        total = starts[-1]
        # the step is bounded so that no change of speed is stepped over (an adaptive
        # step grows on a constant stretch and can miss a slowdown entirely)
        v0 = float(v_ref(0.0))
        if not np.isfinite(v0) or v0 <= 0:
            raise ValueError(f"v_ref(0) must be a finite positive speed, got {v0!r}")
        def arrived(t, s):
            return s[0] - total
        arrived.terminal = True
        sol = solve_ivp(lambda t, s: [float(v_ref(t))], (0.0, 1e7), [0.0], dense_output=True,
                        events=arrived, rtol=1e-10, atol=1e-10,
                        max_step=total / v0 / 2000)
        if sol.t_events[0].size == 0 or float(np.min(v_ref(sol.t))) <= 0:
            raise ValueError("v_ref(t) must stay positive until the end of the path")
        duration = float(sol.t_events[0][0])
        grid = np.linspace(0.0, duration, 20001)
        s_grid = sol.sol(grid)[0]
        s_of_t = _Hermite(grid, s_grid, np.asarray(v_ref(grid), dtype=float))
        # the junction times invert s_of_t itself (Newton from the chords' inverse), so
        # that a junction's time is on its segment's start to rounding
        breakpoints = np.interp(starts, s_grid, grid)
        for _ in range(3):
            breakpoints = np.clip(breakpoints - (s_of_t(breakpoints) - starts)
                                  / np.asarray(v_ref(breakpoints), dtype=float), 0.0, duration)
        breakpoints[0], breakpoints[-1] = 0.0, duration
    else:
        v = float(v_ref)
        if not np.isfinite(v) or v <= 0:
            raise ValueError(f"v_ref must be a finite positive speed, got {v_ref!r}")
        duration = float(starts[-1] / v)
        breakpoints = starts / v
        s_of_t = None
    if duration <= 0:
        raise ValueError("the path has zero length: nothing to track")
    return Reference(path, params, v_ref, duration, breakpoints, eq7, s_of_t, sway)


#: Reference quantities whose jump is the error's jump, and their error index.
_JUMPING = (('psi_d', 2), ('u_d', 3), ('v_d', 4), ('r_d', 5))


def segment_index(breakpoints, t) -> np.ndarray:
    """The segment of every time `t` given the segment times `breakpoints` (starts and the
    end): a junction time belongs to the segment that starts there, as in
    :meth:`Reference.at`.

    Examples
    --------
    >>> segment_index([0.0, 10.0, 25.0], [0.0, 9.9, 10.0, 25.0]).tolist()
    [0, 0, 1, 1]
    """
    t = np.asarray(t, dtype=float)
    return np.clip(np.searchsorted(breakpoints, t, side='right') - 1, 0, len(breakpoints) - 2)


def junction_jumps(ref: Reference) -> np.ndarray:
    """Jump ``e+ - e-`` of the tracking error at every junction, shape (junctions, 6).

    The vehicle's state is continuous, so the error jumps by minus the jump
    of the reference: ``psie`` (wrapped), ``ue``, ``ve``, ``re``; the
    position errors are continuous (the reference position is).

    Examples
    --------
    >>> from auv_example.dubins import plan
    >>> ref = reference(plan(np.array([[0.0, 0, 0], [200.0, 100, 0]]), [50.0]), 5.0)
    >>> junction_jumps(ref).shape
    (2, 6)
    >>> bool(np.all(junction_jumps(ref)[:, :2] == 0))
    True
    """
    out = np.zeros((len(ref.breakpoints) - 2, 6))
    for j, tb in enumerate(ref.breakpoints[1:-1]):
        before, after = ref.at(tb, segment=j), ref.at(tb, segment=j + 1)
        for key, i in _JUMPING:
            out[j, i] = float(before[key]) - float(after[key])
        out[j, 2] = np.mod(out[j, 2] + np.pi, 2 * np.pi) - np.pi
    return out


def reference_residual(ref: Reference, t, segment: int) -> np.ndarray:
    """What the reference leaves out of the error dynamics of Eq. (10), rows ``(N, 6)``.

    The TS model of the error assumes that the reference is a trajectory of
    the vehicle under its feed-forward.  Where it is not, the error obeys
    ``edot = F e + B uc + d(t)`` with

        d = (0, 0, r_d - psi_d', a_u - u_d', (-m11 u_d r_d - d22 v_d) / m22 - v_d',
             a_r - r_d'),

    ``a_u``, ``a_r`` the accelerations the thrusts ``Fu_d``, ``Fr_d`` hold
    beyond Eq. (6) (Eq. 7's terms), derivatives by central differences inside
    the `segment` (``t`` strictly inside it).  It is zero (to rounding) for
    the steady reference at constant speed on arcs and lines and for the
    dynamic one; a slowdown or a steady reference on a clothoid leaves
    some.  The position rows are zero: the reference position moves along
    ``psi_d`` plus the drift angle at ``sqrt(u_d^2 + v_d^2)`` (Eq. 3).

    Examples
    --------
    >>> from auv_example.dubins import plan
    >>> ref = reference(plan(np.array([[0.0, 0, 0], [200.0, 100, 0]]), [50.0]), 5.0)
    >>> bool(np.abs(reference_residual(ref, np.linspace(1.0, 9.0, 5), 0)).max() < 1e-6)
    True
    """
    p = ref.params
    t = np.asarray(t, dtype=float)
    h = 1e-5 * max(float(ref.breakpoints[segment + 1] - ref.breakpoints[segment]), 1e-3)
    now = ref.at(t, segment=segment)
    ahead, behind = ref.at(t + h, segment=segment), ref.at(t - h, segment=segment)

    def rate(key):
        return (ahead[key] - behind[key]) / (2 * h)

    u, v, r = now['u_d'], now['v_d'], now['r_d']
    a_u = (now['Fu_d'] + p.m22 * v * r - p.d11 * u) / p.m11
    a_r = (now['Fr_d'] + (p.m11 - p.m22) * u * v - p.d33 * r) / p.m33
    zero = np.zeros(t.shape)
    return np.stack([zero, zero, r - rate('psi_d'), a_u - rate('u_d'),
                     (-p.m11 * u * r - p.d22 * v) / p.m22 - rate('v_d'), a_r - rate('r_d')],
                    axis=-1)


def dynamic_reference(kappa, rate, beta, v: float, params: AUVParameters) -> dict:
    """Reference of the vehicle that follows a path exactly (``sway="dynamic"``).

    Parameters
    ----------
    kappa, rate : array_like
        Path curvature and its derivative along the arc length.
    beta : array_like
        Drift angle ``atan2(v_d, u_d)`` (from the sway equation, module docstring).
    v : float
        Constant path speed.
    params : AUVParameters

    Returns
    -------
    dict of ndarray
        As :func:`steady_reference`: ``u_d, v_d, r_d, offset, Fu_d, Fr_d``.

    Examples
    --------
    On a circle the drift settles where ``beta' = 0``: the steady reference.

    >>> p, k = AUVParameters(), 0.02
    >>> st = steady_reference(k, 5.0, p)
    >>> dy = dynamic_reference(k, 0.0, st['offset'], 5.0, p)
    >>> bool(np.allclose([dy[q] for q in st], [st[q] for q in st]))
    True
    """
    p = params
    kappa, rate, beta = (np.asarray(a, dtype=float) for a in (kappa, rate, beta))
    gap = p.m22 - p.m11
    dtheta, ddtheta = kappa * v, rate * v * v
    dbeta = -(p.m11 * dtheta + p.d22 * np.tan(beta)) / gap
    ddbeta = -(p.m11 * ddtheta + p.d22 * dbeta / np.cos(beta) ** 2) / gap
    u_d, v_d, r_d = v * np.cos(beta), v * np.sin(beta), dtheta - dbeta
    du_d, dr_d = -v * np.sin(beta) * dbeta, ddtheta - ddbeta
    return dict(u_d=u_d, v_d=v_d, r_d=r_d, offset=beta,
                Fu_d=p.m11 * du_d - p.m22 * v_d * r_d + p.d11 * u_d,
                Fr_d=p.m33 * dr_d - (p.m11 - p.m22) * u_d * v_d + p.d33 * r_d)


def _check_dynamic(path, v_ref, params: AUVParameters) -> None:
    if callable(v_ref):
        raise ValueError("sway='dynamic' needs a constant speed v_ref (the path of "
                         "continuous curvature has no junction to slow down at)")
    if params.m22 <= params.m11:
        raise ValueError(f"sway='dynamic': the drift angle along the path is unstable with "
                         f"m22 = {params.m22:g} <= m11 = {params.m11:g} (time constant "
                         "(m22 - m11) / d22 <= 0); use the steady reference")
    segs = path.segments
    for j, (a, b) in enumerate(zip(segs[:-1], segs[1:], strict=True)):
        ka, kb = float(a.curvature(a.length)), float(b.curvature(0.0))
        if abs(ka - kb) > 1e-9 * max(1.0, abs(ka), abs(kb)):
            raise ValueError(f"sway='dynamic' needs a path of continuous curvature; it jumps "
                             f"from {ka:.4g} to {kb:.4g} 1/m at junction {j + 1} (plan it "
                             "with auv_example.dubins.cc_plan, mission.path = "
                             "\"continuous_curvature\")")


def _drift_angle(segs, v: float, params: AUVParameters, breakpoints) -> list:
    """``beta(t)`` of the sway equation, one cubic Hermite table per segment (values and
    slopes from the equation itself, a step of a twentieth of its time constant), from
    the steady drift at the start (module docstring).  It depends on the path only by
    its curvature profile and on the vehicle only by ``m11, m22, d22``: the tables are
    kept for the last few of those (a robust pre-check builds the reference of 64 corner
    vehicles, 8 distinct drifts)."""
    profile = tuple((float(seg.kappa), float(seg.rate), float(t0), float(t1)) for seg, t0, t1
                    in zip(segs, breakpoints[:-1], breakpoints[1:], strict=True))
    return list(_drift_tables(profile, v, params.m11, params.m22, params.d22))


@functools.lru_cache(maxsize=16)
def _drift_tables(profile: tuple, v: float, m11: float, m22: float, d22: float) -> tuple:
    """:func:`_drift_angle` of a curvature profile ``((kappa, rate, t0, t1), ...)``, from
    the steady drift at the first segment's start curvature."""
    gap = m22 - m11
    beta = float(np.arctan(-m11 * profile[0][0] * v / d22))
    out = []
    for kappa, rate, t0, t1 in profile:

        def slope(t, b, kappa=kappa, rate=rate, t0=t0):
            return -(m11 * (kappa + rate * v * (t - t0)) * v + d22 * np.tan(b)) / gap

        if t1 <= t0:
            out.append(_Hermite(np.array([t0, t0 + 1.0]), np.full(2, beta), np.zeros(2)))
            continue
        # where the drift angle is at rest, DOP853's two error estimates are both 0 and its
        # norm 0/0: the step is then retried shorter, quietly
        with np.errstate(invalid='ignore'):
            sol = solve_ivp(lambda t, b, f=slope: [f(t, b[0])], (t0, t1), [beta],
                            method='DOP853', dense_output=True, rtol=1e-11, atol=1e-13,
                            max_step=max(gap / d22, 1e-3 * (t1 - t0)))
        grid = np.linspace(t0, t1, max(3, int(np.ceil(20 * (t1 - t0) * d22 / gap)) + 1))
        values = sol.sol(grid)[0]
        out.append(_Hermite(grid, values, slope(grid, values)))
        beta = float(values[-1])
    return tuple(out)
