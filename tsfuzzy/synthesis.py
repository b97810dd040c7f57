# synthesis.py - certified PDC synthesis from LMI criteria
"""PDC synthesis: criteria + relaxation -> LMIs -> solver -> certified gains.

:func:`pdc` assembles the pair blocks ``T_km`` of the chosen criteria,
applies the relaxation, solves the LMIs (Clarabel, called directly on sparse
conic data, or any cvxpy solver), and re-checks every LMI with numpy at the
returned ``P`` and ``F_k`` before it returns a controller.

"""

from __future__ import annotations

import time
import warnings
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from ._doc import TWO_RULE_EXAMPLE, insert_at_examples
from .controller import PDCController
from .criteria import Criterion, DecayRate, GuaranteedCost, InputBound, Stability
from .criteria import SynthesisVariables as _Vars
from .exceptions import CertificateError, InfeasibleError
from .lmi import Affine, LMIProblem, bmat
from .relaxations import resolve_relaxation

__all__ = ['pdc', 'certify', 'Certificate', 'LMICheck', 'pair_block']

#: Default strictness margin of non-homogeneous problems (absolute, in X-form).
DEFAULT_MARGIN = 1e-7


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
def pair_block(ts, criteria, v: _Vars, k: int, m: int, fold: bool = False) -> Affine | np.ndarray:
    """The pair block ``T_km`` of the given criteria (Affine or ndarray).

    ``T_km = [[Ups_km + terms, C_1, ...], [C_1', -D_1, ...], ...]`` with
    ``Ups_km = A_k X + X A_k' - B_k Y_m - Y_m' B_k'``.  With `fold`, Schur
    columns that are constant are folded into the first block,
    ``H + C D^-1 C'``: for the block alone an exact equivalence (``D > 0``),
    but not for sums of blocks, so it is used only with the single-sum
    relaxation of the eliminated formulation.

    Parameters
    ----------
    ts : TSSystem
    criteria : sequence of Criterion
    v : SynthesisVariables
        Symbolic or numeric variables.
    k, m : int
        The rule pair.
    fold : bool
        Fold constant Schur columns.

    Returns
    -------
    Affine or ndarray

    Examples
    --------
    >>> from tsfuzzy.criteria import SynthesisVariables
    >>> v = SynthesisVariables(np.eye(2), [np.zeros((1, 2))] * 2)
    >>> T = pair_block(ts, [tsfuzzy.DecayRate(0.5)], v, 0, 0)
    >>> T.tolist()                      # A_0 + A_0' + 2 alpha I with X = I, Y = 0
    [[5.0, -9.0], [-9.0, 1.0]]

    """
    X, Y = v.X, v.Y
    H = ts.A[k] @ X + X @ ts.A[k].T - ts.B[k] @ Y[m] - Y[m].T @ ts.B[k].T
    for c in criteria:
        for term in c.pair_terms(ts, v, k, m):
            H = H + term
    cols = []
    for c in criteria:
        for C, D in c.pair_columns(ts, v, k, m):
            if not fold or isinstance(C, Affine):
                cols.append((C, D))
            else:
                H = H + C @ np.linalg.solve(D, C.T)
    if not cols:
        return H
    rows = [[H] + [C for C, _ in cols]]
    for i, (C, D) in enumerate(cols):
        rows.append([C.T] + [-D if j == i else None for j in range(len(cols))])
    return bmat(rows)


def pdc(ts, *criteria: Criterion, relaxation: str | Callable = "auto",
        solver: str | None = None, verify: bool = True, margin: float | None = None,
        formulation: str = "auto", solver_settings: dict | None = None) -> PDCController:
    """Synthesise a PDC controller ``u = -sum_k w_k F_k x`` from LMI criteria.

    Parameters
    ----------
    ts : TSSystem
        The TS model.
    *criteria : Criterion
        Any combination of :class:`Stability`, :class:`DecayRate`,
        :class:`GuaranteedCost` (at most one), :class:`InputBound`.  Default:
        ``Stability()``.
    relaxation : str or callable
        ``"auto"`` (``"single"`` if B is common, else ``"pairwise"``),
        ``"single"``, ``"pairwise"``, ``"tuan2001"``, or a function (see
        :mod:`tsfuzzy.relaxations`).
    solver : str, optional
        None for Clarabel called directly (fastest); otherwise the name of
        a cvxpy solver (``"CLARABEL"``, ``"SCS"``, ...), through cvxpy.
    verify : bool
        Re-check every LMI with numpy and refuse results that fail (default).
        With False the controller is returned uncertified, with a warning.
    margin : float, optional
        Strictness margin: every LMI is solved as ``M <= -margin I`` (or
        ``>= margin I``).  Default 1e-7.  Problems with stability and decay
        criteria only are homogeneous in ``(X, Y)``: they are normalised with
        ``X >= I`` and margin 1, and the objective minimises a bound ``t`` on
        the gains (``[[X, Y_k'], [Y_k, t I]] >= 0``, so ``|F_k|^2 <= t``)
        instead of leaving them arbitrary.
    formulation : {"auto", "general", "eliminated"}
        ``"eliminated"`` (chosen by ``"auto"`` when B is common, the
        relaxation is ``"single"`` and no criterion needs per-rule gains, as
        :class:`InputBound` does) replaces every ``Y_k`` by the optimal
        common gain: ``R^-1 B'`` with a cost (``-BY - Y'B' + Y'RY`` is
        minimised there) or ``sigma B' / 2`` without (Finsler's lemma).  The
        optimum is the same as the general problem's, with far fewer
        variables; the resulting PDC gains are all equal.
    solver_settings : dict, optional
        Clarabel settings, or keyword arguments of ``cvxpy.Problem.solve``.

    Returns
    -------
    PDCController

    Raises
    ------
    InfeasibleError
        If the solver reports the LMIs infeasible; the message names the
        criteria, relaxation and status and suggests what to try.
    CertificateError
        If the solver fails or its answer does not pass the numeric re-check.

    Notes
    -----
    The guarantee holds while the state stays in the validity box of the TS
    model (where the model is exact).  With a common B the ``"single"``
    relaxation is exact (Remark 4 of Kladis et al. 2025): the closed loop is
    the single sum ``sum_k w_k (A_k - B F_k)``.

    Examples
    --------
    >>> import numpy as np, tsfuzzy
    >>> z = tsfuzzy.Premise('x0', bounds=(-1, 1))
    >>> A = np.array([[[2.0, -10], [1, 0]], [[-1.0, -10], [1, 0]]])
    >>> B = np.array([[[1.0], [0]], [[3.0], [0]]])
    >>> ts = tsfuzzy.TSSystem.from_vertices(A, B, [z])
    >>> ctrl = tsfuzzy.pdc(ts, tsfuzzy.DecayRate(0.1))
    >>> ctrl.relaxation, ctrl.certificate.passed, ctrl.gains.shape
    ('pairwise', True, (2, 1, 2))

    """
    criteria = _check_criteria(ts, criteria)
    name, relax = resolve_relaxation(relaxation, ts)
    formulation = _formulation(ts, criteria, name, formulation)
    homogeneous = all(c.homogeneous for c in criteria)
    if margin is None:
        margin = 1.0 if homogeneous else DEFAULT_MARGIN
    elif not (np.isfinite(margin) and margin > 0):
        raise ValueError(f"margin must be a finite positive number, got {margin}")

    t0 = time.perf_counter()
    r, n, m = ts.B.shape
    lmi = LMIProblem()
    v = _Vars(lmi.symmetric(n), _gain_variables(lmi, ts, criteria, formulation))
    for c in criteria:
        c.setup(lmi, ts, v)
    fold = formulation == 'eliminated'
    for _, M, sense in _constraints(ts, criteria, relax, v, fold):
        eye = margin * np.eye(M.shape[0])
        lmi.psd(M - eye if sense == '>=0' else -M - eye)
    lmi.psd(v.X - (1.0 if homogeneous else margin) * np.eye(n))
    objectives = [obj for c in criteria if (obj := c.objective(v)) is not None]
    lmi.minimize(objectives[0] if objectives else _gain_bound(lmi, v))
    build_time = time.perf_counter() - t0

    backend = 'clarabel' if solver is None else 'cvxpy'
    sol = lmi.solve(backend=backend, solver=solver, settings=solver_settings)
    stats = dict(sol.stats, build_time=build_time + sol.stats.get('setup_time', 0.0),
                 status=sol.status, relaxation=name, formulation=formulation)
    stats['total_time'] = stats['build_time'] + stats['solve_time']
    if sol.status in ('infeasible', 'infeasible_inaccurate'):
        raise InfeasibleError(_infeasible_message(criteria, name, sol.stats, sol.status))
    failure = (f"the solver failed (status {sol.status!r}, raw {sol.stats.get('raw_status')!r}) "
               f"on {_describe(criteria)} with relaxation '{name}'; try another solver "
               "(solver='SCS' or 'CLARABEL' through cvxpy), a larger margin, or rescaling "
               "the states")
    last_iterate = sol.status == 'solver_error'
    if sol.values is None or (last_iterate and not verify):
        raise CertificateError(failure)

    Xs = sol.value(v.X)
    Xs = 0.5 * (Xs + Xs.T)
    try:
        P = np.linalg.inv(Xs)
    except np.linalg.LinAlgError:
        raise CertificateError(failure) from None
    P = 0.5 * (P + P.T)
    gains = np.array([np.linalg.solve(Xs, sol.value(Y).T).T for Y in v.Y])
    certificate = None
    if verify:
        certificate = certify(ts, criteria, relax, P, gains,
                              {key: sol.value(val) for key, val in v.extra.items()}, fold)
        if not certificate.passed:
            if last_iterate:
                raise CertificateError(failure)
            bad = next(c for c in certificate.checks if not c.passed)
            raise CertificateError(
                f"the solver reported {sol.status!r} but the numeric re-check failed: "
                f"{bad.name} has eigenvalue {bad.extreme_eig:.3g} (needs {bad.sense}); no "
                "controller is returned. Try a larger margin, tighter solver tolerances, or "
                "another relaxation")
        if last_iterate:
            stats['status'] = 'certified_last_iterate'
            warnings.warn(
                f"the solver stopped on a numerical error ({sol.stats.get('raw_status')}); "
                "its last iterate passed the certificate and is returned: the controller is "
                "certified, its cost bound may not be optimal", stacklevel=2)
    else:
        warnings.warn("pdc(verify=False): the controller is not certified", stacklevel=2)
    closed = ts.A - np.einsum('kij,kjl->kil', ts.B, gains)
    rho = float(max(np.max(np.abs(np.linalg.eigvals(Acl))) for Acl in closed))
    cost = next((c for c in criteria if isinstance(c, GuaranteedCost)), None)
    alpha = max([c.alpha for c in criteria if isinstance(c, DecayRate)], default=0.0)
    ctrl = PDCController(
        ts=ts, gains=gains, P=P, X=Xs, eta=None if cost is None else cost.bound(P),
        alpha=alpha, relaxation=name, spectral_radius=rho, solver_stats=stats,
        certificate=certificate, criteria=criteria)
    _warn_outside_region(ctrl)
    return ctrl


def _warn_outside_region(ctrl) -> None:
    """Warn when an initial state of a criterion lies outside the certified region."""
    from .analysis import certified_region

    points = [c.x0 for c in ctrl.criteria if getattr(c, 'x0', None) is not None]
    if not points or ctrl.ts._domain is None:
        return
    region = certified_region(ctrl)
    outside = [x for x in np.vstack(points) if not region.contains(x)]
    if outside:
        warnings.warn(
            f"{len(outside)} initial state(s) of the criteria lie outside the certified region "
            f"(x'Px <= {region.level:.4g}, limited by the bounds of {region.binding}): the "
            "guarantee covers them only while the trajectory stays in the validity box; see "
            "tsfuzzy.certified_region and tsfuzzy.validity_report", stacklevel=3)


@insert_at_examples(TWO_RULE_EXAMPLE, before=False)
def certify(ts, criteria, relax: Callable, P: np.ndarray, gains: np.ndarray,
            extra: dict, fold: bool = False) -> Certificate:
    """Re-evaluate every LMI with numpy at ``X = P^-1``, ``Y_k = F_k X``.

    Parameters
    ----------
    ts : TSSystem
    criteria : sequence of Criterion
    relax : callable
        The relaxation function.
    P : ndarray, shape (n, n)
        Lyapunov matrix.
    gains : ndarray, shape (r, m, n)
        PDC gains.
    extra : dict
        Values of the criteria's own variables (e.g. the cost bound).
    fold : bool
        Fold the Schur columns of the pair blocks (see :func:`pair_block`);
        only valid with the single-sum relaxation.

    Returns
    -------
    Certificate

    Examples
    --------
    >>> ctrl = tsfuzzy.pdc(ts, tsfuzzy.DecayRate(0.2))
    >>> relax = tsfuzzy.RELAXATIONS[ctrl.relaxation]
    >>> certify(ts, ctrl.criteria, relax, ctrl.P, ctrl.gains, {}).passed
    True
    >>> certify(ts, ctrl.criteria, relax, ctrl.P, -ctrl.gains, {}).passed
    False

    """
    eig = np.linalg.eigvalsh(P)
    checks = [_check("P > 0", -P, '<0')]
    if eig[0] <= 0:
        return Certificate(tuple(checks), False, checks[0].margin, "P > 0")
    X = np.linalg.inv(P)
    X = 0.5 * (X + X.T)
    v = _Vars(X, [F @ X for F in gains], dict(extra))
    checks += [_check(name, M, sense)
               for name, M, sense in _constraints(ts, criteria, relax, v, fold)]
    worst = min(checks, key=lambda c: c.margin)
    return Certificate(tuple(checks), all(c.passed for c in checks), worst.margin, worst.name)


#
# Private helpers
#

def _constraints(ts, criteria, relax, v, fold: bool = False) -> list:
    """All constraints as (name, M, sense) with sense '<0', '<=0' or '>=0'."""
    cache = {}

    def T(k, m):
        if (k, m) not in cache:
            cache[(k, m)] = pair_block(ts, criteria, v, k, m, fold)
        return cache[(k, m)]

    out = [(name, M, '<0' if strict else '<=0')
           for name, M, strict in relax(T, ts.nrules, ts.overlap)]
    out += [(name, M, '>=0') for c in criteria for name, M in c.constraints(ts, v)]
    return out


def _formulation(ts, criteria, relaxation: str, formulation: str) -> str:
    exact = ts.common_B and relaxation == 'single' and all(c.eliminable for c in criteria)
    if formulation == 'auto':
        return 'eliminated' if exact else 'general'
    if formulation == 'eliminated' and not exact:
        raise ValueError("formulation 'eliminated' is exact only for a common B, the 'single' "
                         "relaxation and criteria without per-rule gain constraints "
                         "(InputBound); use formulation='general'")
    if formulation not in ('general', 'eliminated'):
        raise ValueError(f"unknown formulation {formulation!r}; use 'auto', 'general' or "
                         "'eliminated'")
    return formulation


def _gain_variables(lmi, ts, criteria, formulation: str) -> list:
    """The Y_k: free variables, or one optimal common gain (eliminated form)."""
    r, n, m = ts.B.shape
    if formulation == 'general':
        return [lmi.full(m, n) for _ in range(r)]
    cost = next((c for c in criteria if isinstance(c, GuaranteedCost)), None)
    Y = cost.optimal_gain(ts.B[0]) if cost is not None else lmi.scaled(0.5 * ts.B[0].T)
    return [Y] * r


def _gain_bound(lmi, v) -> Affine:
    """Objective t with [[X, Y_k'], [Y_k, t I]] >= 0: keeps |F_k|^2 <= t (X >= I)."""
    tI = lmi.scaled(np.eye(v.Y[0].shape[0]))
    for Y in {id(Y): Y for Y in v.Y}.values():
        lmi.psd(bmat([[v.X, Y.T], [Y, tI]]))
    (k,) = tI.terms
    return Affine(np.zeros((1, 1)), {k: np.ones((1, 1, 1))})


def _check(name: str, M: np.ndarray, sense: str) -> LMICheck:
    M = 0.5 * (M + M.T)
    w = np.linalg.eigvalsh(M)
    scale = max(float(np.max(np.abs(w))), np.finfo(float).tiny)
    if sense == '>=0':
        extreme, passed = float(w[0]), bool(w[0] >= 0)
        margin = extreme / scale
    else:
        extreme = float(w[-1])
        passed = bool(extreme < 0) if sense == '<0' else bool(extreme <= 0)
        margin = -extreme / scale
    return LMICheck(name, M.shape[0], sense, extreme, scale, margin, passed)


def _check_criteria(ts, criteria) -> tuple:
    from .tsmodel import TSSystem

    if not isinstance(ts, TSSystem):
        raise TypeError(f"pdc needs a tsfuzzy.TSSystem, got {type(ts).__name__}")
    if not criteria:
        criteria = (Stability(),)
    for c in criteria:
        if not isinstance(c, Criterion):
            raise TypeError(f"criteria must be tsfuzzy criteria (Stability(), DecayRate(a), "
                            f"...), got {c!r}")
        c.check(ts)
    if sum(isinstance(c, GuaranteedCost) for c in criteria) > 1:
        raise ValueError("pdc accepts at most one GuaranteedCost criterion (one objective)")
    return tuple(criteria)


def _describe(criteria) -> str:
    return " + ".join(repr(c) for c in criteria)


def _infeasible_message(criteria, relaxation: str, stats: dict, status: str) -> str:
    hints = []
    if relaxation == 'pairwise':
        hints.append("a less conservative relaxation (relaxation='tuan2001')")
    hints.append("a smaller validity domain (tighter premise bounds)")
    for c in criteria:
        if isinstance(c, DecayRate):
            hints.append(f"a smaller decay rate than alpha={c.alpha:g}")
        if isinstance(c, InputBound):
            hints.append("larger input bounds mu or initial states closer to the origin")
    return (f"the LMIs are infeasible: criteria {_describe(criteria)}, relaxation "
            f"'{relaxation}', solver {stats.get('solver')} status {status!r} "
            f"(raw {stats.get('raw_status')!r}). Try " + "; or ".join(hints) + "."
            + (" (With a common B, 'single' is already exact: another relaxation will not "
               "help.)" if relaxation == 'single' else ""))
