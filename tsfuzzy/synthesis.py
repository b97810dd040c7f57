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
from types import MappingProxyType

import numpy as np

from ._doc import TWO_RULE_EXAMPLE, insert_at_examples
from .backend_clarabel import solve_clarabel
from .backend_cvxpy import solve_cvxpy
from .conic import ConicProblem, equilibrate, verify_infeasibility
from .controller import PDCController
from .criteria import Criterion, DecayRate, GuaranteedCost, InputBound, Stability, _is_discrete
from .criteria import SynthesisVariables as _Vars
from .exceptions import CertificateError, InfeasibleError
from .ipm import solve_ipm
from .lmi import Affine, LMIProblem, bmat
from .relaxations import resolve_relaxation

__all__ = ['pdc', 'is_feasible', 'certify', 'Certificate', 'LMICheck', 'pair_block']

#: Default relative back-off from the optimal objective (see :func:`pdc`).
DEFAULT_BACKOFF = 1e-4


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
    M = ts.A[k] @ X - ts.B[k] @ Y[m]
    discrete = _is_discrete(ts)
    H = -X if discrete else M + M.T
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
    if discrete:        # [[H, M'], [M, -X]]: x[k] and x[k+1] rows, then the columns
        nxt = [col for c in criteria for col in c.pair_columns_next(ts, v, k, m)]
        cols = [(C, D, 0) for C, D in cols] + [(C, D, 1) for C, D in nxt]
        head = [[H, M.T] + [C if r == 0 else None for C, _, r in cols],
                [M, -X] + [C if r == 1 else None for C, _, r in cols]]
        return bmat(head + [[C.T if r == 0 else None, C.T if r == 1 else None]
                            + [-D if j == i else None for j in range(len(cols))]
                            for i, (C, D, r) in enumerate(cols)])
    if not cols:
        return H
    rows = [[H] + [C for C, _ in cols]]
    for i, (C, D) in enumerate(cols):
        rows.append([C.T] + [-D if j == i else None for j in range(len(cols))])
    return bmat(rows)


def pdc(ts, *criteria: Criterion, relaxation: str | Callable = "auto",
        solver: str | None = None, verify: bool = True, margin: float | None = None,
        formulation: str = "auto", solver_settings: dict | None = None,
        backoff: float = DEFAULT_BACKOFF, hints: bool = True) -> PDCController:
    """Synthesise a PDC controller ``u = -sum_k w_k F_k x`` from LMI criteria.

    Parameters
    ----------
    ts : TSSystem
        The TS model.
    *criteria : Criterion
        Any combination of :class:`Stability`, :class:`DecayRate`,
        :class:`GuaranteedCost` (at most one), :class:`InputBound`,
        :class:`RegionContains` or criteria of one's own.  Default:
        ``Stability()``.
    relaxation : str or callable
        ``"auto"`` (``"single"`` if B is common, else ``"pairwise"``),
        ``"single"``, ``"pairwise"``, ``"tuan2001"``, or a function (see
        :mod:`tsfuzzy.relaxations`).
    solver : str, optional
        None chooses: tsfuzzy's structured interior-point method
        (:func:`tsfuzzy.solve_ipm`) for models with 8 rules or more, where
        it measured faster (1.5x on the AUV's 32 rules, 3x at 128 rules,
        5-30x on genuine pair conditions), and Clarabel called directly for
        smaller ones.
        ``"clarabel"`` or ``"ipm"`` force one of them; any other name is a
        cvxpy solver (``"CLARABEL"``, ``"SCS"``, ...), through cvxpy.  A
        failed or undecided IPM solve is retried with Clarabel; feasibility and
        infeasibility are always decided with Clarabel's phase-I problem and
        certificate.
    verify : bool
        Re-check every LMI with numpy and refuse results that fail (default).
        With False the controller is returned uncertified, with a warning.
    margin : float, optional
        Margin of the strict LMIs in the first (optimising) solve, in
        equilibrated coordinates; default 0.  Not needed: the back-off
        solve gives the returned point its margin.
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
    backoff : float
        Relative back-off from the optimum: the returned point has the
        largest margin among those with objective at most
        ``(1 + backoff)`` times the optimum (default 1e-4).
    hints : bool
        On an infeasible problem, compute what would work (a few more
        solves, skipped when the refused design took more than
        ``HINT_BUDGET`` = 5 s): the largest feasible decay rate, the input
        bound scaling that works, the criterion that makes the difference.

    Returns
    -------
    PDCController
        ``ctrl.eta`` is the certified bound at the returned point,
        ``ctrl.solver_stats['eta_solver']`` the solver's optimum.

    Raises
    ------
    InfeasibleError
        Only when the LMIs are proven infeasible: a dual certificate,
        re-checked with numpy, is attached as ``err.certificate``; the
        message names the criteria and relaxation and says what would work.
    CertificateError
        If the problem is feasible (or undecided) but no point passed the
        numeric re-check; the message gives the best margin reached.

    Notes
    -----
    The pipeline: every LMI problem is solved in equilibrated coordinates
    (variables scaled, every block scaled by a diagonal congruence, the
    objective normalised; see :mod:`tsfuzzy.conic`) and mapped back exactly.
    The optimum of a cost problem lies on the boundary of its strict LMIs,
    so a second solve (back-off) maximises the smallest margin of all LMIs
    with the objective capped at ``(1 + backoff)`` times the optimum.  If
    the first solve fails, a phase-I problem (maximise the margin alone)
    decides between a feasible point (then the design is retried from it)
    and infeasibility, proven by its dual; for a cost problem the
    feasibility problem without the cost is tried too (a cost criterion
    never changes feasibility).  The certificate is always computed in the
    user's coordinates from ``P`` and ``F_k`` alone.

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
    if any(getattr(c, 'level', None) == 'auto' for c in criteria):
        return _pdc_auto_level(ts, criteria, dict(
            relaxation=relaxation, solver=solver, verify=verify, margin=margin,
            formulation=formulation, solver_settings=solver_settings, backoff=backoff))
    name, relax = resolve_relaxation(relaxation, ts)
    formulation = _formulation(ts, criteria, name, formulation)
    if margin is not None and not (np.isfinite(margin) and margin >= 0):
        raise ValueError(f"margin must be a finite non-negative number, got {margin}")
    if not (np.isfinite(backoff) and backoff > 0):
        raise ValueError(f"backoff must be a finite positive number, got {backoff}")
    t_start = time.perf_counter()
    design = _Design.build(ts, criteria, name, relax, formulation)
    solver = _default_solver(ts, name) if solver is None else solver
    try:
        point, status, run = _synthesise(design, solver, solver_settings or {},
                                         margin or 0.0, backoff, verify)
    except InfeasibleError as err:
        spent = time.perf_counter() - t_start
        if hints and spent <= HINT_BUDGET:
            err.add_hints(_hints(design))
        elif hints:
            err.add_hints([f"(no hints searched: the refused design took {spent:.3g} s, each "
                           "hint takes a few more solves; use tsfuzzy.is_feasible to try "
                           "variants)"])
        raise
    P, gains, X, extra = point.user()
    if not verify:
        warnings.warn("pdc(verify=False): the controller is not certified", stacklevel=2)
    if status == 'certified_feasible_point':
        warnings.warn(
            "the optimising solve failed twice; a strictly feasible point of the LMIs (from "
            "the phase-I problem) is returned: the controller is certified, its cost bound "
            "is not optimal", stacklevel=2)
    ctrl = PDCController(
        ts=ts, gains=gains, P=P, X=X, eta=_cost_bound(criteria, P), alpha=_decay(criteria),
        relaxation=name, spectral_radius=_spectral_radius(ts, gains),
        solver_stats=run.stats(status), certificate=point.certificate, criteria=criteria,
        variables=design.public_variables(extra), formulation=formulation,
        relaxation_function=relax)
    _warn_outside_region(ctrl)
    return ctrl


def is_feasible(ts, *criteria: Criterion, relaxation: str | Callable = "auto",
                formulation: str = "auto", solver_settings: dict | None = None) -> bool | None:
    """Decide whether the LMIs of a design are feasible (one phase-I solve).

    Parameters
    ----------
    ts : TSSystem
    *criteria : Criterion
    relaxation, formulation, solver_settings
        As for :func:`pdc`.

    Returns
    -------
    bool or None
        True with a certified strictly feasible point, False with a
        verified infeasibility certificate, None when neither could be
        established (the problem lies on the boundary of feasibility).

    Examples
    --------
    >>> import numpy as np, tsfuzzy
    >>> A = np.array([[[1.0, 0.0], [0.0, -1.0]]])       # the mode at -1 is not actuated
    >>> ts = tsfuzzy.TSSystem.from_vertices(A, np.array([[1.0], [0.0]]), [])
    >>> is_feasible(ts, tsfuzzy.DecayRate(0.9)), is_feasible(ts, tsfuzzy.DecayRate(1.1))
    (True, False)

    """
    criteria = _check_criteria(ts, criteria)
    if any(getattr(c, 'level', None) == 'auto' for c in criteria):
        raise ValueError("is_feasible: give the criteria a level (level='auto' is a search "
                         "of pdc)")
    name, relax = resolve_relaxation(relaxation, ts)
    formulation = _formulation(ts, criteria, name, formulation)
    return _decide(_Design.build(ts, criteria, name, relax, formulation), solver_settings)


def _decide(design: _Design, settings: dict | None = None) -> bool | None:
    """Feasible (a certified point), infeasible (a verified certificate), or None."""
    run = _Run(design, None, settings or {})
    point, cert, _ = run.phase_one(design)
    if point is not None and run.accept(point):
        return True
    if cert is not None and cert.valid:
        return False
    try:                    # last resort: the whole pipeline, in both coordinates
        _synthesise(design, None, settings or {})
        return True
    except InfeasibleError:
        return False
    except CertificateError:
        return None


def _synthesise(design: _Design, solver, settings: dict, margin: float = 0.0,
                backoff: float = DEFAULT_BACKOFF, verify: bool = True):
    """``(point, status, run)`` of a design; undecided in the surrogate's coordinates,
    the design is solved again in the user's (measured necessary near the feasibility
    boundary of the AUV model), by Clarabel if the IPM was the one undecided."""
    try:
        run = _Run(design, solver, settings, margin, backoff, verify)
        return (*run.solve(), run)
    except CertificateError:
        if not design.transform:
            raise
    if solver == 'ipm':
        solver, settings = None, {}
    run = _Run(design.rebuilt(transform=False), solver, settings, margin, backoff, verify)
    return (*run.solve(), run)


def _hints(design: _Design) -> list[str]:
    """What would work, found with a few phase-I solves."""
    ts, criteria = design.ts, design.criteria

    def feasible(crit) -> bool:
        crit = tuple(crit) or (Stability(),)
        formulation = _formulation(ts, crit, design.relaxation, 'auto')
        return bool(_decide(_Design.build(ts, crit, design.relaxation, design.relax,
                                          formulation)))

    out = []
    if len(criteria) > 1:
        out += [f"without {c!r} the LMIs are feasible" for c in criteria
                if feasible(x for x in criteria if x is not c)]
    for i, c in enumerate(criteria):
        others = criteria[:i] + criteria[i + 1:]
        if isinstance(c, DecayRate):
            out.append(_decay_hint(c, lambda a, o=others: feasible(o + (DecayRate(a),))))
        elif isinstance(c, InputBound):
            hint = _input_bound_hint(
                c, lambda s, o=others, c=c: feasible(o + (InputBound(c.mu * s, c.x0, c.level),)))
            out += [hint] if hint else []
    return out


def _decay_hint(c: DecayRate, feasible: Callable) -> str:
    best = _bisect(feasible, 0.0, c.alpha, c.alpha / 64)
    return ("no decay rate is feasible (not even stabilisation)" if best is None else
            f"the largest feasible decay rate is about alpha={best:.4g}")


def _input_bound_hint(c: InputBound, feasible: Callable) -> str | None:
    """The smallest scaling of mu that is feasible, if any below 1e6."""
    if not feasible(1e6):
        return None
    lo, hi = 1.0, 4.0
    while not feasible(hi):
        lo, hi = hi, hi * 4
    scale = _bisect(feasible, lo, hi, (hi - lo) / 8, largest=False)
    return (f"InputBound is feasible with mu about {scale:.3g} times larger "
            f"(mu={np.array2string(c.mu * scale, precision=4)})")


def _bisect(feasible: Callable, lo: float, hi: float, tol: float, largest: bool = True):
    """The feasibility edge between lo and hi: the largest feasible value (feasible
    below), or with ``largest=False`` the smallest (feasible at hi and above); None if
    no tested value was feasible."""
    good = None if largest else hi
    while hi - lo > tol:
        mid = 0.5 * (lo + hi)
        ok = feasible(mid)
        if ok:
            good = mid
        if ok == largest:
            lo = mid
        else:
            hi = mid
    return good


#
# The synthesis pipeline: design -> equilibrated solves -> back-off -> certified point
#

@dataclass(repr=False)
class _Point:
    """A solution of a design's LMIs (user coordinates) and the margin it was found with."""

    design: _Design
    x_user: np.ndarray
    margin: float
    certificate: Certificate | None = None

    @property
    def values(self) -> dict:
        return self.design.lmi.unpack(self.x_user)

    def lyapunov_and_gains(self):
        """``P``, gains and ``X`` in the design's (scaled) coordinates."""
        v = self.design.v
        X = _sym(_value(self.values, v.X))
        P = _sym(np.linalg.inv(X))
        gains = np.array([np.linalg.solve(X, _value(self.values, Y).T).T for Y in v.Y])
        return P, gains, X

    def user(self):
        """``P``, gains, ``X`` and the criteria's variables in the user's coordinates."""
        d = self.design
        P, gains, X = self.lyapunov_and_gains()
        Li = np.linalg.inv(d.L)
        keys = {id(t): id(u) for t, u in zip(d.criteria, d.user_criteria, strict=True)}
        extra = {(keys[cid], name): val for (cid, name), val in self.extra.items()
                 if cid in keys}
        return (_sym(Li.T @ P @ Li), np.einsum('ij,kjl,lm->kim', d.T, gains, Li),
                _sym(d.L @ X @ d.L.T), extra)

    @property
    def extra(self) -> dict:
        return {key: _value(self.values, val) for key, val in self.design.v.extra.items()}


@dataclass(repr=False)
class _Design:
    """The LMIs of one design: the problem, its variables, which blocks are strict."""

    ts: object
    criteria: tuple
    relaxation: str
    relax: Callable
    formulation: str
    homogeneous: bool
    lmi: LMIProblem
    v: _Vars
    prob: ConicProblem
    build_time: float
    user_ts: object
    user_criteria: tuple
    L: np.ndarray
    T: np.ndarray

    @classmethod
    def build(cls, ts, criteria, relaxation, relax, formulation,
              gain_bound: bool = True, transform: bool = True) -> _Design:
        """The LMIs, in the coordinates of :func:`_coordinates` (with `transform`) or
        the user's.

        Without an objective of their own, homogeneous criteria minimise a
        bound on the gains (unless `gain_bound` is False, as for phase I).
        """
        t0 = time.perf_counter()
        user_ts, user_criteria = ts, criteria
        L, T, ts, criteria = _coordinates(ts, criteria) if transform else \
            _identity(ts, criteria)
        n = ts.A.shape[1]
        lmi = LMIProblem()
        v = _Vars(lmi.symmetric(n), _gain_variables(lmi, ts, criteria, formulation))
        for c in criteria:
            c.setup(lmi, ts, v)
        for name, M, sense in _constraints(ts, criteria, relax, v, formulation == 'eliminated'):
            if sense == '>=0':
                lmi.psd(M, name)
            else:
                lmi.psd(-M, name, strict=sense == '<0')
        homogeneous = all(c.homogeneous for c in criteria)
        if homogeneous:     # scale invariant: X >= I and margin 1 lose nothing
            lmi.psd(v.X - np.eye(n), "X >= I (normalisation)")
        else:
            lmi.psd(v.X, "X > 0", strict=True)
        objectives = [obj for c in criteria if (obj := c.objective(v)) is not None]
        if objectives:                  # several (a cost and an L2 gain): their sum
            lmi.minimize(sum(objectives[1:], objectives[0]))
        elif gain_bound:
            v.extra[(None, 'gain bound')] = _gain_bound(lmi, v)
            lmi.minimize((1.0 / v.Y[0].shape[0]) * LMIProblem.trace(v.extra[(None, 'gain bound')]))
        prob = lmi.conic()
        return cls(ts, criteria, relaxation, relax, formulation, homogeneous, lmi, v, prob,
                   time.perf_counter() - t0, user_ts, user_criteria, L, T)

    @property
    def fold(self) -> bool:
        return self.formulation == 'eliminated'

    @property
    def transform(self) -> bool:
        """True if the design is solved in the surrogate's coordinates (not the user's)."""
        return self.ts is not self.user_ts

    def rebuilt(self, **kwargs) -> _Design:
        """The same design built again (other coordinates, no gain bound, ...)."""
        args = dict(gain_bound=(None, 'gain bound') in self.v.extra, transform=self.transform)
        args.update(kwargs)
        return _Design.build(self.user_ts, self.user_criteria, self.relaxation, self.relax,
                             self.formulation, **args)

    @property
    def strict(self) -> list[int]:
        return [i for i, s in enumerate(self.prob.strict) if s]

    def point(self, x_user: np.ndarray, margin: float) -> _Point:
        return _Point(self, np.asarray(x_user, dtype=float), float(margin))

    def phase_one_design(self) -> _Design:
        """The design without the gain-bound objective, which phase I does not need."""
        if (None, 'gain bound') in self.v.extra:
            return self.rebuilt(gain_bound=False)
        return self

    def pack(self, X: np.ndarray, Y: list, extra: dict) -> np.ndarray:
        """The variable vector (user coordinates) holding the given values."""
        x = np.zeros(self.prob.nvar)
        offsets = self.lmi._offsets()
        pairs = [(self.v.X, X)] + list(zip(self.v.Y, Y, strict=True)) + \
            [(self.v.extra[key], val) for key, val in extra.items() if key in self.v.extra]
        for expr, val in pairs:
            if not isinstance(expr, Affine):
                continue
            ((k, coef),) = expr.terms.items()
            sol, *_ = np.linalg.lstsq(coef.reshape(-1, coef.shape[2]),
                                      np.ravel(val) - expr.const.ravel(), rcond=None)
            x[offsets[k]:offsets[k + 1]] = sol
        return x

    def pack_gains(self, X: np.ndarray, gains: np.ndarray, extra: dict | None = None
                   ) -> np.ndarray:
        """The variable vector of ``X``, ``Y_k = F_k X``, the criteria's variables and the
        gain bound ``max_k |F_k X F_k'|`` (where the design has one)."""
        extra = dict(extra or {})
        extra[(None, 'gain bound')] = np.eye(gains.shape[1]) * max(
            float(np.linalg.eigvalsh(F @ X @ F.T)[-1]) for F in gains)
        return self.pack(X, [F @ X for F in gains], extra)

    def scaled_at(self, x: np.ndarray) -> ConicProblem:
        """The problem with its variables scaled by the magnitudes of ``x`` and its rows
        equilibrated (the coordinates of a solve started from ``x``)."""
        return equilibrate(self.prob.scaled(_magnitudes(self.lmi, x),
                                            np.ones(self.prob.A.shape[0]), 1.0),
                           columns=False)

    def lift(self, point: _Point) -> _Point | None:
        """A certified point of this design from one of its feasibility design.

        The criteria left out (costs) never change feasibility: their
        conditions hold once ``(X, Y)`` is scaled down far enough, with
        their own variables at the smallest values they allow
        (:meth:`Criterion.certified_values`).
        """
        P, gains, X = self.from_user(*point.user()[:2])
        for c in 10.0 ** -np.arange(0.0, 13.0):
            Pc = P / c
            Fc = np.array([Y @ Pc if isinstance(Y, np.ndarray) else F
                           for Y, F in zip(self.v.Y, gains, strict=True)])
            extra = {key: val for crit in self.criteria
                     for key, val in crit.certified_values(Pc).items()}
            cert = certify(self.ts, self.criteria, self.relax, Pc, Fc, extra, self.fold)
            if cert.passed:
                lifted = self.point(self.pack_gains(c * X, Fc, extra), 0.0)
                lifted.certificate = cert
                return lifted
        return None

    def from_user(self, P: np.ndarray, gains: np.ndarray):
        """``P``, gains and ``X`` of the user's coordinates in this design's."""
        Pd = _sym(self.L.T @ P @ self.L)
        Fd = np.einsum('ij,kjl,lm->kim', np.linalg.inv(self.T), gains, self.L)
        return Pd, Fd, _sym(np.linalg.inv(Pd))

    def feasibility_design(self) -> _Design | None:
        """The design without the criteria that never change feasibility (costs)."""
        kept = tuple(c for c in self.user_criteria if not c.preserves_feasibility)
        if len(kept) == len(self.user_criteria):
            return None
        kept = kept or (Stability(),)
        formulation = _formulation(self.user_ts, kept, self.relaxation, 'auto')
        return _Design.build(self.user_ts, kept, self.relaxation, self.relax, formulation,
                             transform=self.transform)

    def public_variables(self, extra: dict) -> tuple:
        """The criteria's own variables, one read-only dict per criterion."""
        out = []
        for c in self.user_criteria:
            vals = {name: _readonly(val) for (cid, name), val in extra.items() if cid == id(c)}
            out.append(MappingProxyType(vals))
        return tuple(out)


class _Run:
    """One synthesis: the solves of a design, in the order the pipeline needs them."""

    def __init__(self, design: _Design, solver, settings: dict, margin: float = 0.0,
                 backoff: float = DEFAULT_BACKOFF, verify: bool = True) -> None:
        self.design = design
        self.solver = solver
        self.settings = settings
        self.margin = margin
        self.backoff = backoff
        self.verify = verify
        self.stages: list[dict] = []
        self.eta_solver = None
        self.backoff_used = None
        self._phase_one: dict[int, tuple] = {}

    def accept(self, point: _Point) -> bool:
        """Certify a candidate point (always accepted without verification)."""
        if not self.verify:
            return True
        d = point.design
        P, gains, _, extra = point.user()
        point.certificate = certify(d.user_ts, d.user_criteria, d.relax, P, gains, extra,
                                    d.fold)
        return point.certificate.passed

    # --- the stages ----------------------------------------------------

    def solve(self) -> tuple[_Point, str]:
        """The certified point of the design, or raise InfeasibleError / CertificateError."""
        d = self.design
        scaled = _normalised(d.prob)
        point, res, main = self.optimise(scaled)
        if point is not None:
            return point, 'certified'
        if res.status.startswith('infeasible'):
            cert = verify_infeasibility(main, res.z, main.b if d.homogeneous else scaled.b)
            if cert is not None and cert.valid:
                raise self.infeasible(cert, d)
        start, cert, used = self.phase_one(d)
        if start is None:
            if cert is not None and cert.valid:
                raise self.infeasible(cert, used)
            raise CertificateError(
                f"could not decide feasibility of {_describe(d.criteria)} with relaxation "
                f"'{d.relaxation}': the optimising solve ended {res.status!r} and the "
                "feasibility (phase-I) problem reached no positive margin nor a valid "
                "infeasibility certificate"
                + ("" if cert is None else f" ({cert})")
                + ": the problem lies at the boundary of feasibility. Try a slightly "
                "smaller decay rate or validity box, or another solver (solver='SCS')")
        if start.design is not d:
            _, gains, X = d.from_user(*start.user()[:2])
            start = d.point(d.pack_gains(X, gains), start.margin)
        rescaled = d.scaled_at(start.x_user)
        if self.solver == 'ipm':          # the retry goes to Clarabel, the robust one
            self.solver, self.settings = None, {}
        point, _, _ = self.optimise(rescaled)
        if point is not None:
            return point, 'certified'
        if self.accept(start):
            return start, 'certified_feasible_point'
        raise CertificateError(
            f"the LMIs of {_describe(d.criteria)} with relaxation '{d.relaxation}' are "
            f"feasible (phase-I margin {start.margin:.3g}) but no point passed the numeric "
            "re-check; try another solver (solver='SCS') or rescaling the states")

    def optimise(self, scaled: ConicProblem):
        """Minimise the objective, then back off; None unless a point is accepted."""
        d = self.design
        shift = 1.0 if d.homogeneous else self.margin
        main = scaled.shifted(d.strict, shift) if shift else scaled
        res = self._solve('optimise', main)
        if not (res.status.startswith('optimal') and res.x is not None):
            return None, res, main
        x = main.user_x(res.x)
        obj = float(d.prob.q @ x)
        if self.eta_solver is None:
            self.eta_solver = obj
        first = d.point(x, shift)
        if d.homogeneous and self.accept(first):   # margin 1 by the normalisation
            return first, res, main
        for factor in (1.0, 10.0):
            point = self.back_off(x, obj, factor * self.backoff)
            if point is not None and self.accept(point):
                return point, res, main
        point = self.blend(x, obj)
        return point, res, main

    def blend(self, x: np.ndarray, obj: float) -> _Point | None:
        """The optimum moved towards the phase-I point until it certifies.

        When the margin the back-off can reach at ``(1 + backoff)`` times the
        optimum is below the solver's tolerance (stiff problems), the convex
        combination ``(1 - theta) x* + theta x_I`` of the optimum and the
        strictly feasible phase-I point is feasible with margin
        ``theta`` times the phase-I margin, at a cost ``theta`` times the gap
        between the two objectives: the smallest ``theta`` (decades from
        1e-12) whose point passes the certificate is taken.
        """
        d = self.design
        start, _, _ = self.phase_one(d)
        if start is None or start.x_user.size != x.size:
            return None
        for theta in 10.0 ** -np.arange(12.0, -1.0, -1.0):
            point = d.point((1 - theta) * x + theta * start.x_user, theta * start.margin)
            if self.accept(point):
                blended = float(d.prob.q @ point.x_user)
                self.backoff_used = (blended - obj) / max(abs(obj), np.finfo(float).tiny)
                return point
        return None

    def back_off(self, x: np.ndarray, obj: float, backoff: float) -> _Point | None:
        """Largest smallest margin of all LMIs with the objective at most (1 + backoff) obj."""
        d = self.design
        probS = d.scaled_at(x)
        cap = probS.obj_scale * (obj + backoff * max(abs(obj), np.finfo(float).tiny))
        prob = probS.with_margin(range(len(d.prob.sizes)), cap=1.0, objective_cap=cap)
        res = self._solve('back-off', prob, _LOOSE)
        if res.x is None or not res.status.startswith('optimal') or res.x[-1] <= 0:
            return None
        self.backoff_used = backoff
        return d.point(prob.user_x(res.x), res.x[-1])

    def phase_one(self, design: _Design):
        """Maximise the margin of the strict LMIs alone: a point, or a proof of infeasibility.

        Returns ``(point, certificate, design)``: the point if the margin is
        positive, else the verified certificate (of this design or of its
        feasibility design without the cost) and the design it proves.  The
        answer is kept: the blend and the failure path may both ask for it.
        """
        if id(design) not in self._phase_one:
            self._phase_one[id(design)] = (design, self._phase_one_solve(design))
        return self._phase_one[id(design)][1]

    def _phase_one_solve(self, design: _Design):
        design = design.phase_one_design()
        scaled = equilibrate(design.prob)
        prob = scaled.with_margin(design.strict, cap=1.0)
        res = self._solve('phase I', prob, clarabel=True)
        if res.x is not None and res.status.startswith('optimal') and res.x[-1] > _MIN_MARGIN:
            point = design.point(prob.user_x(res.x), res.x[-1])
            if self.accept(point):
                return point, None, design
        nblocks = len(design.prob.sizes)
        base = prob.restricted(nblocks)
        z = None if res.z is None else res.z[:base.A.shape[0]]
        cert = verify_infeasibility(base, z)
        if cert is not None and cert.valid:
            return None, cert, design
        reduced = design.feasibility_design()
        if reduced is not None:
            point, cert2, used = self.phase_one(reduced)
            if point is not None:
                return design.lift(point), None, design
            if cert2 is not None and cert2.valid:
                return None, cert2, used
        return None, cert, design

    # --- reporting -----------------------------------------------------

    def infeasible(self, cert, design: _Design) -> InfeasibleError:
        return InfeasibleError(_infeasible_message(self.design, design, cert), certificate=cert)

    def stats(self, status: str) -> dict:
        first = next((s for s in self.stages if s['stage'] == 'optimise'), self.stages[0])
        solve_time = sum(s['solve_time'] + s['setup_time'] for s in self.stages)
        backoff_time = sum(s['solve_time'] + s['setup_time'] for s in self.stages
                           if s['stage'] == 'back-off')
        d = self.design
        return dict(
            solver=first['solver'], backend=first['backend'], status=status,
            relaxation=d.relaxation, formulation=d.formulation,
            build_time=d.build_time, solve_time=solve_time, backoff_time=backoff_time,
            total_time=d.build_time + solve_time, iterations=first['iterations'],
            raw_status=first['raw_status'], n_variables=first['n_variables'],
            n_lmis=len(d.prob.sizes), eta_solver=self.eta_solver,
            backoff=self.backoff_used, stages=tuple(self.stages))

    def _solve(self, stage: str, prob: ConicProblem, defaults: dict | None = None,
               clarabel: bool = False):
        settings = {**(defaults or {}), **self.settings}
        if self.solver in (None, 'clarabel') or clarabel:
            own = self.solver in (None, 'clarabel')
            res = solve_clarabel(prob, settings if own else {**(defaults or {})})
        elif self.solver == 'ipm':
            res = solve_ipm(prob, self.settings)
        else:
            res = solve_cvxpy(prob, self.solver, self.settings)
        self.stages.append(dict(res.stats, stage=stage, status=res.status))
        return res


#: Smallest phase-I margin (equilibrated coordinates) taken for a feasible point: below
#: it the margin is indistinguishable from the solver's tolerances.
_MIN_MARGIN = 1e-8

#: Back-off and phase I need a strictly feasible point, not an accurate optimum.
_LOOSE = {'tol_gap_rel': 1e-4, 'tol_gap_abs': 1e-6}


@dataclass(repr=False)
class _Vertices:
    """The vertex matrices of a TS model in other coordinates (all the LMIs need)."""

    A: np.ndarray
    B: np.ndarray
    nrules: int
    overlap: np.ndarray
    common_B: bool
    dt: float = 0.0


def _coordinates(ts, criteria):
    """State coordinates ``x = L x~`` in which a Riccati surrogate has ``P~ = I``.

    The surrogate is the LQR design of the average vertex model, shifted by
    the decay rate, weighted by the cost (or identities); ``L`` is the
    inverse transposed Cholesky factor of its ``P``.  In these coordinates
    the Lyapunov matrix of the design is of order one whatever the units of
    the states and the scale of the weights.  (The inputs keep their units:
    rescaling them to unit gain rows too made Clarabel fail on the AUV's
    general formulation.)  Returns ``(L, T, vertices, criteria)`` with
    ``T = I``; the identity and the user's model where the surrogate or a
    criterion does not allow the change.
    """
    from scipy.linalg import solve_continuous_are, solve_discrete_are

    r, n, m = ts.B.shape
    T = np.eye(m)
    identity = _identity(ts, criteria)
    weights = next((w for c in criteria if (w := c.surrogate_weights()) is not None), None)
    Q, R = weights if weights is not None else (np.eye(n), np.eye(m))
    R = float(np.trace(Q)) / n * np.eye(m) if R is None else R
    A, B = ts.A.mean(axis=0), ts.B.mean(axis=0)
    try:
        with np.errstate(all='ignore'):
            if _is_discrete(ts):          # V[k+1] <= rho^2 V[k]: A / rho stable
                rho = np.exp(-_decay(criteria) * ts.dt)
                P = _sym(solve_discrete_are(A / rho, B / rho, Q, R))
            else:
                P = _sym(solve_continuous_are(A + _decay(criteria) * np.eye(n), B, Q, R))
        L = np.linalg.inv(np.linalg.cholesky(P)).T
    except (np.linalg.LinAlgError, ValueError):
        return identity
    new = [c.transformed(L) for c in criteria]
    if not np.all(np.isfinite(L)) or any(c is None for c in new):
        return identity
    Li = np.linalg.inv(L)
    return L, T, _Vertices(Li @ ts.A @ L, Li @ ts.B, ts.nrules, ts.overlap, ts.common_B,
                           getattr(ts, 'dt', 0.0)), \
        tuple(new)


#: Multiples of the base design's level x0'Px0 tried for criteria with level="auto".
AUTO_LEVEL_FACTORS = (2.0, 4.0, 8.0, 1.5, 16.0)


def _pdc_auto_level(ts, criteria, kwargs: dict) -> PDCController:
    """pdc with the criteria of level "auto" placed on the first level that certifies."""
    auto = [c for c in criteria if getattr(c, 'level', None) == 'auto']
    others = [c for c in criteria if c not in auto]
    with warnings.catch_warnings():
        warnings.filterwarnings('ignore', message='.*outside the certified region')
        base = pdc(ts, *(others or [Stability()]), hints=False, **kwargs)
    level0 = max(float(x @ base.P @ x) for c in auto for x in c.x0)
    tried = []
    for factor in AUTO_LEVEL_FACTORS:
        level = factor * level0
        resolved = [c.with_level(level) if c in auto else c for c in criteria]
        try:
            with warnings.catch_warnings():
                warnings.filterwarnings('ignore', message='.*outside the certified region')
                ctrl = pdc(ts, *resolved, hints=False, **kwargs)
        except (InfeasibleError, CertificateError) as err:
            tried.append(f"{level:.4g} ({type(err).__name__})")
            continue
        _warn_outside_region(ctrl)
        return ctrl
    raise InfeasibleError(
        f"level='auto': no level tried gives a certified design of {_describe(criteria)}: "
        f"{', '.join(tried)} (multiples {AUTO_LEVEL_FACTORS} of x0'Px0 = {level0:.4g} of the "
        "design without them); give a level, or a larger bound mu")


#: Hints are searched only after a refusal that took at most this long [s]: each hint
#: costs a few solves of the same size.
HINT_BUDGET = 5.0

#: Rules from which designs go to the structured IPM by default.
IPM_MIN_RULES = 8


def _default_solver(ts, relaxation: str) -> str | None:
    """The IPM from IPM_MIN_RULES rules, where it measured faster than Clarabel
    (benchmarks/ipm.py: 1.5x on the AUV's 32 rules, 3x at 128, 5-30x on genuine
    pair conditions); Clarabel for smaller models, where its compiled iterations
    win (one-rule designs: 15 ms against 46 ms)."""
    return 'ipm' if ts.nrules >= IPM_MIN_RULES else None


def _identity(ts, criteria):
    """The user's own coordinates, in the form of :func:`_coordinates`."""
    return np.eye(ts.A.shape[1]), np.eye(ts.B.shape[2]), ts, criteria


def _normalised(prob: ConicProblem) -> ConicProblem:
    """The objective scaled to a largest coefficient of one."""
    top = float(np.max(np.abs(prob.q), initial=0.0))
    return prob.scaled(np.ones(prob.nvar), np.ones(prob.A.shape[0]), 1.0 / top) if top \
        else prob


def _magnitudes(lmi: LMIProblem, x: np.ndarray) -> np.ndarray:
    """Variable scaling from a solution: each scalar's size, floored per variable block."""
    out = np.ones_like(x)
    offsets = np.concatenate([[0], np.cumsum(lmi._sizes)]).astype(int)
    for a, b in zip(offsets[:-1], offsets[1:], strict=True):
        block = np.abs(x[a:b])
        top = float(block.max(initial=0.0))
        if top > 0:
            out[a:b] = np.maximum(block, 1e-3 * top)
    return out


def _value(values: dict, expr):
    return expr.value(values) if isinstance(expr, Affine) else np.asarray(expr, dtype=float)


def _sym(M: np.ndarray) -> np.ndarray:
    return 0.5 * (M + M.T)


def _readonly(a) -> np.ndarray:
    a = np.array(a, dtype=float)
    a.flags.writeable = False
    return a


def _cost_bound(criteria, P) -> float | None:
    cost = next((c for c in criteria if isinstance(c, GuaranteedCost)), None)
    return None if cost is None else cost.bound(P)


def _decay(criteria) -> float:
    return max([c.alpha for c in criteria if isinstance(c, DecayRate)], default=0.0)


def _spectral_radius(ts, gains) -> float:
    closed = ts.A - np.einsum('kij,kjl->kil', ts.B, gains)
    return float(max(np.max(np.abs(np.linalg.eigvals(Acl))) for Acl in closed))


def _warn_outside_region(ctrl) -> None:
    """Warn when an initial state of a criterion lies outside the certified region."""
    from .analysis import certified_region

    points = [c.x0 for c in ctrl.criteria if getattr(c, 'x0', None) is not None]
    if not points or ctrl.ts._domain is None:
        return
    region = certified_region(ctrl)
    outside = [x for x in np.unique(np.vstack(points), axis=0) if not region.contains(x)]
    if outside:
        warnings.warn(
            f"{len(outside)} initial state(s) of the criteria lie outside the certified region "
            f"(x'Px <= {region.level:.4g}, limited by the bounds of {region.binding}): the "
            "guarantee covers them only while the trajectory stays in the validity box; see "
            "tsfuzzy.certified_region and tsfuzzy.validity_report", stacklevel=3)


@insert_at_examples(TWO_RULE_EXAMPLE, before=False)
def certify(ts, criteria=None, relax: Callable | None = None, P: np.ndarray | None = None,
            gains: np.ndarray | None = None, extra: dict | None = None,
            fold: bool = False) -> Certificate:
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
    P : ndarray, shape (n, n)
        Lyapunov matrix.
    gains : ndarray, shape (r, m, n)
        PDC gains.
    extra : dict, optional
        Values of the criteria's own variables, keyed ``(id(criterion),
        name)`` (e.g. the cost bound); omitted, the smallest values the
        criteria allow at ``P`` (see :meth:`Criterion.certified_values`).
    fold : bool
        Fold the Schur columns of the pair blocks (see :func:`pair_block`);
        only valid with the single-sum relaxation.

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
    from .controller import PDCController

    checks = []
    if isinstance(ts, PDCController):
        ctrl = ts
        ts, criteria, relax, P, gains = (ctrl.ts, ctrl.criteria, ctrl.relaxation_function,
                                         ctrl.P, ctrl.gains)
        fold = ctrl.formulation == 'eliminated'
        extra = {(id(c), name): val for c, vals in zip(criteria, ctrl.variables, strict=True)
                 for name, val in vals.items()}
        bound = _cost_bound(criteria, P)
        if bound is not None:
            eta = np.nan if ctrl.eta is None else ctrl.eta
            checks.append(_check("eta >= cost bound at P", np.array([[eta - bound]]), '>=0'))
    elif criteria is None or relax is None or P is None or gains is None:
        raise TypeError("certify needs a PDCController, or ts, criteria, relax, P and gains")
    P = _sym(np.asarray(P, dtype=float))
    gains = np.asarray(gains, dtype=float)
    n = ts.A.shape[1]
    if P.shape != (n, n) or gains.shape != (ts.nrules,) + ts.B.shape[:0:-1]:
        raise ValueError(f"certify: P must have shape {(n, n)} and gains "
                         f"{(ts.nrules,) + ts.B.shape[:0:-1]}, got {P.shape} and {gains.shape}")
    checks.insert(0, _check("P > 0", -P, '<0'))
    if not np.all(np.isfinite(P)) or not checks[0].passed:
        return Certificate(tuple(checks), False, checks[0].margin, "P > 0")
    X = _sym(np.linalg.inv(P))
    if extra is None:
        extra = {key: val for c in criteria for key, val in c.certified_values(P).items()}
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
    for c in criteria:                  # a criterion's own pair families, relaxed alike
        blocks: dict = {}

        def family(k, m, c=c, blocks=blocks):
            if (k, m) not in blocks:
                blocks[(k, m)] = c.pair_lmis(ts, v, k, m)
            return blocks[(k, m)]
        for j, (label, _) in enumerate(family(0, 0)):
            out += [(f"{label}: {name}", M, '<0' if strict else '<=0')
                    for name, M, strict in relax(lambda k, m, j=j: family(k, m)[j][1],
                                                 ts.nrules, ts.overlap)]
    out += [(name, M, '>=0') for c in criteria for name, M in c.constraints(ts, v)]
    return out


def _formulation(ts, criteria, relaxation: str, formulation: str) -> str:
    exact = ts.common_B and relaxation == 'single' and not _is_discrete(ts) and \
        all(c.eliminable for c in criteria)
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
    """``t I`` with ``[[X, Y_k'], [Y_k, t I]] >= 0``: keeps ``|F_k|^2 <= t`` (X >= I)."""
    tI = lmi.scaled(np.eye(v.Y[0].shape[0]))
    for Y in {id(Y): Y for Y in v.Y}.values():
        lmi.psd(bmat([[v.X, Y.T], [Y, tI]]), "gain bound")
    return tI


def _check(name: str, M: np.ndarray, sense: str) -> LMICheck:
    M = _sym(np.asarray(M, dtype=float))
    if not np.all(np.isfinite(M)):
        return LMICheck(name, M.shape[0], sense, np.nan, np.nan, -np.inf, False)
    d = np.sqrt(np.abs(np.diag(M)))
    d = 1.0 / np.where(d > 0, d, 1.0)
    w = np.linalg.eigvalsh(M * d[:, None] * d[None, :])     # congruence: same inertia
    scale = max(float(np.max(np.abs(w))), np.finfo(float).tiny)
    tol = 16 * M.shape[0] * np.finfo(float).eps
    if sense == '>=0':
        margin = float(w[0]) / scale
        passed = margin >= -tol
    else:
        margin = -float(w[-1]) / scale
        passed = margin > tol if sense == '<0' else margin >= -tol
    return LMICheck(name, M.shape[0], sense, float(w[0] if sense == '>=0' else w[-1]), scale,
                    margin, bool(passed))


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


def _infeasible_message(design, proven, cert) -> str:
    what = (f"criteria {_describe(design.criteria)}, relaxation '{design.relaxation}'")
    if proven is not design:
        what += (f" (proven on the feasibility problem {_describe(proven.criteria)}: a cost "
                 "criterion never changes feasibility)")
    hints = []
    if design.relaxation == 'pairwise':
        hints.append("a less conservative relaxation (relaxation='tuan2001')")
    hints.append("a smaller validity domain (tighter premise bounds)")
    for c in design.criteria:
        if isinstance(c, DecayRate):
            hints.append(f"a smaller decay rate than alpha={c.alpha:g}")
        if isinstance(c, InputBound):
            hints.append("larger input bounds mu or initial states closer to the origin")
    return (f"the LMIs are infeasible: {what}; {cert}. Try " + "; or ".join(hints) + "."
            + (" (With a common B, 'single' is already exact: another relaxation will not "
               "help.)" if design.relaxation == 'single' else ""))
