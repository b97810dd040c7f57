# premise.py - bounded scalar nonlinearities and their sector memberships
"""Premise variables of Takagi-Sugeno models.

A premise is one scalar nonlinearity ``z(x, s)`` of a model, written in
sympy, together with the interval ``[lo, hi]`` it ranges over on the
validity domain.  Sector nonlinearity writes it exactly as the convex
combination ``z = w_lo * lo + w_hi * hi`` with the membership functions
``w_lo = (hi - z) / (hi - lo)`` and ``w_hi = 1 - w_lo``.

This module also computes the range of an expression over a box domain
(:func:`expression_range`), which is how premise bounds are found
automatically.

"""

from __future__ import annotations

import functools
import itertools
from collections.abc import Callable, Iterable, Mapping, Sequence

import numpy as np
import scipy.optimize
import sympy as sp
from scipy.stats import qmc

__all__ = ['Premise', 'premise', 'expression_range', 'function_range', 'as_domain',
           'numeric_function', 'as_expression']

#: Relative padding added to computed bounds so that they enclose the range
#: even after rounding in the optimiser (far below the 1e-6 tightness goal).
_BOUND_PAD = 1e-10


class Premise:
    """A bounded scalar nonlinearity with its sector membership functions.

    Parameters
    ----------
    expr : sympy expression or str
        The premise variable ``z`` as a function of state and scheduling
        symbols; a string is taken as a symbol name only (never evaluated,
        see :func:`as_expression`).
    bounds : (float, float), optional
        The interval ``(lo, hi)`` that `z` ranges over.  If omitted, use
        :meth:`bounded` to compute it over a domain.
    name : str, optional
        Name used in messages and plots (default: ``str(expr)``).

    Attributes
    ----------
    expr : sympy.Expr
        The expression.
    symbols : tuple of sympy.Symbol
        The free symbols of `expr`, sorted by name; the order of the
        positional arguments of :meth:`__call__`.
    bounds : (float, float) or None
        The interval of the premise.
    name : str
        The premise name.

    Notes
    -----
    Numeric evaluation is vectorised with :func:`sympy.lambdify` and exact at
    removable singularities: where a denominator factor linear in one symbol
    vanishes, the expression is replaced by its symbolic limit there, so
    ``sin(a)/a`` gives 1 and ``(1 - cos(a))/a`` gives 0 at ``a = 0``.

    Outside ``[lo, hi]`` the memberships are saturated to ``[0, 1]`` so that
    rule weights stay convex; the TS model is then no longer exact.

    Examples
    --------
    >>> import sympy as sp
    >>> a = sp.Symbol('a')
    >>> z = Premise(sp.sin(a) / a, bounds=(0.5, 1.0))
    >>> float(z(0.0))
    1.0
    >>> w_lo, w_hi = z.membership(0.75)
    >>> float(w_lo), float(w_hi)
    (0.5, 0.5)

    """

    def __init__(self, expr: sp.Expr | str, bounds: tuple[float, float] | None = None,
                 name: str | None = None) -> None:
        self.expr = as_expression(expr, "premise")
        if not self.expr.free_symbols:
            raise ValueError(
                f"premise {self.expr} is constant: a premise must depend on at "
                "least one state or scheduling symbol")
        self.symbols = tuple(sorted(self.expr.free_symbols, key=str))
        self.name = str(self.expr) if name is None else name
        self.bounds = None if bounds is None else _widen(_check_bounds(bounds, self.name))
        self._fun = numeric_function(self.expr, self.symbols)

    def __getstate__(self) -> dict:
        # the compiled function is rebuilt from the expression (pickling for processes)
        return {k: v for k, v in self.__dict__.items() if k != '_fun'}

    def __setstate__(self, state: dict) -> None:
        self.__dict__.update(state)
        self._fun = numeric_function(self.expr, self.symbols)

    def __call__(self, *args: np.ndarray | float) -> np.ndarray:
        """Evaluate the premise at values of :attr:`symbols` (broadcast)."""
        if len(args) != len(self.symbols):
            raise ValueError(
                f"premise {self.name} takes {len(self.symbols)} arguments "
                f"{[str(s) for s in self.symbols]}, got {len(args)}")
        return self._fun(*args)

    def evaluate(self, values: Mapping[sp.Symbol | str, np.ndarray | float]) -> np.ndarray:
        """Evaluate the premise from a mapping of symbols (or names) to values."""
        by_name = {str(k): v for k, v in values.items()}
        missing = [str(s) for s in self.symbols if str(s) not in by_name]
        if missing:
            raise ValueError(f"premise {self.name} needs a value for {missing}")
        return self(*(by_name[str(s)] for s in self.symbols))

    @property
    def centre(self) -> float:
        """Midpoint of the bounds."""
        lo, hi = self._require_bounds()
        return 0.5 * (lo + hi)

    @property
    def half_width(self) -> float:
        """Half the width of the bounds."""
        lo, hi = self._require_bounds()
        return 0.5 * (hi - lo)

    def membership(self, z: np.ndarray | float) -> tuple[np.ndarray, np.ndarray]:
        """Sector memberships ``(w_lo, w_hi)`` of premise values `z`.

        ``w_lo = (hi - z)/(hi - lo)``, saturated to ``[0, 1]``, and
        ``w_hi = 1 - w_lo``.
        """
        lo, hi = self._require_bounds()
        w_lo = np.clip((hi - np.asarray(z, dtype=float)) / (hi - lo), 0.0, 1.0)
        return w_lo, 1.0 - w_lo

    def bounded(self, domain: Mapping, **kwargs) -> Premise:
        """Return a copy with bounds computed over `domain`.

        Explicit bounds already set are kept.  Keywords are passed to
        :func:`expression_range`.
        """
        if self.bounds is not None:
            return self
        return Premise(self.expr, expression_range(self.expr, domain, name=self.name, **kwargs),
                       name=self.name)

    def _require_bounds(self) -> tuple[float, float]:
        if self.bounds is None:
            raise ValueError(f"premise {self.name} has no bounds; give bounds= or use "
                             ".bounded(domain)")
        return self.bounds

    def __repr__(self) -> str:
        bounds = "unbounded" if self.bounds is None else \
            f"in [{self.bounds[0]:.6g}, {self.bounds[1]:.6g}]"
        label = "" if self.name == str(self.expr) else f"{self.name} = "
        return f"Premise({label}{self.expr} {bounds})"


def premise(expr: sp.Expr | str, domain: Mapping | None = None,
            bounds: tuple[float, float] | None = None, name: str | None = None) -> Premise:
    """Create a premise, computing its bounds over `domain` if given.

    Parameters
    ----------
    expr : sympy expression or str
        The premise variable.
    domain : dict, optional
        Box domain ``{symbol: (lo, hi)}`` used to compute the bounds.
    bounds : (float, float), optional
        Explicit bounds; they override the domain.
    name : str, optional
        Premise name.

    Returns
    -------
    Premise

    Examples
    --------
    >>> import sympy as sp
    >>> x = sp.Symbol('x')
    >>> z = premise(x**2 - x, {x: (-1, 2)})
    >>> [round(b, 6) for b in z.bounds]
    [-0.25, 2.0]

    """
    z = Premise(expr, bounds=bounds, name=name)
    return z if domain is None else z.bounded(domain)


def as_domain(domain: Mapping, symbols: Iterable[sp.Symbol] = (),
              what: str = "the model") -> dict[sp.Symbol, tuple[float, float]]:
    """Validate a box domain and key it by symbol.

    Parameters
    ----------
    domain : dict
        ``{symbol or name: (lo, hi)}`` with finite ``lo <= hi``.
    symbols : iterable of sympy.Symbol
        Symbols that must be present in the domain.
    what : str
        What needs the symbols, for the error message.

    Returns
    -------
    dict
        ``{symbol: (lo, hi)}`` for every entry of `domain`, with string keys
        turned into symbols.

    Raises
    ------
    ValueError
        If an interval is malformed or a required symbol is missing.

    Examples
    --------
    >>> as_domain({'x': (-1, 1)})
    {x: (-1.0, 1.0)}

    """
    if not isinstance(domain, Mapping):
        raise TypeError(f"domain must be a mapping {{symbol: (lo, hi)}}, got {type(domain)}")
    out = {}
    for key, interval in domain.items():
        sym = sp.Symbol(key) if isinstance(key, str) else key
        if not isinstance(sym, sp.Symbol):
            raise TypeError(f"domain key {key!r} is not a sympy Symbol or a name")
        out[sym] = _check_bounds(interval, f"domain of {sym}")
    by_name = {str(s): s for s in out}
    result = dict(out)
    for sym in symbols:
        if sym not in out:
            if str(sym) in by_name:
                result[sym] = out[by_name[str(sym)]]
            else:
                raise ValueError(
                    f"symbol '{sym}' used in {what} is missing from the domain; "
                    f"give it an interval, e.g. domain[{sym}] = (lo, hi)")
    return result


def expression_range(expr: sp.Expr | str, domain: Mapping, name: str | None = None,
                     npoints: int = 4096, seed: int = 0) -> tuple[float, float]:
    """Range of a scalar expression over a box domain.

    Candidate extrema come from a grid of the box that includes its corners
    and centre (plus quasi-random points in high dimension); the best
    candidates are refined by bounded local optimisation (L-BFGS-B, which
    also explores the faces of the box), and the result is checked against
    an independent random sample.  The returned interval is padded by 1e-10
    relative to the width and the magnitude of the range (so that premises of
    any magnitude keep tight bounds), and a range that does not change sign
    keeps its sign.

    Parameters
    ----------
    expr : sympy expression or str
        The expression.
    domain : dict
        ``{symbol: (lo, hi)}`` for every free symbol of `expr`.
    name : str, optional
        Name of the expression for error messages.
    npoints : int
        Approximate number of grid points.
    seed : int
        Seed of the random enclosure check.

    Returns
    -------
    (float, float)
        The bounds ``(lo, hi)``.

    Raises
    ------
    ValueError
        If a symbol is missing from the domain, or the expression is
        unbounded or undefined somewhere in the box (the message names the
        point).

    Examples
    --------
    >>> import sympy as sp
    >>> a = sp.Symbol('a')
    >>> lo, hi = expression_range(sp.sin(a) / a, {a: (-sp.pi / 2, sp.pi / 2)})
    >>> round(lo, 9), round(hi, 9)
    (0.636619772, 1.0)

    """
    expr = as_expression(expr, "expression")
    name = str(expr) if name is None else name
    syms = tuple(sorted(expr.free_symbols, key=str))
    box = as_domain(domain, syms, what=f"premise {name}")
    if not syms:
        value = float(expr)
        return value, value
    lo_b = np.array([box[s][0] for s in syms])
    hi_b = np.array([box[s][1] for s in syms])
    fun = numeric_function(expr, syms)

    def f(points: np.ndarray) -> np.ndarray:
        return np.broadcast_to(fun(*points.T), points.shape[:1])

    _check_poles(expr, syms, box, name)
    return function_range(f, lo_b, hi_b, name, [str(s) for s in syms], npoints, seed)


def function_range(f: Callable, lo: np.ndarray, hi: np.ndarray, name: str = "function",
                   names: Sequence[str] | None = None, npoints: int = 4096,
                   seed: int = 0) -> tuple[float, float]:
    """Range of a vectorised numeric function over a box, like :func:`expression_range`.

    The enclosure of :func:`expression_range` without its symbolic checks:
    a grid with the corners and centre, an independent random sample, local
    refinement from the best candidates, and the padding.

    Parameters
    ----------
    f : callable
        ``f(points)`` with points of shape (N, d), returning shape (N,).
    lo, hi : array_like, shape (d,)
        The box.
    name : str
        Name of the function for error messages.
    names : sequence of str, optional
        Names of the coordinates (for error messages).
    npoints : int
        Approximate number of grid points.
    seed : int
        Seed of the random sample.

    Returns
    -------
    (float, float)

    Examples
    --------
    >>> lo, hi = function_range(lambda p: p[:, 0] * p[:, 1], [-1, 0], [2, 3])
    >>> round(lo, 6), round(hi, 6)             # padded by 1e-10 of the range
    (-3.0, 6.0)
    """
    lo_b, hi_b = np.asarray(lo, dtype=float), np.asarray(hi, dtype=float)
    names = [f"x{i}" for i in range(lo_b.size)] if names is None else list(names)
    cand = _candidates(lo_b, hi_b, npoints)
    values = f(cand)
    _check_finite(values, cand, names, name)
    sample = lo_b + (hi_b - lo_b) * np.random.default_rng(seed).random((2000, lo_b.size))
    sample_values = f(sample)
    _check_finite(sample_values, sample, names, name)
    cand = np.vstack([cand, sample])
    values = np.concatenate([values, sample_values])
    lo_v = _refine(f, cand, values, lo_b, hi_b, sign=1.0)
    hi_v = _refine(f, cand, values, lo_b, hi_b, sign=-1.0)
    return _padded(lo_v, hi_v)


def _padded(lo: float, hi: float) -> tuple[float, float]:
    """The range widened by a relative 1e-10 of its width and magnitude (whatever the
    magnitude: 1e-11 premises keep 1e-11 bounds), without changing the sign of a range
    that does not change sign (a minimum of 0 stays 0)."""
    pad = _BOUND_PAD * max(hi - lo, abs(lo), abs(hi))
    lo_p, hi_p = lo - pad, hi + pad
    if lo >= 0 > lo_p:
        lo_p = 0.0
    if hi <= 0 < hi_p:
        hi_p = 0.0
    return float(lo_p), float(hi_p)


def as_expression(expr, what: str = "expression") -> sp.Expr:
    """A real sympy expression from a sympy object, a number, or a symbol name.

    Strings are accepted only as symbol names (``'x1'``), never evaluated:
    ``sympify`` of a string runs Python, so expressions must be given as
    sympy objects.  Complex values (``I``) are refused.

    Parameters
    ----------
    expr : sympy expression, number or str
    what : str
        What the expression is, for messages.

    Returns
    -------
    sympy.Expr

    Raises
    ------
    ValueError
        For a string that is not a plain name, or a complex expression.

    Examples
    --------
    >>> as_expression('x1')
    x1
    >>> try:
    ...     as_expression('x1**2')
    ... except ValueError as err:
    ...     print(str(err)[:51])
    expression 'x1**2': a string may only name a symbol
    """
    if isinstance(expr, str):
        if not expr.isidentifier():
            raise ValueError(f"{what} {expr!r}: a string may only name a symbol; write the "
                             "expression with sympy objects (strings are never evaluated)")
        return sp.Symbol(expr)
    if not isinstance(expr, (sp.Basic, int, float, np.number)):
        raise TypeError(f"{what} must be a sympy expression or a number, got "
                        f"{type(expr).__name__}")
    out = sp.sympify(expr)
    if out.has(sp.I) or (out.is_number and out.is_real is False):
        raise ValueError(f"{what} {out} is complex: TS models need real expressions")
    return out


def numeric_function(expr: sp.Expr, symbols: Sequence[sp.Symbol]) -> Callable:
    """Vectorised numpy function of `expr`, exact at removable singularities.

    Parameters
    ----------
    expr : sympy expression
        The expression.
    symbols : sequence of sympy.Symbol
        Positional arguments of the returned function.

    Returns
    -------
    callable
        ``f(*arrays) -> ndarray`` broadcasting its arguments; floating-point
        warnings from the unused branch at a singular point are silenced.

    Examples
    --------
    >>> import numpy as np, sympy as sp
    >>> a = sp.Symbol('a')
    >>> f = numeric_function((1 - sp.cos(a)) / a, [a])
    >>> f(np.array([0.0, np.pi])).tolist()
    [0.0, 0.6366197723675814]

    """
    raw, scalar = _compiled(as_expression(expr, "expression"), tuple(symbols))

    def vectorised(*args):
        arrays = [np.asarray(a, dtype=float) for a in args]
        shape = np.broadcast_shapes(*(a.shape for a in arrays)) if arrays else ()
        with np.errstate(all='ignore'):
            value = raw(*arrays)
        return np.broadcast_to(np.asarray(value, dtype=float), shape).copy()

    def point(*args: float) -> float:
        # one point of plain floats (simulation right-hand sides): Piecewise branches are
        # evaluated lazily; math errors (a pole) give numpy's inf/nan instead
        try:
            return float(scalar(*args))
        except (ZeroDivisionError, ValueError, OverflowError):
            return float(vectorised(*args))

    def fun(*args):
        if all(isinstance(a, (float, int)) for a in args):
            return np.array(point(*args))
        return vectorised(*args)

    fun.point = point            # plain-float evaluation of one point
    return fun


#
# Private helpers
#

@functools.lru_cache(maxsize=4096)
def _compiled(expr: sp.Expr, symbols: tuple) -> tuple[Callable, Callable]:
    """The numpy and math functions of `expr`, its removable singularities replaced by
    their limits; kept per expression (the limits are sympy's, the slow part of building a
    model, and a mission's models share most of their premises and entries)."""
    regular = _regularize(_elementary(expr))
    return (sp.lambdify(list(symbols), regular, modules='numpy'),
            sp.lambdify(list(symbols), regular, modules='math'))


def _check_bounds(bounds, what: str) -> tuple[float, float]:
    try:
        lo, hi = (float(b) for b in bounds)
    except (TypeError, ValueError):
        raise ValueError(f"{what}: bounds must be two numbers (lo, hi), got {bounds!r}") from None
    if not (np.isfinite(lo) and np.isfinite(hi)):
        raise ValueError(f"{what}: bounds must be finite, got ({lo}, {hi})")
    if lo > hi:
        raise ValueError(f"{what}: bounds ({lo}, {hi}) have the lower bound above the upper")
    return lo, hi


def _widen(bounds: tuple[float, float]) -> tuple[float, float]:
    """Give a degenerate interval a tiny width so that memberships are defined."""
    lo, hi = bounds
    eps = _BOUND_PAD * (max(abs(lo), abs(hi)) or 1.0)
    return (lo - eps, hi + eps) if hi - lo < eps else (lo, hi)


def _elementary(expr: sp.Expr) -> sp.Expr:
    """Functions with singularities written as quotients, so that they show as
    denominators: ``sinc(a) = sin(a)/a``, ``tan = sin/cos``, ``cot``, ``sec``, ``csc``."""
    rules = {sp.sinc: lambda a: sp.sin(a) / a, sp.tan: lambda a: sp.sin(a) / sp.cos(a),
             sp.cot: lambda a: sp.cos(a) / sp.sin(a), sp.sec: lambda a: 1 / sp.cos(a),
             sp.csc: lambda a: 1 / sp.sin(a)}
    for fn, rule in rules.items():
        expr = expr.replace(fn, rule)
    return expr


def _singular_factors(expr: sp.Expr) -> list[sp.Expr]:
    """Denominator factors of `expr` that depend on symbols."""
    _, den = sp.fraction(sp.together(_elementary(expr)))
    try:
        factors = [f for f, _ in sp.factor_list(den)[1]]
    except sp.PolificationFailed:
        factors = [den]
    return [f for f in factors if f.free_symbols]


def _linear_root(factor: sp.Expr) -> tuple[sp.Symbol, sp.Expr] | None:
    """(symbol, root) if `factor` is linear in one of its symbols."""
    for sym in sorted(factor.free_symbols, key=str):
        try:
            poly = sp.Poly(factor, sym)
        except sp.PolynomialError:
            continue
        if poly.degree() == 1:
            c1, c0 = poly.all_coeffs()
            if not c1.free_symbols:
                return sym, -c0 / c1
    return None


def _finite_limit(expr: sp.Expr, sym: sp.Symbol, root: sp.Expr) -> sp.Expr | None:
    try:
        lim = sp.limit(_elementary(expr), sym, root, '+-')
    except (NotImplementedError, ValueError):
        lim = sp.nan
    bad = (sp.oo, -sp.oo, sp.zoo, sp.nan)
    if lim.has(*bad) or lim.has(sp.AccumBounds) or lim.has(sp.Limit):
        return _rounded_limit(expr, sym, root)
    return lim


def _rounded_limit(expr: sp.Expr, sym: sp.Symbol, root: sp.Expr) -> sp.Expr | None:
    """The limit at a zero of a linear denominator whose numerator vanishes there up to
    the rounding of its floating-point constants (``(k(T) - 1.2e-11) / (T - T_s)`` with
    ``k(T_s)`` rounded to 1.2e-11): L'Hopital's rule, ``N'(root) / D'(root)``; None if
    the numerator does not vanish there (a true pole)."""
    num, den = sp.fraction(sp.together(_elementary(expr)))
    others = sorted((num.free_symbols | den.free_symbols) - {sym}, key=str)
    terms = sp.Add.make_args(sp.expand(num))
    rng = np.random.default_rng(0)
    for _ in range(3 if others else 1):     # other symbols: at a few generic values
        values = {o: sp.Float(rng.uniform(0.3, 0.9), 30) for o in others}
        at = [complex(sp.N(t.subs(values).subs(sym, root), 30)) for t in terms]
        size = sum(abs(v) for v in at)
        if size == 0 or abs(sum(at)) > 1e-12 * size:
            return None
    lim = sp.diff(num, sym).subs(sym, root) / sp.diff(den, sym).subs(sym, root)
    if lim.has(sp.oo, -sp.oo, sp.zoo, sp.nan):
        return None
    return sp.N(lim, 17) if others else sp.Float(complex(sp.N(lim, 30)).real, 17)


def _regularize(expr: sp.Expr, depth: int = 0) -> sp.Expr:
    """Replace removable singularities of `expr` by their limits (Piecewise)."""
    if depth > 3:
        return expr
    result = expr
    for factor in _singular_factors(expr):
        found = _linear_root(factor)
        if found is None:
            continue
        sym, root = found
        lim = _finite_limit(expr, sym, root)
        if lim is not None:
            result = sp.Piecewise((_regularize(lim, depth + 1), sp.Eq(sym, root)),
                                  (result, True))
    return result


@functools.lru_cache(maxsize=1024)
def _poles(expr: sp.Expr) -> tuple[sp.Expr, ...]:
    """Denominator factors whose zeros are not removable (kept per expression)."""
    poles = []
    for factor in _singular_factors(expr):
        found = _linear_root(factor)
        if found is None or _finite_limit(expr, *found) is None:
            poles.append(factor)
    return tuple(poles)


def _check_poles(expr, syms, box, name) -> None:
    """Raise if a non-removable denominator vanishes inside the box."""
    for factor in _poles(expr):
        fsyms = tuple(sorted(factor.free_symbols, key=str))
        g = numeric_function(factor, fsyms)
        lo_b = np.array([box[s][0] for s in fsyms])
        hi_b = np.array([box[s][1] for s in fsyms])
        pts = _candidates(lo_b, hi_b, 2048)
        vals = np.broadcast_to(g(*pts.T), pts.shape[:1])
        zero = None
        if np.any(vals == 0):
            zero = pts[np.argmax(vals == 0)]
        elif vals.min() < 0 < vals.max():
            a, b = pts[np.argmin(vals)], pts[np.argmax(vals)]
            t = scipy.optimize.brentq(lambda t, a=a, b=b, g=g: float(g(*(a + t * (b - a)))),
                                      0.0, 1.0)
            zero = a + t * (b - a)
        else:                    # a zero the denominator touches without changing sign
            zero = _touching_zero(g, pts, vals, lo_b, hi_b)
        if zero is not None:
            where = ", ".join(f"{s}={v:.6g}" for s, v in zip(fsyms, zero, strict=True))
            scale = np.maximum(np.abs(lo_b), np.abs(hi_b))
            if np.all(np.abs(zero) <= 1e-9 * np.maximum(scale, 1.0)):
                raise ValueError(
                    f"premise {name} is unbounded on the domain: its denominator {factor} "
                    f"vanishes at {where}; this is the origin, the operating point, which "
                    "the domain must contain: write the model so that this entry stays "
                    "bounded there (give A(x) and B(x) yourself to from_sympy), or check "
                    "that the origin is an equilibrium (tsfuzzy.operating_point)")
            raise ValueError(
                f"premise {name} is unbounded on the domain: its denominator {factor} "
                f"vanishes at {where}; shrink the domain so that it excludes this point")


def _touching_zero(g, pts, vals, lo_b, hi_b) -> np.ndarray | None:
    """A zero of a denominator of constant sign: |g| (smooth there) minimised locally from
    the smallest samples; the point where it reaches 0, or None."""
    sign = 1.0 if vals.max() > 0 else -1.0
    scale = max(float(np.abs(vals).max()), np.finfo(float).tiny)
    for start in pts[np.argsort(np.abs(vals))[:4]]:
        res = scipy.optimize.minimize(lambda y: sign * float(g(*y)) / scale, start,
                                      method='L-BFGS-B', bounds=list(zip(lo_b, hi_b, strict=True)),
                                      options={'ftol': 1e-15, 'gtol': 1e-12})
        if res.fun <= 1e-12:
            return res.x
    return None


def _check_finite(values, points, syms, name) -> None:
    bad = ~np.isfinite(values)
    if np.any(bad):
        p = points[np.argmax(bad)]
        where = ", ".join(f"{s}={v:.6g}" for s, v in zip(syms, p, strict=True))
        raise ValueError(f"premise {name} is undefined or unbounded on the domain: "
                         f"it evaluates to {values[np.argmax(bad)]} at {where}")


def _candidates(lo: np.ndarray, hi: np.ndarray, npoints: int) -> np.ndarray:
    """Grid over the box including corners and centre; Sobol points if high-dim."""
    d = lo.size
    k = int(np.floor(npoints ** (1.0 / d)))
    k = max(3, k if k % 2 else k - 1)   # odd, so that the centre is a grid point
    if k ** d <= 4 * npoints:
        axes = [np.linspace(a, b, k) for a, b in zip(lo, hi, strict=True)]
        return np.array(list(itertools.product(*axes)))
    corners = np.array(list(itertools.product(*zip(lo, hi, strict=True)))) \
        if d <= 12 else np.empty((0, d))
    sobol = qmc.Sobol(d, seed=0).random(npoints)
    return np.vstack([corners, lo + (hi - lo) * sobol, 0.5 * (lo + hi)[None]])


def _refine(f, cand, values, lo_b, hi_b, sign: float, nstarts: int = 6) -> float:
    """Minimise ``sign * f`` over the box, starting from the best candidates.

    The objective is shifted by the best candidate and scaled by the sampled spread, so
    that the optimiser's tolerances are relative whatever the premise's magnitude (a
    premise of 1e-11 is refined as finely as one of order one)."""
    order = np.argsort(sign * values)
    start = sign * values[order[0]]
    spread = float(np.ptp(values)) or max(abs(start), 1.0)
    best = 0.0                                  # in units of spread, relative to start
    free = hi_b > lo_b
    starts = cand[order[:nstarts]]

    def obj(y, base):
        p = base.copy()
        p[free] = y
        return (float(sign * f(p[None])[0]) - start) / spread

    for x0 in starts:
        if not np.any(free):
            break
        res = scipy.optimize.minimize(
            obj, x0[free], args=(x0,), method='L-BFGS-B',
            bounds=list(zip(lo_b[free], hi_b[free], strict=True)),
            options={'ftol': 1e-15, 'gtol': 1e-12, 'maxiter': 500})
        if np.isfinite(res.fun):
            best = min(best, float(res.fun))
    return sign * (start + spread * best)
