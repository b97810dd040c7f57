# conic.py - LMI problems in conic form: equilibration, margins, statuses
"""Conic form of an LMI problem and the numerics around its solution.

An :class:`~tsfuzzy.lmi.LMIProblem` becomes the conic program

    minimise q'x  subject to  s = b - A x  in  K = S_+^{p_1} x ... x R_+^{k}

(``s`` holds the LMI matrices in Clarabel's scaled upper-triangular ``svec``
layout).  This module works on that form:

* :func:`equilibrate` -- structure-preserving scaling: every variable scalar
  gets its own factor, every LMI block a diagonal *congruence* ``D M D``
  (Sylvester's law of inertia: definiteness is unchanged), the objective a
  scalar.  Solutions map back exactly.
* :meth:`ConicProblem.with_margin` -- the strictness margin ``t`` as a
  variable: ``M - t I >= 0`` on chosen blocks, maximised; this is both the
  phase-I (feasibility) problem and the back-off problem (maximise the
  margin with the objective capped just above its optimum).
* :func:`svec`, :func:`smat` -- the layout of the PSD blocks.

The re-check of an infeasibility proof is :mod:`tsfuzzy.infeasibility`.

The solvers are back ends of their own, behind the contract of
:mod:`tsfuzzy.solvers`.

"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np
import scipy.sparse as sps

__all__ = ['ConicProblem', 'ConicResult', 'equilibrate', 'svec', 'smat', 'symmetric_part',
           'OPTIMAL', 'OPTIMAL_INACCURATE', 'INFEASIBLE', 'INFEASIBLE_INACCURATE', 'UNBOUNDED',
           'UNBOUNDED_INACCURATE', 'ITERATION_LIMIT', 'TIME_LIMIT', 'SOLVER_ERROR',
           'STATUSES', 'SOLVED', 'PROVEN_INFEASIBLE']

# The statuses of a ConicResult (the solver contract of tsfuzzy.solvers)
OPTIMAL = 'optimal'
OPTIMAL_INACCURATE = 'optimal_inaccurate'
INFEASIBLE = 'infeasible'
INFEASIBLE_INACCURATE = 'infeasible_inaccurate'
UNBOUNDED = 'unbounded'
UNBOUNDED_INACCURATE = 'unbounded_inaccurate'
ITERATION_LIMIT = 'iteration_limit'
TIME_LIMIT = 'time_limit'
SOLVER_ERROR = 'solver_error'

#: Every status a back end may return.
STATUSES = (OPTIMAL, OPTIMAL_INACCURATE, INFEASIBLE, INFEASIBLE_INACCURATE, UNBOUNDED,
            UNBOUNDED_INACCURATE, ITERATION_LIMIT, TIME_LIMIT, SOLVER_ERROR)
#: Statuses that come with a primal point worth certifying.
SOLVED = frozenset({OPTIMAL, OPTIMAL_INACCURATE})
#: Statuses whose dual point is worth checking as an infeasibility proof.
PROVEN_INFEASIBLE = frozenset({INFEASIBLE, INFEASIBLE_INACCURATE})




@dataclass(frozen=True)
class ConicProblem:
    """``min q'x`` subject to ``b - A x`` in a product of PSD and non-negative cones.

    Attributes
    ----------
    A : scipy.sparse.csc_matrix, shape (nrows, nvar)
    b : ndarray, shape (nrows,)
    q : ndarray, shape (nvar,)
    sizes : tuple of int
        Matrix size ``p`` of every LMI block, in row order (``p = 1`` is a
        scalar inequality); block ``i`` holds ``p (p + 1) / 2`` rows.
    strict : tuple of bool
        Which blocks are strict inequalities of the design problem.
    names : tuple of str
        Block names (for messages).
    col_scale : ndarray, shape (nvar,)
        Scaling of the variables: ``x_user = col_scale * x``.
    row_scale : ndarray, shape (nrows,)
        Scaling of the rows: ``s = row_scale * s_user`` (a congruence per block).
    obj_scale : float
        ``q = obj_scale * col_scale * q_user``.

    Examples
    --------
    >>> from tsfuzzy.lmi import LMIProblem
    >>> lmi = LMIProblem()
    >>> t = lmi.scalar()
    >>> lmi.psd(t - 2.0 * np.ones((1, 1)), "t >= 2")
    >>> lmi.minimize(t)
    >>> prob = lmi.conic()
    >>> prob.sizes, prob.A.shape
    ((1,), (1, 1))
    >>> from tsfuzzy import solve_clarabel
    >>> res = solve_clarabel(prob)
    >>> res.status, round(float(prob.user_x(res.x)[0]), 6)
    ('optimal', 2.0)

    """

    A: sps.csc_matrix
    b: np.ndarray
    q: np.ndarray
    sizes: tuple
    strict: tuple
    names: tuple
    col_scale: np.ndarray
    row_scale: np.ndarray
    obj_scale: float = 1.0
    #: number of trailing variables added by :meth:`with_margin` (the margin t)
    n_extra: int = 0
    offsets: np.ndarray = field(default=None, repr=False)

    def __post_init__(self):
        if self.offsets is None:
            tri = np.array([p * (p + 1) // 2 for p in self.sizes], dtype=int)
            object.__setattr__(self, 'offsets', np.concatenate([[0], np.cumsum(tri)]))

    @property
    def nvar(self) -> int:
        return self.A.shape[1]

    def block_rows(self, i: int) -> slice:
        """Rows of block ``i``."""
        return slice(int(self.offsets[i]), int(self.offsets[i + 1]))

    def rows_by_size(self) -> list:
        """``(p, rows)`` for every block size ``p``, smallest first: the rows of its blocks
        in order, shape (blocks, p (p + 1) / 2), so that a size can be handled as one stack.

        Examples
        --------
        >>> import scipy.sparse as sps
        >>> prob = ConicProblem(sps.csc_matrix(np.ones((4, 1))), np.zeros(4), np.zeros(1),
        ...                     (2, 1), (False, False), ('S', 't'), np.ones(1), np.ones(4))
        >>> [(p, rows.tolist()) for p, rows in prob.rows_by_size()]
        [(1, [[3]]), (2, [[0, 1, 2]])]
        """
        by_size: dict[int, list[int]] = {}
        for i, p in enumerate(self.sizes):
            by_size.setdefault(int(p), []).append(i)
        return [(p, self.offsets[blocks].astype(int)[:, None] + np.arange(p * (p + 1) // 2))
                for p, blocks in sorted(by_size.items())]

    def diagonal_rows(self, blocks) -> np.ndarray:
        """Row indices of the diagonal entries of the given blocks."""
        out = [self.offsets[i] + _diag_positions(self.sizes[i]) for i in blocks]
        return np.concatenate(out).astype(int) if out else np.zeros(0, int)

    def user_x(self, x: np.ndarray) -> np.ndarray:
        """The user's variables from a solution of this (scaled) problem."""
        nv = self.nvar - self.n_extra
        return self.col_scale[:nv] * np.asarray(x)[:nv]

    def scaled(self, col_scale: np.ndarray, row_scale: np.ndarray,
               obj_scale: float) -> ConicProblem:
        """The problem in new coordinates (factors relative to the current ones)."""
        Dc = sps.diags(col_scale)
        Er = sps.diags(row_scale)
        return replace(self, A=sps.csc_matrix(Er @ self.A @ Dc), b=row_scale * self.b,
                       q=obj_scale * col_scale * self.q,
                       col_scale=self.col_scale * col_scale,
                       row_scale=self.row_scale * row_scale,
                       obj_scale=self.obj_scale * obj_scale)

    def with_margin(self, blocks, cap: float = 1.0,
                    objective_cap: float | None = None) -> ConicProblem:
        """Maximise a margin ``t``: ``M_i - t I >= 0`` on the given blocks, ``t <= cap``.

        Parameters
        ----------
        blocks : sequence of int
            Blocks that get the margin.
        cap : float
            Upper bound of ``t`` (the problem stays bounded).
        objective_cap : float, optional
            Keep the original objective ``q'x <= objective_cap`` (back-off);
            None drops the objective (phase I).

        Returns
        -------
        ConicProblem
            With one more variable, ``t``, last, and one or two more
            scalar rows (``t <= cap``, the objective cap) at the end.
        """
        rows = self.diagonal_rows(blocks)
        nrows = self.A.shape[0]
        col = sps.csc_matrix((np.ones(rows.size), (rows, np.zeros(rows.size, int))),
                             shape=(nrows, 1))
        extra_rows = [sps.csc_matrix(([1.0], ([0], [self.nvar])), shape=(1, self.nvar + 1))]
        extra_b = [cap]
        extra_scale = [1.0]
        names = ['t <= cap']
        if objective_cap is not None:
            # the row divided by its own size, like the equilibrated rows of the blocks
            size = max(abs(objective_cap), float(np.max(np.abs(self.q), initial=0.0))) or 1.0
            extra_rows.append(sps.hstack([sps.csc_matrix(self.q[None, :] / size),
                                          sps.csc_matrix((1, 1))]))
            extra_b.append(objective_cap / size)
            extra_scale.append(1.0 / size)
            names.append('objective <= cap')
        A = sps.vstack([sps.hstack([self.A, col])] + extra_rows, format='csc')
        q = np.zeros(self.nvar + 1)
        q[-1] = -1.0
        k = len(extra_b)
        return replace(self, A=A, b=np.concatenate([self.b, extra_b]), q=q,
                       sizes=self.sizes + (1,) * k, strict=self.strict + (False,) * k,
                       names=self.names + tuple(names),
                       col_scale=np.concatenate([self.col_scale, [1.0]]),
                       row_scale=np.concatenate([self.row_scale, extra_scale]),
                       obj_scale=1.0, n_extra=self.n_extra + 1, offsets=None)

    def restricted(self, nblocks: int) -> ConicProblem:
        """The first `nblocks` blocks only, without the extra variables (for certificates)."""
        rows = int(self.offsets[nblocks])
        nv = self.nvar - self.n_extra
        return replace(self, A=sps.csc_matrix(self.A[:rows, :nv]), b=self.b[:rows],
                       q=self.q[:nv], sizes=self.sizes[:nblocks],
                       strict=self.strict[:nblocks], names=self.names[:nblocks],
                       col_scale=self.col_scale[:nv], row_scale=self.row_scale[:rows],
                       n_extra=0, offsets=None)

    def shifted(self, blocks, shift: float) -> ConicProblem:
        """Subtract ``shift * I`` from the constants of the given blocks (``M >= shift I``)."""
        b = self.b.copy()
        b[self.diagonal_rows(blocks)] -= shift
        return replace(self, b=b)


@dataclass
class ConicResult:
    """One solve of a :class:`ConicProblem`: status, primal and dual points, statistics;
    ``rays``: further dual points worth checking as proofs of infeasibility (a diverging
    interior-point run's dual blocks at several sizes).

    Examples
    --------
    >>> ConicResult('optimal', np.zeros(1), np.zeros(1), 0.0).status
    'optimal'
    """

    status: str
    x: np.ndarray | None
    z: np.ndarray | None
    objective: float | None
    stats: dict = field(default_factory=dict)
    rays: tuple = ()


def equilibrate(prob: ConicProblem, columns: bool = True, iterations: int = 12
                ) -> ConicProblem:
    """Structure-preserving Ruiz equilibration of a conic problem.

    Alternately divides every variable (column) by the square root of its
    largest coefficient and applies to every LMI block the congruence
    ``D M D`` that divides each index by the square root of its largest
    entry (over the coefficients and the constant); the objective is
    normalised to a largest coefficient of 1.  Congruences keep every block's
    definiteness, so the scaled problem is equivalent to the original one.

    Parameters
    ----------
    prob : ConicProblem
    columns : bool
        Scale the variables too (False keeps the current variable scaling,
        e.g. one taken from a previous solution).
    iterations : int
        Ruiz sweeps.

    Returns
    -------
    ConicProblem

    Examples
    --------
    >>> from tsfuzzy.lmi import LMIProblem
    >>> lmi = LMIProblem()
    >>> X = lmi.symmetric(2)
    >>> lmi.psd(X - np.diag([1e4, 1e-4]))
    >>> lmi.minimize(lmi.trace(X))
    >>> prob = equilibrate(lmi.conic())
    >>> bool(np.max(np.abs(prob.b)) <= 1.0 + 1e-12)
    True

    """
    A = sps.csc_matrix(prob.A)
    b = prob.b.copy()
    nvar = A.shape[1]
    col_total = np.ones(nvar)
    row_total = np.ones(A.shape[0])
    index_of_row = _row_indices(prob)
    for _ in range(iterations):
        absA = abs(A)
        row_norm = np.maximum(np.asarray(absA.max(axis=1).todense()).ravel(), np.abs(b))
        # per block index: largest entry over its row and column of the block
        idx_norm = np.zeros(index_of_row.max(initial=-1) + 1)
        np.maximum.at(idx_norm, index_of_row[:, 0], row_norm)
        np.maximum.at(idx_norm, index_of_row[:, 1], row_norm)
        d = 1.0 / np.sqrt(np.where(idx_norm > 0, idx_norm, 1.0))
        r = d[index_of_row[:, 0]] * d[index_of_row[:, 1]]
        A = sps.csc_matrix(sps.diags(r) @ A)
        b = r * b
        row_total *= r
        if columns:
            cn = np.asarray(abs(A).max(axis=0).todense()).ravel()
            c = 1.0 / np.sqrt(np.where(cn > 0, cn, 1.0))
            A = sps.csc_matrix(A @ sps.diags(c))
            col_total *= c
    q = col_total * prob.q
    qmax = float(np.max(np.abs(q))) if q.size else 0.0
    obj = 1.0 / qmax if qmax > 0 else 1.0
    return replace(prob, A=A, b=b, q=obj * q, col_scale=prob.col_scale * col_total,
                   row_scale=prob.row_scale * row_total, obj_scale=prob.obj_scale * obj)


#
# Private helpers
#

_SVEC_CACHE: dict[int, tuple[np.ndarray, np.ndarray]] = {}


def svec_indices(p: int) -> tuple[np.ndarray, np.ndarray]:
    """Row/col indices of the upper triangle in column-major order (Clarabel's svec)."""
    if p not in _SVEC_CACHE:
        rows = np.concatenate([np.arange(c + 1) for c in range(p)])
        cols = np.concatenate([np.full(c + 1, c) for c in range(p)])
        _SVEC_CACHE[p] = (rows, cols)
    return _SVEC_CACHE[p]


def _diag_positions(p: int) -> np.ndarray:
    i, j = svec_indices(p)
    return np.nonzero(i == j)[0]


def _row_indices(prob: ConicProblem):
    """For every row the global numbers of its two block indices (i, j)."""
    pairs = []
    base = 0
    for p in prob.sizes:
        i, j = svec_indices(p)
        pairs.append(np.column_stack([i + base, j + base]))
        base += p
    return np.vstack(pairs) if pairs else np.zeros((0, 2), int)


def smat(v: np.ndarray, p: int) -> np.ndarray:
    """The symmetric p x p matrix of a scaled upper-triangular ``svec`` vector (of every
    such vector along the last axis of a stack, in one gather).

    Parameters
    ----------
    v : ndarray, shape (..., p (p + 1) / 2)
    p : int

    Returns
    -------
    ndarray, shape (..., p, p)

    Examples
    --------
    >>> M = np.array([[1.0, 2.0], [2.0, 3.0]])
    >>> bool(np.allclose(smat(svec(M), 2), M))
    True
    >>> smat(np.stack([svec(M), svec(2 * M)]), 2).shape
    (2, 2, 2)
    """
    i, j = svec_indices(p)
    where = np.empty((p, p), dtype=int)
    where[i, j] = where[j, i] = np.arange(i.size)        # svec position of every entry
    scale = np.where(np.eye(p, dtype=bool), 1.0, 1.0 / np.sqrt(2.0))
    return np.take(np.asarray(v, dtype=float), where, axis=-1) * scale


def symmetric_part(M: np.ndarray) -> np.ndarray:
    """``(M + M')/2``, of one matrix or of a stack of them (the last two axes).

    Parameters
    ----------
    M : array_like, shape (..., p, p)

    Returns
    -------
    ndarray

    Examples
    --------
    >>> symmetric_part(np.array([[1.0, 2.0], [0.0, 1.0]])).tolist()
    [[1.0, 1.0], [1.0, 1.0]]
    """
    M = np.asarray(M, dtype=float)
    return 0.5 * (M + np.swapaxes(M, -1, -2))


def svec(M: np.ndarray) -> np.ndarray:
    """The scaled upper triangle of a symmetric matrix, column by column (Clarabel's
    ``svec``: off-diagonal entries times sqrt(2), so that ``svec(A) @ svec(B) =
    trace(A B)``), of every matrix along the last two axes of a stack.

    Parameters
    ----------
    M : ndarray, shape (..., p, p)

    Returns
    -------
    ndarray, shape (..., p (p + 1) / 2)

    Examples
    --------
    >>> A, B = np.array([[1.0, 2.0], [2.0, 3.0]]), np.eye(2)
    >>> float(svec(A) @ svec(B)) == float(np.trace(A @ B))
    True
    """
    i, j = svec_indices(M.shape[-1])
    return np.where(i == j, 1.0, np.sqrt(2.0)) * M[..., i, j]
