"""The paper's guaranteed-cost LMIs, Eq. (24) of Kladis et al. (2025), in plain cvxpy.

This is the formulation a typical MATLAB/YALMIP script uses, transcribed as
printed: for every rule the (2n+m)-sized block

    [[Pi1_k + 2 alpha X, X C',    Y_k'  ],
     [C X,              -Q^-1,    0     ],
     [Y_k,               0,      -R^-1  ]] < 0,

and, for every pair k < m, the block with rows/columns (n, n, m, n, m)

    [[Pi2_km + 4 alpha X, X C', Y_m', X C', Y_k'],
     [C X, -Q^-1, ...], [Y_m, ., -R^-1, ...], [C X, ...], [Y_k, ..., -R^-1]] < 0

with Pi1_k = A_k X + X A_k' - B_k Y_k - Y_k' B_k' and
Pi2_km = A_k X + X A_k' + A_m X + X A_m' - B_k Y_m - Y_m' B_k' - B_m Y_k - Y_k' B_m',
C = I (the cost weights the whole error), plus [[eta, x0'], [x0, X]] >= 0.
The sign of the Y blocks is immaterial (congruence with diag(I, I, -I)).
It is the baseline of ``benchmarks/synthesis.py`` and of a test that the
compact form of tsfuzzy reaches the same optimum.
"""

import time

import cvxpy as cp
import numpy as np


def solve_eq24(A, B, Q, R, x0, alpha=0.0, pairs=True, solver="CLARABEL", eps=1e-7):
    """Minimise eta subject to Eq. (24); returns dict(eta, P, F, status, build, solve)."""
    t0 = time.perf_counter()
    r, n, _ = A.shape
    m = B.shape[2]
    X = cp.Variable((n, n), symmetric=True)
    Y = [cp.Variable((m, n)) for _ in range(r)]
    eta = cp.Variable()
    Qi, Ri = np.linalg.inv(Q), np.linalg.inv(R)
    Zn, Zmn, Zm = np.zeros((n, n)), np.zeros((m, n)), np.zeros((m, m))

    def sym(M):
        return 0.5 * (M + M.T)

    cons = [X >> eps * np.eye(n), cp.bmat([[cp.reshape(eta, (1, 1), order='C'), x0[None, :]],
                                           [x0[:, None], X]]) >> 0]
    for k in range(r):
        Pi1 = A[k] @ X + X @ A[k].T - B[k] @ Y[k] - Y[k].T @ B[k].T + 2 * alpha * X
        M = cp.bmat([[Pi1, X, Y[k].T], [X, -Qi, Zmn.T], [Y[k], Zmn, -Ri]])
        cons.append(sym(M) << -eps * np.eye(2 * n + m))
    if pairs:
        for k in range(r):
            for j in range(k + 1, r):
                Pi2 = (A[k] @ X + X @ A[k].T + A[j] @ X + X @ A[j].T - B[k] @ Y[j]
                       - Y[j].T @ B[k].T - B[j] @ Y[k] - Y[k].T @ B[j].T + 4 * alpha * X)
                M = cp.bmat([
                    [Pi2, X, Y[j].T, X, Y[k].T],
                    [X, -Qi, Zmn.T, Zn, Zmn.T],
                    [Y[j], Zmn, -Ri, Zmn, Zm],
                    [X, Zn, Zmn.T, -Qi, Zmn.T],
                    [Y[k], Zmn, Zm, Zmn, -Ri]])
                cons.append(sym(M) << -eps * np.eye(3 * n + 2 * m))
    prob = cp.Problem(cp.Minimize(eta), cons)
    t1 = time.perf_counter()
    try:
        prob.solve(solver=solver)
        status = prob.status
    except cp.error.SolverError:
        status = "solver_error"
    t2 = time.perf_counter()
    out = dict(status=status, build=t1 - t0, solve=t2 - t1, n_lmis=len(cons))
    if status in ("optimal", "optimal_inaccurate"):
        P = np.linalg.inv(X.value)
        out.update(eta=float(eta.value), P=P, F=np.array([y.value @ P for y in Y]))
    return out
