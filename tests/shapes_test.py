"""Membership-shape-dependent relaxation: enclosures checked by linear programming,
nesting, and the double sum checked at the model's own weights."""

import control
import numpy as np
import pytest
import sympy as sp
from scipy.optimize import linprog

import tsfuzzy
from tsfuzzy.lyapunov import closed_loop_matrix


def _in_hull(W, w) -> bool:
    """Is w a convex combination of the rows of W (an LP, independent of the code)?"""
    V = W.shape[0]
    res = linprog(np.zeros(V), A_eq=np.vstack([W.T, np.ones((1, V))]),
                  b_eq=np.concatenate([w, [1.0]]), bounds=[(0, None)] * V, method='highs')
    return res.status == 0


@pytest.fixture(scope="module")
def coupled():
    """Two premises of one state (sin(x1)/x1 and cos(x1)): weights on a curve."""
    x1, x2 = sp.symbols('x1 x2')
    A = sp.Matrix([[0, 1], [9.81 * sp.sin(x1) / x1, -0.5]])
    B = sp.Matrix([[0], [sp.cos(x1)]])
    return tsfuzzy.tssys(A, B, [x1, x2], ['u'], {x1: (-1.4, 1.4)})


def _tri(x, s):
    return np.array([np.interp(x[0], [-1, 0, 1], w) for w in np.eye(3)])


@pytest.fixture(scope="module")
def triangles():
    A = np.array([[[-1.0, 1], [0, -2]], [[-1.0, 0], [1, -2]], [[-2.0, 0], [0, -1]]])
    return tsfuzzy.TSSystem.from_vertices(A, np.array([[0.0], [1]]), weights=_tri,
                                          domain={'x0': (-1, 1), 'x1': (-2, 2)})


@pytest.mark.parametrize("cells", [1, 3, 8])
def test_polytopes_enclose_the_weights(coupled, triangles, cells):
    rng = np.random.default_rng(cells)
    for ts, name in ((coupled, 'x1'), (triangles, 'x0')):
        lo, hi = ts.domain[sp.Symbol(name)] if sp.Symbol(name) in ts.domain else (-1, 1)
        polys = tsfuzzy.weight_polytopes(ts, cells)
        edges = np.linspace(lo, hi, cells + 1)
        for c in range(cells):
            for x in rng.uniform(edges[c], edges[c + 1], size=25):
                point = np.array([x, rng.uniform(-1, 1)])
                assert _in_hull(polys[c] if ts is coupled else _cell_of(polys, cells, c),
                                ts.weights(point))


def _cell_of(polys, cells, c):
    """Triangles' domain bounds x0 and x1: cells run over x0 first (x1 cells merged)."""
    return np.vstack(polys[c * cells:(c + 1) * cells])


def test_the_enclosure_check_catches_a_shrunk_polytope(coupled):
    polys = tsfuzzy.weight_polytopes(coupled, 4)
    W = polys[1][:-1]                       # one corner dropped
    rng = np.random.default_rng(0)
    edges = np.linspace(-1.4, 1.4, 5)
    outside = [not _in_hull(W, coupled.weights([x, 0.0]))
               for x in rng.uniform(edges[1], edges[2], size=200)]
    assert any(outside)


def _closed_loops(n_models=30):
    out = []
    for seed in range(n_models):
        rng = np.random.default_rng(seed)
        A = rng.normal(scale=1.5, size=(2, 2, 2))
        B = rng.normal(size=(2, 2, 1))
        ts = tsfuzzy.TSSystem.from_vertices(A, B, [tsfuzzy.Premise('x0', bounds=(-1, 1))],
                                            domain={'x0': (-1, 1)})
        try:
            F = np.array([control.lqr(A[k], B[k], np.eye(2), np.eye(1))[0] for k in range(2)])
        except Exception:           # an uncontrollable vertex
            continue
        out.append((ts, F))
    return out


def test_one_cell_is_pairwise_and_cells_are_nested():
    strictly = 0
    for ts, F in _closed_loops():
        answers = [tsfuzzy.is_stable(ts, F, relaxation=r) for r in
                   ('pairwise', tsfuzzy.membership_dependent(ts, 1),
                    tsfuzzy.membership_dependent(ts, 2), tsfuzzy.membership_dependent(ts, 8))]
        assert answers[0] == answers[1]
        assert not (answers[1] and not answers[2]) and not (answers[2] and not answers[3])
        strictly += bool(answers[3] and answers[0] is False)
    assert strictly >= 1


def test_double_sum_holds_at_the_model_weights():
    """From P alone: G(w)'P + P G(w) < 0 at the weights of dense samples of the box."""
    for ts, F in _closed_loops(40):
        res = tsfuzzy.stability_analysis(ts, F, relaxation=tsfuzzy.membership_dependent(ts, 8))
        if not res.stable:
            continue
        P = res.variables['P']
        for x0 in np.linspace(-1, 1, 401):
            w = ts.weights([x0, 0.0])
            G = sum(w[k] * w[m] * closed_loop_matrix(ts, F, k, m)
                    for k in range(2) for m in range(2))
            assert np.linalg.eigvalsh(G.T @ P + P @ G)[-1] < 0


def test_coupled_premises_beat_polya(coupled):
    """Weights of two premises of one state lie on a curve of the simplex: closed loops
    that Pólya's conditions (the shape-independent limit) prove infeasible, certified by
    the cells, and the certificate checked at the model's own weights."""
    ts = coupled
    rng = np.random.default_rng(0)
    base = np.array([control.lqr(ts.A[k], ts.B[k], np.eye(2), np.eye(1))[0] for k in range(4)])
    wins = 0
    for _ in range(12):
        F = base * rng.uniform(0.2, 3, size=(4, 1, 1)) + rng.normal(scale=2, size=(4, 1, 2))
        res = tsfuzzy.stability_analysis(ts, F,
                                         relaxation=tsfuzzy.membership_dependent(ts, 8))
        polya = tsfuzzy.is_stable(ts, F, relaxation=tsfuzzy.polya(3))
        assert not (polya and not res.stable)
        if not res.stable:
            continue
        wins += polya is False
        P = res.variables['P']
        for x in np.linspace(-1.4, 1.4, 561):
            w = ts.weights([x, 0.0])
            G = sum(w[k] * w[m] * closed_loop_matrix(ts, F, k, m)
                    for k in range(4) for m in range(4))
            assert np.linalg.eigvalsh(G.T @ P + P @ G)[-1] < 0
    assert wins >= 1


def test_bad_inputs_are_named(triangles):
    ts = tsfuzzy.TSSystem.from_vertices(-np.ones((2, 1, 1)), np.ones((1, 1)),
                                        [tsfuzzy.Premise('x0', bounds=(-1, 1))])
    with pytest.raises(ValueError, match="needs the model's domain"):
        tsfuzzy.membership_dependent(ts)
    with pytest.raises(ValueError, match="cells must be a positive integer"):
        tsfuzzy.membership_dependent(triangles, 0)
    partial = tsfuzzy.TSSystem.from_vertices(triangles.A, triangles.B, weights=_tri,
                                             domain={'x0': (-1, 1)})
    with pytest.raises(ValueError, match=r"lacks \['x1'\]"):
        tsfuzzy.membership_dependent(partial)
    with pytest.raises(ValueError, match="at most 4096"):
        tsfuzzy.membership_dependent(triangles, 100)
    relax = tsfuzzy.membership_dependent(triangles, 2)
    with pytest.raises(ValueError, match="built for a model of 3 rules"):
        relax(lambda k, m: -np.eye(1), 4, np.ones((4, 4), bool))


def _family(a, b):
    A = np.array([[[2.0, -10.0], [1.0, 0.0]], [[a, -10.0], [1.0, 0.0]]])
    B = np.array([[[1.0], [0.0]], [[b], [0.0]]])
    return tsfuzzy.TSSystem.from_vertices(A, B, [tsfuzzy.Premise('x0', bounds=(-1, 1))],
                                          domain={'x0': (-1, 1)})


def test_by_name_in_pdc_and_feasibility_maps():
    ctrl = tsfuzzy.pdc(_family(1.0, 3.0), tsfuzzy.DecayRate(0.5),
                       relaxation='membership_dependent')
    assert ctrl.relaxation == 'membership_dependent(2)' and ctrl.certify().passed
    grid = {'a': np.array([-5.0, 5.0]), 'b': np.array([-5.0, 20.0])}
    m = tsfuzzy.feasibility_map(_family, grid, {
        'pairwise': {'relaxation': 'pairwise'},
        'md': {'relaxation': 'membership_dependent'}}, criteria=(tsfuzzy.DecayRate(0.5),),
        workers=1)
    pw, md = m.results['pairwise'], m.results['md']
    assert all(not (p and not q) for p, q in zip(pw.ravel(), md.ravel(), strict=True))
    assert m.counts()['md']['undecided'] == 0
