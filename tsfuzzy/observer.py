# observer.py - fuzzy observers and observer-based output feedback
"""Fuzzy observers and observer-based PDC output feedback.

For a TS model with outputs ``y = sum_k w_k(z) C_k x`` whose premises ``z``
are *measured* (functions of measured states and scheduling signals), the
fuzzy observer of Tanaka & Wang (2001, ch. 3)

    xhat' = sum_k w_k(z) (A_k xhat + B_k u + L_k (y - yhat)),
    yhat  = sum_k w_k(z) C_k xhat

has the error dynamics ``e' = sum_km w_k w_m (A_k - L_k C_m) e``: the PDC
problem of the *dual* model ``(A_k', C_k')`` with gains ``F_k = L_k'``.
:func:`observer` solves that problem with :func:`tsfuzzy.pdc`, with the
criteria given (:class:`~tsfuzzy.Stability`, :class:`~tsfuzzy.DecayRate`,
:class:`~tsfuzzy.PoleRegion`: the error decays at the rate, and its
closed-loop eigenvalues lie in the region), and certifies it the same way:
with ``X`` of the dual, ``V(e) = e' X^-1 e`` decreases at the certified
rate.  With measured premises the separation principle holds
(Tanaka & Wang, Thm. 3.3): a certified PDC controller and a certified
observer give a stable closed loop, which :func:`output_feedback` builds.

"""

from __future__ import annotations

from dataclasses import dataclass, field

import control
import numpy as np

from ._doc import PENDULUM_EXAMPLE, insert_at_examples
from .criteria import Criterion, DecayRate, PoleRegion, Stability
from .synthesis import pdc
from .tsmodel import TSSystem

__all__ = ['FuzzyObserver', 'observer', 'output_feedback']


@insert_at_examples(PENDULUM_EXAMPLE, before=False)
@dataclass(frozen=True)
class FuzzyObserver:
    """A certified fuzzy observer (see :func:`observer`).

    Attributes
    ----------
    ts : TSSystem
        The plant model.
    C : ndarray, shape (r, p, n)
        Output matrices (one per rule; equal for a constant C).
    gains : ndarray, shape (r, n, p)
        Observer gains ``L_k``.
    P : ndarray, shape (n, n)
        Lyapunov matrix of the estimation error, ``V(e) = e' P e``.
    alpha : float
        Certified decay rate of ``V`` (0 for stability alone).
    certificate : Certificate
        The numeric re-check of the dual LMIs.
    measured : tuple of int
        Indices of the measured states (``y`` rows that select them).
    dual : PDCController
        The dual design (its gains are ``L_k'``).

    Examples
    --------
    >>> obs = tsfuzzy.observer(ts, [[1.0, 0.0]], tsfuzzy.DecayRate(1.0))
    >>> xhat_dot = obs.update(np.zeros(2), np.zeros(1), np.array([0.1]))
    >>> obs.measured, xhat_dot.shape
    ((0,), (2,))
    """

    ts: TSSystem
    C: np.ndarray
    gains: np.ndarray
    P: np.ndarray
    alpha: float
    certificate: object
    measured: tuple
    dual: object = field(repr=False)

    def premise_point(self, xhat, y) -> np.ndarray:
        """The state used for the memberships: ``xhat`` with the measured entries from ``y``."""
        x = np.array(xhat, dtype=float)
        for row, i in enumerate(self.measured):
            if i is not None:
                x[..., i] = np.asarray(y, dtype=float)[..., row]
        return x

    def update(self, xhat, u, y, s=None) -> np.ndarray:
        """``xhat'`` (or ``xhat[k+1]``) at one point."""
        w = self.ts.weights(self.premise_point(xhat, y), s)
        A = np.tensordot(w, self.ts.A, 1)
        B = np.tensordot(w, self.ts.B, 1)
        C = np.tensordot(w, self.C, 1)
        L = np.tensordot(w, self.gains, 1)
        return A @ xhat + B @ u + L @ (y - C @ xhat)

    def iosys(self, name: str | None = None) -> control.NonlinearIOSystem:
        """The observer as a :class:`control.NonlinearIOSystem`: inputs ``u``, ``y``
        and the scheduling signals; states and outputs the estimate ``xhat``."""
        ts = self.ts
        m, p = ts.B.shape[2], self.C.shape[1]

        def upd(t, x, v, params):
            return self.update(x, v[:m], v[m:m + p], v[m + p:] if ts.scheduling else None)

        states = [f"{s}_hat" for s in ts.states]
        return control.nlsys(
            upd, lambda t, x, v, params: x, name=name or f"{ts.name}_observer", states=states,
            inputs=[str(s) for s in ts.inputs] + _measurement_names(ts, self.measured)
            + [str(s) for s in ts.scheduling], outputs=states, dt=ts.dt)

    def __repr__(self) -> str:
        cert = "certified" if self.certificate.passed else "CERTIFICATE FAILED"
        return (f"<FuzzyObserver {self.ts.name}: {self.gains.shape[0]} rules, "
                f"{self.C.shape[1]} outputs, alpha={self.alpha:g}, {cert}>")


@insert_at_examples(PENDULUM_EXAMPLE, before=False)
def observer(ts: TSSystem, C, *criteria: Criterion, relaxation: str = "auto",
             **pdc_kw) -> FuzzyObserver:
    """Design a certified fuzzy observer for ``y = C x`` (C constant or per rule).

    Parameters
    ----------
    ts : TSSystem
        The plant; its premises must be measured: functions of scheduling
        signals and of states that ``C`` measures (a row of C equal to a
        unit vector).
    C : array_like, shape (p, n) or (r, p, n)
        Output matrix.
    *criteria : Criterion
        :class:`~tsfuzzy.Stability` (default), :class:`~tsfuzzy.DecayRate`,
        :class:`~tsfuzzy.PoleRegion`, applied to the estimation error.
    relaxation : str
        As for :func:`tsfuzzy.pdc` (``"auto"``: ``single`` for a common C).
    **pdc_kw
        Passed to :func:`tsfuzzy.pdc` (solver, backoff, ...).

    Returns
    -------
    FuzzyObserver

    Raises
    ------
    ValueError
        If a premise depends on a state that is not measured, or C has the
        wrong shape.
    tsfuzzy.InfeasibleError
        If the observer LMIs are infeasible (proven, as for :func:`pdc`).

    Examples
    --------
    >>> obs = tsfuzzy.observer(ts, [[1.0, 0.0]], tsfuzzy.DecayRate(1.0))
    >>> obs.certificate.passed, obs.gains.shape
    (True, (2, 2, 1))

    """
    r, n = ts.A.shape[0], ts.A.shape[1]
    C = np.asarray(C, dtype=float)
    if C.ndim == 2:
        C = np.broadcast_to(C, (r,) + C.shape).copy()
    if C.ndim != 3 or C.shape[0] != r or C.shape[2] != n or not np.all(np.isfinite(C)):
        raise ValueError(f"observer: C must have shape (p, {n}) or ({r}, p, {n}) and be "
                         f"finite, got {np.shape(C)}")
    measured = _measured_states(C)
    known = {str(s) for s in ts.scheduling} | {str(ts.states[i]) for i in measured
                                               if i is not None}
    for z in ts.premises:
        hidden = sorted(str(s) for s in z.symbols if str(s) not in known)
        if hidden:
            raise ValueError(
                f"observer: premise {z.name} depends on {hidden}, which {C.shape[1]} output(s) "
                "do not measure (no row of C selects them): the observer could not evaluate "
                "its memberships; measure them or use premises of measured signals")
    if ts.user_weights:
        raise ValueError("observer: a model with weights= memberships cannot be checked for "
                         "measured premises; build it from premises")
    for c in criteria:
        if not isinstance(c, (Stability, DecayRate, PoleRegion)):
            raise ValueError(f"observer: {c!r} has no meaning for the estimation error; use "
                             "Stability, DecayRate or PoleRegion")
    dual = TSSystem.from_vertices(np.transpose(ts.A, (0, 2, 1)), np.transpose(C, (0, 2, 1)),
                                  ts.premises, states=ts.states,
                                  inputs=[f"y{i}" for i in range(C.shape[1])],
                                  scheduling=ts.scheduling, name=f"{ts.name}_dual",
                                  overlap=ts.overlap, dt=ts.dt)
    ctrl = pdc(dual, *(criteria or (Stability(),)), relaxation=relaxation, **pdc_kw)
    return FuzzyObserver(ts=ts, C=C, gains=np.transpose(ctrl.gains, (0, 2, 1)).copy(),
                         P=np.linalg.inv(ctrl.P), alpha=ctrl.alpha,
                         certificate=ctrl.certificate, measured=tuple(measured), dual=ctrl)


@insert_at_examples(PENDULUM_EXAMPLE, before=False)
def output_feedback(ts: TSSystem, ctrl, obs: FuzzyObserver, name: str | None = None
                    ) -> control.NonlinearIOSystem:
    """The observer-based PDC controller as one dynamic python-control system.

    ``xhat' = sum_k w_k (A_k xhat + B_k u + L_k (y - C_k xhat))`` and
    ``u = -sum_k w_k F_k xhat``, the memberships from the measured signals.
    Inputs ``y`` (and the scheduling signals); outputs ``u``; states
    ``xhat``.  With measured premises the separation principle makes the
    closed loop with the plant stable (:mod:`tsfuzzy.observer`).

    Parameters
    ----------
    ts : TSSystem
        The plant model.
    ctrl : PDCController
        A PDC controller designed for `ts`.
    obs : FuzzyObserver
        An observer designed for `ts` (:func:`observer`).
    name : str, optional
        Name of the system.

    Returns
    -------
    control.NonlinearIOSystem

    Examples
    --------
    >>> ctrl = tsfuzzy.pdc(ts, tsfuzzy.DecayRate(0.5))
    >>> obs = tsfuzzy.observer(ts, [[1.0, 0.0]], tsfuzzy.DecayRate(2.0))
    >>> K = tsfuzzy.output_feedback(ts, ctrl, obs)
    >>> K.ninputs, K.noutputs, K.nstates
    (1, 1, 2)

    """
    r, n, m = ts.B.shape
    if ctrl.law.name != 'pdc':
        raise ValueError(f"output_feedback: the controller's law is {ctrl.law.name!r}; the "
                         "observer-based loop is built for PDC gains (a quadratic design)")
    if ctrl.gains.shape != (r, m, n) or obs.gains.shape[:2] != (r, n):
        raise ValueError(f"output_feedback: the controller gains {ctrl.gains.shape} and the "
                         f"observer gains {obs.gains.shape} must be designed for this model "
                         f"({r} rules, {n} states, {m} inputs)")
    p, sched = obs.C.shape[1], bool(ts.scheduling)

    def upd(t, x, v, params):
        y, s = v[:p], (v[p:] if sched else None)
        return obs.update(x, _feedback(ctrl, obs, x, y, s), y, s)

    def out(t, x, v, params):
        return _feedback(ctrl, obs, x, v[:p], v[p:] if sched else None)

    return control.nlsys(
        upd, out, name=name or f"{ts.name}_output_feedback",
        states=[f"{s}_hat" for s in ts.states],
        inputs=_measurement_names(ts, obs.measured) + [str(s) for s in ts.scheduling],
        outputs=[str(s) for s in ts.inputs], dt=ts.dt)


def _feedback(ctrl, obs: FuzzyObserver, xhat, y, s) -> np.ndarray:
    """``u = -sum_k w_k(z) F_k xhat`` with the memberships of the measured signals."""
    w = ctrl.ts.weights(obs.premise_point(xhat, y), s)
    return -np.tensordot(w, ctrl.gains, 1) @ xhat


def _measurement_names(ts, measured) -> list[str]:
    """The measurement inputs named after the states they measure (``y<i>`` for rows that
    combine states), so that python-control connects them to the plant's outputs."""
    return [str(ts.states[i]) if i is not None else f"y{row}"
            for row, i in enumerate(measured)]


def _measured_states(C: np.ndarray) -> list:
    """For each output row, the state it measures (a unit row, equal in every rule) or None."""
    out = []
    for row in C[0]:
        nz = np.flatnonzero(row)
        unit = nz.size == 1 and row[nz[0]] == 1.0 and np.all(C[:, len(out)] == row)
        out.append(int(nz[0]) if unit else None)
    return out
