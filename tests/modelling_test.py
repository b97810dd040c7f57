"""Modelling from vector fields, poles, refusals, user memberships, array layouts."""

import numpy as np
import pytest
import scipy.integrate
import scipy.optimize
import sympy as sp

import tsfuzzy
from tsfuzzy import DecayRate, Premise, TSSystem, expression_range, pdc, tssys

x1, x2, x3, u, u1 = sp.symbols('x1 x2 x3 u u1')


def _blended_field(ts, x, uu):
    A, B = ts.blended(x)
    return A @ x + B @ uu


def _field_error(ts, f, states, inputs, box, samples=200, seed=0):
    """Largest |sum_k w_k (A_k x + B_k u) - f(x, u)| at random points of the box."""
    rng = np.random.default_rng(seed)
    fun = sp.lambdify(list(states) + list(inputs), list(f), 'numpy')
    worst = 0.0
    for _ in range(samples):
        x = np.array([rng.uniform(*box.get(s, (-1.0, 1.0))) for s in states])
        uu = rng.uniform(-2, 2, len(inputs))
        exact = np.array(fun(*x, *uu), dtype=float)
        worst = max(worst, float(np.max(np.abs(_blended_field(ts, x, uu) - exact))))
    return worst


CASES = {
    # Van der Pol with a force: one premise (x1**2, not x1*x2)
    'van_der_pol': ([x2, -x1 + 0.7 * (1 - x1 ** 2) * x2 + u], [x1, x2], [u],
                    {x1: (-2.0, 2.0), x2: (-3.0, 3.0)}, 1),
    # pendulum: sin(x1) = (sin(x1)/x1) x1
    'pendulum': ([x2, -9.81 * sp.sin(x1) - 0.2 * x2 + 2 * u], [x1, x2], [u],
                 {x1: (-2.5, 2.5)}, 1),
    # Lorenz-type with an input: x1*x3 and x1*x2 both through x1
    'lorenz': ([10 * (x2 - x1), x1 * (28 - x3) - x2 + u, x1 * x2 - 8 / 3 * x3],
               [x1, x2, x3], [u], {x1: (-5.0, 5.0), x2: (-5.0, 5.0), x3: (0.0, 30.0)}, 1),
    # a remainder no single state divides: cos(x1) - 1 + x2*exp(x1) - x2
    'remainder': ([sp.cos(x1) - 1 + x2 * sp.exp(x1) - x2 + u, -x2 + x1 * sp.cos(x2)],
                  [x1, x2], [u], {x1: (-1.0, 1.0), x2: (-1.0, 1.0)}, 3),
}


@pytest.mark.parametrize("case", sorted(CASES))
def test_vector_field_is_reproduced_with_the_fewest_premises(case):
    f, states, inputs, box, nprem = CASES[case]
    ts = TSSystem.from_vector_field(f, states, inputs, box)
    assert len(ts.premises) <= nprem
    assert _field_error(ts, f, states, inputs, box) < 1e-9
    A, B = ts.factorization
    x = sp.Matrix(states)
    residual = (A * x + B * sp.Matrix(inputs) - sp.Matrix(f)).applyfunc(sp.simplify)
    assert residual == sp.zeros(len(states), 1)


def test_shared_state_factor_gives_one_premise():
    f = [x1 * x2, x1 * x3, -x3 + u]
    ts = tssys(f=f, states=[x1, x2, x3], inputs=[u], domain={x1: (-1, 1)})
    assert [p.name for p in ts.premises] == ['x1']
    assert ts.check_exact().A < 1e-12


def test_vector_field_design_certifies():
    f, states, inputs, box, _ = CASES['pendulum']
    ts = tssys(f=f, states=states, inputs=inputs, domain=box)
    assert pdc(ts, DecayRate(0.5)).certificate.passed


@pytest.mark.parametrize("f, match", [
    ([x2, -x1 + u ** 2], r"not affine in the inputs: df\[1\]/du = 2\*u"),
    ([x2 + 1, -x1 + u], r"not an equilibrium: f\[0\]\(0, 0\) = 1.*Shift to an equilibrium"),
    ([x2, -x1 + sp.I * x1 + u], r"f\[1\] = .* is complex"),
    ([x2], r"f must have 2 entries"),
])
def test_bad_vector_fields(f, match):
    with pytest.raises(ValueError, match=match):
        TSSystem.from_vector_field(f, [x1, x2], [u], {x1: (-1, 1)})


def test_sinc_beside_a_removable_quotient():
    pe, ud, vd = sp.symbols('pe ud vd')
    expr = (1 - sp.cos(pe)) / pe * ud - sp.sinc(pe) * vd
    box = {pe: (-1.0, 1.0), ud: (4.0, 5.0), vd: (-1.0, 1.0)}
    lo, hi = expression_range(expr, box)
    g = np.linspace(-1, 1, 201)
    P, U, V = np.meshgrid(g, [4.0, 5.0], [-1.0, 1.0])
    with np.errstate(all='ignore'):
        vals = np.where(P == 0, -V, (1 - np.cos(P)) / P * U - np.sin(P) / P * V)
    assert lo <= vals.min() + 1e-12 and vals.max() - 1e-12 <= hi
    assert hi - vals.max() < 1e-6 and vals.min() - lo < 1e-6
    z = Premise(expr)
    assert float(z(0.0, 5.0, 1.0)) == -1.0


@pytest.mark.parametrize("expr, box, point", [
    (sp.tan(x1), (0.0, 2.0), np.pi / 2),
    (1 / sp.cos(x1), (-2.0, 1.0), -np.pi / 2),
    (sp.cot(x1), (0.5, 4.0), np.pi),
    (x1 / (1 - sp.cos(x1)), (-0.7, 2.1), 0.0),          # touches zero without a sign change
    (1 / (x1 - 0.3) ** 2, (-1.0, 1.0), 0.3),
])
def test_poles_inside_the_box_are_errors_naming_the_point(expr, box, point):
    with pytest.raises(ValueError, match="unbounded on the domain") as err:
        expression_range(expr, {x1: box})
    where = float(str(err.value).split("vanishes at x1=")[1].split(";")[0])
    assert box[0] <= where <= box[1]
    assert where == pytest.approx(point, abs=1e-4)


def test_inputs_in_premises_are_refused():
    with pytest.raises(ValueError, match=r"depends on the input\(s\) \['u'\]"):
        tssys(sp.Matrix([[0, 1], [-1, 0]]), sp.Matrix([[0], [u ** 2]]), [x1, x2], [u],
              {x1: (-1, 1), u: (-1, 1)})
    with pytest.raises(ValueError, match="inputs and also states or scheduling"):
        tssys(sp.Matrix([[0, 1], [-1, 0]]), sp.Matrix([[0], [u ** 2]]), [x1, x2], [u],
              {x1: (-1, 1), u: (-1, 1)}, scheduling=[u])


def test_complex_and_string_entries_are_refused():
    with pytest.raises(ValueError, match=r"A\[1,0\] = .* is complex"):
        tssys(sp.Matrix([[0, 1], [sp.I * x1, 0]]), sp.Matrix([[0], [1]]), [x1, x2], [u],
              {x1: (-1, 1)})
    with pytest.raises(ValueError, match="string entries"):
        tssys([[0, 1], ["__import__('os').getcwd()", 0]], sp.Matrix([[0], [1]]), [x1, x2],
              [u], {x1: (-1, 1)})
    with pytest.raises(ValueError, match="a string may only name a symbol"):
        Premise("x1**2")
    assert Premise("x1", bounds=(-1, 1)).expr == x1


def test_rule_count_is_limited_up_front():
    A = sp.Matrix(5, 5, lambda i, j: x1 ** (5 * i + j + 1))        # 25 distinct premises
    with pytest.raises(ValueError, match=r"2\*\*25 .* above the limit of 2\*\*16.*GiB"):
        tssys(A, sp.ones(5, 1), [x1, x2, x3, u1, sp.Symbol('x5')], [u], {x1: (-1, 1)})


def _triangles(x, s):
    return np.array([np.interp(x[0], [-1, 0, 1], w) for w in np.eye(3)])


def test_three_rule_model_with_user_memberships():
    """Kim & Lee's 3-rule family: r = 3 is used by the relaxations (tuan2001: 2/(r-1) = 1)."""
    A = np.array([[[-1.0, 1.0], [2.0, -2.0]], [[1.0, 1.0], [0.0, -1.0]],
                  [[-2.0, 0.5], [1.0, -1.0]]])
    B = np.array([[[0.0], [1.0]], [[1.0], [1.0]], [[0.5], [1.0]]])
    ts = TSSystem.from_vertices(A, B, weights=_triangles)
    assert ts.nrules == 3
    ctrl = pdc(ts, DecayRate(0.2), relaxation='tuan2001')
    assert ctrl.certificate.passed
    names = [c.name for c in ctrl.certificate.checks]
    assert sum(n.startswith('1 T[') for n in names) == 6      # 2/(r-1) = 1, r(r-1) pairs
    x = np.array([0.3, -0.2])
    w = ts.weights(x)
    np.testing.assert_allclose(w, [0.0, 0.7, 0.3])
    np.testing.assert_allclose(ctrl.control(x), -sum(w[k] * ctrl.gains[k] @ x for k in range(3)))


def test_user_memberships_are_checked():
    bad = TSSystem.from_vertices(np.array([[[-1.0]], [[-2.0]]]), np.array([[1.0]]),
                                 weights=lambda x, s: np.array([0.5, 0.6]))
    with pytest.raises(ValueError, match="non-negative weights summing to 1; at x="):
        bad.weights([0.1])


def test_python_control_layout_is_accepted():
    f, states, inputs, box, _ = CASES['van_der_pol']
    ts = tssys(f=f, states=states, inputs=inputs, domain=box)
    pts = np.random.default_rng(0).uniform(-1, 1, (7, 2))
    np.testing.assert_allclose(ts.weights(pts.T), ts.weights(pts))
    np.testing.assert_allclose(ts.premise_values(pts.T), ts.premise_values(pts))
    with pytest.raises(ValueError, match=r"as rows \(N, 2\) or as python-control's columns"):
        ts.weights(np.zeros((3, 5)))


def test_tssys_arguments():
    with pytest.raises(ValueError, match="either f="):
        tssys(sp.Matrix([[x1]]), sp.Matrix([[1]]), [x1], [u], {x1: (-1, 1)}, f=[x1 + u])
    with pytest.raises(ValueError, match="needs A and B, or a vector field"):
        tssys(states=[x1], inputs=[u], domain={x1: (-1, 1)})
    assert tsfuzzy.MAX_PREMISES == 16


@pytest.mark.parametrize("eps", [sp.Rational(1, 5), 0.2])
def test_tora_premises_equal_up_to_a_factor_are_merged(eps):
    """TORA from its vector field: premises equal up to a factor -1/25 share one (16 rules,
    as the hand-factored model); the merged model is exact."""
    x1, x2, x3, x4, u = sp.symbols('x1 x2 x3 x4 u')
    den = 1 - eps**2 * sp.cos(x3)**2
    f = [x2, (-x1 + eps * x4**2 * sp.sin(x3) - eps * sp.cos(x3) * u) / den, x4,
         (eps * sp.cos(x3) * (x1 - eps * x4**2 * sp.sin(x3)) + u) / den]
    box = {x1: (-1, 1), x2: (-1, 1), x3: (-np.pi / 3, np.pi / 3), x4: (-2, 2)}
    ts = TSSystem.from_vector_field(f, [x1, x2, x3, x4], [u], box)
    assert ts.nrules <= 16
    check = ts.check_exact()
    assert check.A < 1e-12 and check.B < 1e-12


def test_premises_equal_up_to_sign_or_offset_share_one():
    x = sp.Symbol('x')
    c = sp.cos(x) ** 2
    A = sp.Matrix([[1 / (1 - 0.04 * c), 1 / (0.04 * c - 1)], [c + 1, -3 * c]])
    ts = tssys(A, sp.Matrix([[0], [1]]), [x, sp.Symbol('y')], ['u'], {x: (-1, 1)})
    assert len(ts.premises) == 2 and ts.nrules == 4
    assert ts.check_exact().A < 1e-12


def _cstr():
    """The exothermic CSTR (Seborg et al.): concentration CA [mol/L], temperature T [K],
    coolant temperature Tc [K]; Arrhenius k(T) = 7.2e10 exp(-8750 / T)."""
    CA, T, Tc = sp.symbols('CA T Tc')
    k = 7.2e10 * sp.exp(-8750 / T)
    f = [1.0 * (1 - CA) - k * CA,
         1.0 * (350 - T) + 5e4 / 239 * k * CA + 5e4 / 23900 * (Tc - T)]
    return f, [CA, T], [Tc]


def test_cstr_at_its_unstable_operating_point_is_certified_and_the_plant_decays():
    """Operating point refined in high precision, the model built at it (the Arrhenius
    premise keeps tight positive bounds), a certified design, and the original nonlinear
    plant simulated from the boundary of the certified region: V decays at the rate."""
    f, states, inputs = _cstr()
    op = tsfuzzy.operating_point(f, states, inputs, [0.5, 350.0], u=[300.0])
    assert op.residual < 1e-20
    residual = sp.lambdify(states + inputs, f, 'numpy')(*op.x, *op.u)
    assert np.max(np.abs(residual)) < 1e-9
    box = {states[0]: (-0.3, 0.3), states[1]: (-15.0, 15.0)}
    ts = TSSystem.from_vector_field(f, states, inputs, box, at=op)
    assert ts.check_exact().A < 1e-9
    assert np.max(np.real(np.linalg.eigvals(np.mean(ts.A, axis=0)))) > 0   # open-loop unstable
    arrhenius = [p for p in ts.premises if str(p.expr).startswith('exp(')]
    assert arrhenius and all(p.bounds[0] > 0 for p in arrhenius)
    alpha = 0.2
    ctrl = pdc(ts, DecayRate(alpha))
    _decays_from_the_region(f, states, inputs, op, ctrl, box, alpha)


def test_the_equilibrium_check_is_relative_and_says_how_large_the_residual_is():
    f, states, inputs = _cstr()
    box = {states[0]: (-0.3, 0.3), states[1]: (-15.0, 15.0)}
    op = tsfuzzy.operating_point(f, states, inputs, [0.5, 350.0], u=[300.0])
    # a floating-point operating point (residual near 1e-13) is accepted: rounding
    x_e = scipy.optimize.fsolve(lambda x: sp.lambdify(states, [fi.subs(inputs[0], 300.0)
                                                               for fi in f])(*x), [0.5, 350.0])
    ts = TSSystem.from_vector_field(f, states, inputs, box, at=(x_e, [300.0]))
    assert ts.check_exact().A < 1e-9
    # an operating point off by 0.5 K is refused, with the size of the residual
    with pytest.raises(ValueError, match=r"not an equilibrium: f\[0\]\(0, 0\) = .* of the "
                                         r"size of f\[0\] on the domain.*operating_point"):
        TSSystem.from_vector_field(f, states, inputs, box, at=(op.x + [0.0, 0.5], op.u))


def test_operating_point_refuses_a_guess_without_equilibrium():
    x, u = sp.symbols('x u')
    with pytest.raises(ValueError, match="no equilibrium found near x_guess"):
        tsfuzzy.operating_point([x**2 + 1], [x], [u], [0.3])


def _decays_from_the_region(f, states, inputs, op, ctrl, box, alpha, horizon=10.0, n=4):
    """The original plant under u = u_e + PDC(x - x_e) from the boundary of the certified
    region: V(t) <= V(0) exp(-2 alpha t), the deviation inside the box."""
    F = sp.lambdify(list(states) + list(inputs), list(f), 'numpy')
    region = tsfuzzy.certified_region(ctrl)
    rng = np.random.default_rng(1)
    bound = np.array([max(-lo, hi) for lo, hi in (box.get(s, (-np.inf, np.inf))
                                                  for s in states)])
    for _ in range(n):
        d = rng.normal(size=len(states))
        x0 = d / np.sqrt(d @ ctrl.P @ d) * np.sqrt(0.95 * region.level)

        def plant(t, x):
            return np.asarray(F(*x, *(op.u + ctrl.control(x - op.x))), dtype=float).ravel()
        sol = scipy.integrate.solve_ivp(plant, (0, horizon), op.x + x0, rtol=1e-9,
                                        atol=1e-11, dense_output=True)
        t = np.linspace(0, horizon, 201)
        e = sol.sol(t).T - op.x
        V = np.einsum('ni,ij,nj->n', e, ctrl.P, e)
        assert np.all(V <= V[0] * np.exp(-2 * alpha * t) * (1 + 1e-6) + 1e-12)
        assert np.all(np.abs(e) <= bound * (1 + 1e-9))


def test_van_der_pol_at_a_shifted_operating_point():
    """The forced Van der Pol oscillator at the equilibrium of u = 0.5 (x1 = 0.5): the
    model is built at it and the design certified; the original plant decays."""
    x1, x2, u = sp.symbols('x1 x2 u')
    f = [x2, -x1 + (1 - x1**2) * x2 + u]
    op = tsfuzzy.operating_point(f, [x1, x2], [u], [0.3, 0.1], u=[0.5])
    assert op.x == pytest.approx([0.5, 0.0], abs=1e-14)
    box = {x1: (-1.0, 1.0), x2: (-2.0, 2.0)}
    ts = TSSystem.from_vector_field(f, [x1, x2], [u], box, at=op)
    assert ts.check_exact().A < 1e-12
    ctrl = pdc(ts, DecayRate(0.5))
    _decays_from_the_region(f, [x1, x2], [u], op, ctrl, box, 0.5)


def test_tora_design_holds_on_the_original_plant():
    x1, x2, x3, x4, u = sp.symbols('x1 x2 x3 x4 u')
    eps = 0.2
    den = 1 - eps**2 * sp.cos(x3)**2
    f = [x2, (-x1 + eps * x4**2 * sp.sin(x3) - eps * sp.cos(x3) * u) / den, x4,
         (eps * sp.cos(x3) * (x1 - eps * x4**2 * sp.sin(x3)) + u) / den]
    box = {x1: (-1, 1), x2: (-1, 1), x3: (-np.pi / 3, np.pi / 3), x4: (-2, 2)}
    ts = TSSystem.from_vector_field(f, [x1, x2, x3, x4], [u], box)
    ctrl = pdc(ts, DecayRate(0.05), hints=False)
    op = tsfuzzy.OperatingPoint(np.zeros(4), np.zeros(1), 0.0, (0, 0, 0, 0))
    _decays_from_the_region(f, [x1, x2, x3, x4], [u], op, ctrl, box, 0.05, horizon=20.0,
                            n=3)
