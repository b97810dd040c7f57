"""Tests of PDC synthesis: criteria, relaxations, certificates, python-control."""

import control
import numpy as np
import pytest
import scipy.integrate
import sympy as sp
from conftest import tanaka_wang
from hypothesis import given, settings
from hypothesis import strategies as st

import tsfuzzy
from tsfuzzy import (
    CertificateError,
    DecayRate,
    GuaranteedCost,
    InfeasibleError,
    InputBound,
    Stability,
    certify,
    create_pdc_iosystem,
    pdc,
)
from tsfuzzy.relaxations import RELAXATIONS


def _feasible(ts, relaxation, *crit):
    try:
        pdc(ts, *(crit or (Stability(),)), relaxation=relaxation)
        return True
    except InfeasibleError:
        return False


def _closed_loop_rhs(ts, ctrl):
    def rhs(t, x):
        A, B = ts.blended(x)
        return A @ x + B @ ctrl.control(x)
    return rhs


def _pform_max_eig(ts, ctrl, alpha, pairs):
    """Independent P-form check of the decay condition: largest eigenvalue over rules/pairs."""
    P, F = ctrl.P, ctrl.gains
    G = [[(ts.A[k] - ts.B[k] @ F[m]).T @ P + P @ (ts.A[k] - ts.B[k] @ F[m]) + 2 * alpha * P
          for m in range(ts.nrules)] for k in range(ts.nrules)]
    eigs = [np.linalg.eigvalsh(G[k][k])[-1] for k in range(ts.nrules)]
    if pairs:
        eigs += [np.linalg.eigvalsh(G[k][m] + G[m][k])[-1] / 2
                 for k in range(ts.nrules) for m in range(k + 1, ts.nrules)]
    return max(eigs)


GRID = [(a, b) for a in np.linspace(-20, 20, 5) for b in np.linspace(-2, 2, 5)]


def test_tuan_never_more_conservative_than_pairwise():
    """On the Tanaka-Wang family, every pairwise-feasible point is tuan2001-feasible."""
    n_pair = n_tuan = 0
    for a, b in GRID:
        ts = tanaka_wang(a, b)
        fp = _feasible(ts, 'pairwise', DecayRate(0.5))
        ft = _feasible(ts, 'tuan2001', DecayRate(0.5))
        n_pair += fp
        n_tuan += ft
        assert ft or not fp, f"pairwise feasible but tuan2001 not at a={a}, b={b}"
    assert n_pair > 0 and n_tuan < len(GRID)   # the grid is informative on both sides


@pytest.mark.parametrize("relaxation", sorted(RELAXATIONS))
def test_certificate_matches_independent_pform_check(relaxation):
    ts = tanaka_wang(-5.0, 2.0)
    if relaxation == 'single':
        with pytest.raises(ValueError, match="only sufficient when all B_k are equal"):
            pdc(ts, DecayRate(0.3), relaxation=relaxation)
        return
    ctrl = pdc(ts, DecayRate(0.3), relaxation=relaxation)
    assert ctrl.certificate.passed and ctrl.relaxation == relaxation
    if relaxation == 'pairwise':
        assert _pform_max_eig(ts, ctrl, 0.3, pairs=True) < 0


def test_decay_rate_holds_on_simulated_trajectories():
    ts = tanaka_wang(-5.0, 2.0)
    alpha = 0.4
    ctrl = pdc(ts, DecayRate(alpha))
    rng = np.random.default_rng(0)
    for _ in range(5):
        x0 = rng.uniform(-1, 1, 2) * 0.5
        sol = scipy.integrate.solve_ivp(_closed_loop_rhs(ts, ctrl), (0, 5), x0,
                                        dense_output=True, rtol=1e-10, atol=1e-12)
        t = np.linspace(0, 5, 200)
        V = ctrl.lyapunov(sol.sol(t).T)
        assert np.all(V <= V[0] * np.exp(-2 * alpha * t) * (1 + 1e-6) + 1e-12)


def test_cost_bound_holds_on_simulated_trajectory():
    ts = tanaka_wang(-5.0, 2.0)
    Q, R = np.diag([1.0, 2.0]), np.array([[0.5]])
    x0 = np.array([0.6, -0.3])
    ctrl = pdc(ts, GuaranteedCost(Q, R, x0), relaxation='tuan2001')
    rhs = _closed_loop_rhs(ts, ctrl)

    def aug(t, y):
        x = y[:2]
        u = ctrl.control(x)
        return np.concatenate([rhs(t, x), [x @ Q @ x + u @ R @ u]])

    sol = scipy.integrate.solve_ivp(aug, (0, 60), np.concatenate([x0, [0.0]]),
                                    rtol=1e-10, atol=1e-12, method='LSODA')
    J = sol.y[2, -1]
    assert np.linalg.norm(sol.y[:2, -1]) < 1e-6
    assert 0 < J <= ctrl.eta
    assert ctrl.eta == pytest.approx(x0 @ ctrl.P @ x0)


def test_unit_ball_cost_bounds_worst_case():
    """The unit-ball form bounds the cost J = int x'Qx + u'Ru dt of every trajectory from
    the unit sphere: J simulated on the TS closed loop, never above x0'Px0 <= eta."""
    ts = tanaka_wang(-5.0, 2.0)
    ctrl = pdc(ts, GuaranteedCost(np.eye(2), np.eye(1)))
    rhs = _closed_loop_rhs(ts, ctrl)

    def augmented(t, z):
        u = ctrl.control(z[:2])
        return np.concatenate([rhs(t, z[:2]), [z[:2] @ z[:2] + u @ u]])
    for angle in np.linspace(0, np.pi, 7):
        x0 = np.array([np.cos(angle), np.sin(angle)])
        sol = scipy.integrate.solve_ivp(augmented, (0, 40), np.concatenate([x0, [0.0]]),
                                        rtol=1e-9, atol=1e-12, method='LSODA')
        assert np.linalg.norm(sol.y[:2, -1]) < 1e-5
        assert 0 < sol.y[2, -1] <= x0 @ ctrl.P @ x0 * (1 + 1e-6) <= ctrl.eta


def test_input_bound_holds_along_trajectories():
    ts = tanaka_wang(-5.0, 2.0)
    x0 = np.array([0.8, 0.2])
    mu = 4.0
    ctrl = pdc(ts, DecayRate(0.1), InputBound(mu, x0))
    sol = scipy.integrate.solve_ivp(_closed_loop_rhs(ts, ctrl), (0, 20), x0, max_step=0.01,
                                    rtol=1e-9, atol=1e-12)
    u = ctrl.control(sol.y.T)
    assert np.max(np.abs(u)) <= mu * (1 + 1e-6)
    assert x0 @ ctrl.P @ x0 <= 1 + 1e-6


def test_vector_input_bound_per_channel():
    x1, x2 = sp.symbols('x1 x2')
    A = sp.Matrix([[x1 ** 2 / 4 - 1, 1], [1, 0.5]])
    ts = tsfuzzy.tssys(A, sp.eye(2), [x1, x2], ['u1', 'u2'], {x1: (-1, 1)})
    x0 = np.array([0.5, 0.5])
    mu = np.array([3.0, 1.5])
    ctrl = pdc(ts, DecayRate(0.2), InputBound(mu, x0))
    sol = scipy.integrate.solve_ivp(_closed_loop_rhs(ts, ctrl), (0, 10), x0, max_step=0.01)
    u = ctrl.control(sol.y.T)
    assert np.all(np.max(np.abs(u), axis=0) <= mu * (1 + 1e-6))


def test_unstabilisable_model_raises_infeasible():
    x1, x2 = sp.symbols('x1 x2')
    A = sp.Matrix([[1 + x1 ** 2, 0], [0, -1]])       # unstable mode not reachable from u
    ts = tsfuzzy.tssys(A, sp.Matrix([[0], [1]]), [x1, x2], ['u'], {x1: (-1, 1)})
    with pytest.raises(InfeasibleError,
                       match=r"criteria DecayRate.*relaxation 'single'.*certificate valid") as err:
        pdc(ts, DecayRate(0.1))
    assert err.value.certificate.valid and err.value.certificate.gap < 0
    assert issubclass(InfeasibleError, ValueError)


@pytest.mark.parametrize("kwargs, match", [
    (dict(Q=np.eye(3), R=np.eye(1)), r"Q must have shape \(2, 2\)"),
    (dict(Q=np.eye(2), R=np.eye(2)), r"R must have shape \(1, 1\)"),
    (dict(Q=np.eye(2), R=np.eye(1), x0=np.zeros(3)), "x0 must have 2 entries"),
    (dict(Q=np.diag([1.0, -1.0]), R=np.eye(1)), "Q must be positive definite"),
    (dict(Q=np.eye(2), R=np.zeros((1, 1))), "R must be positive definite"),
    (dict(Q=np.array([[1.0, 2.0], [0.0, 1.0]]), R=np.eye(1)), "Q must be symmetric"),
])
def test_bad_cost_weights(kwargs, match):
    ts = tanaka_wang(-5.0, 2.0)
    with pytest.raises(ValueError, match=match):
        pdc(ts, GuaranteedCost(**kwargs))


@pytest.mark.parametrize("make, match", [
    (lambda: DecayRate(-1), "alpha must be a finite positive"),
    (lambda: InputBound(0.0, [1, 0]), "mu must be a positive"),
    (lambda: InputBound([1.0, 2.0], [1, 0]), "mu has 2 entries but the system has 1"),
    (lambda: InputBound(1.0, [1, 0, 0]), "x0 must have 2 entries"),
])
def test_bad_criteria(make, match):
    ts = tanaka_wang(-5.0, 2.0)
    with pytest.raises(ValueError, match=match):
        pdc(ts, make())


def test_bad_arguments():
    ts = tanaka_wang(-5.0, 2.0)
    with pytest.raises(ValueError, match="unknown relaxation 'foo'"):
        pdc(ts, relaxation='foo')
    with pytest.raises(TypeError, match="criteria must be tsfuzzy criteria"):
        pdc(ts, 0.5)
    with pytest.raises(ValueError, match="at most one cost criterion .*GuaranteedCost"):
        pdc(ts, GuaranteedCost(np.eye(2), np.eye(1)), GuaranteedCost(np.eye(2), np.eye(1)))
    with pytest.raises(ValueError, match="at most one cost criterion .*LevelCost"):
        pdc(ts, GuaranteedCost(np.eye(2), np.eye(1)),
            tsfuzzy.LevelCost(np.eye(2), np.eye(1), [1.0, 0.0]))


def test_level_cost_without_a_criterion_that_fixes_the_level_is_refused():
    """LevelCost's gamma bounds the cost on V <= 1 of another criterion; beside only
    scale-invariant ones (X, Y, gamma) -> s (X, Y, gamma) keeps every LMI, so the
    minimum is not attained and the bound reported would be arbitrary: a ValueError that
    names the criteria and the alternatives.  With a RegionContains at level 1 it is
    well posed and certified."""
    ts = tanaka_wang(-5.0, 2.0)
    cost = tsfuzzy.LevelCost(np.eye(2), np.eye(1), [0.5, 0.0])
    for others in ((), (DecayRate(0.3),), (tsfuzzy.Stability(), tsfuzzy.PoleRegion(10.0))):
        with pytest.raises(ValueError, match="LevelCost.*invariant under scaling.*"
                                             "GuaranteedCost"):
            pdc(ts, cost, *others)
    ctrl = pdc(ts, DecayRate(0.3), cost, tsfuzzy.RegionContains([0.5, 0.0], 1.0,
                                                                {'x0': (-1, 1)}))
    assert ctrl.certificate.passed and np.isfinite(ctrl.eta)


def test_certify_rejects_wrong_gains():
    ts = tanaka_wang(-5.0, 2.0)
    ctrl = pdc(ts, DecayRate(0.3))
    relax = RELAXATIONS['pairwise']
    good = certify(ts, ctrl.criteria, relax, ctrl.P, ctrl.gains, {})
    bad = certify(ts, ctrl.criteria, relax, ctrl.P, -ctrl.gains, {})
    assert good.passed and not bad.passed and bad.min_margin < 0


@settings(max_examples=8, deadline=None)
@given(a=st.floats(-15, 5), b=st.floats(0.5, 3))
def test_compact_cost_block_matches_paper_eq24(baseline_eq24, a, b):
    """Compact (2n+m) pair blocks: same optimum as the paper's form with a common B,
    never worse with different B_k."""
    Q, R, x0 = np.eye(2), np.array([[0.3]]), np.array([0.5, 0.2])
    ts_common = tanaka_wang(a, 1.0)
    ref = baseline_eq24(ts_common.A, ts_common.B, Q, R, x0, alpha=0.1)
    ours = pdc(ts_common, DecayRate(0.1), GuaranteedCost(Q, R, x0), relaxation='pairwise')
    assert ours.eta == pytest.approx(ref['eta'], rel=1e-4)
    ts = tanaka_wang(a, b)
    ref = baseline_eq24(ts.A, ts.B, Q, R, x0, alpha=0.1)
    if ref['status'] != 'optimal':
        return
    ours = pdc(ts, DecayRate(0.1), GuaranteedCost(Q, R, x0), relaxation='pairwise')
    assert ours.eta <= ref['eta'] * (1 + 1e-4)


def test_eliminated_formulation_same_optimum_as_general():
    x1, x2, x3 = sp.symbols('x1 x2 x3')
    A = sp.Matrix([[0, 1, 0], [sp.sin(x1) / x1, -1, x2], [0, 0, -2 + x1 ** 2]])
    B = sp.Matrix([[0, 0], [1, 0], [0, 1]])
    ts = tsfuzzy.tssys(A, B, [x1, x2, x3], ['u1', 'u2'], {x1: (-1, 1), x2: (-1, 1)})
    cost = GuaranteedCost(np.eye(3), 0.1 * np.eye(2), [0.5, 0.0, 0.5])
    gen = pdc(ts, DecayRate(0.2), cost, formulation='general')
    eli = pdc(ts, DecayRate(0.2), cost)
    assert eli.solver_stats['formulation'] == 'eliminated'
    assert gen.solver_stats['formulation'] == 'general'
    assert eli.eta == pytest.approx(gen.eta, rel=1e-5)
    assert eli.solver_stats['n_variables'] < gen.solver_stats['n_variables']
    with pytest.raises(ValueError, match="eliminated' is exact only"):
        pdc(ts, cost, InputBound(10.0, [0.5, 0, 0.5]), formulation='eliminated')


def test_cvxpy_backend_agrees_with_direct_clarabel():
    ts = tanaka_wang(-5.0, 2.0)
    crit = (DecayRate(0.1), GuaranteedCost(np.eye(2), np.eye(1), [0.5, 0.5]))
    direct = pdc(ts, *crit)
    via = pdc(ts, *crit, solver='CLARABEL')
    assert via.solver_stats['backend'] == 'cvxpy'
    # both certified within the back-off of the optimum (cvxpy's Clarabel may end
    # 'optimal_inaccurate', below the optimum, and then back off further)
    assert via.certificate.passed and direct.certificate.passed
    assert via.eta == pytest.approx(direct.eta, rel=2e-3)


def test_closed_loop_iosystem_simulates(pendulum):
    p = pendulum
    ts = tsfuzzy.tssys(p['A'], p['B'], p['states'], ['u'], p['domain'])
    ctrl = pdc(ts, DecayRate(0.5), GuaranteedCost(np.eye(2), np.eye(1), [0.5, 0.0]))
    ctrl_sys, clsys = create_pdc_iosystem(ts, ctrl)
    assert isinstance(ctrl_sys, control.NonlinearIOSystem)
    assert clsys.output_labels == ['x1', 'x2', 'u']
    timepts = np.linspace(0, 8, 161)
    resp = control.input_output_response(clsys, timepts, 0, [0.5, 0.0],
                                         solve_ivp_kwargs=dict(rtol=1e-9, atol=1e-12))
    ref = scipy.integrate.solve_ivp(_closed_loop_rhs(ts, ctrl), (0, 8), [0.5, 0.0],
                                    t_eval=timepts, rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(resp.states, ref.y, atol=1e-4)
    np.testing.assert_allclose(resp.outputs[2], ctrl.control(ref.y.T)[:, 0], atol=1e-3)
    V = ctrl.lyapunov(resp.states.T)
    assert np.all(np.diff(V) < 0)


def test_closed_loop_with_an_input_disturbance(pendulum):
    """disturbance=True: w_u adds to the PDC output at the plant input (python-control
    interpolates U linearly; the reference integration does the same)."""
    p = pendulum
    ts = tsfuzzy.tssys(p['A'], p['B'], p['states'], ['u'], p['domain'])
    ctrl = pdc(ts, DecayRate(0.5))
    _, clw = create_pdc_iosystem(ts, ctrl, disturbance=True)
    assert clw.input_labels == ['w_u'] and clw.output_labels == ['x1', 'x2', 'u']
    T = np.linspace(0, 5, 201)
    w = np.where(T < 1, 2.0, 0.0)
    kw = dict(rtol=1e-10, atol=1e-12, max_step=0.01)
    resp = control.input_output_response(clw, T, w, [0.0, 0.0], solve_ivp_kwargs=kw)
    rhs = _closed_loop_rhs(ts, ctrl)
    ref = scipy.integrate.solve_ivp(lambda t, x: rhs(t, x) + ts.B[0][:, 0] * np.interp(t, T, w),
                                    (0, 5), [0.0, 0.0], t_eval=T, **kw)
    np.testing.assert_allclose(resp.states, ref.y, atol=1e-7)
    np.testing.assert_allclose(resp.outputs[2], ctrl.control(ref.y.T)[:, 0], atol=1e-6)


def test_control_vectorised_and_scheduled():
    from auv_example.tracking import error_tssystem
    ts = error_tssystem(error_box={'re': (-0.5, 0.5), 'ue': (-0.5, 0.5),
                                   'psie': (-np.pi / 8, np.pi / 8)})
    ctrl = pdc(ts, DecayRate(0.05))
    assert ctrl.certificate.passed
    rng = np.random.default_rng(1)
    x = rng.uniform(-0.1, 0.1, (7, 6))
    s = np.column_stack([rng.uniform(5, 5.13, 7), rng.uniform(-0.26, 0.26, 7),
                         rng.uniform(-0.27, 0.28, 7)])
    u = ctrl.control(x, s)
    assert u.shape == (7, 2)
    np.testing.assert_allclose(u[3], ctrl.control(x[3], s[3]))
    w = ts.weights(x[3], s[3])
    np.testing.assert_allclose(u[3], -sum(w[k] * ctrl.gains[k] @ x[3] for k in range(32)))


def test_pairwise_drops_only_implied_pairs(pendulum):
    """Common B: T_km + T_mk = T_kk + T_mm, so pair LMIs are implied and dropped;
    different B_k: they are kept."""
    p = pendulum
    ts = tsfuzzy.tssys(p['A'], p['B'], p['states'], ['u'], p['domain'])
    crit = (DecayRate(0.3), GuaranteedCost(np.eye(2), np.eye(1), [0.5, 0.0]))
    single = pdc(ts, *crit, formulation='general')
    pair = pdc(ts, *crit, relaxation='pairwise')
    assert pair.solver_stats['n_lmis'] == single.solver_stats['n_lmis']
    assert pair.eta == pytest.approx(single.eta, rel=1e-6)
    tw = tanaka_wang(-5.0, 2.0)
    pair = pdc(tw, *crit, relaxation='pairwise')
    assert pair.solver_stats['n_lmis'] == pdc(tw, *crit, relaxation='tuan2001').solver_stats[
        'n_lmis'] - 1 == 2 + 1 + 2   # 2 diagonal + 1 pair (+X>0 +x0 LMI) vs 2 ordered pairs


def test_a_failed_solver_is_never_reported_infeasible():
    ts = tanaka_wang(-5.0, 2.0)
    with pytest.raises(CertificateError, match="could not decide feasibility"):
        pdc(ts, DecayRate(0.3), solver_settings={'max_iter': 2})


def test_phase_one_point_is_returned_when_the_optimisation_fails(monkeypatch):
    """If the optimising solves fail, the strictly feasible phase-I point is returned,
    certified, with a warning (the cost bound is then not optimal)."""
    from tsfuzzy import pipeline

    ts = tanaka_wang(-5.0, 2.0)
    crit = (DecayRate(0.3), GuaranteedCost(np.eye(2), np.eye(1), [0.5, 0.0]))
    best = pdc(ts, *crit)
    monkeypatch.setattr(pipeline.Run, 'optimise',
                        lambda self, scaled, solver=None: (None, _Failed(), None))
    with pytest.warns(UserWarning, match="strictly feasible point"):
        ctrl = pdc(ts, *crit)
    assert ctrl.solver_stats['status'] == 'certified_feasible_point'
    assert ctrl.certificate.passed and ctrl.certify().passed
    assert _pform_max_eig(ts, ctrl, 0.3, pairs=True) < 0
    assert ctrl.eta >= best.eta * (1 - 1e-9)


class _Failed:
    status = 'solver_error'
    z = None
    rays = ()


@pytest.fixture(scope="module")
def auv_small():
    from auv_example.tracking import error_tssystem
    return error_tssystem(error_box={'re': (-0.5, 0.5), 'ue': (-1.0, 1.0),
                                     'psie': (-np.pi / 8, np.pi / 8)})


@pytest.mark.parametrize("relaxation", sorted(RELAXATIONS))
@pytest.mark.parametrize("which", ["stability", "decay", "cost", "all"])
def test_every_criterion_and_relaxation_on_the_auv_model(auv_small, relaxation, which):
    ts = auv_small
    e0 = np.array([0.5, -0.5, 0.05, 0.1, 0.0, 0.0])
    Q, R = 0.1 * np.eye(6), 0.03 * np.eye(2)
    crit = {'stability': (Stability(),), 'decay': (DecayRate(0.05),),
            'cost': (GuaranteedCost(Q, R, e0),),
            'all': (DecayRate(0.05), GuaranteedCost(Q, R, e0),
                    InputBound([4.65, 3.1], e0, level=0.85))}[which]
    ctrl = pdc(ts, *crit, relaxation=relaxation)
    assert ctrl.certificate.passed
    alpha = 0.05 if which in ('decay', 'all') else 0.0
    # independent P-form check of the single-sum condition (exact for a common B)
    assert _pform_max_eig(ts, ctrl, alpha, pairs=False) < 0
    if which in ('cost', 'all'):
        assert ctrl.eta == pytest.approx(e0 @ ctrl.P @ e0)
    if which == 'all':
        assert ctrl.spectral_radius < 100          # the input bound keeps the gains moderate
        # the input bound, per channel, on the boundary of its level set, every rule gain
        level, mu = 0.85, np.array([4.65, 3.1])
        assert e0 @ ctrl.P @ e0 <= level * (1 + 1e-9)
        d = np.random.default_rng(0).normal(size=(4000, 6))
        x = d / np.sqrt(np.einsum('ni,ij,nj->n', d, ctrl.P, d))[:, None] * np.sqrt(level)
        assert np.all(np.abs(np.einsum('kij,nj->nki', ctrl.gains, x)).max(axis=(0, 1))
                      <= mu * (1 + 1e-6))


@pytest.mark.parametrize("solver", [None, "clarabel"])
def test_the_cost_bound_scales_with_the_weights(solver):
    """Theory: eta* is homogeneous of degree one in (Q, R) (P scales, the gains do not), so
    weights 1e3 times larger give 1e3 times the bound, whatever coordinates the solver
    needs (a first Clarabel optimum below the true one once left no margin to back off)."""
    from auv_example.tracking import PAPER_ENVELOPE, error_tssystem
    ts = error_tssystem(error_box={'re': (-1.5, 1.5), 'ue': (-1.0, 1.0),
                                   'psie': (-np.pi / 4, np.pi / 4)}, envelope=PAPER_ENVELOPE)
    e0 = np.array([1.0, 1.0, 0.1, 0.5, 0.0, 0.0])
    eta = [pdc(ts, DecayRate(0.05), GuaranteedCost(s * 0.1 * np.eye(6),
                                                    s * 0.03 * np.eye(2), e0),
               solver=solver).eta / s for s in (1.0, 1e3)]
    assert eta[1] == pytest.approx(eta[0], rel=1e-3)


def test_automatic_levels_give_a_working_input_bound_and_region(pendulum):
    """level='auto': the bound holds on the simulated trajectory from x0 and the
    certified region contains x0 (independent checks, not the solver's word)."""
    p = pendulum
    ts = tsfuzzy.tssys(p['A'], p['B'], p['states'], ['u'], p['domain'])
    x0, mu = np.array([0.5, 0.0]), 15.0
    cost = GuaranteedCost(np.eye(2), np.eye(1), x0)
    ctrl = pdc(ts, DecayRate(0.5), cost, tsfuzzy.InputBound(mu, x0, 'auto'))
    level = ctrl.criteria[-1].level
    assert isinstance(level, float) and ctrl.certificate.passed
    sol = scipy.integrate.solve_ivp(_closed_loop_rhs(ts, ctrl), (0, 10), x0, rtol=1e-9,
                                    atol=1e-12, max_step=0.01)
    assert np.max(np.abs(ctrl.control(sol.y.T))) <= mu
    region_ctrl = pdc(ts, DecayRate(0.5), cost, tsfuzzy.RegionContains(x0, 'auto'))
    assert tsfuzzy.certified_region(region_ctrl).contains(x0)
    with pytest.raises(ValueError, match="level must be a positive number or 'auto'"):
        tsfuzzy.InputBound(mu, x0, 'automatic')
