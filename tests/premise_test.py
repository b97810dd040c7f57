"""Tests of premises, removable singularities and automatic bounds."""

import numpy as np
import pytest
import sympy as sp
from hypothesis import given, settings
from hypothesis import strategies as st

from tsfuzzy import Premise, expression_range, numeric_function, premise

a, u, v, x, y = sp.symbols('a u v x y')


@pytest.mark.parametrize("expr, limit", [
    (sp.sinc(a), 1.0), (sp.sin(a) / a, 1.0), ((1 - sp.cos(a)) / a, 0.0),
    ((1 - sp.cos(a)) / a**2, 0.5), (sp.sin(3 * a) / (2 * a), 1.5),
])
def test_removable_singularities_are_exact(expr, limit):
    f = numeric_function(expr, [a])
    values = f(np.array([0.0, 1e-3, -1e-3]))
    assert np.all(np.isfinite(values))
    assert values[0] == pytest.approx(limit, abs=1e-15)
    assert values[1] == pytest.approx(limit, abs=1e-3)


def test_singularity_with_other_symbols():
    z2 = (1 - sp.cos(a)) / a * u - sp.sin(a) / a * v
    f = numeric_function(z2, [a, u, v])
    uu, vv = np.array([5.0, 5.1]), np.array([0.2, -0.27])
    np.testing.assert_allclose(f(0.0, uu, vv), -vv, rtol=0, atol=1e-15)
    # continuity across the singular point
    np.testing.assert_allclose(f(1e-7, uu, vv), -vv, atol=1e-6)


@settings(max_examples=25, deadline=None)
@given(c=st.floats(-3, 3).filter(lambda c: abs(c) > 1e-3), w=st.floats(0.1, 2.0))
def test_a_kept_function_is_the_expressions_own(c, w):
    """numeric_function keeps the compiled function per expression: the same expression
    built again is taken from the cache (one more hit) and gives the same values; another
    constant is another expression, evaluated with its own value (checked against sympy's
    own evaluation, the singular point against the limit by hand)."""
    from tsfuzzy.premise import _compiled
    pts = np.array([0.0, 0.37, -1.2])
    first = numeric_function(sp.sin(w * a) / a * sp.Float(c), [a])(pts)
    hits = _compiled.cache_info().hits
    again = numeric_function(sp.sin(w * a) / a * sp.Float(c), [a])(pts)
    assert _compiled.cache_info().hits == hits + 1
    np.testing.assert_array_equal(first, again)
    other = numeric_function(sp.sin(w * a) / a * sp.Float(c + 1.0), [a])(pts)
    for f, k in ((first, c), (other, c + 1.0)):
        assert f[0] == pytest.approx(k * w, rel=1e-12)
        for t, val in zip(pts[1:], f[1:], strict=True):
            assert val == pytest.approx(float((sp.sin(w * a) / a * k).subs(a, t)), rel=1e-12)


def _brute_range(expr, syms, box, k=161):
    grids = np.meshgrid(*[np.linspace(*box[s], k) for s in syms], indexing='ij')
    vals = numeric_function(expr, syms)(*grids)
    return vals.min(), vals.max()


@pytest.mark.parametrize("which", [0, 1])
def test_auv_premise_bounds_tight_and_enclosing(which):
    psie, u_d, v_d = sp.symbols('psie u_d v_d')
    c, s = (1 - sp.cos(psie)) / psie, sp.sin(psie) / psie
    expr = [c * u_d - s * v_d, c * v_d + s * u_d][which]
    box = {psie: (-np.pi / 4, np.pi / 4), u_d: (5, 5.1333), v_d: (-0.2699, 0.2678)}
    lo, hi = expression_range(expr, box)
    # the extremes of these premises lie on faces of the box: search the faces
    # densely in psie with an independent 1-D optimiser as the reference
    import scipy.optimize as so
    f = numeric_function(expr, [psie, u_d, v_d])
    ref_lo, ref_hi = np.inf, -np.inf
    for uu in box[u_d]:
        for vv in box[v_d]:
            for sign in (1, -1):
                r = so.minimize_scalar(lambda p, uu=uu, vv=vv, sign=sign: sign * f(p, uu, vv),
                                       bounds=box[psie], method='bounded',
                                       options={'xatol': 1e-12})
                val = float(f(r.x, uu, vv))
                ends = f(np.array(box[psie]), uu, vv)
                ref_lo = min(ref_lo, val, ends.min())
                ref_hi = max(ref_hi, val, ends.max())
    g_lo, g_hi = _brute_range(expr, [psie, u_d, v_d], box, k=81)
    assert lo <= min(ref_lo, g_lo) and hi >= max(ref_hi, g_hi)
    scale = max(abs(ref_lo), abs(ref_hi))
    assert (ref_lo - lo) / scale < 1e-6 and (hi - ref_hi) / scale < 1e-6


@settings(max_examples=25, deadline=None)
@given(c0=st.floats(-3, 3), c1=st.floats(-3, 3), lo=st.floats(-2, 1), w=st.floats(0.1, 3))
def test_polynomial_range_matches_closed_form(c0, c1, lo, w):
    hi = lo + w
    expr = c0 * x + c1 * x**2
    got = expression_range(expr, {x: (lo, hi)})
    cand = [lo, hi] + ([-c0 / (2 * c1)] if c1 != 0 and lo <= -c0 / (2 * c1) <= hi else [])
    vals = [c0 * t + c1 * t * t for t in cand]
    scale = max(1.0, max(abs(t) for t in vals))
    assert got[0] <= min(vals) + 1e-12 and got[1] >= max(vals) - 1e-12
    assert min(vals) - got[0] < 1e-8 * scale and got[1] - max(vals) < 1e-8 * scale


def test_unbounded_premise_names_it_and_the_point():
    with pytest.raises(ValueError, match=r"1/x.*unbounded.*x=0"):
        expression_range(1 / x, {x: (-1, 2)})
    with pytest.raises(ValueError, match=r"log\(x\).*undefined"):
        expression_range(sp.log(x), {x: (-1, 2)})


def test_missing_symbol_is_named():
    with pytest.raises(ValueError, match="symbol 'y'"):
        expression_range(x * y, {x: (-1, 1)})


@pytest.mark.parametrize("bounds", [(2, 1), (0, np.inf), ("a", 1), (1,)])
def test_bad_bounds(bounds):
    with pytest.raises(ValueError, match="bounds"):
        Premise(x, bounds=bounds)


def test_explicit_bounds_override_domain():
    z = premise(x**2, {x: (-1, 1)}, bounds=(-5, 5))
    assert z.bounds == (-5.0, 5.0)


@settings(max_examples=50, deadline=None)
@given(z=st.floats(-10, 10))
def test_membership_reconstructs_premise(z):
    p = Premise(x, bounds=(-10, 10))
    w_lo, w_hi = p.membership(z)
    assert 0 <= w_lo <= 1 and w_hi == pytest.approx(1 - w_lo)
    assert w_lo * -10 + w_hi * 10 == pytest.approx(z, abs=1e-12)


def test_constant_premise_rejected():
    with pytest.raises(ValueError, match="constant"):
        Premise(sp.Integer(3))


@pytest.mark.parametrize("scale", [1e-14, 1e-11, 1e-6, 1.0, 1e6])
def test_bounds_are_tight_and_enclosing_at_any_magnitude(scale):
    """Arrhenius-like and square premises of any magnitude: the interval encloses dense
    samples, is within 1e-6 of the sampled range (relative to its width), and a premise
    that keeps its sign keeps it."""
    T, x = sp.symbols('T x')
    for expr, box in ((scale * sp.exp(-8750 / (T + 350)), {T: (-15, 15)}),
                      (scale * x**2, {x: (-2, 1)})):
        lo, hi = expression_range(expr, box)
        (sym, (a, b)), = box.items()
        grid = np.linspace(a, b, 20001)
        vals = numeric_function(expr, [sym])(grid) * np.ones_like(grid)
        assert lo <= vals.min() and vals.max() <= hi
        width = vals.max() - vals.min()
        assert vals.min() - lo <= 1e-6 * width and hi - vals.max() <= 1e-6 * width
        assert lo >= 0
