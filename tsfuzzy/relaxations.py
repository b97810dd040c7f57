# relaxations.py - from per-pair blocks T_km to LMI constraints
"""Relaxations of the double-sum condition ``sum_km w_k w_m T_km < 0``.

A relaxation is a function ``(T, r, overlap) -> list of (name, M, strict)``
where ``T(k, m)`` returns the pair block, and each returned constraint means
``M < 0`` (strict) or ``M <= 0``.  All of them are sufficient for the double
sum to be negative definite for every convex weight vector.

================ ==================================== ========================
relaxation       conditions                           LMIs (r rules)
================ ==================================== ========================
``single``       ``T_kk < 0``                         r; exact when all B_k
                                                      are equal (Remark 4)
``pairwise``     ``T_kk < 0``, ``T_km + T_mk <= 0``   r + r(r-1)/2
                 (k < m, rules that fire together)
``tuan2001``     ``T_kk < 0``,                        r + r(r-1)
                 ``2/(r-1) T_kk + T_km + T_mk < 0``
                 (k != m)
``polya(d)``     every coefficient of the double      C(r + d + 1, d + 2)
                 sum times ``(sum_k w_k)^d``
                 negative definite
================ ==================================== ========================

``"auto"`` picks ``single`` when B is common and ``pairwise`` otherwise.

With premises the controller cannot measure (:attr:`TSSystem.measured
<tsfuzzy.TSSystem.measured>`), the closed loop is ``sum_v w_v sum_il h_i h_l
T^v_il`` with ``h`` the measured rules' weights, ``v`` the vertices of the
unmeasured premises and ``T^v_il`` the block of rule ``(i, v)`` under gain
``l``: :func:`relax_rules` applies the relaxation to the double sum of each
vertex, which is sufficient whatever the unmeasured weights ``w_v``.

Pair conditions implied by the diagonal ones are dropped: when
``T_km + T_mk = T_kk + T_mm`` identically (as for every pair of rules with
the same B, for the criteria of :mod:`tsfuzzy.criteria`), ``T_kk < 0`` and
``T_mm < 0`` already imply the pair condition (checked exactly on the affine
expressions, not assumed).

``polya(0)`` is ``pairwise``; the feasible sets of ``polya(d)`` are nested in
``d`` and tend to those of the double sum itself (Pólya's theorem).

References: Tanaka & Wang, *Fuzzy Control Systems Design and Analysis*
(2001); Tuan, Apkarian, Narikiyo & Yamamoto, IEEE TFS 9(2), 2001; Sala &
Ariño, *Fuzzy Sets and Systems* 158(24), 2007 (Pólya).

"""

from __future__ import annotations

import itertools
import math
import re
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from ._doc import insert_at_examples

__all__ = ['single', 'pairwise', 'tuan2001', 'polya', 'Polya', 'polya_multi', 'RELAXATIONS',
           'MODEL_RELAXATIONS', 'relax_rules', 'single_is_exact',
           'resolve_relaxation', 'VertexSelection', 'vertex_key', 'vertex_of']


_SIGNATURE_DOC = """    Parameters
    ----------
    T : callable
        ``T(k, m)`` returns the pair block of rules k and m.
    r : int
        Number of rules.
    overlap : ndarray of bool, shape (r, r)
        Which rule pairs can fire together.

    Returns
    -------
    list of (str, matrix, bool)
        Constraints ``(name, M, strict)`` meaning ``M < 0`` or ``M <= 0``.

"""


@insert_at_examples(_SIGNATURE_DOC)
def single(T: Callable, r: int, overlap: np.ndarray) -> list:
    """Diagonal conditions ``T_kk < 0`` only.

    Sufficient for the double sum only when ``B_k`` is common (then
    ``T_km`` does not depend on k's input matrix and the closed loop is the
    single sum ``sum_k w_k (A_k - B F_k)``).

    Examples
    --------
    >>> import numpy as np
    >>> [c[0] for c in single(lambda k, m: -np.eye(1), 2, np.ones((2, 2), bool))]
    ['T[0,0]', 'T[1,1]']

    """
    return [(f"T[{k},{k}]", T(k, k), True) for k in range(r)]


@insert_at_examples(_SIGNATURE_DOC)
def pairwise(T: Callable, r: int, overlap: np.ndarray) -> list:
    """Tanaka & Wang's relaxed conditions: ``T_kk < 0``, ``T_km + T_mk <= 0`` (k < m).

    Pairs whose rules never fire together (``overlap[k, m]`` False) are
    skipped.

    Examples
    --------
    >>> import numpy as np
    >>> T = lambda k, m: -np.eye(1) * (1 + k * m)
    >>> [c[0] for c in pairwise(T, 2, np.ones((2, 2), bool))]
    ['T[0,0]', 'T[1,1]', 'T[0,1]+T[1,0]']

    """
    out = single(T, r, overlap)
    out += [(f"T[{k},{m}]+T[{m},{k}]", S, False)
            for k in range(r) for m in range(k + 1, r)
            if overlap[k, m] and not _implied(S := T(k, m) + T(m, k), T(k, k) + T(m, m))]
    return out


@insert_at_examples(_SIGNATURE_DOC)
def tuan2001(T: Callable, r: int, overlap: np.ndarray) -> list:
    """Tuan et al. (2001): ``T_kk < 0``, ``2/(r-1) T_kk + T_km + T_mk < 0`` (k != m).

    Never more conservative than :func:`pairwise` for ``r >= 2``.

    Examples
    --------
    >>> import numpy as np
    >>> len(tuan2001(lambda k, m: -np.eye(1) * (1 + k * m), 3, np.ones((3, 3), bool)))
    9

    """
    out = single(T, r, overlap)
    if r < 2:
        return out
    c = 2.0 / (r - 1)
    out += [(f"{c:.3g} T[{k},{k}]+T[{k},{m}]+T[{m},{k}]", c * T(k, k) + S, True)
            for k in range(r) for m in range(r)
            if m != k and not _implied(S := T(k, m) + T(m, k), T(k, k) + T(m, m))]
    return out


class Polya:
    """The Pólya relaxation of degree ``d`` (Sala & Ariño 2007); see :func:`polya`.

    Examples
    --------
    >>> Polya(2).__name__, Polya(2).d
    ('polya(2)', 2)
    """

    def __init__(self, d: int) -> None:
        if isinstance(d, bool) or not isinstance(d, (int, np.integer)) or d < 0:
            raise ValueError(f"polya: the degree d must be a non-negative integer, got {d!r}")
        self.d = int(d)
        self.__name__ = f"polya({self.d})"

    def __call__(self, T: Callable, r: int, overlap: np.ndarray) -> list:
        d = self.d
        out = single(T, r, overlap)
        implied = {}
        for alpha in _compositions(d + 2, r):
            support = np.flatnonzero(alpha)
            if any(not overlap[k, m] for k in support for m in support):
                continue                      # the monomial vanishes where the model is
            if len(support) == 1:
                continue                      # a positive multiple of T_kk, already there
            terms = list(_polya_terms(alpha, 2, d))
            pairs = {(min(k, m), max(k, m)) for (k, m), _ in terms if k != m}
            for pair in pairs - implied.keys():
                k, m = pair
                implied[pair] = _implied(T(k, m) + T(m, k), T(k, k) + T(m, m))
            if all(implied[p] for p in pairs):
                continue                      # a positive combination of the T_kk
            M = _combination(T, terms)
            name = "T[{},{}]+T[{},{}]".format(*support, *support[::-1]) if d == 0 else \
                "polya{}: w^{}".format(d, "".join(str(int(a)) for a in alpha))
            out.append((name, 0.5 * (M + M.T), False))   # strict: the T_kk suffice
        return out

    def __repr__(self) -> str:
        return self.__name__


def polya(d: int) -> Polya:
    """The Pólya relaxation of degree ``d``: ``(sum_k w_k)^d sum_km w_k w_m T_km``
    written as a homogeneous polynomial of degree ``d + 2`` in the weights, every
    coefficient required negative definite (Sala & Ariño, FSS 2007).

    Since ``sum_k w_k = 1`` the polynomial is the double sum itself, and a
    polynomial with negative definite coefficients is negative on the simplex:
    the relaxation is sufficient for every convex weight vector.  ``polya(0)``
    is the pairwise relaxation of Tanaka and Wang; the feasible sets are nested
    in ``d`` (multiplying by ``sum_k w_k`` once more adds positive combinations
    of the coefficients).  Monomials of rules that never fire together vanish
    where the model holds and give no constraint; coefficients that are
    positive combinations of the ``T_kk`` (every pair in them implied, as with
    a common B) are implied by ``T_kk < 0`` and dropped.  Constraints:
    ``C(r + d + 1, d + 2)`` at most.

    Parameters
    ----------
    d : int
        The degree (0, 1, 2, ...).

    Returns
    -------
    Polya
        A relaxation, usable wherever one is (``pdc(..., relaxation=polya(2))``).

    Examples
    --------
    >>> import numpy as np
    >>> T = lambda k, m: -np.eye(1) * (1 + k * m)
    >>> [c[0] for c in polya(0)(T, 2, np.ones((2, 2), bool))]
    ['T[0,0]', 'T[1,1]', 'T[0,1]+T[1,0]']
    >>> len(polya(2)(T, 3, np.ones((3, 3), bool)))
    15

    """
    return Polya(d)


def polya_multi(T: Callable, r: int, overlap: np.ndarray, order: int, d: int = 0) -> list:
    """Pólya's conditions for a sum of any order: ``sum_{i in [r]^order} w_i1 ... w_iq T(i)``
    times ``(sum_k w_k)^d``, every coefficient of the homogeneous polynomial of degree
    ``order + d`` required negative definite.

    The sums of order three arise where the Lyapunov matrix depends on the
    weights as well as the closed loop (a fuzzy Lyapunov function ``P(w)`` of
    a PDC loop ``sum_km w_k w_m G_km``).  The coefficient of a single weight
    ``w_k^(order+d)`` is ``T(k, ..., k)`` (strict); the others need only be
    non-positive.  ``order=2`` gives the conditions of :func:`polya` without its
    pruning of implied pairs.

    Parameters
    ----------
    T : callable
        ``T(i_1, ..., i_order)``, the block of one index tuple.
    r : int
        Number of rules.
    overlap : ndarray of bool, shape (r, r)
        Which rule pairs can fire together (monomials of rules that never do
        vanish where the model holds).
    order : int
        The number of sums (2 or more).
    d : int
        The Pólya degree.

    Returns
    -------
    list of (str, matrix, bool)

    Examples
    --------
    >>> import numpy as np
    >>> T = lambda i, j, k: -np.eye(1) * (1 + i + j + k)
    >>> [name for name, _, _ in polya_multi(T, 2, np.ones((2, 2), bool), 3)]
    ['T[0,0,0]', 'T[1,1,1]', 'w^21', 'w^12']

    """
    if order < 2 or d < 0:
        raise ValueError(f"polya_multi: order must be >= 2 and d >= 0, got {order} and {d}")
    cache: dict = {}

    def block(idx):
        if idx not in cache:
            cache[idx] = T(*idx)
        return cache[idx]

    out = [("T[{}]".format(",".join([str(k)] * order)), block((k,) * order), True)
           for k in range(r)]
    for alpha in _compositions(order + d, r):
        support = np.flatnonzero(alpha)
        if len(support) == 1 or any(not overlap[k, m] for k in support for m in support):
            continue
        M = _combination(block, list(_polya_terms(alpha, order, d)), packed=True)
        out.append(("w^" + "".join(str(int(a)) for a in alpha), 0.5 * (M + M.T), False))
    return out


def _polya_terms(alpha: np.ndarray, order: int, d: int):
    """``(index tuple, coefficient)`` of the coefficient of ``w^alpha`` in ``(sum_k w_k)^d
    sum_i w_i1 ... w_iq T(i)``: the tuples whose unit vectors fit under alpha, each with the
    multinomial coefficient of what is left."""
    for idx in itertools.product(np.flatnonzero(alpha).tolist(), repeat=order):
        beta = alpha.copy()
        for i in idx:
            beta[i] -= 1
        if beta.min() >= 0:
            yield idx, math.factorial(d) / math.prod(math.factorial(int(b)) for b in beta)


def _combination(T: Callable, terms: list, packed: bool = False):
    """``sum c T(idx)`` over ``terms`` (the first term starts the sum, so that Affine
    blocks stay Affine); `packed`: T takes the index tuple itself."""
    call = T if packed else (lambda idx: T(*idx))
    (idx0, c0), rest = terms[0], terms[1:]
    return sum((c * call(idx) for idx, c in rest), c0 * call(idx0))


def _compositions(total: int, parts: int):
    """Every non-negative integer vector of `parts` entries summing to `total`."""
    if parts == 1:
        yield np.array([total])
        return
    for first in range(total, -1, -1):
        for rest in _compositions(total - first, parts - 1):
            yield np.concatenate([[first], rest])


def _implied(pair_sum, diag_sum, rtol: float = 1e-12) -> bool:
    """True if ``T_km + T_mk`` equals ``T_kk + T_mm`` identically."""
    diff = pair_sum - diag_sum
    parts = [diff.const, *diff.terms.values()] if hasattr(diff, 'terms') else [diff]
    ref = [diag_sum.const, *diag_sum.terms.values()] if hasattr(diag_sum, 'terms') \
        else [diag_sum]
    scale = max(float(np.max(np.abs(p))) if p.size else 0.0 for p in ref)
    return all(float(np.max(np.abs(p), initial=0.0)) <= rtol * max(scale, 1.0) for p in parts)


RELAXATIONS: dict[str, Callable] = {'single': single, 'pairwise': pairwise,
                                    'tuan2001': tuan2001}

#: Relaxations built from the model itself, by name: ``factory(ts)`` returns the relaxation
#: (:mod:`tsfuzzy.shapes` registers ``"membership_dependent"``, two cells per state).
MODEL_RELAXATIONS: dict[str, Callable] = {}


def relax_rules(relax: Callable, T: Callable, ts) -> list:
    """A relaxation applied to a model's rules: ``T(k, l)`` for rule ``k`` under gain ``l``.

    With every premise measured, ``relax(T, r, overlap)``.  Otherwise, for every
    vertex ``v`` of the unmeasured premises (the columns of ``ts.rule_table``), the
    relaxation of ``T^v(i, l) = T(rule_table[i, v], l)`` over the ``ngains`` measured
    rules; the names of its constraints start with ``vertex v:``.

    Parameters
    ----------
    relax : callable
        A relaxation.
    T : callable
        ``T(k, l)``: the pair block of model rule `k` under gain `l`.
    ts : TSSystem
        The model (its ``rule_table`` and ``overlap``).

    Returns
    -------
    list of (str, matrix, bool)

    Examples
    --------
    >>> import numpy as np, tsfuzzy
    >>> ts = tsfuzzy.TSSystem.from_vertices(-np.ones((2, 1, 1)), np.ones((1, 1)), uncertain=2)
    >>> [name for name, _, _ in relax_rules(single, lambda k, l: ts.A[k], ts)]
    ['vertex 0: T[0,0]', 'vertex 1: T[0,0]']

    """
    table = rule_table(ts)
    overlap = np.asarray(ts.overlap, bool)
    selection = relax if isinstance(relax, VertexSelection) else None
    if selection is not None:
        relax, kept = selection.relax, selection.vertices
    if table.shape[1] == 1:
        return relax(lambda i, m: T(int(table[i, 0]), m), table.shape[0],
                     overlap[np.ix_(table[:, 0], table[:, 0])])
    measured = np.array([[overlap[np.ix_(a, b)].any() for b in table] for a in table])
    out = []
    for v in range(table.shape[1]):
        if selection is not None and v not in kept:
            continue
        named = [(f"vertex {v}: {name}", M, strict) for name, M, strict in
                 relax(lambda i, m, v=v: T(int(table[i, v]), m), table.shape[0], measured)]
        out += named if selection is None else [c for c in named if selection.keeps(v, c[0])]
    return out


@dataclass(frozen=True)
class VertexSelection:
    """Part of a relaxation's constraints at the vertices of the unmeasured premises.

    :func:`relax_rules` applies ``relax`` at the vertices in `whole` and keeps all their
    constraints, and at the other vertices keeps only the constraints named in `names`
    (their names in :func:`relax_rules`, ``"vertex v: ..."``).  Not a relaxation: it
    drops conditions, so a point of it is a design only once the dropped ones are checked
    (:mod:`tsfuzzy.generation`), while a proof that it is infeasible holds for the whole.

    Parameters
    ----------
    relax : callable
        The relaxation.
    whole : frozenset of int
        Vertices kept whole.
    names : frozenset of str
        Further constraints kept, by name.

    Examples
    --------
    >>> import numpy as np, tsfuzzy
    >>> ts = tsfuzzy.TSSystem.from_vertices(-np.ones((3, 1, 1)), np.ones((1, 1)), uncertain=3)
    >>> part = VertexSelection(single, frozenset({0}), frozenset({'vertex 2: T[0,0]'}))
    >>> [name for name, _, _ in relax_rules(part, lambda k, l: ts.A[k], ts)]
    ['vertex 0: T[0,0]', 'vertex 2: T[0,0]']

    """

    relax: Callable
    whole: frozenset
    names: frozenset = frozenset()

    @property
    def vertices(self) -> frozenset:
        """Every vertex with a kept constraint."""
        return self.whole | {vertex_of(name) for name in self.names}

    def keeps(self, v: int, name: str) -> bool:
        """True if the constraint `name` of vertex `v` is kept."""
        return v in self.whole or name in self.names


_VERTEX_NAME = re.compile(r"vertex (\d+): .*$")


def vertex_key(name: str) -> str | None:
    """The part of a constraint's name that :class:`VertexSelection` keys it by.

    Parameters
    ----------
    name : str
        A constraint's name in a design (or its certificate).

    Returns
    -------
    str or None
        From ``"vertex v: "`` on (after any prefix a design adds), or None for a
        constraint that is not at a vertex of the unmeasured premises.

    Examples
    --------
    >>> vertex_key('input bound: vertex 3: T[1,1]'), vertex_key('P > 0')
    ('vertex 3: T[1,1]', None)
    """
    match = _VERTEX_NAME.search(name)
    return None if match is None else match.group(0)


def vertex_of(key: str) -> int:
    """The vertex of a :func:`vertex_key`.

    Parameters
    ----------
    key : str
        A :func:`vertex_key`.

    Returns
    -------
    int

    Examples
    --------
    >>> vertex_of('vertex 3: T[1,1]')
    3
    """
    return int(_VERTEX_NAME.match(key).group(1))


def rule_table(ts) -> np.ndarray:
    """``ts.rule_table``, or the identity column of a model without one."""
    table = getattr(ts, 'rule_table', None)
    return np.arange(ts.nrules)[:, None] if table is None else np.asarray(table)


def single_is_exact(ts) -> bool:
    """True if the single relaxation is exact: at every vertex of the unmeasured premises,
    the measured rules share one B (every B equal, when all is measured).

    Parameters
    ----------
    ts : TSSystem

    Returns
    -------
    bool

    Examples
    --------
    >>> import numpy as np, tsfuzzy
    >>> B = np.array([[[1.0]], [[2.0]]])
    >>> single_is_exact(tsfuzzy.TSSystem.from_vertices(-np.ones((2, 1, 1)), B, uncertain=2))
    True
    """
    table = rule_table(ts)
    return bool(all(np.allclose(ts.B[col], ts.B[col[0]], rtol=1e-12, atol=0.0)
                    for col in table.T))


def resolve_relaxation(relaxation: str | Callable, ts) -> tuple[str, Callable]:
    """Name and function of a relaxation; ``"auto"`` depends on the system.

    Parameters
    ----------
    relaxation : str or callable
        ``"auto"``, a key of :data:`RELAXATIONS` or of :data:`MODEL_RELAXATIONS`
        (built from `ts`), or a function with the relaxation signature.
    ts : TSSystem
        The system (``"auto"`` looks at its B matrices: :func:`single_is_exact`).

    Returns
    -------
    (str, callable)

    Raises
    ------
    ValueError
        For an unknown name, or ``"single"`` on a system whose B_k differ.

    Examples
    --------
    >>> resolve_relaxation('tuan2001', None)[0]
    'tuan2001'

    """
    if callable(relaxation):
        return getattr(relaxation, '__name__', 'custom'), relaxation
    if relaxation == 'polya':
        raise ValueError("relaxation='polya' is a search of pdc over the degree; give "
                         "tsfuzzy.polya(d) for one degree")
    if relaxation == 'auto':
        relaxation = 'single' if single_is_exact(ts) else 'pairwise'
    if relaxation in MODEL_RELAXATIONS and ts is not None:
        built = MODEL_RELAXATIONS[relaxation](ts)
        return built.__name__, built
    if relaxation not in RELAXATIONS:
        raise ValueError(f"unknown relaxation {relaxation!r}; use 'auto' or one of "
                         f"{sorted(RELAXATIONS) + sorted(MODEL_RELAXATIONS)}")
    if relaxation == 'single' and ts is not None and not single_is_exact(ts):
        raise ValueError("relaxation 'single' is only sufficient when all B_k are equal "
                         "(at every vertex of the unmeasured premises); this system's B_k "
                         "differ: use 'pairwise' or 'tuan2001'")
    return relaxation, RELAXATIONS[relaxation]
