# synthesis.py - certified PDC synthesis: the entry points
"""PDC synthesis: criteria + relaxation -> LMIs -> solver -> certified gains.

The entry points: :func:`pdc` (a certified controller), :func:`is_feasible`
(a decision with a proof) and :func:`feasibility_envelope` (the largest
feasible domain).  The pipeline behind them, one module each: the
conditions (:mod:`tsfuzzy.conditions`), the coordinates
(:mod:`tsfuzzy.coordinates`), the solve strategy (:mod:`tsfuzzy.pipeline`),
the certificate (:mod:`tsfuzzy.certificate`), the messages and hints
(:mod:`tsfuzzy.diagnostics`).

"""

from __future__ import annotations

import time
import warnings
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np

from .analysis import certified_region
from .certificate import Certificate, LMICheck, certify  # noqa: F401  (the old import path)
from .conditions import GAIN_BOUND, cost_bound, decay_rate_of, pair_block, resolve_formulation  # noqa: F401
from .controller import PDCController
from .criteria import Criterion, GuaranteedCost, LevelCost, RegionContains, Stability
from .diagnostics import describe, design_hints, premise_hint
from .exceptions import CertificateError, InfeasibleError
from .generation import solve_vertices
from .lyapunov import LyapunovFamily, resolve_lyapunov
from .pipeline import DEFAULT_BACKOFF, Design, default_solver, feasible_point, synthesise
from .relaxations import RELAXATIONS, polya, resolve_relaxation
from .search import bisect, first_certified
from .shapes import MembershipDependent
from .solvers import get_solver
from .tsmodel import TSSystem

__all__ = ['pdc', 'is_feasible', 'feasibility_envelope', 'FeasibilityEnvelope',
           'AUTO_LEVEL_FACTORS', 'POLYA_MAX_DEGREE']

#: Hints are searched only after a refusal that took at most this long [s]: each hint
#: costs a few solves of the same size.
HINT_BUDGET = 5.0

#: Multiples of the base design's level x0'Px0 tried for criteria with level="auto".
AUTO_LEVEL_FACTORS = (2.0, 4.0, 8.0, 1.5, 16.0)


def pdc(ts, *criteria: Criterion, relaxation: str | Callable = "auto",
        solver: str | None = None, verify: bool = True, margin: float | None = None,
        formulation: str = "auto", solver_settings: dict | None = None,
        backoff: float = DEFAULT_BACKOFF, hints: bool = True,
        lyapunov: str | LyapunovFamily = "quadratic", vertices: str = "auto") -> PDCController:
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
        ``"single"``, ``"pairwise"``, ``"tuan2001"``, ``tsfuzzy.polya(d)``,
        ``"polya"`` (the smallest degree up to ``POLYA_MAX_DEGREE`` that
        certifies; ``ctrl.relaxation`` says which), or a function (see
        :mod:`tsfuzzy.relaxations`).
    solver : str, optional
        None chooses: tsfuzzy's structured interior-point method
        (:func:`tsfuzzy.solve_ipm`) for quadratic designs of models with 8
        rules or more, where it measured faster (``benchmarks/ipm.py``), and
        Clarabel called directly for smaller ones and the other Lyapunov
        families.
        ``"clarabel"`` or ``"ipm"`` force one of them; any other name is a
        cvxpy solver (``"CLARABEL"``, ``"SCS"``, ...), through cvxpy
        (:func:`tsfuzzy.get_solver`; an unknown name is refused before any
        work, with the choices).  A failed or undecided IPM solve is
        retried with Clarabel; feasibility and infeasibility are always
        decided with Clarabel's phase-I problem and certificate.
    verify : bool
        Re-check every LMI with numpy and refuse results that fail (default).
        With False the controller is returned uncertified, with a warning.
    margin : float, optional
        Margin of the strict LMIs in the first (optimising) solve, in
        equilibrated coordinates; default 0.  Not needed: the early stop
        or the back-off solve gives the returned point its margin.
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
        Relative back-off from the optimum: the returned point has an
        objective at most ``(1 + backoff)`` times the optimum (default
        1e-4), with the largest margin among those (back-off solve) or the
        central path's (one IPM solve; see Notes).
    hints : bool
        On an infeasible problem, compute what would work (a few more
        solves, skipped when the refused design took more than
        ``HINT_BUDGET`` = 5 s): the largest feasible decay rate, the input
        bound scaling that works, the criterion that makes the difference.
    lyapunov : str or LyapunovFamily
        The Lyapunov family (:mod:`tsfuzzy.lyapunov`); ``"quadratic"``, one
        common ``V = x'Px``, is the default.  ``tsfuzzy.FuzzyLyapunov(phi)``
        designs ``V = x' X(w)^-1 x`` with the non-PDC law ``u = -F(w)
        X(w)^-1 x`` (never more conservative than quadratic PDC); in
        continuous time its guarantee holds where ``|dw_k/dt| <= phi_k``
        along the closed loop: :func:`tsfuzzy.lyapunov_region` gives the
        sublevel set where that is proven.  ``"auto"`` relaxation means
        ``"pairwise"`` for it.
    vertices : {"auto", "all", "generated"}
        How the conditions at the vertices of unmeasured premises are solved:
        ``"all"`` in one problem; ``"generated"`` by constraint generation
        (:mod:`tsfuzzy.generation`: solved on a few vertices, every condition
        re-checked at the point, the violated ones added, until the whole
        certificate passes; a proof of infeasibility of a round's conditions is
        one for the design); ``"auto"`` generates them for models of at least
        1024 rules and 8 such vertices.  Same guarantee either way;
        ``solver_stats['generation']`` lists the rounds (the last one
        ``whole`` when generation handed over to the whole design).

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
    The optimum of a cost problem lies on the boundary of its strict LMIs.
    The structured IPM (the default from 8 rules) therefore stops on the
    central path once its duality gap is within the back-off, moves to the
    LMIs shifted by the margin that costs a quarter of it, and returns that
    interior point: one solve per design (``solver_stats['path'] == 'one
    solve'``).  Otherwise (other solvers, or a point that fails the
    certificate) a second solve (back-off) maximises the smallest margin of
    all LMIs with the objective capped at ``(1 + backoff)`` times the optimum
    (``path`` ``'back-off'``, or ``'blend'`` when only the blend with the
    phase-I point certifies).  A failed IPM solve is followed by Clarabel on the
    same problem.  If that fails too (or the first solve of another solver), a phase-I
    problem (maximise the margin alone) decides between a feasible point
    (then the design is retried from it, by Clarabel after a failed IPM solve,
    in the coordinates of that point) and
    infeasibility, proven by its dual; for a cost problem the
    feasibility problem without the cost is tried too (a cost criterion only
    adds constraints: its proof of infeasibility holds for the design; its point is
    lifted to the design by scaling, which a fixed-level input bound or region may
    prevent, then the design is undecided; :class:`LevelCost` is lifted without
    scaling, with the smallest ``gamma`` the certificate accepts at the point's gains).
    The certificate is always computed in the user's coordinates from ``P`` and ``F_k``
    alone.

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
    family = resolve_lyapunov(lyapunov)
    solver = default_solver(ts, family) if solver is None else get_solver(solver).name
    if isinstance(relaxation, str) and relaxation == 'polya':
        return _pdc_polya(ts, criteria, dict(
            solver=solver, verify=verify, margin=margin, formulation=formulation,
            solver_settings=solver_settings, backoff=backoff, lyapunov=family,
            vertices=vertices))
    if any(getattr(c, 'level', None) == 'auto' for c in criteria):
        return _pdc_auto_level(ts, criteria, dict(
            relaxation=relaxation, solver=solver, verify=verify, margin=margin,
            formulation=formulation, solver_settings=solver_settings, backoff=backoff,
            lyapunov=family, vertices=vertices))
    name, relax, formulation = _resolve(ts, criteria, relaxation, formulation, family)
    if margin is not None and not (np.isfinite(margin) and margin >= 0):
        raise ValueError(f"margin must be a finite non-negative number, got {margin}")
    if not (np.isfinite(backoff) and backoff > 0):
        raise ValueError(f"backoff must be a finite positive number, got {backoff}")
    t_start = time.perf_counter()

    def attempt(design: Design) -> tuple:
        return synthesise(design, solver, solver_settings or {}, margin or 0.0, backoff,
                          verify)
    try:
        (point, status, run), design, rounds = solve_vertices(
            ts, criteria, name, relax, formulation, family, attempt, vertices)
    except InfeasibleError as err:
        spent = time.perf_counter() - t_start
        if hints and spent <= HINT_BUDGET:
            err.add_hints(_hints(ts, criteria, name, relax, family, vertices))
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
    stats = run.stats(status)
    if rounds is not None:
        stats.update(generation=tuple(rounds), total_time=time.perf_counter() - t_start)
    ctrl = PDCController(
        ts=ts, gains=gains, P=P, X=X, eta=cost_bound(criteria, P, extra),
        alpha=decay_rate_of(criteria),
        relaxation=name, spectral_radius=_spectral_radius(ts, gains, X, design.law),
        solver_stats=stats, certificate=point.certificate, criteria=criteria,
        variables=design.public_variables(extra), formulation=formulation,
        relaxation_function=relax, family=family, law=design.law,
        lyapunov_variables={name: val for (cid, name), val in extra.items()
                            if cid is None and (None, name) != GAIN_BOUND})
    if family.transformable:
        _warn_outside_region(ctrl)
    return ctrl


def _resolve(ts, criteria, relaxation, formulation: str, family) -> tuple:
    """``(name, relax, formulation)`` of a design, checked by its Lyapunov family."""
    if not family.transformable and relaxation == 'auto':
        relaxation = 'pairwise'
    name, relax = resolve_relaxation(relaxation, ts)
    family.check_design(ts, criteria, name, formulation)
    if not family.transformable and formulation == 'auto':
        return name, relax, 'general'
    return name, relax, resolve_formulation(ts, criteria, name, formulation)


def is_feasible(ts, *criteria: Criterion, relaxation: str | Callable = "auto",
                formulation: str = "auto", solver_settings: dict | None = None,
                lyapunov: str | LyapunovFamily = "quadratic",
                vertices: str = "auto") -> bool | None:
    """Decide whether the LMIs of a design are feasible (one phase-I solve).

    Parameters
    ----------
    ts : TSSystem
    *criteria : Criterion
    relaxation, formulation, solver_settings, lyapunov, vertices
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
    family = resolve_lyapunov(lyapunov)
    name, relax, formulation = _resolve(ts, criteria, relaxation, formulation, family)
    return _decide(ts, criteria, name, relax, formulation, family, solver_settings, vertices)


def _decide(ts, criteria, name: str, relax: Callable, formulation: str, family,
            settings: dict | None, vertices: str) -> bool | None:
    """Feasible (a certified point), infeasible (a verified certificate), or None
    (:func:`~tsfuzzy.pipeline.feasible_point`), by constraint generation where `vertices`
    asks for it."""
    try:
        solve_vertices(ts, criteria, name, relax, formulation, family,
                       lambda design: feasible_point(design, settings), vertices)
        return True
    except InfeasibleError:
        return False
    except CertificateError:
        return None



@dataclass(frozen=True)
class FeasibilityEnvelope:
    """Result of :func:`feasibility_envelope`.

    Attributes
    ----------
    scale : float
        Largest scale found feasible (0 if none).
    infeasible_above : float or None
        Smallest scale found infeasible (None if the upper end is feasible).
    history : list of (float, bool)
        Every scale tried and whether it was feasible.
    per_dimension : dict or None
        ``{name: FeasibilityEnvelope}`` when asked.

    Examples
    --------
    >>> FeasibilityEnvelope(0.5, 0.51, [(1.0, False), (0.0, True)]).scale
    0.5
    """

    scale: float
    infeasible_above: float | None
    history: list
    per_dimension: dict | None = None


def feasibility_envelope(build: Callable, criteria: Sequence, scales=(0.0, 1.0),
                         tol: float = 1e-2, dimensions: Sequence[str] | None = None,
                         **pdc_kwargs) -> FeasibilityEnvelope:
    """Largest domain scale for which the PDC LMIs are feasible (bisection).

    Parameters
    ----------
    build : callable
        ``build(scale) -> TSSystem`` for a scalar scale, or, with
        `dimensions`, ``build(scale, dimension) -> TSSystem`` scaling only
        that dimension (the others at their nominal extent).
    criteria : sequence of Criterion
        The criteria of the design.
    scales : (float, float)
        Search interval ``(lo, hi)``; usually 0 (the nominal point) to 1
        (the requested box).
    tol : float
        Width of the final bracket.
    dimensions : sequence of str, optional
        Also bisect every dimension separately (which bound limits the
        design).
    **pdc_kwargs
        Passed to :func:`tsfuzzy.pdc`.

    Returns
    -------
    FeasibilityEnvelope
        A solver failure (CertificateError) counts as infeasible.

    Examples
    --------
    >>> import sympy as sp, tsfuzzy
    >>> x = sp.Symbol('x')
    >>> # the input gain cos(x) vanishes at |x| = pi/2: scale 1 means |x| <= 3
    >>> build = lambda c: tsfuzzy.tssys(sp.Matrix([[1 + x**2]]), sp.Matrix([[sp.cos(x)]]),
    ...                                 [x], ['u'], {x: (-3 * c, 3 * c)})
    >>> env = feasibility_envelope(build, [tsfuzzy.Stability()], tol=1e-3)
    >>> env.scale < 3.1416 / 6 < env.infeasible_above + 1e-3
    True

    """
    pdc_kwargs.setdefault('hints', False)     # many refusals expected: no hint searches

    def feasible(ts) -> bool:
        try:
            pdc(ts, *criteria, **pdc_kwargs)
            return True
        except (InfeasibleError, CertificateError):
            return False

    def envelope(fn) -> FeasibilityEnvelope:
        lo, hi = float(scales[0]), float(scales[1])
        history = []

        def tried(scale: float) -> bool:
            ok = feasible(fn(scale))
            history.append((scale, ok))
            return ok

        if tried(hi):
            return FeasibilityEnvelope(hi, None, history)
        if not tried(lo):
            return FeasibilityEnvelope(0.0, lo, history)
        best = bisect(tried, lo, hi, tol)
        above = min([s for s, ok in history if not ok])
        return FeasibilityEnvelope(lo if best is None else best, above, history)

    result = envelope(build)
    if dimensions:
        per = {d: envelope(lambda c, d=d: build(c, d)) for d in dimensions}
        result = FeasibilityEnvelope(result.scale, result.infeasible_above, result.history, per)
    return result


def _hints(ts, criteria, relaxation: str, relax: Callable, family, vertices: str
           ) -> list[str]:
    """What would work, found with a few phase-I solves on the same model and relaxation,
    and which premise's interval drives the refusal (up to MAX_PREMISE_HINTS premises)."""
    def feasible(crit: tuple, model=ts) -> bool:
        crit = tuple(crit) or (Stability(),)
        name, rel, formulation = _resolve(model, crit, relaxation if relaxation in
                                          RELAXATIONS else relax, 'auto', family)
        return bool(_decide(model, crit, name, rel, formulation, family, None,
                            vertices if model is ts else 'auto'))

    out = design_hints(criteria, feasible)
    kept = tuple(c for c in criteria if not c.preserves_feasibility
                 and not isinstance(c, RegionContains))
    if ts.user_weights or not 0 < len(ts.premises) <= MAX_PREMISE_HINTS or \
            isinstance(relax, MembershipDependent) or \
            len(kept) < len([c for c in criteria if not c.preserves_feasibility]):
        return out
    frozen = [i for i in range(len(ts.premises)) if feasible(kept, _frozen(ts, i))]
    out += [premise_hint(ts.premises[i]) for i in frozen]
    return out


#: Premise hints (one feasibility decision per premise, frozen at its centre) are searched
#: for models with at most this many premises.
MAX_PREMISE_HINTS = 6


def _frozen(ts: TSSystem, i: int) -> TSSystem:
    """The model with premise `i` frozen at the centre of its interval: the vertex pairs
    that differ only in its end are averaged (the relaxation's own overlap is dropped)."""
    q = len(ts.premises)
    shape = (2,) * q
    A = ts.A.reshape(shape + ts.A.shape[1:]).mean(axis=i).reshape((-1,) + ts.A.shape[1:])
    B = ts.B.reshape(shape + ts.B.shape[1:]).mean(axis=i).reshape((-1,) + ts.B.shape[1:])
    premises = [p for j, p in enumerate(ts.premises) if j != i]
    return TSSystem.from_vertices(A, B, premises, states=ts.states, inputs=ts.inputs,
                                  scheduling=ts.scheduling, dt=ts.dt)


#: Largest Pólya degree tried by ``relaxation="polya"``.
POLYA_MAX_DEGREE = 6


def _pdc_polya(ts, criteria, kwargs: dict) -> PDCController:
    """pdc with the Pólya relaxation of the smallest degree that certifies (0, 1, ...)."""
    run = first_certified(range(POLYA_MAX_DEGREE + 1),
                          lambda d: pdc(ts, *criteria, relaxation=polya(d), hints=False,
                                        **kwargs))
    if run.found:
        return run.value
    last = run.tried[-1][1]
    message = (f"relaxation='polya': no degree up to {POLYA_MAX_DEGREE} gives a certified "
               f"design of {describe(criteria)}: {run.describe(lambda d: f'd={d}')}; the "
               f"last refusal: {last}")
    if all(isinstance(err, InfeasibleError) for _, err in run.tried):   # each one a proof
        raise InfeasibleError(message, certificate=last.certificate)
    raise CertificateError(message)


def _pdc_auto_level(ts, criteria, kwargs: dict) -> PDCController:
    """pdc with the criteria of level "auto" placed on the first level that certifies."""
    auto = [c for c in criteria if getattr(c, 'level', None) == 'auto']
    others = [c for c in criteria if c not in auto]

    def quiet_pdc(*crit) -> PDCController:
        with warnings.catch_warnings():
            warnings.filterwarnings('ignore', message='.*outside the certified region')
            return pdc(ts, *crit, hints=False, **kwargs)

    base = quiet_pdc(*(others or [Stability()]))
    level0 = max(float(x @ base.P @ x) for c in auto for x in c.x0)
    run = first_certified(
        (factor * level0 for factor in AUTO_LEVEL_FACTORS),
        lambda level: quiet_pdc(*[c.with_level(level) if c in auto else c for c in criteria]))
    if run.found:
        _warn_outside_region(run.value)
        return run.value
    raise InfeasibleError(
        f"level='auto': no level tried gives a certified design of {describe(criteria)}: "
        f"{run.describe(lambda level: f'{level:.4g}')} (multiples {AUTO_LEVEL_FACTORS} of "
        f"x0'Px0 = {level0:.4g} of the design without them); give a level, or a larger bound mu")


def _spectral_radius(ts, gains, X, law) -> float:
    """Largest ``|eig|`` of the rules' closed loops (each rule with its own gain)."""
    gains = law.vertex_gains(gains, X)[ts.gain_rules]
    closed = ts.A - np.einsum('kij,kjl->kil', ts.B, gains)
    return float(max(np.max(np.abs(np.linalg.eigvals(Acl))) for Acl in closed))


def _warn_outside_region(ctrl) -> None:
    """Warn when an initial state of a criterion lies outside the certified region."""
    points = [c.x0 for c in ctrl.criteria if getattr(c, 'x0', None) is not None]
    if not points or ctrl.ts.domain is None:
        return
    region = certified_region(ctrl)
    outside = [x for x in np.unique(np.vstack(points), axis=0) if not region.contains(x)]
    if outside:
        warnings.warn(
            f"{len(outside)} initial state(s) of the criteria lie outside the certified region "
            f"(x'Px <= {region.level:.4g}, limited by the bounds of {region.binding}): the "
            "guarantee covers them only while the trajectory stays in the validity box; see "
            "tsfuzzy.certified_region and tsfuzzy.validity_report", stacklevel=3)


def _check_criteria(ts, criteria) -> tuple:
    if not isinstance(ts, TSSystem):
        raise TypeError(f"pdc needs a tsfuzzy.TSSystem, got {type(ts).__name__}")
    if not criteria:
        criteria = (Stability(),)
    for c in criteria:
        if not isinstance(c, Criterion):
            raise TypeError(f"criteria must be tsfuzzy criteria (Stability(), DecayRate(a), "
                            f"...), got {c!r}")
        c.check(ts)
    costs = [c for c in criteria if isinstance(c, GuaranteedCost | LevelCost)]
    if len(costs) > 1:
        raise ValueError(f"pdc accepts at most one cost criterion (one objective), got "
                         f"{', '.join(map(repr, costs))}")
    others = [c for c in criteria if not isinstance(c, LevelCost)]
    if costs and isinstance(costs[0], LevelCost) and all(c.homogeneous for c in others):
        raise ValueError(
            f"{costs[0]!r} bounds the cost on the level set V <= 1 that another criterion "
            f"fixes, but the others ({', '.join(map(repr, others)) or 'none'}) are invariant "
            "under scaling P: gamma and P^-1 would shrink together and the bound reported "
            "would be arbitrary. Add InputBound, OutputBound or RegionContains (at level 1), "
            "or use GuaranteedCost(Q, R, x0) for the cost from x0 alone")
    return tuple(criteria)
