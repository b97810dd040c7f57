# rates.py - the rates of change of the memberships, and where a bound on them holds
"""The memberships' rates ``dw_k/dt`` along a TS model's vector field, and the region
where a Lyapunov function's conditions are proven.

A fuzzy Lyapunov function (:class:`tsfuzzy.FuzzyLyapunov`) is certified
under the assumption ``|dw_k/dt| <= phi_k``.  For a given system (inputs at
zero, or a PDC closed loop) that assumption is a property of the state:
``dw_k/dt = grad w_k(x) . f(x)``.  :func:`lyapunov_region` finds the largest
sublevel set ``{V <= c}`` of the certified function on which the
assumption holds and the model is exact (every premise within its bounds);
there ``V`` decreases along every trajectory, so the set is invariant and
the guarantee is proven, not assumed.

The bounds are computed like the premise bounds (:func:`tsfuzzy.expression_range`:
a dense grid of the box with its corners, local refinement, an independent
random check, a small padding), on the bounding box of the outer ellipsoid
``x' L x <= c`` with ``L`` below every Lyapunov matrix (so ``V >= x' L x``).

"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np
import sympy as sp

from .lyapunov import closed_loop_matrix
from .premise import expression_range, function_range, numeric_function
from .search import bisect

__all__ = ['membership_expressions', 'membership_rates', 'membership_rate_bounds',
           'lyapunov_region', 'LyapunovRegion']


def membership_expressions(ts) -> list:
    """The rule weights ``w_k(x)`` of a TS model as sympy expressions of its states.

    Products of the sector memberships ``(hi - z)/(hi - lo)`` and ``(z -
    lo)/(hi - lo)`` of the premises, in rule order; exact wherever every
    premise lies within its bounds.

    Parameters
    ----------
    ts : TSSystem
        A model with premises (not memberships of one's own, ``weights=``) that
        depend on states only.

    Returns
    -------
    list of sympy.Expr

    Examples
    --------
    >>> import numpy as np, tsfuzzy
    >>> ts = tsfuzzy.TSSystem.from_vertices(-np.ones((2, 1, 1)), np.ones((1, 1)),
    ...                                     [tsfuzzy.Premise('x0', bounds=(-1, 1))])
    >>> membership_expressions(ts)
    [0.5 - 0.5*x0, 0.5*x0 + 0.5]
    """
    if ts.user_weights:
        raise ValueError("membership rates need the memberships as expressions: this model's "
                         "are a callable (weights=); build it from premises")
    sched = [str(s) for p in ts.premises for s in p.symbols if s in set(ts.scheduling)]
    if sched:
        raise ValueError(f"premise(s) depend on the scheduling signal(s) {sorted(set(sched))}, "
                         "whose rates are not known: a bound on dw/dt cannot be computed")
    w = [sp.Integer(1)]
    for p in ts.premises:
        lo, hi = p.bounds
        up = (p.expr - lo) / (hi - lo)
        w = [a * b for a in w for b in (1 - up, up)]
    return [sp.expand(wk) for wk in w]


def membership_rates(ts, gains=None) -> list:
    """``dw_k/dt`` along the model's vector field, as sympy expressions of the states.

    ``f(x) = sum_km w_k w_m (A_k - B_k F_m) x`` with the PDC `gains`, or
    ``sum_k w_k A_k x`` with the inputs at zero; exact wherever the model is.

    Parameters
    ----------
    ts : TSSystem
    gains : ndarray, shape (r, m, n), optional
        PDC gains (None: inputs at zero).

    Returns
    -------
    list of sympy.Expr

    Examples
    --------
    >>> import numpy as np, tsfuzzy
    >>> ts = tsfuzzy.TSSystem.from_vertices(-np.ones((2, 1, 1)), np.ones((1, 1)),
    ...                                     [tsfuzzy.Premise('x0', bounds=(-1, 1))])
    >>> membership_rates(ts)               # x0' = -x0, w_1 = (1 + x0)/2
    [0.5*x0, -0.5*x0]
    """
    w = membership_expressions(ts)
    x = sp.Matrix(ts.states)
    r = ts.nrules
    G = sp.zeros(*ts.A.shape[1:])
    for k in range(r):
        for m in range(r) if gains is not None else (k,):
            weight = w[k] * w[m] if gains is not None else w[k]
            G += weight * sp.Matrix(closed_loop_matrix(ts, gains, k, m))
    f = G * x
    return [sp.expand(sum(sp.diff(wk, xi) * fi for xi, fi in zip(x, f, strict=True)))
            for wk in w]


def membership_rate_bounds(ts, gains=None, box: Mapping | None = None) -> np.ndarray:
    """``max |dw_k/dt|`` over a box of the states, per rule, along the open loop or a PDC
    closed loop.

    Parameters
    ----------
    ts : TSSystem
    gains : ndarray, shape (r, m, n), optional
        PDC gains (None: inputs at zero).
    box : dict, optional
        ``{state: (lo, hi)}`` for every state; default the model's domain.

    Returns
    -------
    ndarray, shape (r,)

    Examples
    --------
    >>> import numpy as np, tsfuzzy
    >>> ts = tsfuzzy.TSSystem.from_vertices(-np.ones((2, 1, 1)), np.ones((1, 1)),
    ...                                     [tsfuzzy.Premise('x0', bounds=(-1, 1))])
    >>> membership_rate_bounds(ts, box={'x0': (-1, 1)}).round(6).tolist()
    [0.5, 0.5]
    """
    if box is None:
        if ts.domain is None:
            raise ValueError("membership_rate_bounds: this model has no domain; give "
                             "box={state: (lo, hi)}")
        box = ts.domain
    by_name = {str(k): v for k, v in box.items()}
    missing = [str(s) for s in ts.states if str(s) not in by_name]
    if missing:
        raise ValueError(f"membership_rate_bounds: the box must bound every state; it lacks "
                         f"{missing}")
    return _rate_maxima(_rate_functions(ts, _loop(ts, gains)), by_name, ts)


@dataclass(frozen=True)
class LyapunovRegion:
    """The region where a Lyapunov function's guarantee is proven: ``{V(x) <= level}``.

    Attributes
    ----------
    level : float
        The level ``c``; every point of ``{V <= c}`` lies in ``box``, where the
        model is exact (every premise within its bounds) and, for a fuzzy
        Lyapunov function, ``|dw_k/dt| <= phi_k``.
    box : dict
        ``{state name: (lo, hi)}``: the bounding box of ``x' L x <= c``.
    binding : str
        What limits the level: ``"premise <name>"``, ``"rate of rule k"`` or
        ``"none"`` (then the level is infinite: the guarantee is global, as for
        a premise that cannot leave its bounds).
    rates : ndarray or None
        ``max |dw_k/dt|`` over ``box`` (None when the family needs no bound).
    phi : ndarray or None
        The family's bounds.
    result : StabilityAnalysis or PDCController
        The analysis or the controller it belongs to.

    Examples
    --------
    >>> import numpy as np, sympy as sp, tsfuzzy
    >>> x1, x2 = sp.symbols('x1 x2')
    >>> w = (1 + sp.sin(x1)) / 2                       # Lee, Park & Joo (2012), example 2
    >>> A = sp.Matrix([[-2, 4], [-1 - 20 * (1 - w), -2]])
    >>> ts = tsfuzzy.tssys(A, sp.zeros(2, 1), [x1, x2], ['u'], {x1: (-sp.pi / 2, sp.pi / 2)})
    >>> res = tsfuzzy.stability_analysis(ts, lyapunov=tsfuzzy.FuzzyLyapunov(1.0))
    >>> region = lyapunov_region(res)
    >>> res.stable, region.binding, bool(np.all(region.rates <= 1.0))
    (True, 'rate of rule 0', True)
    >>> bool(region.contains([0.0, 0.0]))
    True
    """

    level: float
    box: dict
    binding: str
    rates: np.ndarray | None
    phi: np.ndarray | None
    result: object

    def contains(self, x) -> np.ndarray | bool:
        """Whether points (rows) lie in the region ``{V <= level}``."""
        x = np.atleast_2d(np.asarray(x, dtype=float))
        lo = np.array([b[0] for b in self.box.values()])
        hi = np.array([b[1] for b in self.box.values()])
        inside = np.all((x >= lo) & (x <= hi), axis=1)
        V = np.full(x.shape[0], np.inf)
        if np.any(inside):
            V[inside] = self.result.lyapunov(x[inside])
        out = inside & (V <= self.level)
        return bool(out[0]) if out.size == 1 else out

    def __repr__(self) -> str:
        box = ", ".join(f"|{k}| <= {hi:.4g}" for k, (_, hi) in self.box.items())
        rates = "" if self.rates is None else \
            f"; max |dw/dt| {np.round(self.rates, 4).tolist()} <= phi {self.phi.tolist()}"
        return f"<LyapunovRegion V <= {self.level:.4g} within {box}; limited by " \
               f"{self.binding}{rates}>"


def lyapunov_region(result, tol: float = 1e-3) -> LyapunovRegion:
    """The largest sublevel set ``{V <= c}`` of a certified Lyapunov function on which its
    guarantee is proven.

    Inside it the model is exact (every premise within its bounds) and, for a
    continuous-time fuzzy Lyapunov function, ``|dw_k/dt| <= phi_k`` along the
    analysed or designed closed loop (computed from the model's vector field
    and the controller itself); ``V`` decreases there, so the set is
    invariant, and the design's guarantees (decay rate, cost bound, input
    bound) hold for every trajectory that starts in it.

    Parameters
    ----------
    result : StabilityAnalysis or PDCController
        A stable analysis (:func:`tsfuzzy.stability_analysis`) or a
        certified controller (:func:`tsfuzzy.pdc`).
    tol : float
        Relative accuracy of the level (bisection).

    Returns
    -------
    LyapunovRegion

    Raises
    ------
    ValueError
        If the analysis did not prove stability.

    Examples
    --------
    >>> import numpy as np, tsfuzzy
    >>> ts = tsfuzzy.TSSystem.from_vertices(np.array([[[-1.0]], [[-2.0]]]), np.ones((1, 1)),
    ...                                     [tsfuzzy.Premise('x0', bounds=(-1, 1))])
    >>> res = tsfuzzy.stability_analysis(ts)
    >>> region = lyapunov_region(res)
    >>> region.binding, np.round(region.box['x0'], 2).tolist()
    ('premise x0', [-1.0, 1.0])
    """
    controller = hasattr(result, 'control')
    if not controller and not result.stable:
        raise ValueError("lyapunov_region: the analysis did not prove stability "
                         f"(stable={result.stable})")
    ts, family = result.ts, result.family
    fuzzy = family.name != 'quadratic'
    if controller:
        L = np.linalg.inv(family.upper_matrix(result.X)) if fuzzy else result.P
    else:
        L = family.lower_matrix(result.variables) if fuzzy else result.variables['P']
    radii = np.sqrt(np.diag(np.linalg.inv(L)))
    names = [str(s) for s in ts.states]
    needs_rates = fuzzy and not ts.isdtime(strict=True)
    rates = _rate_functions(ts, _loop(ts, None, result) if controller
                            else _loop(ts, result.gains)) if needs_rates else None
    phi = family.phi_for(ts.nrules) if needs_rates else None

    def box_at(c):
        h = np.sqrt(c) * radii
        return {name: (-float(hk), float(hk)) for name, hk in zip(names, h, strict=True)}

    def limit(c) -> str | None:
        """What fails at level c (None: nothing)."""
        box = box_at(c)
        for p in ts.premises:
            lo, hi = expression_range(p.expr, _named(ts, box), name=p.name)
            if lo < p.bounds[0] or hi > p.bounds[1]:
                return f"premise {p.name}"
        if rates is not None:
            over = np.flatnonzero(_rate_maxima(rates, box, ts) > phi)
            if over.size:
                return f"rate of rule {int(over[0])}"
        return None

    hi = 1.0
    while (binding := limit(hi)) is None:
        hi *= 4.0
        if hi > 1e12:               # nothing limits it: the guarantee is global
            return LyapunovRegion(np.inf, {name: (-np.inf, np.inf) for name in names}, "none",
                                  None if rates is None else np.zeros(ts.nrules), phi, result)
    level = bisect(lambda c: limit(c) is None, 0.0, hi, tol * hi)
    if level is None or level <= 0:
        raise ValueError("lyapunov_region: no sublevel set of V satisfies the conditions; "
                         f"{limit(tol * hi)} fails arbitrarily close to the origin")
    while level > 0 and limit(level) is not None:        # the edge itself, conservatively
        level *= 1.0 - tol
    box = box_at(level)
    return LyapunovRegion(float(level), box, binding,
                          None if rates is None else _rate_maxima(rates, box, ts),
                          phi, result)


def _loop(ts, gains=None, ctrl=None):
    """The vector field ``f(points)`` of the open loop, a PDC loop or a controller's."""
    def f(x):
        w = ts.weights(x)
        Ax = np.einsum('nk,kij,nj->ni', w, ts.A, x)
        if ctrl is not None:
            return Ax + np.einsum('nk,kij,nj->ni', w, ts.B, ctrl.control(x))
        if gains is None:
            return Ax
        Bw = np.einsum('nk,kij->nij', w, ts.B)
        Fw = np.einsum('nk,kij->nij', w, gains)
        return Ax - np.einsum('nij,njl,nl->ni', Bw, Fw, x)
    return f


def _rate_functions(ts, field) -> list:
    """``dw_k/dt(points) = grad w_k . f`` for every rule, numerically."""
    w = membership_expressions(ts)
    grads = [[numeric_function(sp.diff(wk, s), ts.states) for s in ts.states] for wk in w]

    def rate(k):
        def g(points):
            f = field(points)
            cols = [np.broadcast_to(d(*points.T), points.shape[:1]) for d in grads[k]]
            return np.sum(np.column_stack(cols) * f, axis=1)
        return g
    return [rate(k) for k in range(len(w))]


def _rate_maxima(rates: list, box: Mapping, ts) -> np.ndarray:
    """``max |rate|`` of each rate function over the box (keyed by state name)."""
    lo = np.array([box[str(s)][0] for s in ts.states], dtype=float)
    hi = np.array([box[str(s)][1] for s in ts.states], dtype=float)
    out = []
    for k, g in enumerate(rates):
        a, b = function_range(g, lo, hi, f"dw_{k}/dt", [str(s) for s in ts.states])
        out.append(max(-a, b))
    return np.array(out)


def _named(ts, box: Mapping) -> dict:
    """A box keyed by the model's state symbols (names or symbols accepted)."""
    by_name = {str(k): v for k, v in box.items()}
    return {s: by_name[str(s)] for s in ts.states if str(s) in by_name}
