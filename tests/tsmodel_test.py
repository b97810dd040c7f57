"""Tests of TSSystem: exactness, weights, errors, python-control integration."""

import control
import numpy as np
import pytest
import scipy.integrate
import sympy as sp
from hypothesis import given, settings
from hypothesis import strategies as st

import tsfuzzy
from auv_example.tracking import (
    ERROR_STATES,
    PAPER_ENVELOPE,
    PAPER_ERROR_BOX,
    SCHEDULING,
    error_model,
    error_tssystem,
    paper_premises,
)
from tsfuzzy import Premise, TSSystem, numeric_function, rule_ends, tssys


@pytest.fixture(scope="module")
def auv_ts():
    return error_tssystem()


@pytest.fixture(scope="module")
def pend_ts(pendulum):
    p = pendulum
    return tssys(p['A'], p['B'], p['states'], ['u'], p['domain'])


def test_pendulum_premise_and_vertices(pend_ts):
    assert pend_ts.nrules == 2
    lo, hi = pend_ts.premises[0].bounds
    assert lo == pytest.approx(2 / np.pi, abs=1e-9) and hi == pytest.approx(1.0, abs=1e-9)
    # rule 0 takes the lower bound: A[1, 0] = 9.81 * lo
    assert pend_ts.A[0, 1, 0] == pytest.approx(9.81 * lo)
    assert pend_ts.A[1, 1, 0] == pytest.approx(9.81 * hi)
    assert pend_ts.check_exact().A < 1e-9


def _random_points(ts, rng, npts):
    box = {str(k): v for k, v in ts.domain.items()}
    pts = []
    for sym in ts.states + ts.scheduling:
        lo, hi = box.get(str(sym), (-3.0, 3.0))
        pts.append(rng.uniform(lo, hi, npts))
    pts = np.array(pts).T
    n = len(ts.states)
    return pts[:, :n], pts[:, n:]


@settings(max_examples=20, deadline=None)
@given(seed=st.integers(0, 2**31 - 1))
def test_auv_blend_equals_symbolic_model(auv_ts, seed):
    """Independent check: lambdify F directly and compare with sum_k w_k A_k."""
    x, s = _random_points(auv_ts, np.random.default_rng(seed), 50)
    F, _ = error_model()
    args = list(ERROR_STATES) + list(SCHEDULING)
    f = sp.lambdify(args, F, 'numpy')
    A_ts, _ = auv_ts.blended(x, s)
    for i in range(x.shape[0]):
        exact = np.array(f(*x[i], *s[i]), dtype=float)
        np.testing.assert_allclose(A_ts[i], exact, rtol=1e-10, atol=1e-10)


def test_auv_detects_the_papers_five_premises(auv_ts):
    assert auv_ts.nrules == 32 and len(auv_ts.premises) == 5 and auv_ts.common_B
    args = list(ERROR_STATES) + list(SCHEDULING)
    rng = np.random.default_rng(3)
    x, s = _random_points(auv_ts, rng, 200)
    x[:, 2] = rng.uniform(-np.pi / 4, np.pi / 4, 200)
    pts = np.hstack([x, s])
    found = auv_ts.premise_values(x, s)
    matched = set()
    for expr in paper_premises():
        ref = numeric_function(expr, args)(*pts.T)
        for j in range(5):
            ratio = found[:, j] / ref
            if np.allclose(ratio, ratio[0], rtol=1e-9):
                matched.add(j)
                break
        else:
            pytest.fail(f"no detected premise is a constant multiple of {expr}")
    assert matched == set(range(5))


def test_auv_explicit_premises_give_same_vertices(auv_ts):
    ts2 = error_tssystem(premises=paper_premises())
    # same premises up to order: compare the sets of vertex matrices
    key = lambda M: tuple(np.round(M, 9).ravel())  # noqa: E731
    assert sorted(map(key, ts2.A)) == sorted(map(key, auv_ts.A))
    assert ts2.check_exact(samples=300).A < 1e-9


@settings(max_examples=30, deadline=None)
@given(seed=st.integers(0, 2**31 - 1))
def test_weights_convex(auv_ts, seed):
    x, s = _random_points(auv_ts, np.random.default_rng(seed), 20)
    x *= 1.5   # partly outside the box: memberships saturate, weights stay convex
    w = auv_ts.weights(x, s)
    assert w.shape == (20, 32)
    assert np.all(w >= 0)
    np.testing.assert_allclose(w.sum(axis=1), 1.0, rtol=1e-12)
    # one point at a time (the simulation's path, in plain floats) gives the same rows
    for i in range(20):
        np.testing.assert_allclose(auv_ts.weights(x[i], s[i]), w[i], rtol=0, atol=1e-15)


def test_rule_order_documented():
    ends = rule_ends(3)
    assert ends[0].tolist() == [0, 0, 0] and ends[-1].tolist() == [1, 1, 1]
    assert ends[1].tolist() == [0, 0, 1]   # premise 0 is the most significant bit


def test_mixed_model_trig_rational_polynomial_with_scheduling():
    x1, x2, x3, s = sp.symbols('x1 x2 x3 s')
    A = sp.Matrix([[-1, sp.sin(x1) / x1, 0],
                   [x2 ** 2 - 1, -2, 1 / (1 + x3 ** 2)],
                   [0, s * sp.cos(x1), -3 - s]])
    B = sp.Matrix([[0], [1 + x2 ** 2 / 4], [1]])
    dom = {x1: (-2, 2), x2: (-1, 1.5), x3: (-1, 1), s: (0.5, 2)}
    ts = tssys(A, B, [x1, x2, x3], ['u'], dom, scheduling=[s])
    # sin(x1)/x1, x2^2 (from the A entry and from B: same up to factor), 1/(1+x3^2),
    # s*cos(x1), s
    assert len(ts.premises) == 5 and not ts.common_B
    chk = ts.check_exact(samples=2000)
    assert chk.A < 1e-9 and chk.B < 1e-9
    models = ts.local_models()
    assert len(models) == 32 and all(isinstance(m, control.StateSpace) for m in models)
    assert models[0].state_labels == ['x1', 'x2', 'x3'] and models[0].input_labels == ['u']
    np.testing.assert_array_equal(models[5].A, ts.A[5])
    assert "32 rules" in repr(ts)


def test_shape_and_symbol_errors(pendulum):
    p = pendulum
    x1, x2 = p['states']
    with pytest.raises(ValueError, match=r"A must be 2 x 2"):
        tssys(p['A'][:, :1], p['B'], p['states'], ['u'], p['domain'])
    with pytest.raises(ValueError, match=r"B must be 2 x 2"):
        tssys(p['A'], p['B'], p['states'], ['u', 'w'], p['domain'])
    with pytest.raises(ValueError, match="symbol 'x1'.*missing from the domain"):
        tssys(p['A'], p['B'], p['states'], ['u'], {x2: (-1, 1)})
    k = sp.Symbol('k')
    with pytest.raises(ValueError, match=r"A\[1,0\].*\['k'\].*neither"):
        tssys(p['A'] + sp.Matrix([[0, 0], [k, 0]]), p['B'], p['states'], ['u'], p['domain'])
    with pytest.raises(ValueError, match=r"unbounded.*x1=0"):
        tssys(sp.Matrix([[0, 1], [1 / x1, 0]]), p['B'], p['states'], ['u'], {x1: (-1, 1)})


def test_non_affine_entry_for_given_premises(pendulum):
    p = pendulum
    x1 = p['states'][0]
    with pytest.raises(ValueError, match=r"A\[1,0\].*not an affine function"):
        tssys(p['A'], p['B'], p['states'], ['u'], p['domain'], premises=[sp.cos(x1)])


def test_from_vertices_and_errors():
    z = Premise('x0', bounds=(-1, 1))
    A = np.array([[[-1.0, 0], [1, -2]], [[-1.0, 1], [0, -2]]])
    ts = TSSystem.from_vertices(A, np.array([[0.0], [1]]), [z])
    assert ts.B.shape == (2, 2, 1) and ts.common_B
    with pytest.raises(ValueError, match=r"A must have shape \(r, n, n\) = \(4"):
        TSSystem.from_vertices(A, np.array([[0.0], [1]]), [z, Premise('x1', bounds=(0, 1))])
    with pytest.raises(ValueError, match="no symbolic model"):
        ts.check_exact()
    with pytest.raises(ValueError, match="neither states"):
        TSSystem.from_vertices(A, np.array([[0.0], [1]]), [Premise('q', bounds=(0, 1))])


def test_scheduling_required(auv_ts):
    with pytest.raises(ValueError, match="scheduling signals.*required"):
        auv_ts.weights(np.zeros(6))
    with pytest.raises(ValueError, match="x must have 6 entries"):
        auv_ts.weights(np.zeros(5), np.zeros(3))


def test_simulation_matches_nonlinear_model(pendulum):
    """input_output_response on the TSSystem equals solve_ivp of the sympy model."""
    p = dict(pendulum)
    p['A'] = p['A'].subs(9.81, -9.81)       # the hanging (stable) pendulum
    pend_ts = tssys(p['A'], p['B'], p['states'], ['u'], p['domain'])
    f = sp.lambdify([p['states']], p['A'] * sp.Matrix(p['states']), 'numpy')
    timepts = np.linspace(0, 3, 301)
    u = lambda t: 0.3 * np.sin(2 * t)  # noqa: E731

    def rhs(t, x):
        xdot = np.array(f(x), dtype=float).ravel() + np.array([0.0, u(t)])
        return xdot

    x0 = [0.8, -0.2]
    ref = scipy.integrate.solve_ivp(rhs, (0, 3), x0, t_eval=timepts, rtol=1e-10, atol=1e-12)
    resp = control.input_output_response(pend_ts, timepts, u(timepts), x0,
                                         solve_ivp_kwargs=dict(rtol=1e-10, atol=1e-12))
    assert np.max(np.abs(ref.y[0])) < np.pi / 2   # stayed inside the validity box
    # the input is interpolated linearly between time points by python-control
    np.testing.assert_allclose(resp.states, ref.y, atol=2e-5)


def test_auv_error_box_and_envelope_bounds(auv_ts):
    by = {str(p.expr): p.bounds for p in auv_ts.premises}
    lo, hi = by['r_d']
    assert lo <= PAPER_ENVELOPE['r_d'][0] and hi >= PAPER_ENVELOPE['r_d'][1]
    assert hi - PAPER_ENVELOPE['r_d'][1] < 1e-8
    lo, hi = by['u_d + ue']
    assert lo == pytest.approx(PAPER_ENVELOPE['u_d'][0] + PAPER_ERROR_BOX['ue'][0], abs=1e-8)


def test_public_names_exported():
    for name in tsfuzzy.__all__:
        assert getattr(tsfuzzy, name).__doc__, f"{name} has no docstring"


@pytest.mark.parametrize("scale", [0.5, 1.0])
def test_premises_kept_per_model_give_the_same_model_as_a_fresh_detection(scale):
    """The symbolic premise detection is kept per sympy matrix (a box search builds it
    once); a model built from the kept detection on another domain equals one built
    with nothing kept, and changing a returned model leaves the kept one intact."""
    from tsfuzzy import sector
    x1, x2, s = sp.symbols('x1 x2 s')
    A = sp.Matrix([[-1, sp.sin(x1) / x1], [x2 ** 2 - 1, -2 - s * sp.cos(x1)]])
    B = sp.Matrix([[0], [1 + x2 ** 2 / 4]])
    dom = {x1: (-2 * scale, 2 * scale), x2: (-scale, 1.5 * scale), s: (0.5, 2)}
    tssys(A, B, [x1, x2], ['u'], {x1: (-1, 1), x2: (-1, 1), s: (0.5, 2)}, scheduling=[s])
    cores, const, coef, _ = sector._detect_premises(A.row_join(B))
    const[...], coef[...] = np.nan, np.nan
    cores.clear()
    kept = tssys(A, B, [x1, x2], ['u'], dom, scheduling=[s])
    sector._detect_cached.cache_clear()
    fresh = tssys(A, B, [x1, x2], ['u'], dom, scheduling=[s])
    assert [str(p.expr) for p in kept.premises] == [str(p.expr) for p in fresh.premises]
    np.testing.assert_array_equal(kept.A, fresh.A)
    np.testing.assert_array_equal(kept.B, fresh.B)
    assert [p.bounds for p in kept.premises] == [p.bounds for p in fresh.premises]
