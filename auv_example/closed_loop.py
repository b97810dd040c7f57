# closed_loop.py - the simulated vehicle under feed-forward and PDC feedback
"""The closed loop of a mission: saturating thrusters, the vehicle, the controller, the cost."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

import tsfuzzy

from .reference import Reference
from .tracking import feedforward, tracking_error
from .vehicle import AUVParameters, OceanCurrent, auv_dynamics

__all__ = ['saturate', 'closed_loop', 'initial_state']


def saturate(F: np.ndarray, params: AUVParameters) -> np.ndarray:
    """Thrusts clipped at the actuator limits (``|Fu| <= Fu_max``, ``|Fr| <= Fr_max``).

    Examples
    --------
    >>> saturate(np.array([2500.0, -100.0]), AUVParameters()).tolist()
    [2000.0, -100.0]
    """
    lim = np.array([params.Fu_max, params.Fr_max]).reshape((2,) + (1,) * (np.ndim(F) - 1))
    return np.clip(F, -lim, lim)


def closed_loop(ref: Reference, ctrl: tsfuzzy.PDCController | Sequence[tsfuzzy.PDCController],
                params: AUVParameters, Q, R,
                plant: AUVParameters | None = None, current: OceanCurrent | None = None,
                noise=None):
    """Right-hand side of vehicle + feed-forward + PDC feedback, and the cost.

    The commanded thrusts are clipped at ``Fu_max`` and ``Fr_max`` before they
    reach the vehicle, as real thrusters saturate (:func:`saturate`).  The
    simulated vehicle may differ from the design's `params` (`plant`: other
    masses and damping), drift in a `current`, and the controller may see
    the state with measurement `noise` (a function ``noise(t) -> (6,)`` added
    to the measured state).  `ctrl` is one design, or one per reference segment
    (:class:`~auv_example.segments.SegmentProof`'s ``controllers``: the gains switch at the
    junctions).
    Returns ``updfcn(t, x, u, p)`` for :func:`tsfuzzy.simulate` with the
    state ``(x, y, psi, u, v, r, J)``; ``p['segment']`` selects the reference
    segment so that the integration never crosses a junction.
    """
    true = params if plant is None else plant

    def update(t, q, u, p):
        rd = ref.at(t, segment=p.get('segment'))
        e = tracking_error(q[:6], rd)
        seen = e if noise is None else tracking_error(q[:6] + noise(t), rd)
        s = np.array([rd['u_d'], rd['v_d'], rd['r_d']])
        law = ctrl[p['segment']] if isinstance(ctrl, Sequence) else ctrl
        uc = law.control(seen, s)
        F = saturate(feedforward(seen, rd, uc, params), true)
        Jdot = e @ Q @ e + uc @ R @ uc
        return np.concatenate([auv_dynamics(t, q[:6], F, true, current), [Jdot]])

    return update


def initial_state(e0: np.ndarray, rd: dict) -> np.ndarray:
    """Vehicle state with tracking error `e0` (inverse of Eq. 8).

    Examples
    --------
    >>> rd = dict(x_d=0.0, y_d=0.0, psi_d=0.0, u_d=1.0, v_d=0.0, r_d=0.0)
    >>> initial_state(np.array([1.0, 2.0, 0.0, 0.5, 0.0, 0.0]), rd).tolist()
    [1.0, 2.0, 0.0, 1.5, 0.0, 0.0]
    """
    xe, ye, psie, ue, ve, re = e0
    psi = float(rd['psi_d']) + psie
    c, s = np.cos(psi), np.sin(psi)
    return np.array([float(rd['x_d']) + c * xe - s * ye, float(rd['y_d']) + s * xe + c * ye,
                     psi, float(rd['u_d']) + ue, float(rd['v_d']) + ve, float(rd['r_d']) + re])
