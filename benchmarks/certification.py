"""Certification benchmark: share of textbook designs that come back certified.

One-rule (linear) plants, where ``GuaranteedCost`` must reproduce the
Riccati/LQR optimum: random controllable (A, B) with n = 2..8 states and
m = 1..3 inputs, weights Q, R scaled by 10^k for k over -3..3 (each with a
spread of a decade in its diagonal), with and without DecayRate(0.3) (then
against the ARE of A + 0.3 I).  For each design it records whether
``tsfuzzy.pdc`` returns a certified controller, the relative error of eta
against ``x0' P_are x0``, the gain error against ``control.lqr`` (unit-ball
form) and the time.  The baseline, in the same run, is the transcription a
MATLAB/YALMIP script makes: the same LMIs in plain cvxpy with a fixed margin
1e-7, solved by Clarabel, whose P and gains are then given to
``tsfuzzy.certify``.

Usage: ``python benchmarks/certification.py [--plants N] [--seed S]``
"""

import argparse
import json
import statistics
import time
import warnings

import control
import cvxpy as cp
import numpy as np

import tsfuzzy


def random_plant(rng, n, m):
    while True:
        A, B = rng.normal(size=(n, n)), rng.normal(size=(n, m))
        if np.linalg.matrix_rank(control.ctrb(A, B)) == n:
            return A, B


def baseline(A, B, Q, R, x0, alpha, eps=1e-7):
    """Plain cvxpy: min eta s.t. the Schur-form Riccati LMI with margin eps."""
    n, m = B.shape
    X = cp.Variable((n, n), symmetric=True)
    Y = cp.Variable((m, n))
    eta = cp.Variable((1, 1))
    Qh, Rh = np.linalg.cholesky(Q), np.linalg.cholesky(R)
    Pi = A @ X + X @ A.T - B @ Y - Y.T @ B.T + 2 * alpha * X
    M = cp.bmat([[Pi, X @ Qh, -Y.T @ Rh], [Qh.T @ X, -np.eye(n), np.zeros((n, m))],
                 [-Rh.T @ Y, np.zeros((m, n)), -np.eye(m)]])
    cons = [X >> eps * np.eye(n), 0.5 * (M + M.T) << -eps * np.eye(2 * n + m),
            cp.bmat([[eta, x0[None, :]], [x0[:, None], X]]) >> 0]
    prob = cp.Problem(cp.Minimize(eta[0, 0]), cons)
    try:
        prob.solve(solver="CLARABEL")
    except cp.error.SolverError:
        return False, None
    if X.value is None:
        return False, None
    P = np.linalg.inv(X.value)
    F = Y.value @ P
    ts = tsfuzzy.TSSystem.from_vertices(A[None], B[None], [])
    crit = [tsfuzzy.GuaranteedCost(Q, R, x0)] + ([tsfuzzy.DecayRate(alpha)] if alpha else [])
    cert = tsfuzzy.certify(ts, crit, tsfuzzy.RELAXATIONS['single'], P, F[None])
    return bool(cert.passed), float(x0 @ P @ x0)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--plants', type=int, default=30)
    parser.add_argument('--seed', type=int, default=0)
    args = parser.parse_args()
    warnings.simplefilter('ignore')
    rng = np.random.default_rng(args.seed)
    rows = []
    for _ in range(args.plants):
        n, m = int(rng.integers(2, 9)), int(rng.integers(1, 4))
        A, B = random_plant(rng, n, m)
        x0 = rng.normal(size=n)
        dq, dr = 10 ** rng.uniform(-1, 1, n), 10 ** rng.uniform(-1, 1, m)
        ts = tsfuzzy.TSSystem.from_vertices(A[None], B[None], [])
        for k in range(-3, 4):
            for alpha in (0.0, 0.3):
                Q, R = 10.0 ** k * np.diag(dq), 10.0 ** (-k) * np.diag(dr)
                K, S, _ = control.lqr(A + alpha * np.eye(n), B, Q, R)
                extra = (tsfuzzy.DecayRate(alpha),) if alpha else ()
                row = dict(n=n, m=m, k=k, alpha=alpha)
                t0 = time.perf_counter()
                try:
                    ctrl = tsfuzzy.pdc(ts, *extra, tsfuzzy.GuaranteedCost(Q, R, x0))
                    ball = tsfuzzy.pdc(ts, *extra, tsfuzzy.GuaranteedCost(Q, R))
                    row.update(certified=True, eta_rel=abs(ctrl.eta / (x0 @ S @ x0) - 1),
                               gain_rel=float(np.abs(ball.gains[0] - K).max()
                                              / np.abs(K).max()))
                except (tsfuzzy.InfeasibleError, tsfuzzy.CertificateError) as err:
                    row.update(certified=False, error=type(err).__name__)
                row['time_s'] = (time.perf_counter() - t0) / 2
                t0 = time.perf_counter()
                ok, eta = baseline(A, B, Q, R, x0, alpha)
                row.update(baseline_certified=ok, baseline_time_s=time.perf_counter() - t0)
                rows.append(row)
    done = [r for r in rows if r['certified']]
    report = {
        'designs': len(rows),
        'tsfuzzy_certified_share': len(done) / len(rows),
        'baseline_plain_cvxpy_certified_share':
            sum(r['baseline_certified'] for r in rows) / len(rows),
        'eta_rel_error_max': max((r['eta_rel'] for r in done), default=None),
        'eta_rel_error_median': statistics.median(r['eta_rel'] for r in done) if done else None,
        'gain_rel_error_max': max((r['gain_rel'] for r in done), default=None),
        'tsfuzzy_time_median_s': statistics.median(r['time_s'] for r in rows),
        'baseline_time_median_s': statistics.median(r['baseline_time_s'] for r in rows),
        'failures': [r for r in rows if not r['certified']][:10],
    }
    print(json.dumps(report, indent=1, default=float))


if __name__ == '__main__':
    main()
