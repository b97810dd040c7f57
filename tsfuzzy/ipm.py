# ipm.py - a primal-dual interior-point method for block-diagonal LMI problems
"""A structured primal-dual interior-point solver for the LMIs of TS synthesis.

The conic problem of :mod:`tsfuzzy.conic`, ``min q'x`` subject to
``S_i = C_i - sum_v x_v A_iv >= 0`` for every block ``i``, is the dual form
of a standard semidefinite program; its dual variables ``X_i >= 0`` satisfy
``sum_i <A_iv, X_i> = -q_v``.  The method is the infeasible-start
primal-dual path-following algorithm with the HKM search direction and
Mehrotra's predictor-corrector (Helmberg, Rendl, Vanderbei & Wolkowicz 1996;
Kojima, Shindoh & Hara 1997; Monteiro 1997; as implemented in SDPT3 by Toh,
Todd & Tütüncü 1999):

* the Schur complement ``M_uv = sum_i <A_iu, X_i A_iv S_i^-1>`` is assembled
  block by block over only the variables each block touches (a pair block
  of a TS problem touches ``X``, ``Y_k`` and ``Y_m``), batched over stacks
  of blocks of equal size, and factored by one Cholesky per iteration;
* the predictor (affine-scaling) and corrector steps share that factor;
* the step keeps every block positive definite (largest step from the
  eigenvalues of the scaled direction, times 0.98).

The Newton systems are solved by conjugate gradients on the exact Schur
operator, preconditioned by its Cholesky factor (the factor alone loses
accuracy as the blocks become ill-conditioned near the optimum).
It stops at relative primal and dual residuals and gap below ``tol``
(1e-8); ``iterations`` and the time per iteration are in the statistics.
With ``stop_gap`` it stops earlier, at the first iterate whose LMI point is
strictly feasible (``S = C - A(y)`` exactly, every block positive definite),
whose ``X`` is feasible to 1e-3 and whose duality gap and complementarity
``<X, S>`` are at most ``stop_gap`` times the objective: by weak duality that
point is within about ``stop_gap`` of the optimum (exactly, were ``X``
feasible) and interior.  The blocks the optimum binds have a slack of only
``mu / eig(X)`` there, so the method then moves to the LMIs shifted by
``delta I`` (``delta tr(X)`` a quarter of the allowance), continues from
the same iterate and stops at half the gap on them: a point with a margin
without a second solve (``stats['stop'] == 'gap'``).  A strictly feasible
run whose gap stops closing short of that, within ``STALL_GAP`` times
``stop_gap``, ends ``optimal_inaccurate`` at its point (``'stall'``), for the
caller to back off from.  The iterations run on one
BLAS thread by default (``threads``): the blocks are of order ten, and
threads fighting over the cores of a busy machine cost more than they give
on products that small.
Infeasibility is not detected by an embedding: a run that diverges ends
``solver_error`` (``iteration_limit`` at ``max_iter``).  Its ``z`` is the
grown ``X``, which on an infeasible problem points along a Farkas ray: tsfuzzy
checks it as a proof (:func:`tsfuzzy.infeasibility.verify_infeasibility`) and,
where that fails, decides feasibility with its phase-I problem and a
numerically verified certificate (see :func:`tsfuzzy.pdc`).

"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np
import scipy.linalg
import scipy.sparse
from threadpoolctl import threadpool_limits

from .conic import (
    ITERATION_LIMIT,
    SOLVED,
    SOLVER_ERROR,
    ConicProblem,
    ConicResult,
    smat,
    svec,
    symmetric_part,
)

__all__ = ['solve_ipm']


def solve_ipm(prob: ConicProblem, settings: dict | None = None) -> ConicResult:
    """Solve a conic problem with the structured interior-point method.

    Parameters
    ----------
    prob : ConicProblem
        The (equilibrated) problem.
    settings : dict, optional
        ``tol`` (relative residuals and gap, default 1e-8), ``max_iter``
        (default 100), ``verbose`` (print every iteration), ``stop_gap``
        (stop at a strictly feasible point whose gap is at most this share
        of the objective; default None, to ``tol``), ``threads`` (BLAS
        threads during the iterations, default 1; None leaves them as they
        are).

    Returns
    -------
    ConicResult
        ``x`` the primal point, ``z`` the dual blocks in ``svec`` layout;
        statistics include the Schur complement size and the time spent
        assembling and factoring it.

    Examples
    --------
    >>> import numpy as np
    >>> from tsfuzzy.lmi import LMIProblem
    >>> lmi = LMIProblem()
    >>> X = lmi.symmetric(2)
    >>> lmi.psd(X - np.array([[2.0, 1.0], [1.0, 2.0]]))
    >>> lmi.minimize(lmi.trace(X))
    >>> res = solve_ipm(lmi.conic())
    >>> res.status, round(res.objective, 6)
    ('optimal', 4.0)

    """
    opts = {'tol': 1e-8, 'max_iter': 100, 'verbose': False, 'stop_gap': None, 'threads': 1}
    for key, val in (settings or {}).items():
        if key not in opts:
            raise ValueError(f"unknown ipm setting {key!r}; use one of {sorted(opts)}")
        opts[key] = val
    stop_gap = opts['stop_gap']
    if stop_gap is not None and not (isinstance(stop_gap, (int, float))
                                     and np.isfinite(stop_gap) and stop_gap > 0):
        raise ValueError(f"ipm setting stop_gap must be a positive number, got {stop_gap!r}")
    t0 = time.perf_counter()
    data = _Structure.of(prob)
    t1 = time.perf_counter()
    # a diverging run ends SOLVER_ERROR, never a warning
    with np.errstate(all='ignore'), threadpool_limits(limits=opts['threads'], user_api='blas'):
        rays: list = []
        state, status, iterations, schur_time, stop = _iterate(data, prob.q, opts, rays)
    t2 = time.perf_counter()
    x = state.y
    z = _dual_rows(data, state.X)
    stats = dict(solver='IPM', backend='ipm', setup_time=t1 - t0, solve_time=t2 - t1,
                 iterations=iterations, raw_status=status, n_variables=prob.nvar - prob.n_extra,
                 n_rows=prob.A.shape[0], n_lmis=len(prob.sizes), schur_time=schur_time,
                 time_per_iteration=(t2 - t1) / max(iterations, 1), stop=stop,
                 threads=opts['threads'])
    ok = status in SOLVED
    finite = [r for r in (_dual_rows(data, X) for X in rays) if np.all(np.isfinite(r))]
    return ConicResult(status, x if np.all(np.isfinite(x)) else None,
                       z if np.all(np.isfinite(z)) else None,
                       float(prob.q @ x) if ok else None, stats, tuple(finite))


def _dual_rows(data: _Structure, X: list) -> np.ndarray:
    """The dual blocks as one vector in the problem's rows (``svec`` of each block)."""
    z = np.concatenate([svec(Xi) for Xs in X for Xi in Xs]) if data.groups else np.zeros(0)
    return z[data.row_order]


#
# Problem structure, precomputed once
#

@dataclass
class _Group:
    """Blocks of one size p: dense coefficient stacks over the variables they touch."""

    p: int
    A: np.ndarray          # (nb, nv, p, p): A_iv for the touched variables (padded with 0)
    idx: np.ndarray        # (nb, nv): variable index of each slot (nvar for padding)
    C: np.ndarray          # (nb, p, p): constants
    G: scipy.sparse.csr_matrix    # (nb p p, nvar): y -> the stacked sum_v y_v A_iv
    GT: scipy.sparse.csr_matrix   # its transpose, for the adjoint


@dataclass
class _Structure:
    groups: list
    nvar: int
    row_order: np.ndarray   # svec rows of the groups' blocks -> rows of the problem

    @classmethod
    def of(cls, prob: ConicProblem) -> _Structure:
        A = prob.A.tocsr()
        nvar = prob.A.shape[1]
        groups, rows = [], []
        for p, block_rows in prob.rows_by_size():
            (nb, s), row_idx = block_rows.shape, block_rows.ravel()
            sub = A[row_idx].tocoo()                     # S = C - sum x_v A_v
            blk, pos = sub.row // s, sub.row % s
            keys, which = np.unique(blk.astype(np.int64) * nvar + sub.col, return_inverse=True)
            kb, kcol = keys // nvar, keys % nvar         # the variables each block touches
            counts = np.bincount(kb, minlength=nb)
            slot = np.arange(keys.size) - np.concatenate([[0], np.cumsum(counts)[:-1]])[kb]
            nv = int(counts.max(initial=0))
            idx = np.full((nb, nv), nvar)
            idx[kb, slot] = kcol
            V = np.zeros((nb, nv, s))
            np.add.at(V, (blk, slot[which], pos), sub.data)
            As = smat(V, p)
            Cs = smat(prob.b[row_idx].reshape(nb, s), p)
            rows.append(row_idx)
            nb, nv = idx.shape
            rows_g = np.broadcast_to((np.arange(nb)[:, None, None] * p * p
                                      + np.arange(p * p)[None, None, :]), (nb, nv, p * p))
            cols_g = np.broadcast_to(idx[:, :, None], (nb, nv, p * p))
            vals = As.reshape(nb, nv, p * p)
            keep = vals != 0
            G = scipy.sparse.csr_matrix((vals[keep], (rows_g[keep], cols_g[keep])),
                                        shape=(nb * p * p, nvar))
            groups.append(_Group(p, As, idx, Cs, G, G.T.tocsr()))
        order = np.concatenate(rows) if rows else np.zeros(0, int)
        inverse = np.empty_like(order)
        inverse[order] = np.arange(order.size)
        return cls(groups, nvar, inverse)


@dataclass
class _State:
    y: np.ndarray          # primal variables x of the LMI problem
    X: list                # dual blocks per group, (nb, p, p)
    S: list                # slack blocks C - A(y) per group
    exact: bool = False    # S is C - A(y) exactly (y strictly feasible)


#
# The iteration
#

def _iterate(data: _Structure, q: np.ndarray, opts: dict, rays: list):
    """Mehrotra predictor-corrector HKM iterations; returns the state, the status,
    the iterations, the Schur complement time and why it stopped ('tol', 'gap'
    (``stop_gap``), 'stall', 'error', 'diverging' or 'limit').  The dual blocks of a
    diverging run at :data:`DIVERGED` are appended to `rays`."""
    b = -q                                                  # standard-form right-hand side
    state = _initial_point(data, b)
    nu = sum(g.A.shape[0] * g.p for g in data.groups)       # barrier parameter's degree
    normb = 1.0 + np.linalg.norm(b)
    normC = 1.0 + np.sqrt(sum(float(np.sum(g.C ** 2)) for g in data.groups))
    C = [g.C for g in data.groups]
    schur_time = 0.0
    status, best, history, stop = SOLVER_ERROR, None, [], 'error'
    stop_gap, early, exact_gaps = opts['stop_gap'], None, []
    for it in range(1, opts['max_iter'] + 1):
        Rp = b - _adjoint(data, state.X)
        Rd = [Cg - _apply(g, state.y) - S for g, Cg, S in zip(data.groups, C, state.S,
                                                                strict=True)]
        mu = _inner(state.X, state.S) / nu
        pobj, dobj = _inner(C, state.X), float(b @ state.y)
        pres = np.linalg.norm(Rp) / normb
        dres = np.sqrt(sum(float(np.sum(R ** 2)) for R in Rd)) / normC
        gap = abs(pobj - dobj) / (1.0 + abs(pobj) + abs(dobj))
        if opts.get('verbose'):
            print(f'{it:3d} primal {pres:.2e} dual {dres:.2e} gap {gap:.2e} mu {mu:.2e} '
                  f'objective {-dobj:.8g} bound {-pobj:.8g}')
        err = max(pres, dres, gap)
        if err < opts['tol'] and early is None:
            return state, 'optimal', it - 1, schur_time, 'tol'
        if (stop_gap is not None and state.exact and pres <= 1e-3
                and max(pobj - dobj, nu * mu) <= stop_gap * abs(dobj)):
            if early is not None:
                return state, 'optimal', it - 1, schur_time, 'gap'
            # near the optimum, but the blocks the optimum binds have slack mu / eig(X):
            # move to the shifted problem S >= delta I, whose optimum costs about
            # delta tr(X) more, a quarter of the allowance, and stop at half the gap
            early = (state, it - 1)
            delta = 0.25 * stop_gap * abs(dobj) / sum(float(np.trace(X, axis1=1, axis2=2).sum())
                                                      for X in state.X)
            C = [Cg - delta * np.eye(g.p) for g, Cg in zip(data.groups, C, strict=True)]
            stop_gap, best, history = 0.5 * stop_gap, None, []
            state = _State(state.y, state.X, state.S)       # not feasible for the shifted
            continue
        if stop_gap is not None and early is None and state.exact and pres <= 1e-3:
            exact_gaps.append((pobj - dobj) / max(abs(dobj), 1e-300))
        else:
            exact_gaps = []
        if (len(exact_gaps) > STALL_WINDOW and exact_gaps[-1] <= STALL_GAP * stop_gap
                and min(exact_gaps[-STALL_WINDOW:]) > 0.5 * exact_gaps[-STALL_WINDOW - 1]):
            # strictly feasible, near the optimum, and the gap no longer closing (X's
            # residual grows as its blocks lose rank): the point, for the caller to back off
            return state, 'optimal_inaccurate', it - 1, schur_time, 'stall'
        if best is None or err < best[0]:
            best = (err, state)
        history.append(err)
        if len(history) > 5 and best[0] < 1e-5 and min(history[-4:]) > 0.5 * history[-5]:
            stop = 'stall'       # stalled near the end: rounding, not the path, limits it
            break
        try:
            t0 = time.perf_counter()
            LX, LS = _inverse_factors(state.X), _inverse_factors(state.S)
            Sinv = [symmetric_part(np.swapaxes(L, -1, -2) @ L) for L in LS]
            chol = _schur_factor(data, state.X, Sinv)
            schur_time += time.perf_counter() - t0
            # predictor (sigma = 0), then Mehrotra's corrector with the same factor
            dX, dy, dS = _direction(data, state, Sinv, chol, Rp, Rd, 0.0, None)
            ap, ad = min(1.0, _step(LX, dX)), min(1.0, _step(LS, dS))
            mu_aff = _inner([X + ap * D for X, D in zip(state.X, dX, strict=True)],
                            [S + ad * D for S, D in zip(state.S, dS, strict=True)]) / nu
            sigma = min(1.0, (mu_aff / mu) ** 3)
            dX, dy, dS = _direction(data, state, Sinv, chol, Rp, Rd, sigma * mu, (dX, dS))
        except (np.linalg.LinAlgError, scipy.linalg.LinAlgError, ValueError):
            status = SOLVER_ERROR
            break
        ap0, ad0 = _step(LX, dX), _step(LS, dS)
        gamma = 0.9 + 0.09 * min(1.0, ap0, ad0)
        ap, ad = min(1.0, gamma * ap0), min(1.0, gamma * ad0)
        if opts.get('verbose'):
            print(f'    steps {ap:.3f} {ad:.3f} sigma {sigma:.3f}')
        y = state.y + ad * dy
        S = [symmetric_part(S + ad * D) for S, D in zip(state.S, dS, strict=True)]
        feasible = False
        if dres < 1e-6:          # dual feasible: keep S = C - A(y) exactly, if still > 0
            exact = [symmetric_part(Cg - _apply(g, y)) for g, Cg in zip(data.groups, C,
                                                                         strict=True)]
            if all(_is_pd(Sg) for Sg in exact):
                S, feasible = exact, True
        state = _State(y, [symmetric_part(X + ap * D)
                           for X, D in zip(state.X, dX, strict=True)], S, feasible)
        if not np.all(np.isfinite(state.y)) or max(ap, ad) < 1e-10:
            status = SOLVER_ERROR
            break
        size = max(float(np.abs(Xg).max(initial=0.0)) for Xg in state.X)
        if size > DIVERGED and not rays:     # an infeasible problem's X grows without
            rays.append([Xg.copy() for Xg in state.X])      # bound: a proof's candidate
        if size > RAY_LIMIT:                 # and a second one further out
            status, stop = SOLVER_ERROR, 'diverging'
            break
    else:
        status, stop = ITERATION_LIMIT, 'limit'
    if early is not None:        # the shifted problem did not settle: the first stop
        return early[0], 'optimal', early[1], schur_time, 'gap'
    if best is not None and best[0] < 1e-5:
        return best[1], 'optimal_inaccurate', it, schur_time, stop
    return state, status, it, schur_time, stop


#: With ``stop_gap``: a run whose LMI point stays strictly feasible while its relative gap
#: ``(pobj - dobj) / |dobj|`` fails to halve over this many iterations, at most
#: ``STALL_GAP`` times ``stop_gap``, ends there ``optimal_inaccurate`` (``stop`` 'stall').
#: Measured on the AUV's 32-rule segment designs: the gap stuck near 2e-4 for 16
#: iterations, the run then ended ``solver_error`` and Clarabel solved it again.
STALL_WINDOW = 4
STALL_GAP = 10.0

#: Largest entry of the dual blocks X (equilibrated coordinates) before a run is taken
#: for diverging: on an infeasible AUV design X passes it at iteration 29 of the 94 the
#: run took to fail; on solvable AUV and random 16- and 32-rule pairwise designs the
#: iterates stay below 1e6.  Its X there is kept (``ConicResult.rays``), and the run goes
#: on to ``RAY_LIMIT``, whose X is the result's ``z``: two candidate proofs.  Measured on
#: the 11 infeasible 32-rule AUV designs of an 8 m/s mission: 6 of the rays at 1e9 pass
#: :func:`~tsfuzzy.infeasibility.verify_infeasibility`, 5 at 1e11, 9 one of the two.
DIVERGED = 1e9
RAY_LIMIT = 1e11


def _initial_point(data: _Structure, b: np.ndarray) -> _State:
    """SDPT3's starting point: multiples of the identity sized from the data."""
    X, S = [], []
    for g in data.groups:
        nb = g.A.shape[0]
        normA = np.sqrt(np.sum(g.A ** 2, axis=(2, 3))).max(initial=0.0)
        xi = max(10.0, np.sqrt(g.p), np.sqrt(g.p) * (1 + np.abs(b).max(initial=0.0))
                 / (1 + normA))
        eta = max(10.0, np.sqrt(g.p), normA, float(np.sqrt(np.sum(g.C ** 2, axis=(1, 2))).max()))
        X.append(np.broadcast_to(xi * np.eye(g.p), (nb, g.p, g.p)).copy())
        S.append(np.broadcast_to(eta * np.eye(g.p), (nb, g.p, g.p)).copy())
    return _State(np.zeros(data.nvar), X, S)


def _schur_factor(data: _Structure, X: list, Sinv: list):
    """Cholesky factor of ``M_uv = sum_i <A_iu, X_i A_iv S_i^-1>``, block by block."""
    n = data.nvar
    M = np.zeros((n + 1) * (n + 1))
    for g, Xg, Sg in zip(data.groups, X, Sinv, strict=True):
        nb, nv, p, _ = g.A.shape
        T = Xg[:, None] @ g.A @ Sg[:, None]                 # X A_v S^-1, (nb, nv, p, p)
        Mb = g.A.reshape(nb, nv, p * p) @ T.reshape(nb, nv, p * p).transpose(0, 2, 1)
        lin = g.idx[:, :, None] * (n + 1) + g.idx[:, None, :]
        M += np.bincount(lin.ravel(), weights=Mb.ravel(), minlength=(n + 1) ** 2)
    M = M.reshape(n + 1, n + 1)[:n, :n]
    M = 0.5 * (M + M.T)
    M[np.diag_indices(n)] += 1e-14 * max(1.0, float(np.max(np.abs(np.diag(M)), initial=0)))
    return scipy.linalg.cho_factor(M)


def _direction(data, state, Sinv, chol, Rp, Rd, target, corrector):
    """HKM direction for the complementarity target ``X S = target I`` (plus the
    second-order term ``dX_a dS_a`` of the predictor in the corrector)."""
    K = []                   # X R_d S^-1 - (target S^-1 - X - [dX_a dS_a S^-1])
    for k, (Xg, Sg, Rg) in enumerate(zip(state.X, Sinv, Rd, strict=True)):
        comp = target * Sg - Xg
        if corrector is not None:
            comp = comp - symmetric_part(corrector[0][k] @ corrector[1][k] @ Sg)
        K.append(symmetric_part(Xg @ Rg @ Sg) - comp)
    rhs = Rp + _adjoint(data, K)
    dy = _schur_solve(data, state.X, Sinv, chol, rhs, np.linalg.norm(Rp))
    dS = [Rg - _apply(g, dy) for g, Rg in zip(data.groups, Rd, strict=True)]
    dX = []
    for k, (Xg, Sg, dSg) in enumerate(zip(state.X, Sinv, dS, strict=True)):
        D = target * Sg - Xg - Xg @ dSg @ Sg
        if corrector is not None:
            D = D - corrector[0][k] @ corrector[1][k] @ Sg
        dX.append(symmetric_part(D))
    return dX, dy, dS


def _schur_solve(data, X, Sinv, chol, rhs, scale, max_iter=25):
    """``M dy = rhs`` by conjugate gradients on the exact operator ``M v = sum_i <A_i,
    X_i A_i(v) S_i^-1>``, preconditioned by the Cholesky factor of the assembled ``M``.

    Near the optimum ``M`` is ill-conditioned (its condition grows like ``1/mu^2``)
    and the factor alone leaves an error larger than the primal residual it should
    remove; conjugate gradients recover it in a few products (stopped once the
    error is below 1e-3 of the residual ``scale`` = ``|R_p|``, at rounding, or after
    two products that did not halve it)."""
    def apply(v):
        return _adjoint(data, [Xg @ _apply(g, v) @ Sg
                               for g, Xg, Sg in zip(data.groups, X, Sinv, strict=True)])

    dy = scipy.linalg.cho_solve(chol, rhs)
    r = rhs - apply(dy)
    tol = max(1e-3 * scale, 1e-13 * np.linalg.norm(rhs))
    best, best_norm, stalled = dy, np.linalg.norm(r), 0
    z = scipy.linalg.cho_solve(chol, r)
    p, rz = z, float(r @ z)
    for _ in range(max_iter):
        if best_norm <= tol or rz <= 0 or stalled >= 2:
            break
        Mp = apply(p)
        curv = float(p @ Mp)
        if curv <= 0:
            break
        alpha = rz / curv
        dy = dy + alpha * p
        r = r - alpha * Mp
        norm = np.linalg.norm(r)
        stalled = stalled + 1 if norm > 0.5 * best_norm else 0
        if norm < best_norm:
            best, best_norm = dy, norm
        z = scipy.linalg.cho_solve(chol, r)
        rz_new = float(r @ z)
        p, rz = z + (rz_new / rz) * p, rz_new
    return best


def _inverse_factors(V: list) -> list:
    """``L^-1`` of the Cholesky factors ``V = L L'`` of every block (``V^-1 = L^-T L^-1``)."""
    return [np.linalg.inv(np.linalg.cholesky(Vg)) for Vg in V]


def _step(Linv: list, D: list) -> float:
    """Largest alpha with V + alpha D >= 0 over all blocks, from ``Linv`` of V > 0."""
    alpha = np.inf
    for Lg, Dg in zip(Linv, D, strict=True):
        W = Lg @ Dg @ np.swapaxes(Lg, -1, -2)
        lam = np.linalg.eigvalsh(symmetric_part(W))[:, 0].min(initial=np.inf)
        if lam < 0:
            alpha = min(alpha, -1.0 / lam)
    return float(alpha)


#
# Block operations
#

def _apply(g: _Group, y: np.ndarray) -> np.ndarray:
    """``sum_v y_v A_iv`` for every block of a group (one sparse product)."""
    return (g.G @ y).reshape(g.C.shape)


def _adjoint(data: _Structure, W: list) -> np.ndarray:
    """``(sum_i <A_iv, W_i>)_v``."""
    out = np.zeros(data.nvar)
    for g, Wg in zip(data.groups, W, strict=True):
        out += g.GT @ Wg.ravel()
    return out


def _is_pd(S: np.ndarray) -> bool:
    try:
        np.linalg.cholesky(S)
    except np.linalg.LinAlgError:
        return False
    return True


def _inner(U: list, V: list) -> float:
    return float(sum(np.sum(a * b) for a, b in zip(U, V, strict=True)))


