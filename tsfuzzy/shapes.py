# shapes.py - membership-shape-dependent relaxations
"""A relaxation that uses the model's own memberships: cells of the validity box, and in
each cell a polytope of weights that encloses every weight vector the cell can produce.

Shape-independent relaxations (:mod:`tsfuzzy.relaxations`) require the
double sum ``sum_km w_k w_m T_km`` to be negative for every weight vector of
the simplex; the model produces only some of them.  Here the validity box of
the states the memberships depend on is cut into cells; in each cell the
weights are enclosed in the convex hull of a few weight vectors ``W_a``, and
with ``w = sum_a l_a W_a`` (``l`` convex) the double sum becomes
``sum_ab l_a l_b T'_ab``, ``T'_ab = sum_km W_ak W_bm T_km``, relaxed pairwise:
``T'_aa < 0``, ``T'_ab + T'_ba <= 0``.  Every state of the box lies in a
cell, so the conditions hold wherever the model does.

The enclosures:

* premises (sector memberships): each premise's range over the cell
  (:func:`tsfuzzy.expression_range`, the rigour of the premise bounds) gives
  an interval of its membership; the weights are multi-affine in the
  memberships, so they lie in the convex hull of their values at the
  corners of those intervals (``2^q`` vectors);
* memberships of one's own (``weights=``, with a ``domain``): each weight's
  range over the cell (:func:`tsfuzzy.function_range`); the polytope is
  that box of weights cut by ``sum_k w_k = 1``.

One cell per state reproduces the pairwise relaxation (the corners are the
rules themselves); halving the cells never loses a feasible point
(a cell's polytope lies in its parent's, and the pairwise conditions on
convex combinations of vertices follow from those on the vertices), and
the conditions tend to the exact double sum over the model's weights.

References: Sala & Ariño, IEEE TFS 16(5), 2008 (shape information); Lam &
Narimani, IEEE TFS 18(1), 2010 (staircase membership bounds on cells);
Kruszewski, Sala, Guerra & Ariño, IEEE TFS 17(3), 2009 (triangulation).

"""

from __future__ import annotations

import itertools
from collections.abc import Callable

import numpy as np

from .analysis import validity_box
from .premise import expression_range, function_range
from .relaxations import MODEL_RELAXATIONS, pairwise

__all__ = ['membership_dependent', 'MembershipDependent', 'weight_polytopes']

#: Largest number of cells (the product over the partitioned states) accepted.
MAX_CELLS = 4096


def weight_polytopes(ts, cells: int = 2) -> list:
    """The vertices of a polytope of weights per cell of the validity box.

    Parameters
    ----------
    ts : TSSystem
        A model with premises, or with memberships of one's own and a domain.
    cells : int
        Cells per state of the validity box.

    Returns
    -------
    list of ndarray, shape (V, r)
        One array of weight vectors per cell; every weight vector the cell
        produces lies in their convex hull.

    Examples
    --------
    >>> import numpy as np, tsfuzzy
    >>> ts = tsfuzzy.TSSystem.from_vertices(-np.ones((2, 1, 1)), np.ones((1, 1)),
    ...                                     [tsfuzzy.Premise('x0', bounds=(-1, 1))],
    ...                                     domain={'x0': (-1, 1)})
    >>> [W.round(3).tolist() for W in weight_polytopes(ts, cells=2)]
    [[[0.5, 0.5], [1.0, 0.0]], [[0.0, 1.0], [0.5, 0.5]]]
    """
    if isinstance(cells, bool) or not isinstance(cells, (int, np.integer)) or cells < 1:
        raise ValueError(f"membership_dependent: cells must be a positive integer, got {cells!r}")
    if ts.domain is None:
        raise ValueError("membership_dependent needs the model's domain (the box its cells "
                         "partition): build it with from_sympy/tssys, or give "
                         "from_vertices(..., domain={state: (lo, hi)})")
    if ts.scheduling and any(s in set(ts.scheduling) for p in ts.premises for s in p.symbols):
        raise ValueError("membership_dependent: premises depend on scheduling signals, which "
                         "the domain does not bound")
    box = validity_box(ts)
    if not box:
        raise ValueError("membership_dependent: the domain bounds none of the states the "
                         "memberships depend on")
    names = list(box)
    ncells = cells ** len(names)
    if ncells > MAX_CELLS:
        raise ValueError(f"membership_dependent: {cells} cells on each of {len(names)} states "
                         f"make {ncells} cells (at most {MAX_CELLS}); use fewer cells")
    edges = [np.linspace(*box[name], cells + 1) for name in names]
    out = []
    for idx in itertools.product(range(cells), repeat=len(names)):
        cell = {name: (float(e[i]), float(e[i + 1]))
                for name, e, i in zip(names, edges, idx, strict=True)}
        out.append(_user_polytope(ts, cell) if ts.user_weights else _premise_polytope(ts, cell))
    return out


class MembershipDependent:
    """A membership-shape-dependent relaxation of one model; see :func:`membership_dependent`.

    Examples
    --------
    >>> import numpy as np, tsfuzzy
    >>> ts = tsfuzzy.TSSystem.from_vertices(-np.ones((2, 1, 1)), np.ones((1, 1)),
    ...                                     [tsfuzzy.Premise('x0', bounds=(-1, 1))],
    ...                                     domain={'x0': (-1, 1)})
    >>> relax = MembershipDependent(ts, 3)
    >>> relax.__name__, len(relax.polytopes)
    ('membership_dependent(3)', 3)
    """

    def __init__(self, ts, cells: int = 2) -> None:
        self.polytopes = weight_polytopes(ts, cells)
        self.cells = int(cells)
        self.nrules = ts.nrules
        self.__name__ = f"membership_dependent({self.cells})"

    def __call__(self, T: Callable, r: int, overlap: np.ndarray) -> list:
        if r != self.nrules:
            raise ValueError(f"{self.__name__} was built for a model of {self.nrules} rules, "
                             f"not {r}")
        cache: dict = {}

        def block(k, m):
            if (k, m) not in cache:
                cache[(k, m)] = T(k, m)
            return cache[(k, m)]

        out = []
        for c, W in enumerate(self.polytopes):
            def Tc(a, b, W=W):
                terms = [(W[a, k] * W[b, m], k, m) for k in range(r) for m in range(r)
                         if W[a, k] * W[b, m] > 0]
                (c0, k0, m0), rest = terms[0], terms[1:]
                return sum((c * block(k, m) for c, k, m in rest), c0 * block(k0, m0))
            out += [(f"cell {c}: {name}", M, strict)
                    for name, M, strict in pairwise(Tc, len(W), np.ones((len(W),) * 2, bool))]
        return out

    def __repr__(self) -> str:
        return self.__name__


def membership_dependent(ts, cells: int = 2) -> MembershipDependent:
    """A relaxation that uses the model's memberships over cells of its validity box.

    See :mod:`tsfuzzy.shapes`: in each of ``cells`` intervals per state of
    the validity box, the weights are enclosed in a polytope and the double
    sum is relaxed over its vertices.  ``cells=1`` is the pairwise
    relaxation; doubling the cells never loses feasibility.

    Parameters
    ----------
    ts : TSSystem
        The model whose memberships are used (premises, or ``weights=`` with
        a domain); the relaxation is valid for this model only.
    cells : int
        Cells per state of the validity box.

    Returns
    -------
    MembershipDependent
        A relaxation, usable wherever one is (``pdc``, ``is_feasible``,
        ``is_stable``).

    Examples
    --------
    Gains designed for each rule alone (LQR): the pairwise conditions are
    proven infeasible, the membership-dependent ones certify the loop.

    >>> import numpy as np, control, tsfuzzy
    >>> rng = np.random.default_rng(23)
    >>> A, B = rng.normal(scale=1.5, size=(2, 2, 2)), rng.normal(size=(2, 2, 1))
    >>> ts = tsfuzzy.TSSystem.from_vertices(A, B, [tsfuzzy.Premise('x0', bounds=(-1, 1))],
    ...                                     domain={'x0': (-1, 1)})
    >>> F = np.array([control.lqr(A[k], B[k], np.eye(2), np.eye(1))[0] for k in range(2)])
    >>> tsfuzzy.is_stable(ts, F, relaxation='pairwise')
    False
    >>> tsfuzzy.is_stable(ts, F, relaxation=membership_dependent(ts, cells=8))
    True

    By name, with two cells per state (as in the methods of a feasibility map):

    >>> tsfuzzy.resolve_relaxation('membership_dependent', ts)[0]
    'membership_dependent(2)'
    """
    return MembershipDependent(ts, cells)


MODEL_RELAXATIONS['membership_dependent'] = membership_dependent


def _premise_polytope(ts, cell: dict) -> np.ndarray:
    """Weights at the corners of the premises' membership intervals over the cell."""
    intervals = []
    for p in ts.premises:
        lo, hi = p.bounds
        zlo, zhi = expression_range(p.expr, {s: cell[str(s)] for s in p.symbols
                                              if str(s) in cell}, name=p.name) \
            if all(str(s) in cell for s in p.symbols) else (lo, hi)
        a = min(max((zlo - lo) / (hi - lo), 0.0), 1.0)
        b = min(max((zhi - lo) / (hi - lo), 0.0), 1.0)
        intervals.append(sorted({a, b}))
    corners = []
    for mu in itertools.product(*intervals):
        w = np.ones(1)
        for m in mu:
            w = np.kron(w, [1.0 - m, m])
        corners.append(w)
    return np.unique(np.round(np.array(corners), 15), axis=0)


def _user_polytope(ts, cell: dict) -> np.ndarray:
    """The box of the user's weights over the cell, cut by sum w = 1: its vertices."""
    names = [str(s) for s in ts.states]
    missing = [n for n in names if n not in cell]
    if missing or ts.scheduling:
        raise ValueError("membership_dependent: memberships of one's own are bounded over the "
                         f"whole state box: the domain must bound every state (it lacks "
                         f"{missing}) and the model have no scheduling signals")
    lo = np.array([cell[n][0] for n in names], dtype=float)
    hi = np.array([cell[n][1] for n in names], dtype=float)
    r = ts.nrules
    bounds = np.array([function_range(lambda pts, k=k: ts.weights(pts)[:, k], lo, hi,
                                      f"w_{k}", names) for k in range(r)])
    wlo, whi = np.clip(bounds[:, 0], 0.0, 1.0), np.clip(bounds[:, 1], 0.0, 1.0)
    verts = []
    for free in range(r):               # a vertex: every weight but one at a bound
        others = [k for k in range(r) if k != free]
        for ends in itertools.product((0, 1), repeat=r - 1):
            w = np.empty(r)
            for k, e in zip(others, ends, strict=True):
                w[k] = whi[k] if e else wlo[k]
            w[free] = 1.0 - w[others].sum()
            if wlo[free] - 1e-12 <= w[free] <= whi[free] + 1e-12:
                verts.append(np.clip(w, 0.0, 1.0))
    if not verts:
        raise ValueError(f"membership_dependent: the weights' bounds on the cell {cell} leave "
                         "no weight vector summing to 1 (are the memberships convex?)")
    return np.unique(np.round(np.array(verts), 15), axis=0)
