"""Tests of the analysis tools: certified region, feasibility envelope, validity."""

import warnings

import numpy as np
import pytest
import scipy.integrate
import sympy as sp
from hypothesis import given, settings
from hypothesis import strategies as st

import tsfuzzy
from tsfuzzy import (
    DecayRate,
    GuaranteedCost,
    certified_region,
    feasibility_envelope,
    pdc,
    validity_report,
)

x1, x2, x3 = sp.symbols('x1 x2 x3')


@pytest.fixture(scope="module")
def design():
    """3 states, two of them bounded (x1 non-symmetric), nonlinear in x1 and x2."""
    A = sp.Matrix([[0, 1, 0], [9.81 * sp.sin(x1) / x1, -0.5, x2 ** 2], [0, 0, -1 - x1 ** 2]])
    B = sp.Matrix([[0, 0], [1, 0], [0, 1]])
    box = {x1: (-0.8, 1.2), x2: (-2.0, 1.5)}
    ts = tsfuzzy.tssys(A, B, [x1, x2, x3], ['u1', 'u2'], box)
    ctrl = pdc(ts, DecayRate(0.3))
    return ts, ctrl, {'x1': (-0.8, 1.2), 'x2': (-2.0, 1.5)}, (A, B)


def test_region_inside_box_and_maximal(design):
    ts, ctrl, box, _ = design
    region = certified_region(ctrl)
    assert region.binding in ('x1', 'x2') and set(region.limits) == {'x1', 'x2'}
    # boundary points of the ellipsoid x'Px = c, sampled on many directions
    rng = np.random.default_rng(0)
    d = rng.normal(size=(20000, 3))
    pts = d * np.sqrt(region.level / np.einsum('ni,ij,nj->n', d, ctrl.P, d))[:, None]
    for i, name in enumerate(('x1', 'x2')):
        lo, hi = box[name]
        assert np.all(pts[:, i] >= lo - 1e-9) and np.all(pts[:, i] <= hi + 1e-9)
    # maximal: the extreme point along the binding axis reaches the face exactly, so a
    # level 1% larger leaves the box
    i = ('x1', 'x2').index(region.binding)
    Xinv = np.linalg.inv(ctrl.P)
    for c in (region.level, 1.01 * region.level):
        xstar = Xinv[:, i] * np.sqrt(c / Xinv[i, i])
        assert xstar @ ctrl.P @ xstar == pytest.approx(c)
        lo, hi = box[region.binding]
        reach = abs(xstar[i])
        if c == region.level:
            assert reach == pytest.approx(min(-lo, hi))
        else:
            assert reach > min(-lo, hi)
    assert region.contains(np.zeros(3)) and not region.contains(pts[0] * 1.01)
    np.testing.assert_allclose(region.semi_axes ** 2 * np.linalg.eigvalsh(ctrl.P),
                               region.level)


@settings(max_examples=6, deadline=None)
@given(seed=st.integers(0, 2**31 - 1))
def test_trajectories_from_region_stay_and_decay_on_nonlinear_plant(design, seed):
    ts, ctrl, box, (A, B) = design
    region = certified_region(ctrl)
    f = sp.lambdify([(x1, x2, x3)], A * sp.Matrix([x1, x2, x3]), 'numpy')
    Bn = np.array(B, dtype=float)
    rng = np.random.default_rng(seed)
    d = rng.normal(size=3)
    x0 = d * np.sqrt(0.95 * region.level / (d @ ctrl.P @ d))

    def rhs(t, x):
        return np.array(f(x), dtype=float).ravel() + Bn @ ctrl.control(x)

    t = np.linspace(0, 8, 161)
    sol = scipy.integrate.solve_ivp(rhs, (0, 8), x0, t_eval=t, rtol=1e-9, atol=1e-12)
    rep = validity_report(ctrl, t, sol.y.T)
    assert rep.left_box_at is None and rep.left_region_at is None
    assert rep.max_premise_use <= 1 + 1e-9
    assert rep.decay_respected
    assert rep.lyapunov[-1] < rep.lyapunov[0] * np.exp(-2 * 0.3 * 8) * 1.001


def test_validity_report_detects_exit(design):
    ts, ctrl, box, _ = design
    t = np.linspace(0, 1, 11)
    x = np.zeros((11, 3))
    x[6:, 0] = 1.5                      # leaves x1 <= 1.2 at t = 0.6
    rep = validity_report(ctrl, t, x)
    assert rep.left_box_at == pytest.approx(0.6)
    assert rep.left_region_at == pytest.approx(0.6)
    assert rep.max_premise_use > 1


def test_pdc_warns_for_initial_state_outside_region(design):
    ts = design[0]
    with pytest.warns(UserWarning, match="outside the certified region"):
        pdc(ts, GuaranteedCost(np.eye(3), np.eye(2), [1.1, 0.0, 0.0]))
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        pdc(ts, GuaranteedCost(np.eye(3), np.eye(2), [0.01, 0.0, 0.0]))


def _pend(c):
    x = sp.Symbol('x')
    return tsfuzzy.tssys(sp.Matrix([[1 + x ** 2]]), sp.Matrix([[sp.cos(x)]]), [x], ['u'],
                         {x: (-3 * c, 3 * c)})


def _feasible(c):
    try:
        pdc(_pend(c), tsfuzzy.Stability())
        return True
    except (tsfuzzy.InfeasibleError, tsfuzzy.CertificateError):
        return False


def test_envelope_agrees_with_direct_checks():
    env = feasibility_envelope(_pend, [tsfuzzy.Stability()], (0.0, 1.0), tol=1e-3)
    assert env.infeasible_above - env.scale <= 1e-3
    assert _feasible(env.scale) and not _feasible(env.infeasible_above)
    assert _feasible(0.9 * env.scale) and not _feasible(1.1 * env.infeasible_above)
    # theory: infeasible once cos(3c) <= 0, i.e. c >= pi/6
    assert env.scale <= np.pi / 6 <= env.infeasible_above + 1e-3


def test_envelope_per_dimension():
    x, y = sp.symbols('x y')

    def build(c, dim=None):
        cx = c if dim in (None, 'x') else 1.0
        cy = c if dim in (None, 'y') else 0.1
        A = sp.Matrix([[1 + x ** 2, 0], [0, -1 + y]])
        return tsfuzzy.tssys(A, sp.Matrix([[sp.cos(x)], [0]]), [x, y], ['u'],
                             {x: (-1.4 * cx, 1.4 * cx), y: (-2 * cy, 2 * cy)})

    env = feasibility_envelope(build, [tsfuzzy.Stability()], (0.1, 1.0), tol=1e-2,
                               dimensions=['x', 'y'])
    # y must stay below 1 (scale 0.5), x below pi/2 (scale 1.12 > 1: feasible at 1)
    assert env.per_dimension['x'].scale == 1.0
    assert env.per_dimension['y'].scale == pytest.approx(0.5, abs=1.1e-2)
    assert env.scale <= env.per_dimension['y'].scale + 1e-2


def test_region_contains_by_design(design):
    ts = design[0]
    x0 = np.array([0.6, 0.0, 0.0])            # outside the region of the plain design
    crit = GuaranteedCost(np.eye(3), np.eye(2), x0)
    with pytest.warns(UserWarning, match="outside the certified region"):
        plain = pdc(ts, crit)
    assert not certified_region(plain).contains(x0)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        ctrl = pdc(ts, crit, tsfuzzy.RegionContains(x0, level=2 * plain.eta))
    assert certified_region(ctrl).contains(x0)
    assert ctrl.eta >= plain.eta * (1 - 1e-6)          # the price of the larger region
    with pytest.raises(ValueError, match="x0 must have 3 entries"):
        pdc(ts, tsfuzzy.RegionContains([1.0, 0.0]))


def test_region_extents_and_short_reprs():
    """Per-state extents are the ellipsoid's bounding box (checked by sampling its
    boundary); reprs stay short; one x0 shared by two criteria is one initial state."""
    z = tsfuzzy.Premise('x0', bounds=(-1, 1))
    A = np.array([[[2.0, -10], [1, 0]], [[-1.0, -10], [1, 0]]])
    ts = tsfuzzy.TSSystem.from_vertices(A, np.array([[1.0], [0]]), [z])
    ctrl = tsfuzzy.pdc(ts, tsfuzzy.DecayRate(0.2))
    region = tsfuzzy.certified_region(ctrl, box={'x0': (-1, 1), 'x1': (-1, 1)})
    L = np.linalg.cholesky(np.linalg.inv(ctrl.P) * region.level)
    theta = np.linspace(0, 2 * np.pi, 20001)
    boundary = (L @ np.vstack([np.cos(theta), np.sin(theta)])).T
    np.testing.assert_allclose(np.abs(boundary).max(axis=0), region.extents, rtol=1e-6)
    assert "per-state extents" in repr(region)
    t = np.linspace(0, 2, 401)
    report = tsfuzzy.validity_report(ctrl, t, np.outer(np.exp(-t), [0.3, 0.0]))
    assert len(repr(report)) < 200
    x1, x2 = sp.symbols('x1 x2')
    pend = tsfuzzy.tssys(sp.Matrix([[0, 1], [9.81 * sp.sin(x1) / x1, -0.5]]),
                         sp.Matrix([[0], [1]]), [x1, x2], ['u'], {x1: (-1, 1)})
    x0 = [0.95, 0.0]
    with pytest.warns(UserWarning, match=r"^1 initial state\(s\)"):
        tsfuzzy.pdc(pend, tsfuzzy.GuaranteedCost(np.eye(2), np.eye(1), x0),
                    tsfuzzy.InputBound(1e4, x0, level=1e3))


def test_bounds_on_states_no_premise_depends_on_do_not_limit_the_region(pendulum):
    """A bound the user puts on x2 (no premise depends on it) is not part of the validity
    box: the region is the same as without it, and trajectories from its boundary keep
    the premise's state in its box (simulated on the TS model)."""
    p = pendulum
    x1, x2 = p['states']
    free = tsfuzzy.tssys(p['A'], p['B'], p['states'], ['u'], p['domain'])
    bounded = tsfuzzy.tssys(p['A'], p['B'], p['states'], ['u'],
                            {**p['domain'], x2: (-0.05, 0.05)})
    assert tsfuzzy.validity_box(bounded) == {'x1': p['domain'][x1]}
    ctrl = tsfuzzy.pdc(bounded, tsfuzzy.DecayRate(0.5))
    ref = tsfuzzy.pdc(free, tsfuzzy.DecayRate(0.5))
    region = tsfuzzy.certified_region(ctrl)
    assert region.binding == 'x1'
    assert region.level == pytest.approx(tsfuzzy.certified_region(ref).level, rel=1e-6)
    # asked for, the bound limits it
    assert tsfuzzy.certified_region(ctrl, box={'x1': p['domain'][x1], 'x2': (-0.05, 0.05)}
                                    ).level < region.level
    w, V = np.linalg.eigh(ctrl.P)
    for d in V.T:
        x0 = d * np.sqrt(0.99 * region.level / (d @ ctrl.P @ d))
        resp = tsfuzzy.simulate_pdc(bounded, ctrl, np.linspace(0, 10, 201), x0)
        assert np.all(np.abs(resp.states[0]) <= p['domain'][x1][1])
