# conic.py - LMI problems in conic form: equilibration, margins, infeasibility proofs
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
* :func:`verify_infeasibility` -- the numeric re-check of a dual
  infeasibility certificate, with numpy, independent of the solver.

The solvers are back ends of their own: :mod:`tsfuzzy.backend_clarabel`,
:mod:`tsfuzzy.backend_cvxpy` and :mod:`tsfuzzy.ipm`.

"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np
import scipy.linalg
import scipy.sparse as sps

__all__ = ['ConicProblem', 'ConicResult', 'InfeasibilityCertificate', 'equilibrate',
           'verify_infeasibility']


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
        names = ['t <= cap']
        if objective_cap is not None:
            extra_rows.append(sps.hstack([sps.csc_matrix(self.q[None, :]),
                                          sps.csc_matrix((1, 1))]))
            extra_b.append(objective_cap)
            names.append('objective <= cap')
        A = sps.vstack([sps.hstack([self.A, col])] + extra_rows, format='csc')
        q = np.zeros(self.nvar + 1)
        q[-1] = -1.0
        k = len(extra_b)
        return replace(self, A=A, b=np.concatenate([self.b, extra_b]), q=q,
                       sizes=self.sizes + (1,) * k, strict=self.strict + (False,) * k,
                       names=self.names + tuple(names),
                       col_scale=np.concatenate([self.col_scale, [1.0]]),
                       row_scale=np.concatenate([self.row_scale, np.ones(k)]),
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
    """One solve of a :class:`ConicProblem`: status, primal and dual points, statistics.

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


@dataclass(frozen=True)
class InfeasibilityCertificate:
    """A dual point proving that no solution exists, re-checked with numpy.

    For a conic problem ``b - A x in K``, a ``z`` in the dual cone with
    ``A'z = 0`` and ``b'z < 0`` proves that no ``x`` exists: ``z'(b - A x) =
    b'z < 0`` would contradict ``z's >= 0``.  In floating point ``A'z`` is only
    small: with ``r = A'z`` every solution would need
    ``|x| >= -b'z / |r|``, the ``radius`` below which none exists
    (in the solver's equilibrated coordinates, where the natural scale of a
    solution is 1).

    Attributes
    ----------
    gap : float
        ``b'z`` (negative), for ``z`` normalised to unit norm.
    residual : float
        ``|A'z|`` after projection onto ``A'z = 0`` and the dual cone.
    min_eig : float
        Smallest eigenvalue of the dual blocks (``>= 0``: in the dual cone).
    radius : float
        No solution exists with ``|x| < radius`` (scaled coordinates).
    valid : bool
        ``gap < -1e-9``, dual blocks PSD (to 1e-12) and ``radius >= 1e8``.
    z : ndarray
        The dual point, in the user's (unscaled) rows.

    Examples
    --------
    >>> from tsfuzzy.lmi import LMIProblem
    >>> lmi = LMIProblem()
    >>> t = lmi.scalar()
    >>> lmi.psd(t - np.ones((1, 1)))          # t >= 1
    >>> lmi.psd(-t)                           # t <= 0
    >>> prob = lmi.conic()
    >>> from tsfuzzy import solve_clarabel
    >>> res = solve_clarabel(prob)
    >>> res.status, verify_infeasibility(prob, res.z).valid
    ('infeasible', True)

    """

    gap: float
    residual: float
    min_eig: float
    radius: float
    valid: bool
    z: np.ndarray = field(repr=False)

    def __str__(self) -> str:
        verdict = "valid" if self.valid else "NOT valid"
        return (f"infeasibility certificate {verdict}: b'z = {self.gap:.3g}, |A'z| = "
                f"{self.residual:.3g}, smallest dual eigenvalue {self.min_eig:.3g}: no "
                f"solution of norm below {self.radius:.3g} (equilibrated coordinates)")


#: A certificate is accepted only if it excludes every solution of norm below this
#: (equilibrated coordinates, where solutions have entries of order 1).  A strict
#: solution with relative margin delta, normalised to margin 1, has a norm of about
#: 1/delta, so 1e8 excludes every strictly feasible point with a margin above about
#: 1e-8, the margin below which tsfuzzy takes no phase-I point as feasible either.
#: (Measured: a false certificate on a feasible problem near its feasibility boundary,
#: whose solutions have margins near 6e-5, reached 4.4e7; true ones 4e8 to 1e12.)
MIN_RADIUS = 1e8
#: Alternating projections onto A'z = 0 and the dual cone.
_ALTERNATIONS = 20
#: ``b'z`` must be this far below zero, and the dual blocks no further below PSD, for a
#: unit-norm ``z`` (far above the rounding of the products, far below any real gap).
_GAP_TOL = 1e-9
_EIG_TOL = 1e-12


def verify_infeasibility(prob: ConicProblem, z: np.ndarray | None,
                         b: np.ndarray | None = None) -> InfeasibilityCertificate | None:
    """Re-check a dual infeasibility certificate with numpy.

    ``z`` is projected onto ``A'z = 0`` (least squares) and onto the dual
    cone (negative eigenvalues of each block clipped), then ``b'z``, the
    remaining ``|A'z|`` and the radius below which no solution exists are
    computed.

    Parameters
    ----------
    prob : ConicProblem
        The problem (in its scaled coordinates).
    z : ndarray or None
        Candidate dual point (e.g. Clarabel's ``z`` on 'PrimalInfeasible').
    b : ndarray, optional
        Right-hand side to test (default ``prob.b``): give the constants
        without strictness margins to prove the strict LMIs infeasible.

    Returns
    -------
    InfeasibilityCertificate or None
        None if no usable ``z`` was given.

    Examples
    --------
    See :class:`InfeasibilityCertificate`.
    """
    if z is None or not np.all(np.isfinite(z)) or not np.any(z):
        return None
    b = prob.b if b is None else b
    A = prob.A
    z = np.asarray(z, dtype=float) / np.linalg.norm(z)
    project = _nullspace_projector(A)
    for _ in range(_ALTERNATIONS):          # alternate onto A'z = 0 and the dual cone
        z = _project_dual_cone(prob, project(z))
    norm = np.linalg.norm(z)
    if norm == 0:
        return None
    z = z / norm
    residual = float(np.linalg.norm(A.T @ z))
    gap = float(b @ z)
    min_eig = min(_block_min_eig(prob, z, i) for i in range(len(prob.sizes)))
    radius = np.inf if residual == 0 else -gap / residual
    valid = bool(gap < -_GAP_TOL and min_eig >= -_EIG_TOL and radius >= MIN_RADIUS)
    return InfeasibilityCertificate(gap, residual, float(min_eig), float(radius), valid,
                                    prob.row_scale * z)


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


def _smat_block(v: np.ndarray, p: int) -> np.ndarray:
    i, j = svec_indices(p)
    M = np.zeros((p, p))
    scale = np.where(i == j, 1.0, 1.0 / np.sqrt(2.0))
    M[i, j] = scale * v
    M[j, i] = scale * v
    return M


def _svec_block(M: np.ndarray) -> np.ndarray:
    i, j = svec_indices(M.shape[0])
    return np.where(i == j, 1.0, np.sqrt(2.0)) * M[i, j]


def _nullspace_projector(A: sps.csc_matrix):
    """``z -> z - A (A'A)^-1 A'z`` (the nearest point with ``A'z = 0``), with ``A'A``
    factored once and the solve refined once (normal equations square the condition)."""
    AtA = (A.T @ A).toarray()
    AtA[np.diag_indices_from(AtA)] += 1e-14 * max(1.0, float(np.max(np.diag(AtA), initial=0)))
    factor = scipy.linalg.cho_factor(AtA)

    def project(z: np.ndarray) -> np.ndarray:
        for _ in range(2):
            z = z - A @ scipy.linalg.cho_solve(factor, A.T @ z)
        return z

    return project


def _project_dual_cone(prob: ConicProblem, z: np.ndarray) -> np.ndarray:
    """Clip the negative eigenvalues of every block (the cones are self-dual)."""
    z = z.copy()
    for i, p in enumerate(prob.sizes):
        rows = prob.block_rows(i)
        if p == 1:
            z[rows] = np.maximum(z[rows], 0.0)
            continue
        w, V = np.linalg.eigh(_smat_block(z[rows], p))
        z[rows] = _svec_block((V * np.maximum(w, 0.0)) @ V.T)
    return z


def _block_min_eig(prob: ConicProblem, z: np.ndarray, i: int) -> float:
    rows = prob.block_rows(i)
    p = prob.sizes[i]
    if p == 1:
        return float(z[rows][0])
    return float(np.linalg.eigvalsh(_smat_block(z[rows], p))[0])
