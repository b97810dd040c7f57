# pipeline.py - the solve strategy of one design
"""The solve strategy of one design: optimise, back off, phase I, certify.

:class:`Design` holds the LMIs of a design (built by
:func:`tsfuzzy.conditions.assemble` in the coordinates of
:class:`tsfuzzy.coordinates.Coordinates`); :class:`Run` solves them in the
order the pipeline needs: the optimising solve (equilibrated), a back-off
solve that gives the returned point a margin, a blend with the phase-I point
on stiff problems, and on failure a phase-I problem that gives a feasible
point or a dual proof of infeasibility.  :func:`synthesise` and :func:`feasible_point`
are the two entry points used by :mod:`tsfuzzy.synthesis`.

This module is internal: its names are used by :mod:`tsfuzzy.synthesis` and
are not part of the public API (it exports nothing).

"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass
from types import MappingProxyType

import numpy as np

from .certificate import Certificate, certify
from .conditions import GAIN_BOUND, assemble, resolve_formulation
from .conic import PROVEN_INFEASIBLE, SOLVED, ConicProblem, equilibrate, symmetric_part
from .coordinates import Coordinates
from .criteria import Stability, SynthesisVariables
from .diagnostics import describe, infeasible_message
from .exceptions import CertificateError, InfeasibleError
from .infeasibility import verify_infeasibility
from .laws import ControlLaw, pdc_law
from .lmi import Affine, LMIProblem, value_of
from .lyapunov import LyapunovFamily, quadratic
from .solvers import solve

__all__: list[str] = []

#: Default relative back-off from the optimal objective (see :func:`tsfuzzy.pdc`).
DEFAULT_BACKOFF = 1e-4

#: Rules from which designs go to the structured IPM by default.
IPM_MIN_RULES = 8


def default_solver(ts, lyapunov: LyapunovFamily = quadratic) -> str:
    """The IPM from IPM_MIN_RULES rules, where it measured faster than Clarabel
    (benchmarks/ipm.py, quadratic designs), Clarabel for smaller models, where its
    compiled iterations win, and for the other Lyapunov families (on the AUV's 32-rule
    fuzzy design the IPM reached its iteration limit after 600 s, Clarabel solved it in
    62 s)."""
    if lyapunov.name != 'quadratic':
        return 'clarabel'
    return 'ipm' if ts.nrules >= IPM_MIN_RULES else 'clarabel'


def feasible_point(design: Design, settings: dict | None = None) -> tuple:
    """``(point,)``: a certified point of the design (phase I first, then the whole
    pipeline in both coordinates), or raise InfeasibleError with a verified certificate,
    CertificateError when neither is found."""
    run = Run(design, 'clarabel', settings or {})
    point, cert, used = run.phase_one(design)
    if point is not None and run.accept(point):
        return (point,)
    if cert is not None and cert.valid:
        raise run.infeasible(cert, used)
    return synthesise(design, 'clarabel', settings or {})[:1]


def synthesise(design: Design, solver: str, settings: dict, margin: float = 0.0,
               backoff: float = DEFAULT_BACKOFF, verify: bool = True):
    """``(point, status, run)`` of a design; undecided in the surrogate's coordinates,
    the design is solved again in the user's (measured necessary near the feasibility
    boundary of the AUV model), by Clarabel if the IPM was the one undecided."""
    try:
        run = Run(design, solver, settings, margin, backoff, verify)
        return (*run.solve(), run)
    except CertificateError:
        if not design.transform:
            raise
    if solver == 'ipm':
        solver, settings = 'clarabel', {}
    run = Run(design.rebuilt(transform=False), solver, settings, margin, backoff, verify)
    return (*run.solve(), run)


@dataclass(repr=False)
class Point:
    """A solution of a design's LMIs (user coordinates) and the margin it was found with."""

    design: Design
    x_user: np.ndarray
    margin: float
    certificate: Certificate | None = None

    @property
    def values(self) -> dict:
        return self.design.lmi.unpack(self.x_user)

    def lyapunov_and_gains(self):
        """``P``, gains and ``X`` in the design's (scaled) coordinates."""
        d = self.design
        X = symmetric_part(value_of(d.v.X, self.values))      # a stack for a fuzzy family
        P = d.lyapunov.matrix(X)
        gains = d.law.gains(X, list(value_of(d.v.Y, self.values)))
        return P, gains, X

    def user(self):
        """``P``, gains, ``X`` and the criteria's variables in the user's coordinates."""
        return self.design.coords.invert(*self.lyapunov_and_gains(), self.extra)

    @property
    def extra(self) -> dict:
        return value_of(dict(self.design.v.extra), self.values)


@dataclass(repr=False)
class Design:
    """The LMIs of one design: the problem, its variables, which blocks are strict."""

    coords: Coordinates
    relaxation: str
    relax: Callable
    formulation: str
    homogeneous: bool
    lmi: LMIProblem
    v: SynthesisVariables
    prob: ConicProblem
    build_time: float
    lyapunov: LyapunovFamily = quadratic
    law: ControlLaw = pdc_law

    @classmethod
    def build(cls, ts, criteria, relaxation, relax, formulation,
              gain_bound: bool = True, transform: bool = True,
              lyapunov: LyapunovFamily = quadratic, law: ControlLaw | None = None) -> Design:
        """The LMIs, in the Riccati coordinates (with `transform`) or the user's.

        Without an objective of their own, the criteria minimise a bound on
        the gains (unless `gain_bound` is False, as for phase I).  The law
        defaults to the Lyapunov family's.
        """
        t0 = time.perf_counter()
        law = lyapunov.law if law is None else law
        coords = Coordinates.riccati(ts, criteria) if transform and lyapunov.transformable \
            else Coordinates.identity(ts, criteria)
        lmi, v, homogeneous = assemble(coords.ts, coords.criteria, relax, formulation,
                                       gain_bound, lyapunov, law)
        prob = lmi.conic()
        return cls(coords, relaxation, relax, formulation, homogeneous, lmi, v, prob,
                   time.perf_counter() - t0, lyapunov, law)

    @property
    def ts(self):
        return self.coords.ts

    @property
    def criteria(self) -> tuple:
        return self.coords.criteria

    @property
    def user_ts(self):
        return self.coords.user_ts

    @property
    def user_criteria(self) -> tuple:
        return self.coords.user_criteria

    @property
    def fold(self) -> bool:
        return self.formulation == 'eliminated'

    @property
    def transform(self) -> bool:
        """True if the design is solved in the surrogate's coordinates (not the user's)."""
        return not self.coords.is_identity

    def rebuilt(self, **kwargs) -> Design:
        """The same design built again (other coordinates, no gain bound, ...)."""
        args = dict(gain_bound=GAIN_BOUND in self.v.extra, transform=self.transform,
                    lyapunov=self.lyapunov, law=self.law)
        args.update(kwargs)
        return Design.build(self.user_ts, self.user_criteria, self.relaxation, self.relax,
                            self.formulation, **args)

    @property
    def strict(self) -> list[int]:
        return [i for i, s in enumerate(self.prob.strict) if s]

    def point(self, x_user: np.ndarray, margin: float) -> Point:
        return Point(self, np.asarray(x_user, dtype=float), float(margin))

    def phase_one_design(self) -> Design:
        """The design without the gain-bound objective, which phase I does not need."""
        if GAIN_BOUND in self.v.extra:
            return self.rebuilt(gain_bound=False)
        return self

    def pack(self, X: np.ndarray, Y: list, extra: dict) -> np.ndarray:
        """The variable vector (user coordinates) holding the given values."""
        x = np.zeros(self.prob.nvar)
        offsets = self.lmi.offsets()
        Xs = list(zip(self.v.X, X, strict=True)) if isinstance(self.v.X, list) else \
            [(self.v.X, X)]
        pairs = Xs + list(zip(self.v.Y, Y, strict=True)) + \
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
        """The variable vector of ``X`` (or the ``X_k``), the law's ``Y_k``, the criteria's
        variables and the gain bound ``max |Y_j X_k^-1 Y_j'|`` (where the design has one)."""
        extra = dict(extra or {})
        Y = self.law.variables_at(gains, X)
        extra[GAIN_BOUND] = np.eye(gains.shape[1]) * max(
            float(np.linalg.eigvalsh(Yj @ np.linalg.solve(Xk, Yj.T))[-1])
            for Xk in (X if np.ndim(X) == 3 else [X]) for Yj in Y)
        return self.pack(X, Y, extra)

    def scaled_at(self, x: np.ndarray) -> ConicProblem:
        """The problem with its variables scaled by the magnitudes of ``x`` and its rows
        equilibrated (the coordinates of a solve started from ``x``)."""
        return equilibrate(self.prob.scaled(_magnitudes(self.lmi, x),
                                            np.ones(self.prob.A.shape[0]), 1.0),
                           columns=False)

    def lift(self, point: Point) -> Point | None:
        """A certified point of this design from one of its feasibility design.

        The criteria left out (costs) never change feasibility beside homogeneous
        criteria: their conditions hold once ``(X, Y)`` is scaled down far enough, with
        their own variables at the smallest values they allow
        (:meth:`Criterion.certified_values`, or, for variables that depend on the
        gains, the smallest the certificate accepts: :meth:`Criterion.gain_values`).
        """
        P, gains, X = self.from_user(*point.user()[:2])
        for c in 10.0 ** -np.arange(0.0, 13.0):
            Pc = P / c
            Fc = np.array([Y @ Pc if isinstance(Y, np.ndarray) else F
                           for Y, F in zip(self.v.Y, gains, strict=True)])
            extra = {key: val for crit in self.criteria
                     for key, val in crit.certified_values(Pc).items()}

            def check(values: dict, Pc=Pc, Fc=Fc, extra=extra) -> Certificate:
                return certify(self.ts, self.criteria, self.relax, Pc, Fc,
                               {**extra, **values}, self.fold, self.lyapunov, self.law)

            cert = None
            for crit in self.criteria:
                found = crit.gain_values(lambda values: check(values).passed)
                if found is None:
                    break
                extra.update(found)
            else:
                cert = check({})
            if cert is not None and cert.passed:
                lifted = self.point(self.pack_gains(c * X, Fc, extra), 0.0)
                lifted.certificate = cert
                return lifted
        return None

    def from_user(self, P: np.ndarray, gains: np.ndarray):
        """``P``, gains and ``X`` of the user's coordinates in this design's."""
        return self.coords.apply_point(P, gains)

    def feasibility_design(self) -> Design | None:
        """The design without the criteria that never change feasibility (costs)."""
        kept = tuple(c for c in self.user_criteria if not c.preserves_feasibility)
        if len(kept) == len(self.user_criteria) or not self.lyapunov.transformable:
            return None             # (lifting scales P and the PDC gains alone)
        kept = kept or (Stability(),)
        formulation = resolve_formulation(self.user_ts, kept, self.relaxation, 'auto')
        return Design.build(self.user_ts, kept, self.relaxation, self.relax, formulation,
                            transform=self.transform, lyapunov=self.lyapunov, law=self.law)

    def public_variables(self, extra: dict) -> tuple:
        """The criteria's own variables, one read-only dict per criterion."""
        out = []
        for c in self.user_criteria:
            vals = {name: _readonly(val) for (cid, name), val in extra.items() if cid == id(c)}
            out.append(MappingProxyType(vals))
        return tuple(out)


class Run:
    """One synthesis: the solves of a design, in the order the pipeline needs them."""

    def __init__(self, design: Design, solver, settings: dict, margin: float = 0.0,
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
        self.path = None
        self._phase_one: dict[int, tuple] = {}

    def accept(self, point: Point) -> bool:
        """Certify a candidate point (always accepted without verification)."""
        if not self.verify:
            return True
        d = point.design
        P, gains, _, extra = point.user()
        point.certificate = certify(d.user_ts, d.user_criteria, d.relax, P, gains, extra,
                                    d.fold, d.lyapunov, d.law)
        return point.certificate.passed

    # --- the stages ----------------------------------------------------

    def solve(self) -> tuple[Point, str]:
        """The certified point of the design, or raise InfeasibleError / CertificateError."""
        d = self.design
        scaled = _normalised(d.prob)
        # a failed IPM solve: Clarabel, the robust one, on the same problem next (one
        # solve, where phase I and the retry from its point take two).  Beside a solver's
        # own word, the dual point of any failed run of a design with fixed constants is
        # checked as a proof (a diverging IPM run's X grows along a Farkas ray); not on a
        # homogeneous design, whose solutions may lie at any scale: the AUV's Stability
        # design near its edge has them only from norm 6e9 (margin 1, equilibrated), where
        # the IPM's ray reaches radius 1.2e8
        for solver in (None, 'clarabel') if self.solver == 'ipm' else (None,):
            point, res, main = self.optimise(scaled, solver)
            if point is not None:
                return point, 'certified'
            if res.status in PROVEN_INFEASIBLE or not (d.homogeneous or res.status in SOLVED):
                for z in (res.z, *res.rays):
                    cert = verify_infeasibility(main, z, main.b if d.homogeneous else scaled.b)
                    if cert is not None and cert.valid:
                        raise self.infeasible(cert, d)
        start, cert, used = self.phase_one(d)
        if start is None and not (cert is not None and cert.valid):
            start, cert, used = self.without_cost(d, cert, used)
        if start is None:
            if cert is not None and cert.valid:
                raise self.infeasible(cert, used)
            raise CertificateError(
                f"could not decide feasibility of {describe(d.criteria)} with relaxation "
                f"'{d.relaxation}': the optimising solve ended {res.status!r} and the "
                "feasibility (phase-I) problem reached no positive margin nor a valid "
                "infeasibility certificate"
                + ("" if cert is None else f" ({cert})")
                + ": the problem lies at the boundary of feasibility. Try a slightly "
                "smaller decay rate or validity box, or another solver (solver='SCS')")
        if start.design is not d:
            P, gains, X, extra = start.user()
            _, gains, X = d.from_user(P, gains)
            family = {key: val for key, val in extra.items() if key[0] is None}
            start = d.point(d.pack_gains(X, gains, family), start.margin)
        rescaled = d.scaled_at(start.x_user)
        point, _, _ = self.optimise(rescaled, 'clarabel' if self.solver == 'ipm' else None)
        if point is not None:
            return point, 'certified'
        if self.accept(start):
            return start, 'certified_feasible_point'
        raise CertificateError(
            f"the LMIs of {describe(d.criteria)} with relaxation '{d.relaxation}' are "
            f"feasible (phase-I margin {start.margin:.3g}) but no point passed the numeric "
            "re-check; try another solver (solver='SCS') or rescaling the states")

    def optimise(self, scaled: ConicProblem, solver: str | None = None, again: bool = True):
        """Minimise the objective, then back off; None unless a point is accepted.

        `solver` replaces the run's solver for this stage and its back-off
        (with its default settings).  When no back-off certifies, the
        optimum is solved once more in the coordinates of the first one
        (variables scaled by its magnitudes: a badly scaled cost leaves a
        first optimum below the true one, where no margin exists), before
        the blend."""
        d = self.design
        shift = 1.0 if d.homogeneous else self.margin
        main = scaled.shifted(d.strict, shift) if shift else scaled
        early = {} if d.homogeneous else {'ipm': {'stop_gap': self.backoff}}
        res = self._solve('optimise', main, early, solver)
        if not (res.status in SOLVED and res.x is not None):
            return None, res, main
        x = main.user_x(res.x)
        obj = float(d.prob.q @ x)
        self.eta_solver = obj      # the solve whose point is returned, when one is
        first = d.point(x, shift)
        if d.homogeneous and self.accept(first):   # margin 1 by the normalisation
            self.path = 'one solve'
            return first, res, main
        if res.stats.get('stop') == 'gap' and self.accept(first):    # interior, near optimal
            self.path, self.backoff_used = 'one solve', self.backoff
            return first, res, main
        for factor in (1.0, 10.0):
            point = self.back_off(x, obj, factor * self.backoff, solver)
            if point is not None and self.accept(point):
                self.path = 'back-off'
                return point, res, main
        if again:
            point, res2, main2 = self.optimise(_normalised(d.scaled_at(x)), solver, False)
            if point is not None:
                return point, res2, main2
        point = self.blend(x, obj)
        if point is not None:
            self.path = 'blend'
        return point, res, main

    def blend(self, x: np.ndarray, obj: float) -> Point | None:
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

    def back_off(self, x: np.ndarray, obj: float, backoff: float,
                 solver: str | None = None) -> Point | None:
        """Largest smallest margin of all LMIs with the objective at most (1 + backoff) obj."""
        d = self.design
        probS = d.scaled_at(x)
        cap = probS.obj_scale * (obj + backoff * max(abs(obj), np.finfo(float).tiny))
        prob = probS.with_margin(range(len(d.prob.sizes)), cap=1.0, objective_cap=cap)
        res = self._solve('back-off', prob, {'clarabel': LOOSE}, solver)
        if res.x is None or res.status not in SOLVED or res.x[-1] <= 0:
            return None
        self.backoff_used = backoff
        return d.point(prob.user_x(res.x), res.x[-1])

    def phase_one(self, design: Design):
        """Maximise the margin of the strict LMIs alone: a point, or a proof of infeasibility.

        Returns ``(point, certificate, design)``: the point if the margin is
        positive, else the verified certificate (of this design or of its
        feasibility design without the cost) and the design it proves.  The
        answer is kept: the blend and the failure path may both ask for it.
        """
        if id(design) not in self._phase_one:
            self._phase_one[id(design)] = (design, self._phase_one_solve(design))
        return self._phase_one[id(design)][1]

    def without_cost(self, design: Design, cert, used):
        """Phase I undecided on a design with a cost: decide its feasibility design (the
        cost left out) with the whole pipeline, whose homogeneous solve has a dual proof
        of its own; a cost only adds constraints, so its proof of infeasibility is the
        design's, and its point is lifted to the design when the cost allows (beside a
        fixed-level criterion it may not: the lift then fails, undecided)."""
        reduced = design.feasibility_design()
        if reduced is None:
            return None, cert, used
        try:
            point, _, _ = synthesise(reduced, 'clarabel', {}, verify=True)
        except InfeasibleError as err:
            return None, err.certificate, reduced
        except CertificateError:
            return None, cert, used
        lifted = design.lift(point)
        return lifted, None, design

    def _phase_one_solve(self, design: Design):
        design = design.phase_one_design()
        scaled = equilibrate(design.prob)
        prob = scaled.with_margin(design.strict, cap=1.0)
        res = self._solve('phase I', prob, solver='clarabel')
        if res.x is not None and res.status in SOLVED and res.x[-1] > MIN_MARGIN:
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

    def infeasible(self, cert, design: Design) -> InfeasibleError:
        return InfeasibleError(infeasible_message(self.design, design, cert), certificate=cert)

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
            backoff=self.backoff_used, path=self.path or status, stages=tuple(self.stages))

    def _solve(self, stage: str, prob: ConicProblem, defaults: dict | None = None,
               solver: str | None = None):
        """One solve by the run's solver, or by `solver` for this stage (then with its
        default settings); `defaults` maps a solver name to settings of this stage,
        under the user's (Clarabel's loose tolerances for the back-off, the IPM's
        early stop)."""
        name = solver or self.solver
        settings = dict(self.settings) if name == self.solver else {}
        settings = {**(defaults or {}).get(name, {}), **settings}
        res = solve(prob, name, settings)
        self.stages.append(dict(res.stats, stage=stage, status=res.status))
        return res


#: Smallest phase-I margin (equilibrated coordinates) taken for a feasible point: below
#: it the margin is indistinguishable from the solver's tolerances.
MIN_MARGIN = 1e-8

#: Back-off and phase I need a strictly feasible point, not an accurate optimum.
LOOSE = {'tol_gap_rel': 1e-4, 'tol_gap_abs': 1e-6}


#
# Private helpers
#

def _normalised(prob: ConicProblem) -> ConicProblem:
    """The objective scaled to a largest coefficient of one."""
    top = float(np.max(np.abs(prob.q), initial=0.0))
    return prob.scaled(np.ones(prob.nvar), np.ones(prob.A.shape[0]), 1.0 / top) if top \
        else prob


def _magnitudes(lmi: LMIProblem, x: np.ndarray) -> np.ndarray:
    """Variable scaling from a solution: each scalar's size, floored per variable block."""
    out = np.ones_like(x)
    offsets = lmi.offsets()
    for a, b in zip(offsets[:-1], offsets[1:], strict=True):
        block = np.abs(x[a:b])
        top = float(block.max(initial=0.0))
        if top > 0:
            out[a:b] = np.maximum(block, 1e-3 * top)
    return out



def _readonly(a) -> np.ndarray:
    a = np.array(a, dtype=float)
    a.flags.writeable = False
    return a
