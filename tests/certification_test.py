"""Every solvable design comes back certified; every refusal is proven.

Oracles independent of the solver: the continuous Riccati equation
(scipy / python-control), eigenvalues computed here with numpy, theory of
uncontrollable modes, and random dual points that must never pass as
infeasibility proofs.
"""

import dataclasses

import control
import numpy as np
import pytest
import scipy.linalg
import sympy as sp
from hypothesis import given, settings
from hypothesis import strategies as st

import tsfuzzy
from tsfuzzy import (
    DecayRate,
    GuaranteedCost,
    InfeasibleError,
    InputBound,
    LevelCost,
    Stability,
    TSSystem,
    certify,
    is_feasible,
    pdc,
)
from tsfuzzy.infeasibility import verify_infeasibility
from tsfuzzy.lmi import LMIProblem


def _one_rule(A, B):
    return TSSystem.from_vertices(np.asarray(A)[None], np.asarray(B)[None], [])


def _random_plant(rng, n, m):
    while True:
        A, B = rng.normal(size=(n, n)), rng.normal(size=(n, m))
        if np.linalg.matrix_rank(control.ctrb(A, B)) == n:
            return A, B


def _cartpole():
    """Tanaka & Wang's inverted pendulum on a cart, |x1| <= 1.2 rad, |x2| <= 3 rad/s."""
    x1, x2 = sp.symbols('x1 x2')
    g, m, M, length = 9.8, 2.0, 8.0, 0.5
    a = 1 / (m + M)
    den = 4 * length / 3 - a * m * length * sp.cos(x1) ** 2
    A = sp.Matrix([[0, 1], [g * sp.sin(x1) / x1 / den,
                            -a * m * length * x2 * sp.sin(2 * x1) / 2 / den]])
    B = sp.Matrix([[0], [-a * sp.cos(x1) / den]])
    return tsfuzzy.tssys(A, B, [x1, x2], ['u'], {x1: (-1.2, 1.2), x2: (-3, 3)})


@pytest.fixture(scope="module")
def cartpole():
    return _cartpole()


def _decay_margin(ts, ctrl, alpha):
    """Largest eigenvalue of (A_k - B_k F_m)'P + P(...) + 2 alpha P over the pairwise
    conditions, in P-form (not the solver's X-form)."""
    P, F, r = ctrl.P, ctrl.gains, ts.nrules
    G = [[(ts.A[k] - ts.B[k] @ F[m]).T @ P + P @ (ts.A[k] - ts.B[k] @ F[m]) + 2 * alpha * P
          for m in range(r)] for k in range(r)]
    eigs = [np.linalg.eigvalsh(G[k][k])[-1] for k in range(r)]
    eigs += [np.linalg.eigvalsh(G[k][m] + G[m][k])[-1] for k in range(r) for m in range(k + 1, r)]
    return max(eigs)


def _lqr_case(seed, n, m, log_q, log_r, decay):
    """A random controllable plant, weights scaled by 10**log_q, 10**log_r, an x0, and
    control.lqr of A + decay I: ``(A, B, Q, R, x0, K, S)``."""
    rng = np.random.default_rng(seed)
    A, B = _random_plant(rng, n, m)
    Q = 10 ** log_q * np.diag(10 ** rng.uniform(-1, 1, n))
    R = 10 ** log_r * np.diag(10 ** rng.uniform(-1, 1, m))
    x0 = rng.normal(size=n)
    K, S, _ = control.lqr(A + decay * np.eye(n), B, Q, R)
    return A, B, Q, R, x0, K, S


@settings(max_examples=30, deadline=None)
@given(seed=st.integers(0, 2 ** 31 - 1), n=st.integers(2, 8), m=st.integers(1, 3),
       log_q=st.floats(-3, 3), log_r=st.floats(-3, 3), decay=st.sampled_from([0.0, 0.3]))
def test_one_rule_designs_reproduce_the_riccati_optimum(seed, n, m, log_q, log_r, decay):
    """GuaranteedCost on a linear plant is LQR: eta = x0' P_are x0, gains = control.lqr,
    for weights scaled over 1e-3 .. 1e3 and with DecayRate(alpha) the ARE of A + alpha I."""
    A, B, Q, R, x0, K, S = _lqr_case(seed, n, m, log_q, log_r, decay)
    ts = _one_rule(A, B)
    extra = (DecayRate(decay),) if decay else ()
    ctrl = pdc(ts, *extra, GuaranteedCost(Q, R, x0))
    assert ctrl.certificate.passed and ctrl.certify().passed
    eta_are = x0 @ S @ x0
    assert ctrl.eta >= eta_are * (1 - 1e-6)             # nothing beats the Riccati optimum
    assert ctrl.eta == pytest.approx(eta_are, rel=1e-3)
    assert ctrl.solver_stats['eta_solver'] <= ctrl.eta
    ball = pdc(ts, *extra, GuaranteedCost(Q, R))
    assert ball.certificate.passed
    assert ball.eta == pytest.approx(np.trace(S), rel=1e-3)
    np.testing.assert_allclose(ball.gains[0], K, atol=1e-2 * np.abs(K).max())


@settings(max_examples=25, deadline=None)
@given(seed=st.integers(0, 2 ** 31 - 1), n=st.integers(2, 6), m=st.integers(1, 3),
       log_q=st.floats(-3, 3), log_r=st.floats(-3, 3), decay=st.sampled_from([0.0, 0.3]))
def test_level_cost_on_one_rule_is_the_riccati_optimum(seed, n, m, log_q, log_r, decay):
    """LevelCost beside an InputBound at level 1 that the LQR gain meets with room (mu twice
    its reach on the Riccati level set of x0): eta = x0' P_are x0 (control.lqr of
    A + alpha I), nothing below it; x0 on the level set x'Px <= 1."""
    A, B, Q, R, x0, K, S = _lqr_case(seed, n, m, log_q, log_r, decay)
    eta_are = x0 @ S @ x0
    mu = 2.0 * np.sqrt(eta_are * np.einsum('ij,jk,ik->i', K, np.linalg.inv(S), K))
    extra = (DecayRate(decay),) if decay else ()
    ctrl = pdc(_one_rule(A, B), *extra, LevelCost(Q, R, x0), InputBound(mu, x0, 1.0))
    assert ctrl.certificate.passed and ctrl.certify().passed
    assert x0 @ ctrl.P @ x0 <= 1 + 1e-9
    assert ctrl.eta >= eta_are * (1 - 1e-6)
    assert ctrl.eta == pytest.approx(eta_are, rel=1e-3)


def test_cost_is_exactly_homogeneous_in_the_weights():
    """eta(c Q, c R) = c eta(Q, R) with the same gains, for c over five decades."""
    A, B = np.array([[0.0, 1.0], [17.29, 0.0]]), np.array([[0.0], [-0.1765]])
    ts, x0 = _one_rule(A, B), np.array([0.5, 0.0])
    ref = pdc(ts, GuaranteedCost(np.eye(2), np.eye(1), x0))
    for c in [1e-2, 1e-1, 10.0, 100.0, 1e3]:
        ctrl = pdc(ts, GuaranteedCost(c * np.eye(2), c * np.eye(1), x0))
        assert ctrl.eta == pytest.approx(c * ref.eta, rel=2e-4)
        np.testing.assert_allclose(ctrl.gains, ref.gains, rtol=1e-2)


def test_six_state_decay_and_cost_certified_at_the_riccati_optimum():
    rng = np.random.default_rng(7)
    A, B = _random_plant(rng, 6, 2)
    Q, R, x0 = np.eye(6), np.eye(2), rng.normal(size=6)
    S = scipy.linalg.solve_continuous_are(A + 0.3 * np.eye(6), B, Q, R)
    ctrl = pdc(_one_rule(A, B), DecayRate(0.3), GuaranteedCost(Q, R, x0))
    assert ctrl.certificate.passed
    assert ctrl.eta == pytest.approx(x0 @ S @ x0, rel=1e-3)
    # and the Riccati solution itself passes tsfuzzy.certify (the oracle is feasible)
    K = np.linalg.solve(R, B.T @ S)
    cert = certify(_one_rule(A, B), ctrl.criteria, tsfuzzy.RELAXATIONS['single'],
                   S * (1 + 1e-6), K[None])
    assert cert.passed


def test_cartpole_input_bound_at_default_settings(cartpole):
    x0, mu = np.array([0.5, 0.0]), 300.0
    ctrl = pdc(cartpole, DecayRate(0.5), InputBound(mu, x0))
    assert ctrl.certificate.passed
    assert _decay_margin(cartpole, ctrl, 0.5) < 0
    # independent check of the input bound on the level set x'Px <= 1
    assert x0 @ ctrl.P @ x0 <= 1.0
    X = np.linalg.inv(ctrl.P)
    assert max(float((F @ X @ F.T)[0, 0]) for F in ctrl.gains) <= mu ** 2


@pytest.mark.parametrize("alpha", [5.0, 20.0, 50.0])
def test_high_decay_rates_with_matched_nonlinearities_are_certified(cartpole, alpha):
    ctrl = pdc(cartpole, DecayRate(alpha))
    assert ctrl.certificate.passed
    assert _decay_margin(cartpole, ctrl, alpha) < 0
    cost = pdc(cartpole, DecayRate(alpha), GuaranteedCost(np.eye(2), np.eye(1), [0.5, 0.0]))
    assert cost.certificate.passed and _decay_margin(cartpole, cost, alpha) < 0


@pytest.mark.parametrize("lam", [-0.5, -2.0])
def test_decay_rate_beyond_an_uncontrollable_mode_is_proven_infeasible(lam):
    """A mode at lam < 0 that u cannot move caps the decay rate at -lam (theory)."""
    A = np.array([[1.0, 1.0, 0.0], [0.0, 2.0, 0.0], [0.0, 0.0, lam]])
    ts = _one_rule(A, np.array([[0.0], [1.0], [0.0]]))
    assert pdc(ts, DecayRate(-0.9 * lam)).certificate.passed
    with pytest.raises(InfeasibleError, match="largest feasible decay rate") as err:
        pdc(ts, DecayRate(-1.1 * lam))
    assert err.value.certificate.valid
    best = float(err.value.hints[0].split('alpha=')[1])
    assert -lam * (1 - 0.05) <= best <= -lam
    assert is_feasible(ts, DecayRate(-1.1 * lam)) is False


def test_unstabilisable_plant_with_a_cost_is_proven_infeasible():
    """Proven on the cost problem itself, or on the stability problem (a cost never
    changes feasibility) when the x0 leaves the unstable mode unexcited."""
    A = np.array([[0.5, 0.0], [0.0, -1.0]])
    ts = _one_rule(A, np.array([[0.0], [1.0]]))
    for x0 in ([1.0, 1.0], [0.0, 1.0]):
        with pytest.raises(InfeasibleError, match="the LMIs are infeasible") as err:
            pdc(ts, GuaranteedCost(np.eye(2), np.eye(1), x0))
        assert err.value.certificate.valid and err.value.certificate.gap < 0
    with pytest.raises(InfeasibleError):
        pdc(ts, DecayRate(0.1), GuaranteedCost(np.eye(2), np.eye(1)))


def test_input_bound_hint_names_a_feasible_bound(cartpole):
    x0 = np.array([1.0, 0.0])
    with pytest.raises(InfeasibleError, match="InputBound is feasible with mu") as err:
        pdc(cartpole, DecayRate(2.0), InputBound(1.0, x0))
    hint = next(h for h in err.value.hints if h.startswith("InputBound"))
    mu = float(hint.split("mu=[")[1].rstrip("])"))
    assert pdc(cartpole, DecayRate(2.0), InputBound(mu, x0)).certificate.passed


def test_units_of_the_states_do_not_matter(cartpole):
    """x = D z with D spanning six decades: the same cost bound, certified."""
    D = np.diag([1e-3, 1e3])
    Di = np.linalg.inv(D)
    scaled = TSSystem.from_vertices(Di @ cartpole.A @ D, Di @ cartpole.B, cartpole.premises,
                                    states=cartpole.states, inputs=cartpole.inputs)
    x0 = np.array([0.5, 0.0])
    ref = pdc(cartpole, DecayRate(0.5), GuaranteedCost(np.eye(2), np.eye(1), x0))
    ctrl = pdc(scaled, DecayRate(0.5), GuaranteedCost(D @ D, np.eye(1), Di @ x0))
    assert ctrl.certificate.passed
    assert ctrl.eta == pytest.approx(ref.eta, rel=1e-3)


def test_controllers_cannot_go_stale():
    A = np.array([[[2.0, -10.0], [1.0, 0.0]], [[-1.0, -10.0], [1.0, 0.0]]])
    ts = TSSystem.from_vertices(A, np.array([[1.0], [0.0]]), [tsfuzzy.Premise('x0', (-1, 1))])
    ctrl = pdc(ts, DecayRate(0.2), GuaranteedCost(np.eye(2), np.eye(1), [0.5, 0.5]))
    with pytest.raises(ValueError, match="read-only"):
        ctrl.gains *= -1
    with pytest.raises(dataclasses.FrozenInstanceError):
        ctrl.gains = -ctrl.gains
    assert certify(ctrl).passed and ctrl.certify().passed
    assert ctrl.variables[1]['eta'] >= ctrl.eta            # the cost bound's own variable
    assert not certify(dataclasses.replace(ctrl, gains=-ctrl.gains)).passed
    assert not certify(dataclasses.replace(ctrl, eta=0.99 * ctrl.eta)).passed
    assert not certify(dataclasses.replace(ctrl, P=0.5 * ctrl.P)).passed


@settings(max_examples=40, deadline=None)
@given(seed=st.integers(0, 2 ** 31 - 1))
def test_no_random_dual_point_proves_a_feasible_problem_infeasible(seed):
    """verify_infeasibility accepts only true proofs: on a feasible problem every
    candidate z (random, or built to look like a certificate) is rejected."""
    rng = np.random.default_rng(seed)
    lmi = LMIProblem()
    X = lmi.symmetric(3)
    A = rng.normal(size=(3, 3)) - 3 * np.eye(3)           # Hurwitz: feasible Lyapunov LMI
    lmi.psd(X - np.eye(3))
    lmi.psd(-(A @ X + X @ A.T) - np.eye(3))
    prob = lmi.conic()
    z = rng.normal(size=prob.A.shape[0])
    cert = verify_infeasibility(prob, z)
    assert cert is None or not cert.valid


def test_known_infeasible_sdp_is_proven():
    """X >= I and X <= 0.5 I: infeasible, proof re-checked (gap < 0, z in the cone)."""
    lmi = LMIProblem()
    X = lmi.symmetric(2)
    lmi.psd(X - np.eye(2))
    lmi.psd(0.5 * np.eye(2) - X)
    prob = lmi.conic()
    res = tsfuzzy.solve_clarabel(prob)
    cert = verify_infeasibility(prob, res.z)
    assert res.status == 'infeasible' and cert.valid
    assert cert.gap < 0 and cert.min_eig >= -1e-12 and cert.radius > 1e6


def test_stability_only_design_has_a_comfortable_margin(cartpole):
    ctrl = pdc(cartpole, Stability())
    assert ctrl.certificate.passed and ctrl.certificate.min_margin > 1e-6


@pytest.mark.parametrize("scale", [0.70, 0.74])
def test_no_false_infeasibility_near_the_boundary_of_the_auv_model(scale):
    """Near its feasibility edge (~0.75 of the paper's box, the default mission's reference
    envelope) the AUV error model is stabilisable (Clarabel through cvxpy finds certified
    points): pdc must certify too, not raise InfeasibleError (a false certificate there
    reached radius 4.4e7)."""
    from auv_example.config import load_config, vehicle_parameters
    from auv_example.dubins import plan
    from auv_example.reference import reference
    from auv_example.tracking import PAPER_ERROR_BOX, error_tssystem

    cfg = load_config()
    params = vehicle_parameters(cfg)
    wp = np.asarray(cfg['mission']['waypoints'], dtype=float)
    wp[:, 2] = np.deg2rad(wp[:, 2])
    env = reference(plan(wp, cfg['mission']['radii']), cfg['mission']['v_ref'],
                    params).envelope()
    box = {k: (scale * lo, scale * hi) for k, (lo, hi) in PAPER_ERROR_BOX.items()}
    ts = error_tssystem(params, box, env)
    ctrl = pdc(ts, Stability(), hints=False)
    assert ctrl.certificate.passed
    assert tsfuzzy.is_feasible(ts, Stability()) is True
    # the P form, from the public P and gains (common B: the vertex closed loops decide)
    assert ts.common_B
    for A, B, F in zip(ts.A, ts.B, ctrl.gains, strict=True):
        Acl = A - B @ F
        M = Acl.T @ ctrl.P + ctrl.P @ Acl
        d = 1.0 / np.sqrt(np.abs(np.diag(M)))        # a congruence: the same inertia
        assert np.linalg.eigvalsh(M * d[:, None] * d[None, :])[-1] < -1e-12


def test_hints_are_skipped_after_a_slow_refusal(monkeypatch):
    from tsfuzzy import synthesis

    monkeypatch.setattr(synthesis, 'HINT_BUDGET', 0.0)
    ts = _one_rule(np.array([[1.0, 0.0], [0.0, -1.0]]), np.array([[0.0], [1.0]]))
    with pytest.raises(InfeasibleError, match="no hints searched") as err:
        pdc(ts, DecayRate(0.1))
    assert err.value.certificate.valid


def test_adding_a_cost_never_turns_a_proof_into_a_certificate_error(monkeypatch):
    """An infeasible decay rate with a cost: even when every phase-I solve of the cost
    design is undecided, the design without the cost decides it (a cost only adds
    constraints), and the answer is InfeasibleError with a verified certificate."""
    from tsfuzzy import pipeline

    ts = _one_rule(np.array([[1.0, 0.0], [0.0, -1.0]]), np.array([[1.0], [0.0]]))
    crit = (DecayRate(1.5), tsfuzzy.GuaranteedCost(np.eye(2), np.eye(1), x0=[1.0, 0.0]))
    real = pipeline.Run._phase_one_solve

    def undecided(self, design):
        if any(c.preserves_feasibility for c in design.criteria):
            return None, None, design
        return real(self, design)
    monkeypatch.setattr(pipeline.Run, '_phase_one_solve', undecided)
    monkeypatch.setattr(pipeline.Run, 'optimise',
                        lambda self, scaled, solver=None: (None, _Undecided(), None))
    with pytest.raises(InfeasibleError, match="proven on the feasibility problem") as err:
        pdc(ts, *crit, hints=False)
    assert err.value.certificate.valid


class _Undecided:
    status = 'solver_error'
    z = None
    rays = ()


def test_a_refusal_names_the_premise_whose_interval_drives_it():
    """xdot = (1 + x^2) x + cos(x) u on |x| <= 2: the input gain cos(x) crosses zero in
    the box, which no controller can overcome; the refusal names that premise (frozen at
    its centre the LMIs are feasible), not the other one."""
    x = sp.Symbol('x')
    ts = tsfuzzy.tssys(sp.Matrix([[1 + x**2]]), sp.Matrix([[sp.cos(x)]]), [x], ['u'],
                       {x: (-2, 2)})
    with pytest.raises(InfeasibleError) as err:
        pdc(ts, Stability())
    msg = str(err.value)
    assert "premise cos(x) in [-0.4161, 1] drives the refusal" in msg
    assert "premise x**2" not in msg
    assert err.value.certificate.valid
