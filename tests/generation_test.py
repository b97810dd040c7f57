"""Constraint generation over the vertices of unmeasured premises (tsfuzzy.generation).

Checked against computations that do not go through tsfuzzy's pipeline: the textbook
LMI of robust quadratic stabilisation of a polytope with one gain, solved with cvxpy on
every vertex at once, decides feasibility; a returned controller is checked at every
vertex with numpy eigenvalues of its own P and gain; a refusal is checked against a
vertex that no gain can stabilise (an unactuated unstable mode)."""

import cvxpy as cp
import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

import tsfuzzy
from tsfuzzy import DecayRate, InputBound, Premise, TSSystem
from tsfuzzy.relaxations import VertexSelection, relax_rules, vertex_key

ALPHA = 0.1


def _robust_margin(A: np.ndarray, B: np.ndarray, alpha: float) -> float:
    """max t: He(A_v X - B_v Y) + 2 alpha X <= -t I at every vertex v, I <= X <= 1e3 I,
    one gain F = Y X^-1 (cvxpy, all vertices in one problem)."""
    n, m = A.shape[1], B.shape[2]
    X, Y, t = cp.Variable((n, n), symmetric=True), cp.Variable((m, n)), cp.Variable()
    cons = [X >> np.eye(n), X << 1e3 * np.eye(n), t <= 1]
    for Av, Bv in zip(A, B, strict=True):
        M = Av @ X - Bv @ Y
        cons.append((M + M.T) / 2 + alpha * X << -t / 2 * np.eye(n))
    cp.Problem(cp.Maximize(t), cons).solve(solver='CLARABEL')
    return float(t.value)


def _worst_vertex(ctrl, A: np.ndarray, B: np.ndarray, alpha: float) -> float:
    """Largest eigenvalue of He(P (A_v - B_v F_g)) + 2 alpha P over the vertices v, each
    with the gain of its measured rule g (numpy, from the controller's P and gains)."""
    P, worst = ctrl.P, -np.inf
    for k, g in enumerate(ctrl.ts.gain_rules):
        Acl = A[k] - B[k] @ ctrl.gains[g]
        worst = max(worst, np.linalg.eigvalsh(Acl.T @ P + P @ Acl + 2 * alpha * P).max())
    return worst


def _polytope(seed: int, nvertices: int, spread: float):
    rng = np.random.default_rng(seed)
    A = rng.normal(size=(2, 2)) + spread * rng.normal(size=(nvertices, 2, 2))
    B = np.array([[0.0], [1.0]]) + 0.3 * spread * rng.normal(size=(nvertices, 2, 1))
    return A, B


@settings(max_examples=20, deadline=None)
@given(seed=st.integers(0, 2**31 - 1), nvertices=st.integers(8, 24),
       spread=st.floats(0.2, 2.5))
def test_generation_decides_as_the_whole_robust_lmi(seed, nvertices, spread):
    """A polytope of 8-24 vertices and one gain: vertices='generated' refuses exactly when
    the robust LMI on every vertex (cvxpy) is infeasible, and a returned gain meets the
    decay rate at every vertex (numpy), with the whole certificate attached."""
    A, B = _polytope(seed, nvertices, spread)
    margin = _robust_margin(A, B, ALPHA)
    assume(abs(margin) > 1e-3)
    ts = TSSystem.from_vertices(A, B, uncertain=nvertices)
    if margin < 0:
        with pytest.raises(tsfuzzy.InfeasibleError) as err:   # on part, or handed over
            tsfuzzy.pdc(ts, DecayRate(ALPHA), vertices='generated', hints=False)
        assert err.value.certificate is not None and err.value.certificate.valid
        assert tsfuzzy.is_feasible(ts, DecayRate(ALPHA), vertices='generated') is False
        return
    ctrl = tsfuzzy.pdc(ts, DecayRate(ALPHA), vertices='generated')
    assert _worst_vertex(ctrl, A, B, ALPHA) < 0
    rounds = ctrl.solver_stats['generation']
    assert rounds[-1]['violated'] == 0 and all(r['violated'] > 0 for r in rounds[:-1])
    assert not any(r['whole'] for r in rounds[:-1])
    if rounds[-1]['whole']:          # handed over: the previous round had selected > half
        assert rounds[-2]['constraints'] + 4 > nvertices / 2
    else:
        assert rounds[-1]['constraints'] <= nvertices / 2 + 4
    keys = {vertex_key(c.name) for c in ctrl.certificate.checks} - {None}
    assert keys == {f"vertex {v}: T[0,0]" for v in range(nvertices)}
    assert tsfuzzy.certify(ctrl).passed
    assert tsfuzzy.is_feasible(ts, DecayRate(ALPHA), vertices='generated') is True


def test_a_refusal_rests_on_the_vertex_no_gain_stabilises():
    """Sixteen vertices, all stabilisable but vertex 9, whose unstable mode is not actuated:
    refused by proof, with or without generation; the message says the proof is on part of
    the conditions, and without vertex 9 the same model is designed."""
    A, B = _polytope(3, 16, 0.3)
    A[9] = [[1.0, 0.0], [0.0, -1.0]]
    B[9] = [[0.0], [1.0]]
    ts = TSSystem.from_vertices(A, B, uncertain=16)
    for mode in ('generated', 'all'):
        with pytest.raises(tsfuzzy.InfeasibleError) as err:
            tsfuzzy.pdc(ts, DecayRate(ALPHA), vertices=mode, hints=False)
        assert err.value.certificate is not None and err.value.certificate.valid
        assert ("constraint generation" in str(err.value)) == (mode == 'generated')
    keep = [v for v in range(16) if v != 9]
    if _robust_margin(A[keep], B[keep], ALPHA) > 1e-3:
        ctrl = tsfuzzy.pdc(TSSystem.from_vertices(A[keep], B[keep], uncertain=15),
                           DecayRate(ALPHA), vertices='generated')
        assert _worst_vertex(ctrl, A[keep], B[keep], ALPHA) < 0


def test_measured_rules_with_a_polytope_each_and_an_input_bound():
    """Two measured rules with a polytope of 8 vertices each (16 rules) and an input
    bound: the generated design and the one on every vertex are both certified, meet the
    decay rate at every rule with the gain of its measured rule, and keep the feedback
    within mu on the certified level set through x0."""
    z = Premise('x0', bounds=(-1, 1))
    rng = np.random.default_rng(11)
    base = np.array([[[2.0, -10], [1, 0]], [[-1.0, -10], [1, 0]]])
    A = np.concatenate([base[i] + 0.3 * rng.normal(size=(8, 2, 2)) for i in range(2)])
    B = np.concatenate([np.array([[1.0], [0.0]]) + 0.1 * rng.normal(size=(8, 2, 1)),
                        np.array([[3.0], [0.0]]) + 0.1 * rng.normal(size=(8, 2, 1))])
    ts = TSSystem.from_vertices(A, B, [z], uncertain=8)
    x0 = np.array([0.5, -0.2])
    crit = (DecayRate(0.2), InputBound(20.0, x0))
    for mode in ('generated', 'all'):
        ctrl = tsfuzzy.pdc(ts, *crit, vertices=mode)
        assert ctrl.certificate.passed and ctrl.gains.shape == (2, 1, 2)
        assert _worst_vertex(ctrl, A, B, 0.2) < 0
        level = x0 @ ctrl.P @ x0
        Pinv = np.linalg.inv(ctrl.P)
        for F in ctrl.gains:       # max of |F x| on {x'Px <= level}: sqrt(level F P^-1 F')
            assert np.sqrt(level * F @ Pinv @ F.T)[0, 0] <= 20.0 * (1 + 1e-9)
        assert ('generation' in ctrl.solver_stats) == (mode == 'generated')


def test_a_selection_keeps_a_subset_of_the_conditions():
    """relax_rules with a VertexSelection: the kept conditions are those of the whole
    relaxation at the kept vertices and names, the same matrices."""
    A, B = _polytope(5, 12, 1.0)
    ts = TSSystem.from_vertices(A, B, uncertain=12)
    for relax in (tsfuzzy.single, tsfuzzy.pairwise):
        full = {name: M for name, M, _ in relax_rules(relax, lambda k, m: A[k], ts)}
        part = VertexSelection(relax, frozenset({0, 11}), frozenset({'vertex 4: T[0,0]'}))
        kept = {name: M for name, M, _ in relax_rules(part, lambda k, m: A[k], ts)}
        assert set(kept) == {'vertex 0: T[0,0]', 'vertex 11: T[0,0]', 'vertex 4: T[0,0]'}
        assert all(np.array_equal(M, full[name]) for name, M in kept.items())


def test_bad_vertices_are_named():
    A, B = _polytope(1, 8, 0.5)
    ts = TSSystem.from_vertices(A, B, uncertain=8)
    with pytest.raises(ValueError, match="vertices must be one of"):
        tsfuzzy.pdc(ts, DecayRate(ALPHA), vertices='some')
    measured = TSSystem.from_vertices(A[:2], B[:2], [Premise('x0', bounds=(-1, 1))])
    with pytest.raises(ValueError, match="no unmeasured premises"):
        tsfuzzy.is_feasible(measured, DecayRate(ALPHA), vertices='generated')
