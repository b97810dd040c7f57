# evaluation.py - what a flown mission shows: box, saturation, convergence, verdict
"""The evaluation of a flown mission, shared by the mission command and the campaign."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from .tracking import feedforward
from .vehicle import AUVParameters

__all__ = ['ERROR_INDEX', 'in_box', 'outside_box', 'saturated_seconds', 'first_saturation',
           'converged',
           'commanded_thrust', 'mission_verdict', 'weight_matrix']

#: Rows of the tracking error (xe, ye, psie, ue, ve, re) that the error box bounds.
ERROR_INDEX = {'psie': 2, 'ue': 3, 're': 5}


def in_box(errors: np.ndarray, box: dict) -> bool:
    """True if the errors (6, N) stayed inside the validity box all along."""
    return all(bool(np.all((errors[i] >= box[k][0]) & (errors[i] <= box[k][1])))
               for k, i in ERROR_INDEX.items())


def saturated_seconds(commanded: np.ndarray, params: AUVParameters, timepts) -> list:
    """Time each thruster spent commanded beyond its limit [s]."""
    limits = np.array([params.Fu_max, params.Fr_max])
    dt = np.diff(timepts, append=timepts[-1])
    return [float(np.sum(dt[np.abs(c) > lim])) for c, lim in zip(commanded, limits,
                                                                   strict=True)]


def first_saturation(commanded: np.ndarray, params: AUVParameters, timepts) -> float | None:
    """The first time a thruster is commanded beyond its limit [s] (None if never).

    Examples
    --------
    >>> F = np.array([[0.0, 2500.0, 0.0], [0.0, 0.0, 600.0]])
    >>> first_saturation(F, AUVParameters(), np.array([0.0, 1.0, 2.0]))
    1.0
    """
    limits = np.array([params.Fu_max, params.Fr_max])[:, None]
    over = np.flatnonzero(np.any(np.abs(commanded) > limits, axis=0))
    return float(np.asarray(timepts)[over[0]]) if over.size else None


def converged(errors: np.ndarray, e0) -> bool:
    """Final position error below half the initial position offset."""
    return bool(np.hypot(errors[0, -1], errors[1, -1]) < 0.5 * np.hypot(e0[0], e0[1]))


def commanded_thrust(ctrl, refd: dict, errors: np.ndarray, params: AUVParameters,
                     segments=None) -> np.ndarray:
    """Thrusts commanded (before saturation) for the errors (6, N) the controller sees.

    `ctrl` is one design, or one per reference segment; then `segments` gives the segment
    of every sample (:meth:`~auv_example.segments.SegmentProof.segment_of`).
    """
    sched = np.array([refd['u_d'], refd['v_d'], refd['r_d']]).T
    if isinstance(ctrl, Sequence):
        uc = np.empty((errors.shape[1], 2))
        for k in np.unique(segments):
            sel = np.asarray(segments) == k
            uc[sel] = ctrl[k].control(errors[:, sel].T, sched[sel])
    else:
        uc = ctrl.control(errors.T, sched)
    return feedforward(errors, refd, uc.T, params)


def outside_box(errors: np.ndarray, box: dict, fixed: dict) -> dict:
    """Largest |error| of every automatic box dimension the trajectory left."""
    out = {}
    for key, i in ERROR_INDEX.items():
        lo, hi = box[key]
        if key not in fixed and (errors[i].min() < lo or errors[i].max() > hi):
            out[key] = float(np.max(np.abs(errors[i])))
    return out


def mission_verdict(proof, stayed_in_box: bool, saturated_s) -> tuple[str, str]:
    """What the guarantee covers on this run, and why (`proof`: a MissionGuarantee)."""
    sat = [f"{name} saturated {s:.3g} s" for name, s in zip(('Fu', 'Fr'), saturated_s,
                                                            strict=True) if s > 0]
    if sat:
        return 'guarantee lost', "; ".join(sat) + " (the design assumes unsaturated thrust)"
    if not stayed_in_box:
        return 'guarantee lost', "the tracking error left the validity box of the TS model"
    if proof.holds:
        return 'certified a priori', proof.reason
    return ('certified a posteriori', "the trajectory stayed in the validity box, no "
            f"saturation (not proven before the simulation: {proof.reason})")


def weight_matrix(value) -> np.ndarray:
    """A weight from the mission file: a matrix, or the diagonal of one."""
    M = np.asarray(value, dtype=float)
    return np.diag(M) if M.ndim == 1 else M
