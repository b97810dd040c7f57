# backend_cvxpy.py - any cvxpy solver on the same conic data
"""The cvxpy back end: the conic problem rebuilt in cvxpy, for any solver it knows.

The same (equilibrated) data as the Clarabel back end: ``s = b - A x`` with
every PSD block reassembled as a symmetric matrix expression.  Dual points
are not returned: tsfuzzy decides infeasibility with Clarabel's certificate.

"""

from __future__ import annotations

import time

import numpy as np
import scipy.sparse as sps

from .conic import ITERATION_LIMIT, SOLVER_ERROR, STATUSES, ConicProblem, ConicResult, svec_indices

__all__ = ['solve_cvxpy', 'installed_solvers']


def solve_cvxpy(prob: ConicProblem, solver: str, settings: dict | None = None) -> ConicResult:
    """Solve a conic problem with any cvxpy solver (the same scaled data).

    Parameters
    ----------
    prob : ConicProblem
    solver : str
        cvxpy solver name ("CLARABEL", "SCS", ...).
    settings : dict, optional
        Keyword arguments of ``cvxpy.Problem.solve``.

    Returns
    -------
    ConicResult
        As :func:`solve_clarabel`; ``z`` is None (infeasibility is decided
        by tsfuzzy with Clarabel's certificate).

    Examples
    --------
    >>> from tsfuzzy.lmi import LMIProblem
    >>> lmi = LMIProblem()
    >>> X = lmi.symmetric(2)
    >>> lmi.psd(X - np.eye(2))
    >>> lmi.minimize(lmi.trace(X))
    >>> res = solve_cvxpy(lmi.conic(), "CLARABEL")
    >>> res.status, round(res.objective, 5)
    ('optimal', 2.0)

    """
    import cvxpy as cp

    t0 = time.perf_counter()
    x = cp.Variable(prob.nvar)
    s = prob.b - prob.A @ x
    cons = []
    for i, p in enumerate(prob.sizes):
        rows = prob.block_rows(i)
        if p == 1:
            cons.append(s[rows] >= 0)
        else:
            cons.append(_smat(s[rows], p) >> 0)
    problem = cp.Problem(cp.Minimize(prob.q @ x), cons)
    t1 = time.perf_counter()
    try:
        problem.solve(solver=solver, **(settings or {}))
        status, raw = problem.status, problem.status
    except cp.error.SolverError as err:
        status, raw = SOLVER_ERROR, str(err)
    t2 = time.perf_counter()
    xv = None if x.value is None else np.asarray(x.value, dtype=float)
    st = problem.solver_stats
    stats = dict(solver=solver, backend='cvxpy', setup_time=t1 - t0, solve_time=t2 - t1,
                 iterations=getattr(st, 'num_iters', None) if st else None,
                 compilation_time=getattr(problem, 'compilation_time', None),
                 raw_status=raw, n_variables=prob.nvar - prob.n_extra,
                 n_rows=prob.A.shape[0], n_lmis=len(prob.sizes))
    status = _CVXPY_STATUS.get(status, status if status in STATUSES else SOLVER_ERROR)
    return ConicResult(status, xv, None, None if xv is None else float(prob.q @ xv), stats)


def installed_solvers() -> list[str]:
    """The solvers cvxpy has installed (cvxpy's names, upper case).

    Returns
    -------
    list of str

    Examples
    --------
    >>> 'CLARABEL' in installed_solvers()
    True
    """
    import cvxpy as cp

    return list(cp.installed_solvers())


#
# Private helpers
#

#: cvxpy's statuses that are not tsfuzzy's (its user_limit: an iteration or time limit)
_CVXPY_STATUS = {'user_limit': ITERATION_LIMIT}


def _smat(v, p: int):
    """cvxpy: symmetric p x p matrix expression from an svec expression."""
    import cvxpy as cp

    i, j = svec_indices(p)
    scale = np.where(i == j, 1.0, 1.0 / np.sqrt(2.0))
    rows = np.concatenate([i * p + j, j * p + i])
    cols = np.concatenate([np.arange(i.size)] * 2)
    vals = np.concatenate([scale, scale])
    keep = np.ones(rows.size, bool)
    keep[i.size:] = i != j                 # diagonal entries once
    S = sps.csc_matrix((vals[keep], (rows[keep], cols[keep])), shape=(p * p, i.size))
    return cp.reshape(S @ v, (p, p), order='C')
