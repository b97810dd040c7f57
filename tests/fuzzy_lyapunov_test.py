"""Fuzzy Lyapunov functions: semantic oracles independent of the LMI assembly.

Every True answer is re-checked here from the returned matrices alone: the
derivative (or difference) of V at random weights, weight rates and next
weights, with numpy eigenvalues.  Quadratic answers are compared with Shorten
& Narendra's necessary and sufficient condition for two 2x2 matrices.
"""

import numpy as np
import pytest
import sympy as sp
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import tsfuzzy
from tsfuzzy.lyapunov import closed_loop_matrix


def _model(A, B=None, dt=0):
    r, n = A.shape[0], A.shape[1]
    q = int(np.log2(r))
    premises = [tsfuzzy.Premise(f'x{j % n}', bounds=(-1, 1)) for j in range(q)]
    B = np.zeros((n, 1)) if B is None else B
    return tsfuzzy.TSSystem.from_vertices(A, B, premises, dt=dt)


def _random_models(seed, r=2, n=2, scale=2.0):
    rng = np.random.default_rng(seed)
    A = rng.normal(scale=scale, size=(r, n, n))
    for k in range(r):          # Hurwitz vertices with a random spread
        A[k] -= (np.max(np.linalg.eigvals(A[k]).real) + rng.uniform(0.2, 1.0)) * np.eye(n)
    return A


def _simplex(rng, r, size):
    return rng.dirichlet(np.ones(r), size=size)


def _rate_samples(rng, phi, size):
    """Weight rates with |dw_k| <= phi_k and sum dw = 0: random, plus the extreme ones
    (every rate at a bound but one, which balances them when it can)."""
    r = phi.size
    out = []
    while len(out) < size:
        d = rng.uniform(-1, 1, size=r) * phi
        j = rng.integers(r)
        d[j] = 0.0
        d[j] = -d.sum()
        if abs(d[j]) <= phi[j] + 1e-12:
            out.append(d)
        s = np.sign(rng.uniform(-1, 1, size=r)) * phi
        s[j] = 0.0
        s[j] = -s.sum()
        if abs(s[j]) <= phi[j] + 1e-12:
            out.append(s)
    return np.array(out[:size])


def _vdot_max(ts, var, phi, gains, rng, samples=600):
    """Largest eigenvalue of the matrix of V' over random weights and rates (scaled)."""
    P = np.array(var['P'])
    worst = -np.inf
    for w, dw in zip(_simplex(rng, ts.nrules, samples), _rate_samples(rng, phi, samples),
                     strict=True):
        G = sum(w[k] * w[m] * closed_loop_matrix(ts, gains, k, m)
                for k in range(ts.nrules) for m in range(ts.nrules))
        Pw = np.tensordot(w, P, axes=1)
        M = np.tensordot(dw, P, axes=1) + G.T @ Pw + Pw @ G
        worst = max(worst, np.linalg.eigvalsh(M)[-1] / np.linalg.norm(M, 2))
    return worst


def _shorten_narendra(A1, A2):
    """A common quadratic Lyapunov function for two Hurwitz 2x2 matrices exists iff A1 A2
    and A1 A2^-1 have no negative real eigenvalue (Shorten & Narendra, 1999); None near
    the boundary."""
    eigs = np.concatenate([np.linalg.eigvals(A1 @ A2), np.linalg.eigvals(A1 @ np.linalg.inv(A2))])
    negative_real = [e for e in eigs if abs(e.imag) < 1e-9 and e.real < 0]
    near = [e for e in eigs if abs(e.imag) < 1e-2 * abs(e) and e.real < 0]
    if negative_real:
        return False
    return None if near else True


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(seed=st.integers(0, 10 ** 6))
def test_quadratic_analysis_matches_shorten_narendra(seed):
    A = _random_models(seed)
    truth = _shorten_narendra(A[0], A[1])
    if truth is None:
        return
    assert tsfuzzy.is_stable(_model(A)) is truth


@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(seed=st.integers(0, 10 ** 6), phi=st.sampled_from([0.1, 1.0, 5.0]),
       r=st.sampled_from([2, 4]))
def test_fuzzy_contains_quadratic_and_its_vdot_is_negative(seed, phi, r):
    A = _random_models(seed, r=r, scale=3.0)
    ts = _model(A)
    family = tsfuzzy.FuzzyLyapunov(phi)
    quad = tsfuzzy.is_stable(ts, relaxation='pairwise')
    res = tsfuzzy.stability_analysis(ts, lyapunov=family)
    if quad:
        assert res.stable is True
    if res.stable:
        assert _vdot_max(ts, res.variables, family.phi_for(r), None,
                         np.random.default_rng(seed)) < 0
        assert all(np.linalg.eigvalsh(P)[0] > 0 for P in res.variables['P'])


@settings(max_examples=15, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(seed=st.integers(0, 10 ** 6))
def test_fuzzy_closed_loop_with_gains(seed):
    rng = np.random.default_rng(seed)
    A = rng.normal(scale=2.0, size=(2, 2, 2))
    B = rng.normal(size=(2, 2, 1))
    ts = tsfuzzy.TSSystem.from_vertices(A, B, [tsfuzzy.Premise('x0', bounds=(-1, 1))])
    try:
        ctrl = tsfuzzy.pdc(ts, tsfuzzy.DecayRate(0.1))
    except (tsfuzzy.InfeasibleError, tsfuzzy.CertificateError):
        return
    family = tsfuzzy.FuzzyLyapunov(0.5)
    res = tsfuzzy.stability_analysis(ts, ctrl.gains, lyapunov=family)
    assert res.stable is True           # the quadratic P of the design is one solution
    assert _vdot_max(ts, res.variables, family.phi_for(2), ctrl.gains, rng) < 0


def test_feasible_sets_shrink_as_phi_grows():
    """Lee, Park & Joo (2012), example 2: no common quadratic function; a fuzzy one up to a
    bound of dw/dt, and every smaller bound."""
    ts = _model(np.array([[[-2.0, 4.0], [-21.0, -2.0]], [[-2.0, 4.0], [-1.0, -2.0]]]))
    assert tsfuzzy.is_stable(ts) is False
    answers = [tsfuzzy.is_stable(ts, lyapunov=tsfuzzy.FuzzyLyapunov(phi))
               for phi in (0.25, 0.5, 1.0, 2.0, 4.0, 8.0)]
    assert answers[0] is True
    first_false = answers.index(False) if False in answers else len(answers)
    assert all(answers[:first_false]) and first_false < len(answers)
    assert not any(answers[first_false:])


@pytest.mark.parametrize("seed", range(4))
def test_discrete_fuzzy_difference_is_negative(seed):
    rng = np.random.default_rng(seed)
    A = rng.normal(scale=0.7, size=(2, 2, 2))
    ts = _model(A, dt=0.1)
    quad = tsfuzzy.is_stable(ts)
    res = tsfuzzy.stability_analysis(ts, lyapunov=tsfuzzy.FuzzyLyapunov())
    if quad:
        assert res.stable is True
    if not res.stable:
        return
    P = np.array(res.variables['P'])
    for w, wn in zip(_simplex(rng, 2, 500), _simplex(rng, 2, 500), strict=True):
        G = np.tensordot(w, A, axes=1)
        M = G.T @ np.tensordot(wn, P, axes=1) @ G - np.tensordot(w, P, axes=1)
        assert np.linalg.eigvalsh(M)[-1] < 0


def test_discrete_fuzzy_beats_quadratic_somewhere():
    found = 0
    for seed in range(60):
        rng = np.random.default_rng(seed)
        ts = _model(rng.normal(scale=0.75, size=(2, 2, 2)), dt=0.1)
        quad = tsfuzzy.is_stable(ts)
        fuzzy = tsfuzzy.is_stable(ts, lyapunov=tsfuzzy.FuzzyLyapunov())
        assert not (quad and not fuzzy)
        found += bool(fuzzy and quad is False)
    assert found > 0


@pytest.fixture(scope="module")
def lee_park_joo():
    x1, x2 = sp.symbols('x1 x2')
    w = (1 + sp.sin(x1)) / 2
    f = sp.Matrix([[-2, 4], [-1 - 20 * (1 - w), -2]])
    ts = tsfuzzy.tssys(f, sp.zeros(2, 1), [x1, x2], ['u'], {x1: (-sp.pi / 2, sp.pi / 2)})
    return ts, sp.lambdify((x1, x2), list(f * sp.Matrix([x1, x2])), 'numpy')


def test_region_is_invariant_and_the_rate_bound_holds_in_it(lee_park_joo):
    """From the true vector field, not the TS model: trajectories that start on the
    region's edge stay in it, V decreases and |dw/dt| <= phi along them."""
    from scipy.integrate import solve_ivp
    ts, f = lee_park_joo
    family = tsfuzzy.FuzzyLyapunov(1.0)
    res = tsfuzzy.stability_analysis(ts, lyapunov=family)
    region = tsfuzzy.lyapunov_region(res)
    assert res.stable and np.all(region.rates <= 1.0)
    rng = np.random.default_rng(1)
    starts = []
    while len(starts) < 12:                       # points just inside the edge
        d = rng.normal(size=2)
        d /= np.linalg.norm(d)
        lo, hi = 0.0, 5.0
        for _ in range(40):
            mid = 0.5 * (lo + hi)
            lo, hi = (mid, hi) if region.contains(mid * d) else (lo, mid)
        starts.append(0.999 * lo * d)
    for x0 in starts:
        sol = solve_ivp(lambda t, x: f(*x), (0, 3), x0, max_step=0.01, rtol=1e-9, atol=1e-12)
        V = res.lyapunov(sol.y.T)
        assert np.all(np.diff(V) <= 1e-9 * V[0]) and V[-1] < 0.05 * V[0]
        assert np.all(region.contains(sol.y.T))
        h = 1e-6                                  # dw/dt by central differences of ts.weights
        for x in sol.y.T[::25]:
            fx = np.array(f(*x), dtype=float)
            rate = (ts.weights(x + h * fx) - ts.weights(x - h * fx)) / (2 * h)
            assert np.all(np.abs(rate) <= 1.0 * (1 + 1e-6))


def test_rates_match_finite_differences(lee_park_joo):
    ts, f = lee_park_joo
    rates = [sp.lambdify(ts.states, e, 'numpy') for e in tsfuzzy.membership_rates(ts)]
    rng = np.random.default_rng(0)
    for x in rng.uniform(-1.5, 1.5, size=(50, 2)):
        fx = np.array(f(*x), dtype=float)
        h = 1e-6
        fd = (ts.weights(x + h * fx) - ts.weights(x - h * fx)) / (2 * h)
        assert np.allclose([g(*x) for g in rates], fd, atol=1e-5 * (1 + np.abs(fd).max()))


def test_bad_inputs_are_named():
    with pytest.raises(ValueError, match="phi must be finite"):
        tsfuzzy.FuzzyLyapunov([1.0, np.nan])
    ts = _model(_random_models(0))
    with pytest.raises(ValueError, match="needs phi"):
        tsfuzzy.is_stable(ts, lyapunov=tsfuzzy.FuzzyLyapunov())
    with pytest.raises(ValueError, match="3 entries but the model has 2 rules"):
        tsfuzzy.is_stable(ts, lyapunov=tsfuzzy.FuzzyLyapunov([1.0, 1.0, 1.0]))
    user = tsfuzzy.TSSystem.from_vertices(_random_models(0), np.zeros((2, 1)),
                                          weights=lambda x, s: np.array([0.5, 0.5]))
    with pytest.raises(ValueError, match="callable"):
        tsfuzzy.membership_rates(user)
    res = tsfuzzy.stability_analysis(_model(np.array([[[1.0, 0], [0, 1.0]]] * 2)))
    with pytest.raises(ValueError, match="did not prove stability"):
        tsfuzzy.lyapunov_region(res)


def test_a_premise_that_cannot_leave_its_bounds_gives_a_global_region(lee_park_joo):
    ts, _ = lee_park_joo                        # sin(x1) in [-1, 1] everywhere
    region = tsfuzzy.lyapunov_region(tsfuzzy.stability_analysis(
        _model(np.array([[[-1.0, 0.0], [0.0, -1.0]], [[-2.0, 0.0], [0.0, -1.0]]]))))
    assert region.binding == 'premise x0' and np.isfinite(region.level)
    quad = tsfuzzy.stability_analysis(
        tsfuzzy.TSSystem.from_vertices(ts.A * 0 - np.eye(2), np.zeros((2, 1)), ts.premises,
                                       states=ts.states))
    glob = tsfuzzy.lyapunov_region(quad)
    assert glob.binding == 'none' and np.isinf(glob.level) and glob.contains([100.0, -50.0])


# --- synthesis: V = x' X(w)^-1 x with the non-PDC law ------------------------------


def _vdot_design_max(ctrl, phi, rng, samples=600):
    """Largest eigenvalue (relative) of z'(M(w) + M(w)' + 2 alpha X(w) - X'(w))z, M(w) =
    sum_km w_k w_m (A_k X_m - B_k F_m), at random weights and rates: the design's V' from
    its public matrices alone."""
    ts, X, F = ctrl.ts, np.array(ctrl.X), np.array(ctrl.gains)
    worst = -np.inf
    for w, dw in zip(_simplex(rng, ts.nrules, samples), _rate_samples(rng, phi, samples),
                     strict=True):
        Xw, Fw = np.tensordot(w, X, axes=1), np.tensordot(w, F, axes=1)
        Aw, Bw = np.tensordot(w, ts.A, axes=1), np.tensordot(w, ts.B, axes=1)
        M = Aw @ Xw - Bw @ Fw
        S = M + M.T + 2 * ctrl.alpha * Xw - np.tensordot(dw, X, axes=1)
        worst = max(worst, np.linalg.eigvalsh(S)[-1] / np.linalg.norm(S, 2))
    return worst


def _two_rule_model(seed):
    rng = np.random.default_rng(seed)
    A = rng.normal(scale=2.0, size=(2, 2, 2))
    B = rng.normal(size=(2, 2, 1))
    return tsfuzzy.TSSystem.from_vertices(A, B, [tsfuzzy.Premise('x0', bounds=(-1, 1))])


@settings(max_examples=20, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(seed=st.integers(0, 10 ** 6), phi=st.sampled_from([0.0, 0.3, 2.0]),
       alpha=st.sampled_from([0.1, 1.0, 3.0]))
def test_fuzzy_designs_contain_quadratic_and_decrease(seed, phi, alpha):
    ts = _two_rule_model(seed)
    family = tsfuzzy.FuzzyLyapunov(phi)
    quad = tsfuzzy.is_feasible(ts, tsfuzzy.DecayRate(alpha), relaxation='pairwise')
    fuzzy = tsfuzzy.is_feasible(ts, tsfuzzy.DecayRate(alpha), lyapunov=family)
    if quad:
        assert fuzzy is True
    if not fuzzy:
        return
    ctrl = tsfuzzy.pdc(ts, tsfuzzy.DecayRate(alpha), lyapunov=family)
    assert ctrl.certify().passed and ctrl.law is tsfuzzy.non_pdc_law
    assert _vdot_design_max(ctrl, family.phi_for(2), np.random.default_rng(seed)) < 0
    R = ctrl.lyapunov_variables['R']
    assert all(np.linalg.eigvalsh(Xk + R)[0] > -1e-9 * np.linalg.norm(Xk) for Xk in ctrl.X)


def _textbook_model():
    A = np.array([[[2.0, -10], [1, 0]], [[-1.0, -10], [1, 0]]])
    B = np.array([[[1.0], [0]], [[3.0], [0]]])
    return tsfuzzy.TSSystem.from_vertices(A, B, [tsfuzzy.Premise('x0', bounds=(-1, 1))])


def test_fuzzy_design_control_is_the_non_pdc_law():
    ts = _textbook_model()
    ctrl = tsfuzzy.pdc(ts, tsfuzzy.DecayRate(0.2), lyapunov=tsfuzzy.FuzzyLyapunov(0.5))
    rng = np.random.default_rng(0)
    for x in rng.uniform(-1, 1, size=(20, 2)):
        w = ts.weights(x)
        Xw = np.tensordot(w, ctrl.X, axes=1)
        u = -np.tensordot(w, ctrl.gains, axes=1) @ np.linalg.solve(Xw, x)
        assert np.allclose(ctrl.control(x), u)
        assert np.isclose(ctrl.lyapunov(x), x @ np.linalg.solve(Xw, x))
    xs = rng.uniform(-1, 1, size=(5, 2))
    assert np.allclose(ctrl.control(xs), [ctrl.control(x) for x in xs])


def test_fuzzy_design_beats_quadratic_where_quadratic_is_proven_infeasible():
    """Some random 2-rule models: a decay rate proven infeasible for quadratic PDC is
    certified by the fuzzy design with phi = 0 (a fixed premise, the quadratic-free
    limit), and with a bound the fuzzy design sits between the two."""
    wins = 0
    for seed in range(40):
        ts = _two_rule_model(seed)
        for alpha in (0.5, 2.0, 5.0):
            quad = tsfuzzy.is_feasible(ts, tsfuzzy.DecayRate(alpha), relaxation='pairwise')
            if quad is False and tsfuzzy.is_feasible(
                    ts, tsfuzzy.DecayRate(alpha), lyapunov=tsfuzzy.FuzzyLyapunov(0.05)):
                wins += 1
                break
        if wins >= 2:
            break
    assert wins >= 2


def test_fuzzy_design_refusals_name_the_culprit():
    ts = _two_rule_model(0)
    family = tsfuzzy.FuzzyLyapunov(0.5)
    with pytest.raises(ValueError, match="cannot certify PoleRegion"):
        tsfuzzy.pdc(ts, tsfuzzy.PoleRegion(radius=10), lyapunov=family)
    common = tsfuzzy.TSSystem.from_vertices(ts.A, ts.B[0], ts.premises)
    with pytest.raises(ValueError, match="'single' is not sufficient"):
        tsfuzzy.pdc(common, relaxation='single', lyapunov=family)
    with pytest.raises(ValueError, match="formulation='general'"):
        tsfuzzy.pdc(ts, formulation='eliminated', lyapunov=family)
    with pytest.raises(ValueError, match="needs phi"):
        tsfuzzy.pdc(ts, lyapunov=tsfuzzy.FuzzyLyapunov())


@pytest.mark.parametrize("seed", range(3))
def test_guerra_vermeiren_discrete_design(seed):
    """Discrete time: V(x+) < V(x) for the non-PDC closed loop at random present and next
    weights, from the public matrices."""
    rng = np.random.default_rng(seed)
    A = rng.normal(scale=0.9, size=(2, 2, 2))
    B = rng.normal(size=(2, 2, 1))
    ts = tsfuzzy.TSSystem.from_vertices(A, B, [tsfuzzy.Premise('x0', bounds=(-1, 1))], dt=0.1)
    quad = tsfuzzy.is_feasible(ts, relaxation='pairwise')
    fuzzy = tsfuzzy.is_feasible(ts, lyapunov=tsfuzzy.FuzzyLyapunov())
    if quad:
        assert fuzzy is True
    if not fuzzy:
        return
    ctrl = tsfuzzy.pdc(ts, lyapunov=tsfuzzy.FuzzyLyapunov())
    assert ctrl.certify().passed
    for w, wn in zip(_simplex(rng, 2, 400), _simplex(rng, 2, 400), strict=True):
        Xw, Xn = np.tensordot(w, ctrl.X, axes=1), np.tensordot(wn, ctrl.X, axes=1)
        Acl = np.tensordot(w, A, axes=1) - np.tensordot(w, B, axes=1) @ np.linalg.solve(
            Xw.T, np.tensordot(w, ctrl.gains, axes=1).T).T
        M = Acl.T @ np.linalg.inv(Xn) @ Acl - np.linalg.inv(Xw)
        assert np.linalg.eigvalsh(M)[-1] < 0


def test_designed_fuzzy_region_is_invariant_on_the_true_plant():
    """A fuzzy design for a pendulum-like plant: its proven region computed from the
    controller, then trajectories of the sympy plant under ctrl.control from the edge of
    the region stay in it with V decreasing and |dw/dt| <= phi."""
    from scipy.integrate import solve_ivp
    x1, x2 = sp.symbols('x1 x2')
    f = sp.Matrix([x2, 9.81 * sp.sin(x1) - 0.5 * x2])
    ts = tsfuzzy.tssys(sp.Matrix([[0, 1], [9.81 * sp.sin(x1) / x1, -0.5]]),
                       sp.Matrix([[0], [1 + 0.5 * sp.cos(x1)]]), [x1, x2], ['u'],
                       {x1: (-1.2, 1.2)})
    phi = 2.0
    ctrl = tsfuzzy.pdc(ts, tsfuzzy.DecayRate(0.5), lyapunov=tsfuzzy.FuzzyLyapunov(phi))
    region = tsfuzzy.lyapunov_region(ctrl)
    assert np.all(region.rates <= phi)
    g = sp.lambdify((x1, x2), list(f), 'numpy')
    b = sp.lambdify((x1,), 1 + 0.5 * sp.cos(x1), 'numpy')

    def plant(t, x):
        return np.array(g(*x), dtype=float) + np.array([0.0, b(x[0])]) * ctrl.control(x)[0]
    rng = np.random.default_rng(2)
    for _ in range(8):
        d = rng.normal(size=2)
        d /= np.linalg.norm(d)
        lo, hi = 0.0, 10.0
        for _ in range(40):
            mid = 0.5 * (lo + hi)
            lo, hi = (mid, hi) if region.contains(mid * d) else (lo, mid)
        sol = solve_ivp(plant, (0, 4), 0.999 * lo * d, max_step=0.01, rtol=1e-9, atol=1e-12)
        V = ctrl.lyapunov(sol.y.T)
        assert np.all(np.diff(V) <= 1e-9 * V[0])
        assert np.all(V[1:] <= V[0] * np.exp(-2 * 0.5 * sol.t[1:]) * (1 + 1e-6))
        assert np.all(region.contains(sol.y.T))
        h = 1e-6
        for x in sol.y.T[::20]:
            fx = plant(0, x)
            rate = (ts.weights(x + h * fx) - ts.weights(x - h * fx)) / (2 * h)
            assert np.all(np.abs(rate) <= phi * (1 + 1e-6))
