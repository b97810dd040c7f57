# lmi.py - affine matrix expressions and LMI problems
"""A lean LMI layer: affine matrix expressions, PSD constraints, two back ends.

LMI criteria are written once with ordinary operators (``A @ X + X @ A.T``,
:func:`bmat`).  Applied to :class:`Affine` variables they build constraints
for the solver; applied to numpy arrays they evaluate the same matrices
numerically, which is how certificates are computed independently of the
solver.

The default back end sends the problem straight to Clarabel as sparse conic
data (no modelling layer in between: the data are assembled with numpy);
``backend='cvxpy'`` builds the same problem in cvxpy for any solver cvxpy
knows.

"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np
import scipy.sparse as sps

from .conic import SOLVED, ConicProblem, equilibrate, svec_indices
from .solvers import get_solver, solve

__all__ = ['Affine', 'bmat', 'value_of', 'LMIProblem', 'LMISolution']


class Affine:
    """Affine matrix expression ``const + sum_v coef_v @ value_v``.

    Parameters
    ----------
    const : ndarray, shape (p, q)
        Constant part.
    terms : dict
        ``{variable id: coef}`` with ``coef`` of shape ``(p, q, size)``, the
        derivative of the expression with respect to the variable's scalars.

    Examples
    --------
    >>> lmi = LMIProblem()
    >>> X = lmi.symmetric(2)
    >>> E = np.array([[1.0, 2.0], [0.0, 1.0]]) @ X
    >>> E.shape
    (2, 2)

    """

    __array_ufunc__ = None   # make numpy defer to our reflected operators

    def __init__(self, const: np.ndarray, terms: dict[int, np.ndarray] | None = None) -> None:
        self.const = np.asarray(const, dtype=float)
        self.terms = {} if terms is None else terms

    @property
    def shape(self) -> tuple[int, int]:
        return self.const.shape

    @property
    def T(self) -> Affine:
        return Affine(self.const.T, {k: c.transpose(1, 0, 2) for k, c in self.terms.items()})

    def __add__(self, other) -> Affine:
        other = _lift(other, self.shape)
        terms = dict(self.terms)
        for k, c in other.terms.items():
            terms[k] = terms[k] + c if k in terms else c
        return Affine(self.const + other.const, terms)

    __radd__ = __add__

    def __neg__(self) -> Affine:
        return Affine(-self.const, {k: -c for k, c in self.terms.items()})

    def __sub__(self, other) -> Affine:
        return self + (-_lift(other, self.shape))

    def __rsub__(self, other) -> Affine:
        return (-self) + other

    def __mul__(self, scalar: float) -> Affine:
        scalar = float(scalar)
        return Affine(scalar * self.const, {k: scalar * c for k, c in self.terms.items()})

    __rmul__ = __mul__

    def __matmul__(self, M) -> Affine:
        M = np.asarray(M, dtype=float)
        return Affine(self.const @ M, {k: np.einsum('pqv,qr->prv', c, M)
                                       for k, c in self.terms.items()})

    def __rmatmul__(self, M) -> Affine:
        M = np.asarray(M, dtype=float)
        return Affine(M @ self.const, {k: np.einsum('ap,pqv->aqv', M, c)
                                       for k, c in self.terms.items()})

    def value(self, values: dict[int, np.ndarray]) -> np.ndarray:
        """Numeric value for variable values ``{id: flat vector}``."""
        out = self.const.copy()
        for k, c in self.terms.items():
            out += c @ values[k]
        return out


def bmat(rows: Sequence[Sequence]) -> Affine | np.ndarray:
    """Block matrix of arrays and :class:`Affine` expressions.

    ``None`` or the scalar 0 stands for a zero block, sized from its row and
    column.  With no :class:`Affine` block the result is a plain ndarray
    (:func:`numpy.block`).

    Parameters
    ----------
    rows : list of lists
        Blocks, row by row; every row and column needs one sized block.

    Returns
    -------
    Affine or ndarray

    Examples
    --------
    >>> bmat([[np.eye(2), None], [None, 3 * np.ones((1, 1))]]).tolist()
    [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 3.0]]

    """
    heights = [next(b.shape[0] for b in row if _is_block(b)) for row in rows]
    widths = [next(row[j].shape[1] for row in rows if _is_block(row[j]))
              for j in range(len(rows[0]))]
    filled = [[b if _is_block(b) else np.zeros((h, w)) for b, w in zip(row, widths, strict=True)]
              for row, h in zip(rows, heights, strict=True)]
    if not any(isinstance(b, Affine) for row in filled for b in row):
        return _blocks([[np.asarray(b, dtype=float) for b in row] for row in filled],
                       heights, widths)
    lifted = [[_lift(b, b.shape) for b in row] for row in filled]
    const = _blocks([[b.const for b in row] for row in lifted], heights, widths)
    keys = {k for row in lifted for b in row for k in b.terms}
    terms = {}
    for k in keys:
        size = next(b.terms[k].shape[2] for row in lifted for b in row if k in b.terms)
        terms[k] = np.concatenate([
            np.concatenate([b.terms.get(k, np.zeros(b.shape + (size,))) for b in row], axis=1)
            for row in lifted], axis=0)
    return Affine(const, terms)


@dataclass
class LMISolution:
    """Result of :meth:`LMIProblem.solve`.

    Examples
    --------
    >>> lmi = LMIProblem()
    >>> t = lmi.scalar()
    >>> lmi.psd(t - np.ones((1, 1)))
    >>> lmi.minimize(t)
    >>> sol = lmi.solve()
    >>> sol.status, round(float(sol.value(t)[0, 0]), 6)
    ('optimal', 1.0)
    """

    status: str
    values: dict[int, np.ndarray] | None
    objective: float | None
    stats: dict = field(default_factory=dict)

    def value(self, expr: Affine | np.ndarray) -> np.ndarray:
        """Numeric value of an expression (or a list or dict of them) at the solution."""
        return value_of(expr, self.values)


def value_of(expr, values: dict) -> np.ndarray | dict:
    """The numeric value of an expression, or of a list (stacked) or dict of expressions.

    Parameters
    ----------
    expr : Affine, array_like, list or dict
        Affine expressions or constants; a list is stacked into one array, a
        dict keeps its keys.
    values : dict
        Values of the variables (:meth:`LMIProblem.unpack`).

    Returns
    -------
    ndarray or dict

    Examples
    --------
    >>> lmi = LMIProblem()
    >>> t = lmi.scalar()
    >>> value_of({'a': [t, 2 * t], 'b': np.eye(1)}, lmi.unpack(np.array([3.0])))['a'].tolist()
    [[[3.0]], [[6.0]]]
    """
    if isinstance(expr, dict):
        return {k: value_of(v, values) for k, v in expr.items()}
    if isinstance(expr, list):
        return np.array([value_of(e, values) for e in expr])
    return expr.value(values) if isinstance(expr, Affine) else np.asarray(expr, dtype=float)


class LMIProblem:
    """Minimise a linear objective subject to PSD and non-negativity constraints.

    Constraints are ``M >= 0`` (PSD; 1 x 1 blocks are scalar inequalities),
    flagged strict or not.  :meth:`conic` gives the problem in conic form
    (:class:`tsfuzzy.conic.ConicProblem`), where it is equilibrated, given
    margins and solved; :meth:`solve` is the one-call shortcut.

    Examples
    --------
    >>> lmi = LMIProblem()
    >>> X = lmi.symmetric(2)
    >>> lmi.psd(X - np.diag([1.0, 2.0]))
    >>> lmi.minimize(lmi.trace(X))
    >>> sol = lmi.solve()
    >>> sol.status, round(sol.objective, 6)
    ('optimal', 3.0)

    """

    def __init__(self) -> None:
        self._sizes: list[int] = []
        self.constraints: list[tuple[str, Affine, bool]] = []
        self._objective: Affine | None = None

    # --- variables ---------------------------------------------------

    def _new(self, size: int) -> int:
        self._sizes.append(size)
        return len(self._sizes) - 1

    def symmetric(self, n: int) -> Affine:
        """A new symmetric n x n matrix variable."""
        k = self._new(n * (n + 1) // 2)
        coef = np.zeros((n, n, n * (n + 1) // 2))
        i, j = np.triu_indices(n)
        idx = np.arange(i.size)
        coef[i, j, idx] = 1.0
        coef[j, i, idx] = 1.0
        return Affine(np.zeros((n, n)), {k: coef})

    def full(self, p: int, q: int) -> Affine:
        """A new p x q matrix variable."""
        k = self._new(p * q)
        return Affine(np.zeros((p, q)), {k: np.eye(p * q).reshape(p, q, p * q)})

    def scalar(self) -> Affine:
        """A new scalar variable (a 1 x 1 expression)."""
        return self.full(1, 1)

    def scaled(self, M) -> Affine:
        """A new scalar variable ``s`` times a constant matrix: ``s * M``."""
        M = np.asarray(M, dtype=float)
        k = self._new(1)
        return Affine(np.zeros(M.shape), {k: M[:, :, None].copy()})

    @staticmethod
    def trace(M: Affine) -> Affine:
        """Trace of a square expression as a 1 x 1 expression."""
        return Affine(np.trace(M.const).reshape(1, 1),
                      {k: np.trace(c, axis1=0, axis2=1)[None, None, :]
                       for k, c in M.terms.items()})

    # --- constraints and objective -------------------------------------

    def psd(self, M: Affine, name: str = "", strict: bool = False) -> None:
        """Constrain the symmetric expression ``M >= 0`` (``M > 0`` if `strict`)."""
        if M.shape[0] != M.shape[1]:
            raise ValueError(f"PSD constraint {name!r} needs a square matrix, got {M.shape}")
        self.constraints.append((name, M, strict))

    def minimize(self, objective: Affine) -> None:
        """Set the objective (a 1 x 1 expression) to minimise."""
        self._objective = objective

    @property
    def nvariables(self) -> int:
        return int(sum(self._sizes))

    # --- conic form and solving ------------------------------------------

    def conic(self) -> ConicProblem:
        """The problem as sparse conic data ``min q'x, b - A x in K`` (unscaled).

        Strict constraints appear as their closure ``M >= 0``; margins are
        added in equilibrated coordinates (see :mod:`tsfuzzy.conic`).
        """
        offsets = self.offsets()
        nvar = int(offsets[-1])
        rows, cols, vals, b = [], [], [], []
        nrow = 0
        for _, M, _ in self.constraints:
            iu, ju = svec_indices(M.shape[0])
            scale = np.where(iu == ju, 1.0, np.sqrt(2.0))
            b.append(scale * M.const[iu, ju])
            for k, c in M.terms.items():
                block = -(scale[:, None] * c[iu, ju, :])
                r, cc = np.nonzero(block)
                rows.append(r + nrow)
                cols.append(cc + offsets[k])
                vals.append(block[r, cc])
            nrow += iu.size
        A = sps.csc_matrix((np.concatenate(vals) if vals else [],
                            (np.concatenate(rows) if rows else [],
                             np.concatenate(cols) if cols else [])), shape=(nrow, nvar))
        q = np.zeros(nvar)
        if self._objective is not None:
            for k, c in self._objective.terms.items():
                q[offsets[k]:offsets[k + 1]] += c[0, 0]
        return ConicProblem(A, np.concatenate(b) if b else np.zeros(0), q,
                            tuple(M.shape[0] for _, M, _ in self.constraints),
                            tuple(strict for _, _, strict in self.constraints),
                            tuple(name for name, _, _ in self.constraints),
                            np.ones(nvar), np.ones(nrow))

    def unpack(self, x: np.ndarray) -> dict[int, np.ndarray]:
        """Variable values ``{id: flat vector}`` from the user's solution vector."""
        offsets = self.offsets()
        return {k: np.asarray(x[offsets[k]:offsets[k + 1]], dtype=float)
                for k in range(len(self._sizes))}

    def objective_value(self, values) -> float | None:
        """Objective at variable values ``{id: flat vector}`` (None without objective)."""
        return None if self._objective is None else float(self._objective.value(values)[0, 0])

    def solve(self, solver: str = 'clarabel', settings: dict | None = None) -> LMISolution:
        """Solve once, equilibrated, with any back end of :func:`tsfuzzy.get_solver`.

        Strict constraints are solved as their closure: this is the plain
        solve, without the margins, back-off and certificates of
        :func:`tsfuzzy.pdc`.

        Parameters
        ----------
        solver : str
            ``"clarabel"`` (default), ``"ipm"``, or a cvxpy solver name.
        settings : dict, optional
            The back end's settings (Clarabel's ``tol_gap_rel``,
            ``max_iter``, ...; keyword arguments of ``cvxpy.Problem.solve``).

        Returns
        -------
        LMISolution
            ``status`` is one of :data:`tsfuzzy.STATUSES`.
        """
        get_solver(solver)                      # an unknown name is refused before any work
        prob = equilibrate(self.conic())
        res = solve(prob, solver, settings)
        ok = res.status in SOLVED and res.x is not None
        values = self.unpack(prob.user_x(res.x)) if ok else None
        return LMISolution(res.status, values,
                           self.objective_value(values) if ok else None, res.stats)

    @property
    def sizes(self) -> tuple[int, ...]:
        """The number of scalars of every variable block, in creation order."""
        return tuple(self._sizes)

    def offsets(self) -> np.ndarray:
        """Where each variable block starts in the solution vector (and the total)."""
        return np.concatenate([[0], np.cumsum(self._sizes)]).astype(int)


#
# Private helpers
#


def _is_block(b) -> bool:
    return b is not None and not (isinstance(b, (int, float, np.number)) and b == 0)


def _blocks(rows, heights, widths) -> np.ndarray:
    """The block matrix of equally sized rows and columns of arrays (what
    :func:`numpy.block` gives, by slice assignment: far faster for small blocks)."""
    out = np.empty((sum(heights), sum(widths)))
    top = 0
    for row, h in zip(rows, heights, strict=True):
        left = 0
        for b, w in zip(row, widths, strict=True):
            if b.shape != (h, w):
                raise ValueError(f"bmat: a block of shape {b.shape} where its row and column "
                                 f"need {(h, w)}")
            out[top:top + h, left:left + w] = b
            left += w
        top += h
    return out


def _lift(x, shape) -> Affine:
    if isinstance(x, Affine):
        if x.shape != tuple(shape):
            raise ValueError(f"shape mismatch: {x.shape} vs {tuple(shape)}")
        return x
    arr = np.broadcast_to(np.asarray(x, dtype=float), shape)
    return Affine(np.array(arr))
