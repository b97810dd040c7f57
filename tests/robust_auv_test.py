"""The AUV's robust error model (masses and damping known only by their range), checked
against the vehicle's own equations (Eq. 1, auv_example.vehicle) and its design against
sampled parameter values with numpy."""

import itertools

import numpy as np
import pytest
import sympy as sp

import tsfuzzy
from auv_example.closed_loop import initial_state
from auv_example.dubins import shortest_path
from auv_example.reference import reference
from auv_example.tracking import (
    ERROR_STATES,
    SCHEDULING,
    TRUE_PARAMETERS,
    error_tssystem,
    feedforward,
    model_mismatch,
    robust_error_model,
    tracking_error,
)
from auv_example.vehicle import AUVParameters, auv_dynamics
from tsfuzzy.relaxations import vertex_key

NOMINAL = AUVParameters()
SCALES = ((0.8, 1.2), (0.8, 1.2))
BOX = {'re': (-0.2, 0.2), 'ue': (-1.0, 1.0), 'psie': (-0.5, 0.5)}
ENVELOPE = {'u_d': (4.95, 5.0), 'v_d': (-0.45, 0.45), 'r_d': (-0.07, 0.07)}


def _true_vehicle(rng) -> AUVParameters:
    s = rng.uniform(0.8, 1.2, 6)
    p = NOMINAL
    return p.scaled(s[:3], s[3:])


def _theta(true: AUVParameters) -> dict:
    return dict(zip(TRUE_PARAMETERS, (true.m11, true.m22, true.m33, true.d11, true.d22,
                                      true.d33), strict=True))


def test_robust_model_plus_mismatch_is_the_vehicle():
    """On a turn of constant curvature (the steady reference is exact there), the error
    rate of the vehicle of Eq. (1) with true masses and damping, flown with the nominal
    feed-forward, equals F(e, d, theta) e + B(theta) uc + w, by central differences."""
    rng = np.random.default_rng(21)
    F, B, _ = robust_error_model(NOMINAL, *SCALES)
    args = ERROR_STATES + SCHEDULING + TRUE_PARAMETERS
    Ff, Bf = sp.lambdify(args, F, 'numpy'), sp.lambdify(args, B, 'numpy')
    ref = reference(shortest_path((0, 0, 0), (0, 300, np.pi), 150.0), 5.0, NOMINAL)
    assert len(ref.breakpoints) == 2                      # one arc: no junction
    t, seg = 0.5 * ref.duration, 0
    for _ in range(25):
        true = _true_vehicle(rng)
        e = np.array([rng.uniform(-3, 3), rng.uniform(-3, 3), rng.uniform(-0.4, 0.4),
                      rng.uniform(-1, 1), rng.uniform(-0.3, 0.3), rng.uniform(-0.1, 0.1)])
        uc = rng.uniform(-2, 2, 2)
        rd = ref.at(t, segment=seg)
        q = initial_state(e, rd)
        thrust = feedforward(e, rd, uc, NOMINAL)
        qdot = auv_dynamics(t, q, thrust, true)
        h = 1e-5
        ep = tracking_error(q + h * qdot, ref.at(t + h, segment=seg))
        em = tracking_error(q - h * qdot, ref.at(t - h, segment=seg))
        edot = (ep - em) / (2 * h)
        vals = list(e) + [rd['u_d'], rd['v_d'], rd['r_d']] + list(_theta(true).values())
        model = np.array(Ff(*vals), float) @ e + np.array(Bf(*vals), float) @ uc
        w = model_mismatch(e, rd, true, NOMINAL)
        np.testing.assert_allclose(edot, model + w, rtol=1e-6, atol=1e-6)
    rd = ref.at(t, segment=seg)
    assert np.allclose(model_mismatch(np.ones(6) * 0.1, rd, NOMINAL, NOMINAL), 0.0)


@pytest.fixture(scope="module")
def designs():
    robust_ts = error_tssystem(NOMINAL, BOX, ENVELOPE, robust=SCALES)
    nominal_ts = error_tssystem(NOMINAL, BOX, ENVELOPE)
    crit = (tsfuzzy.DecayRate(0.02),)
    return (robust_ts, tsfuzzy.pdc(robust_ts, *crit)), (nominal_ts, tsfuzzy.pdc(nominal_ts,
                                                                                 *crit))


def _worst_decay(ctrl, rng, samples: int, theta=None, scales=SCALES, box=BOX,
                 envelope=ENVELOPE, current=None) -> float:
    """max (Vdot + 2 alpha V) / V of F(e, d, theta) e + B(theta) u over sampled errors in
    the box, references in the envelope and parameter values (lambdified from sympy).
    With ``current = (E, c)`` the worst disturbance ``E w``, ``|w| <= c``, is added and
    the margin is that of ``Vdot <= -2 alpha (V - 1)``: max (Vdot + 2 alpha (V - 1)) / V."""
    F, B, ranges = robust_error_model(NOMINAL, *scales)
    args = ERROR_STATES + SCHEDULING + TRUE_PARAMETERS
    Ff, Bf = sp.lambdify(args, F, 'numpy'), sp.lambdify(args, B, 'numpy')
    P, worst = ctrl.P, -np.inf
    for _ in range(samples):
        e = np.array([rng.uniform(-5, 5), rng.uniform(-5, 5), rng.uniform(*box['psie']),
                      rng.uniform(*box['ue']), rng.uniform(-1, 1), rng.uniform(*box['re'])])
        d = [rng.uniform(*envelope[k]) for k in ('u_d', 'v_d', 'r_d')]
        th = [rng.uniform(*ranges[s]) for s in TRUE_PARAMETERS] if theta is None else theta
        vals = list(e) + d + th
        edot = np.array(Ff(*vals), float) @ e + np.array(Bf(*vals), float) @ ctrl.control(e, d)
        V = e @ P @ e
        if current is None:
            worst = max(worst, (2 * e @ P @ edot + 2 * ctrl.alpha * V) / V)
            continue
        E, c = current
        g = E.T @ P @ e
        edot = edot + E @ (c * g / np.linalg.norm(g))
        worst = max(worst, (2 * e @ P @ edot + 2 * ctrl.alpha * (V - 1)) / V)
    return worst


@pytest.mark.slow
def test_robust_auv_design_holds_for_every_vehicle_in_the_ranges(designs):
    """The robust design (32 gains, 2048 rules): Vdot <= -2 alpha V at 3000 sampled
    errors, references and vehicles; the nominal design violates it at an extreme
    vehicle (heavy in sway, light in surge, low damping) where the robust one holds."""
    (robust_ts, robust), (_, nominal) = designs
    assert robust.certificate.passed and robust.gains.shape == (32, 2, 6)
    # solved by constraint generation, certified on every one of the 2048 rules
    assert robust.solver_stats['generation'][-1]['violated'] == 0
    assert sum(vertex_key(c.name) is not None for c in robust.certificate.checks) == 2048
    rng = np.random.default_rng(22)
    assert _worst_decay(robust, rng, 3000) < 0
    p = NOMINAL
    extreme = [0.8 * p.m11, 1.2 * p.m22, 1.2 * p.m33, 0.8 * p.d11, 0.8 * p.d22, 0.8 * p.d33]
    assert _worst_decay(nominal, np.random.default_rng(23), 3000, extreme) > 0
    assert _worst_decay(robust, np.random.default_rng(23), 3000, extreme) < 0


@pytest.mark.slow
@pytest.mark.parametrize('mission', [None, 'robust.toml'])
def test_the_mission_command_makes_the_robust_design_for_the_campaign_ranges(mission):
    """[design] robust = true with +-5 % ranges (the default mission, and the shipped
    continuous-curvature robust mission): the flown design is the robust one (2048 rules,
    32 gains), on the largest box of the nominal search, or of the first box shrunk, where
    it exists; every corner of the campaign's initial errors lies in its level set, where
    every gain's feedback stays within mu (numpy: max over x'Px <= 1 of |F_k,i x| =
    sqrt(F_k,i P^-1 F_k,i')), and Vdot <= -2 alpha V at sampled vehicles of the ranges,
    errors of the mission's box and references of its envelope."""
    import copy
    from pathlib import Path

    from auv_example.config import campaign_corners, load_config
    from auv_example.mission import run_mission, summary

    cfg = copy.deepcopy(load_config(mission and Path(__file__).resolve().parents[1]
                                    / "auv_example" / mission))
    cfg['design']['robust'] = True
    cfg['campaign'].update(mass_scale=[0.95, 1.05], damping_scale=[0.95, 1.05])
    r = run_mission(cfg, log=lambda *a: None)
    s = summary(r)
    ctrl = r.controller
    assert s['sizing']['proof'].startswith('robust design (masses x [0.95, 1.05]')
    assert ctrl.ts.nrules == 2048 and ctrl.gains.shape == (32, 2, 6)
    # made on the largest box where it exists: every larger box of the search was refused
    *search, last = s['sizing']['regrowth']
    boxes = [rnd['box'] for rnd in search if 'box' in rnd]
    assert last['round'] == 'robust' and last['box']['ue'] == r.sizing.error_box['ue'][1]
    assert last['box'] in boxes or last['box']['ue'] < min(b['ue'] for b in boxes)
    assert len(last['boxes_refused']) >= sum(b['ue'] > last['box']['ue'] for b in boxes)
    P, mu = ctrl.P, r.sizing.mu
    for x in campaign_corners(cfg['campaign']):
        assert x @ P @ x <= 1 + 1e-6
    Pinv = np.linalg.inv(P)
    reach = np.sqrt(np.einsum('kij,jl,kil->ki', ctrl.gains, Pinv, ctrl.gains))
    assert np.all(reach <= mu * (1 + 1e-6))
    envelope = {str(k): tuple(ctrl.ts.domain[k]) for k in SCHEDULING}
    assert _worst_decay(ctrl, np.random.default_rng(24), 2000, scales=((0.95, 1.05),) * 2,
                        box=r.sizing.error_box, envelope=envelope) < 0
    # under the campaign's largest current c (entering xe, ye, |w| <= c), the worst one
    # (w = c E'Pe / |E'Pe|) keeps Vdot <= -2 alpha (V - 1): V <= 1 is invariant
    c = cfg['campaign']['current_speed'][1]
    assert c > 0 and 'every current up to' in s['sizing']['proof']
    E = np.eye(6)[:, :2]
    assert _worst_decay(ctrl, np.random.default_rng(25), 2000, scales=((0.95, 1.05),) * 2,
                        box=r.sizing.error_box, envelope=envelope, current=(E, c)) < 0


def test_ranges_holding_a_vehicle_that_cannot_fly_are_refused_before_any_synthesis(
        monkeypatch):
    """The default +-20 % ranges with robust = true: refused by the physical pre-check (no
    LMI is solved), naming a corner vehicle whose steady turn on the mission's tightest arc
    needs more yaw moment than it has (closed form: sway v = -(m11 r / d22) u with u^2 + v^2
    = U^2, r = U / R_min, Fr = (m22 - m11) u v + d33 r); +-5 % passes the pre-check."""
    import copy
    import re

    from auv_example.config import load_config
    from auv_example.mission import MissionRefused, robust_precheck, run_mission

    def no_lmi(*args, **kwargs):
        raise AssertionError("an LMI was solved before the physical pre-check refused")
    monkeypatch.setattr(tsfuzzy, 'pdc', no_lmi)
    monkeypatch.setattr(tsfuzzy, 'is_feasible', no_lmi)
    cfg = copy.deepcopy(load_config())
    cfg['design']['robust'] = True
    with pytest.raises(MissionRefused, match="cannot fly this mission") as info:
        run_mission(cfg, log=lambda *a: None)
    found = re.search(r"masses x \[([^\]]+)\], damping x \[([^\]]+)\] need \|Fr\| = ([0-9.]+)",
                      str(info.value))
    ms, ds = ([float(v) for v in g.split(',')] for g in found.groups()[:2])
    m11, m22 = NOMINAL.m11 * ms[0], NOMINAL.m22 * ms[1]
    d22, d33 = NOMINAL.d22 * ds[1], NOMINAL.d33 * ds[2]
    U, R = cfg['mission']['v_ref'], min(cfg['mission']['radii'])
    r = U / R
    k = -m11 * r / d22
    u = U / np.sqrt(1 + k * k)
    fr = abs((m22 - m11) * u * k * u + d33 * r)
    assert fr > NOMINAL.Fr_max
    assert float(found.group(3)) == pytest.approx(fr, rel=1e-3)
    # the shipped robust missions (+-5 %; continuous curvature, and Dubins slowed at the
    # junctions) pass it
    from pathlib import Path

    from auv_example.mission import planner
    from auv_example.reference import reference
    for name, path in (("robust.toml", 'continuous_curvature'), ("robust_dubins.toml", 'dubins')):
        shipped = load_config(Path(__file__).resolve().parents[1] / "auv_example" / name)
        assert shipped['design']['robust'] and shipped['mission']['path'] == path
        wp = np.array(shipped['mission']['waypoints'], float)
        wp[:, 2] = np.deg2rad(wp[:, 2])
        planned, sway = planner(shipped)
        ref = reference(planned(wp, shipped['mission']['radii']), U, NOMINAL, sway=sway)
        c = shipped['campaign']
        robust_precheck(ref, NOMINAL, (tuple(c['mass_scale']), tuple(c['damping_scale'])))


def test_the_robust_round_takes_the_largest_box_where_a_design_exists(monkeypatch):
    """_robust_round tries the boxes of the nominal search from the largest (the last
    round's) back to the first, then the first box shrunk; on each, the slowest share of
    the mission's decay rate first (one solve per refused box), the faster shares only on
    the box that passes, always with the mission's input bound (not a proof design's
    share of it); it keeps the fastest certified rate there, records the larger boxes
    refused, and raises the smallest box's error when none admits a design."""
    from dataclasses import dataclass
    from types import SimpleNamespace

    from auv_example import mission
    from auv_example.sizing import ROBUST_ALPHA_SHARES, SHRINK

    @dataclass
    class Nominal:
        error_box: dict
        attempts: list
        mu: np.ndarray = None         # a proof design's share of the input bound
        proof: str = 'proven a priori'

    def box(w):
        return {'re': (-0.1, 0.1), 'ue': (-w, w), 'psie': (-0.2, 0.2)}
    mu = np.array([6.8, 2.7])
    rounds = [Nominal(box(w), [(0.7, 'certified')], mu / 3) for w in (0.75, 1.8, 2.4)]
    monkeypatch.setattr(mission, 'mission_box', lambda ref, e0, fixed, s: box(s))
    monkeypatch.setattr(mission, 'input_bound', lambda ref, params, fraction: (None, mu))
    ds = SimpleNamespace(params=NOMINAL, e0=np.zeros(6), fixed={}, robust=SCALES, starts=None,
                         relaxation='auto', current=0.3, alpha=0.05, input_fraction=0.9)
    shrunk = [s for s in SHRINK if s < 0.7]
    widths = [2.4, 1.8, 0.75, *shrunk]

    def fake(limit, fastest, calls):
        def robust_design(nominal, params, e0, alpha, scales, starts, relaxation, current,
                          shares):
            width = nominal.error_box['ue'][1]
            assert nominal.mu is mu                 # the mission's input bound
            # a shrunk first box has no nominal design: its proof does not claim one
            assert (nominal.proof == 'proven a priori') == (width in (0.75, 1.8, 2.4))
            calls.append((width, tuple(shares)))
            for share in shares:
                if width <= limit and share <= fastest:
                    return SimpleNamespace(error_box=nominal.error_box, alpha=share * alpha)
            raise tsfuzzy.InfeasibleError(f"no design on ue +-{width}")
        return robust_design

    for limit, fastest in itertools.product((3.0, 2.0, 1.0, 0.4, 0.3), ROBUST_ALPHA_SHARES):
        calls = []
        monkeypatch.setattr(mission, 'robust_design', fake(limit, fastest, calls))
        design, record = mission._robust_round(rounds, None, ds, log=lambda *a: None)
        width = max(w for w in widths if w <= limit)
        assert design.error_box['ue'][1] == width and record['box']['ue'] == width
        assert np.isclose(design.alpha, fastest * ds.alpha)
        refused = widths.index(width)
        assert len(record['boxes_refused']) == refused and all(
            'InfeasibleError' in b for b in record['boxes_refused'])
        assert [c[1] for c in calls[:refused + 1]] == [(ROBUST_ALPHA_SHARES[-1],)] * (
            refused + 1)
        assert len(calls) == refused + 2 and calls[-1] == (width, ROBUST_ALPHA_SHARES[:-1])
    monkeypatch.setattr(mission, 'robust_design', fake(0.1, 1.0, []))
    with pytest.raises(tsfuzzy.InfeasibleError, match=f"ue \\+-{shrunk[-1]}"):
        mission._robust_round(rounds, None, ds, log=lambda *a: None)
