"""Premises the controller cannot measure: parameters known only by their range, and
polytopic uncertainty.  Checked against computations that do not go through tsfuzzy: the
symbolic plant evaluated with numpy at sampled states and parameters, and the textbook
LMI of robust quadratic stabilisation of a polytope solved with cvxpy."""

import control
import cvxpy as cp
import numpy as np
import pytest
import sympy as sp
from hypothesis import assume, given, settings
from hypothesis import strategies as st

import tsfuzzy
from tsfuzzy import DecayRate, Premise, TSSystem

x1, x2, m, k = sp.symbols('x1 x2 m k')
#: A pendulum-like plant with an uncertain mass m and stiffness k:
#: x1' = x2, x2' = (k/m) sin(x1) - (0.2/m) x2 + u/m.
A_SYM = sp.Matrix([[0, 1], [(k / m) * sp.sin(x1) / x1, -0.2 / m]])
B_SYM = sp.Matrix([[0], [1 / m]])
BOX = {x1: (-1.5, 1.5)}
RANGES = {m: (0.5, 2.0), k: (5.0, 15.0)}
ALPHA = 0.3


@pytest.fixture(scope="module")
def plant():
    return tsfuzzy.tssys(A_SYM, B_SYM, [x1, x2], ['u'], BOX, uncertain=RANGES)


@pytest.fixture(scope="module")
def robust(plant):
    return tsfuzzy.pdc(plant, DecayRate(ALPHA))


def _derivative_margin(ctrl, samples: int, seed: int, theta=None) -> np.ndarray:
    """``Vdot + 2 alpha V`` of the closed loop at sampled states and parameters, from the
    symbolic plant (not the TS model) and the controller's own output."""
    rng = np.random.default_rng(seed)
    f = sp.lambdify((x1, x2, m, k), list(A_SYM * sp.Matrix([x1, x2])), 'numpy')
    g = sp.lambdify((m,), list(B_SYM), 'numpy')
    out = []
    for _ in range(samples):
        x = np.array([rng.uniform(*BOX[x1]), rng.uniform(-3, 3)])
        mm, kk = theta if theta is not None else [rng.uniform(*RANGES[s]) for s in (m, k)]
        u = ctrl.control(x)
        xdot = np.array(f(*x, mm, kk), float) + np.array(g(mm), float) * u[0]
        V, P = x @ ctrl.P @ x, ctrl.P
        out.append((2 * x @ P @ xdot + 2 * ALPHA * V) / max(V, 1e-12))
    return np.array(out)


def test_an_uncertain_factor_gets_its_own_premise(plant):
    """k/m sin(x1)/x1 is written with a measured premise sin(x1)/x1 and an unmeasured k/m;
    the blended model is exact at every state and parameter value of the ranges."""
    names = {p.name: known for p, known in zip(plant.premises, plant.measured, strict=True)}
    assert names == {'sin(x1)/x1': True, 'k/m': False, '1/m': False}
    assert (plant.nrules, plant.ngains) == (8, 2)
    check = plant.check_exact(samples=400, seed=3)
    assert check.A < 1e-12 and check.B < 1e-12
    rng = np.random.default_rng(4)
    for _ in range(20):
        x = [rng.uniform(-1.5, 1.5), rng.uniform(-1, 1)]
        theta = {'m': rng.uniform(0.5, 2), 'k': rng.uniform(5, 15)}
        A, B = plant.blended(x, theta=theta)
        exact = np.array(A_SYM.subs({x1: x[0], m: theta['m'], k: theta['k']}), float)
        np.testing.assert_allclose(A, exact, atol=1e-12)
        np.testing.assert_allclose(B, [[0], [1 / theta['m']]], atol=1e-12)


def test_the_robust_design_holds_for_every_parameter_value(plant, robust):
    """One gain per measured rule; Vdot <= -2 alpha V at 3000 sampled states and parameter
    values, with the plant evaluated from its symbolic equations."""
    assert robust.certificate.passed and robust.gains.shape == (2, 1, 2)
    vertices = {c.name.split(':')[0] for c in robust.certificate.checks
                if c.name.startswith('vertex')}
    assert vertices == {f"vertex {v}" for v in range(4)}        # k/m and 1/m: 4 vertices
    assert np.max(_derivative_margin(robust, 3000, seed=5)) < 0


def test_a_nominal_design_fails_where_the_robust_one_holds(robust):
    """The design for the middle of the ranges violates its decay rate at an extreme
    parameter value; the robust design keeps it there."""
    nominal_ts = tsfuzzy.tssys(A_SYM.subs({m: 1.25, k: 10.0}), B_SYM.subs({m: 1.25}),
                               [x1, x2], ['u'], BOX)
    nominal = tsfuzzy.pdc(nominal_ts, DecayRate(ALPHA))
    extreme = (0.5, 15.0)
    assert np.max(_derivative_margin(nominal, 2000, seed=6, theta=extreme)) > 0
    assert np.max(_derivative_margin(robust, 2000, seed=6, theta=extreme)) < 0


def test_the_controller_needs_no_parameter_value(plant, robust):
    """u = -sum_i h_i F_i x with h the memberships of sin(x1)/x1 alone, computed here."""
    rng = np.random.default_rng(7)
    lo, hi = plant.premises[plant.measured.index(True)].bounds
    for _ in range(50):
        x = np.array([rng.uniform(-1.5, 1.5), rng.uniform(-2, 2)])
        z = np.sin(x[0]) / x[0]
        h = np.array([(hi - z) / (hi - lo), (z - lo) / (hi - lo)])
        np.testing.assert_allclose(robust.control(x), -np.tensordot(h, robust.gains, 1) @ x,
                                   rtol=1e-10, atol=1e-12)


@pytest.mark.parametrize('theta', [dict(m=0.5, k=15.0), dict(m=2.0, k=5.0), dict(m=2.0, k=15.0)])
def test_the_closed_loop_decays_at_the_certified_rate_at_extreme_parameters(plant, robust,
                                                                            theta):
    """Simulated with python-control, the model's parameters set through params=."""
    _, clsys = tsfuzzy.create_pdc_iosystem(plant, robust)
    T = np.linspace(0, 6, 301)
    resp = control.input_output_response(clsys, T, 0, [1.0, 0.0], params=theta,
                                         solve_ivp_kwargs=dict(rtol=1e-9, atol=1e-12))
    V = np.einsum('it,ij,jt->t', resp.states, robust.P, resp.states)
    assert np.all(np.abs(resp.states[0]) <= 1.5)
    assert np.all(V <= V[0] * np.exp(-2 * ALPHA * T) * (1 + 1e-6) + 1e-12)


@settings(max_examples=30, deadline=None)
@given(pattern=st.lists(st.booleans(), min_size=1, max_size=4), polytope=st.integers(1, 3),
       seed=st.integers(0, 2**31 - 1))
def test_measured_weights_are_the_rule_weights_summed_over_the_unmeasured(pattern, polytope,
                                                                           seed):
    """For any mix of measured and unmeasured premises and polytope vertices: the rule
    table is a bijection, and h_i = sum_v w_(i, v) at any parameter value."""
    rng = np.random.default_rng(seed)
    prem = [Premise(f"x{i}" if known else f"p{i}", bounds=(-1, 1))
            for i, known in enumerate(pattern)]
    params = {f"p{i}": (-1, 1) for i, known in enumerate(pattern) if not known}
    r, n = 2 ** len(pattern) * polytope, len(pattern)
    ts = TSSystem(-np.ones((r, n, n)), np.ones((n, 1)), prem, [f"x{i}" for i in range(n)],
                  ['u'], uncertain=params, polytope=polytope)
    assert sorted(ts.rule_table.ravel().tolist()) == list(range(r))
    assert ts.ngains == 2 ** sum(pattern)
    x = rng.uniform(-1, 1, len(pattern))
    theta = {p: rng.uniform(-1, 1) for p in params}
    if polytope > 1:
        theta['uncertain_weights'] = rng.dirichlet(np.ones(polytope))
    w = ts.weights(x, theta=theta)
    np.testing.assert_allclose(ts.measured_weights(x), w[ts.rule_table].sum(axis=1),
                               atol=1e-12)
    np.testing.assert_array_equal(ts.gain_rules[ts.rule_table],
                                  np.arange(ts.ngains)[:, None] + 0 * ts.rule_table)


def _robust_lmi_margin(A, B, alpha):
    """The largest t with A_v X + X A_v' - B_v Y - Y' B_v' + 2 alpha X <= -t I for every
    vertex v, I <= X <= 1e3 I (robust quadratic stabilisation, one gain)."""
    n, mm = A.shape[1], B.shape[2]
    X = cp.Variable((n, n), symmetric=True)
    Y = cp.Variable((mm, n))
    t = cp.Variable()
    cons = [X >> np.eye(n), X << 1e3 * np.eye(n)]
    for Av, Bv in zip(A, B, strict=True):
        M = Av @ X + X @ Av.T - Bv @ Y - Y.T @ Bv.T + 2 * alpha * X
        cons.append((M + M.T) / 2 << -t * np.eye(n))
    cp.Problem(cp.Maximize(t), cons).solve(solver='CLARABEL')
    return float(t.value)


@settings(max_examples=25, deadline=None)
@given(seed=st.integers(0, 2**31 - 1), spread=st.floats(0.2, 3.0))
def test_a_polytope_is_stabilised_exactly_when_the_robust_lmi_is_feasible(seed, spread):
    """from_vertices(..., uncertain=N) with no premise: pdc decides as the robust LMI of
    the polytope solved directly with cvxpy; a returned gain stabilises every vertex and
    random points of the polytope."""
    rng = np.random.default_rng(seed)
    A0 = rng.normal(size=(2, 2))
    A = A0 + spread * rng.normal(size=(3, 2, 2))
    B = np.array([[0.0], [1.0]]) + 0.3 * spread * rng.normal(size=(3, 2, 1))
    margin = _robust_lmi_margin(A, B, 0.1)
    assume(abs(margin) > 1e-3)
    ts = TSSystem.from_vertices(A, B, uncertain=3)
    assert ts.ngains == 1
    if margin > 0:
        ctrl = tsfuzzy.pdc(ts, DecayRate(0.1))
        assert ctrl.certificate.passed and ctrl.gains.shape == (1, 1, 2)
        for w in rng.dirichlet(np.ones(3), 50):
            Acl = np.tensordot(w, A, 1) - np.tensordot(w, B, 1) @ ctrl.gains[0]
            assert np.max(np.linalg.eigvals(Acl).real) < -0.1 + 1e-6
    else:
        with pytest.raises(tsfuzzy.InfeasibleError):
            tsfuzzy.pdc(ts, DecayRate(0.1))


def test_gains_on_measured_rules_with_a_polytope_around_each_rule():
    """Two measured rules, each with a two-vertex polytope: Vdot + 2 alpha V < 0 at random
    states and random points of every rule's polytope."""
    z = Premise('x0', bounds=(-1, 1))
    base = np.array([[[2.0, -10], [1, 0]], [[-1.0, -10], [1, 0]]])
    A = np.concatenate([base[:1], base[:1] + [[0.5, 0], [0, 0]],
                        base[1:], base[1:] + [[0.5, 0], [0, 0]]])
    B = np.array([[[1.0], [0]], [[0.7], [0]], [[3.0], [0]], [[2.5], [0]]])
    ts = TSSystem.from_vertices(A, B, [z], uncertain=2)
    ctrl = tsfuzzy.pdc(ts, DecayRate(0.2))
    assert ctrl.gains.shape == (2, 1, 2) and ctrl.certificate.passed
    rng = np.random.default_rng(8)
    for _ in range(500):
        x = rng.uniform(-1, 1, 2)
        h = ts.measured_weights(x)
        pw = rng.dirichlet(np.ones(2))
        Ax = sum(h[i] * pw[p] * A[2 * i + p] for i in range(2) for p in range(2))
        Bx = sum(h[i] * pw[p] * B[2 * i + p] for i in range(2) for p in range(2))
        Acl = Ax - Bx @ np.tensordot(h, ctrl.gains, 1)
        assert np.max(np.linalg.eigvalsh(Acl.T @ ctrl.P + ctrl.P @ Acl + 0.4 * ctrl.P)) < 0


def test_bad_uncertain_input_is_named(plant, robust):
    with pytest.raises(ValueError, match=r"uncertain parameter m: the range"):
        tsfuzzy.tssys(A_SYM, B_SYM, [x1, x2], ['u'], BOX, uncertain={m: (2, 1), k: (5, 15)})
    with pytest.raises(ValueError, match=r"bounded by both domain"):
        tsfuzzy.tssys(A_SYM, B_SYM, [x1, x2], ['u'], {**BOX, m: (0.1, 3)}, uncertain=RANGES)
    with pytest.raises(ValueError, match=r"\['q'\] are not uncertain parameters"):
        plant.weights([0.1, 0.0], theta={'q': 1.0})
    with pytest.raises(ValueError, match=r"uses \['k'\], which are neither states"):
        tsfuzzy.tssys(A_SYM, B_SYM, [x1, x2], ['u'], BOX, uncertain={m: (0.5, 2)})
    with pytest.raises(ValueError, match=r"premises the controller cannot measure"):
        tsfuzzy.pdc(plant, DecayRate(0.1), lyapunov=tsfuzzy.FuzzyLyapunov(1.0),
                    relaxation='pairwise')
    with pytest.raises(ValueError, match=r"gains \(one per measured rule\)"):
        tsfuzzy.certify(plant, robust.criteria, tsfuzzy.single, robust.P,
                        np.zeros((8, 1, 2)))
    with pytest.raises(ValueError, match=r"uncertain_weights must be 2"):
        TSSystem.from_vertices(-np.ones((2, 1, 1)), np.ones((1, 1)), uncertain=2).weights(
            [0.0], theta={'uncertain_weights': [1.0]})


def test_an_uncertain_model_and_its_controller_pickle(plant, robust):
    """Campaigns send controllers to worker processes."""
    import pickle
    ts2, ctrl2 = pickle.loads(pickle.dumps(plant)), pickle.loads(pickle.dumps(robust))
    assert dict(ts2.uncertain) == dict(plant.uncertain) and ts2.measured == plant.measured
    x = np.array([0.4, -0.3])
    np.testing.assert_allclose(ctrl2.control(x), robust.control(x), rtol=1e-12)
    assert ctrl2.certify().passed


def test_the_eigenvalue_figure_pairs_each_rule_with_its_measured_gain(plant, robust):
    """Every plant rule (measured x parameter vertex) closed with the gain of its measured
    rule: the plotted eigenvalues are those numpy gives for A_k - B_k F_gain_rules[k]."""
    import matplotlib
    matplotlib.use('Agg')
    fig = tsfuzzy.plot_eigenvalues(robust)
    pts = np.vstack([c.get_offsets() for c in fig.axes[0].collections])
    ts = robust.ts
    assert robust.gains.shape[0] < ts.nrules
    want = np.concatenate([np.linalg.eigvals(ts.A[k] - ts.B[k] @ robust.gains[ts.gain_rules[k]])
                           for k in range(ts.nrules)])
    np.testing.assert_allclose(np.sort_complex(pts[:, 0] + 1j * pts[:, 1]),
                               np.sort_complex(want), atol=1e-9)
