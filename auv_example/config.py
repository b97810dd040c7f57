# config.py - the AUV mission file: defaults, loading, validation
"""Mission configuration: the embedded defaults, TOML mission files, validation.

A mission file (TOML, every key documented in ``auv_example/mission.toml``)
overrides the embedded :data:`DEFAULT_CONFIG` key by key.  Every value is
checked here, before any computation: numbers must be numbers (``"50"`` is
refused, not converted), finite, of the right shape and sign; unknown
sections and keys are errors naming them.

"""

from __future__ import annotations

import copy
import math
import tomllib
from pathlib import Path

import numpy as np

from .vehicle import PRESETS, AUVParameters

__all__ = ['DEFAULT_CONFIG', 'load_config', 'vehicle_parameters', 'campaign_corners',
           'SIMULATION_METHODS', 'BOX_KEYS', 'MAX_SAMPLES', 'PATHS']

#: Integration methods accepted in ``[simulation] method``.
SIMULATION_METHODS = ('LSODA', 'RK45', 'RK23', 'DOP853', 'Radau', 'BDF')

#: Keys of ``[error_box]``: each given one fixes that dimension of the validity box.
BOX_KEYS = ('re', 'ue', 'psie_deg')

#: Most output samples a mission may ask for (duration / dt).
MAX_SAMPLES = 1_000_000

#: Values of ``[mission] path``: Dubins arcs and lines, or clothoid transitions between them.
PATHS = ('dubins', 'continuous_curvature')

#: The embedded default mission (angles in degrees).
DEFAULT_CONFIG = {
    'mission': {
        # five waypoints (x [m], y [m], heading [deg]): four legs
        'waypoints': [[0.0, 0.0, 0.0], [350.0, 150.0, 60.0], [650.0, -50.0, -60.0],
                      [950.0, 150.0, 45.0], [1250.0, 0.0, -30.0]],
        'radii': [70.0, 50.0, 80.0, 60.0],      # minimum turning radius per leg [m]
        'v_ref': 5.0,                           # path speed [m/s]
        'junction_speed': 'auto',               # share of v_ref at the junctions, or auto
        'dt': 0.1,                              # output sampling [s]
        'path': 'dubins',                       # or continuous_curvature (dubins.cc_plan)
        'clothoid': 0.5,                        # clothoid length as a share of the leg radius
    },
    'vehicle': {},                              # overrides of AUVParameters
    'error_box': {},                            # chosen for the mission (auv_example.sizing)
    'design': {
        'alpha': 'auto',                        # min(0.05, d22 / (2 m22)): sizing.decay_rate
        'Q': [0.1] * 6,                         # diagonal, or a 6 x 6 matrix
        'R': [0.03] * 2,                        # diagonal, or a 2 x 2 matrix
        'input_fraction': 0.9,                  # share of the actuator headroom for feedback
        'relaxation': 'auto',
        'contain_e0': False,                    # make the certified region contain e0
        'pole_radius': 0.0,                     # > 0: closed-loop eigenvalues in |s| < it
        'robust': False,                        # cover the [campaign] mass/damping ranges
        'segments': True,                       # a design per segment if one proves nothing
    },
    # initial error e0 = (xe [m], ye [m], psie [deg], ue [m/s], ve [m/s], re [rad/s])
    'initial': {'error': [-3.0, 3.0, 5.0, -0.5, 0.0, 0.0]},
    'simulation': {'method': 'LSODA', 'rtol': 1e-7, 'atol': 1e-9},
    # Monte Carlo ranges of python -m auv_example.campaign: each run draws uniformly
    'campaign': {
        'mass_scale': [0.8, 1.2],               # factor on each of m11, m22, m33
        'damping_scale': [0.8, 1.2],            # factor on each of d11, d22, d33
        'current_speed': [0.0, 0.3],            # [m/s], earth frame
        'current_direction_deg': [0.0, 360.0],  # direction the current flows towards
        'initial_error_low': [-5.0, -5.0, -10.0, -1.0, 0.0, 0.0],   # like initial.error
        'initial_error_high': [5.0, 5.0, 10.0, 0.5, 0.0, 0.0],
        'noise_std': [0.0, 0.0, 0.0, 0.0, 0.0, 0.0],  # x, y [m], psi [deg], u, v, r
        'noise_dt': 1.0,                        # [s] between independent noise samples
    },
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
    vehicle_keys = set(AUVParameters.__dataclass_fields__) | {'preset'}
    for section, values in user.items():
        if section not in cfg:
            raise ValueError(f"{path}: unknown section [{section}]; known: {sorted(cfg)}")
        if not isinstance(values, dict):
            raise ValueError(f"{path}: [{section}] must be a table")
        known = {'vehicle': vehicle_keys, 'error_box': set(BOX_KEYS)}.get(section,
                                                                        set(cfg[section]))
        for key, value in values.items():
            if key not in known:
                raise ValueError(f"{path}: unknown key '{key}' in [{section}]; known: "
                                 f"{sorted(known)}")
            cfg[section][key] = value
    return _validate(cfg, str(path))


def campaign_corners(camp: dict) -> np.ndarray:
    """The corners of the ``[campaign]`` initial-error box, ``psie`` in radians.

    Examples
    --------
    >>> campaign_corners(load_config()['campaign']).shape      # ve and re fixed at 0
    (16, 6)
    """
    lo = np.array(camp['initial_error_low'], dtype=float)
    hi = np.array(camp['initial_error_high'], dtype=float)
    lo[2], hi[2] = np.deg2rad(lo[2]), np.deg2rad(hi[2])
    pick = (np.arange(2 ** lo.size)[:, None] >> np.arange(lo.size)) & 1
    return np.unique(np.where(pick == 1, hi, lo), axis=0)


def vehicle_parameters(cfg: dict) -> AUVParameters:
    """The vehicle of a configuration: its ``preset`` with the fields it overrides.

    Examples
    --------
    >>> vehicle_parameters(load_config()).m11
    215.0
    """
    vehicle = dict(cfg['vehicle'])
    return AUVParameters.preset(vehicle.pop('preset', 'literature'), **vehicle)


def _validate(cfg: dict, where: str = "config") -> dict:
    """Every table checked before any computation, one function per table."""
    _validate_mission(cfg['mission'], where)
    _validate_vehicle(cfg, where)
    _validate_error_box(cfg['error_box'], where)
    _validate_design(cfg['design'], where)
    _validate_initial(cfg, where)
    _validate_campaign(cfg['campaign'], where)
    _validate_simulation(cfg['simulation'], where)
    return cfg


def _validate_mission(m: dict, where: str) -> None:
    wp = _numbers(m['waypoints'], f"{where}: mission.waypoints")
    if wp.ndim != 2 or wp.shape[1] != 3 or wp.shape[0] < 2:
        raise ValueError(f"{where}: mission.waypoints must be a list of [x, y, heading_deg] "
                         f"with at least two rows, got {m['waypoints']!r}")
    for i in range(wp.shape[0] - 1):
        if np.hypot(*(wp[i + 1, :2] - wp[i, :2])) < 1e-6:
            raise ValueError(f"{where}: mission.waypoints {i + 1} and {i + 2} coincide at "
                             f"({wp[i, 0]:g}, {wp[i, 1]:g}) m: a leg needs two distinct "
                             "positions; remove one of them")
    radii = np.atleast_1d(_numbers(m['radii'], f"{where}: mission.radii"))
    if radii.shape != (wp.shape[0] - 1,) or np.any(radii <= 0):
        raise ValueError(f"{where}: mission.radii must hold {wp.shape[0] - 1} positive radii "
                         f"(one per leg), got {m['radii']!r}")
    for key in ('v_ref', 'dt'):
        _positive(m[key], f"{where}: mission.{key}")
    if m['junction_speed'] != 'auto':
        _positive(m['junction_speed'], f"{where}: mission.junction_speed (or \"auto\")")
        if m['junction_speed'] > 1:
            raise ValueError(f"{where}: mission.junction_speed must be in (0, 1] (a share of "
                             f"v_ref) or \"auto\", got {m['junction_speed']!r}")
    if m['path'] not in PATHS:
        raise ValueError(f"{where}: mission.path must be one of {list(PATHS)}, got "
                         f"{m['path']!r}")
    _positive(m['clothoid'], f"{where}: mission.clothoid")
    if m['path'] == 'continuous_curvature' and m['junction_speed'] not in ('auto', 1, 1.0):
        raise ValueError(f"{where}: mission.junction_speed = {m['junction_speed']!r} slows "
                         "down at junctions where the curvature jumps; mission.path = "
                         "\"continuous_curvature\" has none (its reference is flown at "
                         "v_ref): leave junction_speed out, or use path = \"dubins\"")


def _validate_vehicle(cfg: dict, where: str) -> None:
    vehicle = dict(cfg['vehicle'])
    preset = vehicle.pop('preset', 'literature')
    if preset not in PRESETS:
        raise ValueError(f"{where}: vehicle.preset must be one of {sorted(PRESETS)}, got "
                         f"{preset!r}")
    for key, value in vehicle.items():
        _positive(value, f"{where}: vehicle.{key}")
    vehicle_parameters(cfg)


def _validate_error_box(box: dict, where: str) -> None:
    for key in (k for k in BOX_KEYS if k in box):
        b = _numbers(box[key], f"{where}: error_box.{key}")
        if not (b.shape == (2,) and b[0] < 0 < b[1]):
            raise ValueError(f"{where}: error_box.{key} must be [lo, hi] with lo < 0 < hi, "
                             f"got {box[key]!r}")
    if 'psie_deg' in box and not (-90 < box['psie_deg'][0] and box['psie_deg'][1] < 90):
        raise ValueError(f"{where}: error_box.psie_deg must lie inside (-90, 90)")


def _validate_design(d: dict, where: str) -> None:
    if d['alpha'] != 'auto':
        _positive(d['alpha'], f"{where}: design.alpha (or \"auto\")")
    for key, n in (('Q', 6), ('R', 2)):
        M = _numbers(d[key], f"{where}: design.{key}")
        if M.shape not in ((n,), (n, n)):
            raise ValueError(f"{where}: design.{key} must be {n} diagonal entries or a {n} x {n} "
                             f"matrix, got {d[key]!r}")
    _positive(d['input_fraction'], f"{where}: design.input_fraction")
    if d['input_fraction'] > 1:
        raise ValueError(f"{where}: design.input_fraction must be in (0, 1]")
    if isinstance(d['pole_radius'], bool) or not isinstance(d['pole_radius'], (int, float)) \
            or not math.isfinite(d['pole_radius']) or d['pole_radius'] < 0:
        raise ValueError(f"{where}: design.pole_radius must be 0 (off) or a positive number, "
                         f"got {d['pole_radius']!r}")
    for key in ('contain_e0', 'robust', 'segments'):
        if not isinstance(d[key], bool):
            raise ValueError(f"{where}: design.{key} must be true or false")
    if d['relaxation'] not in ('auto', 'single', 'pairwise', 'tuan2001'):
        raise ValueError(f"{where}: design.relaxation must be auto, single, pairwise or "
                         f"tuan2001, got {d['relaxation']!r}")


def _validate_initial(cfg: dict, where: str) -> None:
    box = cfg['error_box']
    e0 = _numbers(cfg['initial']['error'], f"{where}: initial.error")
    if e0.shape != (6,):
        raise ValueError(f"{where}: initial.error must be 6 numbers (xe, ye, psie_deg, ue, ve, "
                         f"re), got {cfg['initial']['error']!r}")
    names = {'re': 5, 'ue': 3, 'psie_deg': 2}
    for key, i in ((k, i) for k, i in names.items() if k in box):
        lo, hi = box[key]
        if not lo < e0[i] < hi:
            raise ValueError(f"{where}: initial.error[{i}] = {cfg['initial']['error'][i]} lies "
                             f"outside error_box.{key} = {box[key]}")


def _validate_simulation(sim: dict, where: str) -> None:
    if sim['method'] not in SIMULATION_METHODS:
        raise ValueError(f"{where}: simulation.method must be one of {list(SIMULATION_METHODS)}, "
                         f"got {sim['method']!r}")
    for key in ('rtol', 'atol'):
        _positive(sim[key], f"{where}: simulation.{key}")


def _validate_campaign(camp: dict, where: str) -> None:
    for key in ('mass_scale', 'damping_scale', 'current_speed', 'current_direction_deg'):
        b = _numbers(camp[key], f"{where}: campaign.{key}")
        if b.shape != (2,) or b[0] > b[1]:
            raise ValueError(f"{where}: campaign.{key} must be [lo, hi] with lo <= hi, got "
                             f"{camp[key]!r}")
        if key != 'current_direction_deg' and (b[0] < 0 or (key != 'current_speed'
                                                              and b[0] <= 0)):
            raise ValueError(f"{where}: campaign.{key} must be positive, got {camp[key]!r}")
    lo = _numbers(camp['initial_error_low'], f"{where}: campaign.initial_error_low")
    hi = _numbers(camp['initial_error_high'], f"{where}: campaign.initial_error_high")
    if lo.shape != (6,) or hi.shape != (6,) or np.any(lo > hi):
        raise ValueError(f"{where}: campaign.initial_error_low and _high must be 6 numbers "
                         "each, low <= high")
    noise = _numbers(camp['noise_std'], f"{where}: campaign.noise_std")
    if noise.shape != (6,) or np.any(noise < 0):
        raise ValueError(f"{where}: campaign.noise_std must be 6 numbers >= 0, got "
                         f"{camp['noise_std']!r}")
    _positive(camp['noise_dt'], f"{where}: campaign.noise_dt")


def _numbers(value, what: str) -> np.ndarray:
    """An array of finite numbers; strings and booleans are refused, not converted."""
    flat = list(_leaves(value))
    bad = [v for v in flat if isinstance(v, bool) or not isinstance(v, (int, float))]
    if bad:
        raise ValueError(f"{what} must hold numbers, got {bad[0]!r} in {value!r}")
    arr = np.asarray(value, dtype=float)
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{what} is not finite: {value!r}")
    return arr


def _leaves(value):
    if isinstance(value, (list, tuple)):
        for v in value:
            yield from _leaves(v)
    else:
        yield value


def _positive(value, what: str) -> None:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ValueError(f"{what} must be a positive number, got {value!r}")
    if not math.isfinite(value):
        raise ValueError(f"{what} is not finite: {value!r}")
    if value <= 0:
        raise ValueError(f"{what} must be a positive number, got {value!r}")
