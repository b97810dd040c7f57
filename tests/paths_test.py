"""Continuous-curvature paths, the dynamic reference and the reference's residual, checked
against independent computations (quadrature, the vehicle's equations, Dubins' optimum)."""

import numpy as np
import pytest
import scipy.integrate
from hypothesis import given, settings
from hypothesis import strategies as st

from auv_example.config import load_config
from auv_example.dubins import (
    Clothoid,
    candidates,
    cc_plan,
    cc_shortest_path,
    shortest_path,
)
from auv_example.reference import (
    junction_jumps,
    junction_slowdown,
    reference,
    reference_residual,
)
from auv_example.vehicle import AUVParameters, auv_dynamics

poses = st.tuples(st.floats(-200, 200), st.floats(-200, 200), st.floats(-np.pi, np.pi))


def _ends(seg):
    return float(seg.curvature(0.0)), float(seg.curvature(seg.length))


@settings(max_examples=150, deadline=None)
@given(goal=poses, heading=st.floats(-np.pi, np.pi), radius=st.floats(5.0, 60.0),
       share=st.floats(0.05, 2.0))
def test_cc_paths_have_continuous_bounded_curvature_and_reach_the_goal(goal, heading, radius,
                                                                        share):
    start = (0.0, 0.0, heading)
    if np.hypot(goal[0], goal[1]) < 1e-3:
        return
    try:
        path = cc_shortest_path(start, goal, radius, share * radius)
    except ValueError as err:
        assert "circles overlap" in str(err)
        return
    ends = np.array([_ends(seg) for seg in path.segments])
    assert abs(ends[0, 0]) < 1e-12 and abs(ends[-1, 1]) < 1e-12      # starts and ends straight
    np.testing.assert_allclose(ends[1:, 0], ends[:-1, 1], atol=1e-9)  # continuous at junctions
    assert np.max(np.abs(ends)) <= (1 + 1e-9) / radius
    for a, b in zip(path.segments[:-1], path.segments[1:], strict=True):   # poses join up
        np.testing.assert_allclose(a.end, b.start, atol=1e-8)
    x, y, th = path.segments[-1].end
    assert np.hypot(x - goal[0], y - goal[1]) < 1e-6 * max(1.0, radius, abs(goal[0]),
                                                            abs(goal[1]))
    assert abs(np.angle(np.exp(1j * (th - goal[2])))) < 1e-8
    # theory: Dubins' path is the shortest of bounded curvature
    assert path.length >= shortest_path(start, goal, radius).length - 1e-6


def test_cc_paths_tend_to_the_dubins_path_of_their_word():
    start, goal, radius = (0.0, 0.0, 0.3), (120.0, -40.0, 2.0), 25.0
    dubins = dict(candidates(start, goal, radius))
    gaps = []
    for L in (4.0, 0.4, 0.04):
        cc = cc_shortest_path(start, goal, radius, L)
        gaps.append(cc.length - sum(dubins[cc.word]))
    assert all(g > 0 for g in gaps)
    assert gaps[1] / gaps[0] == pytest.approx(0.1, rel=0.05)   # first order in L
    assert gaps[2] / gaps[1] == pytest.approx(0.1, rel=0.05)


@pytest.mark.parametrize("kappa,rate", [(0.0, 1e-3), (0.02, -1e-3), (-0.01, 4e-4),
                                        (0.03, 0.0)])
def test_clothoid_pose_matches_quadrature(kappa, rate):
    c = Clothoid((3.0, -2.0, 0.7), kappa, rate, 20.0)
    s = np.linspace(0.0, 20.0, 9)
    theta = lambda u: 0.7 + kappa * u + 0.5 * rate * u * u   # noqa: E731
    for si, pose in zip(s, c.pose(s), strict=True):
        x = 3.0 + scipy.integrate.quad(lambda u: np.cos(theta(u)), 0.0, si)[0]
        y = -2.0 + scipy.integrate.quad(lambda u: np.sin(theta(u)), 0.0, si)[0]
        np.testing.assert_allclose(pose, [x, y, theta(si)], atol=1e-10)


def test_cc_plan_joins_the_waypoints_and_names_a_bad_leg():
    cfg = load_config()
    wp = np.array(cfg['mission']['waypoints'], dtype=float)
    wp[:, 2] = np.deg2rad(wp[:, 2])
    mission = cc_plan(wp, cfg['mission']['radii'])
    for leg, goal in zip(mission.legs, wp[1:], strict=True):
        np.testing.assert_allclose(leg.segments[-1].end[:2], goal[:2], atol=1e-6)
    with pytest.raises(ValueError, match="leg 1: no continuous-curvature CSC path"):
        cc_plan([(0, 0, 0), (10, 5, 0)], [50.0], 2.0)
    straight = cc_plan([(0, 0, 0), (10, 0, 0)], [50.0], 2.0)      # straight ahead: no turn
    assert straight.legs[0].word == 'S' and straight.length == pytest.approx(10.0)
    with pytest.raises(ValueError, match="clothoid"):
        cc_plan(wp, cfg['mission']['radii'], 0.0)


@pytest.fixture(scope="module")
def default_cc():
    cfg = load_config()
    wp = np.array(cfg['mission']['waypoints'], dtype=float)
    wp[:, 2] = np.deg2rad(wp[:, 2])
    return cc_plan(wp, cfg['mission']['radii']), wp, cfg


def _vehicle_residual(ref, segment, n=60):
    """d/dt of the reference states minus Eq. (1) at the reference's own thrusts."""
    a, b = ref.breakpoints[segment:segment + 2]
    t = np.linspace(a, b, n + 2)[1:-1]
    h = 1e-4 * (b - a)
    d = ref.at(t, segment=segment)
    rate = (ref.states(t + h) - ref.states(t - h)) / (2 * h)
    return rate - auv_dynamics(t, ref.states(t), np.array([d['Fu_d'], d['Fr_d']]), ref.params)


@pytest.mark.parametrize("preset", ["literature", "cybership2"])
def test_the_dynamic_reference_is_a_trajectory_of_the_vehicle(default_cc, preset):
    """Independent oracle: Eq. (1) at the reference's thrusts reproduces its derivative; the
    steady reference on the same clothoids does not (its sway never settles)."""
    path, _, _ = default_cc
    par = AUVParameters.preset(preset)
    v = 5.0 if preset == "literature" else 0.2
    dyn, steady = reference(path, v, par, sway='dynamic'), reference(path, v, par)
    long = [j for j in range(len(dyn.breakpoints) - 1)
            if dyn.breakpoints[j + 1] - dyn.breakpoints[j] > 1.0]
    worst = max(np.abs(_vehicle_residual(dyn, j)).max() for j in long)
    scale = max(np.abs(dyn.states(dyn.breakpoints[:1]))[3:].max(), 1e-3)
    assert worst < 1e-6 * max(1.0, scale)
    assert max(np.abs(_vehicle_residual(steady, j)).max() for j in long) > 1e3 * worst
    assert np.abs(junction_jumps(dyn)).max() < 1e-9        # nothing jumps


def test_vehicles_sharing_the_sway_parameters_each_get_their_own_reference(default_cc):
    """The drift-angle tables are kept per (m11, m22, d22): a vehicle with the same sway
    parameters and another yaw inertia and surge and yaw damping has the same kinematics,
    thrusts of its own, and its reference is a trajectory of itself (Eq. 1); one with
    another sway damping has kinematics of its own, a trajectory of itself too."""
    path, _, _ = default_cc
    first = AUVParameters()
    other = first.scaled((1.0, 1.0, 1.2), (0.8, 1.0, 1.2))
    a, b = reference(path, 5.0, first, sway='dynamic'), reference(path, 5.0, other,
                                                                  sway='dynamic')
    t = np.linspace(0.0, a.duration, 3001)
    np.testing.assert_array_equal(a.states(t), b.states(t))
    assert np.abs(a.thrusts(t) - b.thrusts(t)).max() > 1.0
    long = [j for j in range(len(b.breakpoints) - 1)
            if b.breakpoints[j + 1] - b.breakpoints[j] > 1.0]
    assert max(np.abs(_vehicle_residual(b, j)).max() for j in long) < 1e-6
    c = reference(path, 5.0, first.scaled((1.0, 1.0, 1.0), (1.0, 1.2, 1.0)), sway='dynamic')
    assert np.abs(c.states(t) - a.states(t)).max() > 1e-3        # its own sway damping
    assert max(np.abs(_vehicle_residual(c, j)).max() for j in long) < 1e-6


def test_the_residual_is_what_the_vehicle_leaves_out(default_cc):
    """reference_residual against Eq. (1): its v row is the sway equation's residual; zero for
    the dynamic reference and the constant-speed Dubins one, not for a slowdown."""
    path, wp, cfg = default_cc
    par = AUVParameters()
    dyn = reference(path, 5.0, par, sway='dynamic')
    from auv_example.dubins import plan
    dubins = plan(wp, cfg['mission']['radii'])
    slow = reference(dubins, junction_slowdown(dubins, 5.0, 0.5, 40.0), par, eq7=True)
    for ref, zero in ((dyn, True), (reference(dubins, 5.0, par), True), (slow, False)):
        peaks = []
        for j in range(len(ref.breakpoints) - 1):
            a, b = ref.breakpoints[j:j + 2]
            if b - a < 1.0:
                continue
            t = np.linspace(a, b, 42)[1:-1]
            d = reference_residual(ref, t, j)
            veh = _vehicle_residual(ref, j, 40)
            np.testing.assert_allclose(d[:, 4], -veh[4], atol=1e-3)   # ve row: sway equation
            np.testing.assert_allclose(d[:, 3], -veh[3], atol=1e-3)   # ue row: surge equation
            np.testing.assert_allclose(d[:, 5], -veh[5], atol=1e-3)   # re row: yaw equation
            peaks.append(np.abs(d).max())
        assert (max(peaks) < 1e-6) if zero else (max(peaks) > 1e-2)


def test_the_dynamic_reference_is_refused_where_it_cannot_exist(default_cc):
    path, wp, cfg = default_cc
    from auv_example.dubins import plan
    with pytest.raises(ValueError, match="continuous curvature; it jumps"):
        reference(plan(wp, cfg['mission']['radii']), 5.0, sway='dynamic')
    with pytest.raises(ValueError, match="m22 = 200 <= m11 = 215"):
        reference(path, 5.0, AUVParameters(m22=200.0), sway='dynamic')
    with pytest.raises(ValueError, match="constant speed"):
        reference(path, lambda t: 5.0 + 0 * t, sway='dynamic')
    with pytest.raises(ValueError, match="sway must be"):
        reference(path, 5.0, sway='exact')


@pytest.mark.slow
def test_a_continuous_curvature_mission_is_proven_before_it_flies():
    """A 2 m/s two-leg mission on clothoids: the design search finds the a-priori proof, and
    the simulation (independent of it) agrees: V within the proven level all along, the
    error in the box, the thrust within the proven bound and the limits."""
    from auv_example.mission import run_mission
    from auv_example.report import summary

    cfg = load_config()
    cfg['mission'].update(path='continuous_curvature', v_ref=2.0, radii=[40.0, 30.0],
                          waypoints=[[0.0, 0.0, 0.0], [300.0, 100.0, 45.0],
                                     [500.0, -50.0, -30.0]])
    r = run_mission(cfg, log=lambda *a: None)
    s = summary(r)
    val = s['validity']
    assert s['verdict'] == 'certified a priori', s['sizing']['proof']
    assert s['sizing']['proof'].startswith('proven a priori')
    V = r.controller.lyapunov(r.errors.T)
    assert np.all(V <= val['a_priori_level'] * (1 + 1e-6))
    assert val['error_box_respected']
    limits = np.array([r.params.Fu_max, r.params.Fr_max])
    peak = np.abs(r.commanded).max(axis=1)
    assert np.all(peak <= np.array(val['a_priori_thrust_bound'])) and np.all(peak <= limits)
    assert np.hypot(*r.errors[:2, -1]) <= val['a_priori_final_position_bound_m'] * (1 + 1e-6)
    assert len(s['sizing']['regrowth']) == 1          # proven: the box never had to grow
