# actuators.py - the thrust the reference leaves to the feedback
"""Actuator headroom: what the feedback may add to the reference's feed-forward before a
thruster saturates, and the input bound of the design sized from it."""

from __future__ import annotations

import numpy as np

from .reference import Reference, reference
from .vehicle import AUVParameters

__all__ = ['feedforward_peaks', 'headroom', 'input_bound', 'flyable']


def feedforward_peaks(ref: Reference) -> np.ndarray:
    """Largest ``|Fu_d|``, ``|Fr_d|`` of every reference segment, ends included, shape
    (segments, 2): the thrust the reference alone needs (Eqs. 5-7), with the jumps at the
    junctions seen from both sides."""
    out = []
    for j in range(len(ref.breakpoints) - 1):
        t = np.linspace(ref.breakpoints[j], ref.breakpoints[j + 1], 64)
        d = ref.at(t, segment=j)
        out.append([np.max(np.abs(d['Fu_d'])), np.max(np.abs(d['Fr_d']))])
    return np.array(out)


def headroom(ref: Reference, params: AUVParameters) -> np.ndarray:
    """``(Fu_max - max|Fu_d|, Fr_max - max|Fr_d|)`` in N and N m: what the feedback may
    add to the reference's feed-forward before an actuator saturates.

    Examples
    --------
    >>> from auv_example.dubins import plan
    >>> from auv_example.reference import reference
    >>> mission = plan(np.array([[0.0, 0.0, 0.0], [200.0, 0.0, 0.0]]), [50.0])
    >>> headroom(reference(mission, 5.0, AUVParameters()), AUVParameters()).round(1).tolist()
    [1650.0, 500.0]
    """
    peaks = feedforward_peaks(ref).max(axis=0)
    return np.array([params.Fu_max, params.Fr_max]) - peaks


def input_bound(ref: Reference, params: AUVParameters,
                input_fraction: float) -> tuple[np.ndarray, np.ndarray]:
    """The actuator headroom (N, N m) and the input bound ``mu`` sized from it:
    ``input_fraction`` of it per channel, over ``m11`` and ``m33`` (m/s^2, rad/s^2).

    Examples
    --------
    >>> from auv_example.dubins import plan
    >>> from auv_example.reference import reference
    >>> ref = reference(plan(np.array([[0.0, 0.0, 0.0], [200.0, 0.0, 0.0]]), [50.0]), 5.0)
    >>> room, mu = input_bound(ref, AUVParameters(), 0.5)
    >>> mu.round(3).tolist()
    [3.837, 3.125]
    """
    if not 0 < input_fraction <= 1:
        raise ValueError(f"input_fraction must be in (0, 1], got {input_fraction}")
    room = headroom(ref, params)
    return room, input_fraction * room / np.array([params.m11, params.m33])


def flyable(ref: Reference, plant: AUVParameters) -> tuple[bool, np.ndarray]:
    """Whether `plant` can fly the reference's path and speed within its thrust limits.

    The reference of the same path and speed is computed for `plant`'s own masses and
    damping (Eqs. 3-7, its own sway), and its feed-forward peaks are compared with
    ``Fu_max`` and ``Fr_max``: the mission command's physical pre-check for that vehicle.
    A vehicle that fails it needs more thrust than it has just to follow the path with
    zero error, so every controller saturates it somewhere.  On a continuous-curvature
    path (``sway = "dynamic"``) a vehicle with ``m22 <= m11`` has no dynamic reference (its
    drift angle along the path is unstable): its steady one (Eqs. 5-7) is used.

    Returns
    -------
    (bool, ndarray)
        The verdict and the peaks ``(max |Fu|, max |Fr|)`` of its own feed-forward.

    Examples
    --------
    >>> from auv_example.dubins import plan
    >>> ref = reference(plan(np.array([[0.0, 0, 0], [200.0, 100, 0]]), [50.0]), 5.0)
    >>> ok, peaks = flyable(ref, AUVParameters())
    >>> ok, peaks.round(1).tolist()
    (True, [370.0, 251.9])
    >>> flyable(ref, AUVParameters(m11=172.0, m22=318.0))[0]      # sway 1.2x, surge 0.8x
    False
    >>> from auv_example.dubins import cc_plan
    >>> smooth = reference(cc_plan(np.array([[0.0, 0, 0], [200.0, 100, 0]]), [50.0]), 5.0,
    ...                    sway='dynamic')
    >>> flyable(smooth, AUVParameters(m11=258.0, m22=252.0))[0]   # m22 < m11: steady sway
    True
    """
    sway = 'steady' if ref.sway == 'dynamic' and plant.m22 <= plant.m11 else ref.sway
    own = reference(ref.path, ref.v_ref, plant, eq7=ref.eq7, sway=sway)
    peaks = feedforward_peaks(own).max(axis=0)
    return bool(np.all(peaks <= [plant.Fu_max, plant.Fr_max])), peaks
