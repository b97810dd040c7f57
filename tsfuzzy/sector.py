# sector.py - sympy to vertex matrices: premise detection, affine fit, drift factoring
"""The sector-nonlinearity construction: from a symbolic model to vertex matrices.

:func:`sector_model` turns ``xdot = A(x, s) x + B(x, s) u`` (sympy) into the
vertex matrices of an exact TS model: the premises (detected, or given and
checked to be affine), their bounds over the domain, one vertex per
combination of premise ends (:func:`rule_ends`).
:func:`factor_vector_field` writes ``xdot = f(x, s, u)`` as ``A(x, s) x +
B(x, s) u`` with the fewest distinct premises.  The run-time object built
from them is :class:`~tsfuzzy.TSSystem` (:mod:`tsfuzzy.tsmodel`).

"""

from __future__ import annotations

import functools
from collections.abc import Mapping, Sequence
from typing import NamedTuple

import numpy as np
import scipy.optimize
import sympy as sp

from .premise import Premise, as_domain, as_expression, numeric_function

__all__ = ['sector_model', 'SectorModel', 'factor_vector_field', 'operating_point',
           'OperatingPoint', 'shifted_vector_field', 'EQUILIBRIUM_TOL', 'rule_ends',
           'MAX_PREMISES', 'check_rule_count', 'as_symbols', 'as_sympy_matrix', 'evaluate_matrix']

#: Largest number of sector premises (2**16 = 65536 rules): beyond it the vertex
#: matrices alone take gigabytes and the LMIs are out of reach of any solver.
MAX_PREMISES = 16



class SectorModel(NamedTuple):
    """The result of :func:`sector_model`: vertex matrices and what they were built from.

    Examples
    --------
    >>> import sympy as sp
    >>> x = sp.Symbol('x')
    >>> model = sector_model(sp.Matrix([[sp.cos(x)]]), sp.Matrix([[1]]), [x], ['u'],
    ...                      {x: (-1, 1)})
    >>> model.A.shape, model.premises[0].name
    ((2, 1, 1), 'cos(x)')
    """

    A: np.ndarray
    B: np.ndarray
    premises: list
    states: tuple
    inputs: tuple
    scheduling: tuple
    domain: dict
    symbolic: tuple


def sector_model(A: sp.Matrix, B: sp.Matrix, states, inputs, domain: Mapping,
                 premises: Sequence | None = None, scheduling=(), uncertain=()) -> SectorModel:
    """Vertex matrices of ``xdot = A(x, s) x + B(x, s) u`` by sector nonlinearity.

    The arguments and the errors are those of :meth:`TSSystem.from_sympy
    <tsfuzzy.TSSystem.from_sympy>`, which calls it.  An entry that is a
    product of a function of the states and scheduling symbols and a
    function of the `uncertain` parameters is written with one premise for
    each factor (the vertex matrices are exact for entries multi-affine in
    the premises, since the rule weights are products of the premises'
    memberships), so that the measured factor can still schedule the gains.

    Parameters
    ----------
    A, B : sympy.Matrix
    states, inputs : sequence of sympy.Symbol or str
    domain : dict
        Bounds of the states, scheduling symbols and uncertain parameters.
    premises : list, optional
    scheduling : sequence of sympy.Symbol, optional
    uncertain : sequence of sympy.Symbol, optional
        Parameters known only by their range in `domain`.

    Returns
    -------
    SectorModel

    Examples
    --------
    >>> import sympy as sp
    >>> x1, x2 = sp.symbols('x1 x2')
    >>> m = sector_model(sp.Matrix([[0, 1], [sp.sin(x1) / x1, -1]]), sp.Matrix([[0], [1]]),
    ...                  [x1, x2], ['u'], {x1: (-2, 2)})
    >>> len(m.premises), m.A.shape
    (1, (2, 2, 2))

    """
    A = as_sympy_matrix(A, "A")
    B = as_sympy_matrix(B, "B")
    states = as_symbols(states, "states")
    inputs = as_symbols(inputs, "inputs")
    scheduling = as_symbols(scheduling, "scheduling")
    uncertain = as_symbols(uncertain, "uncertain")
    n, m = len(states), len(inputs)
    if A.shape != (n, n):
        raise ValueError(f"A must be {n} x {n} for {n} states, got {A.shape[0]} x "
                         f"{A.shape[1]}")
    if B.shape != (n, m):
        raise ValueError(f"B must be {n} x {m} for {n} states and {m} inputs, got "
                         f"{B.shape[0]} x {B.shape[1]}")
    for a, b, what in ((states, scheduling, "states and scheduling symbols"),
                       (states, uncertain, "states and uncertain parameters"),
                       (scheduling, uncertain, "scheduling symbols and uncertain parameters")):
        clash = set(a) & set(b)
        if clash:
            raise ValueError(f"symbols {sorted(map(str, clash))} are both {what}")
    clash = set(inputs) & (set(states) | set(scheduling) | set(uncertain))
    if clash:
        raise ValueError(f"symbols {sorted(map(str, clash))} are inputs and also states or "
                         "scheduling symbols: a premise may not depend on the control "
                         "input")
    AB = A.row_join(B)
    known = set(states) | set(scheduling) | set(uncertain)
    for (i, j), entry in np.ndenumerate(np.array(AB, dtype=object)):
        entry = sp.sympify(entry)
        where = f"{_entry_name(i, j, n)} = {entry}"
        if entry.has(sp.I):
            raise ValueError(f"{where} is complex: TS models need real matrices")
        used_inputs = sorted(str(s) for s in entry.free_symbols & set(inputs))
        if used_inputs:
            raise ValueError(
                f"{where} depends on the input(s) {used_inputs}: premises may not depend "
                "on the control input (the PDC law would depend on its own output); "
                "write the model affine in the inputs with B independent of them, or "
                "make the input a state (add an integrator)")
        extra = sorted(str(s) for s in entry.free_symbols - known)
        if extra:
            raise ValueError(
                f"{where} uses {extra}, which are neither states nor scheduling "
                "symbols; substitute their values, declare them in scheduling= "
                "(signals measured at run time, not the control input) or in "
                "uncertain= (parameters known only by their range)")
    used = sorted(AB.free_symbols, key=str)
    box = as_domain(domain, used, what="the model")
    if premises is None:
        exprs, const, coef, monomials = _detect_premises(AB, uncertain)
    else:
        exprs = [z.expr if isinstance(z, Premise) else as_expression(z, "premise")
                 for z in premises]
        const, coef, monomials = _fit_affine(AB, exprs, box, n, uncertain)
    check_rule_count(len(exprs), n, m)
    given = {i: z for i, z in enumerate(premises or []) if isinstance(z, Premise)}
    prem = [given[i].bounded(box) if i in given else Premise(e).bounded(box)
            for i, e in enumerate(exprs)]
    ends = rule_ends(len(prem))
    values = np.array([[z.bounds[e] for z, e in zip(prem, row, strict=True)]
                       for row in ends]).reshape(len(ends), len(prem))
    products = np.column_stack([np.prod(values[:, list(mono)], axis=1) for mono in monomials]) \
        if monomials else np.zeros((len(ends), 0))
    vertices = const[None] + np.einsum('ki,iab->kab', products, coef)
    return SectorModel(vertices[:, :, :n], vertices[:, :, n:], prem, states, inputs,
                       scheduling, box, (A, B))


def factor_vector_field(f, states, inputs, scheduling=(),
                        domain: Mapping | None = None) -> tuple[sp.Matrix, sp.Matrix]:
    """``(A(x, s), B(x, s))`` with ``f(x, s, u) = A x + B u``, the fewest distinct premises.

    The checks and the method are those of :meth:`TSSystem.from_vector_field
    <tsfuzzy.TSSystem.from_vector_field>`, which calls it.

    Parameters
    ----------
    f : sympy.Matrix or sequence of sympy expressions
    states, inputs : sequence of sympy.Symbol
    scheduling : sequence of sympy.Symbol, optional
    domain : dict, optional
        The validity box: a residual ``f(0, 0)`` at most ``EQUILIBRIUM_TOL``
        (1e-9) of the size of ``f`` on it is rounding and is removed (the
        model is then of ``f - f(0, 0)``); a larger one is refused with its
        size.  Without a domain the origin must be an exact equilibrium.

    Returns
    -------
    (sympy.Matrix, sympy.Matrix)

    Examples
    --------
    >>> import sympy as sp
    >>> x1, x2, u = sp.symbols('x1 x2 u')
    >>> A, B = factor_vector_field([x2, -x1 * x2**2 + u], [x1, x2], [u])
    >>> A, B.T
    (Matrix([
    [     0, 1],
    [-x2**2, 0]]), Matrix([[0, 1]]))

    """
    states = as_symbols(states, "states")
    inputs = as_symbols(inputs, "inputs")
    scheduling = as_symbols(scheduling, "scheduling")
    f = as_sympy_matrix(f, "f")
    if f.shape[0] == 1 and f.shape[1] != 1:
        f = f.T
    n = len(states)
    if f.shape != (n, 1):
        raise ValueError(f"f must have {n} entries (one per state), got shape {f.shape}")
    for i, fi in enumerate(f):
        if sp.sympify(fi).has(sp.I):
            raise ValueError(f"f[{i}] = {fi} is complex: TS models need real dynamics")
    B = f.jacobian(list(inputs)) if inputs else sp.zeros(n, 0)
    for (i, j), entry in np.ndenumerate(np.array(B, dtype=object)):
        used = sorted(str(s) for s in sp.sympify(entry).free_symbols & set(inputs))
        if used:
            raise ValueError(
                f"f is not affine in the inputs: df[{i}]/d{inputs[j]} = {entry} depends "
                f"on {used}; TS/PDC design needs xdot = A(x) x + B(x) u (make the input a "
                "state with an integrator if it enters nonlinearly)")
    drift = _without_residual(f.subs({u: 0 for u in inputs}), states, domain)
    return _factor_drift(drift, states, B), B


#: A residual ``f(0, 0)`` at most this share of the size of ``f`` on the domain is
#: rounding (an operating point computed in floating point) and is removed.
EQUILIBRIUM_TOL = 1e-9


def operating_point(f, states, inputs, x_guess, u=None, digits: int = 30) -> OperatingPoint:
    """An equilibrium ``f(x_e, u_e) = 0`` near a guess, refined in high precision.

    ``f`` is solved for the states with the inputs fixed at `u` (default 0):
    :func:`scipy.optimize.fsolve` from `x_guess`, then Newton's method in
    `digits` significant digits (:func:`sympy.nsolve`), so that the model built
    at it (:meth:`TSSystem.from_vector_field` with ``at=``) has its origin an
    equilibrium to far below the floating-point rounding of ``f``.

    Parameters
    ----------
    f : sympy.Matrix or sequence of sympy expressions
        The vector field in the states and inputs.
    states, inputs : sequence of sympy.Symbol
    x_guess : array_like, shape (n,)
    u : array_like, shape (m,), optional
        The inputs at the operating point (default 0).
    digits : int
        Precision of the refinement.

    Returns
    -------
    OperatingPoint
        ``x``, ``u`` (floats), ``residual`` (largest ``|f|`` at the refined
        point, evaluated in `digits` digits) and ``exact`` (the refined
        states as sympy Floats of `digits` digits).

    Raises
    ------
    ValueError
        If no equilibrium is found near the guess (with the residual reached).

    Examples
    --------
    >>> import sympy as sp
    >>> x, u = sp.symbols('x u')
    >>> op = operating_point([-x**3 + 2 + u], [x], [u], [1.0], u=[6.0])
    >>> round(float(op.x[0]), 12), op.residual < 1e-25
    (2.0, True)
    """
    states = as_symbols(states, "states")
    inputs = as_symbols(inputs, "inputs")
    f = as_sympy_matrix(f, "f")
    f = f.T if f.shape[0] == 1 and f.shape[1] != 1 else f
    n, m = len(states), len(inputs)
    x_guess = np.asarray(x_guess, dtype=float).ravel()
    u = np.zeros(m) if u is None else np.asarray(u, dtype=float).ravel()
    if f.shape != (n, 1) or x_guess.shape != (n,) or u.shape != (m,):
        raise ValueError(f"operating_point: f needs {n} entries, x_guess {n} and u {m}; got "
                         f"{f.shape[0]}, {x_guess.size} and {u.size}")
    fu = f.subs({s: sp.Float(v, digits) for s, v in zip(inputs, u, strict=True)})
    F = sp.lambdify(states, list(fu), 'numpy')
    J = sp.lambdify(states, fu.jacobian(list(states)), 'numpy')
    with np.errstate(all='ignore'):
        x1, info, ok, _ = scipy.optimize.fsolve(
            lambda x: np.asarray(F(*x), dtype=float).ravel(), x_guess,
            fprime=lambda x: np.asarray(J(*x), dtype=float), full_output=True, xtol=1e-14)
    try:
        exact = sp.nsolve(list(fu), list(states), [float(v) for v in x1], prec=digits)
    except (ValueError, ZeroDivisionError) as err:
        raise ValueError(f"operating_point: no equilibrium found near x_guess = "
                         f"{x_guess.tolist()} (the floating-point solve reached "
                         f"|f| = {np.max(np.abs(info['fvec'])):.3g} at {x1.tolist()}: {err}); "
                         "try another guess or inputs") from None
    exact = tuple(sp.Float(v, digits) for v in exact)
    values = {s: v for s, v in zip(states, exact, strict=True)}
    residual = max(abs(complex(sp.N(fi.subs(values), digits))) for fi in fu)
    return OperatingPoint(np.array([float(v) for v in exact]), u, float(residual), exact)


class OperatingPoint(NamedTuple):
    """An equilibrium of a vector field (see :func:`operating_point`).

    Examples
    --------
    >>> op = OperatingPoint(np.array([1.0]), np.array([0.0]), 0.0, (1,))
    >>> op.x.tolist(), op.residual
    ([1.0], 0.0)
    """

    x: np.ndarray
    u: np.ndarray
    residual: float
    exact: tuple


def shifted_vector_field(f, states, inputs, at, digits: int = 30) -> sp.Matrix:
    """``f(x_e + x, u_e + u)``: the vector field in coordinates centred at an operating point.

    Parameters
    ----------
    f : sympy.Matrix or sequence of sympy expressions
    states, inputs : sequence of sympy.Symbol
    at : OperatingPoint or (x_e, u_e)
        The operating point; an :class:`OperatingPoint` is used with its
        high-precision states.
    digits : int
        Precision of the constants of a float operating point.

    Returns
    -------
    sympy.Matrix

    Examples
    --------
    >>> import sympy as sp
    >>> x, u = sp.symbols('x u')
    >>> shifted_vector_field([-x + u], [x], [u], ([1.0], [1.0]))
    Matrix([[u - x]])
    """
    states = as_symbols(states, "states")
    inputs = as_symbols(inputs, "inputs")
    f = as_sympy_matrix(f, "f")
    if isinstance(at, OperatingPoint):
        x_e, u_e = at.exact, [sp.Float(v, digits) for v in at.u]
    else:
        try:
            x_e, u_e = at
        except (TypeError, ValueError):
            raise ValueError(f"at must be an OperatingPoint or a pair (x_e, u_e), got "
                             f"{at!r}") from None
        x_e = [sp.Float(float(v), digits) for v in np.ravel(x_e)]
        u_e = [sp.Float(float(v), digits) for v in np.ravel(u_e)]
    if len(x_e) != len(states) or len(u_e) != len(inputs):
        raise ValueError(f"at: the operating point needs {len(states)} states and "
                         f"{len(inputs)} inputs, got {len(x_e)} and {len(u_e)}")
    shift = {s: s + v for s, v in zip(states + inputs, list(x_e) + list(u_e), strict=True)}
    return f.subs(shift, simultaneous=True)


def _without_residual(drift: sp.Matrix, states, domain: Mapping | None) -> sp.Matrix:
    """The drift with a rounding residual at the origin removed, or a ValueError saying how
    large the residual is against the size of f on the domain."""
    zero = {x: 0 for x in states}
    out, bad = [], []
    for i, d in enumerate(drift):
        offset = sp.simplify(d.subs(zero))
        if offset == 0:
            out.append(d)
            continue
        size = _size_on(d, domain) if not offset.free_symbols else None
        value = None if offset.free_symbols else abs(complex(sp.N(offset, 30)))
        if size is not None and value <= EQUILIBRIUM_TOL * size:
            out.append(d - offset)          # rounding: f(0, 0) = 0 exactly after this
            continue
        share = "" if size is None else \
            f" ({value / size:.2g} of the size of f[{i}] on the domain, |f[{i}]| up to {size:.3g})"
        bad.append(f"f[{i}](0, 0) = {offset if value is None else f'{value:.3g}'}{share}")
    if bad:
        raise ValueError(
            f"the origin is not an equilibrium: {'; '.join(bad)}. Shift to an equilibrium "
            "(x_e, u_e) with f(x_e, u_e) = 0: from_vector_field(..., at=tsfuzzy."
            "operating_point(f, states, inputs, x_guess, u)) solves it and shifts the model")
    return sp.Matrix(out)


def _size_on(expr: sp.Expr, domain: Mapping | None, npoints: int = 256) -> float | None:
    """Largest |expr| over random points of the domain (None without a domain covering it)."""
    syms = sorted(expr.free_symbols, key=str)
    if domain is None or not syms:
        return None
    box = {str(k): v for k, v in domain.items()}
    if any(str(s) not in box for s in syms):
        return None
    rng = np.random.default_rng(0)
    pts = [rng.uniform(*map(float, box[str(s)]), npoints) for s in syms]
    with np.errstate(all='ignore'):
        vals = np.abs(np.asarray(numeric_function(expr, syms)(*pts), dtype=float))
    vals = vals[np.isfinite(vals)]
    return float(vals.max()) if vals.size and vals.max() > 0 else None


def rule_ends(nprem: int) -> np.ndarray:
    """Which end of each premise every rule takes.

    Parameters
    ----------
    nprem : int
        Number of premises ``q``.

    Returns
    -------
    ndarray of int, shape (2**q, q)
        ``ends[k, i]`` is 1 if rule `k` takes the upper bound of premise `i`
        and 0 if it takes the lower bound.

    Examples
    --------
    >>> rule_ends(2).tolist()
    [[0, 0], [0, 1], [1, 0], [1, 1]]

    """
    k = np.arange(2 ** nprem)[:, None]
    return (k >> (nprem - 1 - np.arange(nprem))[None, :]) & 1


def check_rule_count(q: int, n: int, m: int) -> None:
    """Refuse more than MAX_PREMISES premises up front, with what it would take.

    Parameters
    ----------
    q : int
        Premises.
    n, m : int
        States and inputs.

    Returns
    -------
    None

    Examples
    --------
    >>> check_rule_count(3, 2, 1) is None
    True
    """
    if q > MAX_PREMISES:
        r = 2.0 ** q
        gib = r * n * (n + m) * 8 / 2 ** 30
        raise ValueError(
            f"{q} premises give 2**{q} = {r:.3g} rules, above the limit of 2**{MAX_PREMISES}: "
            f"the vertex matrices alone would take {gib:.3g} GiB and the LMIs {r:.3g} blocks "
            "(pairwise: r^2/2). Use fewer premises (merge entries that share a "
            "nonlinearity, factor the vector field differently, or freeze slow ones as "
            "scheduling signals)")


def evaluate_matrix(M: sp.Matrix, args, pts: np.ndarray) -> np.ndarray:
    """Evaluate a symbolic matrix at N points: array (N, rows, cols).

    Parameters
    ----------
    M : sympy.Matrix
    args : sequence of sympy.Symbol
        The order of the columns of `pts`.
    pts : ndarray, shape (N, len(args))

    Returns
    -------
    ndarray, shape (N, rows, cols)

    Examples
    --------
    >>> import sympy as sp
    >>> x = sp.Symbol('x')
    >>> evaluate_matrix(sp.Matrix([[x, 2 * x]]), [x], np.array([[1.0], [3.0]])).tolist()
    [[[1.0, 2.0]], [[3.0, 6.0]]]
    """
    out = np.zeros((pts.shape[0],) + M.shape)
    for (i, j), entry in np.ndenumerate(np.array(M, dtype=object)):
        out[:, i, j] = numeric_function(sp.sympify(entry), args)(*pts.T)
    return out


def as_symbols(seq, what: str) -> tuple[sp.Symbol, ...]:
    """Symbols from sympy Symbols or names, checked (no duplicates).

    Parameters
    ----------
    seq : str, sympy.Symbol or sequence of them
    what : str
        What they are, for messages ("states", "inputs", ...).

    Returns
    -------
    tuple of sympy.Symbol

    Examples
    --------
    >>> as_symbols(['x1', 'x2'], "states")
    (x1, x2)
    """
    if isinstance(seq, (str, sp.Symbol)):
        seq = [seq]
    out = []
    for s in seq:
        sym = sp.Symbol(s) if isinstance(s, str) else s
        if not isinstance(sym, sp.Symbol):
            raise TypeError(f"{what} must be sympy Symbols or names, got {s!r}")
        out.append(sym)
    if len(set(out)) != len(out):
        raise ValueError(f"{what} contain duplicates: {[str(s) for s in out]}")
    return tuple(out)


def as_sympy_matrix(M, what: str) -> sp.Matrix:
    """A sympy Matrix from a Matrix or nested lists; string entries are refused.

    Parameters
    ----------
    M : sympy.Matrix or nested list
    what : str
        Its name, for messages.

    Returns
    -------
    sympy.Matrix

    Examples
    --------
    >>> as_sympy_matrix([[1, 0], [0, 1]], "A").shape
    (2, 2)
    """
    if not isinstance(M, sp.MatrixBase):
        raw = np.array(M, dtype=object)
        bad = [repr(e) for e in raw.ravel() if isinstance(e, str)]
        if bad:
            raise ValueError(f"{what} has string entries {bad[:3]}: write the entries as "
                             "sympy expressions (strings are never evaluated)")
    try:
        M = sp.Matrix(M)
    except (TypeError, ValueError) as err:
        raise ValueError(f"{what} must be a sympy Matrix (or nested list): {err}") from None
    return M


#
# Private helpers
#

def _entry_name(i: int, j: int, n: int) -> str:
    return f"A[{i},{j}]" if j < n else f"B[{i},{j - n}]"


def _split(entry: sp.Expr) -> tuple[sp.Expr, sp.Expr, sp.Expr]:
    """entry = const + coef * core, core with a canonical sign and unit factor."""
    const, rest = sp.sympify(entry).as_coeff_Add()
    coef, core = sp.factor_terms(rest).as_coeff_Mul()
    if core.could_extract_minus_sign():
        coef, core = -coef, -core
    return const, coef, core


def _detect_premises(AB: sp.Matrix, uncertain=()):
    """One premise per distinct non-constant entry (up to factor and offset); an entry
    that is a product of a function of the `uncertain` parameters and one of the other
    symbols gets one premise per factor.

    Returns ``(cores, const, coef, monomials)``: entry ``= const + sum_t coef[t] *
    prod(cores[i] for i in monomials[t])``.  The symbolic comparisons (sympy's
    simplify) cost about a second on the AUV model and do not depend on the domain: they
    are kept per matrix, so that a search over validity boxes of one model builds its
    premises once."""
    cores, const, coef, monomials = _detect_cached(sp.ImmutableMatrix(AB),
                                                   frozenset(uncertain))
    return list(cores), const.copy(), coef.copy(), list(monomials)


@functools.lru_cache(maxsize=64)
def _detect_cached(AB: sp.ImmutableMatrix, uncertain: frozenset = frozenset()):
    nrow, ncol = AB.shape
    const = np.zeros((nrow, ncol))
    cores: list[sp.Expr] = []
    terms: dict = {}

    def affine(core):               # core = scale * cores[idx] + offset
        match = next(((k, rel) for k, e in enumerate(cores)
                      if (rel := _relation(core, e)) is not None), None)
        if match is None:
            cores.append(core)
            return len(cores) - 1, 1.0, 0.0
        return match[0], *match[1]

    for i in range(nrow):
        for j in range(ncol):
            entry = sp.sympify(AB[i, j])
            if not entry.free_symbols:
                const[i, j] = float(entry)
                continue
            c0, c, core = _split(entry)
            factors = _uncertain_factors(core, uncertain)
            for v, mono in _expanded(float(c), factors, affine):
                if mono:
                    terms[(mono, i, j)] = terms.get((mono, i, j), 0.0) + v
                else:
                    const[i, j] += v
            const[i, j] += float(c0)
    monomials = sorted({mono for mono, _, _ in terms}, key=lambda t: (len(t), t))
    coef = np.zeros((len(monomials), nrow, ncol))
    for (mono, i, j), v in terms.items():
        coef[monomials.index(mono), i, j] += v
    return cores, const, coef, monomials


def _uncertain_factors(core: sp.Expr, uncertain: frozenset) -> list[sp.Expr]:
    """``[g, p]`` with ``core = g * p``, ``g`` free of the uncertain parameters and ``p`` a
    function of them only, when both are non-constant; else ``[core]``."""
    if not uncertain or not core.free_symbols & uncertain or core.free_symbols <= uncertain:
        return [core]
    g, p = core.as_independent(*sorted(uncertain, key=str), as_Add=False)
    if not g.free_symbols or not p.free_symbols or p.free_symbols - uncertain:
        return [core]
    return [g, p]


def _expanded(c: float, factors: list, affine) -> list[tuple[float, tuple]]:
    """``c * prod(factors)`` as ``[(value, monomial)]``: each factor is affine in one
    premise (``affine(core) -> (index, scale, offset)``), the product expanded."""
    parts = [(c, ())]
    for f in factors:
        f0, fc, fcore = _split(f)
        idx, scale, offset = affine(fcore)
        ends = ((float(f0) + float(fc) * offset, ()), (float(fc) * scale, (idx,)))
        parts = [(v * a, tuple(sorted(mono + b))) for v, mono in parts for a, b in ends
                 if a != 0.0]
    return parts


def _relation(a: sp.Expr, b: sp.Expr) -> tuple[float, float] | None:
    """``(scale, offset)`` with ``a = scale * b + offset`` identically (scale != 0), if `a`
    equals `b` up to a constant factor (sign included) or an added constant; else None."""
    if a.free_symbols != b.free_symbols:
        return None
    for simplify in (sp.cancel, sp.simplify):
        diff = simplify(sp.expand(a - b))
        if not diff.free_symbols:
            return 1.0, float(diff)
        ratio = simplify(a / b)
        if not ratio.free_symbols and ratio != 0:
            return float(ratio), 0.0
    return None


def _fit_affine(AB: sp.Matrix, exprs, box, n: int, uncertain=(), nsamples: int = 64,
                seed: int = 1):
    """Write every entry as ``const + sum_i c_i z_i`` by least squares, checked; with
    `uncertain` parameters, an entry that is not affine may also take products ``z_i
    z_j`` of a premise of them and one free of them.  Returns ``(const, coef,
    monomials)``."""
    syms = sorted(set().union(AB.free_symbols, *(e.free_symbols for e in exprs)), key=str)
    missing = [str(s) for s in syms if s not in box]
    if missing:
        raise ValueError(f"symbols {missing} used in the premises are missing from the domain")
    uncertain = set(uncertain)
    mixed = [(i, j) for i, a in enumerate(exprs) for j, b in enumerate(exprs)
             if not a.free_symbols & uncertain and b.free_symbols
             and b.free_symbols <= uncertain]
    nsamples = max(nsamples, 4 * (1 + len(exprs) + len(mixed)))
    rng = np.random.default_rng(seed)
    pts = np.column_stack([rng.uniform(*box[s], nsamples) for s in syms]) \
        if syms else np.zeros((nsamples, 0))
    cols = [np.ones(nsamples)]
    for e in exprs:
        values = numeric_function(e, syms)(*pts.T)
        if not np.all(np.isfinite(values)):
            raise ValueError(f"premise {e} is not finite on the domain")
        cols.append(values)
    monomials = [(i,) for i in range(len(exprs))]
    bases = [(np.column_stack(cols), monomials)]
    if mixed:
        bases.append((np.column_stack(cols + [cols[1 + i] * cols[1 + j] for i, j in mixed]),
                      monomials + [tuple(sorted(t)) for t in mixed]))
    nrow, ncol = AB.shape
    const = np.zeros((nrow, ncol))
    coef = np.zeros((len(bases[-1][1]), nrow, ncol))
    for i in range(nrow):
        for j in range(ncol):
            entry = sp.sympify(AB[i, j])
            target = numeric_function(entry, syms)(*pts.T)
            for basis, _ in bases:
                sol, *_ = np.linalg.lstsq(basis, target, rcond=None)
                resid = np.max(np.abs(basis @ sol - target))
                if resid <= 1e-9 * max(1.0, np.max(np.abs(target))):
                    break
            else:
                what = "affine function" if not mixed else \
                    "affine function (or product of a measured and an uncertain premise)"
                raise ValueError(
                    f"{_entry_name(i, j, n)} = {entry} is not an {what} of the "
                    f"given premises {[str(e) for e in exprs]} (residual {resid:.3g}); add a "
                    "premise for it")
            sol[np.abs(sol) < 1e-12 * max(1.0, np.max(np.abs(sol)))] = 0.0
            const[i, j] = sol[0]
            coef[:len(sol) - 1, i, j] = sol[1:]
    used = [t for t in range(coef.shape[0]) if t < len(exprs) or np.any(coef[t])]
    monomials = bases[-1][1]
    return const, coef[used], [monomials[t] for t in used]


def _factor_drift(drift: sp.Matrix, states, B: sp.Matrix) -> sp.Matrix:
    """``A(x)`` with ``A(x) x = drift``, with the fewest distinct premises in ``[A B]``."""
    n = len(states)
    fixed = sp.zeros(n, n)
    choices = []                        # (row, [(column, coefficient), ...]) per term
    for i in range(n):
        rest = sp.Integer(0)
        for term in sp.Add.make_args(sp.expand(drift[i])):
            opts = [(j, sp.cancel(term / x)) for j, x in enumerate(states)
                    if sp.simplify(term.subs(x, 0)) == 0]
            if not opts:
                rest += term
            elif len(opts) == 1 or any(not c.free_symbols for _, c in opts):
                j, c = next(((j, c) for j, c in opts if not c.free_symbols), opts[0])
                fixed[i, j] += c
            else:
                choices.append((i, opts))
        for j, c in _split_along_states(rest, states):
            fixed[i, j] += c
    pick = _greedy_choice(choices)
    best = _assemble(fixed, choices, pick)
    best_cost = _premise_cost(best, B)
    improved = True
    while improved:                    # local search: change one term's state at a time
        improved = False
        for t, (_, opts) in enumerate(choices):
            for k in range(len(opts)):
                if k == pick[t]:
                    continue
                trial = pick[:t] + [k] + pick[t + 1:]
                A = _assemble(fixed, choices, trial)
                cost = _premise_cost(A, B)
                if cost < best_cost:
                    pick, best, best_cost, improved = trial, A, cost, True
    return best


def _split_along_states(rest: sp.Expr, states) -> list[tuple[int, sp.Expr]]:
    """``R(x) = sum_j [R(x_1..x_j, 0..) - R(x_1..x_j-1, 0..)]``, each bracket over x_j."""
    if rest == 0:
        return []
    zero = {x: 0 for x in states}
    out, prev = [], rest.subs(zero)
    for j, x in enumerate(states):
        zero.pop(x)
        cur = rest.subs(zero)
        diff = sp.simplify(cur - prev)
        if diff != 0:
            out.append((j, sp.cancel(diff / x)))
        prev = cur
    return out


def _greedy_choice(choices) -> list[int]:
    """For every term, the state whose coefficient's core the most terms can share."""
    counts: dict[str, int] = {}
    for _, opts in choices:
        for key in {str(_split(c)[2]) for _, c in opts}:
            counts[key] = counts.get(key, 0) + 1
    return [max(range(len(opts)), key=lambda k, o=opts: (
        counts[str(_split(o[k][1])[2])], -len(o[k][1].free_symbols))) for _, opts in choices]


def _assemble(fixed: sp.Matrix, choices, pick) -> sp.Matrix:
    A = fixed.copy()
    for (i, opts), k in zip(choices, pick, strict=True):
        j, c = opts[k]
        A[i, j] += c
    return A.applyfunc(sp.cancel)


def _premise_cost(A: sp.Matrix, B: sp.Matrix) -> tuple[int, int]:
    """(distinct premises of [A B], symbols in them): what the factorization minimises."""
    cores, *_ = _detect_premises(A.row_join(B))
    return len(cores), sum(len(c.free_symbols) for c in cores)
