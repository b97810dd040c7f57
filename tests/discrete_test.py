"""Discrete-time TS design (``dt > 0``) against independent computations: control.dlqr,
a bisection on the H-infinity game Riccati equation, unit-circle frequency sweeps,
eigenvalues, and the simulated nonlinear closed loop."""

import control
import numpy as np
import pytest
import scipy.linalg
import sympy as sp
from hypothesis import given, settings
from hypothesis import strategies as st

import tsfuzzy
from tsfuzzy import DecayRate, GuaranteedCost, HInfinity, InputBound, PoleRegion, TSSystem, pdc


def game_dare_level(A, B, E, C, D, rtol=1e-7):
    """Optimal discrete state-feedback l2 gain: smallest gamma whose game Riccati equation
    (weights diag(D'D, -gamma^2 I)) has a stabilising P >= 0 with gamma^2 I - E'PE > 0."""
    R, nw, G = D.T @ D, E.shape[1], np.hstack([B, E])

    def ok(g):
        Rg = scipy.linalg.block_diag(R, -g ** 2 * np.eye(nw))
        try:
            P = scipy.linalg.solve_discrete_are(A, G, C.T @ C, Rg)
        except (np.linalg.LinAlgError, ValueError):
            return False
        P = 0.5 * (P + P.T)
        if not np.all(np.isfinite(P)) or np.linalg.eigvalsh(P).min() < -1e-9:
            return False
        if np.linalg.eigvalsh(g ** 2 * np.eye(nw) - E.T @ P @ E).min() <= 0:
            return False
        K = np.linalg.solve(G.T @ P @ G + Rg, G.T @ P @ A)
        return np.abs(np.linalg.eigvals(A - G @ K)).max() < 1

    lo, hi = 1e-4, 1e4
    while hi / lo > 1 + rtol:
        mid = np.sqrt(lo * hi)
        lo, hi = (lo, mid) if ok(mid) else (mid, hi)
    return hi


def l2_gain(A, E, C, npts=3000):
    """Peak singular value of C (zI - A)^-1 E on the unit circle (sweep)."""
    n = A.shape[0]
    return max(np.linalg.svd(C @ np.linalg.solve(np.exp(1j * w) * np.eye(n) - A, E),
                             compute_uv=False)[0] for w in np.linspace(0, np.pi, npts))


@settings(max_examples=15, deadline=None)
@given(st.integers(0, 10_000))
def test_one_rule_cost_is_dlqr(seed):
    rng = np.random.default_rng(seed)
    n, m = int(rng.integers(2, 5)), int(rng.integers(1, 3))
    A, B = 0.7 * rng.normal(size=(n, n)), rng.normal(size=(n, m))
    Q, R = np.diag(rng.uniform(0.3, 3, n)), np.diag(rng.uniform(0.3, 3, m))
    ts = TSSystem.from_vertices(A[None], B, [], dt=0.1)
    K, S, _ = control.dlqr(A, B, Q, R)
    ball = pdc(ts, GuaranteedCost(Q, R))
    assert ball.certificate.passed
    np.testing.assert_allclose(ball.gains[0], K, rtol=1e-2, atol=1e-2 * np.abs(K).max())
    x0 = rng.normal(size=n)
    assert pdc(ts, GuaranteedCost(Q, R, x0)).eta == pytest.approx(x0 @ S @ x0, rel=1e-3)


@settings(max_examples=10, deadline=None)
@given(st.integers(0, 10_000))
def test_one_rule_hinfinity_is_the_game_riccati_optimum(seed):
    rng = np.random.default_rng(seed)
    n, m, nw = 3, int(rng.integers(1, 3)), int(rng.integers(1, 3))
    A, B, E = 0.7 * rng.normal(size=(n, n)), rng.normal(size=(n, m)), rng.normal(size=(n, nw))
    C = np.vstack([0.5 * rng.normal(size=(n, n)), np.zeros((m, n))])
    D = np.vstack([np.zeros((n, m)), np.eye(m)])
    ctrl = pdc(TSSystem.from_vertices(A[None], B, [], dt=1.0), HInfinity(E, C, D))
    assert ctrl.certificate.passed
    assert ctrl.gamma == pytest.approx(game_dare_level(A, B, E, C, D), rel=1e-2)
    F = ctrl.gains[0]
    assert l2_gain(A - B @ F, E, C - D @ F) <= ctrl.gamma * (1 + 1e-6)


@pytest.fixture(scope="module")
def pendulum_dt():
    """Euler-discretised pendulum with sin(x1)/x1: x[k+1] = A(x) x[k] + B u[k]."""
    x1, x2 = sp.symbols('x1 x2')
    T = 0.05
    A = sp.Matrix([[1, T], [T * 9.81 * sp.sin(x1) / x1, 1 - 0.5 * T]])
    return tsfuzzy.tssys(A, sp.Matrix([[0], [T]]), [x1, x2], ['u'], {x1: (-1.0, 1.0)}, dt=T)


def test_nonlinear_discrete_closed_loop_keeps_decay_cost_and_input_bound(pendulum_dt):
    ts, x0, alpha, mu = pendulum_dt, np.array([0.5, 0.0]), 0.5, 8.0
    cost = GuaranteedCost(np.eye(2), np.eye(1), x0)
    ctrl = pdc(ts, DecayRate(alpha), cost, InputBound(mu, x0, 2.0 * pdc(ts, cost).eta))
    assert ctrl.certificate.passed
    ctrl_sys, clsys = tsfuzzy.create_pdc_iosystem(ts, ctrl)
    assert clsys.dt == ctrl_sys.dt == ts.dt == 0.05
    resp = control.input_output_response(clsys, np.arange(0, 6, ts.dt), 0, x0)
    x, u = resp.states, resp.outputs[2]
    V = np.einsum('it,ij,jt->t', x, ctrl.P, x)
    assert np.all(V[1:] <= np.exp(-2 * alpha * ts.dt) * V[:-1] * (1 + 1e-9))
    J = float(np.sum(x * x) + np.sum(u * u))
    assert J <= ctrl.eta
    assert np.max(np.abs(u)) <= mu


def test_discrete_decay_rate_and_disk_bound_every_vertex(pendulum_dt):
    ts = pendulum_dt
    ctrl = pdc(ts, DecayRate(1.0), PoleRegion(radius=0.5, center=0.4))
    for k in range(ts.nrules):
        eig = np.linalg.eigvals(ts.A[k] - ts.B[k] @ ctrl.gains[k])
        assert np.all(np.abs(eig) < np.exp(-1.0 * ts.dt))
        assert np.all(np.abs(eig - 0.4) < 0.5)
    with pytest.raises(ValueError, match="discrete-time model give a disk"):
        pdc(ts, PoleRegion(alpha=0.5))


@pytest.mark.parametrize("dt, match", [(-0.1, "dt must be 0 or a positive"),
                                       (True, "the sampling period in seconds"),
                                       ("fast", "dt must be a number")])
def test_bad_sampling_periods_are_named(dt, match):
    with pytest.raises(ValueError, match=match):
        TSSystem.from_vertices(np.eye(2)[None], np.ones((2, 1)), [], dt=dt)


def test_decay_rate_from_rho():
    assert DecayRate.from_rho(0.9, 0.1).alpha == pytest.approx(-np.log(0.9) / 0.1)
    with pytest.raises(ValueError, match="0 < rho < 1"):
        DecayRate.from_rho(1.2, 0.1)
