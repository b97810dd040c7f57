"""H-infinity and pole-region criteria against independent computations.

Oracles: the optimal state-feedback H-infinity level from a bisection on the
Hamiltonian of the H-infinity Riccati equation (written here, not taken from
tsfuzzy), the closed-loop H-infinity norm from a frequency sweep, and the
eigenvalues of every vertex closed loop from numpy.
"""

import numpy as np
import pytest
import scipy.linalg
import scipy.optimize
from hypothesis import given, settings
from hypothesis import strategies as st

import tsfuzzy
from tsfuzzy import GuaranteedCost, HInfinity, InfeasibleError, PoleRegion, TSSystem, pdc


def riccati_level(A, B, E, C, D, rtol=1e-7):
    """inf gamma with a stabilising P >= 0 of A'P + PA + C'C - P(B R^-1 B' - E E'/g^2)P = 0
    (R = D'D, D'C = 0): the optimal state-feedback L2 gain."""
    R = D.T @ D
    n = A.shape[0]

    def ok(g):
        G = B @ np.linalg.solve(R, B.T) - E @ E.T / g ** 2
        w, V = scipy.linalg.eig(np.block([[A, -G], [-C.T @ C, -A.T]]))
        if np.min(np.abs(w.real)) < 1e-9 * max(1.0, np.abs(w).max()):
            return False
        Vs = V[:, w.real < 0]
        if Vs.shape[1] != n or np.linalg.cond(Vs[:n]) > 1e12:
            return False
        P = np.real(Vs[n:] @ np.linalg.inv(Vs[:n]))
        return np.linalg.eigvalsh(0.5 * (P + P.T)).min() > -1e-9

    lo, hi = 1e-6, 1e6
    while hi / lo > 1 + rtol:
        mid = np.sqrt(lo * hi)
        lo, hi = (lo, mid) if ok(mid) else (mid, hi)
    return hi


def hinf_norm(A, E, C):
    """Peak of the largest singular value of C (jw - A)^-1 E over frequency (sweep, refined)."""
    n = A.shape[0]

    def sig(w):
        return np.linalg.svd(C @ np.linalg.solve(1j * w * np.eye(n) - A, E), compute_uv=False)[0]

    ws = np.concatenate([[0.0], np.logspace(-4, 4, 3000)])
    vals = np.array([sig(w) for w in ws])
    i = int(np.argmax(vals))
    if 0 < i < len(ws) - 1:
        res = scipy.optimize.minimize_scalar(lambda w: -sig(w), bounds=(ws[i - 1], ws[i + 1]),
                                             method='bounded')
        return max(vals[i], -res.fun)
    return vals[i]


def _plant(seed):
    rng = np.random.default_rng(seed)
    n, m, nw = int(rng.integers(2, 5)), int(rng.integers(1, 3)), int(rng.integers(1, 3))
    A = rng.normal(size=(n, n))
    B = rng.normal(size=(n, m))
    E = rng.normal(size=(n, nw))
    C = np.vstack([0.5 * rng.normal(size=(n, n)), np.zeros((m, n))])
    D = np.vstack([np.zeros((n, m)), rng.uniform(0.3, 2.0) * np.eye(m)])
    return A, B, E, C, D


@settings(max_examples=15, deadline=None)
@given(st.integers(0, 10_000))
def test_one_rule_hinfinity_is_the_riccati_optimum(seed):
    A, B, E, C, D = _plant(seed)
    ctrl = pdc(TSSystem.from_vertices(A[None], B, []), HInfinity(E, C, D))
    assert ctrl.certificate.passed
    gamma = riccati_level(A, B, E, C, D)
    assert ctrl.gamma == pytest.approx(gamma, rel=1e-2)
    assert ctrl.gamma >= gamma * (1 - 1e-6)          # no design beats the optimum
    F = ctrl.gains[0]                                # and the design achieves its bound
    assert hinf_norm(A - B @ F, E, C - D @ F) <= ctrl.gamma * (1 + 1e-6)


def test_enforced_level_is_met_and_a_level_below_the_optimum_is_refused():
    A, B, E, C, D = _plant(3)
    ts = TSSystem.from_vertices(A[None], B, [])
    gamma = riccati_level(A, B, E, C, D)
    ctrl = pdc(ts, HInfinity(E, C, D, gamma=1.2 * gamma))
    assert ctrl.gamma == 1.2 * gamma and ctrl.certificate.passed
    F = ctrl.gains[0]
    assert hinf_norm(A - B @ F, E, C - D @ F) < 1.2 * gamma
    with pytest.raises(InfeasibleError) as err:
        pdc(ts, HInfinity(E, C, D, gamma=0.9 * gamma), hints=False)
    assert err.value.certificate.valid


@pytest.mark.parametrize("relaxation", ["pairwise", "tuan2001"])
def test_multi_rule_hinfinity_bounds_every_frozen_blend(relaxation):
    """Different B_k: with a common P, every frozen membership's closed loop has an
    H-infinity norm below the certified gamma."""
    rng = np.random.default_rng(7)
    A = np.array([[[0.0, 1.0], [-1.0, -0.5]], [[0.0, 1.0], [1.5, -0.2]]])
    B = np.array([[[0.0], [1.0]], [[0.0], [1.6]]])
    E = np.array([[0.3], [1.0]])
    C = np.array([[1.0, 0.0], [0.0, 0.0]])
    D = np.array([[0.0], [0.5]])
    ts = TSSystem.from_vertices(A, B, [tsfuzzy.Premise('x0', bounds=(-1, 1))])
    ctrl = pdc(ts, HInfinity(E, C, D), relaxation=relaxation)
    assert ctrl.certificate.passed and np.isfinite(ctrl.gamma)
    for _ in range(20):
        w = rng.dirichlet([1.0, 1.0])
        Aw, Bw = np.tensordot(w, A, 1), np.tensordot(w, B, 1)
        Fw = np.tensordot(w, ctrl.gains, 1)
        assert hinf_norm(Aw - Bw @ Fw, E, C - D @ Fw) <= ctrl.gamma * (1 + 1e-6)


def test_hinfinity_shapes_are_checked_by_name():
    ts = TSSystem.from_vertices(-np.eye(2)[None], np.array([[0.0], [1.0]]), [])
    with pytest.raises(ValueError, match="HInfinity: E must have 2 rows"):
        pdc(ts, HInfinity(np.ones((3, 1)), np.eye(2)))
    with pytest.raises(ValueError, match="HInfinity: D must have 2 columns|D must have"):
        pdc(ts, HInfinity(np.ones((2, 1)), np.eye(2), np.ones((2, 2))))
    with pytest.raises(ValueError, match="HInfinity: gamma must be a finite positive"):
        HInfinity(np.ones((2, 1)), np.eye(2), gamma=-1.0)


REGIONS = [dict(alpha=0.5), dict(radius=4.0, center=-3.0), dict(angle=np.pi / 4, alpha=0.2),
           dict(alpha=0.3, radius=6.0, angle=np.pi / 3)]


@pytest.mark.parametrize("region", REGIONS, ids=str)
@pytest.mark.parametrize("seed", [0, 1, 2])
def test_every_vertex_closed_loop_lies_in_the_region(region, seed):
    rng = np.random.default_rng(seed)
    n, r = 3, 4
    A = 0.5 * rng.normal(size=(r, n, n))
    A[:, 2, 2] -= 1.0                   # the unactuated state stable in every rule
    B = np.eye(n)[:, :2] + 0.05 * rng.normal(size=(r, n, 2))
    prem = [tsfuzzy.Premise('x0', bounds=(-1, 1)), tsfuzzy.Premise('x1', bounds=(-1, 1))]
    ts = TSSystem.from_vertices(A, B, prem)
    crit = PoleRegion(**region)
    ctrl = pdc(ts, crit)
    assert ctrl.certificate.passed
    for k in range(r):
        eig = np.linalg.eigvals(A[k] - B[k] @ ctrl.gains[k])
        assert np.all(crit.contains(eig)), (k, eig)


def test_a_disk_bounds_the_spectral_radius_of_a_cost_design():
    """Minimum cost alone gives a large spectral radius; the disk brings it down."""
    A = np.array([[0.0, 1.0], [2.0, -0.1]])
    B = np.array([[0.0], [1.0]])
    ts = TSSystem.from_vertices(A[None], B, [])
    cost = GuaranteedCost(100.0 * np.eye(2), 1e-3 * np.eye(1), x0=[1.0, 0.0])
    free = pdc(ts, cost)
    bounded = pdc(ts, cost, PoleRegion(radius=5.0))
    assert free.spectral_radius > 5.0
    assert bounded.spectral_radius < 5.0 and bounded.certificate.passed
    assert bounded.eta >= free.eta


def test_pole_region_input_errors():
    with pytest.raises(ValueError, match="at least one of alpha, radius, angle"):
        PoleRegion()
    with pytest.raises(ValueError, match="angle must lie in"):
        PoleRegion(angle=2.0)
    with pytest.raises(ValueError, match="radius must be positive"):
        PoleRegion(radius=-2.0)


def test_integral_action_rejects_a_constant_disturbance():
    """Pendulum with a constant torque d: without integrators x1 settles off zero, with
    an integrator of x1 in the certified design it returns to zero."""
    import scipy.integrate
    import sympy as sp

    x1, x2 = sp.symbols('x1 x2')
    A = sp.Matrix([[0, 1], [9.81 * sp.sin(x1) / x1, -0.5]])
    ts = tsfuzzy.tssys(A, sp.Matrix([[0], [1]]), [x1, x2], ['u'], {x1: (-1.0, 1.0)})
    aug = ts.augment_integrators(['x1'])
    assert [str(s) for s in aug.states] == ['x1', 'x2', 'int_x1']
    d = 3.0
    plain = pdc(ts, tsfuzzy.DecayRate(0.5), GuaranteedCost(np.eye(2), np.eye(1)))
    integral = pdc(aug, tsfuzzy.DecayRate(0.5), GuaranteedCost(np.eye(3), np.eye(1)))
    assert integral.certificate.passed

    def run(ctrl, n):
        def f(t, q):
            u = ctrl.control(q[:n])[0]
            dx = [q[1], 9.81 * np.sin(q[0]) - 0.5 * q[1] + u + d]
            return dx + ([q[0]] if n == 3 else [])
        sol = scipy.integrate.solve_ivp(f, (0, 30), [0.3, 0.0] + [0.0] * (n - 2), rtol=1e-9,
                                        atol=1e-11)
        return sol.y
    y_plain, y_int = run(plain, 2), run(integral, 3)
    assert abs(y_plain[0, -1]) > 1e-2                 # the disturbance's offset
    assert abs(y_int[0, -1]) < 1e-4 and np.max(np.abs(y_int[0])) < 1.0
    with pytest.raises(ValueError, match=r"\['x9'\] are not states"):
        ts.augment_integrators(['x9'])


@pytest.mark.parametrize("scale", [1e-3, 1e3])
@pytest.mark.parametrize("what", ["output", "disturbance"])
def test_hinfinity_is_scale_free(scale, what):
    """z or w scaled by 1e-3 or 1e3: still certified and within 1 % of the Riccati optimum
    (found: the state coordinates ignored C and D until HInfinity gave the surrogate its
    weights)."""
    A, B, E, C, D = _plant(5)
    if what == "output":
        C, D = scale * C, scale * D
    else:
        E = scale * E
    ctrl = pdc(TSSystem.from_vertices(A[None], B, []), HInfinity(E, C, D))
    assert ctrl.certificate.passed
    assert ctrl.gamma == pytest.approx(riccati_level(A, B, E, C, D), rel=1e-2)


def test_pole_region_half_plane_is_the_certified_decay_rate():
    """PoleRegion(alpha) writes the decay condition itself: ctrl.alpha reports it, and V
    decays at that rate along the blended closed loops (P form at the vertices)."""
    A = np.array([[[0.0, 1.0], [2.0, 0.0]], [[0.0, 1.0], [1.0, -0.5]]])
    B = np.array([[[0.0], [1.0]], [[0.0], [1.5]]])
    ts = TSSystem.from_vertices(A, B, [tsfuzzy.Premise('x0', bounds=(-1, 1))])
    ctrl = pdc(ts, PoleRegion(alpha=0.3, radius=20))
    assert ctrl.alpha == 0.3 and "alpha=0.3" in repr(ctrl)
    for k in range(2):
        for m in range(2):
            Acl = 0.5 * (A[k] - B[k] @ ctrl.gains[m] + A[m] - B[m] @ ctrl.gains[k])
            M = Acl.T @ ctrl.P + ctrl.P @ Acl + 2 * 0.3 * ctrl.P
            assert np.linalg.eigvalsh(M)[-1] < 0


def test_the_ipm_emits_no_numpy_warnings_on_a_diverging_problem():
    import warnings

    from tsfuzzy.lmi import LMIProblem
    lmi = LMIProblem()
    X = lmi.symmetric(2)
    lmi.psd(X - np.eye(2), "X >= I")
    lmi.psd(-X - 0.5 * np.eye(2), "X <= -I/2")             # infeasible: the IPM diverges
    lmi.minimize(lmi.trace(X))
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        res = tsfuzzy.solve(tsfuzzy.equilibrate(lmi.conic()), 'ipm')
    assert res.status not in tsfuzzy.SOLVED
