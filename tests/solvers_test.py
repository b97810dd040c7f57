"""The solver contract: one bank of known-answer problems run against every back end."""

import numpy as np
import pytest

import tsfuzzy
from tsfuzzy import (
    INFEASIBLE,
    ITERATION_LIMIT,
    SOLVED,
    STATUSES,
    UNBOUNDED,
    equilibrate,
    get_solver,
    solve,
    solver_names,
    verify_infeasibility,
)
from tsfuzzy.conic import smat
from tsfuzzy.lmi import LMIProblem

BACKENDS = sorted(set(solver_names()) | {'CLARABEL', 'SCS'})


def _scalar_floor():
    lmi = LMIProblem()
    t = lmi.scalar()
    lmi.psd(t - 2.0 * np.ones((1, 1)), "t >= 2")
    lmi.minimize(t)
    return lmi.conic(), 2.0


def _matrix_floor():
    lmi = LMIProblem()
    X = lmi.symmetric(2)
    lmi.psd(X - np.array([[2.0, 1.0], [1.0, 2.0]]), "X >= C")
    lmi.minimize(lmi.trace(X))
    return lmi.conic(), 4.0


def _lyapunov():
    """min trace(X) s.t. A X + X A' + I <= 0 (A stable), X >= 0: the Lyapunov solution."""
    A = np.array([[-1.0, 2.0], [0.0, -3.0]])
    lmi = LMIProblem()
    X = lmi.symmetric(2)
    lmi.psd(-(A @ X + X @ A.T) - np.eye(2), "Lyapunov")
    lmi.psd(X, "X >= 0")
    lmi.minimize(lmi.trace(X))
    from scipy.linalg import solve_continuous_lyapunov
    return lmi.conic(), float(np.trace(solve_continuous_lyapunov(A, -np.eye(2))))


def _infeasible():
    lmi = LMIProblem()
    X = lmi.symmetric(2)
    lmi.psd(X - np.eye(2), "X >= I")
    lmi.psd(-X - np.eye(2) * 0.5, "X <= -I/2")
    lmi.minimize(lmi.trace(X))
    return lmi.conic()


def _unbounded():
    lmi = LMIProblem()
    t = lmi.scalar()
    lmi.psd(np.ones((1, 1)) - t, "t <= 1")
    lmi.minimize(t)
    return lmi.conic()


KNOWN = {'scalar floor': _scalar_floor, 'matrix floor': _matrix_floor, 'lyapunov': _lyapunov}


def _primal_violation(prob, x) -> float:
    """Largest violation of b - A x in K, relative to the data (0 when feasible)."""
    s = prob.b - prob.A @ x
    worst = 0.0
    for i, p in enumerate(prob.sizes):
        rows = s[prob.block_rows(i)]
        low = rows[0] if p == 1 else np.linalg.eigvalsh(smat(rows, p))[0]
        worst = max(worst, -float(low))
    return worst / max(1.0, float(np.max(np.abs(prob.b))))


@pytest.mark.parametrize("backend", BACKENDS)
@pytest.mark.parametrize("name", sorted(KNOWN))
def test_known_optimum_and_primal_feasibility(backend, name):
    prob, optimum = KNOWN[name]()
    scaled = equilibrate(prob)
    res = solve(scaled, backend)
    assert res.status in SOLVED, res.stats.get('raw_status')
    x = scaled.user_x(res.x)
    assert float(prob.q @ x) == pytest.approx(optimum, rel=1e-3 if backend == 'SCS' else 1e-6)
    assert _primal_violation(prob, x) < (1e-4 if backend == 'SCS' else 1e-6)  # SCS: first order
    for key in ('solver', 'backend', 'setup_time', 'solve_time', 'iterations', 'raw_status'):
        assert key in res.stats


@pytest.mark.parametrize("backend", BACKENDS)
def test_margins_on_a_feasible_problem(backend):
    """The phase-I form (the margin as a variable, capped at 1) of a strictly feasible
    problem reaches a positive margin, and the point has that margin."""
    prob, _ = _matrix_floor()
    scaled = equilibrate(prob).with_margin([0], cap=1.0)
    res = solve(scaled, backend)
    assert res.status in SOLVED
    assert res.x[-1] == pytest.approx(1.0, abs=1e-4)


@pytest.mark.parametrize("backend", BACKENDS)
def test_infeasible_problem_is_never_reported_solved(backend):
    prob = equilibrate(_infeasible())
    res = solve(prob, backend)
    assert res.status in STATUSES and res.status not in SOLVED
    solver = get_solver(backend)
    if solver.certifies_infeasibility:
        assert res.status == INFEASIBLE
        cert = verify_infeasibility(prob, res.z)
        assert cert is not None and cert.valid
        assert cert.gap < 0


@pytest.mark.parametrize("backend", BACKENDS)
def test_unbounded_problem_is_never_reported_solved(backend):
    res = solve(equilibrate(_unbounded()), backend)
    assert res.status in STATUSES and res.status not in SOLVED
    if backend == 'clarabel':
        assert res.status == UNBOUNDED


@pytest.mark.parametrize("backend,settings", [('clarabel', {'max_iter': 1}),
                                              ('ipm', {'max_iter': 1})])
def test_iteration_limit_is_reported_as_such(backend, settings):
    prob, _ = _lyapunov()
    res = solve(equilibrate(prob), backend, settings)
    assert res.status == ITERATION_LIMIT


def test_a_false_certificate_is_refused():
    """A dual point of a feasible problem proves nothing: the re-check refuses it."""
    prob, _ = _matrix_floor()
    z = np.ones(prob.A.shape[0])
    cert = verify_infeasibility(prob, z)
    assert cert is None or not cert.valid


def test_unknown_solver_is_refused_up_front_with_the_choices():
    ts = tsfuzzy.TSSystem.from_vertices(np.array([[[1.0]]]), np.array([[1.0]]), [])
    with pytest.raises(ValueError, match=r"unknown solver 'NOPE'.*clarabel.*ipm"):
        tsfuzzy.pdc(ts, solver="NOPE")
    with pytest.raises(ValueError, match="unknown solver"):
        LMIProblem().solve("NOPE")


@pytest.mark.parametrize("backend", BACKENDS)
def test_every_backend_certifies_the_same_design(backend):
    """pdc through every back end: certified, the same cost bound."""
    A = np.array([[[2.0, -10], [1, 0]], [[-1.0, -10], [1, 0]]])
    B = np.array([[[1.0], [0]], [[3.0], [0]]])
    ts = tsfuzzy.TSSystem.from_vertices(A, B, [tsfuzzy.Premise('x0', bounds=(-1, 1))])
    crit = (tsfuzzy.DecayRate(0.1), tsfuzzy.GuaranteedCost(np.eye(2), np.eye(1), [1.0, 0.0]))
    ref = tsfuzzy.pdc(ts, *crit, solver='clarabel')
    ctrl = tsfuzzy.pdc(ts, *crit, solver=backend)
    assert ctrl.certificate.passed and ctrl.certify().passed
    assert ctrl.eta == pytest.approx(ref.eta, rel=1e-3)
