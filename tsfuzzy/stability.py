# stability.py - stability analysis of a TS system, in the P form of the literature
"""Stability analysis: is a TS system (inputs at zero) or a closed loop with given PDC
gains stable, proven by a common quadratic Lyapunov function?

The conditions are written in the Lyapunov matrix ``P`` itself, as in the
literature (the counterpart of the LMI Control Toolbox's ``quadstab``): with
``G_km = A_k - B_k F_m`` (``G_k = A_k`` without gains),

* continuous time: ``T_km = G_km' P + P G_km``;
* discrete time: ``T_km = [[-P, G_km' P], [P G_km, -P]]``,

relaxed like the synthesis blocks (:mod:`tsfuzzy.relaxations`), with
``P >= I`` (the conditions are homogeneous in ``P``).  The answer is True only
with a ``P`` whose every LMI passed a numpy re-check, False only with a dual
infeasibility certificate re-checked with numpy, None otherwise.

"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from .certificate import check_lmi
from .conic import PROVEN_INFEASIBLE, SOLVED, equilibrate
from .infeasibility import verify_infeasibility
from .lmi import LMIProblem, bmat
from .relaxations import resolve_relaxation
from .solvers import solve

__all__ = ['is_stable', 'stability_blocks']

def stability_blocks(ts, P, gains=None) -> Callable:
    """``T(k, m)`` of the stability analysis, for a symbolic or a numeric ``P``.

    Parameters
    ----------
    ts : TSSystem
    P : Affine or ndarray, shape (n, n)
    gains : ndarray, shape (r, m, n), optional
        PDC gains of the closed loop ``u = -sum_k w_k F_k x`` (None: inputs at zero).

    Returns
    -------
    callable
        ``T(k, m)``, the pair block (see the module docstring).

    Examples
    --------
    >>> import numpy as np, tsfuzzy
    >>> ts = tsfuzzy.TSSystem.from_vertices(np.array([[[-1.0]]]), np.array([[1.0]]), [])
    >>> stability_blocks(ts, np.eye(1))(0, 0).tolist()
    [[-2.0]]
    """
    discrete = ts.isdtime(strict=True)

    def T(k, m):
        G = ts.A[k] if gains is None else ts.A[k] - ts.B[k] @ gains[m]
        if discrete:
            return bmat([[-1.0 * P, G.T @ P], [P @ G, -1.0 * P]])
        PG = P @ G
        return PG + PG.T
    return T


def is_stable(ts, gains=None, lyapunov: str = "quadratic", relaxation: str | Callable = "auto",
              solver_settings: dict | None = None) -> bool | None:
    """Whether a TS system (inputs at zero) or its closed loop with PDC gains is stable.

    Parameters
    ----------
    ts : TSSystem
    gains : array_like, shape (r, m, n), optional
        The gains ``F_k`` of ``u = -sum_k w_k F_k x`` (e.g. ``ctrl.gains``);
        None analyses the system with its inputs at zero.
    lyapunov : {"quadratic"}
        The Lyapunov family (one common ``V = x'Px``).
    relaxation : str or callable
        ``"auto"``: ``"single"`` without gains (the system is a single sum)
        or with a common B, else ``"pairwise"``; any relaxation of
        :mod:`tsfuzzy.relaxations` (``tsfuzzy.polya(d)`` among them).
    solver_settings : dict, optional
        Clarabel settings.

    Returns
    -------
    bool or None
        True with a ``P`` re-checked in numpy, False with a verified
        infeasibility certificate (no common quadratic Lyapunov function
        exists for these conditions), None when neither was established.

    Examples
    --------
    >>> import numpy as np, tsfuzzy
    >>> z = tsfuzzy.Premise('x0', bounds=(-1, 1))
    >>> A = np.array([[[-1.0, 1.0], [0.0, -1.0]], [[-1.0, 0.0], [1.0, -1.0]]])
    >>> ts = tsfuzzy.TSSystem.from_vertices(A, np.zeros((2, 1)), [z])
    >>> is_stable(ts)
    True
    >>> A2 = np.array([[[-1.0, 4.0], [0.0, -1.0]], [[-1.0, 0.0], [4.0, -1.0]]])
    >>> is_stable(tsfuzzy.TSSystem.from_vertices(A2, np.zeros((2, 1)), [z]))
    False

    """
    if lyapunov != "quadratic":
        raise ValueError(f"is_stable: unknown Lyapunov family {lyapunov!r}; use 'quadratic'")
    r, n, m = ts.B.shape
    if gains is not None:
        gains = np.asarray(gains, dtype=float)
        if gains.shape != (r, m, n):
            raise ValueError(f"is_stable: gains must have shape {(r, m, n)} (one m x n gain "
                             f"per rule), got {gains.shape}")
        if not np.all(np.isfinite(gains)):
            raise ValueError("is_stable: gains must be finite")
    if relaxation == "auto":
        relaxation = "single" if gains is None or ts.common_B else "pairwise"
    if relaxation == "single" and gains is None:
        relax = resolve_relaxation("single", None)[1]     # open loop: a single sum, exact
    else:
        _, relax = resolve_relaxation(relaxation, ts)
    lmi = LMIProblem()
    P = lmi.symmetric(n)
    constraints = relax(stability_blocks(ts, P, gains), r, ts.overlap)
    for name, M, strict in constraints:
        lmi.psd(-M, name, strict=strict)
    lmi.psd(P - np.eye(n), "P >= I")
    prob = equilibrate(lmi.conic())
    strict = [i for i, s in enumerate(prob.strict) if s]
    # homogeneous in P: strictly feasible iff feasible with every strict block shifted by 1
    shifted = prob.shifted(strict, 1.0)
    res = solve(shifted, 'clarabel', solver_settings)
    if res.status in SOLVED and res.x is not None:
        Pn = P.value(lmi.unpack(shifted.user_x(res.x)))
        Pn = 0.5 * (Pn + Pn.T)
        numeric = relax(stability_blocks(ts, Pn, gains), r, ts.overlap)
        checks = [check_lmi("P > 0", -Pn, '<0')] + [
            check_lmi(name, M, '<0' if s else '<=0') for name, M, s in numeric]
        if all(c.passed for c in checks):
            return True
    if res.status in PROVEN_INFEASIBLE:
        cert = verify_infeasibility(shifted, res.z)
        if cert is not None and cert.valid:
            return False
    return None
