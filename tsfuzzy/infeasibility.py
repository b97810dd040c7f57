# infeasibility.py - re-check of a dual proof of infeasibility
"""Infeasibility proofs, re-checked with numpy, independent of the solver.

For a conic problem ``b - A x in K`` (:class:`~tsfuzzy.conic.ConicProblem`), a
``z`` in the dual cone with ``A'z = 0`` and ``b'z < 0`` proves that no ``x``
exists.  :func:`verify_infeasibility` takes a solver's candidate ``z``,
projects it onto ``A'z = 0`` and the dual cone, and measures what it proves;
an :class:`~tsfuzzy.InfeasibleError` is raised only with such a check passed.
This module imports no solver.

"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import scipy.linalg
import scipy.sparse as sps

from .conic import ConicProblem, smat, svec

__all__ = ['InfeasibilityCertificate', 'verify_infeasibility', 'MIN_RADIUS']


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
    groups = prob.rows_by_size()
    for _ in range(_ALTERNATIONS):          # alternate onto A'z = 0 and the dual cone
        z = _project_dual_cone(groups, project(z))
    norm = np.linalg.norm(z)
    if norm == 0:
        return None
    z = z / norm
    residual = float(np.linalg.norm(A.T @ z))
    gap = float(b @ z)
    min_eig = _min_eig(groups, z)
    radius = np.inf if residual == 0 else -gap / residual
    valid = bool(gap < -_GAP_TOL and min_eig >= -_EIG_TOL and radius >= MIN_RADIUS)
    return InfeasibilityCertificate(gap, residual, float(min_eig), float(radius), valid,
                                    prob.row_scale * z)




#
# Private helpers
#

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


def _project_dual_cone(groups: list, z: np.ndarray) -> np.ndarray:
    """Clip the negative eigenvalues of every block (the cones are self-dual)."""
    z = z.copy()
    for p, rows in groups:
        if p == 1:
            z[rows] = np.maximum(z[rows], 0.0)
            continue
        w, V = np.linalg.eigh(smat(z[rows], p))
        z[rows] = svec((V * np.maximum(w, 0.0)[:, None, :]) @ V.transpose(0, 2, 1))
    return z


def _min_eig(groups: list, z: np.ndarray) -> float:
    """The smallest eigenvalue over every block of ``z``."""
    return min(float(np.min(z[rows])) if p == 1 else
               float(np.min(np.linalg.eigvalsh(smat(z[rows], p))[:, 0]))
               for p, rows in groups)
