"""Tests of the AUV application: planner, reference, tracking, mission."""

import json

import numpy as np
import pytest
import sympy as sp
from hypothesis import example, given, settings
from hypothesis import strategies as st
from scipy.optimize import least_squares

from auv_example.dubins import WORDS, DubinsPath, Segment, candidates, plan, shortest_path
from auv_example.figures import FIGURE_NAMES
from auv_example.mission import load_config, run_mission, summary, write_outputs
from auv_example.reference import reference, steady_reference
from auv_example.tracking import (
    ERROR_STATES,
    SCHEDULING,
    error_model,
    feedforward,
    tracking_error,
)
from auv_example.vehicle import AUVParameters, auv_dynamics

coord = st.floats(-50, 50, allow_nan=False)
angle = st.floats(-np.pi, np.pi, allow_nan=False)
radius = st.floats(0.5, 20, allow_nan=False)


def _wrap(a):
    return np.arctan2(np.sin(a), np.cos(a))


@settings(max_examples=200, deadline=None)
@given(sx=coord, sy=coord, sth=angle, gx=coord, gy=coord, gth=angle, rho=radius)
def test_dubins_geometry(sx, sy, sth, gx, gy, gth, rho):
    p = shortest_path((sx, sy, sth), (gx, gy, gth), rho)
    end = p.end
    scale = max(1.0, rho)
    assert np.hypot(end[0] - gx, end[1] - gy) <= 1e-9 * scale * 10
    assert abs(_wrap(end[2] - gth)) <= 1e-9
    assert p.length >= np.hypot(gx - sx, gy - sy) - 1e-9
    # continuity of position and heading along the sampled path
    rows = p.sample(rho / 10)
    steps = np.hypot(np.diff(rows[:, 1]), np.diff(rows[:, 2]))
    assert np.all(steps <= np.diff(rows[:, 0]) + 1e-9)
    assert np.all(np.abs(np.diff(rows[:, 3])) <= np.diff(rows[:, 0]) / rho + 1e-9)
    np.testing.assert_allclose(rows[-1, 1:3], [gx, gy], atol=1e-9 * scale * 10)
    assert rows[-1, 0] == pytest.approx(p.length)
    for seg in p.segments:        # each arc has the given radius
        assert seg.kappa == 0 or abs(abs(1 / seg.kappa) - rho) < 1e-12
    # no longer than any other word that reaches the goal (up to the rounding of the
    # closed forms: acos near +-1 loses half the digits)
    for word, lengths in candidates((sx, sy, sth), (gx, gy, gth), rho):
        other = DubinsPath((sx, sy, sth), (gx, gy, gth), rho, word, lengths)
        if np.hypot(other.end[0] - gx, other.end[1] - gy) < 1e-6 and \
                abs(_wrap(other.end[2] - gth)) < 1e-6:
            assert p.length <= other.length + 1e-7 * scale


def _solve_word(word, start, goal, rho, rng):
    """Independent solution of one word by least squares on the end pose."""
    best = np.inf
    for _ in range(12):
        x0 = rng.uniform(0, 2 * np.pi * rho, 3)

        def res(L):
            pose = start
            for letter, length in zip(word, L, strict=True):
                k = {'L': 1 / rho, 'R': -1 / rho, 'S': 0.0}[letter]
                pose = Segment(pose, k, length).end
            return [pose[0] - goal[0], pose[1] - goal[1], np.sin(pose[2] - goal[2]),
                    1 - np.cos(pose[2] - goal[2])]

        bounds = ([0, 0, 0], [2 * np.pi * rho, np.inf, 2 * np.pi * rho])
        if word[1] != 'S':
            bounds = ([0, 0, 0], [2 * np.pi * rho] * 3)
        sol = least_squares(res, x0, bounds=bounds, xtol=1e-14, ftol=1e-14, gtol=1e-14)
        if np.max(np.abs(sol.fun)) < 1e-8:
            best = min(best, sol.x.sum())
    return best


@settings(max_examples=25, deadline=None)
@given(gx=coord, gy=coord, gth=angle, rho=radius)
@pytest.mark.slow
def test_dubins_is_shortest_against_independent_search(gx, gy, gth, rho):
    start = (0.0, 0.0, 0.0)
    p = shortest_path(start, (gx, gy, gth), rho)
    rng = np.random.default_rng(0)
    found = min(_solve_word(w, start, (gx, gy, gth), rho, rng) for w in WORDS)
    assert p.length <= found + 1e-6


@pytest.mark.parametrize("start, goal", [
    ((0, 0, 0), (0, 0, 0)),                   # coincident
    ((0, 0, 0), (1e-9, 0, 0)),                # very close
    ((0, 0, 0), (0, 0, np.pi)),               # same point, reversed heading
    ((0, 0, 0), (0, 2, np.pi)),               # goal on the turning circle
    ((0, 0, 0), (1, 1, np.pi / 2)),           # quarter circle
])
def test_dubins_edge_cases(start, goal):
    p = shortest_path(start, goal, 1.0)
    assert np.hypot(p.end[0] - goal[0], p.end[1] - goal[1]) < 1e-9
    assert abs(_wrap(p.end[2] - goal[2])) < 1e-9
    assert p.sample(0.1)[-1, 0] == pytest.approx(p.length)


def test_dubins_known_lengths():
    assert shortest_path((0, 0, 0), (0, 2, np.pi), 1.0).length == pytest.approx(np.pi)
    assert shortest_path((0, 0, 0), (1, 1, np.pi / 2), 1.0).length == pytest.approx(np.pi / 2)


@pytest.mark.parametrize("rho", [0.0, -1.0, np.inf, np.nan, "x"])
def test_dubins_bad_radius(rho):
    with pytest.raises(ValueError, match="radius"):
        shortest_path((0, 0, 0), (1, 0, 0), rho)


def test_dubins_bad_poses_and_plan():
    with pytest.raises(ValueError, match="goal"):
        shortest_path((0, 0, 0), (1, np.nan, 0), 1.0)
    with pytest.raises(ValueError, match="one value per leg"):
        plan([(0, 0, 0), (10, 0, 0), (20, 0, 0)], [1.0, 2.0, 3.0])
    with pytest.raises(ValueError, match="shape"):
        plan([(0, 0, 0)], [1.0])
    p = plan([(0, 0, 0), (100, 0, 0), (100, 100, np.pi)], [20, 30])
    assert p.length == pytest.approx(sum(leg.length for leg in p.legs))
    rows = p.sample(1.0)
    assert np.all(np.diff(rows[:, 0]) >= 0)


def test_reference_straight_and_circle_closed_form():
    par = AUVParameters()
    ref = reference(shortest_path((0, 0, 0), (100, 0, 0), 10.0), 5.0, par)
    r = ref.at(np.array([2.0, 10.0]))
    np.testing.assert_allclose(r['x_d'], [10, 50])
    np.testing.assert_allclose(r['u_d'], 5.0)
    np.testing.assert_allclose(r['v_d'], 0.0)
    np.testing.assert_allclose(r['Fu_d'], par.d11 * 5.0)
    # a circle of radius 50 to the left at 4 m/s
    rho, v = 50.0, 4.0
    circ = reference(shortest_path((0, 0, 0), (0, 2 * rho, np.pi), rho), v, par)
    t = 3.0
    r = circ.at(t)
    rd = v / rho
    ud = v * par.d22 / np.hypot(par.d22, par.m11 * rd)
    vd = -par.m11 / par.d22 * ud * rd
    assert float(r['r_d']) == pytest.approx(rd)
    assert float(r['u_d']) == pytest.approx(ud)
    assert float(r['v_d']) == pytest.approx(vd)
    assert np.hypot(ud, vd) == pytest.approx(v)                      # |v_d| = sqrt(v^2-u^2)
    assert float(r['psi_d']) == pytest.approx(rd * t - np.arctan2(vd, ud))
    assert float(r['x_d']) == pytest.approx(rho * np.sin(rd * t))
    assert float(r['Fu_d']) == pytest.approx(-par.m22 * vd * rd + par.d11 * ud)
    assert float(r['Fr_d']) == pytest.approx(-(par.m11 - par.m22) * ud * vd + par.d33 * rd)
    # the reference is a steady solution of Eq. (1): body velocities constant
    q = np.array([r['x_d'], r['y_d'], r['psi_d'], r['u_d'], r['v_d'], r['r_d']], dtype=float)
    qdot = auv_dynamics(t, q, [float(r['Fu_d']), float(r['Fr_d'])], par)
    np.testing.assert_allclose(qdot[3:], 0.0, atol=1e-12)
    h = 1e-6
    dpos = (circ.states(t + h)[:2] - circ.states(t - h)[:2]) / (2 * h)
    np.testing.assert_allclose(qdot[:2], dpos, atol=1e-6)


def test_reference_eq7_option_and_envelope():
    par = AUVParameters()
    path = shortest_path((0, 0, 0), (0, 100, np.pi), 50.0)
    ref7 = reference(path, lambda t: 3.0 + 0.01 * t, par, eq7=True)
    ref6 = reference(path, lambda t: 3.0 + 0.01 * t, par)
    dF = ref7.at(5.0)['Fu_d'] - ref6.at(5.0)['Fu_d']
    assert float(dF) == pytest.approx(par.m11 * 0.01, rel=1e-4)
    env = reference(path, 5.0, par).envelope()
    st_ = steady_reference(1 / 50.0, 5.0, par)
    assert env['r_d'] == pytest.approx((0.1, 0.1))
    assert env['v_d'][0] == pytest.approx(float(st_['v_d']))
    with pytest.raises(ValueError, match="v_ref"):
        reference(path, -1.0, par)


@settings(max_examples=30, deadline=None)
@given(seed=st.integers(0, 2**31 - 1))
def test_feedforward_gives_the_ts_error_dynamics(seed):
    """de/dt of the nonlinear plant under Eq. (10) equals F(e, d) e + B uc (Eqs. 11-13)."""
    par = AUVParameters()
    rng = np.random.default_rng(seed)
    path = shortest_path((0, 0, 0), (0, 120, np.pi), 60.0)
    ref = reference(path, 5.0, par)
    t = rng.uniform(1, 20)
    rd = {k: float(v) for k, v in ref.at(t).items()}
    e = rng.uniform(-1, 1, 6) * [3, 3, 0.5, 1, 0.5, 0.3]
    uc = rng.uniform(-2, 2, 2)
    psi = rd['psi_d'] + e[2]
    c, s = np.cos(psi), np.sin(psi)
    q = np.array([rd['x_d'] + c * e[0] - s * e[1], rd['y_d'] + s * e[0] + c * e[1], psi,
                  rd['u_d'] + e[3], rd['v_d'] + e[4], rd['r_d'] + e[5]])
    np.testing.assert_allclose(tracking_error(q, rd), e, atol=1e-12)
    F = feedforward(e, rd, uc, par)
    qdot = auv_dynamics(t, q, F, par)
    h = 1e-6
    e_next = tracking_error(q + h * qdot, {k: float(v) for k, v in ref.at(t + h).items()})
    e_prev = tracking_error(q - h * qdot, {k: float(v) for k, v in ref.at(t - h).items()})
    edot_num = (e_next - e_prev) / (2 * h)
    Fm, Bm = error_model(par)
    f = sp.lambdify(list(ERROR_STATES) + list(SCHEDULING), Fm, 'numpy')
    edot_ts = np.array(f(*e, rd['u_d'], rd['v_d'], rd['r_d']), dtype=float) @ e + \
        np.array(Bm, dtype=float) @ uc
    np.testing.assert_allclose(edot_num, edot_ts, atol=1e-5)


@pytest.mark.parametrize("text, match", [
    ("[bogus]\nx = 1\n", r"unknown section \[bogus\]"),
    ("[mission]\nspeed = 3\n", "unknown key 'speed' in \\[mission\\]"),
    ("[mission]\nv_ref = -2\n", "mission.v_ref must be a positive"),
    ("[mission]\nradii = [70, 50]\n", "4 positive radii"),
    ("[vehicle]\nm11 = 0\n", r"vehicle\.m11 must be a positive number"),
    ("[vehicle]\nmass = 3\n", "unknown key 'mass'"),
    ("[error_box]\nre = [0.1, 0.5]\n", "error_box.re must be"),
    ("[design]\nQ = [1, 2]\n", "design.Q must be 6"),
    ("[error_box]\nue = [-1.5, 1.5]\n[initial]\nerror = [0, 0, 0, 5, 0, 0]\n",
     r"initial.error\[3\] = 5 lies outside"),
    ("not toml = = \n", "not valid TOML"),
    ('[mission]\nradii = [70.0, "50", 80.0, 60.0]\n', "mission.radii must hold numbers, got '50'"),
    ('[error_box]\nre = ["-0.5", "0.5"]\n', "error_box.re must hold numbers"),
    ('[simulation]\nrtol = "1e-7"\n', "simulation.rtol must be a positive number"),
    ('[simulation]\nmethod = "Euler"\n', r"simulation.method must be one of \['LSODA'"),
    ("[mission]\nwaypoints = [[0.0, 0.0, 0.0], [nan, 1.0, 0.0]]\nradii = [70.0]\n",
     "mission.waypoints is not finite"),
    ("[mission]\nv_ref = inf\n", "mission.v_ref is not finite"),
    ("[vehicle]\nm11 = true\n", "vehicle.m11 must be a positive number"),
    ("[design]\npole_radius = -1.0\n", "design.pole_radius must be 0"),
    ("[mission]\njunction_speed = 1.5\n", r"mission.junction_speed must be in \(0, 1\]"),
    ('[mission]\njunction_speed = "slow"\n', "mission.junction_speed .or .auto.. must be a "
     "positive number, got 'slow'"),
    ('[vehicle]\npreset = "titanic"\n',
     r"vehicle.preset must be one of \['cybership2', 'literature'\]"),
    ("[mission]\nwaypoints = [[0.0, 0.0, 0.0], [100.0, 50.0, 0.0], [100.0, 50.0, 90.0]]\n"
     "radii = [30.0, 30.0]\n", r"mission.waypoints 2 and 3 coincide at \(100, 50\) m"),
])
def test_mission_file_errors(tmp_path, text, match):
    f = tmp_path / "m.toml"
    f.write_text(text)
    with pytest.raises(ValueError, match=match):
        load_config(f)


@settings(max_examples=25, deadline=None)
@given(seed=st.integers(0, 2**31 - 1), factor=st.floats(0.2, 1.0), ramp=st.floats(5.0, 120.0))
def test_junction_slowdown_keeps_the_path_and_shrinks_the_jumps(seed, factor, ramp):
    """The slowed reference moves along the planned path at the profile's speed (its
    position's derivative, by differences, is v(t) along the path heading), slows to
    factor v_ref exactly at the junctions where the curvature changes, never below, and
    flies v_ref away from them; its jumps there are the steady ones at the slower speed
    (Eq. 5 and the sway steady state at factor v_ref)."""
    from auv_example.reference import junction_jumps, junction_slowdown

    rng = np.random.default_rng(seed)
    par = AUVParameters()
    wp = [(0, 0, 0), (300, float(rng.uniform(-150, 150)), float(rng.uniform(-1.5, 1.5))),
          (600, float(rng.uniform(-150, 150)), float(rng.uniform(-1.5, 1.5)))]
    path = plan(wp, [float(r) for r in rng.uniform(30, 90, 2)])
    v_ref = float(rng.uniform(0.5, 6.0))
    speed = junction_slowdown(path, v_ref, factor, ramp)
    ref = reference(path, speed, par, eq7=True)
    t = np.linspace(0.0, ref.duration, 3001)[1:-1]
    h = 1e-4
    d = ref.at(t)
    vel = (ref.states(t + h)[:2] - ref.states(t - h)[:2]) / (2 * h)
    along = np.array([np.cos(d['theta_d']), np.sin(d['theta_d'])]) * speed(t)
    np.testing.assert_allclose(vel, along, atol=2e-3 * v_ref)
    np.testing.assert_allclose(ref.arclength(ref.duration), path.length, rtol=1e-6)
    v = speed(t)
    assert np.all(v >= factor * v_ref * (1 - 1e-12)) and np.all(v <= v_ref * (1 + 1e-12))
    segs = path.segments
    jumps = junction_jumps(ref)
    s_j = np.cumsum([g.length for g in segs])[:-1]
    for j, (a, b) in enumerate(zip(segs[:-1], segs[1:], strict=True)):
        tb = ref.breakpoints[j + 1]
        if a.kappa == b.kappa:
            continue
        assert float(speed(tb)) == pytest.approx(factor * v_ref, rel=1e-5)
        st_a = steady_reference(a.kappa, factor * v_ref, par)
        st_b = steady_reference(b.kappa, factor * v_ref, par)
        assert jumps[j, 4] == pytest.approx(float(st_a['v_d'] - st_b['v_d']), abs=1e-5)
        assert jumps[j, 5] == pytest.approx(float(st_a['r_d'] - st_b['r_d']), abs=1e-5)
    changing = [sj for sj, a, b in zip(s_j, segs[:-1], segs[1:], strict=True)
                if a.kappa != b.kappa]
    far = np.all(np.abs(d['s'][:, None] - np.array(changing)[None, :]) > 1.01 * ramp, axis=1) \
        if changing else np.ones(t.shape, bool)
    np.testing.assert_allclose(v[far], v_ref, rtol=1e-12)


@settings(max_examples=20, deadline=None)
@given(seed=st.integers(0, 2**31 - 1), factor=st.floats(0.2, 0.9), ramp=st.floats(5.0, 120.0))
def test_a_slowed_reference_is_smooth_for_the_integrator(seed, factor, ramp):
    """The arc length of a slowed reference has a continuous derivative, the speed: at
    random times its one-sided slopes agree with each other and with v(t) (the speed
    itself may have corners, where two dips overlap).  A piecewise linear s(t) fails
    this (its slope jumps at every node, and an integrator at the mission's tolerance
    then steps node by node: 89 349 right-hand-side evaluations on the default mission
    slowed to half speed, 10 203 with a smooth s(t))."""
    from auv_example.reference import junction_slowdown

    rng = np.random.default_rng(seed)
    wp = [(0, 0, 0), (300, float(rng.uniform(-150, 150)), float(rng.uniform(-1.5, 1.5))),
          (600, float(rng.uniform(-150, 150)), float(rng.uniform(-1.5, 1.5)))]
    path = plan(wp, [float(r) for r in rng.uniform(30, 90, 2)])
    v_ref = float(rng.uniform(0.5, 6.0))
    speed = junction_slowdown(path, v_ref, factor, ramp)
    ref = reference(path, speed, AUVParameters(), eq7=True)
    t = rng.uniform(0.01, 0.99, 400) * ref.duration
    h = 1e-7 * ref.duration
    s = ref.arclength
    left, right = (s(t) - s(t - h)) / h, (s(t + h) - s(t)) / h
    np.testing.assert_allclose(left, right, atol=1e-4 * v_ref)
    np.testing.assert_allclose(0.5 * (left + right), ref.speed(t)[0], atol=1e-4 * v_ref)
    for t_scalar in t[:20]:            # the scalar path (the simulation's) is the same
        assert ref.arclength(float(t_scalar)) == pytest.approx(float(ref.arclength(
            np.array([t_scalar]))[0]), abs=1e-9 * v_ref * ref.duration)
        assert float(speed(float(t_scalar))) == pytest.approx(
            float(speed(np.array([t_scalar]))[0]), rel=1e-12)


def test_junction_slowdown_bad_arguments():
    from auv_example.reference import junction_slowdown

    path = shortest_path((0, 0, 0), (100, 50, 0), 20.0)
    for args, match in (((5.0, 0.0, 10.0), "factor"), ((5.0, 1.2, 10.0), "factor"),
                        ((5.0, 0.5, -1.0), "ramp"), ((np.nan, 0.5, 10.0), "v_ref")):
        with pytest.raises(ValueError, match=match):
            junction_slowdown(path, *args)


def _straight_ish_mission():
    from auv_example.dubins import plan
    par = AUVParameters()
    ref = reference(plan(np.array([[0.0, 0, 0], [300.0, 100, 0]]), [60.0]), 3.0, par)
    return par, ref, np.array([-3.0, 3.0, np.deg2rad(5.0), -0.5, 0.0, 0.0])


def test_input_bound_covers_the_junction_restarts():
    """With the reference's junction jumps as restarts, the certified level set holds e0
    and every jump, and on it every rule's feedback is within mu (checked with numpy:
    max over x'Px <= c of |F_k,i x| = sqrt(c F_k,i P^-1 F_k,i'))."""
    from auv_example.reference import junction_jumps
    from auv_example.sizing import input_bound, mission_box
    from auv_example.tracking import design_controller, error_tssystem

    par, ref, e0 = _straight_ish_mission()
    ts = error_tssystem(par, mission_box(ref, e0), ref.envelope())
    _, mu = input_bound(ref, par, 0.9)
    jumps = junction_jumps(ref)
    design = design_controller(ts, par, e0, mu=mu, restarts=jumps)
    ctrl, c = design.controller, design.level
    assert design.attempts[-1][1] == 'certified (input bound from e0 and restarts)'
    assert np.all(ctrl.lyapunov(np.vstack([e0, jumps])) <= c * (1 + 1e-9))
    Pinv = np.linalg.inv(ctrl.P)
    peak = np.array([[np.sqrt(c * f @ Pinv @ f) for f in F] for F in ctrl.gains])
    assert np.all(peak <= mu * (1 + 1e-6))


def test_input_bound_falls_back_to_e0_when_no_level_admits_the_restarts():
    """Restarts far outside any input-bounded level set (sway errors of 50 m/s): the
    design with them is proven infeasible (the cost-free problem is too, is_feasible),
    and the design from e0 alone is returned, its bound checked with numpy on its level
    set."""
    import tsfuzzy
    from auv_example.sizing import input_bound, mission_box
    from auv_example.tracking import design_controller, error_tssystem

    par, ref, e0 = _straight_ish_mission()
    ts = error_tssystem(par, mission_box(ref, e0), ref.envelope())
    _, mu = input_bound(ref, par, 0.9)
    restarts = np.array([[0.0, 0.0, 0.0, 0.0, 50.0, 0.0]])
    assert tsfuzzy.is_feasible(ts, tsfuzzy.DecayRate(0.05),
                               tsfuzzy.InputBound(mu, np.vstack([e0, restarts]))) is False
    design = design_controller(ts, par, e0, mu=mu, restarts=restarts)
    outcomes = [o for _, o in design.attempts]
    assert outcomes[0] == 'InfeasibleError (input bound from e0 and restarts)'
    assert outcomes[-1] == 'certified (input bound from e0)'
    ctrl, c = design.controller, design.level
    assert ctrl.lyapunov(e0) <= c * (1 + 1e-9) < ctrl.lyapunov(restarts[0])
    Pinv = np.linalg.inv(ctrl.P)
    peak = np.array([[np.sqrt(c * f @ Pinv @ f) for f in F] for F in ctrl.gains])
    assert np.all(peak <= mu * (1 + 1e-6))


def test_design_refusal_proves_a_too_small_input_bound():
    """A feedback share of 1e-3 of the headroom cannot bring e0 back at the decay rate:
    refused by the pre-check (one phase-I solve), and the full designs it stands for are
    infeasible at every level (the cost-free LMIs are homogeneous in the level)."""
    import tsfuzzy
    from auv_example.sizing import SHRINK, design_refusal, input_bound, mission_box
    from auv_example.tracking import error_tssystem

    par, ref, e0 = _straight_ish_mission()
    reason = design_refusal(ref, par, e0, None, 0.05, 1e-3)
    assert reason.startswith("no input-bounded design exists") and "input_fraction 0.001" in reason
    assert design_refusal(ref, par, e0, None, 0.05, 0.9) is None
    ts = error_tssystem(par, mission_box(ref, e0, None, min(SHRINK)), ref.envelope())
    _, mu = input_bound(ref, par, 1e-3)
    for level in (1e-2, 1.0, 1e2):
        assert tsfuzzy.is_feasible(ts, tsfuzzy.DecayRate(0.05),
                                   tsfuzzy.InputBound(mu, e0, level)) is False


def test_a_refused_decay_rate_suggests_only_what_was_checked():
    """CyberShip II at 0.2 m/s on 3 m radii: the decay rate is refused on the smallest box,
    and so is any smaller one: the message says Stability itself is proven infeasible,
    which cvxpy confirms on the same model (one quadratic V, common B: the single sum is
    exact); a mission whose decay rate passes is not refused."""
    import cvxpy as cp

    from auv_example.dubins import plan
    from auv_example.reference import reference
    from auv_example.sizing import SHRINK, design_refusal, mission_box
    from auv_example.tracking import error_tssystem

    par = AUVParameters.preset('cybership2')
    wp = np.array([[0.0, 0.0, 0.0], [15.0, 6.0, 45.0], [30.0, -4.0, -30.0]])
    wp[:, 2] = np.deg2rad(wp[:, 2])
    ref = reference(plan(wp, [3.0, 4.0]), 0.2, par)
    e0 = np.array([-0.3, 0.3, np.deg2rad(5.0), -0.05, 0.0, 0.0])
    reason = design_refusal(ref, par, e0, None, 0.0132)
    assert reason.startswith("no TS design exists") and "even Stability" in reason
    assert "passes this check" not in reason
    ts = error_tssystem(par, mission_box(ref, e0, None, min(SHRINK)), ref.envelope())
    n, m = ts.B.shape[1:]
    X = cp.Variable((n, n), symmetric=True)
    Ys = [cp.Variable((m, n)) for _ in range(ts.nrules)]
    cons = [X >> np.eye(n)] + [A @ X + X @ A.T - ts.B[0] @ Y - Y.T @ ts.B[0].T
                               << -1e-6 * np.eye(n) for A, Y in zip(ts.A, Ys, strict=True)]
    prob = cp.Problem(cp.Minimize(0), cons)
    prob.solve(solver='CLARABEL')
    assert prob.status == 'infeasible'
    par5, ref5, e05 = _straight_ish_mission()
    assert design_refusal(ref5, par5, e05, None, 0.05) is None



def _cvxpy_input_bound_status(ts, mu, x0) -> str:
    """cvxpy/Clarabel's status on the design's cost-free LMIs written directly: decay rate
    0.05 on every rule, x0 in the level set x'Px <= 1, each gain row within mu on it."""
    import cvxpy as cp

    n, m = ts.B.shape[1:]
    X = cp.Variable((n, n), symmetric=True)
    Ys = [cp.Variable((m, n)) for _ in range(ts.nrules)]
    cons = [cp.bmat([[np.ones((1, 1)), x0[None, :]], [x0[:, None], X]]) >> 0]
    for A, B, Y in zip(ts.A, ts.B, Ys, strict=True):
        cons.append(A @ X + X @ A.T - B @ Y - Y.T @ B.T + 0.1 * X << 0)
        cons += [cp.bmat([[X, Y[i][:, None]], [Y[i][None, :], np.array([[mu[i] ** 2]])]])
                 >> 0 for i in range(m)]
    prob = cp.Problem(cp.Minimize(0), cons)
    prob.solve(solver='CLARABEL')
    return prob.status


def test_a_design_with_too_little_headroom_is_refused_with_a_proof_that_cvxpy_confirms():
    """design_controller with the feedback allowed 1e-3 of the headroom raises
    InfeasibleError (every design proven: the level is the solver's, so no level and no
    cost admit it), and cvxpy/Clarabel, on the same model written directly as LMIs
    (decay rate, e0 in the level set, each gain row within mu on it), finds them
    infeasible; with 0.9 of the headroom the design is certified, with e0 in its level
    set x'Px <= 1 and every gain within mu there (numpy)."""

    import tsfuzzy
    from auv_example.sizing import input_bound, mission_box
    from auv_example.tracking import design_controller, error_tssystem

    par, ref, e0 = _straight_ish_mission()
    ts = error_tssystem(par, mission_box(ref, e0), ref.envelope())
    _, small = input_bound(ref, par, 1e-3)
    with pytest.raises(tsfuzzy.InfeasibleError, match="no input-bounded design"):
        design_controller(ts, par, e0, alpha=0.05, mu=small, hints=False)
    assert _cvxpy_input_bound_status(ts, small, e0) == 'infeasible'
    _, mu = input_bound(ref, par, 0.9)
    assert _cvxpy_input_bound_status(ts, mu, e0) == 'optimal'
    design = design_controller(ts, par, e0, alpha=0.05, mu=mu)
    ctrl = design.controller
    assert ctrl.certificate.passed and design.level == 1.0
    assert e0 @ ctrl.P @ e0 <= 1 + 1e-9
    reach = np.sqrt(np.einsum('kij,jl,kil->ki', ctrl.gains, np.linalg.inv(ctrl.P), ctrl.gains))
    assert np.all(reach <= mu * (1 + 1e-7))
    assert design.eta_unconstrained <= ctrl.eta * (1 + 1e-6)


def test_the_design_precheck_decides_the_lmis_the_design_solves(monkeypatch):
    """design_controller's phase-I pre-check must decide the design it stands for, whose
    level set holds e0 with the slack (InputBound from sqrt(INPUT_LEVEL_SLACK) e0).  The
    cost-free LMIs from a point x0 within mu are feasible iff those from t x0 within
    t mu are (X, Y scaled by t^2), so with the feedback share found by bisection at which
    e0 itself just fits, 1.2 times that share fits e0 but not sqrt(2) e0: refused by the
    pre-check (pdc never called) with the proof, which cvxpy confirms on the LMIs written
    directly; at 1.6 times the share the design is certified, e0 inside V <= 1/2."""

    import tsfuzzy
    from auv_example import tracking
    from auv_example.sizing import input_bound, mission_box
    from auv_example.tracking import INPUT_LEVEL_SLACK, design_controller, error_tssystem

    par, ref, e0 = _straight_ish_mission()
    ts = error_tssystem(par, mission_box(ref, e0), ref.envelope())
    _, mu = input_bound(ref, par, 0.9)
    decay = tsfuzzy.DecayRate(0.05)
    edge = tsfuzzy.bisect(lambda s: tsfuzzy.is_feasible(ts, decay, tsfuzzy.InputBound(
        s * mu, e0, 1.0)) is True, 1e-3, 1.0, 1e-3, largest=False)
    assert edge < 0.5
    slack = np.sqrt(INPUT_LEVEL_SLACK)
    assert _cvxpy_input_bound_status(ts, 1.2 * edge * mu, e0) == 'optimal'
    assert _cvxpy_input_bound_status(ts, 1.2 * edge * mu, slack * e0) == 'infeasible'
    real = tsfuzzy.pdc
    monkeypatch.setattr(tracking.tsfuzzy, 'pdc', lambda *a, **k: pytest.fail("pdc called"))
    with pytest.raises(tsfuzzy.InfeasibleError, match="proven infeasible without the cost"):
        design_controller(ts, par, e0, alpha=0.05, mu=1.2 * edge * mu, hints=False)
    monkeypatch.setattr(tracking.tsfuzzy, 'pdc', real)
    design = design_controller(ts, par, e0, alpha=0.05, mu=1.6 * edge * mu, hints=False)
    ctrl = design.controller
    assert ctrl.certificate.passed
    assert e0 @ ctrl.P @ e0 <= 1 / INPUT_LEVEL_SLACK + 1e-9
    reach = np.sqrt(np.einsum('kij,jl,kil->ki', ctrl.gains, np.linalg.inv(ctrl.P), ctrl.gains))
    assert np.all(reach <= 1.6 * edge * mu * (1 + 1e-7))


#: A short two-leg mission (TOML), shared by the end-to-end tests.
SHORT_MISSION = """
[mission]
waypoints = [[0, 0, 0], [150, 60, 90], [120, 220, 180]]
radii = [50, 60]
v_ref = 4.0
dt = 0.2
"""


@pytest.mark.slow
def test_a_fixed_junction_speed_is_flown(tmp_path):
    """mission.junction_speed = 0.6: the reference the vehicle flew moves at 0.6 v_ref at
    every junction (measured on its positions by differences), the path is the planned
    one, and summary.json reports the speed and a single attempt."""
    f = tmp_path / "short.toml"
    f.write_text(SHORT_MISSION.replace("v_ref = 4.0", "v_ref = 4.0\njunction_speed = 0.6"))
    result = run_mission(load_config(f), log=lambda *a: None)
    s = summary(result)
    ref, h = result.reference, 1e-3
    for j, tb in enumerate(ref.breakpoints[1:-1]):
        a, b = result.plan.segments[j:j + 2]
        if a.kappa != b.kappa:
            speed = np.hypot(*(ref.states(tb + h)[:2] - ref.states(tb - h)[:2])) / (2 * h)
            assert speed == pytest.approx(0.6 * 4.0, rel=1e-4)
    assert ref.arclength(ref.duration) == pytest.approx(result.plan.length, rel=1e-6)
    assert ref.duration > 1.2 * result.plan.length / 4.0
    assert s['mission']['junction_speed'] == 0.6
    assert [a['junction_speed'] for a in s['mission']['junction_attempts']] == [0.6]
    assert s['mission']['duration_s'] == pytest.approx(ref.duration)
    assert s['tracking']['final_position_error_m'] < 0.5 * np.hypot(-3.0, 3.0)


@pytest.mark.slow
def test_short_mission_end_to_end(tmp_path):
    f = tmp_path / "short.toml"
    f.write_text(SHORT_MISSION + """
[initial]
error = [-1.0, 1.5, 3.0, -0.2, 0.0, 0.0]
""")
    cfg = load_config(f)
    result = run_mission(cfg, log=lambda *a: None)
    summ = write_outputs(result, tmp_path / "out", log=lambda *a: None)
    for name in FIGURE_NAMES:
        assert (tmp_path / "out" / f"{name}.png").stat().st_size > 10_000
    on_disk = json.loads((tmp_path / "out" / "summary.json").read_text())
    assert on_disk['lmi']['certified'] and on_disk == json.loads(json.dumps(summ))
    assert summ['tracking']['final_position_error_m'] < 0.5
    assert summ['validity']['error_box_respected']
    assert summ['validity']['max_premise_use'] <= 1 + 1e-9
    assert summ['cost']['J'] <= summ['cost']['eta']
    assert summ['actuators']['peak_Fu_N'] <= summ['actuators']['Fu_max_N']
    assert summ['actuators']['peak_Fr_Nm'] <= summ['actuators']['Fr_max_Nm']
    # the commanded thrusts recomputed from the trajectory: feed-forward plus the PDC law
    from auv_example.tracking import feedforward
    sched = result.ref_states[3:].T
    refd = result.reference.at(result.timepts)
    uc = result.controller.control(result.errors.T, sched).T
    commanded = feedforward(result.errors, refd, uc, result.params)
    act = summ['actuators']
    assert act['peak_commanded_Fu_N'] == pytest.approx(np.max(np.abs(commanded[0])))
    assert act['peak_commanded_Fr_Nm'] == pytest.approx(np.max(np.abs(commanded[1])))
    within = np.max(np.abs(commanded[0])) <= act['Fu_max_N'] and \
        np.max(np.abs(commanded[1])) <= act['Fr_max_Nm']
    inside = all(np.all((result.errors[i] >= result.error_box[k][0])
                        & (result.errors[i] <= result.error_box[k][1]))
                 for k, i in (('psie', 2), ('ue', 3), ('re', 5)))
    assert summ['verdict'].startswith('certified') == (within and inside)
    # independent recomputation of the rms position error from the stored arrays
    pos = np.hypot(result.errors[0], result.errors[1])
    assert summ['tracking']['rms_position_error_m'] == pytest.approx(np.sqrt(np.mean(pos**2)))
    assert summary(result)['mission']['length_m'] == pytest.approx(result.plan.length)
    # every key of summary.json is documented, and nothing documented is missing
    from auv_example.mission import SUMMARY_KEYS

    def walk(prefix, value):
        if isinstance(value, dict):
            for k, v in value.items():
                yield from walk(f"{prefix}.{k}" if prefix else k, v)
        else:
            yield prefix
    assert set(walk('', on_disk)) == set(SUMMARY_KEYS)


@settings(max_examples=25, deadline=None)
@given(gx=st.floats(150, 400), gy=st.floats(-150, 150), gth=st.floats(-1.5, 1.5),
       r1=st.floats(20, 80), r2=st.floats(20, 80), v=st.floats(0.5, 6.0),
       kind=st.sampled_from(['dubins', 'dubins slowed', 'clothoids steady',
                             'clothoids dynamic', 'clothoids slowed']),
       factor=st.floats(0.3, 0.9))
@example(gx=150.0, gy=-1e-161, gth=0.0, r1=20.0, r2=20.0, v=1.0, kind='dubins', factor=0.5)
def test_reference_scalar_and_vector_paths_agree(gx, gy, gth, r1, r2, v, kind, factor):
    """The simulation's scalar fast path of Reference.at against the vectorised one, on
    every kind of reference: constant or slowed speed, arcs and lines or clothoids, steady
    or dynamic sway (the scalar path once took a clothoid's start curvature for the whole
    clothoid), at times inside the segments, at the junctions from both sides, and past
    the ends.  A goal on the start's line (``gy`` of 1e-161) gives an arc of zero length:
    at its junction the reference is the next segment's."""
    from auv_example.dubins import cc_plan
    from auv_example.reference import junction_slowdown
    wp = np.array([[0.0, 0.0, 0.0], [gx, gy, gth], [gx + 250.0, gy - 120.0, -gth]])
    path = (plan if kind.startswith('dubins') else cc_plan)(wp, [r1, r2])
    speed = junction_slowdown(path, v, factor, 4.0 * v) if kind.endswith('slowed') else v
    ref = reference(path, speed, AUVParameters(), eq7=kind.endswith('slowed'),
                    sway='dynamic' if kind.endswith('dynamic') else 'steady')
    t = np.concatenate([np.linspace(-1.0, ref.duration + 1.0, 61), ref.breakpoints])
    keys = ('x_d', 'y_d', 'psi_d', 'theta_d', 'u_d', 'v_d', 'r_d', 'Fu_d', 'Fr_d', 'kappa', 's')

    def agree(one, vec, i):
        for k in keys:
            assert isinstance(one[k], float)
            assert one[k] == pytest.approx(float(vec[k][i]), rel=1e-9, abs=1e-9), k
    vec = ref.at(t)
    for i, ti in enumerate(t):
        agree(ref.at(float(ti)), vec, i)
    for j in range(len(ref.breakpoints) - 1):                 # both sides of a junction
        ends = ref.breakpoints[j:j + 2]
        side = ref.at(ends, segment=j)
        for i, tb in enumerate(ends):
            agree(ref.at(float(tb), segment=j), side, i)
    for j, tb in enumerate(ref.breakpoints[1:-1], start=1):   # a junction's own time: new segment
        k = j              # the last segment starting there: one of zero length is never flown
        while k + 1 < len(ref.breakpoints) - 1 and ref.breakpoints[k + 1] == tb:
            k += 1
        assert ref.at(float(tb))['kappa'] == pytest.approx(float(path.segments[k].curvature(0.0)))


def test_shipped_mission_file_documents_the_defaults():
    from pathlib import Path

    import auv_example
    path = Path(auv_example.__file__).with_name("mission.toml")
    assert load_config(path) == load_config()


def test_precheck_refuses_what_the_actuators_cannot_fly_and_says_what_fits():
    """8 m/s on the default legs needs more yaw moment than Fr_max: refused before any
    synthesis, and the suggested speed and radius scaling are checked independently."""
    from auv_example.mission import MissionRefused, feedforward_peaks, precheck
    from auv_example.vehicle import AUVParameters

    cfg = load_config()
    wp = np.asarray(cfg['mission']['waypoints'], dtype=float)
    wp[:, 2] = np.deg2rad(wp[:, 2])
    radii, par = cfg['mission']['radii'], AUVParameters()
    mission = plan(wp, radii)
    limits = np.array([par.Fu_max, par.Fr_max])
    with pytest.raises(MissionRefused, match=r"on leg \d .* above Fr_max") as err:
        precheck(mission, wp, radii, 8.0, par)
    msg = str(err.value)
    v_fit = float(msg.split("v_ref <= ")[1].split(" m/s")[0])
    assert np.all(feedforward_peaks(reference(mission, v_fit * 0.999, par)) <= limits)
    assert np.any(feedforward_peaks(reference(mission, v_fit * 1.02, par)) > limits)
    k = float(msg.split("radii x ")[1].split(" ")[0])
    wider = plan(wp, [k * 1.001 * r for r in radii])
    assert np.all(feedforward_peaks(reference(wider, 8.0, par)) <= limits)
    precheck(mission, wp, radii, 5.0, par)            # the default passes


@pytest.mark.slow
def test_saturation_is_applied_and_loses_the_guarantee(tmp_path, capsys, monkeypatch):
    """A design given more thrust than the actuators have (the headroom overstated
    threefold): the plant gets the clipped thrust, the verdict is 'guarantee lost' and
    the exit code 3.  The run is flown at the paper's constant speed only, and without the
    last round's start-contained design (whose thrust bound on its level set, from the
    same overstated headroom, keeps this mission unsaturated: 335 of 500 N)."""
    from auv_example import actuators, mission
    from auv_example.mission import main, saturate
    from auv_example.vehicle import AUVParameters

    real = actuators.headroom
    monkeypatch.setattr(actuators, 'headroom', lambda ref, params: 3.0 * real(ref, params))
    monkeypatch.setattr(mission, 'contain_start', lambda *a, **k: None)

    np.testing.assert_allclose(saturate(np.array([[2500.0, -10.0], [-900.0, 100.0]]),
                                        AUVParameters()), [[2000.0, -10.0], [-500.0, 100.0]])
    f = tmp_path / "weak.toml"
    # at the paper's constant speed only (junction_speed = "auto" would fly it again slower)
    f.write_text(SHORT_MISSION.replace("v_ref = 4.0", "v_ref = 4.0\njunction_speed = 1.0") + """
[vehicle]
Fu_max = 500.0
[design]
input_fraction = 1.0
[initial]
error = [-3.0, 3.0, 5.0, -1.2, 0.0, 0.0]
""")
    code = main(['--config', str(f), '--out', str(tmp_path / 'out')])
    summ = json.loads((tmp_path / 'out' / 'summary.json').read_text())
    act = summ['actuators']
    assert code == 3 and summ['verdict'] == 'guarantee lost'
    unit = {'Fu': 'N', 'Fr': 'Nm'}
    assert any(act[f'saturated_{a}_s'] > 0
               and act[f'peak_commanded_{a}_{u}'] > act[f'{a}_max_{u}'] for a, u in unit.items())
    for a, u in unit.items():
        assert act[f'peak_{a}_{u}'] <= act[f'{a}_max_{u}'] + 1e-9
    assert capsys.readouterr().out.strip().splitlines()[-1].startswith("verdict: guarantee lost")


def test_command_errors_are_one_line_with_exit_code_2(tmp_path, capsys):
    from auv_example.mission import main

    afile = tmp_path / "file"
    afile.write_text("x")
    assert main(['--out', str(afile)]) == 2
    f = tmp_path / "dt.toml"
    f.write_text("[mission]\ndt = 1e-6\n")
    assert main(['--config', str(f), '--out', str(tmp_path / 'o')]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 2 and "exists and is not a directory" in err[0]
    assert "output samples" in err[1] and "use dt >=" in err[1]


def test_verdicts():
    from types import SimpleNamespace

    from auv_example.evaluation import mission_verdict
    from auv_example.mission import EXIT_CODES

    proven, unproven = (SimpleNamespace(holds=h, reason='why') for h in (True, False))
    assert mission_verdict(proven, True, [0.0, 0.0]) == ('certified a priori', 'why')
    assert mission_verdict(unproven, True, [0.0, 0.0])[0] == 'certified a posteriori'
    assert mission_verdict(proven, False, [0.0, 0.0])[0] == 'guarantee lost'
    assert mission_verdict(proven, True, [0.0, 1.5]) == (
        'guarantee lost', 'Fr saturated 1.5 s (the design assumes unsaturated thrust)')
    assert EXIT_CODES == {'certified a priori': 0, 'certified a posteriori': 0,
                          'guarantee lost': 3}


def test_vehicle_presets(tmp_path):
    from auv_example.config import vehicle_parameters
    from auv_example.vehicle import PRESETS, AUVParameters

    f = tmp_path / "ship.toml"
    f.write_text('[vehicle]\npreset = "cybership2"\nFr_max = 2.0\n')
    par = vehicle_parameters(load_config(f))
    assert (par.m11, par.m22, par.m33, par.d11, par.d22, par.d33) == \
        (25.8, 33.8, 2.76, 0.72, 0.89, 1.9)                       # Skjetne et al. (2004)
    assert par.Fr_max == 2.0 and par.Fu_max == PRESETS['cybership2']['parameters']['Fu_max']
    assert vehicle_parameters(load_config()) == AUVParameters()
    assert all('source' in p and 'assumption' in p['source'] for p in PRESETS.values())
    scaled = par.scaled((2.0, 1.0, 0.5), (1.0, 3.0, 1.0))
    assert (scaled.m11, scaled.m22, scaled.m33, scaled.d11, scaled.d22, scaled.d33) == \
        (51.6, 33.8, 1.38, 0.72, 2.67, 1.9) and scaled.Fr_max == par.Fr_max
    with pytest.raises(ValueError, match="3 factors each, got 2 and 3"):
        par.scaled((1.0, 1.0), (1.0, 1.0, 1.0))


def _mission_grid():
    """The quick missions of benchmarks/missions_grid.py (one list serves both)."""
    import sys
    from pathlib import Path
    sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "benchmarks"))
    import missions_grid
    return missions_grid, [missions_grid.GRID[i] for i in (6, 9, 4, 11, 3, 0, 10)]


MISSIONS_GRID, GRID = _mission_grid()


@pytest.mark.slow
@pytest.mark.parametrize("vehicle, v_ref, radii, waypoints, e0", GRID,
                         ids=[f"{g[0]}-{g[1]}mps-R{g[2][0]:g}" for g in GRID])
def test_user_missions_are_certified_converge_or_are_refused_up_front(vehicle, v_ref, radii,
                                                                      waypoints, e0):
    """Each mission either completes with an honest verdict (certified ones stayed in the
    box without saturation; every completed one converged: final position error below half
    the initial offset, no saturation), or is refused up front: by the physical pre-check
    in under 5 s, by a proof (phase-I solves) in under 10 s."""
    import time

    from auv_example.mission import MissionRefused, run_mission, summary

    cfg = MISSIONS_GRID.mission_config(vehicle, v_ref, radii, waypoints, e0)
    t0 = time.perf_counter()
    try:
        s = summary(run_mission(cfg, log=lambda *a: None))
    except MissionRefused as err:
        took = time.perf_counter() - t0
        if "what fits is v_ref <=" in str(err):         # the physical pre-check
            assert took < 5.0
        else:                                           # a refusal that rests on a proof
            assert "no TS design exists" in str(err) and took < 10.0
        return
    act, val = s['actuators'], s['validity']
    saturated = act['saturated_Fu_s'] + act['saturated_Fr_s'] > 0
    # junction speeds: the constant speed first; a slower one only after a run that did
    # not hold (saturated, or left the box)
    tried = s['mission']['junction_attempts']
    assert tried[0]['junction_speed'] == 1.0
    assert all(a['outcome'] in ('guarantee lost', 'converged, unsaturated', 'no design')
               for a in tried[:-1])
    assert s['mission']['junction_speed'] in [a['junction_speed'] for a in tried]
    if s['verdict'].startswith('certified'):
        assert val['error_box_respected'] and not saturated
    else:
        assert s['verdict'] == 'guarantee lost'
        assert saturated or not val['error_box_respected']
    assert not saturated
    assert s['tracking']['final_position_error_m'] < 0.5 * np.hypot(e0[0], e0[1])


@pytest.mark.slow
def test_pole_radius_bounds_every_rule_of_the_mission_design(tmp_path):
    """[design] pole_radius: every vertex closed loop of the certified design has its
    eigenvalues in the disk (numpy eigenvalues, not the solver's word)."""
    f = tmp_path / "disk.toml"
    f.write_text(SHORT_MISSION + "[design]\npole_radius = 2.0\n")
    result = run_mission(load_config(f), log=lambda *a: None)
    ctrl, ts = result.controller, result.ts
    from tsfuzzy import PoleRegion
    assert any(isinstance(c, PoleRegion) for c in ctrl.criteria)
    for k in range(ts.nrules):
        assert np.max(np.abs(np.linalg.eigvals(ts.A[k] - ts.B[k] @ ctrl.gains[k]))) < 2.0


@pytest.mark.slow
def test_the_model_ship_mission_file_is_certified(tmp_path, capsys):
    """auv_example/model_ship.toml: CyberShip II at 0.2 m/s on 15 m radii completes
    certified, with its thrust within the limits and the error in the box."""
    from pathlib import Path

    from auv_example.mission import main
    mission = Path(__file__).resolve().parents[1] / "auv_example" / "model_ship.toml"
    assert main(['--config', str(mission), '--out', str(tmp_path / 'ship')]) == 0
    summ = json.loads((tmp_path / 'ship' / 'summary.json').read_text())
    assert summ['verdict'].startswith('certified')
    assert summ['validity']['max_premise_use'] <= 1 + 1e-9
    assert summ['actuators']['saturated_Fu_s'] == summ['actuators']['saturated_Fr_s'] == 0
    assert summ['tracking']['final_position_error_m'] < 0.5 * np.hypot(0.2, 0.2)
    # the printed peaks of a vessel with 2 N thrusters are not rounded to 0
    act = summ['actuators']
    line = next(x for x in capsys.readouterr().out.splitlines() if 'peak Fu' in x)
    assert f"peak Fu {act['peak_commanded_Fu_N']:.4g} commanded" in line
    assert act['peak_commanded_Fu_N'] < 1 and "peak Fu 0 " not in line


@settings(max_examples=20, deadline=None)
@given(seed=st.integers(0, 2**31 - 1))
def test_junction_jumps_are_the_jumps_of_the_tracking_error(seed):
    """At every junction, the error of any vehicle state seen from the segment after it
    minus the error seen from the segment before it is the reference-only jump."""
    from auv_example.reference import junction_jumps

    rng = np.random.default_rng(seed)
    p = plan([(0, 0, 0), (300, 100, 1.0), (500, -100, -1.0)], [60, 40])
    ref = reference(p, float(rng.uniform(0.5, 6.0)))
    jumps = junction_jumps(ref)
    assert jumps.shape == (len(ref.breakpoints) - 2, 6)
    for j, tb in enumerate(ref.breakpoints[1:-1]):
        q = rng.normal(size=6) * [50, 50, 3, 2, 1, 0.3]
        before = tracking_error(q, ref.at(tb, segment=j))
        after = tracking_error(q, ref.at(tb, segment=j + 1))
        diff = after - before
        diff[2] = np.mod(diff[2] + np.pi, 2 * np.pi) - np.pi
        np.testing.assert_allclose(diff, jumps[j], atol=1e-9)


@pytest.mark.slow
def test_a_priori_verdict_is_borne_out_by_the_simulation():
    """A mission the design proves before simulation (e0 contained, input fraction leaving
    room for the coupling terms) stays, when simulated, in the box, below the proven
    thrust bound and on the proven Lyapunov decay; a mission with junctions (now proven a
    priori too, by the jump budgets of sizing.proof_points) has its simulated V below the
    proven bound at every segment start, whichever its verdict."""
    import copy

    from auv_example.config import load_config
    from auv_example.mission import run_mission, summary

    cfg = copy.deepcopy(load_config())
    cfg['mission'].update(waypoints=[[0, 0, 0], [300, 0, 0]], radii=[50.0], v_ref=2.0, dt=0.5)
    cfg['initial']['error'] = [-1.0, 1.0, 3.0, -0.2, 0.0, 0.0]
    cfg['design'].update(contain_e0=True, input_fraction=0.6)
    r = run_mission(cfg, log=lambda *a: None)
    s = summary(r)
    val = s['validity']
    assert s['verdict'] == 'certified a priori' and val['a_priori_holds']
    assert val['error_box_respected']
    V = r.controller.lyapunov(r.errors.T)
    assert np.all(V <= val['a_priori_level'] * (1 + 1e-6))
    decay = V[0] * np.exp(-2 * r.controller.alpha * r.timepts)
    assert np.all(V <= decay * (1 + 1e-4) + 1e-9)
    assert np.all(np.abs(r.commanded).max(axis=1) <= np.array(val['a_priori_thrust_bound']))
    final = np.hypot(*r.errors[:2, -1])
    assert final <= val['a_priori_final_position_bound_m'] * (1 + 1e-6)
    assert f"{val['a_priori_final_position_bound_m']:.3g} m" in s['verdict_reason']

    cfg['mission'].update(waypoints=[[0, 0, 0], [400, 150, 0]], radii=[100.0])
    cfg['design'].update(contain_e0=False, input_fraction=0.9)
    r = run_mission(cfg, log=lambda *a: None)
    s = summary(r)
    starts = [int(np.searchsorted(r.timepts, tb)) for tb in r.reference.breakpoints[:-1]]
    assert len(starts) >= 3
    assert s['verdict'] in ('certified a priori', 'certified a posteriori')
    assert s['validity']['error_box_respected']
    sim = r.controller.lyapunov(r.errors[:, starts].T)
    assert np.all(sim <= np.array(s['validity']['a_priori_segment_bounds']) * (1 + 1e-6))
    if s['verdict'] == 'certified a priori':
        V = r.controller.lyapunov(r.errors.T)
        assert np.all(V <= s['validity']['a_priori_level'] * (1 + 1e-6))


@pytest.mark.slow
def test_a_start_that_leaves_the_sized_box_is_flown_with_e0_in_the_certified_region(
        monkeypatch):
    """At 0.5 m/s from a 4 m offset the sized design's transient leaves its box (re is
    sized to the slow reference's turn rate) and every grown one; the design whose
    certified region holds e0 on the first box is flown last, and the simulation bears
    its proof out: V(e0) within the level, V decaying at the certified rate until the
    first junction, the error in the box all along.  The whole-mission proofs are left out
    (prove_mission returns the sized design, no designs per segment): with the jump budgets
    of sizing.proof_points this mission is proven a priori on its first box."""
    import copy

    from auv_example import mission

    def unproven(sized, *args, **kw):
        sized.proof = "not sought (test)"
        return sized
    monkeypatch.setattr(mission, 'prove_mission', unproven)
    cfg = copy.deepcopy(load_config())
    cfg['mission'].update(waypoints=[[0, 0, 0], [300, 120, 45]], radii=[30.0], v_ref=0.5,
                          dt=0.5)
    cfg['initial']['error'] = [-3.0, 3.0, 5.0, -0.5, 0.0, 0.0]
    cfg['design']['segments'] = False      # the designs per segment prove it a priori
    r = run_mission(cfg, log=lambda *a: None)
    s = summary(r)
    assert not s['segments']['tried']
    rounds = s['sizing']['regrowth']
    assert all(r['outcome'].startswith(('left the box', 'no certified design'))
               for r in rounds[:-1])
    assert rounds[-1] == {'round': 'start contained', 'box': rounds[0]['box'],
                          'outcome': 'stayed inside'}
    assert s['verdict'] == 'certified a posteriori' and s['validity']['error_box_respected']
    assert s['sizing']['proof'].startswith('e0 inside the certified region')
    ctrl, level = r.controller, r.sizing.design.level
    V = ctrl.lyapunov(r.errors.T)
    assert V[0] <= level * (1 + 1e-6)
    first = r.timepts < r.reference.breakpoints[1]       # the jump is at the junction
    decay = V[0] * np.exp(-2 * ctrl.alpha * r.timepts[first])
    assert np.all(V[first] <= decay * (1 + 1e-4) + 1e-9)


@pytest.mark.slow
def test_a_grown_box_refused_at_the_decay_rate_is_designed_at_a_slower_one():
    """The model ship's mission without its hand-set pole disk: the sized design's error
    leaves the box (re), the grown box is refused at the vessel's decay rate and designed
    at a slower one of mission.REGROW_DECAY_SHARES; that flight stays in its box and is
    kept, certified a posteriori.  Checked against the simulation and numpy: the kept
    controller's decay rate is the round's, its LMIs hold at that rate on every rule of
    the grown box's model (eigenvalues), the error stays in the box, no saturation."""
    from pathlib import Path

    from auv_example.mission import REGROW_DECAY_SHARES
    from auv_example.sizing import decay_rate

    mission = Path(__file__).resolve().parents[1] / "auv_example" / "model_ship.toml"
    cfg = load_config(mission)
    cfg['design']['pole_radius'] = 0.0
    r = run_mission(cfg, log=lambda *a: None)
    s = summary(r)
    rounds = [x for x in s['sizing']['regrowth'] if isinstance(x['round'], int)]
    alpha = decay_rate(AUVParameters.preset('cybership2'))
    assert rounds[0]['decay_rate'] == pytest.approx(alpha)
    assert rounds[0]['outcome'].startswith('left the box')
    kept = rounds[-1]
    assert kept['outcome'] == 'stayed inside' and kept['round'] >= 1
    assert kept['decay_rate'] < alpha
    assert any(kept['decay_rate'] == pytest.approx(f * alpha) for f in REGROW_DECAY_SHARES)
    assert s['verdict'] == 'certified a posteriori'
    ctrl, ts = r.controller, r.ts
    assert ctrl.alpha == pytest.approx(kept['decay_rate'])
    for k in range(ts.nrules):
        G = ts.A[k] - ts.B[k] @ ctrl.gains[k]
        M = G.T @ ctrl.P + ctrl.P @ G + 2 * kept['decay_rate'] * ctrl.P
        assert np.linalg.eigvalsh(M)[-1] <= 1e-9 * np.abs(M).max()
    assert np.linalg.eigvalsh(ctrl.P)[0] > 0
    idx = {'psie': 2, 'ue': 3, 're': 5}
    for key, (lo, hi) in r.error_box.items():
        assert kept['box'][key] == pytest.approx(hi)
        assert np.all((r.errors[idx[key]] >= lo - 1e-9) & (r.errors[idx[key]] <= hi + 1e-9))
    assert s['actuators']['saturated_Fu_s'] == s['actuators']['saturated_Fr_s'] == 0


@pytest.mark.parametrize('certified,calls,kept', [
    ((), [1.0, 0.25], None),
    ((1.0,), [1.0], 1.0),
    ((0.5, 0.25), [1.0, 0.25, 0.5], 0.5),
    ((0.25,), [1.0, 0.25, 0.5], 0.25),
])
def test_a_regrown_box_refused_at_the_slowest_rate_skips_the_rates_between(
        monkeypatch, certified, calls, kept):
    """mission._regrown tries the fastest decay rate, then the slowest: a design feasible
    at a rate is feasible at every slower one, so a refusal at the slowest ends the search
    (the rates between are never tried); otherwise the first certified rate from the
    fastest is kept, the slowest's design if none between is."""
    import tsfuzzy
    from auv_example import mission

    tried = []

    def fake_size(ref, ds, observed, shrink, alpha):
        tried.append(alpha)
        if alpha not in certified:
            raise tsfuzzy.InfeasibleError(f"refused at {alpha}")
        return f"design at {alpha}"

    monkeypatch.setattr(mission, '_size', fake_size)
    rates = [1.0, 0.5, 0.25]
    if kept is None:
        with pytest.raises(tsfuzzy.InfeasibleError, match="refused at 0.25"):
            mission._regrown(None, None, {}, 1.0, rates)
    else:
        design, alpha, refusals = mission._regrown(None, None, {}, 1.0, rates)
        assert (design, alpha) == (f"design at {kept}", kept)
        assert [a for a, _ in refusals] == [a for a in rates if a > kept and a in tried]
    assert tried == calls


def test_the_guarantee_bounds_the_thrust_of_eq10_on_its_level_set():
    """mission_guarantee's thrust bound against Eq. (10) itself (tracking.feedforward): the
    commanded |Fu|, |Fr| maximised over the certified level set and the reference envelope
    (Nelder-Mead from the worst directions of the gains, the feed-forward at its peaks) stay
    within the bound, and reach most of what it adds to the feed-forward (the bound of the
    feedback and the linear coupling together, OutputBound over thrust_map, is nearly
    tight)."""
    from scipy.optimize import minimize

    import tsfuzzy
    from auv_example.actuators import feedforward_peaks, headroom
    from auv_example.guarantee import mission_guarantee
    from auv_example.sizing import mission_box
    from auv_example.tracking import error_tssystem, feedforward, thrust_map
    ref = reference(plan(np.array([[0.0, 0, 0], [200.0, 100, 0]]), [50.0]), 5.0)
    p = AUVParameters()
    e0 = np.array([-1.0, 1.0, 0.05, -0.3, 0.0, 0.0])
    env = ref.envelope()
    ts = error_tssystem(p, mission_box(ref, e0), env)
    C, D = thrust_map(p, env)
    room = headroom(ref, p)
    region = {**tsfuzzy.validity_box(ts), 've': (-0.5, 0.5)}
    ctrl = tsfuzzy.pdc(ts, tsfuzzy.DecayRate(0.01), tsfuzzy.RegionContains(e0, 1.0, region),
                       tsfuzzy.OutputBound(C, D, 0.7 * room, e0, 1.0), hints=False)
    mu = tsfuzzy.OutputBound(np.zeros((2, 6)), np.eye(2), 1.0, e0).bound(ctrl)
    g = mission_guarantee(ctrl, ref, e0, p, 1.0, mu)
    ff = feedforward_peaks(ref).max(axis=0)
    w, V = np.linalg.eigh(ctrl.P)
    L = V @ np.diag(w ** -0.5)                  # e = L u / |u| sqrt(level): V(e) = level
    lo, hi = (np.array([env[k][i] for k in ('u_d', 'v_d', 'r_d')]) for i in (0, 1))

    def thrust(z, ch):
        e = L @ z[:6] / np.linalg.norm(z[:6]) * np.sqrt(g.level)
        s = lo + (hi - lo) * 0.5 * (1 + np.tanh(z[6:]))
        refs = dict(u_d=s[0], v_d=s[1], r_d=s[2], Fu_d=ff[0], Fr_d=ff[1])
        return abs(feedforward(e, refs, ctrl.control(e, s), p)[ch])
    rng = np.random.default_rng(5)
    Pinv = np.linalg.inv(ctrl.P)
    for ch in (0, 1):
        rows = [(Cv - D @ F)[ch] for Cv in C for F in ctrl.gains]
        worst = sorted(rows, key=lambda c: -c @ Pinv @ c)[:4]
        peak = 0.0
        for c in worst:
            for sign in (1.0, -1.0):
                z0 = np.concatenate([sign * np.linalg.solve(L, Pinv @ c), rng.normal(size=3)])
                r = minimize(lambda z, ch=ch: -thrust(z, ch), z0, method='Nelder-Mead',
                             options=dict(maxiter=1500, xatol=1e-6, fatol=1e-6))
                peak = max(peak, -r.fun)
        assert peak <= g.thrust_bound[ch] * (1 + 1e-9), (ch, peak, g.thrust_bound)
        assert peak - ff[ch] >= 0.7 * (g.thrust_bound[ch] - ff[ch]), (ch, peak, g.thrust_bound)
    assert np.all(g.thrust_bound - ff <= 0.7 * room + p.m22 * 0.5 * region['re'][1] + 1e-6)


def test_jumps_that_no_region_can_hold_are_refused_without_a_solve(monkeypatch):
    """prove_mission on a Dubins mission whose junction jumps, over any budgets at the
    largest decay rate, leave the validity box: refused in numpy (pdc made to fail if
    called), naming the state and the figure.  Checked here from the recursion itself:
    |Delta_j|_P of any level set inside the box is at least Delta_j's size relative to
    the box, and the recursion run on those sizes exceeds 1 (no budgets help)."""
    import tsfuzzy
    from auv_example.reference import junction_jumps
    from auv_example.sizing import PROOF_SHARES, prove_mission, size_design

    par = AUVParameters()
    ref = reference(plan(np.array([[0.0, 0, 0], [150.0, 60, 45], [300.0, -40, -30]]),
                         [30.0, 30.0]), 5.0, par)
    e0 = np.array([-1.0, 1.0, 0.05, -0.3, 0.0, 0.0])
    sized = size_design(ref, par, e0, alpha=0.05, hints=False)
    monkeypatch.setattr(tsfuzzy, 'pdc', lambda *a, **k: pytest.fail("pdc called"))
    out = prove_mission(sized, ref, par, e0, 0.05)
    assert out is sized and out.proof.startswith('not proven a priori')
    assert out.proof.count("leave the validity box") == len(PROOF_SHARES)
    box = sized.error_box
    half = np.array([np.inf, np.inf, box['psie'][1], box['ue'][1], np.inf, box['re'][1]])
    jumps, durations = junction_jumps(ref), np.diff(ref.breakpoints)[:-1]
    rho = peak = float(np.max(np.abs(e0) / half))
    for d, T in zip(jumps, durations, strict=True):
        rho = rho * np.exp(-0.05 * T) + float(np.max(np.abs(d) / half))
        peak = max(peak, rho)
    assert peak > 1
    assert "against" in out.proof and "at every decay rate up to 0.05" in out.proof


@settings(max_examples=40, deadline=None)
@given(seed=st.integers(0, 10 ** 6), t=st.floats(0.05, 20.0))
def test_product_rows_bound_the_product_on_every_level_set(seed, t):
    """The proof's bound of a product of errors: on x'Px <= 1, |x_v x_r| <= (peak of
    (sqrt(t) x_v +- x_r / sqrt(t)))^2 / 4 for any t > 0 and any P, with equality at t =
    B / A when X_vr = 0 (A, B the extents); checked against the exact peak
    (|X_vr| + sqrt(X_vv X_rr)) / 2 and against samples of the boundary."""
    rng = np.random.default_rng(seed)
    M = rng.normal(size=(6, 6))
    X = M @ M.T + 0.05 * np.eye(6)          # X = P^-1
    v, r = 4, 5
    rows = np.zeros((2, 6))
    rows[:, v] = np.sqrt(t)
    rows[:, r] = [1 / np.sqrt(t), -1 / np.sqrt(t)]
    bound = np.max(np.einsum('ij,jk,ik->i', rows, X, rows)) / 4
    exact = (abs(X[v, r]) + np.sqrt(X[v, v] * X[r, r])) / 2
    L = np.linalg.cholesky(X)
    z = rng.normal(size=(6, 4000))
    x = L @ (z / np.linalg.norm(z, axis=0))       # on x'X^-1 x = 1
    sampled = np.max(np.abs(x[v] * x[r]))
    assert sampled <= exact * (1 + 1e-9) and exact <= bound * (1 + 1e-9)
    X[v, r] = X[r, v] = 0.0
    X[v, v] += 1e-9                                # keep it positive definite
    tight = np.sqrt(X[r, r] / X[v, v])
    rows[:, v], rows[:, r] = np.sqrt(tight), [1 / np.sqrt(tight), -1 / np.sqrt(tight)]
    assert np.isclose(np.max(np.einsum('ij,jk,ik->i', rows, X, rows)) / 4,
                      np.sqrt(X[v, v] * X[r, r]) / 2, rtol=1e-9)


@settings(max_examples=30, deadline=None)
@given(seed=st.integers(0, 10 ** 6), share=st.floats(0.05, 0.5))
def test_product_caps_keep_the_products_and_make_the_points_smallest(seed, share):
    """sizing.product_caps: the extents it returns hold ve re and ve ue at twice the share
    (the peak of an uncorrelated product is half the product of the extents), keep psie,
    and give proof points no larger (relative size) than the box's own extents or any
    sway extent drawn at random."""
    from auv_example.sizing import product_caps, proof_points

    rng = np.random.default_rng(seed)
    par = AUVParameters()
    room = rng.uniform(50, 2000, size=2)
    box = {'re': (-0.5, 0.5), 'ue': (-1.5, 1.5), 'psie': (-0.785, 0.785)}
    e0 = np.array([-3.0, 3.0, 0.1, rng.uniform(-1, 1), 0.0, 0.0])
    jumps = rng.normal(size=(3, 6)) * [0, 0, 0.2, 0.05, 1.0, 0.1]
    durations = rng.uniform(2.0, 60.0, size=3)
    caps = product_caps(par, room, share, box, e0, jumps, durations, 0.05)
    grow, bend = 2 * share * room / [par.m22, abs(par.m11 - par.m22)]
    assert caps['ve'][1] * caps['re'][1] <= grow * (1 + 1e-9)
    assert caps['ve'][1] * caps['ue'][1] <= bend * (1 + 1e-9)
    assert caps['psie'] == box['psie'] and caps['re'][1] <= 0.5 and caps['ue'][1] <= 1.5

    def size(ve: float) -> float:
        half = np.array([np.inf, np.inf, 0.785, min(1.5, bend / ve), ve, min(0.5, grow / ve)])
        pts = proof_points(e0, jumps, durations, 1 / half, 0.05)
        return float(np.max(np.abs(pts) / half))
    got = size(caps['ve'][1])
    assert got <= size(min(grow / 0.5, bend / 1.5)) * (1 + 1e-9)
    for ve in rng.uniform(0.01, 50.0, size=20):
        assert got <= size(ve) * 1.03      # the grid's step, 1000 ** (1 / 240)


@settings(max_examples=60, deadline=None)
@given(seed=st.integers(0, 10 ** 6), count=st.integers(0, 6), rate=st.floats(1e-3, 0.5))
def test_proof_points_carry_any_level_set_that_holds_them_through_the_mission(seed, count,
                                                                              rate):
    """sizing.proof_points: for any P whose level set V <= 1 holds the points (a random
    SPD matrix scaled to the largest of them), the recursion of mission_guarantee,
    rho_j = rho_{j-1} exp(-rate T_{j-1}) + |Delta_j|_P from |e0|_P, stays within 1 all
    along; and every point has the same size relative to the box (the smallest largest
    size any budgets give)."""
    from auv_example.sizing import proof_points

    rng = np.random.default_rng(seed)
    n = 4
    e0 = rng.normal(size=n) * rng.uniform(0, 1)
    jumps = rng.normal(size=(count, n)) * (rng.uniform(size=(count, 1)) > 0.3)
    durations = rng.exponential(20.0, size=count)
    scale = np.array([0.0, 1.0, 2.0, 0.5])
    pts = proof_points(e0, jumps, durations, scale, rate)
    M = rng.normal(size=(n, n))
    P = M @ M.T + 0.1 * np.eye(n)
    P /= max(np.max(np.einsum('ni,ij,nj->n', pts, P, pts)), 1e-300)
    norm = lambda x: float(np.sqrt(x @ P @ x))  # noqa: E731
    rho = peak = norm(e0)
    for d, T in zip(jumps, durations, strict=True):
        rho = rho * np.exp(-rate * T) + norm(d)
        peak = max(peak, rho)
    assert peak <= 1 + 1e-9
    rel = np.max(np.abs(pts) * scale, axis=1)
    if np.max(np.abs(e0) * scale) > 0 and len(pts) > 1:
        assert np.allclose(rel, rel[0], rtol=1e-9)
