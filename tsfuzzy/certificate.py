# certificate.py - the numeric re-check of a design, independent of the solvers
"""The certificate: every LMI of a design re-evaluated with numpy at the returned point.

This module imports no solver: the LMIs are rebuilt by
:mod:`tsfuzzy.conditions` from the controller's public ``P`` and gains and
their eigenvalues computed with :func:`numpy.linalg.eigvalsh`.

"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from ._doc import TWO_RULE_EXAMPLE, insert_at_examples
from .conditions import cost_bound, design_constraints
from .conic import symmetric_part
from .criteria import SynthesisVariables
from .laws import ControlLaw, pdc_law
from .lyapunov import LyapunovFamily, quadratic

__all__ = ['certify', 'Certificate', 'LMICheck', 'check_lmi', 'check_lmis']


@dataclass(frozen=True)
@insert_at_examples(TWO_RULE_EXAMPLE, before=False)
class LMICheck:
    """Numeric re-check of one LMI.

    ``sense`` is '<0', '<=0' or '>=0'; ``margin`` is the distance to
    violation relative to the matrix norm (positive when satisfied).

    Examples
    --------
    >>> check = tsfuzzy.pdc(ts, tsfuzzy.DecayRate(0.2)).certificate.checks[1]
    >>> check.name, check.sense, check.extreme_eig < 0
    ('T[0,0]', '<0', True)
    """

    name: str
    size: int
    sense: str
    extreme_eig: float
    scale: float
    margin: float
    passed: bool


@dataclass(frozen=True)
@insert_at_examples(TWO_RULE_EXAMPLE, before=False)
class Certificate:
    """Independent numpy re-check of a synthesis result.

    Every LMI of the problem is rebuilt from the returned ``P`` and ``F_k``
    (``X = P^-1``, ``Y_k = F_k X``) and its eigenvalues computed with
    :func:`numpy.linalg.eigvalsh`: strict LMIs must have a negative largest
    eigenvalue, non-strict ones the right sign.  The solver's own status is
    not trusted.

    Attributes
    ----------
    checks : list of LMICheck
    passed : bool
    min_margin : float
        Smallest relative margin over all LMIs.
    worst : str
        Name of the LMI with the smallest margin.

    Examples
    --------
    >>> cert = tsfuzzy.pdc(ts, tsfuzzy.DecayRate(0.2)).certificate
    >>> cert.passed, len(cert.checks) == 1 + ts.nrules
    (True, True)
    """

    checks: tuple
    passed: bool
    min_margin: float
    worst: str

    def __str__(self) -> str:
        verdict = "passed" if self.passed else "FAILED"
        return (f"certificate {verdict}: {len(self.checks)} LMIs, smallest relative margin "
                f"{self.min_margin:.3g} at {self.worst}")


@insert_at_examples(TWO_RULE_EXAMPLE, before=False)
def certify(ts, criteria=None, relax: Callable | None = None, P: np.ndarray | None = None,
            gains: np.ndarray | None = None, extra: dict | None = None,
            fold: bool = False, lyapunov: LyapunovFamily = quadratic,
            law: ControlLaw = pdc_law) -> Certificate:
    """Re-evaluate every LMI with numpy at ``X = P^-1``, ``Y_k = F_k X``.

    Called as ``certify(ctrl)`` with a :class:`PDCController`, it re-checks
    the controller from its public fields alone (model, criteria,
    relaxation, ``P``, gains, the criteria's ``variables``) and also the
    cost bound ``ctrl.eta``.  Called with the model and the pieces, it
    certifies any ``P`` and gains, e.g. a Riccati solution.

    Every matrix is first scaled by the diagonal congruence
    ``D M D``, ``D = diag(|M_ii|)^-1/2``, which keeps its inertia (Sylvester's
    law) and makes the eigenvalues comparable across badly scaled states;
    a strict LMI must then have its largest eigenvalue below ``-tol``,
    a non-strict one within ``tol`` of the right sign, with ``tol`` the
    rounding bound of :func:`numpy.linalg.eigvalsh` (``16 p eps`` relative).

    Parameters
    ----------
    ts : TSSystem or PDCController
    criteria : sequence of Criterion
    relax : callable
        The relaxation function.
    P : ndarray, shape (n, n) or (r, n, n)
        Lyapunov matrix (the rule matrices ``P_k = X_k^-1`` of a fuzzy
        Lyapunov design).
    gains : ndarray, shape (r, m, n)
        The law's gains (PDC: ``F_k``; non-PDC: the ``F_k`` of ``u = -F(w)
        X(w)^-1 x``).
    extra : dict, optional
        Values of the criteria's own variables, keyed ``(id(criterion),
        name)`` (e.g. the cost bound); omitted, the smallest values the
        criteria allow at ``P`` (see :meth:`Criterion.certified_values`).
    fold : bool
        Fold the Schur columns of the pair blocks (see :func:`pair_block`);
        only valid with the single-sum relaxation.
    lyapunov : LyapunovFamily
        The Lyapunov family (default quadratic).
    law : ControlLaw
        The control law (default PDC).

    Returns
    -------
    Certificate

    Examples
    --------
    >>> ctrl = tsfuzzy.pdc(ts, tsfuzzy.DecayRate(0.2))
    >>> certify(ctrl).passed, ctrl.certify().passed
    (True, True)
    >>> relax = tsfuzzy.RELAXATIONS[ctrl.relaxation]
    >>> certify(ts, ctrl.criteria, relax, ctrl.P, -ctrl.gains).passed
    False

    """
    checks = []
    if _is_controller(ts):
        ctrl = ts
        ts, criteria, relax, P, gains = (ctrl.ts, ctrl.criteria, ctrl.relaxation_function,
                                         ctrl.P, ctrl.gains)
        fold = ctrl.formulation == 'eliminated'
        extra = {(id(c), name): val for c, vals in zip(criteria, ctrl.variables, strict=True)
                 for name, val in vals.items()}
        extra.update({(None, name): val for name, val in ctrl.lyapunov_variables.items()})
        lyapunov, law = ctrl.family, ctrl.law
        bound = cost_bound(criteria, P, extra)
        if bound is not None:
            eta = np.nan if ctrl.eta is None else ctrl.eta
            checks.append(check_lmi("eta >= cost bound at P", np.array([[eta - bound]]),
                                    '>=0'))
    elif criteria is None or relax is None or P is None or gains is None:
        raise TypeError("certify needs a PDCController, or ts, criteria, relax, P and gains")
    P = symmetric_part(np.asarray(P, dtype=float))
    gains = np.asarray(gains, dtype=float)
    n = ts.A.shape[1]
    shape = (n, n) if P.ndim == 2 else (ts.nrules, n, n)
    if P.shape != shape or gains.shape != (ts.ngains,) + ts.B.shape[:0:-1]:
        raise ValueError(f"certify: P must have shape {shape} and gains (one per measured "
                         f"rule) {(ts.ngains,) + ts.B.shape[:0:-1]}, got {P.shape} and "
                         f"{gains.shape}")
    stack = P if P.ndim == 3 else P[None]
    positive = [check_lmi("P > 0" if P.ndim == 2 else f"P[{k}] > 0", -Pk, '<0')
                for k, Pk in enumerate(stack)]
    checks[:0] = positive
    if not all(c.passed for c in positive):
        bad = min(positive, key=lambda c: c.margin)
        return Certificate(tuple(checks), False, bad.margin, bad.name)
    X = lyapunov.variables_at(P)
    top = lyapunov.upper_matrix(P) if P.ndim == 3 else P      # V <= x' top x
    values = {key: val for c in criteria for key, val in c.certified_values(top).items()}
    if extra is not None:
        _check_extra(criteria, values, extra)
        values = dict(extra)
    v = SynthesisVariables(X, law.variables_at(gains, X), values, law=law)
    checks += check_lmis(design_constraints(ts, criteria, relax, v, fold, lyapunov))
    worst = min(checks, key=lambda c: c.margin)
    return Certificate(tuple(checks), all(c.passed for c in checks), worst.margin, worst.name)


def check_lmi(name: str, M: np.ndarray, sense: str) -> LMICheck:
    """The re-check of one matrix inequality ``M < 0``, ``M <= 0``, ``M >= 0`` or ``M > 0``.

    Parameters
    ----------
    name : str
    M : ndarray, shape (p, p)
        Symmetrised before the check.
    sense : {'<0', '<=0', '>=0', '>0'}

    Returns
    -------
    LMICheck

    Examples
    --------
    >>> import numpy as np
    >>> check_lmi("M < 0", -np.eye(2), '<0').passed, check_lmi("M >= 0", -np.eye(2), '>=0').passed
    (True, False)
    """
    return check_lmis([(name, M, sense)])[0]


def check_lmis(items) -> list[LMICheck]:
    """:func:`check_lmi` of many matrix inequalities: the matrices of each size stacked,
    their eigenvalues by one :func:`numpy.linalg.eigvalsh` call (the same LAPACK routine on
    each matrix, so the same checks, much faster for thousands of small blocks).

    Parameters
    ----------
    items : iterable of (name, M, sense)

    Returns
    -------
    list of LMICheck
        In the order of `items`.

    Examples
    --------
    >>> import numpy as np
    >>> [c.passed for c in check_lmis([("a", -np.eye(2), '<0'), ("b", np.eye(3), '<0')])]
    [True, False]
    """
    items = [(name, symmetric_part(np.asarray(M, dtype=float)), sense)
             for name, M, sense in items]
    out: list = [None] * len(items)
    by_size: dict = {}
    for i, (name, M, sense) in enumerate(items):
        if np.all(np.isfinite(M)):
            by_size.setdefault(M.shape, []).append(i)
        else:
            out[i] = LMICheck(name, M.shape[0], sense, np.nan, np.nan, -np.inf, False)
    for (p, _), idx in by_size.items():
        S = np.stack([items[i][1] for i in idx])
        d = np.sqrt(np.abs(np.diagonal(S, axis1=1, axis2=2)))
        d = 1.0 / np.where(d > 0, d, 1.0)
        W = np.linalg.eigvalsh(S * d[:, :, None] * d[:, None, :])    # congruence: same inertia
        tol = 16 * p * np.finfo(float).eps
        for i, w in zip(idx, W, strict=True):
            name, _, sense = items[i]
            scale = max(float(np.max(np.abs(w))), np.finfo(float).tiny)
            if sense in ('>=0', '>0'):
                margin = float(w[0]) / scale
                passed = margin >= -tol if sense == '>=0' else margin > tol
            else:
                margin = -float(w[-1]) / scale
                passed = margin > tol if sense == '<0' else margin >= -tol
            out[i] = LMICheck(name, p, sense, float(w[0] if sense[0] == '>' else w[-1]), scale,
                              margin, bool(passed))
    return out


def _check_extra(criteria, needed: dict, extra: dict) -> None:
    """Refuse an `extra` that lacks a variable of a criterion, naming both."""
    names = {id(c): repr(c) for c in criteria}
    missing = [f"{name!r} of {names.get(cid, cid)}" for cid, name in needed
               if (cid, name) not in extra]
    if missing:
        raise ValueError(f"certify: extra lacks the variable(s) {', '.join(missing)}; give them "
                         "keyed (id(criterion), name), or omit extra= to certify with the "
                         "smallest values the criteria allow at P")


def _is_controller(obj) -> bool:
    """A controller (its public fields), not a model: duck-typed, so that this module
    need not import the controllers (which import it)."""
    return all(hasattr(obj, a) for a in ('ts', 'gains', 'P', 'criteria',
                                         'relaxation_function', 'variables'))

