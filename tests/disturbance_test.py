"""BoundedDisturbance: the level set V <= 1 holds every trajectory under every disturbance
within its bounds.  Checked against what it promises, without the LMI assembly: the closed
form of the scalar plant (feasible exactly when the input can outweigh the worst
disturbance), the worst-case derivative of V on the boundary of the level set over the
weight simplex (numpy), and simulations (scipy) of blended closed loops under the
disturbance that pushes V up fastest."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from oracle_test import RELAX_CASES, _bank, _blend, _simplex, pform_worst
from scipy.integrate import solve_ivp

import tsfuzzy
from tsfuzzy import BoundedDisturbance, InputBound, RegionContains, TSSystem, pdc

E2 = np.array([[0.0, 1.0], [1.0, 0.5], [0.0, 0.0]])


def _worst_w(crit: BoundedDisturbance, P, x, k: int = 0) -> np.ndarray:
    """The disturbance within the bounds that maximises Vdot = 2 x'P(Acl x + E w) at x."""
    g = crit.E[k % crit.E.shape[0]].T @ P @ x
    if crit.bound.size == 1:
        n = np.linalg.norm(g)
        return crit.bound[0] * g / n if n > 0 else np.zeros_like(g)
    return crit.bound * np.sign(g)


def _worst_vdot_on_boundary(ts, ctrl, crit, samples: int = 300, seed: int = 0) -> float:
    """Largest Vdot / |P| at points of V = 1 under the worst disturbance, over the simplex."""
    P = ctrl.P
    rng = np.random.default_rng(seed)
    d = rng.normal(size=(samples, P.shape[0]))
    xs = d / np.sqrt(np.einsum('ni,ij,nj->n', d, P, d))[:, None]
    worst = -np.inf
    for w in _simplex(ts.nrules, samples=60, seed=seed):
        Acl, _ = _blend(ts, ctrl, w)
        E = np.einsum('k,kij->ij', w, np.broadcast_to(crit.E, (ts.nrules,) + crit.E.shape[1:]))
        for x in xs:
            g = E.T @ P @ x
            wx = crit.bound[0] * g / np.linalg.norm(g) if crit.bound.size == 1 else \
                crit.bound * np.sign(g)
            worst = max(worst, 2 * x @ P @ (Acl @ x + E @ wx))
    return worst / float(np.linalg.eigvalsh(P)[-1])


@settings(max_examples=25, deadline=None)
@given(a=st.floats(0.0, 2.0), alpha=st.floats(0.1, 2.0), beta=st.floats(0.1, 10.0),
       split=st.floats(0.0, 1.0), per_component=st.booleans())
def test_scalar_plant_is_designed_exactly_when_the_input_outweighs_the_disturbance(
        a, alpha, beta, split, per_component):
    """xdot = a x + u + w with |u| <= mu on V <= 1 and a disturbance of total size beta
    (one bound, or two components |w1| + |w2| <= beta): in closed form the LMIs are
    feasible iff beta sqrt((a + alpha) / alpha) < mu.  Designed at 1.25 times that mu
    (then the certified interval |x| <= c is invariant: (k - a) c >= beta, and |k| c <= mu),
    refused with a proof at 0.8 of it."""
    ts = TSSystem.from_vertices(np.array([[[a]]]), np.array([[[1.0]]]), [])
    if per_component:
        crit = BoundedDisturbance([[1.0, 1.0]], [max(split, 0.05) * beta,
                                                 max(1 - split, 0.05) * beta], alpha)
        total = float(crit.bound.sum())
    else:
        crit, total = BoundedDisturbance([[1.0]], beta, alpha), beta
    edge = total * np.sqrt((a + alpha) / alpha)
    ctrl = pdc(ts, crit, InputBound(1.25 * edge, [0.0]), hints=False)
    c = 1.0 / np.sqrt(ctrl.P[0, 0])
    k = ctrl.gains[0][0, 0]
    assert (k - a) * c >= total * (1 - 1e-7)
    assert abs(k) * c <= 1.25 * edge * (1 + 1e-7)
    with pytest.raises(tsfuzzy.InfeasibleError):
        pdc(ts, crit, InputBound(0.8 * edge, [0.0]), hints=False)


@pytest.mark.parametrize("relaxation,common_B", RELAX_CASES)
@pytest.mark.parametrize("bound", [0.4, [0.3, 0.2]])
def test_the_level_set_holds_under_the_worst_disturbance_on_the_simplex(relaxation, common_B,
                                                                        bound):
    """At every sampled point of V = 1 and every sampled weight, Vdot <= 0 under the worst
    disturbance within the bounds; without disturbance V decays at 2 alpha (P form)."""
    alpha = 0.3
    crit = BoundedDisturbance(E2, bound, alpha)
    x0 = np.array([0.5, -0.2, 0.3])

    def design(ts):
        return pdc(ts, crit, InputBound(8.0, x0), relaxation=relaxation, hints=False)
    for ts, ctrl in _bank(500, 2, 3, 3, 1, design, common_B=common_B):
        assert _worst_vdot_on_boundary(ts, ctrl, crit) <= 1e-9
        assert pform_worst(ts, ctrl, alpha) < 0 and ctrl.alpha == alpha
        assert x0 @ ctrl.P @ x0 <= 1 + 1e-9


@pytest.mark.parametrize("bound", [0.5, [0.4, 0.3]])
def test_simulated_trajectories_stay_in_and_return_to_the_level_set(bound):
    """A blend whose weights move with time, under the disturbance that raises V fastest
    (recomputed at every step): from V = 1 the state never leaves V <= 1; from V = 4,
    V - 1 <= 3 exp(-2 alpha t).  The inputs stay within mu while V <= 1 (InputBound)."""
    alpha, mu = 0.25, 6.0
    crit = BoundedDisturbance(E2, bound, alpha)
    x0 = np.array([0.4, 0.4, -0.2])
    ((ts, ctrl),) = _bank(700, 1, 2, 3, 1, lambda ts: pdc(ts, crit, InputBound(mu, x0),
                                                         relaxation='pairwise', hints=False))
    P = ctrl.P

    def weights(t):
        h = 0.5 + 0.5 * np.sin(1.7 * t + np.cos(0.6 * t))
        return np.array([h, 1 - h])

    def rhs(t, x):
        w = weights(t)
        Acl, _ = _blend(ts, ctrl, w)
        return Acl @ x + crit.E[0] @ _worst_w(crit, P, x)

    rng = np.random.default_rng(3)
    for scale in (1.0, 2.0):
        d = rng.normal(size=3)
        start = scale * d / np.sqrt(d @ P @ d)
        sol = solve_ivp(rhs, (0, 20), start, max_step=0.02, rtol=1e-9, atol=1e-12)
        V = np.einsum('in,ij,jn->n', sol.y, P, sol.y)
        if scale == 1.0:
            assert V.max() <= 1 + 1e-6
            u = np.array([np.einsum('k,kij->ij', weights(t), ctrl.gains) @ x
                          for t, x in zip(sol.t, sol.y.T, strict=True)])
            assert np.abs(u).max() <= mu * (1 + 1e-6)
        else:
            assert np.all(V - 1 <= 3 * np.exp(-2 * alpha * sol.t) + 1e-6)


def test_beside_region_contains_the_level_set_stays_in_the_box(pendulum):
    """With RegionContains, the invariant set lies inside the validity box: the guarantee
    needs no simulation to stay valid."""
    ts = tsfuzzy.tssys(pendulum['A'], pendulum['B'], pendulum['states'], ['u'],
                       pendulum['domain'])
    crit = BoundedDisturbance([[0.0], [1.0]], 0.05, 0.5)
    ctrl = pdc(ts, crit, RegionContains([0.2, 0.0]))
    extents = np.sqrt(np.diag(np.linalg.inv(ctrl.P)))
    for i, _, lo, hi in ts.state_bounds():
        assert extents[i] <= min(-lo, hi) * (1 + 1e-9)
    assert _worst_vdot_on_boundary(ts, ctrl, crit) <= 1e-9


@pytest.mark.parametrize("args,match", [
    (dict(E=np.ones((2, 1)), bound=1.0, alpha=0.1), "E must have 3 rows"),
    (dict(E=np.ones((3, 2)), bound=[1.0, 2.0, 3.0], alpha=0.1), "2 positive numbers"),
    (dict(E=np.ones((3, 1)), bound=-1.0, alpha=0.1), "bound must be a positive"),
    (dict(E=np.ones((3, 1)), bound=1.0, alpha=0.0), "alpha must be a finite positive"),
    (dict(E=np.ones((3, 1)), bound=1.0, alpha='fast'), "alpha must be a number"),
    (dict(E=np.full((3, 1), np.nan), bound=1.0, alpha=0.1), "E must be finite"),
])
def test_bad_arguments_name_the_culprit(args, match):
    ts = TSSystem.from_vertices(np.eye(3)[None], np.ones((1, 3, 1)), [])
    with pytest.raises(ValueError, match=match):
        pdc(ts, BoundedDisturbance(**args))


def test_discrete_time_and_fuzzy_lyapunov_are_refused_by_name():
    crit = BoundedDisturbance([[1.0]], 1.0, 0.1)
    dts = TSSystem.from_vertices(np.array([[[0.5]]]), np.array([[[1.0]]]), [], dt=0.1)
    with pytest.raises(ValueError, match="continuous-time models only"):
        pdc(dts, crit)
    z = tsfuzzy.Premise('x0', bounds=(-1, 1))
    ts = TSSystem.from_vertices(np.array([[[1.0]], [[2.0]]]), np.array([[[1.0]]] * 2), [z])
    with pytest.raises(ValueError, match="cannot certify BoundedDisturbance"):
        pdc(ts, crit, lyapunov=tsfuzzy.FuzzyLyapunov(1.0), relaxation='pairwise')
