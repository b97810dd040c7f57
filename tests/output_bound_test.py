"""OutputBound: the peak of z = C x + D u on the certified level set.  Checked against what
it promises, without the LMI assembly: the closed form of the scalar plant, the output at
points of the level set's boundary under every blend of the gains and of the output map's
vertices (numpy), and the special case InputBound."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from oracle_test import RELAX_CASES, _bank, _simplex

import tsfuzzy
from tsfuzzy import DecayRate, InputBound, OutputBound, TSSystem, pdc


def _worst_output(ts, ctrl, crit: OutputBound, samples: int = 400, seed: int = 0) -> np.ndarray:
    """Largest |z_j| / mu_j at sampled points of V = level, over blends of the gains and of
    the vertices of C (the output of the blended PDC law, computed from ctrl's P and F)."""
    rng = np.random.default_rng(seed)
    P = ctrl.P
    d = rng.normal(size=(samples, P.shape[0]))
    xs = d * np.sqrt(crit.level / np.einsum('ni,ij,nj->n', d, P, d))[:, None]
    D = np.zeros((crit.C.shape[1], ts.B.shape[2])) if crit.D is None else crit.D
    worst = np.zeros(crit.C.shape[1])
    for w in _simplex(ts.nrules, samples=40, seed=seed):
        F = np.einsum('k,kij->ij', w, ctrl.gains)
        for lam in _simplex(crit.C.shape[0], samples=10, seed=seed + 1):
            C = np.einsum('v,vij->ij', lam, crit.C)
            z = xs @ (C - D @ F).T
            if crit.mu.size == 1:
                worst = np.maximum(worst, np.max(np.linalg.norm(z, axis=1)) / crit.mu[0])
            else:
                worst = np.maximum(worst, np.max(np.abs(z), axis=0) / crit.mu)
    return worst


@settings(max_examples=30, deadline=None)
@given(a=st.floats(-1.0, 2.0), b=st.floats(0.5, 2.0), alpha=st.floats(0.1, 1.0),
       c1=st.floats(-3.0, 3.0), spread=st.floats(0.0, 2.0), d=st.floats(0.2, 2.0),
       x0=st.floats(0.2, 2.0))
def test_scalar_plant_is_designed_exactly_when_the_output_fits(a, b, alpha, c1, spread, d,
                                                               x0):
    """xdot = a x + b u, u = -f x, z = c x + d u with c in [c1, c1 + spread]: the decay rate
    asks f > (a + alpha) / b, the bound on the level set through x0 asks |c - d f| |x0| <= mu
    at both vertices, i.e. f in [(c1 + spread - mu/|x0|) / d, (c1 + mu/|x0|) / d].  So the
    LMIs are feasible iff spread <= 2 mu/|x0| and (c1 + mu/|x0|) / d > (a + alpha) / b: the
    smallest such mu in closed form.  Designed at 1.25 times it, refused at 0.8."""
    ts = TSSystem.from_vertices(np.array([[[a]]]), np.array([[[b]]]), [])
    C = np.array([[[c1]], [[c1 + spread]]])
    mu_min = x0 * max(spread / 2, d * (a + alpha) / b - c1, 1e-3)
    crit = OutputBound(C, [[d]], 1.25 * mu_min, x0=[x0])
    ctrl = pdc(ts, DecayRate(alpha), crit, hints=False)
    f = float(ctrl.gains[0, 0, 0])
    assert a - b * f < -alpha + 1e-7
    assert max(abs(c - d * f) for c in (c1, c1 + spread)) * x0 <= 1.25 * mu_min * (1 + 1e-6)
    assert np.all(crit.bound(ctrl) <= 1.25 * mu_min * (1 + 1e-6))
    if mu_min > x0 * 2e-3:         # away from the floor, the closed form is the edge
        with pytest.raises(tsfuzzy.InfeasibleError):
            pdc(ts, DecayRate(alpha), OutputBound(C, [[d]], 0.8 * mu_min, x0=[x0]),
                hints=False)


@pytest.mark.parametrize("relaxation,common_B", RELAX_CASES)
def test_the_output_stays_within_its_bound_on_the_level_set(relaxation, common_B):
    """Random 3-rule models, an output map with three random vertices and a feed-through:
    at points of V = level, under every sampled blend of the gains and of the vertices,
    every |z_j| <= mu_j; x0 lies in the level set; crit.bound agrees with the samples."""
    rng = np.random.default_rng(7)
    C = rng.normal(size=(3, 2, 2))
    D = rng.normal(size=(2, 1))
    x0 = np.array([[0.6, -0.3], [0.1, 0.5]])
    crit = OutputBound(C, D, [8.0, 12.0], x0, level=2.0)

    def design(ts):
        return pdc(ts, DecayRate(0.1), crit, relaxation=relaxation, hints=False)
    for ts, ctrl in _bank(300, 2, 3, 2, 1, design, common_B=common_B):
        worst = _worst_output(ts, ctrl, crit)
        assert np.all(worst <= 1 + 1e-6), worst
        assert np.all(np.einsum('ni,ij,nj->n', x0, ctrl.P, x0) <= 2.0 * (1 + 1e-7))
        certified = crit.bound(ctrl) / crit.mu
        assert np.all(certified <= 1 + 1e-6)
        assert np.all(worst <= certified * (1 + 1e-9))     # the bound is a bound ...
        assert np.all(worst >= 0.8 * certified)            # ... and nearly reached


def test_a_norm_bound_and_no_feed_through():
    """A scalar mu bounds the Euclidean norm of z; without D the output is a state map
    (C = I: the level set inside a ball of radius mu)."""
    rng = np.random.default_rng(3)
    x0 = np.array([0.5, 0.2])
    crit = OutputBound(np.eye(2), None, 1.5, x0)
    for ts, ctrl in _bank(500, 2, 2, 2, 1, lambda ts: pdc(ts, DecayRate(0.1), crit,
                                                          hints=False)):
        assert np.all(_worst_output(ts, ctrl, crit) <= 1 + 1e-6)
        assert np.linalg.eigvalsh(np.linalg.inv(ctrl.P)).max() * crit.level <= \
            1.5 ** 2 * (1 + 1e-6)
    crit2 = OutputBound(rng.normal(size=(2, 2)), rng.normal(size=(2, 1)), 5.0, x0)
    ts, ctrl = _bank(520, 1, 2, 2, 1, lambda ts: pdc(ts, DecayRate(0.1), crit2, hints=False))[0]
    assert np.all(_worst_output(ts, ctrl, crit2) <= 1 + 1e-6)


def test_input_bound_is_the_output_bound_of_the_input():
    """InputBound(mu, x0) and OutputBound(0, I, mu, x0) ask the same LMIs: the same
    verdict on random models at the edge of feasibility, found by bisection on mu."""
    x0 = np.array([1.0, -0.5])
    for ts, _ in _bank(700, 3, 2, 2, 2, lambda ts: pdc(ts, DecayRate(0.2), hints=False)):
        def edge(make, ts=ts):
            return tsfuzzy.bisect(
                lambda s: tsfuzzy.is_feasible(ts, DecayRate(0.2), make(s)) is True,
                1e-3, 1e3, 1e-2, largest=False)
        by_input = edge(lambda s: InputBound([s, 2 * s], x0))
        by_output = edge(lambda s: OutputBound(np.zeros((2, 2)), np.eye(2), [s, 2 * s], x0))
        assert by_input == pytest.approx(by_output, rel=0.05)


def test_fuzzy_lyapunov_designs_keep_the_output_bound():
    """With V = x'X(w)^-1 x the per-rule LMIs bound z on the level set V <= level of the
    fuzzy Lyapunov function: at sampled points with V(x) <= 1 (the textbook model's
    premise inside its bounds), z = C x + D u under the non-PDC law ctrl.control stays
    within mu, and points of the level set come near it."""
    A = np.array([[[2.0, -10], [1, 0]], [[-1.0, -10], [1, 0]]])
    B = np.array([[[1.0], [0]], [[3.0], [0]]])
    ts = TSSystem.from_vertices(A, B, [tsfuzzy.Premise('x0', bounds=(-1, 1))])
    crit = OutputBound([[0.0, 1.0], [1.0, 0.0]], [[0.5], [0.0]], [3.0, 1.0], [0.3, 0.2])
    ctrl = pdc(ts, DecayRate(0.2), crit, lyapunov=tsfuzzy.FuzzyLyapunov(0.5), hints=False)
    rng = np.random.default_rng(1)
    xs = rng.uniform(-1, 1, size=(3000, 2))
    xs = np.vstack([xs, xs / np.sqrt(ctrl.lyapunov(xs))[:, None]])
    inside = xs[(ctrl.lyapunov(xs) <= 1.0) & (np.abs(xs[:, 0]) <= 1)]
    z = inside @ crit.C[0].T + ctrl.control(inside) @ crit.D.T
    worst = np.max(np.abs(z), axis=0) / crit.mu
    assert len(inside) > 1000 and np.all(worst <= 1 + 1e-6), worst
    assert np.max(worst) > 0.3
    certified = crit.bound(ctrl) / crit.mu          # over X_k and Y_m of the fuzzy design
    assert np.all(worst <= certified * (1 + 1e-9)) and np.all(certified <= 1 + 1e-6)


@pytest.mark.parametrize("args,match", [
    (dict(C=np.ones((2, 3)), D=np.ones((2, 1)), mu=1.0, x0=np.ones(2)), "C must have 2 columns"),
    (dict(C=np.ones((2, 2)), D=np.ones((2, 3)), mu=1.0, x0=np.ones(2)), "D must have 1 columns"),
    (dict(C=np.ones((2, 2)), D=np.ones((3, 1)), mu=1.0, x0=np.ones(2)), "D must be a finite"),
    (dict(C=np.ones((2, 2)), mu=[1.0, 2, 3], x0=np.ones(2)), "mu must be a positive number"),
    (dict(C=np.ones((2, 2)), mu=-1.0, x0=np.ones(2)), "mu must be a positive number"),
    (dict(C=np.ones((2, 2)), mu=1.0), "give x0"),
    (dict(C=np.ones((2, 2)), mu=1.0, x0=np.ones(3)), "x0 must have 2 entries"),
    (dict(C=np.ones(2), mu=1.0, x0=np.ones(2)), "C must be a finite matrix"),
    (dict(C=np.ones((2, 2)), mu=1.0, x0=np.ones(2), level='auto'), "level must be a number"),
])
def test_bad_arguments_are_named(args, match):
    ts = TSSystem.from_vertices(np.array([[[0.0, 1.0], [0.0, 0.0]]]), np.array([[0.0], [1.0]]),
                                [])
    with pytest.raises(ValueError, match=match):
        pdc(ts, DecayRate(0.1), OutputBound(**args), hints=False)
