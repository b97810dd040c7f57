# vehicle.py - the underactuated AUV in the horizontal plane (Eq. 1)
"""Underactuated AUV model of Kladis et al. (2025), Eq. (1).

The paper does not publish its vehicle parameters.  The defaults of
:class:`AUVParameters` are the set common in the tracking literature for this
model (Pettersen & Egeland's AUV model as used in many tracking papers; see
``../shared/paper/equations.md``): they are *not* the paper's numbers.  The
actuator limits are this project's choice (documented below), sized so that
the steady thrusts of a 5 m/s mission use about a fifth of them.

"""

from __future__ import annotations

from dataclasses import asdict, dataclass, fields

import control
import numpy as np

__all__ = ['PRESETS', 'AUVParameters', 'auv_iosys', 'auv_dynamics']

STATES = ('x', 'y', 'psi', 'u', 'v', 'r')
INPUTS = ('Fu', 'Fr')


@dataclass(frozen=True)
class AUVParameters:
    """Inertia, damping and actuator limits of the AUV (SI units).

    Parameters
    ----------
    m11, m22, m33 : float
        Surge, sway and yaw inertia including added mass [kg, kg, kg m^2].
        Defaults 215, 265, 80 (literature set, not the paper's).
    d11, d22, d33 : float
        Linear damping in surge, sway, yaw [kg/s, kg/s, kg m^2/s].
        Defaults 70, 100, 50 (literature set, not the paper's).
    Fu_max : float
        Surge thrust limit [N], default 2000 (our choice: the steady surge
        thrust at 5 m/s is d11 * 5 = 350 N).
    Fr_max : float
        Yaw moment limit [N m], default 500 (our choice).

    Examples
    --------
    >>> AUVParameters().m11
    215.0
    >>> AUVParameters(m11=-1.0)
    Traceback (most recent call last):
    ...
    ValueError: AUVParameters.m11 must be a finite positive number, got -1.0

    """

    m11: float = 215.0
    m22: float = 265.0
    m33: float = 80.0
    d11: float = 70.0
    d22: float = 100.0
    d33: float = 50.0
    Fu_max: float = 2000.0
    Fr_max: float = 500.0

    def __post_init__(self) -> None:
        for f in fields(self):
            value = getattr(self, f.name)
            try:
                ok = bool(np.isfinite(float(value)) and float(value) > 0)
            except (TypeError, ValueError):
                ok = False
            if not ok:
                raise ValueError(f"AUVParameters.{f.name} must be a finite positive number, "
                                 f"got {value!r}")
            object.__setattr__(self, f.name, float(value))

    def as_dict(self) -> dict[str, float]:
        """The parameters as a plain dictionary."""
        return asdict(self)

    @classmethod
    def preset(cls, name: str = 'literature', **overrides: float) -> AUVParameters:
        """A vehicle of :data:`PRESETS`, with some fields overridden.

        Examples
        --------
        >>> AUVParameters.preset('cybership2').m11
        25.8
        >>> AUVParameters.preset('literature', Fu_max=1500.0).Fu_max
        1500.0
        """
        if name not in PRESETS:
            raise ValueError(f"unknown vehicle preset {name!r}; known: {sorted(PRESETS)}")
        return cls(**{**PRESETS[name]['parameters'], **overrides})


#: Vehicles with their sources.  Actuator limits are assumptions where the source
#: gives none (said so in ``source``).
PRESETS = {
    'literature': {
        'parameters': dict(m11=215.0, m22=265.0, m33=80.0, d11=70.0, d22=100.0, d33=50.0,
                           Fu_max=2000.0, Fr_max=500.0),
        'source': "inertia and damping: the set common in the AUV tracking literature (the "
                  "paper prints none); Fu_max, Fr_max: this project's assumptions",
    },
    'cybership2': {
        'parameters': dict(m11=25.8, m22=33.8, m33=2.76, d11=0.72, d22=0.89, d33=1.9,
                           Fu_max=2.0, Fr_max=1.5),
        'source': "CyberShip II, a 1:70 model ship of 1.255 m: diagonal inertia and linear "
                  "damping of Skjetne, Fossen & Kokotovic, Automatica 41(2), 2004 (the "
                  "off-diagonal inertia m23 = 1.0948 neglected); Fu_max = 2 N, Fr_max = "
                  "1.5 N m: this project's assumptions",
    },
}


def auv_dynamics(t: float, state: np.ndarray, inputs: np.ndarray,
                 params: AUVParameters) -> np.ndarray:
    """Right-hand side of Eq. (1); `state` may be (6,) or (6, N)."""
    x, y, psi, u, v, r = state
    Fu, Fr = inputs
    p = params
    return np.array([
        u * np.cos(psi) - v * np.sin(psi),
        u * np.sin(psi) + v * np.cos(psi),
        r,
        (p.m22 * v * r - p.d11 * u + Fu) / p.m11,
        (-p.m11 * u * r - p.d22 * v) / p.m22,
        ((p.m11 - p.m22) * u * v - p.d33 * r + Fr) / p.m33,
    ])


def auv_iosys(params: AUVParameters | None = None, name: str = 'auv') -> control.NonlinearIOSystem:
    """The nonlinear AUV of Eq. (1) as a python-control system.

    Parameters
    ----------
    params : AUVParameters, optional
        Vehicle parameters (default :class:`AUVParameters()`).
    name : str
        System name.

    Returns
    -------
    control.NonlinearIOSystem
        States ``x, y, psi, u, v, r``, inputs ``Fu, Fr``, outputs the states.

    Examples
    --------
    >>> sys = auv_iosys()
    >>> sys.state_labels
    ['x', 'y', 'psi', 'u', 'v', 'r']
    >>> [round(float(v), 6) + 0.0 for v in sys.dynamics(0, [0, 0, 0, 1, 0, 0], [70, 0])]
    [1.0, 0.0, 0.0, 0.0, 0.0, 0.0]

    """
    params = AUVParameters() if params is None else params
    return control.nlsys(
        lambda t, x, u, p: auv_dynamics(t, x, u, params), None, name=name,
        states=list(STATES), inputs=list(INPUTS), outputs=list(STATES))
