# mission.py - the AUV Dubins mission end to end, and its command line
"""The whole pipeline of Kladis et al. (2025) on one mission.

Stages: plan the Dubins legs; generate the reference (Eqs. 3-6); build the
TS model of the error dynamics over the error box and the mission's own
reference envelope; synthesise the certified PDC controller (decay rate,
guaranteed cost, input bound); simulate the *nonlinear* vehicle under
feed-forward plus PDC feedback, segment by segment; evaluate and plot.

Run it with ``python -m auv_example [--config FILE] [--out DIR]``.

Defaults (embedded, see :data:`DEFAULT_CONFIG`): they are this project's
choices, not the paper's (the paper publishes neither its waypoints nor its
vehicle parameters).  The error box differs from the paper's: with the
default vehicle the paper's box (re in [-1.5, 1.5], ue in [-10, 10]) makes the
LMIs infeasible; see README.md for the feasible boxes.

"""

from __future__ import annotations

import argparse
import copy
import json
import sys
import time
import tomllib
import warnings
from dataclasses import dataclass
from pathlib import Path

import numpy as np

import tsfuzzy

from .dubins import plan
from .reference import Reference, reference
from .tracking import (
    design_controller,
    error_tssystem,
    feedforward,
    tracking_error,
)
from .vehicle import AUVParameters, auv_dynamics

__all__ = ['DEFAULT_CONFIG', 'load_config', 'MissionResult', 'run_mission', 'closed_loop',
           'write_outputs', 'main']

#: The embedded default mission (angles in degrees).
DEFAULT_CONFIG = {
    'mission': {
        # five waypoints (x [m], y [m], heading [deg]): four legs
        'waypoints': [[0.0, 0.0, 0.0], [350.0, 150.0, 60.0], [650.0, -50.0, -60.0],
                      [950.0, 150.0, 45.0], [1250.0, 0.0, -30.0]],
        'radii': [70.0, 50.0, 80.0, 60.0],      # minimum turning radius per leg [m]
        'v_ref': 5.0,                           # path speed [m/s]
        'dt': 0.1,                              # output sampling [s]
    },
    'vehicle': {},                              # overrides of AUVParameters
    'error_box': {'re': [-0.5, 0.5], 'ue': [-1.5, 1.5], 'psie_deg': [-45.0, 45.0]},
    'design': {
        'alpha': 0.05,
        'Q': [0.1] * 6,                         # diagonal, or a 6 x 6 matrix
        'R': [0.03] * 2,                        # diagonal, or a 2 x 2 matrix
        'input_fraction': 0.5,                  # share of each actuator for feedback
        'relaxation': 'auto',
        'contain_e0': False,                    # make the certified region contain e0
    },
    # initial error e0 = (xe [m], ye [m], psie [deg], ue [m/s], ve [m/s], re [rad/s])
    'initial': {'error': [-3.0, 3.0, 5.0, -0.5, 0.0, 0.0]},
    'simulation': {'method': 'LSODA', 'rtol': 1e-7, 'atol': 1e-9},
}


def load_config(path: str | Path | None = None) -> dict:
    """The default configuration updated with a TOML mission file.

    Unknown sections or keys and ill-shaped values raise ``ValueError``
    naming them.

    Examples
    --------
    >>> cfg = load_config()
    >>> cfg['mission']['v_ref']
    5.0

    """
    cfg = copy.deepcopy(DEFAULT_CONFIG)
    if path is None:
        return _validate(cfg)
    try:
        with open(path, 'rb') as f:
            user = tomllib.load(f)
    except tomllib.TOMLDecodeError as err:
        raise ValueError(f"{path}: not valid TOML: {err}") from None
    vehicle_keys = set(AUVParameters.__dataclass_fields__)
    for section, values in user.items():
        if section not in cfg:
            raise ValueError(f"{path}: unknown section [{section}]; known: {sorted(cfg)}")
        if not isinstance(values, dict):
            raise ValueError(f"{path}: [{section}] must be a table")
        known = vehicle_keys if section == 'vehicle' else set(cfg[section])
        for key, value in values.items():
            if key not in known:
                raise ValueError(f"{path}: unknown key '{key}' in [{section}]; known: "
                                 f"{sorted(known)}")
            cfg[section][key] = value
    return _validate(cfg, str(path))


def _validate(cfg: dict, where: str = "config") -> dict:
    m = cfg['mission']
    wp = np.asarray(m['waypoints'], dtype=float) if _numeric(m['waypoints']) else None
    if wp is None or wp.ndim != 2 or wp.shape[1] != 3 or wp.shape[0] < 2 \
            or not np.all(np.isfinite(wp)):
        raise ValueError(f"{where}: mission.waypoints must be a list of [x, y, heading_deg] "
                         f"with at least two rows, got {m['waypoints']!r}")
    radii = np.atleast_1d(np.asarray(m['radii'], dtype=float)) if _numeric(m['radii']) else None
    if radii is None or radii.shape != (wp.shape[0] - 1,) or np.any(~(radii > 0)):
        raise ValueError(f"{where}: mission.radii must hold {wp.shape[0] - 1} positive radii "
                         f"(one per leg), got {m['radii']!r}")
    for key in ('v_ref', 'dt'):
        if not _positive(m[key]):
            raise ValueError(f"{where}: mission.{key} must be a positive number, got {m[key]!r}")
    try:
        AUVParameters(**cfg['vehicle'])
    except (ValueError, TypeError) as err:
        raise ValueError(f"{where}: [vehicle] {err}") from None
    box = cfg['error_box']
    for key in ('re', 'ue', 'psie_deg'):
        b = box[key]
        if not (_numeric(b) and np.shape(b) == (2,) and b[0] < 0 < b[1]):
            raise ValueError(f"{where}: error_box.{key} must be [lo, hi] with lo < 0 < hi, "
                             f"got {b!r}")
    if not (-90 < box['psie_deg'][0] and box['psie_deg'][1] < 90):
        raise ValueError(f"{where}: error_box.psie_deg must lie inside (-90, 90)")
    d = cfg['design']
    if not _positive(d['alpha']):
        raise ValueError(f"{where}: design.alpha must be a positive number, got {d['alpha']!r}")
    for key, n in (('Q', 6), ('R', 2)):
        M = np.asarray(d[key], dtype=float) if _numeric(d[key]) else None
        if M is None or M.shape not in ((n,), (n, n)):
            raise ValueError(f"{where}: design.{key} must be {n} diagonal entries or a {n} x {n} "
                             f"matrix, got {d[key]!r}")
    if not (_positive(d['input_fraction']) and d['input_fraction'] <= 1):
        raise ValueError(f"{where}: design.input_fraction must be in (0, 1]")
    if not isinstance(d['contain_e0'], bool):
        raise ValueError(f"{where}: design.contain_e0 must be true or false")
    if d['relaxation'] not in ('auto', 'single', 'pairwise', 'tuan2001'):
        raise ValueError(f"{where}: design.relaxation must be auto, single, pairwise or "
                         f"tuan2001, got {d['relaxation']!r}")
    e0 = cfg['initial']['error']
    if not (_numeric(e0) and np.shape(e0) == (6,)):
        raise ValueError(f"{where}: initial.error must be 6 numbers (xe, ye, psie_deg, ue, ve, "
                         f"re), got {e0!r}")
    names = {'re': 5, 'ue': 3, 'psie_deg': 2}
    for key, i in names.items():
        lo, hi = box[key]
        if not lo < e0[i] < hi:
            raise ValueError(f"{where}: initial.error[{i}] = {e0[i]} lies outside "
                             f"error_box.{key} = {box[key]}")
    return cfg


def _numeric(value) -> bool:
    try:
        np.asarray(value, dtype=float)
        return True
    except (TypeError, ValueError):
        return False


def _positive(value) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool) \
        and np.isfinite(value) and value > 0


@dataclass
class MissionResult:
    """Everything the mission computed (arrays are (signals, time))."""

    config: dict
    params: AUVParameters
    waypoints: np.ndarray
    plan: object
    reference: Reference
    path_samples: np.ndarray
    ts: tsfuzzy.TSSystem
    design: object
    controller: tsfuzzy.PDCController
    error_box: dict
    timepts: np.ndarray
    states: np.ndarray
    ref_states: np.ndarray
    ref_thrusts: np.ndarray
    errors: np.ndarray
    thrusts: np.ndarray
    premises: np.ndarray
    weights: np.ndarray
    lyapunov: np.ndarray
    cost: np.ndarray
    timings: dict
    nfev: int


def closed_loop(ref: Reference, ctrl: tsfuzzy.PDCController, params: AUVParameters, Q, R):
    """Right-hand side of vehicle + feed-forward + PDC feedback, and the cost.

    Returns ``updfcn(t, x, u, p)`` for :func:`tsfuzzy.simulate` with the
    state ``(x, y, psi, u, v, r, J)``; ``p['segment']`` selects the reference
    segment so that the integration never crosses a junction.
    """
    def update(t, q, u, p):
        rd = ref.at(t, segment=p.get('segment'))
        e = tracking_error(q[:6], rd)
        s = np.array([rd['u_d'], rd['v_d'], rd['r_d']])
        uc = ctrl.control(e, s)
        F = feedforward(e, rd, uc, params)
        Jdot = e @ Q @ e + uc @ R @ uc
        return np.concatenate([auv_dynamics(t, q[:6], F, params), [Jdot]])

    return update


def run_mission(cfg: dict | None = None, log=print) -> MissionResult:
    """Run the whole pipeline on a configuration (default: :data:`DEFAULT_CONFIG`).

    Parameters
    ----------
    cfg : dict, optional
        A configuration as returned by :func:`load_config`.
    log : callable
        Progress messages (one per stage).

    Returns
    -------
    MissionResult
    """
    cfg = load_config() if cfg is None else cfg
    timings = {}
    clock = time.perf_counter()

    def stage(name, t_start):
        timings[name] = time.perf_counter() - t_start
        return time.perf_counter()

    params = AUVParameters(**cfg['vehicle'])
    m = cfg['mission']
    wp = np.asarray(m['waypoints'], dtype=float)
    wp[:, 2] = np.deg2rad(wp[:, 2])
    log(f"[1/6] planning {wp.shape[0] - 1} Dubins legs ...")
    mission = plan(wp, m['radii'])
    t = stage('plan', clock)
    log(f"      words {[leg.word for leg in mission.legs]}, length {mission.length:.1f} m")

    log(f"[2/6] reference at v_ref = {m['v_ref']} m/s (Eqs. 3-6) ...")
    ref = reference(mission, float(m['v_ref']), params)
    env = ref.envelope()
    t = stage('reference', t)
    log(f"      duration {ref.duration:.1f} s; envelope " +
        ", ".join(f"{k} in [{lo:.4g}, {hi:.4g}]" for k, (lo, hi) in env.items()))

    box_cfg = cfg['error_box']
    box = {'re': tuple(box_cfg['re']), 'ue': tuple(box_cfg['ue']),
           'psie': tuple(np.deg2rad(box_cfg['psie_deg']))}
    log("[3/6] TS model of the error dynamics (sector nonlinearity) ...")
    ts = error_tssystem(params, box, env)
    t = stage('ts_model', t)
    log(f"      {len(ts.premises)} premises, {ts.nrules} rules, "
        f"exactness {ts.check_exact(samples=500).A:.1e}")

    d = cfg['design']
    Q, R = _weight(d['Q']), _weight(d['R'])
    e0 = np.asarray(cfg['initial']['error'], dtype=float)
    e0[2] = np.deg2rad(e0[2])
    log(f"[4/6] certified PDC synthesis: DecayRate({d['alpha']}) + GuaranteedCost + "
        "InputBound ...")
    with warnings.catch_warnings():
        # whether e0 lies in the certified region is reported below and in summary.json
        warnings.filterwarnings('ignore', message='.*outside the certified region')
        design = design_controller(ts, params, e0, alpha=float(d['alpha']), Q=Q, R=R,
                                   input_fraction=float(d['input_fraction']),
                                   relaxation=d['relaxation'],
                                   contain_e0=bool(d['contain_e0']))
    ctrl = design.controller
    t = stage('synthesis', t)
    log(f"      {ctrl.certificate}; eta = {ctrl.eta:.4g} (without input bound "
        f"{design.eta_unconstrained:.4g}); spectral radius {ctrl.spectral_radius:.3g}")
    region = tsfuzzy.certified_region(ctrl)
    inside = region.contains(e0)
    log(f"      certified region x'Px <= {region.level:.4g} (binding: {region.binding}); "
        f"V(e0) = {float(ctrl.lyapunov(e0)):.4g}: e0 is "
        + ("inside: guaranteed a priori" if inside else
           "outside: the guarantee holds while the trajectory stays in the box (checked "
           "on the simulation)"))

    log("[5/6] simulating the nonlinear vehicle, segment by segment ...")
    rd0 = ref.at(0.0)
    x0 = _initial_state(e0, rd0)
    grid = np.arange(0.0, ref.duration, float(m['dt']))
    timepts = np.unique(np.concatenate([grid, ref.breakpoints]))
    sim = cfg['simulation']
    resp = tsfuzzy.simulate(
        closed_loop(ref, ctrl, params, Q, R), timepts, np.concatenate([x0, [0.0]]),
        breakpoints=ref.breakpoints[1:-1], method=sim['method'], rtol=sim['rtol'],
        atol=sim['atol'], states=['x', 'y', 'psi', 'u', 'v', 'r', 'J'])
    t = stage('simulation', t)
    log(f"      {resp.nfev} right-hand-side evaluations")

    states = resp.states[:6]
    refd = ref.at(timepts)
    ref_states = np.array([refd[k] for k in ('x_d', 'y_d', 'psi_d', 'u_d', 'v_d', 'r_d')])
    errors = tracking_error(states, refd)
    sched = ref_states[3:].T
    uc = ctrl.control(errors.T, sched).T
    thrusts = feedforward(errors, refd, uc, params)
    stage('evaluation', t)
    return MissionResult(
        config=cfg, params=params, waypoints=wp, plan=mission, reference=ref,
        path_samples=mission.sample(1.0), ts=ts, design=design, controller=ctrl,
        error_box=box, timepts=timepts, states=states, ref_states=ref_states,
        ref_thrusts=np.array([refd['Fu_d'], refd['Fr_d']]), errors=errors, thrusts=thrusts,
        premises=ts.premise_values(errors.T, sched), weights=ts.weights(errors.T, sched),
        lyapunov=ctrl.lyapunov(errors.T), cost=resp.states[6], timings=timings,
        nfev=resp.nfev)


def summary(result: MissionResult) -> dict:
    """The figures of merit written to ``summary.json``."""
    r = result
    ctrl = r.controller
    pos = np.hypot(r.errors[0], r.errors[1])
    box = r.error_box
    inside = all(np.all((r.errors[i] >= box[k][0]) & (r.errors[i] <= box[k][1]))
                 for k, i in (('psie', 2), ('ue', 3), ('re', 5)))
    # Lyapunov jumps at the reference junctions (the state is continuous, the reference not)
    jumps = []
    for j, tb in enumerate(r.reference.breakpoints[1:-1], start=1):
        i = int(np.searchsorted(r.timepts, tb))
        before = tracking_error(r.states[:, i], r.reference.at(tb, segment=j - 1))
        jumps.append(float(ctrl.lyapunov(r.errors[:, i]) - ctrl.lyapunov(before)))
    first = r.reference.breakpoints[1]
    J_first = float(np.interp(first, r.timepts, r.cost))
    region = tsfuzzy.certified_region(ctrl)
    report = tsfuzzy.validity_report(ctrl, r.timepts, r.errors.T, r.ref_states[3:].T,
                                     breakpoints=r.reference.breakpoints[1:-1], region=region)
    return {
        'lmi': {'status': ctrl.solver_stats['status'], 'certified': ctrl.certificate.passed,
                'relaxation': ctrl.relaxation, 'formulation': ctrl.solver_stats['formulation'],
                'alpha': ctrl.alpha, 'eta': ctrl.eta,
                'eta_without_input_bound': r.design.eta_unconstrained,
                'input_bound_level': r.design.level,
                'solve_time_s': ctrl.solver_stats['solve_time'],
                'synthesis_time_s': r.timings['synthesis'],
                'spectral_radius': ctrl.spectral_radius, 'n_rules': r.ts.nrules,
                'certificate_min_margin': ctrl.certificate.min_margin},
        'tracking': {'rms_position_error_m': float(np.sqrt(np.mean(pos ** 2))),
                     'max_position_error_m': float(np.max(pos)),
                     'final_position_error_m': float(pos[-1]),
                     'final_heading_error_rad': float(r.errors[2, -1])},
        'validity': {'error_box_respected': bool(inside),
                     'max_premise_use': report.max_premise_use,
                     'certified_region_level': region.level,
                     'certified_region_binding': region.binding,
                     'initial_error_in_certified_region': bool(region.contains(r.errors[:, 0])),
                     'left_box_at_s': report.left_box_at,
                     'left_certified_region_at_s': report.left_region_at,
                     'decay_bound_respected_between_junctions': report.decay_respected,
                     'error_box': {k: list(v) for k, v in box.items()},
                     'envelope': r.reference.envelope()},
        'cost': {'J': float(r.cost[-1]), 'eta': ctrl.eta,
                 'J_until_first_junction': J_first,
                 'bound_with_junction_jumps': float(ctrl.lyapunov(r.errors[:, 0])
                                                    + sum(max(0.0, dv) for dv in jumps)),
                 'lyapunov_jumps': jumps},
        'mission': {'length_m': r.plan.length, 'duration_s': r.reference.duration,
                    'words': [leg.word for leg in r.plan.legs], 'v_ref': r.config['mission'][
                        'v_ref']},
        'actuators': {'peak_Fu_N': float(np.max(np.abs(r.thrusts[0]))),
                      'peak_Fr_Nm': float(np.max(np.abs(r.thrusts[1]))),
                      'Fu_max_N': r.params.Fu_max, 'Fr_max_Nm': r.params.Fr_max},
        'timing_s': dict(r.timings),
        'simulation': {'nfev': r.nfev, 'method': r.config['simulation']['method']},
        'vehicle': r.params.as_dict(),
    }


def write_outputs(result: MissionResult, out: str | Path, log=print) -> dict:
    """Write the ten figures and ``summary.json`` into `out`; return the summary."""
    import matplotlib.pyplot as plt

    from .figures import mission_figures

    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    t0 = time.perf_counter()
    for name, fig in mission_figures(result).items():
        fig.savefig(out / f"{name}.png", dpi=110)
        plt.close(fig)
    result.timings['figures'] = time.perf_counter() - t0
    summ = summary(result)
    (out / 'summary.json').write_text(json.dumps(summ, indent=2))
    return summ


def main(argv: list[str] | None = None) -> int:
    """Command line: ``python -m auv_example [--config FILE] [--out DIR]``."""
    parser = argparse.ArgumentParser(
        prog="python -m auv_example",
        description="AUV Dubins mission with a certified optimal TS-PDC tracking controller.")
    parser.add_argument('--config', help="TOML mission file (default: embedded mission)")
    parser.add_argument('--out', default='results', help="output directory (default: results)")
    args = parser.parse_args(argv)
    t0 = time.perf_counter()
    try:
        cfg = load_config(args.config)
        result = run_mission(cfg)
    except (ValueError, OSError) as err:
        print(f"error: {err}", file=sys.stderr)
        return 2
    print(f"[6/6] figures and summary -> {args.out}/ ...")
    summ = write_outputs(result, args.out)
    tr, act, cost = summ['tracking'], summ['actuators'], summ['cost']
    print(f"      final position error {tr['final_position_error_m']:.3g} m, rms "
          f"{tr['rms_position_error_m']:.3g} m; error box respected: "
          f"{summ['validity']['error_box_respected']} (max premise use "
          f"{summ['validity']['max_premise_use']:.3f})")
    print(f"      peak Fu {act['peak_Fu_N']:.0f} / {act['Fu_max_N']:.0f} N, peak Fr "
          f"{act['peak_Fr_Nm']:.0f} / {act['Fr_max_Nm']:.0f} N m; J = {cost['J']:.4g}, "
          f"eta = {cost['eta']:.4g}")
    print(f"done in {time.perf_counter() - t0:.2f} s")
    return 0


def _weight(value) -> np.ndarray:
    M = np.asarray(value, dtype=float)
    return np.diag(M) if M.ndim == 1 else M


def _initial_state(e0: np.ndarray, rd: dict) -> np.ndarray:
    """Vehicle state with tracking error `e0` (inverse of Eq. 8)."""
    xe, ye, psie, ue, ve, re = e0
    psi = float(rd['psi_d']) + psie
    c, s = np.cos(psi), np.sin(psi)
    return np.array([float(rd['x_d']) + c * xe - s * ye, float(rd['y_d']) + s * xe + c * ye,
                     psi, float(rd['u_d']) + ue, float(rd['v_d']) + ve, float(rd['r_d']) + re])
