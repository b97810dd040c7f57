"""Segment-scheduled designs: the ellipsoid criterion and the whole-mission chain.

Every claim is re-checked independently of the solver: the trust-region peak against a
cvxpy S-lemma solve and dense sampling, each segment's decay against numpy eigenvalues of
its own vertex closed loops, the chain against a simulation of the nonlinear vehicle.
"""

import warnings

import cvxpy as cp
import numpy as np
import pytest
import sympy as sp
from hypothesis import given, settings
from hypothesis import strategies as st

import tsfuzzy
from auv_example.campaign import CampaignDesign, run_one
from auv_example.closed_loop import closed_loop, initial_state
from auv_example.config import load_config
from auv_example.dubins import plan
from auv_example.evaluation import commanded_thrust
from auv_example.reference import junction_jumps, reference
from auv_example.segments import prove_segments, segment_envelope, segment_model
from auv_example.tracking import ERROR_STATES, SCHEDULING, error_model, tracking_error
from auv_example.vehicle import AUVParameters

BOX = {'re': (-0.3, 0.3), 'ue': (-1.0, 1.0), 'psie': (-0.6, 0.6)}


def _spd(rng, n):
    M = rng.normal(size=(n, n))
    return M @ M.T + 0.1 * np.eye(n)


def _slemma_level(P, c, L):
    """min t with [[P^-1, c, L], [c', t - s, 0], [L', 0, s I]] >= 0 (cvxpy)."""
    n, k = L.shape
    t, s = cp.Variable(), cp.Variable(nonneg=True)
    X = np.linalg.inv(P)
    M = cp.bmat([[X, c[:, None], L], [c[None, :], cp.reshape(t - s, (1, 1), order='C'),
                                      np.zeros((1, k))],
                 [L.T, np.zeros((k, 1)), s * np.eye(k)]])
    cp.Problem(cp.Minimize(t), [0.5 * (M + M.T) >> 0]).solve(solver='CLARABEL')
    return float(t.value)


@settings(max_examples=30, deadline=None)
@given(seed=st.integers(0, 10_000), n=st.integers(2, 4), k=st.integers(1, 3),
       far=st.floats(0.0, 3.0))
def test_ellipsoid_peak_is_the_s_lemma_level_and_the_sampled_maximum(seed, n, k, far):
    rng = np.random.default_rng(seed)
    P = _spd(rng, n)
    c = far * rng.normal(size=n)
    L = rng.normal(size=(n, k))
    peak = tsfuzzy.EllipsoidContains(c, L).peak(P)
    assert peak == pytest.approx(_slemma_level(P, c, L), rel=1e-5, abs=1e-7)
    # no point of the ellipsoid above it, and the boundary comes close to it
    u = rng.normal(size=(20000, k))
    u /= np.linalg.norm(u, axis=1, keepdims=True)
    x = c + u @ L.T
    sampled = np.einsum('ni,ij,nj->n', x, P, x)
    assert sampled.max() <= peak * (1 + 1e-9) + 1e-12
    if k == 1:
        assert sampled.max() == pytest.approx(peak, rel=1e-9)


def test_ellipsoid_peak_of_a_point_and_a_centred_ball():
    P = np.diag([1.0, 4.0])
    assert tsfuzzy.EllipsoidContains([1.0, 1.0], np.zeros((2, 0))).peak(P) == 5.0
    # the hard case: the centre orthogonal to the top eigenvector
    assert tsfuzzy.EllipsoidContains([1.0, 0.0], np.eye(2)).peak(P) == pytest.approx(
        1.0 + 4.0 + 1.0 / 3.0)


def _small_model():
    z = tsfuzzy.Premise('x0', bounds=(-1, 1))
    A = np.array([[[0.0, 1], [-1, -1]], [[0.0, 1], [-2, -1]]])
    return tsfuzzy.TSSystem.from_vertices(A, np.array([[[0.0], [1]]] * 2), [z],
                                          domain={'x0': (-1, 1)})


def _textbook_feasible(ts, a, c, L) -> bool:
    """The same design written directly in cvxpy: decay at every rule, {V <= 1} in
    |x0| <= 1, the ellipsoid in {V <= 1} (S-lemma)."""
    n, k = L.shape
    X = cp.Variable((n, n), symmetric=True)
    Y = [cp.Variable((1, n)) for _ in range(ts.nrules)]
    s = cp.Variable(nonneg=True)
    cons = [X >> 1e-6 * np.eye(n), X[0, 0] <= 1]
    for A, B, Yi in zip(ts.A, ts.B, Y, strict=True):
        M = A @ X - B @ Yi
        cons.append(M + M.T + 2 * a * X << -1e-7 * np.eye(n))
    blk = cp.bmat([[X, c[:, None], L], [c[None, :], cp.reshape(1 - s, (1, 1), order='C'),
                                        np.zeros((1, k))],
                   [L.T, np.zeros((k, 1)), s * np.eye(k)]])
    cons.append(0.5 * (blk + blk.T) >> 0)
    prob = cp.Problem(cp.Minimize(0), cons)
    prob.solve(solver='CLARABEL')
    return prob.status == 'optimal'


@settings(max_examples=10, deadline=None)
@given(cx=st.floats(-0.6, 0.6), cy=st.floats(-0.6, 0.6), r=st.floats(0.0, 0.2))
def test_a_design_holding_an_ellipsoid_holds_it(cx, cy, r):
    ts = _small_model()
    held = tsfuzzy.EllipsoidContains([cx, cy], r * np.eye(2))
    try:
        ctrl = tsfuzzy.pdc(ts, tsfuzzy.DecayRate(0.1),
                           tsfuzzy.RegionContains([0.0, 0.0]), held)
    except tsfuzzy.InfeasibleError:
        assert not _textbook_feasible(ts, 0.1, np.array([cx, cy]), r * np.eye(2))
        return
    assert _textbook_feasible(ts, 0.1, np.array([cx, cy]), r * np.eye(2))
    t = ctrl.variables[2]['level'].item()
    assert held.peak(ctrl.P) <= t * (1 + 1e-6) + 1e-9 <= 1 + 1e-6
    assert np.linalg.inv(ctrl.P)[0, 0] <= 1 + 1e-9          # {V <= 1} in the box


def test_an_ellipsoid_leaving_the_box_is_refused_with_a_proof():
    with pytest.raises(tsfuzzy.InfeasibleError):
        tsfuzzy.pdc(_small_model(), tsfuzzy.DecayRate(0.1), tsfuzzy.RegionContains([0.0, 0.0]),
                    tsfuzzy.EllipsoidContains([0.9, 0.0], 0.2 * np.eye(2)))


def test_ellipsoid_bad_input_names_the_culprit():
    with pytest.raises(ValueError, match="center must have 2 entries"):
        tsfuzzy.pdc(_small_model(), tsfuzzy.DecayRate(0.1),
                    tsfuzzy.EllipsoidContains([0.1, 0.0, 0.0], np.zeros((3, 0))))
    with pytest.raises(ValueError, match=r"shape must be a finite \(2, k\) matrix"):
        tsfuzzy.EllipsoidContains([0.1, 0.0], np.ones((3, 2)))
    with pytest.raises(ValueError, match="center must be one vector"):
        tsfuzzy.EllipsoidContains(np.zeros((2, 2)), np.zeros((2, 0)))


def _mission(v=2.0):
    wp = np.array([[0.0, 0.0, 0.0], [120.0, 60.0, 60.0], [240.0, -20.0, -45.0]])
    return reference(plan(wp, [40.0, 50.0]), v, AUVParameters())


@pytest.mark.slow
def test_a_segment_chain_is_proven_and_the_nonlinear_vehicle_keeps_to_it():
    p = AUVParameters()
    ref = _mission()
    e0 = np.array([-1.0, 1.0, np.deg2rad(3.0), -0.2, 0.0, 0.0])
    proof = prove_segments(ref, p, e0, BOX)
    assert proof.holds, proof.reason
    K = len(ref.breakpoints) - 1
    assert len(proof.controllers) == K
    # each segment's decay, from numpy eigenvalues of its own vertex closed loops
    for k, ctrl in enumerate(proof.controllers):
        ts = ctrl.ts
        dom = {str(key): b for key, b in ts.domain.items()}
        assert dom['r_d'][1] - dom['r_d'][0] < 1e-4     # the segment's own reference
        for i in range(ts.nrules):
            G = tsfuzzy.closed_loop_matrix(ts, ctrl.gains, i, i)
            M = G.T @ ctrl.P + ctrl.P @ G + 2 * proof.rates[k] * ctrl.P
            assert np.linalg.eigvalsh(0.5 * (M + M.T)).max() <= 1e-9 * np.abs(M).max()
        Pinv = np.linalg.inv(ctrl.P)
        for name, i in (('psie', 2), ('ue', 3), ('re', 5)):
            assert Pinv[i, i] <= BOX[name][1] ** 2 * (1 + 1e-9)
    # the chain: e0 in the first set, every end set plus its jump in the next
    assert float(e0 @ proof.controllers[0].P @ e0) <= proof.levels[0] * (1 + 1e-9)
    rng = np.random.default_rng(0)
    for k, jump in enumerate(junction_jumps(ref)):
        P0, P1 = proof.controllers[k].P, proof.controllers[k + 1].P
        w, V = np.linalg.eigh(np.linalg.inv(P0))
        u = rng.normal(size=(4000, 6))
        u /= np.linalg.norm(u, axis=1, keepdims=True)
        x = jump + (u * np.sqrt(w * proof.ends[k])) @ V.T
        assert np.einsum('ni,ij,nj->n', x, P1, x).max() <= proof.levels[k + 1] * (1 + 1e-6)
    # the nonlinear vehicle under the scheduled gains: V_k within its bound, in the box
    timepts = np.unique(np.concatenate([np.arange(0.0, ref.duration, 0.2), ref.breakpoints]))
    x0 = np.concatenate([initial_state(e0, ref.at(0.0)), [0.0]])
    with warnings.catch_warnings():
        warnings.simplefilter('ignore')
        resp = tsfuzzy.simulate(closed_loop(ref, proof.controllers, p, np.eye(6), np.eye(2)),
                                timepts, x0, breakpoints=ref.breakpoints[1:-1], rtol=1e-8,
                                atol=1e-10, states=['x', 'y', 'psi', 'u', 'v', 'r', 'J'])
    refd = ref.at(timepts)
    errors = tracking_error(resp.states[:6], refd)
    seg = proof.segment_of(timepts)
    V = proof.lyapunov(errors.T, timepts)
    for k in range(K):
        assert V[seg == k].max() <= proof.levels[k] * (1 + 1e-4)
    for name, i in (('psie', 2), ('ue', 3), ('re', 5)):
        assert np.abs(errors[i]).max() < BOX[name][1]
    thrust = commanded_thrust(proof.controllers, refd, errors, p, seg)
    for k in range(K):
        assert np.all(np.abs(thrust[:, seg == k]).max(axis=1)
                      <= proof.thrust_bounds[k] * (1 + 1e-6))
    # a campaign run flies the same scheduled gains: on the nominal plant, the same errors
    cfg = load_config()
    design = CampaignDesign(ref, proof.controllers, p, np.eye(6), np.eye(2), timepts,
                            {'method': 'RK45', 'rtol': 1e-8, 'atol': 1e-10}, BOX,
                            {**cfg['campaign'], 'noise_std': [0.0] * 6}, {})
    e0_deg = e0.copy()
    e0_deg[2] = np.rad2deg(e0[2])
    run = run_one(design, {'mass_scale': [1.0] * 3, 'damping_scale': [1.0] * 3,
                           'current_speed': 0.0, 'current_direction_deg': 0.0,
                           'initial_error': e0_deg.tolist(), 'noise_seed': 0})
    assert run['error_box_respected'] and run['verdict'] == 'certified a posteriori'
    assert run['peak_commanded_Fu_N'] == pytest.approx(np.abs(thrust[0]).max(), rel=1e-3)


def test_a_start_no_segment_design_holds_is_refused_at_its_segment():
    # 20 m of position error with |ue| <= 1 m/s: no set inside the box holds it
    proof = prove_segments(_mission(), AUVParameters(), [-20.0, 20.0, 0, 0, 0, 0], BOX,
                           rates=(0.01,))
    assert not proof.holds and proof.controllers == []
    assert proof.reason.startswith("segment 0 ")


def test_a_jump_outside_the_box_is_refused_before_any_solve(monkeypatch):
    ref = _mission(5.0)
    jumps = junction_jumps(ref)
    j = int(np.argmax(np.abs(jumps[:, 2])))
    small = {**BOX, 'psie': (-0.9 * abs(jumps[j, 2]), 0.9 * abs(jumps[j, 2]))}

    def no_solve(*args, **kw):
        raise AssertionError("a solve was made")
    monkeypatch.setattr(tsfuzzy, 'pdc', no_solve)
    proof = prove_segments(ref, AUVParameters(), np.zeros(6), small)
    assert not proof.holds
    assert proof.reason.startswith(f"the jump at junction {j + 1} alone leaves the validity "
                                   "box (|psie|")


def test_segment_envelope_and_model_are_the_segments_own():
    ref = _mission()
    p = AUVParameters()
    for k in range(len(ref.breakpoints) - 1):
        env = segment_envelope(ref, k)
        t = np.linspace(ref.breakpoints[k], ref.breakpoints[k + 1], 50)
        d = ref.at(t, segment=k)
        for name, (lo, hi) in env.items():
            assert lo <= d[name].min() and d[name].max() <= hi
        ts = segment_model(ref, k, p, BOX)
        assert {str(key): b for key, b in ts.domain.items()}['u_d'] == env['u_d']
        # the blended model against Eq. (12) itself at the segment's reference
        F = sp.lambdify((*ERROR_STATES, *SCHEDULING), error_model(p)[0], 'numpy')
        rng = np.random.default_rng(k)
        for _ in range(50):
            e = np.zeros(6)
            e[:2] = rng.normal(size=2)
            e[2], e[3], e[5] = (rng.uniform(*BOX[n]) for n in ('psie', 'ue', 're'))
            e[4] = rng.normal()
            i = rng.integers(len(t))
            s = np.array([d['u_d'][i], d['v_d'][i], d['r_d'][i]])
            A, _ = ts.blended(e, s)
            assert np.abs(A - np.array(F(*e, *s), dtype=float)).max() < 1e-9
    with pytest.raises(ValueError, match="segment 9 is not a segment"):
        segment_envelope(ref, 9)


def test_prove_segments_bad_input():
    with pytest.raises(ValueError, match="e0 must have the 6 entries"):
        prove_segments(_mission(), AUVParameters(), [0.0, 0.0], BOX)
    with pytest.raises(ValueError, match="box must bound ue"):
        prove_segments(_mission(), AUVParameters(), np.zeros(6), {'re': (-1, 1),
                                                                  'psie': (-1, 1)})


@settings(max_examples=200, deadline=None)
@given(feasible=st.integers(0, 6), start=st.integers(0, 5),
       ends=st.lists(st.floats(0.0, 1.0), min_size=6, max_size=6), last=st.booleans())
def test_rate_search_finds_a_local_minimum_of_the_end_level(feasible, start, ends, last):
    """The rate search against brute force on a synthetic segment: the rates with a design
    a prefix of the grid (as the decay condition makes them), arbitrary end levels."""
    from auv_example.segments import _rate_search
    grid = [0.005, 0.01, 0.02, 0.05, 0.1, 0.3]
    calls = []

    def attempt(a):
        i = grid.index(a)
        calls.append(i)
        return (a, None, 0.5, ends[i], None) if i < feasible else "proven infeasible"

    best, refusals = _rate_search(attempt, grid, start, last)
    assert len(calls) == len(set(calls))                 # no rate solved twice
    assert len(refusals) == sum(i >= feasible for i in calls)
    if feasible == 0:
        assert best is None
        return
    i = grid.index(best[0])
    assert i < feasible
    if last:             # the first rate with a design, at or below the start
        assert i == min(start, feasible - 1)
        return
    # a local minimum: no rate with a design next to it has a smaller end level
    for j in (i - 1, i + 1):
        if 0 <= j < feasible:
            assert ends[j] >= ends[i]
    # on unimodal end levels it is the global minimum over the rates with a design
    e = ends[:feasible]
    m = int(np.argmin(e))
    if all(e[j] > e[j + 1] for j in range(m)) and all(e[j] < e[j + 1]
                                                       for j in range(m, feasible - 1)):
        assert i == m


@pytest.mark.slow
def test_a_mission_the_chain_proves_on_its_first_box_is_flown_without_a_search(monkeypatch):
    """Where the first design proves nothing a priori (its proof search is left out here) and
    the designs per segment prove the mission on the first box, the scheduled gains are
    flown at once: one simulation, no box search; the flight bears the proof out."""
    import copy

    from auv_example import mission

    def unproven(sized, *args, **kw):
        sized.proof = "not sought (test)"
        return sized
    monkeypatch.setattr(mission, 'prove_mission', unproven)
    flights = []
    simulate = tsfuzzy.simulate

    def counted(*args, **kw):
        flights.append(1)
        return simulate(*args, **kw)
    monkeypatch.setattr(tsfuzzy, 'simulate', counted)
    cfg = copy.deepcopy(load_config())
    cfg['mission'].update(waypoints=[[0, 0, 0], [60, 60, 90]], radii=[60.0], v_ref=2.0,
                          dt=0.5)
    cfg['initial']['error'] = [-1.0, 1.0, 3.0, -0.2, 0.0, 0.0]
    r = mission.run_mission(cfg, log=lambda *a: None)
    s = mission.summary(r)
    assert s['verdict'] == 'certified a priori' and s['segments']['flown']
    assert len(flights) == 1
    assert s['sizing']['regrowth'] == [{
        'round': 0, 'box': {k: v[1] for k, v in r.error_box.items()},
        'decay_rate': r.controller.alpha,
        'outcome': 'proven a priori by a design per segment, stayed inside'}]
    chain = r.segments
    k = chain.segment_of(r.timepts)
    V = chain.lyapunov(r.errors.T, r.timepts)
    assert np.all(V <= chain.levels[k] * (1 + 1e-6))
    for name, i in (('psie', 2), ('ue', 3), ('re', 5)):
        assert np.all(np.abs(r.errors[i]) < r.error_box[name][1])
    assert np.all(np.abs(r.commanded) <= chain.thrust_bounds[k].T * (1 + 1e-6))
