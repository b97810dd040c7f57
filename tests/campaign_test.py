"""Monte Carlo campaign: plant effects, reproducibility across executors (a real Dask
LocalCluster with two worker processes against the local process pool), outputs."""

import copy
import json

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from auv_example.actuators import flyable
from auv_example.campaign import campaign_summary, main, prepare, run_campaign, write_campaign
from auv_example.config import load_config
from auv_example.dubins import plan
from auv_example.reference import reference
from auv_example.vehicle import AUVParameters, OceanCurrent, auv_dynamics

SHORT = {'waypoints': [[0, 0, 0], [150, 60, 90], [120, 220, 180]], 'radii': [50, 60],
         'v_ref': 4.0, 'dt': 0.5}


@pytest.fixture(scope="module")
def short_design():
    cfg = copy.deepcopy(load_config())
    cfg['mission'].update(SHORT)
    cfg['campaign'].update(current_speed=[0.0, 0.15], noise_std=[0.2, 0.2, 0.5, 0.0, 0.0, 0.0],
                           initial_error_low=[-2, -2, -5, -0.5, 0, 0],
                           initial_error_high=[2, 2, 5, 0.2, 0, 0])
    return cfg, prepare(cfg, log=lambda *a: None)


def test_current_moves_the_vehicle_with_the_water():
    """At rest relative to the water with no thrust, the vehicle drifts at the current's
    velocity and the relative kinetics are those of still water."""
    cur = OceanCurrent(0.3, np.deg2rad(30.0))
    p = AUVParameters()
    still = auv_dynamics(0.0, np.array([1.0, 2.0, 0.7, 0.0, 0.0, 0.0]), [0.0, 0.0], p)
    moving = auv_dynamics(0.0, np.array([1.0, 2.0, 0.7, 0.0, 0.0, 0.0]), [0.0, 0.0], p, cur)
    np.testing.assert_allclose(moving[:2], 0.3 * np.array([np.cos(np.pi / 6),
                                                           np.sin(np.pi / 6)]))
    np.testing.assert_allclose(moving[2:], still[2:])
    assert OceanCurrent(0.2, 0.0, variation=0.5, period=100.0).velocity(25.0)[0] == \
        pytest.approx(0.3)


@settings(max_examples=30, deadline=None)
@given(scales=st.lists(st.floats(0.6, 1.4), min_size=6, max_size=6),
       speed=st.floats(1.0, 7.0), radius=st.floats(20.0, 120.0))
def test_a_vehicle_is_flyable_iff_its_steady_turn_and_straight_fit_its_thrusts(scales, speed,
                                                                              radius):
    """Oracle: the steady turn of radius R at path speed U in closed form (sway
    v = -(m11 r / d22) u, u^2 + v^2 = U^2, r = U / R; Fu = d11 u - m22 v r, Fr = (m22 -
    m11) u v + d33 r) and the straight leg (Fu = d11 U) against the feed-forward peaks of
    the vehicle's own reference, on a mission of two straights and turns of that radius."""
    p = AUVParameters()
    vehicle = p.scaled(scales[:3], scales[3:])
    ref = reference(plan(np.array([[0.0, 0.0, 0.0], [400.0, 300.0, 0.0]]), [radius]), speed, p)
    ok, peaks = flyable(ref, vehicle)
    m11, m22, d11, d22, d33 = (getattr(vehicle, k) for k in ('m11', 'm22', 'd11', 'd22', 'd33'))
    r = speed / radius
    k = -m11 * r / d22
    u = speed / np.sqrt(1 + k * k)
    v = k * u
    fu = max(abs(d11 * u - m22 * v * r), d11 * speed)
    fr = abs((m22 - m11) * u * v + d33 * r)
    np.testing.assert_allclose(peaks, [fu, fr], rtol=1e-6)
    assert ok == (fu <= vehicle.Fu_max and fr <= vehicle.Fr_max)


def test_the_summary_counts_the_vehicles_that_cannot_fly():
    base = {'converged': True, 'error_box_respected': True, 'saturated_Fu_s': 0.0,
            'saturated_Fr_s': 0.0, 'final_position_error_m': 0.1, 'rms_position_error_m': 0.5,
            'max_position_error_m': 4.0}
    runs = [dict(base, verdict='certified a posteriori', flyable=True),
            dict(base, verdict='guarantee lost', flyable=True, saturated_Fr_s=3.0),
            dict(base, verdict='guarantee lost', flyable=False, saturated_Fr_s=9.0)]
    s = campaign_summary(runs)
    assert s['share_flyable'] == pytest.approx(2 / 3)
    assert s['share_certified_of_flyable'] == pytest.approx(1 / 2)
    assert campaign_summary(runs[2:])['share_certified_of_flyable'] is None


@pytest.mark.slow
def test_same_seed_same_runs_on_a_dask_cluster_and_locally(short_design):
    distributed = pytest.importorskip("distributed")
    cfg, design = short_design
    local = run_campaign(cfg, runs=4, seed=7, workers=2, design=design, progress=False,
                         log=lambda *a: None)
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=None) as cluster:
        with distributed.Client(cluster) as client:    # both workers up before the run
            client.wait_for_workers(2, timeout=60)
        remote = run_campaign(cfg, runs=4, seed=7, scheduler=cluster.scheduler_address,
                              design=design, progress=False, log=lambda *a: None)
        workers = set(cluster.scheduler_info['workers'])
    assert {r['worker'] for r in remote['runs']} <= workers
    assert all(r['worker'].startswith('local:') for r in local['runs'])
    for a, b in zip(local['runs'], remote['runs'], strict=True):
        assert a['sample'] == b['sample']
        for key in ('final_position_error_m', 'rms_position_error_m', 'max_position_error_m',
                    'peak_commanded_Fu_N', 'saturated_Fr_s'):
            assert a[key] == pytest.approx(b[key], rel=1e-9, abs=1e-12)
        assert a['verdict'] == b['verdict']
    other = run_campaign(cfg, runs=4, seed=8, workers=1, design=design, progress=False,
                         log=lambda *a: None)
    assert other['runs'][0]['sample'] != local['runs'][0]['sample']


@pytest.mark.slow
def test_outputs_and_summary(short_design, tmp_path):
    cfg, design = short_design
    res = run_campaign(cfg, runs=3, seed=1, workers=1, design=design, progress=False,
                       log=lambda *a: None)
    write_campaign(res, tmp_path, design)
    data = json.loads((tmp_path / 'campaign.json').read_text())
    assert len(data['runs']) == 3 and 'track' not in data['runs'][0]
    assert data['timing']['design_s'] is None and data['timing']['runs_s'] > 0
    s = data['summary']
    final = [r['final_position_error_m'] for r in data['runs']]
    assert s['final_position_error_m']['p50'] == pytest.approx(np.median(final))
    assert s['share_converged'] == np.mean([r['converged'] for r in data['runs']])
    assert s['share_flyable'] == np.mean([r['flyable'] for r in data['runs']])
    rows = (tmp_path / 'campaign.csv').read_text().splitlines()
    assert len(rows) == 4 and 'mass_scale_0' in rows[0] and 'worker' in rows[0]
    for name in ('campaign_tracks', 'campaign_ecdf', 'campaign_error_vs_current'):
        assert (tmp_path / f"{name}.png").stat().st_size > 10_000


@pytest.mark.parametrize("argv, match", [(['--runs', '0'], "at least 1"),
                                         (['--scheduler', 'tcp://127.0.0.1:9'],
                                          "cannot reach the Dask scheduler")])
def test_command_errors_exit_2(argv, match, tmp_path, capsys, monkeypatch, short_design):
    from auv_example import campaign
    monkeypatch.setattr(campaign, 'prepare', lambda cfg, log=None: short_design[1])
    monkeypatch.setattr(campaign, 'CONNECT_TIMEOUT', 1.0)
    assert main(argv + ['--out', str(tmp_path / 'o')]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("error:") and match in err and len(err.splitlines()) == 1


@pytest.mark.slow
def test_a_mission_flown_slowed_at_its_junctions_runs_on_worker_processes():
    """A mission whose kept flight slows down at the junctions (its reference's speed and
    arc length are functions of time) goes to the campaign's worker processes: the design
    pickles (it once failed there: a local function of junction_slowdown), and the runs on
    two processes equal the same runs in one."""
    import pickle
    cfg = copy.deepcopy(load_config())
    cfg['mission'].update(SHORT, junction_speed=0.7)
    design = prepare(cfg, log=lambda *a: None)
    assert callable(design.reference.v_ref)               # the slowed reference
    again = pickle.loads(pickle.dumps(design.reference))
    t = np.linspace(0.0, design.reference.duration, 41)
    for key, values in design.reference.at(t).items():
        assert np.array_equal(values, again.at(t)[key]), key
    two = run_campaign(cfg, runs=2, seed=3, workers=2, design=design, progress=False,
                       log=lambda *a: None)
    one = run_campaign(cfg, runs=2, seed=3, workers=1, design=design, progress=False,
                       log=lambda *a: None)
    for a, b in zip(one['runs'], two['runs'], strict=True):
        assert a['sample'] == b['sample'] and a['verdict'] == b['verdict']
        assert a['final_position_error_m'] == pytest.approx(b['final_position_error_m'],
                                                            rel=1e-9, abs=1e-12)
