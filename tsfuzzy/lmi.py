# lmi.py - affine matrix expressions and a small LMI problem on Clarabel or cvxpy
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

import time
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np
import scipy.sparse as sps

__all__ = ['Affine', 'bmat', 'LMIProblem', 'LMISolution']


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
        return np.block([[np.asarray(b, dtype=float) for b in row] for row in filled])
    lifted = [[_lift(b, b.shape) for b in row] for row in filled]
    const = np.block([[b.const for b in row] for row in lifted])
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
        """Numeric value of an expression at the solution."""
        return expr.value(self.values) if isinstance(expr, Affine) else np.asarray(expr)


class LMIProblem:
    """Minimise a linear objective subject to PSD and non-negativity constraints.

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
        self._kinds: list[str] = []
        self.constraints: list[tuple[str, Affine]] = []
        self._objective: Affine | None = None

    # --- variables ---------------------------------------------------

    def _new(self, size: int, kind: str) -> int:
        self._sizes.append(size)
        self._kinds.append(kind)
        return len(self._sizes) - 1

    def symmetric(self, n: int) -> Affine:
        """A new symmetric n x n matrix variable."""
        k = self._new(n * (n + 1) // 2, 'sym')
        coef = np.zeros((n, n, n * (n + 1) // 2))
        i, j = np.triu_indices(n)
        idx = np.arange(i.size)
        coef[i, j, idx] = 1.0
        coef[j, i, idx] = 1.0
        return Affine(np.zeros((n, n)), {k: coef})

    def full(self, p: int, q: int) -> Affine:
        """A new p x q matrix variable."""
        k = self._new(p * q, 'full')
        return Affine(np.zeros((p, q)), {k: np.eye(p * q).reshape(p, q, p * q)})

    def scalar(self) -> Affine:
        """A new scalar variable (a 1 x 1 expression)."""
        return self.full(1, 1)

    def scaled(self, M) -> Affine:
        """A new scalar variable ``s`` times a constant matrix: ``s * M``."""
        M = np.asarray(M, dtype=float)
        k = self._new(1, 'full')
        return Affine(np.zeros(M.shape), {k: M[:, :, None].copy()})

    @staticmethod
    def trace(M: Affine) -> Affine:
        """Trace of a square expression as a 1 x 1 expression."""
        return Affine(np.trace(M.const).reshape(1, 1),
                      {k: np.trace(c, axis1=0, axis2=1)[None, None, :]
                       for k, c in M.terms.items()})

    # --- constraints and objective -------------------------------------

    def psd(self, M: Affine, name: str = "") -> None:
        """Constrain the symmetric expression ``M >= 0`` (PSD)."""
        if M.shape[0] != M.shape[1]:
            raise ValueError(f"PSD constraint {name!r} needs a square matrix, got {M.shape}")
        self.constraints.append((name, M))

    def minimize(self, objective: Affine) -> None:
        """Set the objective (a 1 x 1 expression) to minimise."""
        self._objective = objective

    @property
    def nvariables(self) -> int:
        return int(sum(self._sizes))

    # --- solving -----------------------------------------------------

    def solve(self, backend: str = 'clarabel', solver: str | None = None,
              settings: dict | None = None) -> LMISolution:
        """Solve with Clarabel directly (default) or through cvxpy.

        Parameters
        ----------
        backend : {'clarabel', 'cvxpy'}
            Direct sparse Clarabel interface, or cvxpy.
        solver : str, optional
            cvxpy solver name (backend 'cvxpy' only; default CLARABEL).
        settings : dict, optional
            Clarabel settings (``tol_gap_rel``, ``max_iter``, ...) or keyword
            arguments of ``cvxpy.Problem.solve``.

        Returns
        -------
        LMISolution
            ``status`` is one of 'optimal', 'optimal_inaccurate',
            'infeasible', 'infeasible_inaccurate', 'unbounded' or
            'solver_error'.
        """
        if backend == 'clarabel':
            return self._solve_clarabel(settings or {})
        if backend == 'cvxpy':
            return self._solve_cvxpy(solver, settings or {})
        raise ValueError(f"unknown backend {backend!r}; use 'clarabel' or 'cvxpy'")

    def conic_data(self):
        """Clarabel data ``(P, q, A, b, cones)`` of ``min q'x, Ax + s = b, s in K``."""
        import clarabel

        offsets = np.concatenate([[0], np.cumsum(self._sizes)]).astype(int)
        nvar = int(offsets[-1])
        rows, cols, vals, b = [], [], [], []
        cones = []
        nrow = 0
        scalar_group = []
        for _, M in self.constraints:
            p = M.shape[0]
            iu, ju = _svec_indices(p)
            scale = np.where(iu == ju, 1.0, np.sqrt(2.0))
            b.append(scale * M.const[iu, ju])
            for k, c in M.terms.items():
                block = -(scale[:, None] * c[iu, ju, :])
                r, cc = np.nonzero(block)
                rows.append(r + nrow)
                cols.append(cc + offsets[k])
                vals.append(block[r, cc])
            nrow += iu.size
            if p == 1:
                scalar_group.append(1)
            else:
                if scalar_group:
                    cones.append(clarabel.NonnegativeConeT(len(scalar_group)))
                    scalar_group = []
                cones.append(clarabel.PSDTriangleConeT(p))
        if scalar_group:
            cones.append(clarabel.NonnegativeConeT(len(scalar_group)))
        A = sps.csc_matrix((np.concatenate(vals) if vals else [],
                            (np.concatenate(rows) if rows else [],
                             np.concatenate(cols) if cols else [])), shape=(nrow, nvar))
        q = np.zeros(nvar)
        if self._objective is not None:
            for k, c in self._objective.terms.items():
                q[offsets[k]:offsets[k + 1]] += c[0, 0]
        P = sps.csc_matrix((nvar, nvar))
        return P, q, A, np.concatenate(b) if b else np.zeros(0), cones

    def _unpack(self, x: np.ndarray) -> dict[int, np.ndarray]:
        offsets = np.concatenate([[0], np.cumsum(self._sizes)]).astype(int)
        return {k: np.asarray(x[offsets[k]:offsets[k + 1]], dtype=float)
                for k in range(len(self._sizes))}

    def _objective_value(self, values) -> float | None:
        return None if self._objective is None else float(self._objective.value(values)[0, 0])

    def _solve_clarabel(self, settings: dict) -> LMISolution:
        import clarabel

        t0 = time.perf_counter()
        P, q, A, b, cones = self.conic_data()
        opts = clarabel.DefaultSettings()
        opts.verbose = False
        # the LMIs of TS synthesis gain nothing from chordal decomposition and
        # it made Clarabel fail numerically on the AUV cost problem
        opts.chordal_decomposition_enable = False
        for key, val in settings.items():
            if not hasattr(opts, key):
                raise ValueError(f"unknown Clarabel setting {key!r}")
            setattr(opts, key, val)
        solver = clarabel.DefaultSolver(P, q, A, b, cones, opts)
        t1 = time.perf_counter()
        sol = solver.solve()
        t2 = time.perf_counter()
        status = _CLARABEL_STATUS.get(str(sol.status), 'solver_error')
        x = np.array(sol.x)
        # after a numerical failure the last iterate is returned too (flagged): callers
        # that verify it independently (tsfuzzy.pdc) may still use it
        usable = status.startswith('optimal') or (status == 'solver_error'
                                                  and x.size and np.all(np.isfinite(x)))
        values = self._unpack(x) if usable else None
        stats = dict(solver='CLARABEL', backend='clarabel', setup_time=t1 - t0,
                     solve_time=t2 - t1, solver_time=float(sol.solve_time),
                     iterations=int(sol.iterations), raw_status=str(sol.status),
                     n_variables=A.shape[1], n_rows=A.shape[0], n_lmis=len(self.constraints),
                     last_iterate=status == 'solver_error' and values is not None)
        obj = self._objective_value(values) if values is not None else None
        return LMISolution(status, values, obj, stats)

    def _solve_cvxpy(self, solver: str | None, settings: dict) -> LMISolution:
        import cvxpy as cp

        t0 = time.perf_counter()
        var = [cp.Variable(s) for s in self._sizes]

        def expr(M: Affine):
            p, q = M.shape
            out = M.const
            for k, c in M.terms.items():
                out = out + cp.reshape(c.reshape(p * q, -1) @ var[k], (p, q), order='C')
            return out

        cons = []
        for _, M in self.constraints:
            E = expr(M)
            cons.append(E >= 0 if M.shape == (1, 1) else 0.5 * (E + E.T) >> 0)
        obj = cp.Minimize(expr(self._objective)[0, 0]) if self._objective is not None \
            else cp.Minimize(0)
        prob = cp.Problem(obj, cons)
        t1 = time.perf_counter()
        name = solver or 'CLARABEL'
        try:
            prob.solve(solver=name, **settings)
            status = prob.status
        except cp.error.SolverError as err:
            status = 'solver_error'
            raw = str(err)
        else:
            raw = prob.status
        t2 = time.perf_counter()
        ok = status in ('optimal', 'optimal_inaccurate')
        values = {k: np.asarray(v.value, dtype=float).ravel() for k, v in enumerate(var)} \
            if ok else None
        st = prob.solver_stats
        stats = dict(solver=name, backend='cvxpy', setup_time=t1 - t0, solve_time=t2 - t1,
                     solver_time=getattr(st, 'solve_time', None) if st else None,
                     compilation_time=getattr(prob, 'compilation_time', None),
                     iterations=getattr(st, 'num_iters', None) if st else None,
                     raw_status=raw, n_lmis=len(self.constraints))
        status = status if status in _STATUSES else 'solver_error'
        return LMISolution(status, values, self._objective_value(values) if ok else None, stats)


#
# Private helpers
#

_STATUSES = ('optimal', 'optimal_inaccurate', 'infeasible', 'infeasible_inaccurate',
             'unbounded', 'unbounded_inaccurate', 'solver_error')
_CLARABEL_STATUS = {
    'Solved': 'optimal', 'AlmostSolved': 'optimal_inaccurate',
    'PrimalInfeasible': 'infeasible', 'AlmostPrimalInfeasible': 'infeasible_inaccurate',
    'DualInfeasible': 'unbounded', 'AlmostDualInfeasible': 'unbounded_inaccurate',
}


def _is_block(b) -> bool:
    return b is not None and not (np.isscalar(b) and b == 0)


def _lift(x, shape) -> Affine:
    if isinstance(x, Affine):
        if x.shape != tuple(shape):
            raise ValueError(f"shape mismatch: {x.shape} vs {tuple(shape)}")
        return x
    arr = np.broadcast_to(np.asarray(x, dtype=float), shape)
    return Affine(np.array(arr))


_SVEC_CACHE: dict[int, tuple[np.ndarray, np.ndarray]] = {}


def _svec_indices(p: int) -> tuple[np.ndarray, np.ndarray]:
    """Row/col indices of the upper triangle in column-major order (Clarabel's svec)."""
    if p not in _SVEC_CACHE:
        rows = np.concatenate([np.arange(c + 1) for c in range(p)])
        cols = np.concatenate([np.full(c + 1, c) for c in range(p)])
        _SVEC_CACHE[p] = (rows, cols)
    return _SVEC_CACHE[p]
