"""The structured interior-point method on a bank of SDPs with known answers."""

import control
import numpy as np
import pytest
import scipy.linalg
import scipy.sparse as sps
from hypothesis import given, settings
from hypothesis import strategies as st

import tsfuzzy
from tsfuzzy import (
    DecayRate,
    GuaranteedCost,
    InfeasibleError,
    TSSystem,
    pdc,
    solve_clarabel,
    solve_ipm,
)
from tsfuzzy.conic import ConicProblem, svec
from tsfuzzy.lmi import LMIProblem


@settings(max_examples=10, deadline=None)
@given(seed=st.integers(0, 2 ** 31 - 1), n=st.integers(1, 6))
def test_trace_above_a_matrix(seed, n):
    """min trace X s.t. X >= M: the optimum is trace M (X = M)."""
    rng = np.random.default_rng(seed)
    G = rng.normal(size=(n, n))
    M = G @ G.T - 0.5 * np.eye(n)
    lmi = LMIProblem()
    X = lmi.symmetric(n)
    lmi.psd(X - M)
    lmi.minimize(lmi.trace(X))
    res = solve_ipm(lmi.conic())
    assert res.status == 'optimal'
    assert res.objective == pytest.approx(np.trace(M), rel=1e-6, abs=1e-6)


def test_lyapunov_optimum_is_the_lyapunov_solution():
    """min trace X s.t. A X + X A' + I <= 0: X solves the Lyapunov equation."""
    rng = np.random.default_rng(3)
    A = rng.normal(size=(5, 5)) - 4 * np.eye(5)
    lmi = LMIProblem()
    X = lmi.symmetric(5)
    lmi.psd(-(A @ X + X @ A.T) - np.eye(5))
    lmi.minimize(lmi.trace(X))
    res = solve_ipm(lmi.conic())
    Xl = scipy.linalg.solve_continuous_lyapunov(A, -np.eye(5))
    assert res.status.startswith('optimal')
    assert res.objective == pytest.approx(np.trace(Xl), rel=1e-6)


def test_linear_program_as_scalar_blocks():
    lmi = LMIProblem()
    x, y = lmi.scalar(), lmi.scalar()
    lmi.psd(x - 2.0 * np.ones((1, 1)))
    lmi.psd(y + 1.0 * np.ones((1, 1)))
    lmi.psd(x + y - 0.5 * np.ones((1, 1)))
    lmi.minimize(3.0 * x + y)
    res = solve_ipm(lmi.conic())
    assert res.status == 'optimal' and res.objective == pytest.approx(5.0, abs=1e-6)


@pytest.mark.parametrize("seed", range(4))
def test_random_sdps_agree_with_clarabel(seed):
    """Block SDPs with strictly feasible primal and dual (built so): same optimum."""
    prob = _random_sdp(seed)
    ref, res = solve_clarabel(prob), solve_ipm(prob)
    assert res.status == 'optimal'
    assert res.objective == pytest.approx(ref.objective, rel=1e-6)


def test_designs_with_the_ipm_are_certified_and_agree_with_riccati():
    rng = np.random.default_rng(5)
    A, B = rng.normal(size=(4, 4)), rng.normal(size=(4, 2))
    x0 = rng.normal(size=4)
    K, S, _ = control.lqr(A, B, np.eye(4), np.eye(2))
    ts = TSSystem.from_vertices(A[None], B[None], [])
    ctrl = pdc(ts, GuaranteedCost(np.eye(4), np.eye(2), x0), solver='ipm')
    assert ctrl.solver_stats['backend'] == 'ipm' and ctrl.certificate.passed
    assert ctrl.eta == pytest.approx(x0 @ S @ x0, rel=1e-3)


def test_pairwise_design_with_the_ipm_matches_clarabel():
    z = tsfuzzy.Premise('x0', bounds=(-1, 1))
    A = np.array([[[2.0, -10.0], [1.0, 0.0]], [[-5.0, -10.0], [1.0, 0.0]]])
    B = np.array([[[1.0], [0.0]], [[2.0], [0.0]]])
    ts = TSSystem.from_vertices(A, B, [z])
    crit = (DecayRate(0.1), GuaranteedCost(np.eye(2), np.eye(1), [0.5, 0.5]))
    ref = pdc(ts, *crit)
    ctrl = pdc(ts, *crit, solver='ipm')
    assert ctrl.certificate.passed
    assert ctrl.eta == pytest.approx(ref.eta, rel=1e-4)


def test_infeasible_problems_are_still_proven_with_the_ipm():
    ts = TSSystem.from_vertices(np.array([[[1.0, 0.0], [0.0, -1.0]]]),
                                np.array([[0.0], [1.0]]), [])
    with pytest.raises(InfeasibleError) as err:
        pdc(ts, DecayRate(0.1), solver='ipm')
    assert err.value.certificate.valid


def test_unknown_setting():
    lmi = LMIProblem()
    t = lmi.scalar()
    lmi.psd(t)
    with pytest.raises(ValueError, match="unknown ipm setting 'tolerance'"):
        solve_ipm(lmi.conic(), {'tolerance': 1e-6})


def test_default_solver_is_the_ipm_from_eight_rules():
    rng = np.random.default_rng(2)
    prem = [tsfuzzy.Premise(f"s{i}", bounds=(-1, 1)) for i in range(3)]
    A = -2 * np.eye(2) + 0.3 * rng.normal(size=(8, 2, 2))
    B = np.array([[0.0], [1.0]]) * (1 + 0.1 * rng.uniform(-1, 1, (8, 1, 1)))
    ts = TSSystem.from_vertices(A, B, prem, scheduling=["s0", "s1", "s2"])
    crit = (DecayRate(0.2), GuaranteedCost(np.eye(2), np.eye(1), [0.5, 0.5]))
    auto = pdc(ts, *crit)
    assert auto.solver_stats['backend'] == 'ipm' and auto.certificate.passed
    forced = pdc(ts, *crit, solver='clarabel')
    assert forced.solver_stats['backend'] == 'clarabel'
    assert auto.eta == pytest.approx(forced.eta, rel=1e-4)
    common = TSSystem.from_vertices(A, B[0], prem, scheduling=["s0", "s1", "s2"])
    assert pdc(common, *crit).solver_stats['backend'] == 'ipm'
    small = TSSystem.from_vertices(A[:4], B[:4], prem[:2], scheduling=["s0", "s1"])
    assert pdc(small, *crit).solver_stats['backend'] == 'clarabel'


@pytest.mark.parametrize("case", ["infeasible", "unbounded"])
def test_ill_posed_problems_are_never_reported_optimal(case):
    """No optimum exists: the IPM must not claim one (pdc then decides with Clarabel)."""
    lmi = LMIProblem()
    t = lmi.scalar()
    lmi.psd(t - np.ones((1, 1)))                 # t >= 1
    if case == "infeasible":
        lmi.psd(-t)                              # t <= 0
        lmi.minimize(t)
    else:
        lmi.minimize(-1.0 * t)                   # t unbounded above
    res = solve_ipm(lmi.conic(), {'max_iter': 60})
    assert not res.status.startswith('optimal')


@pytest.mark.slow
@pytest.mark.parametrize("seed", range(6))
def test_default_ipm_decides_like_clarabel_on_random_multi_rule_designs(seed):
    """solver=None (the IPM from 8 rules) against Clarabel on random 8- and 16-rule
    models, common or distinct B: the same outcome (certified / InfeasibleError /
    CertificateError) and, when certified, the same eta to 1e-3."""
    rng = np.random.default_rng(100 + seed)
    q, n, m = 3 + seed % 2, 3, 1 + seed % 2
    r = 2 ** q
    A = 0.5 * rng.normal(size=(n, n)) - np.eye(n) + 0.3 * rng.normal(size=(r, n, n))
    B = rng.normal(size=(n, m)) + (0.2 * rng.normal(size=(r, n, m)) if seed % 3 else 0.0)
    prem = [tsfuzzy.Premise(f"x{i % n}", bounds=(-1, 1)) for i in range(q)]
    ts = TSSystem.from_vertices(A, B, prem)
    crit = (DecayRate(0.2), GuaranteedCost(np.eye(n), np.eye(m), rng.normal(size=n)))

    def outcome(solver):
        try:
            ctrl = pdc(ts, *crit, solver=solver, hints=False)
        except (tsfuzzy.InfeasibleError, tsfuzzy.CertificateError) as err:
            return type(err).__name__, None
        assert ctrl.certificate.passed
        return 'certified', ctrl.eta
    auto, ref = outcome(None), outcome('clarabel')
    assert auto[0] == ref[0]
    if ref[1] is not None:
        assert auto[1] == pytest.approx(ref[1], rel=1e-3)


def _random_sdp(seed):
    """A block SDP with strictly feasible primal and dual (built so), in conic form."""
    rng = np.random.default_rng(seed)
    nv, blocks = 8, [4, 6, 1, 3]
    cols, b, q = [], [], np.zeros(nv)
    for p in blocks:
        As = [(lambda G: G + G.T)(rng.normal(size=(p, p))) for _ in range(nv)]
        X0 = (lambda G: G @ G.T + np.eye(p))(rng.normal(size=(p, p)))
        cols.append(np.column_stack([svec(A) for A in As]))
        b.append(svec(3 * np.eye(p)))
        q -= np.array([np.sum(A * X0) for A in As])
    A = sps.csc_matrix(np.vstack(cols))
    return ConicProblem(A, np.concatenate(b), q, tuple(blocks), (False,) * len(blocks),
                        ('',) * len(blocks), np.ones(nv), np.ones(A.shape[0]))


@settings(max_examples=12, deadline=None)
@given(seed=st.integers(0, 2 ** 31 - 1), stop_gap=st.sampled_from([1e-3, 1e-4, 1e-5]))
def test_early_stop_is_strictly_feasible_and_near_the_optimum(seed, stop_gap):
    """stop_gap: the point is interior (every slack block positive definite by numpy's
    eigenvalues, not by the solver's word) and its objective lies between Clarabel's
    optimum and (1 + stop_gap) times it."""
    from tsfuzzy.conic import smat
    prob = _random_sdp(seed)
    ref = solve_clarabel(prob, {'tol_gap_rel': 1e-10, 'tol_gap_abs': 1e-10})
    res = solve_ipm(prob, {'stop_gap': stop_gap})
    assert res.status == 'optimal' and res.stats['stop'] == 'gap'
    slack = prob.b - prob.A @ res.x
    for i, p in enumerate(prob.sizes):
        S = smat(slack[prob.block_rows(i)], p)
        assert np.linalg.eigvalsh(S)[0] > 0
    opt = ref.objective
    assert opt - 1e-7 * abs(opt) <= res.objective <= opt + stop_gap * abs(opt)


@pytest.mark.parametrize("bad", [-1.0, 0.0, float('nan'), 'small'])
def test_bad_stop_gap_is_refused(bad):
    with pytest.raises(ValueError, match="stop_gap"):
        solve_ipm(_random_sdp(0), {'stop_gap': bad})


def _eight_rule_design(seed, m):
    """A random 3-state, 8-rule model with a B per rule, and its criteria."""
    rng = np.random.default_rng(seed)
    n, r = 3, 8
    A = 0.5 * rng.normal(size=(n, n)) - np.eye(n) + 0.3 * rng.normal(size=(r, n, n))
    B = rng.normal(size=(n, m)) + 0.2 * rng.normal(size=(r, n, m))
    prem = [tsfuzzy.Premise(f"x{i}", bounds=(-1, 1)) for i in range(3)]
    crit = (DecayRate(0.05), GuaranteedCost(np.eye(n), np.eye(m), rng.normal(size=n)))
    return TSSystem.from_vertices(A, B, prem), crit


@pytest.mark.parametrize("seed", range(4))
def test_default_designs_take_one_solve_and_match_clarabel(seed):
    """From 8 rules the default (the IPM) returns its early-stopped point when it
    certifies: one solve, certified, eta within the 1e-4 back-off of Clarabel's
    two-solve answer; the statistics say which path was taken."""
    ts, crit = _eight_rule_design(200 + seed, 1 + seed % 2)
    try:
        ref = pdc(ts, *crit, solver='clarabel', hints=False)
    except InfeasibleError:
        with pytest.raises(InfeasibleError):
            pdc(ts, *crit, hints=False)
        return
    ours = pdc(ts, *crit, hints=False)
    assert ours.solver_stats['backend'] == 'ipm' and ours.certificate.passed
    assert ours.solver_stats['path'] == 'one solve'
    assert [s['stage'] for s in ours.solver_stats['stages']] == ['optimise']
    assert ref.solver_stats['path'] == 'back-off'
    assert abs(ours.eta - ref.eta) <= 1e-4 * ref.eta


def test_a_failed_ipm_solve_ends_with_clarabels_answer():
    """An IPM stopped after three iterations (iteration limit): Clarabel solves the same
    problem next (no phase I is needed when it succeeds), and the eta is Clarabel's."""
    ts, crit = _eight_rule_design(203, 1)
    ref = pdc(ts, *crit, solver='clarabel', hints=False)
    ctrl = pdc(ts, *crit, solver='ipm', solver_settings={'max_iter': 3}, hints=False)
    stages = [(s['stage'], s['backend']) for s in ctrl.solver_stats['stages']]
    assert stages[0] == ('optimise', 'ipm') and stages[1] == ('optimise', 'clarabel')
    assert ('phase I', 'clarabel') not in stages
    assert ctrl.certificate.passed
    assert abs(ctrl.eta - ref.eta) <= 1e-3 * ref.eta


@settings(max_examples=10, deadline=None)
@given(seed=st.integers(0, 2 ** 31 - 1))
def test_infeasible_lyapunov_lmis_are_left_early_as_diverging(seed):
    """A X + X A' < 0, X >= I with an unstable A (an eigenvalue with positive real part,
    checked with numpy) has no solution: the IPM stops early ('diverging', never
    optimal), and both its dual points (the grown X at DIVERGED and at RAY_LIMIT) are
    proofs that numpy's check accepts; a stable A is solved."""
    rng = np.random.default_rng(seed)
    A = rng.normal(size=(3, 3))
    unstable = np.linalg.eigvals(A).real.max() > 1e-3
    stable = np.linalg.eigvals(A).real.max() < -1e-3
    lmi = LMIProblem()
    X = lmi.symmetric(3)
    lmi.psd(-(A @ X + X @ A.T) - np.eye(3))
    lmi.psd(X - np.eye(3))
    lmi.minimize(lmi.trace(X))
    res = solve_ipm(lmi.conic())
    if unstable:
        assert res.status == 'solver_error' and res.stats['stop'] == 'diverging'
        assert res.stats['iterations'] < 40
        assert len(res.rays) == 1
        from tsfuzzy.infeasibility import verify_infeasibility
        assert all(verify_infeasibility(lmi.conic(), z).valid for z in (res.z, *res.rays))
    elif stable:
        assert res.status.startswith('optimal')


@settings(max_examples=30, deadline=None)
@given(seed=st.integers(0, 2 ** 31 - 1), sizes=st.lists(st.integers(1, 7), min_size=1,
                                                        max_size=8))
def test_stacked_svec_and_smat_are_the_per_matrix_maps_and_groups_cover_every_row(seed, sizes):
    """svec/smat of a stack equal the maps of each matrix (the inner product trace(A B) kept),
    and ConicProblem.rows_by_size lists every row of every block once, each block's rows in
    order, grouped by size (the batched eigendecompositions of the IPM and of the
    infeasibility check rest on both)."""
    from tsfuzzy.conic import smat
    rng = np.random.default_rng(seed)
    p = sizes[0]
    G = rng.normal(size=(5, p, p))
    M = G + G.transpose(0, 2, 1)
    stacked = svec(M)
    assert stacked.shape == (5, p * (p + 1) // 2)
    for k in range(5):
        assert np.array_equal(stacked[k], svec(M[k]))
        assert np.array_equal(smat(stacked, p)[k], smat(svec(M[k]), p))
        assert float(svec(M[k]) @ svec(M[(k + 1) % 5])) == pytest.approx(
            float(np.trace(M[k] @ M[(k + 1) % 5])), rel=1e-12, abs=1e-12)
    assert np.allclose(smat(stacked, p), M, rtol=0, atol=1e-12)
    rows = sum(q * (q + 1) // 2 for q in sizes)
    prob = ConicProblem(sps.csc_matrix(np.ones((rows, 1))), np.zeros(rows), np.zeros(1),
                        tuple(sizes), (False,) * len(sizes),
                        tuple(f"S{i}" for i in range(len(sizes))), np.ones(1), np.ones(rows))
    groups = prob.rows_by_size()
    assert [q for q, _ in groups] == sorted(set(sizes))
    assert sorted(np.concatenate([r.ravel() for _, r in groups]).tolist()) == list(range(rows))
    for q, r in groups:
        blocks = [i for i, size in enumerate(sizes) if size == q]
        assert r.shape == (len(blocks), q * (q + 1) // 2)
        for i, row in zip(blocks, r, strict=True):
            block = prob.block_rows(i)
            assert row.tolist() == list(range(block.start, block.stop))


def _uncontrollable_mode_design(seed):
    """A random 3-state, 8-rule model whose third state is a mode at ``lam < 0`` that u
    cannot move (``x3' = lam x3`` in every rule), a RegionContains of a random point."""
    rng = np.random.default_rng(seed)
    r, lam = 8, -rng.uniform(0.2, 2.0)
    A = np.zeros((r, 3, 3))
    A[:, :2, :2] = np.array([[0.0, 1.0], [1.0, 0.0]]) + 0.2 * rng.normal(size=(r, 2, 2))
    A[:, :2, 2] = 0.3 * rng.normal(size=(r, 2))
    A[:, 2, 2] = lam
    B = np.zeros((r, 3, 1))
    B[:, :2, 0] = np.array([0.0, 1.0]) + 0.1 * rng.normal(size=(r, 2))
    prem = [tsfuzzy.Premise(f"x{i}", bounds=(-1, 1)) for i in range(3)]
    box = {f"x{i}": (-1.0, 1.0) for i in range(3)}
    return (TSSystem.from_vertices(A, B, prem), lam,
            tsfuzzy.RegionContains(rng.uniform(-0.3, 0.3, size=3), box=box))


def _recorded_solves(monkeypatch) -> list:
    """Every solve of the pipeline from now on: ``(solver, status, stop)``."""
    import tsfuzzy.pipeline as pipeline
    seen, solve = [], pipeline.solve

    def recorded(prob, name, settings):
        res = solve(prob, name, settings)
        seen.append((name, res.status, res.stats.get('stop')))
        return res
    monkeypatch.setattr(pipeline, 'solve', recorded)
    return seen


@settings(max_examples=15, deadline=None)
@given(seed=st.integers(0, 2 ** 31 - 1), factor=st.floats(0.5, 1.5))
def test_a_diverging_ipm_run_proves_only_what_clarabel_cannot_solve(seed, factor):
    """The diverging IPM run's X is checked as a proof (a design with fixed constants).
    Theory: beyond the uncontrollable mode's rate ``-lam`` no design exists, so the default
    pipeline must prove it.  Below it, wherever the default raises InfeasibleError,
    Clarabel (through the whole pipeline, phase I included) must not certify a design."""
    ts, lam, region = _uncontrollable_mode_design(seed)
    decay = DecayRate(-factor * lam)
    if factor > 1.0:
        with pytest.raises(InfeasibleError) as err:
            pdc(ts, decay, region, hints=False)
        assert err.value.certificate.valid and err.value.certificate.gap < 0
        return
    try:
        ctrl = pdc(ts, decay, region, hints=False)
    except InfeasibleError:
        with pytest.raises((InfeasibleError, tsfuzzy.CertificateError)):
            pdc(ts, decay, region, solver='clarabel', hints=False)
    else:
        assert ctrl.certificate.passed


def test_a_diverging_ipm_run_alone_is_the_proof(monkeypatch):
    """Beyond the uncontrollable mode's rate the IPM's diverging run is the only solve: its
    X, projected, is the certificate (no Clarabel run, no phase I)."""
    ts, lam, region = _uncontrollable_mode_design(11)
    solves = _recorded_solves(monkeypatch)
    with pytest.raises(InfeasibleError) as err:
        pdc(ts, DecayRate(-1.1 * lam), region, hints=False)
    assert solves == [('ipm', 'solver_error', 'diverging')]
    assert err.value.certificate.valid


def test_a_stalled_ipm_run_is_backed_off_without_clarabel(monkeypatch):
    """The AUV's first segment design of an 8 m/s continuous-curvature mission: the IPM's
    gap stops closing near 2e-4 while its point stays strictly feasible.  It ends there
    'stall' (optimal_inaccurate): the point's slack blocks are positive definite (numpy),
    its objective within STALL_GAP * stop_gap of Clarabel's tight optimum, and the design
    is certified from an IPM back-off, with no Clarabel run."""
    import tsfuzzy.pipeline as pipeline
    from auv_example.dubins import cc_plan
    from auv_example.reference import reference
    from auv_example.segments import prove_segments
    from auv_example.vehicle import AUVParameters
    from tsfuzzy.conic import smat
    from tsfuzzy.ipm import STALL_GAP

    params = AUVParameters()
    wp = np.array([[0.0, 0, 0], [600, 240, 45], [1200, -160, -30]])
    wp[:, 2] = np.deg2rad(wp[:, 2])
    ref = reference(cc_plan(wp, [150.0, 150.0], 0.5), 8.0, params, sway='dynamic')
    box = {'re': (-0.4, 0.4), 'ue': (-2.4, 2.4), 'psie': (-np.pi / 4, np.pi / 4)}
    design = []

    class _First(Exception):
        pass

    def first(*args, **kwargs):
        design.append((args, kwargs))
        raise _First
    with monkeypatch.context() as m:
        m.setattr(tsfuzzy, 'pdc', first)
        with pytest.raises(_First):
            prove_segments(ref, params, [-3, 3, np.deg2rad(5), -0.5, 0, 0], box, rates=(0.005,))
    runs, solve = [], pipeline.solve

    def recorded(prob, name, settings):
        res = solve(prob, name, settings)
        runs.append((prob, name, settings, res))
        return res
    monkeypatch.setattr(pipeline, 'solve', recorded)
    args, kwargs = design[0]
    ctrl = pdc(*args, **kwargs)
    assert ctrl.certificate.passed
    assert [name for _, name, _, _ in runs] == ['ipm', 'ipm']
    prob, _, settings, res = runs[0]
    assert res.status == 'optimal_inaccurate' and res.stats['stop'] == 'stall'
    slack = prob.b - prob.A @ res.x
    for i, p in enumerate(prob.sizes):
        assert np.linalg.eigvalsh(smat(slack[prob.block_rows(i)], p))[0] > 0
    opt = solve_clarabel(prob, {'tol_gap_rel': 1e-10, 'tol_gap_abs': 1e-10}).objective
    gap = STALL_GAP * settings['stop_gap']
    assert opt - 1e-6 * abs(opt) <= res.objective <= opt + gap * abs(opt)
