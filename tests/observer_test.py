"""Fuzzy observers and observer-based output feedback, checked on the simulated
nonlinear plant (the estimation error's Lyapunov function against its certified decay)
and on eigenvalues."""

import control
import numpy as np
import pytest
import sympy as sp

import tsfuzzy
from tsfuzzy import DecayRate, PoleRegion, TSSystem, observer, output_feedback, pdc

x1, x2 = sp.symbols('x1 x2')


@pytest.fixture(scope="module")
def pendulum_ts():
    A = sp.Matrix([[0, 1], [9.81 * sp.sin(x1) / x1, -0.5]])
    return tsfuzzy.tssys(A, sp.Matrix([[0], [1]]), [x1, x2], ['u'], {x1: (-1.0, 1.0)})


def _plant():
    def f(t, x, u, params):
        return np.array([x[1], 9.81 * np.sin(x[0]) - 0.5 * x[1] + u[0]])
    return control.nlsys(f, lambda t, x, u, p: x, states=2, inputs=['u'],
                         outputs=['x1', 'x2'], name='plant')


def _output_feedback_response(ts, obs, measured: str, T, x10: float):
    """States and estimates of the nonlinear plant under observer-based PDC output
    feedback (DecayRate(0.5) gains), the output `measured`, from x = (x10, 0), xhat = 0."""
    K = output_feedback(ts, pdc(ts, DecayRate(0.5)), obs)
    cl = control.interconnect([_plant(), K],
                              connections=[['plant.u', f'{K.name}.u'],
                                           [f'{K.name}.{measured}', f'plant.{measured}']],
                              outlist=['plant.x1', 'plant.x2'])
    resp = control.input_output_response(cl, T, 0, [x10, 0.0, 0.0, 0.0],
                                         solve_ivp_kwargs=dict(rtol=1e-10, atol=1e-12))
    return resp.states[:2], resp.states[2:]


@pytest.mark.parametrize("alpha", [0.5, 1.0, 2.0])
def test_estimation_error_decays_at_the_certified_rate_in_output_feedback(pendulum_ts, alpha):
    """Only x1 is measured (the premise's state); x2 is estimated. The nonlinear plant
    under observer-based PDC output feedback: V(e) = e'Pe below V(e0) exp(-2 alpha t)."""
    ts = pendulum_ts
    obs = observer(ts, [[1.0, 0.0]], DecayRate(alpha))
    assert obs.certificate.passed and obs.alpha == alpha
    T = np.linspace(0, 6, 601)
    x, xhat = _output_feedback_response(ts, obs, 'x1', T, 0.4)
    assert np.all(np.abs(x[0]) <= 1.0)                     # stayed where the model is exact
    e = x - xhat
    V = np.einsum('it,ij,jt->t', e, obs.P, e)
    assert np.all(V <= V[0] * np.exp(-2 * alpha * T) * (1 + 1e-6) + 1e-12)
    assert np.linalg.norm(x[:, -1]) < 0.05 * np.linalg.norm(x[:, 0])


def test_observer_error_eigenvalues_lie_in_the_region(pendulum_ts):
    region = PoleRegion(alpha=1.0, radius=8.0)
    obs = observer(pendulum_ts, [[1.0, 0.0]], region)
    for k in range(pendulum_ts.nrules):
        eig = np.linalg.eigvals(pendulum_ts.A[k] - obs.gains[k] @ obs.C[k])
        assert np.all(region.contains(eig))


def test_discrete_observer_contracts_the_error_every_sample():
    T = 0.05
    A = sp.Matrix([[1, T], [T * 9.81 * sp.sin(x1) / x1, 1 - 0.5 * T]])
    ts = tsfuzzy.tssys(A, sp.Matrix([[0], [T]]), [x1, x2], ['u'], {x1: (-1.0, 1.0)}, dt=T)
    obs = observer(ts, [[1.0, 0.0]], DecayRate(2.0))
    ctrl = pdc(ts, DecayRate(0.5))
    rng = np.random.default_rng(0)
    x, xhat = np.array([0.5, -0.2]), np.zeros(2)
    for _ in range(60):                 # state feedback (true state) plus a random input
        u = ctrl.control(x) + 0.5 * rng.normal(size=1)
        w = ts.weights(x)
        x_next = np.tensordot(w, ts.A, 1) @ x + np.tensordot(w, ts.B, 1) @ u
        xhat_next = obs.update(xhat, u, x[:1])
        e, e_next = x - xhat, x_next - xhat_next
        assert e_next @ obs.P @ e_next <= np.exp(-2 * 2.0 * T) * (e @ obs.P @ e) * (1 + 1e-9)
        x, xhat = x_next, xhat_next
        assert abs(x[0]) <= 1.0


def test_unmeasured_premise_is_named(pendulum_ts):
    with pytest.raises(ValueError, match=r"premise .* depends on \['x1'\], which 1 output"):
        observer(pendulum_ts, [[0.0, 1.0]])


def test_observer_input_errors(pendulum_ts):
    with pytest.raises(ValueError, match=r"C must have shape \(p, 2\)"):
        observer(pendulum_ts, [[1.0, 0.0, 0.0]])
    with pytest.raises(ValueError, match="no meaning for the estimation error"):
        observer(pendulum_ts, [[1.0, 0.0]],
                 tsfuzzy.GuaranteedCost(np.eye(2), np.eye(1)))
    ctrl3 = pdc(TSSystem.from_vertices(-np.eye(3)[None], np.ones((3, 1)), []), DecayRate(0.1))
    with pytest.raises(ValueError, match="must be designed for this model"):
        output_feedback(pendulum_ts, ctrl3, observer(pendulum_ts, [[1.0, 0.0]]))


def test_measurement_inputs_are_named_after_the_measured_states(pendulum_ts):
    ts = pendulum_ts
    obs = observer(ts, [[1.0, 0.0]], DecayRate(1.0))
    K = output_feedback(ts, pdc(ts, DecayRate(0.5)), obs)
    assert K.input_labels == ['x1']
    assert obs.iosys().input_labels == ['u', 'x1']


REGION = {'x1': (-1.0, 1.0), 'x2': (-2.0, 2.0), 'u': (-15.0, 15.0)}


def _pendulum_rhs(x, u):
    """The symbolic plant's right-hand side (not the TS model)."""
    return np.array([x[1], 9.81 * np.sin(x[0]) - 0.5 * x[1] + u])


def test_mismatch_bound_holds_at_sampled_states_and_estimates(pendulum_ts):
    """|omega| <= gamma |e| at 4000 random (x, xhat, u) of the region, omega from the
    plant's own equations minus the model blended at the estimate (x2 measured)."""
    ts = pendulum_ts
    gamma = tsfuzzy.mismatch_bound(ts, [[0.0, 1.0]], REGION)
    rng = np.random.default_rng(11)
    worst = 0.0
    for _ in range(4000):
        x = np.array([rng.uniform(-1, 1), rng.uniform(-2, 2)])
        xhat = np.array([rng.uniform(-1, 1), x[1]])           # x2 is measured
        u = rng.uniform(-15, 15)
        A, B = ts.blended(xhat)
        omega = _pendulum_rhs(x, u) - (A @ x + B[:, 0] * u)
        worst = max(worst, np.linalg.norm(omega) / max(np.linalg.norm(x - xhat), 1e-12))
    assert worst <= gamma
    assert worst > 0.5 * gamma                   # and not vacuous: within 2x of the truth


def test_observer_of_an_unmeasured_premise_decays_at_the_certified_rate(pendulum_ts):
    """Only x2 is measured; sin(x1)/x1 is evaluated at the estimate.  Vdot(e) <= -2 alpha V
    at sampled plant states, estimates and inputs of the region, with xdot from the plant's
    equations and xhat' from the observer itself; and a simulated estimate stays below
    the certified error bound."""
    ts = pendulum_ts
    alpha = 0.2
    obs = observer(ts, [[0.0, 1.0]], DecayRate(alpha), region=REGION)
    assert obs.certificate.passed and obs.mismatch > 0
    rng = np.random.default_rng(12)
    for _ in range(3000):
        x = np.array([rng.uniform(-1, 1), rng.uniform(-2, 2)])
        xhat = np.array([rng.uniform(-1, 1), rng.uniform(-2, 2)])
        u = np.array([rng.uniform(-15, 15)])
        e = x - xhat
        edot = _pendulum_rhs(x, u[0]) - obs.update(xhat, u, x[1:])
        assert 2 * e @ obs.P @ edot <= -2 * alpha * (e @ obs.P @ e) * (1 - 1e-9) + 1e-12

    def rhs(t, v):
        x, xhat = v[:2], v[2:]
        u = np.array([2.0 * np.sin(t)])                       # an open-loop input in bounds
        return np.concatenate([_pendulum_rhs(x, u[0]) - [0, 20 * x[0] + 6 * x[1]],
                               obs.update(xhat, u - [20 * x[0] + 6 * x[1]], x[1:])])
    from scipy.integrate import solve_ivp
    T = np.linspace(0, 8, 401)
    sol = solve_ivp(rhs, (0, 8), [0.3, 0.0, -0.3, 0.0], t_eval=T, rtol=1e-10, atol=1e-12)
    x, xhat = sol.y[:2], sol.y[2:]
    u = 2.0 * np.sin(T) - 20 * x[0] - 6 * x[1]
    inside = (np.abs(x[0]) <= 1) & (np.abs(x[1]) <= 2) & (np.abs(xhat[0]) <= 1) & \
        (np.abs(xhat[1]) <= 2) & (np.abs(u) <= 15)
    assert inside.all()
    bound = obs.error_bound(x[:, 0] - xhat[:, 0], T)
    assert np.all(np.linalg.norm(x - xhat, axis=0) <= bound * (1 + 1e-6))


def test_a_mismatch_too_large_is_refused_with_a_proof(pendulum_ts):
    with pytest.raises(tsfuzzy.InfeasibleError):
        observer(pendulum_ts, [[0.0, 1.0]], DecayRate(0.2), mismatch=200.0)


def test_unmeasured_premise_refusals(pendulum_ts):
    with pytest.raises(ValueError, match="PoleRegion places the eigenvalues"):
        observer(pendulum_ts, [[0.0, 1.0]], PoleRegion(alpha=0.5), region=REGION)
    with pytest.raises(ValueError, match=r"region must bound \['x1'\]"):
        observer(pendulum_ts, [[0.0, 1.0]], region={'x2': (-1, 1)})
    m = sp.Symbol('m')
    ts = tsfuzzy.tssys(sp.Matrix([[0, 1], [-1, -0.5]]), sp.Matrix([[0], [1 / m]]), [x1, x2],
                       ['u'], {}, uncertain={m: (1, 2)})
    with pytest.raises(ValueError, match=r"uncertain parameter\(s\) \['m'\]"):
        observer(ts, [[1.0, 0.0]])


def test_output_feedback_with_an_observer_of_unmeasured_premises(pendulum_ts):
    """The loop is built with x2 measured only; simulated on the nonlinear plant it
    converges, and the estimation error stays below the observer's certified bound."""
    ts = pendulum_ts
    obs = observer(ts, [[0.0, 1.0]], DecayRate(0.5), region=REGION)
    T = np.linspace(0, 10, 501)
    x, xhat = _output_feedback_response(ts, obs, 'x2', T, 0.2)
    assert np.all(np.abs(x) <= [[1.0], [2.0]]) and np.all(np.abs(xhat) <= [[1.0], [2.0]])
    e = np.linalg.norm(x - xhat, axis=0)
    assert np.all(e <= obs.error_bound(x[:, 0] - xhat[:, 0], T) * (1 + 1e-6))
    assert np.linalg.norm(x[:, -1]) < 0.05 * np.linalg.norm(x[:, 0])
