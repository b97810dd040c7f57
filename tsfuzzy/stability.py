# stability.py - stability analysis of a TS system, in the P form of the literature
"""Stability analysis: is a TS system (inputs at zero) or a closed loop with given PDC
gains stable, proven by a Lyapunov function of a chosen family?

The conditions are written in the Lyapunov matrices themselves, as in the
literature (the counterpart of the LMI Control Toolbox's ``quadstab`` and
``pdlstab``), by the family (:mod:`tsfuzzy.lyapunov`):

* ``"quadratic"``: one ``V = x'Px`` (:func:`tsfuzzy.stability_blocks`);
* :class:`tsfuzzy.FuzzyLyapunov`: ``V = x'P(w)x`` with a bound on ``dw/dt``
  in continuous time, proven where :func:`tsfuzzy.lyapunov_region` says.

The conditions are homogeneous, so every strict one is solved as ``>= I``.
The answer is True only with matrices whose every LMI passed a numpy
re-check, False only with a dual infeasibility certificate re-checked with
numpy, None otherwise.

"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from .certificate import check_lmis
from .conic import PROVEN_INFEASIBLE, SOLVED, equilibrate, symmetric_part
from .infeasibility import verify_infeasibility
from .lmi import LMIProblem, value_of
from .lyapunov import LyapunovFamily, resolve_lyapunov
from .relaxations import resolve_relaxation, single_is_exact
from .solvers import solve

__all__ = ['is_stable', 'stability_analysis', 'StabilityAnalysis']


@dataclass(frozen=True)
class StabilityAnalysis:
    """The outcome of :func:`stability_analysis`.

    Attributes
    ----------
    stable : bool or None
        True: every LMI re-checked in numpy at ``variables``; False: a dual
        infeasibility certificate re-checked in numpy (no Lyapunov function
        of the family satisfies these conditions); None: neither.
    ts : TSSystem
    gains : ndarray or None
        The PDC gains analysed (None: inputs at zero).
    family : LyapunovFamily
    relaxation : str
    variables : dict or None
        The Lyapunov matrices (``{'P': P}``, or ``{'P': [P_k], 'R': R}`` for a
        fuzzy Lyapunov function); None unless stable.
    checks : tuple of LMICheck
        The numpy re-check of every LMI (empty unless a point was found).

    Examples
    --------
    >>> import numpy as np, tsfuzzy
    >>> z = tsfuzzy.Premise('x0', bounds=(-1, 1))
    >>> A = np.array([[[-1.0, 1.0], [0.0, -1.0]], [[-1.0, 0.0], [1.0, -1.0]]])
    >>> res = stability_analysis(tsfuzzy.TSSystem.from_vertices(A, np.zeros((2, 1)), [z]))
    >>> res.stable, bool(res.lyapunov([1.0, 0.0]) > 0)
    (True, True)
    """

    stable: bool | None
    ts: object
    gains: np.ndarray | None
    family: LyapunovFamily
    relaxation: str
    variables: dict | None
    checks: tuple

    def lyapunov(self, x, s=None) -> np.ndarray:
        """``V(x)`` at one point or N points (rows), with the model's weights at `x`."""
        if self.variables is None:
            raise ValueError("no Lyapunov function: the analysis did not prove stability")
        return self.family.evaluate(self.variables, x, self.ts.weights(x, s))


def stability_analysis(ts, gains=None, lyapunov: str | LyapunovFamily = "quadratic",
                       relaxation: str | Callable = "auto",
                       solver_settings: dict | None = None) -> StabilityAnalysis:
    """Stability of a TS system (inputs at zero) or of its closed loop with PDC gains,
    with the Lyapunov matrices and their re-check.

    Parameters
    ----------
    ts : TSSystem
    gains : array_like, shape (r, m, n), optional
        The gains ``F_k`` of ``u = -sum_k w_k F_k x`` (e.g. ``ctrl.gains``);
        None analyses the system with its inputs at zero.
    lyapunov : "quadratic" or LyapunovFamily
        The Lyapunov family: one common ``V = x'Px``, or
        ``tsfuzzy.FuzzyLyapunov(phi)``.
    relaxation : str or callable
        ``"auto"``: ``"single"`` for a single sum (quadratic, without gains
        or with a common B), else ``"pairwise"``; any relaxation of
        :mod:`tsfuzzy.relaxations` (``tsfuzzy.polya(d)`` among them; not
        ``"single"`` with a fuzzy Lyapunov function).
    solver_settings : dict, optional
        Clarabel settings.

    Returns
    -------
    StabilityAnalysis

    Examples
    --------
    Lee, Park & Joo's example (Inf. Sci. 185, 2012): no common quadratic
    Lyapunov function, a fuzzy one when ``|dw/dt| <= 1``.

    >>> import numpy as np, tsfuzzy
    >>> z = tsfuzzy.Premise('x0', bounds=(-1, 1))
    >>> A = np.array([[[-2.0, 4.0], [-21.0, -2.0]], [[-2.0, 4.0], [-1.0, -2.0]]])
    >>> ts = tsfuzzy.TSSystem.from_vertices(A, np.zeros((2, 1)), [z])
    >>> stability_analysis(ts).stable
    False
    >>> res = stability_analysis(ts, lyapunov=tsfuzzy.FuzzyLyapunov(1.0))
    >>> res.stable, len(res.variables['P'])
    (True, 2)

    """
    family = resolve_lyapunov(lyapunov)
    _, n, m = ts.B.shape
    r = ts.ngains
    if gains is not None:
        gains = np.asarray(gains, dtype=float)
        if gains.shape != (r, m, n):
            raise ValueError(f"is_stable: gains must have shape {(r, m, n)} (one m x n gain "
                             f"per measured rule), got {gains.shape}")
        if not np.all(np.isfinite(gains)):
            raise ValueError("is_stable: gains must be finite")
    quadratic = family.name == 'quadratic'
    if relaxation == "auto":
        relaxation = "single" if quadratic and (gains is None or single_is_exact(ts)) \
            else "pairwise"
    if relaxation == "single" and not quadratic:
        raise ValueError(f"is_stable: relaxation 'single' is not sufficient for {family!r}: "
                         "P(w) makes the conditions a sum over pairs of rules even without "
                         "gains; use 'pairwise', 'tuan2001' or tsfuzzy.polya(d)")
    if relaxation == "single" and gains is None:
        name, relax = resolve_relaxation("single", None)   # open loop: a single sum, exact
    else:
        name, relax = resolve_relaxation(relaxation, ts)
    lmi = LMIProblem()
    var = family.analysis_variables(lmi, ts)
    for label, M, sense in family.analysis_constraints(ts, var, gains, relax):
        lmi.psd(M if sense[0] == '>' else -M, label, strict=sense in ('<0', '>0'))
    prob = equilibrate(lmi.conic())
    strict = [i for i, s in enumerate(prob.strict) if s]
    # homogeneous: strictly feasible iff feasible with every strict block shifted by 1
    shifted = prob.shifted(strict, 1.0)
    res = solve(shifted, 'clarabel', solver_settings)
    outcome = dict(stable=None, ts=ts, gains=gains, family=family, relaxation=name,
                   variables=None, checks=())
    if res.status in SOLVED and res.x is not None:
        values = _symmetric(value_of(var, lmi.unpack(shifted.user_x(res.x))))
        checks = tuple(check_lmis(family.analysis_constraints(ts, values, gains, relax)))
        outcome['checks'] = checks
        if all(c.passed for c in checks):
            return StabilityAnalysis(**dict(outcome, stable=True, variables=values))
    if res.status in PROVEN_INFEASIBLE:
        cert = verify_infeasibility(shifted, res.z)
        if cert is not None and cert.valid:
            outcome['stable'] = False
    return StabilityAnalysis(**outcome)


def is_stable(ts, gains=None, lyapunov: str | LyapunovFamily = "quadratic",
              relaxation: str | Callable = "auto",
              solver_settings: dict | None = None) -> bool | None:
    """Whether a TS system (inputs at zero) or its closed loop with PDC gains is stable.

    The decision of :func:`stability_analysis` (which also returns the
    Lyapunov matrices).  With a :class:`~tsfuzzy.FuzzyLyapunov` family in
    continuous time, True means stable wherever ``|dw_k/dt| <= phi_k``;
    :func:`tsfuzzy.lyapunov_region` gives the region where that is proven.

    Parameters
    ----------
    ts : TSSystem
    gains : array_like, shape (r, m, n), optional
        The gains ``F_k`` of ``u = -sum_k w_k F_k x``; None: inputs at zero.
    lyapunov : "quadratic" or LyapunovFamily
    relaxation : str or callable
    solver_settings : dict, optional

    Returns
    -------
    bool or None
        True with Lyapunov matrices re-checked in numpy, False with a
        verified infeasibility certificate (no Lyapunov function of the
        family satisfies these conditions), None when neither was
        established.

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
    return stability_analysis(ts, gains, lyapunov, relaxation, solver_settings).stable


def _symmetric(values: dict) -> dict:
    """The analysis variables' values, symmetrised (a stack for a list of matrices)."""
    return {k: symmetric_part(v) for k, v in values.items()}
