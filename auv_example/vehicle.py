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

from dataclasses import asdict, dataclass, fields, replace

import control
import numpy as np

__all__ = ['PRESETS', 'AUVParameters', 'OceanCurrent', 'auv_iosys', 'auv_dynamics']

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

    def scaled(self, mass=(1.0, 1.0, 1.0), damping=(1.0, 1.0, 1.0)) -> AUVParameters:
        """The vehicle with its inertias and dampings multiplied by factors.

        Parameters
        ----------
        mass : sequence of 3 floats
            Factors of ``m11, m22, m33``.
        damping : sequence of 3 floats
            Factors of ``d11, d22, d33``.

        Returns
        -------
        AUVParameters
            The actuator limits unchanged.

        Examples
        --------
        >>> v = AUVParameters().scaled((1.2, 0.8, 1.0), (1.0, 1.0, 0.5))
        >>> v.m11, v.m22, v.d33, v.Fr_max
        (258.0, 212.0, 25.0, 500.0)
        """
        mass, damping = tuple(mass), tuple(damping)
        if len(mass) != 3 or len(damping) != 3:
            raise ValueError(f"scaled: mass and damping need 3 factors each, got {len(mass)} "
                             f"and {len(damping)}")
        names = ('m11', 'm22', 'm33', 'd11', 'd22', 'd33')
        return replace(self, **{k: getattr(self, k) * float(f)
                                for k, f in zip(names, mass + damping, strict=True)})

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


@dataclass(frozen=True)
class OceanCurrent:
    """An irrotational ocean current in the earth frame, constant or slowly varying.

    The current flows *towards* `direction` (rad, from the x axis) at
    ``speed * (1 + variation * sin(2 pi t / period))`` m/s.  In the model
    (Fossen, *Handbook of Marine Craft Hydrodynamics and Motion Control*,
    2011, sec. 10.3, for an irrotational current slowly varying in the earth
    frame) the kinetics of Eq. (1) hold for the velocities relative to the
    water, ``u_r, v_r, r``, which are the states; the position moves with
    them plus the current: ``x' = u_r cos psi - v_r sin psi + V_x``,
    ``y' = u_r sin psi + v_r cos psi + V_y``.

    Examples
    --------
    >>> OceanCurrent(0.3, np.pi / 2).velocity(0.0).round(3).tolist()
    [0.0, 0.3]
    """

    speed: float = 0.0
    direction: float = 0.0
    variation: float = 0.0
    period: float = 600.0

    def velocity(self, t: float) -> np.ndarray:
        """Earth-frame current ``(V_x, V_y)`` at time `t` [m/s]."""
        s = self.speed * (1.0 + self.variation * np.sin(2 * np.pi * t / self.period))
        return s * np.array([np.cos(self.direction), np.sin(self.direction)])


def auv_dynamics(t: float, state: np.ndarray, inputs: np.ndarray,
                 params: AUVParameters, current: OceanCurrent | None = None) -> np.ndarray:
    """Right-hand side of Eq. (1); `state` may be (6,) or (6, N).

    With a `current`, ``u, v`` are the velocities relative to the water and
    the position drifts with the current (:class:`OceanCurrent`).
    """
    x, y, psi, u, v, r = state
    Fu, Fr = inputs
    p = params
    Vx, Vy = (0.0, 0.0) if current is None else current.velocity(t)
    return np.array([
        u * np.cos(psi) - v * np.sin(psi) + Vx,
        u * np.sin(psi) + v * np.cos(psi) + Vy,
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
