"""Semantic oracles, independent of the LMI assembly.

Every relaxation and criterion is checked on what it promises, recomputed with numpy
from the controller's public P and gains alone: the closed-loop Lyapunov inequality in
P form at the vertices and at dense samples of the weight simplex (the double sum
sum_km w_k w_m (A_k - B_k F_m)), the input bound on the level set, the pole region of
the blended closed loops, the region inside the box.  Costs put the designs on the
boundary of what the relaxation admits, so that an unsound relaxation or a wrong
coefficient shows up as a violated inequality somewhere in the simplex.
"""

import numpy as np
import pytest

import tsfuzzy
from tsfuzzy import (
    DecayRate,
    GuaranteedCost,
    HInfinity,
    InputBound,
    LevelCost,
    PoleRegion,
    RegionContains,
    TSSystem,
    pdc,
)


def _model(seed: int, r: int, n: int, m: int = 1, common_B: bool = False, dt: float = 0.0):
    """A random TS model with stabilisable vertices (the weights left free)."""
    rng = np.random.default_rng(seed)
    A = rng.normal(size=(1, n, n)) + 0.6 * rng.normal(size=(r, n, n)) + 0.5 * np.eye(n)
    if dt:
        A = 0.3 * A / max(1.0, np.max(np.abs(np.linalg.eigvals(A))))
        A += 0.8 * np.eye(n)
    B = rng.normal(size=(1, n, m)) + (0.0 if common_B else 0.3 * rng.normal(size=(r, n, m)))
    B = np.broadcast_to(B, (r, n, m)).copy()
    return TSSystem.from_vertices(A, B, weights=_free_weights(r) if r > 1 else None, dt=dt)


def _bank(start: int, count: int, r: int, n: int, m: int = 1, design=None, **kw) -> list:
    """The first `count` random models from seed `start` on for which `design(ts)` returns a
    controller (refusals skipped: the bank holds designs, the refusals are proven elsewhere);
    ``[(ts, ctrl)]``."""
    out = []
    seed = start
    while len(out) < count:
        ts = _model(seed, r, n, m, **kw)
        seed += 1
        try:
            out.append((ts, design(ts)))
        except (tsfuzzy.InfeasibleError, tsfuzzy.CertificateError):
            continue
        assert seed - start < 50 * count, "the bank of random models found too few designs"
    return out


def _free_weights(r: int):
    """Weights of one's own (the relaxations must hold for every convex weight vector)."""
    return lambda x, s: np.full(r, 1.0 / r)


def _simplex(r: int, samples: int = 400, seed: int = 0) -> np.ndarray:
    """Vertices, pair midpoints and random points (Dirichlet, sparse and uniform)."""
    rng = np.random.default_rng(seed)
    eye = np.eye(r)
    mids = [(eye[i] + eye[j]) / 2 for i in range(r) for j in range(i + 1, r)]
    pts = [eye, np.array(mids).reshape(-1, r), rng.dirichlet(np.full(r, 0.3), samples),
           rng.dirichlet(np.ones(r), samples)]
    return np.vstack([p for p in pts if p.size])


def _blend(ts, ctrl, w):
    """Closed loop sum_km w_k w_m (A_k - B_k F_m) and the blended gain F(w)."""
    F = np.einsum('k,kij->ij', w, ctrl.gains)
    Acl = np.einsum('k,kij->ij', w, ts.A) - np.einsum('k,kij->ij', w, ts.B) @ F
    return Acl, F


def _rel_max_eig(M, P) -> float:
    return float(np.linalg.eigvalsh(0.5 * (M + M.T))[-1]) / float(np.linalg.eigvalsh(P)[-1])


def pform_worst(ts, ctrl, alpha: float = 0.0, Q=None, R=None, dt: float = 0.0) -> float:
    """Largest eigenvalue, over the simplex samples, of the closed-loop Lyapunov
    inequality in P form (negative: it holds everywhere sampled), relative to |P|."""
    P = ctrl.P
    worst = -np.inf
    for w in _simplex(ts.nrules):
        Acl, F = _blend(ts, ctrl, w)
        if dt:
            rho2 = np.exp(-2 * alpha * dt)
            M = Acl.T @ P @ Acl - rho2 * P
        else:
            M = Acl.T @ P + P @ Acl + 2 * alpha * P
        if Q is not None:
            M = M + Q + F.T @ R @ F
        worst = max(worst, _rel_max_eig(M, P))
    return worst


RELAX_CASES = [('single', True), ('pairwise', False), ('tuan2001', False),
               ('pairwise', True), ('tuan2001', True)]


@pytest.mark.parametrize("relaxation,common_B", RELAX_CASES)
@pytest.mark.parametrize("r,n,m", [(2, 2, 1), (3, 2, 1), (4, 3, 2)])
def test_decay_and_cost_hold_in_p_form_on_the_simplex(relaxation, common_B, r, n, m):
    alpha = 0.2
    Q, R = np.eye(n), np.eye(m)

    def design(ts):
        return pdc(ts, DecayRate(alpha), GuaranteedCost(Q, R, x0=np.ones(n)),
                   relaxation=relaxation, formulation='general', hints=False)
    for ts, ctrl in _bank(100 * r, 2, r, n, m, design, common_B=common_B):
        assert pform_worst(ts, ctrl, alpha, Q, R) < 0
        assert pform_worst(ts, ctrl, alpha) < 0
        # the cost bound: J <= x0'Px0 = eta (the criterion's promise, from P alone)
        assert ctrl.eta == pytest.approx(float(np.ones(n) @ ctrl.P @ np.ones(n)), rel=1e-9)


def _check_level_cost(ts, ctrl, alpha, Q, R, x0, mu) -> float:
    """numpy checks of a LevelCost + InputBound design; its gamma.  gamma P meets the cost
    inequality over the simplex, x0 lies in x'Px <= 1, every gain's feedback is within mu
    there (sqrt(F_k,i P^-1 F_k,i')), and eta = gamma x0'Px0."""
    gamma = ctrl.variables[1]['gamma'].item()
    scaled = type('Scaled', (), {'P': gamma * ctrl.P, 'gains': ctrl.gains})
    assert pform_worst(ts, scaled, alpha, Q, R) < 0
    assert x0 @ ctrl.P @ x0 <= 1 + 1e-9
    reach = np.sqrt(np.einsum('kij,jl,kil->ki', ctrl.gains, np.linalg.inv(ctrl.P), ctrl.gains))
    assert np.all(reach <= mu * (1 + 1e-7))
    assert ctrl.eta == pytest.approx(gamma * float(x0 @ ctrl.P @ x0), rel=1e-9)
    return gamma


@pytest.mark.parametrize("relaxation,common_B", RELAX_CASES)
def test_level_cost_and_its_input_bound_hold_in_p_form_on_the_simplex(relaxation, common_B):
    """LevelCost beside InputBound at level 1: gamma P meets the cost inequality
    G(w)'(gamma P) + (gamma P) G(w) + 2 alpha gamma P + Q + F(w)'R F(w) < 0 over the simplex,
    x0 lies in x'Px <= 1, every gain's feedback stays within mu there (numpy:
    sqrt(F_k,i P^-1 F_k,i')), and eta = gamma x0'Px0.  Against the level search of
    GuaranteedCost on the same model (InputBound(level='auto'), an independent design):
    the level it certified maps to a LevelCost point with gamma = level, so the optimal
    gamma is no larger."""
    alpha, x0, mu = 0.2, np.array([1.0, -0.5, 0.3]), np.array([4.0, 3.0])
    Q, R = np.eye(3), np.eye(2)

    def design(ts):
        return pdc(ts, DecayRate(alpha), LevelCost(Q, R, x0), InputBound(mu, x0, 1.0),
                   relaxation=relaxation, hints=False)
    for ts, ctrl in _bank(300, 2, 3, 3, 2, design, common_B=common_B):
        gamma = _check_level_cost(ts, ctrl, alpha, Q, R, x0, mu)
        try:
            search = pdc(ts, DecayRate(alpha), GuaranteedCost(Q, R, x0),
                         InputBound(mu, x0, 'auto'), relaxation=relaxation, hints=False)
        except (tsfuzzy.InfeasibleError, tsfuzzy.CertificateError):
            continue
        level = next(c.level for c in search.criteria if isinstance(c, InputBound))
        assert gamma <= level * (1 + 1e-6)


@pytest.mark.parametrize("relaxation,common_B", RELAX_CASES)
def test_an_undecided_level_cost_design_is_lifted_from_the_design_without_it(
        relaxation, common_B, monkeypatch):
    """Every optimising solve and every phase-I solve of the design with LevelCost made to
    fail: pdc still returns the design, from the point of the design without the cost
    with the smallest gamma the certificate accepts at its gains.  Checked with numpy as
    for an optimised design (gamma P meets the cost inequality over the simplex, x0 in
    x'Px <= 1, every gain within mu there, eta = gamma x0'Px0), and gamma is the edge:
    the certificate refuses gamma / 1.1."""
    from tsfuzzy import pipeline

    alpha, x0, mu = 0.2, np.array([1.0, -0.5, 0.3]), np.array([4.0, 3.0])
    Q, R = np.eye(3), np.eye(2)
    real = pipeline.Run._solve

    def failing(self, stage, prob, defaults=None, solver=None):
        res = real(self, stage, prob, defaults, solver)
        if stage != 'phase I' or any(isinstance(c, LevelCost) for c in self.design.criteria):
            return tsfuzzy.ConicResult('solver_error', None, None, None, res.stats)
        return res
    monkeypatch.setattr(pipeline.Run, '_solve', failing)

    def design(ts):
        return pdc(ts, DecayRate(alpha), LevelCost(Q, R, x0), InputBound(mu, x0, 1.0),
                   relaxation=relaxation, hints=False)
    for ts, ctrl in _bank(300, 2, 3, 3, 2, design, common_B=common_B):
        assert ctrl.certificate.passed
        gamma = _check_level_cost(ts, ctrl, alpha, Q, R, x0, mu)
        key = (id(ctrl.criteria[1]), 'gamma')
        below = tsfuzzy.certify(ts, ctrl.criteria, ctrl.relaxation_function, ctrl.P,
                                ctrl.gains, {key: np.array([[gamma / 1.1]])})
        assert not below.passed


@pytest.mark.parametrize("relaxation", ['pairwise', 'tuan2001'])
def test_discrete_decay_and_cost_hold_in_p_form(relaxation):
    dt = 0.1
    Q, R = np.eye(2), np.eye(1)

    def design(ts):
        return pdc(ts, DecayRate(0.1), GuaranteedCost(Q, R, x0=[1.0, 0.5]),
                   relaxation=relaxation, hints=False)
    for ts, ctrl in _bank(10, 3, 3, 2, design=design, dt=dt):
        assert pform_worst(ts, ctrl, 0.1, Q, R, dt=dt) < 0


@pytest.mark.parametrize("seed", range(3))
def test_input_bound_holds_on_its_level_set(seed):
    x0 = np.array([1.0, -0.5])
    mu = np.array([3.0, 2.0])

    def design(ts):
        return pdc(ts, DecayRate(0.1), GuaranteedCost(np.eye(2), np.eye(2), x0=x0),
                   InputBound(mu, x0, level='auto'), relaxation='pairwise', hints=False)
    ((ts, ctrl),) = _bank(20 + 7 * seed, 1, 3, 2, 2, design)
    level = next(c.level for c in ctrl.criteria if isinstance(c, InputBound))
    assert float(x0 @ ctrl.P @ x0) <= level * (1 + 1e-9)
    # points on the boundary of x'Px <= level, every rule gain and blended gains
    rng = np.random.default_rng(seed)
    d = rng.normal(size=(2000, 2))
    x = d / np.sqrt(np.einsum('ni,ij,nj->n', d, ctrl.P, d))[:, None] * np.sqrt(level)
    u = np.abs(np.einsum('kij,nj->nki', ctrl.gains, x))          # (N, r, m)
    assert np.all(u.max(axis=(0, 1)) <= mu * (1 + 1e-6))
    assert pform_worst(ts, ctrl, 0.1) < 0


@pytest.mark.parametrize("seed", range(3))
def test_pole_region_holds_for_blended_closed_loops(seed):
    region = PoleRegion(alpha=0.5, radius=8.0)
    ((ts, ctrl),) = _bank(30 + 7 * seed, 1, 3, 2,
                          design=lambda ts: pdc(ts, region, relaxation='pairwise', hints=False))
    for w in _simplex(ts.nrules):
        eig = np.linalg.eigvals(_blend(ts, ctrl, w)[0])
        assert np.all(region.contains(eig)), (w, eig)


@pytest.mark.parametrize("seed", range(3))
def test_hinfinity_bounded_real_inequality_in_p_form(seed):
    E, C, D = np.array([[0.0], [1.0]]), np.eye(2), np.array([[0.0], [0.3]])
    ((ts, ctrl),) = _bank(40 + 7 * seed, 1, 2, 2, design=lambda ts: pdc(
        ts, HInfinity(E=E, C=C, D=D), relaxation='pairwise', hints=False))
    g = ctrl.gamma ** 2
    for w in _simplex(ts.nrules):
        Acl, F = _blend(ts, ctrl, w)
        Ccl = C - D @ F
        M = np.block([[Acl.T @ ctrl.P + ctrl.P @ Acl + Ccl.T @ Ccl, ctrl.P @ E],
                      [E.T @ ctrl.P, -g * np.eye(1)]])
        assert np.linalg.eigvalsh(M)[-1] < 0
    # the gain is not larger than promised: a simulated L2 ratio at the first vertex
    Acl, F = _blend(ts, ctrl, np.eye(ts.nrules)[0])
    freq = np.logspace(-2, 3, 400)
    peak = max(np.linalg.norm((C - D @ F) @ np.linalg.solve(1j * f * np.eye(2) - Acl, E), 2)
               for f in freq)
    assert peak <= ctrl.gamma * (1 + 1e-6)


def test_region_contains_is_inside_the_box_and_holds_x0(pendulum):
    ts = tsfuzzy.tssys(pendulum['A'], pendulum['B'], pendulum['states'], ['u'],
                       pendulum['domain'])
    x0 = np.array([[0.5, 0.0], [-0.3, 0.8]])
    ctrl = pdc(ts, DecayRate(0.3), RegionContains(x0, level=1.0))
    assert np.all(np.einsum('ni,ij,nj->n', x0, ctrl.P, x0) <= 1.0 + 1e-9)
    extents = np.sqrt(np.diag(np.linalg.inv(ctrl.P)))
    for i, _, lo, hi in ts.state_bounds():
        assert extents[i] <= min(-lo, hi) * (1 + 1e-9)


def _unstabilisable():
    """Two rules, B_1 = -B_2: at w = (1/2, 1/2) the PDC closed loop is the unstable average
    A whatever the gains, so no sound relaxation can be feasible."""
    A = np.array([[[1.0, 0.5], [0.0, -1.0]]] * 2)
    B = np.array([[[1.0], [1.0]], [[-1.0], [-1.0]]])
    return TSSystem.from_vertices(A, B, [tsfuzzy.Premise('x0', bounds=(-1, 1))])


@pytest.mark.parametrize("name", sorted(set(tsfuzzy.RELAXATIONS) - {'single'}))
def test_no_sound_relaxation_stabilises_the_unstabilisable(name):
    with pytest.raises(tsfuzzy.InfeasibleError):
        pdc(_unstabilisable(), DecayRate(0.1), relaxation=name, hints=False)


@pytest.mark.parametrize("scale", [1.1, 10.0])
def test_the_oracle_catches_an_unsound_relaxation(scale):
    """A Tuan 2001 coefficient made larger: the certificate, built by the same assembly,
    passes; the P-form oracle refutes it at the midpoint of the simplex."""
    def unsound(T, r, overlap):
        out = tsfuzzy.single(T, r, overlap)
        c = scale * 2.0 / (r - 1)
        return out + [(f"T[{k},{m}]", c * T(k, k) + T(k, m) + T(m, k), True)
                      for k in range(r) for m in range(r) if m != k]
    ts = _unstabilisable()
    ctrl = pdc(ts, DecayRate(0.1), relaxation=unsound, hints=False)
    assert ctrl.certificate.passed
    assert pform_worst(ts, ctrl, 0.1) > 0


def test_polya_zero_is_the_pairwise_relaxation():
    ts = _bank(500, 1, 3, 2, design=lambda ts: pdc(ts, DecayRate(0.1), hints=False))[0][0]
    blocks = {}

    def T(k, m):
        return blocks.setdefault((k, m), np.random.default_rng(10 * k + m).normal(size=(2, 2)))
    a = tsfuzzy.pairwise(T, ts.nrules, ts.overlap)
    b = tsfuzzy.polya(0)(T, ts.nrules, ts.overlap)
    assert [n for n, _, _ in a] == [n for n, _, _ in b]
    assert [s for _, _, s in a] == [s for _, _, s in b]
    for (_, Ma, _), (_, Mb, _) in zip(a, b, strict=True):
        assert np.allclose(Ma + Ma.T, Mb + Mb.T)


def _largest_decay(ts, relaxation) -> float:
    return tsfuzzy.search.bisect(
        lambda a: tsfuzzy.is_feasible(ts, DecayRate(a), relaxation=relaxation), 0.0, 8.0, 0.02) \
        or 0.0


@pytest.mark.parametrize("seed", range(2))
def test_polya_feasible_sets_are_nested_and_sound(seed):
    """The largest decay rate is non-decreasing in the degree, and every Pólya design
    holds in P form on the simplex (the oracle)."""
    ts = _model(600 + seed, 3, 2)
    rates = [_largest_decay(ts, tsfuzzy.polya(d)) for d in (0, 1, 2)]
    assert rates[0] <= rates[1] + 0.02 and rates[1] <= rates[2] + 0.02
    assert rates[0] == pytest.approx(_largest_decay(ts, 'pairwise'), abs=0.02)
    for d in (1, 2):
        if rates[d] > 0.05:
            alpha = 0.9 * rates[d]
            ctrl = pdc(ts, DecayRate(alpha), relaxation=tsfuzzy.polya(d), hints=False)
            assert ctrl.relaxation == f"polya({d})"
            assert pform_worst(ts, ctrl, alpha) < 0


@pytest.mark.parametrize("d", [1, 3])
def test_no_polya_degree_stabilises_the_unstabilisable(d):
    with pytest.raises(tsfuzzy.InfeasibleError):
        pdc(_unstabilisable(), DecayRate(0.1), relaxation=tsfuzzy.polya(d), hints=False)


def test_polya_search_says_which_degree_it_used():
    ts = _model(700, 3, 2)
    ctrl = pdc(ts, DecayRate(0.1), relaxation='polya')
    assert ctrl.relaxation.startswith('polya(') and ctrl.certificate.passed
    with pytest.raises(tsfuzzy.InfeasibleError, match="no degree up to 6"):
        pdc(_unstabilisable(), DecayRate(0.1), relaxation='polya')


@pytest.mark.parametrize("bad", [-1, 1.5, True, "2"])
def test_polya_bad_degree_names_it(bad):
    with pytest.raises(ValueError, match="polya: the degree d must be a non-negative integer"):
        tsfuzzy.polya(bad)
