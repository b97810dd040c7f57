# analysis.py - what a TS-PDC guarantee covers
"""What the certificate of a PDC design actually covers.

A TS model is exact only inside the box where its premises were bounded, so
an LMI certificate proves stability only for trajectories that stay in that
box.  This module computes

* :func:`certified_region` -- the largest Lyapunov level set
  ``{x : x'Px <= c}`` inside the validity box: trajectories starting there
  stay there (V decreases) and get the guarantee;
* :func:`validity_report` -- for a simulated trajectory, the premise use over
  time, the first exit from the box or from the certified region, and V(t)
  against its decay bound.

The search for the largest feasible domain, :func:`tsfuzzy.feasibility_envelope`,
is an entry point of :mod:`tsfuzzy.synthesis`.

"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from ._doc import PENDULUM_EXAMPLE, insert_at_examples

__all__ = ['CertifiedRegion', 'certified_region', 'validity_box', 'validity_report',
           'ValidityReport']


@dataclass(frozen=True)
class CertifiedRegion:
    """The level set ``{x : x'Px <= level}`` inside the validity box.

    Attributes
    ----------
    P : ndarray
        Lyapunov matrix.
    level : float
        ``c``; infinite when no state is bounded.
    semi_axes : ndarray
        Lengths of the ellipsoid's semi-axes (``sqrt(c / eig(P))``).
    axes : ndarray
        Their directions (columns).
    binding : str or None
        The state whose bound the ellipsoid touches first.
    limits : dict
        ``{state: largest level allowed by that state's bounds}``.

    Examples
    --------
    >>> region = CertifiedRegion(np.eye(2), 1.0, np.ones(2), np.eye(2), 'x0', {'x0': 1.0})
    >>> region.contains(np.array([[0.5, 0.5], [1.0, 1.0]])).tolist()
    [True, False]
    """

    P: np.ndarray
    level: float
    semi_axes: np.ndarray
    axes: np.ndarray
    binding: str | None
    limits: dict

    def contains(self, x) -> np.ndarray | bool:
        """True for points inside the region (vectorised over rows of `x`)."""
        x = np.asarray(x, dtype=float)
        inside = np.einsum('...i,ij,...j->...', x, self.P, x) <= self.level
        return bool(inside) if x.ndim == 1 else inside

    @property
    def extents(self) -> np.ndarray:
        """Largest ``|x_i|`` over the region, per state: ``sqrt(level (P^-1)_ii)``."""
        return np.sqrt(self.level * np.diag(np.linalg.inv(self.P)))

    def __repr__(self) -> str:
        return (f"CertifiedRegion(level={self.level:.6g}, binding={self.binding}, "
                f"per-state extents |x_i| <= {np.round(self.extents, 6).tolist()}, "
                f"principal semi-axes={np.round(self.semi_axes, 6).tolist()})")


@insert_at_examples(PENDULUM_EXAMPLE, before=False)
def certified_region(ctrl, box: dict | None = None) -> CertifiedRegion:
    """Largest Lyapunov level set of a PDC design inside its validity box.

    For a box ``lo_i <= x_i <= hi_i`` with ``lo_i < 0 < hi_i`` the ellipsoid
    ``x'Px <= c`` (centred at the origin, so symmetric) touches the face
    ``|x_i| = b_i``, ``b_i = min(-lo_i, hi_i)``, when ``c = b_i^2 / (P^-1)_ii``;
    the region's level is the smallest of these (exact).  Only the states
    the premises depend on limit it by default: the model is exact whatever
    the other states do, so a bound the domain gives them is not part of the
    validity box (give `box` to impose it).  With memberships of one's own
    (``weights=``) every bounded state of the domain limits it.

    Parameters
    ----------
    ctrl : PDCController
        The design; ``ctrl.ts`` must come from :meth:`TSSystem.from_sympy`
        (or give `box`).
    box : dict, optional
        ``{state name: (lo, hi)}``; default the bounds of the model's domain on
        the states its premises depend on.

    Returns
    -------
    CertifiedRegion

    Raises
    ------
    ValueError
        If the origin is not inside the box.

    Examples
    --------
    >>> region = certified_region(tsfuzzy.pdc(ts, tsfuzzy.DecayRate(0.5)))
    >>> region.binding, region.contains([0.0, 0.0])
    ('x1', True)

    """
    if np.ndim(ctrl.P) != 2:
        raise ValueError("certified_region: a fuzzy Lyapunov design's level sets are not "
                         "ellipsoids; use tsfuzzy.lyapunov_region(ctrl)")
    Xinv = np.linalg.inv(ctrl.P)
    limits = {}
    for i, name, lo, hi in ctrl.ts.state_bounds(validity_box(ctrl.ts) if box is None else box):
        if not lo <= 0 <= hi:
            raise ValueError(f"the origin must lie inside the bounds of {name}, "
                             f"got ({lo}, {hi})")
        limits[name] = min(-lo, hi) ** 2 / Xinv[i, i]
    binding = min(limits, key=limits.get) if limits else None
    level = limits[binding] if limits else np.inf
    w, V = np.linalg.eigh(ctrl.P)
    return CertifiedRegion(ctrl.P, float(level), np.sqrt(level / w), V, binding, limits)


def validity_box(ts) -> dict:
    """The bounds of the domain on the states where the TS model's exactness needs them.

    The states the premises depend on (with memberships of one's own,
    ``weights=``, every bounded state of the domain).

    Parameters
    ----------
    ts : TSSystem

    Returns
    -------
    dict
        ``{state name: (lo, hi)}``.

    Examples
    --------
    >>> import sympy as sp, tsfuzzy
    >>> x, y = sp.symbols('x y')
    >>> ts = tsfuzzy.tssys(sp.Matrix([[sp.cos(x), 0], [0, -1]]), sp.Matrix([[1], [1]]),
    ...                    [x, y], ['u'], {x: (-1, 1), y: (-0.1, 0.1)})
    >>> validity_box(ts)
    {'x': (-1.0, 1.0)}
    """
    if ts.domain is None:
        raise ValueError("this model has no domain; give box={state: (lo, hi)}")
    used = {str(s) for p in ts.premises for s in p.symbols}
    return {name: (lo, hi) for _, name, lo, hi in ts.state_bounds()
            if ts.user_weights or name in used}


@dataclass(frozen=True)
class ValidityReport:
    """Validity of a simulated trajectory (see :func:`validity_report`).

    Attributes
    ----------
    premise_use : ndarray, shape (N, q)
        ``|z - centre| / half_width``; at most 1 means the TS model is exact.
    max_premise_use : float
    left_box_at : float or None
        First time a premise left its bounds.
    left_region_at : float or None
        First time the state left the certified region.
    lyapunov : ndarray, shape (N,)
        ``V(t) = x'Px``.
    decay_bound : ndarray, shape (N,)
        ``V(t0) exp(-2 alpha (t - t0))``, restarted at every breakpoint.
    decay_respected : bool
        V stays below the bound (relative tolerance 1e-6) on every segment.

    Examples
    --------
    See :func:`validity_report`.
    """

    premise_use: np.ndarray
    max_premise_use: float
    left_box_at: float | None
    left_region_at: float | None
    lyapunov: np.ndarray
    decay_bound: np.ndarray
    decay_respected: bool

    def __repr__(self) -> str:
        return (f"ValidityReport({len(self.lyapunov)} samples, max_premise_use="
                f"{self.max_premise_use:.4g}, left_box_at={self.left_box_at}, "
                f"left_region_at={self.left_region_at}, decay_respected="
                f"{self.decay_respected})")


def validity_report(ctrl, timepts, x, s=None, breakpoints: Sequence[float] = (),
                    region: CertifiedRegion | None = None) -> ValidityReport:
    """Premise use, first exits and V(t) along a trajectory.

    Parameters
    ----------
    ctrl : PDCController
    timepts : array_like, shape (N,)
    x : array_like, shape (N, n) or control.TimeResponseData
        States (rows), or a response whose ``states`` are used.
    s : array_like, shape (N, ns), optional
        Scheduling signals.
    breakpoints : sequence of float
        Times where the state may jump (the decay bound restarts there).
    region : CertifiedRegion, optional
        Default :func:`certified_region` of `ctrl` (when the model has a
        domain).

    Returns
    -------
    ValidityReport

    Examples
    --------
    >>> import sympy as sp, tsfuzzy
    >>> x1, x2 = sp.symbols('x1 x2')
    >>> A = sp.Matrix([[0, 1], [9.81 * sp.sin(x1) / x1, -0.5]])
    >>> ts = tsfuzzy.tssys(A, sp.Matrix([[0], [1]]), [x1, x2], ['u'], {x1: (-1, 1)})
    >>> ctrl = tsfuzzy.pdc(ts, tsfuzzy.DecayRate(0.5))
    >>> resp = tsfuzzy.simulate_pdc(ts, ctrl, np.linspace(0, 5, 51), [0.1, 0.0])
    >>> rep = validity_report(ctrl, resp.time, resp)
    >>> rep.left_box_at is None, rep.decay_respected
    (True, True)

    """
    if hasattr(x, 'states'):
        x = np.asarray(x.states).T
    timepts, x = np.asarray(timepts, dtype=float), np.asarray(x, dtype=float)
    ts = ctrl.ts
    z = ts.premise_values(x, s)
    centre = np.array([p.centre for p in ts.premises])
    half = np.array([p.half_width for p in ts.premises])
    use = np.abs(z - centre) / half
    out_box = np.flatnonzero(np.any(use > 1 + 1e-9, axis=1))
    if region is None and ts.domain is not None:
        region = certified_region(ctrl)
    out_region = np.flatnonzero(~region.contains(x)) if region is not None else []
    V = ctrl.lyapunov(x)
    bound = np.empty_like(V)
    cuts = np.searchsorted(timepts, [b for b in breakpoints if timepts[0] < b < timepts[-1]])
    ok = True
    for a, b in zip(np.concatenate([[0], cuts]), np.concatenate([cuts, [V.size]]), strict=True):
        if b <= a:
            continue
        bound[a:b] = V[a] * np.exp(-2 * ctrl.alpha * (timepts[a:b] - timepts[a]))
        ok &= bool(np.all(V[a:b] <= bound[a:b] * (1 + 1e-6) + 1e-12 * V[a]))
    return ValidityReport(
        use, float(np.max(use)) if use.size else 0.0,
        float(timepts[out_box[0]]) if len(out_box) else None,
        float(timepts[out_region[0]]) if len(out_region) else None, V, bound, ok)
