# backend_clarabel.py - Clarabel called directly on the sparse conic data
"""The Clarabel back end: a conic problem handed to Clarabel as it is.

No modelling layer in between: the sparse data of
:class:`~tsfuzzy.conic.ConicProblem` are Clarabel's, row for row (the PSD
blocks in Clarabel's scaled upper-triangular ``svec`` layout).  Statuses are
mapped to tsfuzzy's (:data:`tsfuzzy.STATUSES`).

"""

from __future__ import annotations

import time

import numpy as np
import scipy.sparse as sps

from .conic import (
    INFEASIBLE,
    INFEASIBLE_INACCURATE,
    ITERATION_LIMIT,
    OPTIMAL,
    OPTIMAL_INACCURATE,
    SOLVER_ERROR,
    TIME_LIMIT,
    UNBOUNDED,
    UNBOUNDED_INACCURATE,
    ConicProblem,
    ConicResult,
)

__all__ = ['solve_clarabel']


def solve_clarabel(prob: ConicProblem, settings: dict | None = None) -> ConicResult:
    """Solve a conic problem with Clarabel, called directly on the sparse data.

    Parameters
    ----------
    prob : ConicProblem
    settings : dict, optional
        Clarabel settings (``tol_gap_rel``, ``max_iter``, ...).

    Returns
    -------
    ConicResult
        ``status`` one of :data:`tsfuzzy.STATUSES` (Clarabel's iteration and
        time limits as ``ITERATION_LIMIT`` and ``TIME_LIMIT``); ``x`` and
        ``z`` are the solver's last iterates (in the problem's scaled
        coordinates) whenever they are finite.

    Examples
    --------
    See :class:`ConicProblem`.
    """
    import clarabel

    t0 = time.perf_counter()
    cones = _clarabel_cones(prob.sizes)
    opts = clarabel.DefaultSettings()
    opts.verbose = False
    # the LMIs of TS synthesis gain nothing from chordal decomposition and
    # it made Clarabel fail numerically on the AUV cost problem
    opts.chordal_decomposition_enable = False
    for key, val in (settings or {}).items():
        if not hasattr(opts, key):
            raise ValueError(f"unknown Clarabel setting {key!r}")
        setattr(opts, key, val)
    P = sps.csc_matrix((prob.nvar, prob.nvar))
    solver = clarabel.DefaultSolver(P, prob.q, prob.A, prob.b, cones, opts)
    t1 = time.perf_counter()
    sol = solver.solve()
    t2 = time.perf_counter()
    status = _CLARABEL_STATUS.get(str(sol.status), SOLVER_ERROR)
    x, z = np.array(sol.x), np.array(sol.z)
    stats = dict(solver='CLARABEL', backend='clarabel', setup_time=t1 - t0,
                 solve_time=t2 - t1, iterations=int(sol.iterations),
                 raw_status=str(sol.status), n_variables=prob.nvar - prob.n_extra,
                 n_rows=prob.A.shape[0], n_lmis=len(prob.sizes))
    return ConicResult(status, x if np.all(np.isfinite(x)) and x.size else None,
                       z if np.all(np.isfinite(z)) and z.size else None,
                       float(prob.q @ x) if np.all(np.isfinite(x)) else None, stats)


#
# Private helpers
#

_CLARABEL_STATUS = {
    'Solved': OPTIMAL, 'AlmostSolved': OPTIMAL_INACCURATE,
    'PrimalInfeasible': INFEASIBLE, 'AlmostPrimalInfeasible': INFEASIBLE_INACCURATE,
    'DualInfeasible': UNBOUNDED, 'AlmostDualInfeasible': UNBOUNDED_INACCURATE,
    'MaxIterations': ITERATION_LIMIT, 'MaxTime': TIME_LIMIT,
}


def _clarabel_cones(sizes) -> list:
    import clarabel

    cones, run = [], 0
    for p in sizes:
        if p == 1:
            run += 1
            continue
        if run:
            cones.append(clarabel.NonnegativeConeT(run))
            run = 0
        cones.append(clarabel.PSDTriangleConeT(p))
    if run:
        cones.append(clarabel.NonnegativeConeT(run))
    return cones
