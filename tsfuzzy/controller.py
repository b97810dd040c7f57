# controller.py - parallel distributed compensation controllers
"""PDC state-feedback controllers ``u = -sum_k w_k(z) F_k x`` and their I/O systems."""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from types import MappingProxyType

import control
import numpy as np

from ._doc import TWO_RULE_EXAMPLE, insert_at_examples
from .certificate import Certificate, certify
from .laws import ControlLaw, pdc_law
from .lyapunov import LyapunovFamily, quadratic
from .relaxations import RELAXATIONS

__all__ = ['PDCController', 'create_pdc_iosystem']


@dataclass(frozen=True)
@insert_at_examples(TWO_RULE_EXAMPLE, before=False)
class PDCController:
    """A certified PDC controller, as returned by :func:`tsfuzzy.pdc`.

    The controller is immutable: its fields cannot be reassigned and its
    arrays are read-only, so the certificate cannot go stale;
    :meth:`certify` re-checks it from these public fields alone.

    Attributes
    ----------
    ts : TSSystem
        The model it was designed for (its weights schedule the gains).
    gains : ndarray, shape (ngains, m, n)
        Rule gains ``F_i``, one per measured rule of the model (every rule
        when all premises are measured); the control law is ``u = -sum_i
        h_i F_i x`` with ``h`` the measured rules' weights
        (:meth:`TSSystem.measured_weights`), so it needs no uncertain
        parameter.
    P : ndarray, shape (n, n)
        Lyapunov matrix, ``V(x) = x' P x``.
    X : ndarray, shape (n, n)
        ``P^-1`` as returned by the solver.
    eta : float or None
        Certified cost bound at the returned point (``max x0' P x0`` over
        the cost's initial states, or ``trace(P)`` for the unit-ball form);
        None without a cost criterion.  It is within the back-off of the
        solver's optimum (``solver_stats['eta_solver']``).
    alpha : float
        Certified decay rate of ``V`` (0 without a DecayRate criterion).
    relaxation : str
        The relaxation used.
    spectral_radius : float
        Largest ``|eig(A_k - B_k F_k)|``: large values warn of a stiff,
        high-gain design.
    solver_stats : dict
        Setup and solve times (``backoff_time`` among them), iterations,
        solver name, problem size, ``eta_solver``, ``status``
        ('certified', or 'certified_feasible_point' when only a phase-I
        point was found), ``path`` (how the returned point was reached:
        'one solve' — the IPM's early stop or a homogeneous design —,
        'back-off', 'blend', or the status), and every solve in ``stages``
        (the IPM's with ``stop``: 'tol', 'gap', 'stall', 'diverging',
        'error' or 'limit').
    certificate : Certificate or None
        Independent numeric re-check of every LMI (None if ``verify=False``).
    criteria : tuple
        The criteria of the design.
    variables : tuple of mappings
        The criteria's own variables at the solution (e.g. ``{'eta': ...}``
        for a cost), one read-only mapping per criterion, in order.
    formulation : str
        'general' or 'eliminated' (see :func:`tsfuzzy.pdc`).
    relaxation_function : callable
        The relaxation itself (for re-certification).
    family : LyapunovFamily
        The Lyapunov family of the certificate (:mod:`tsfuzzy.lyapunov`).
    law : ControlLaw
        The control law (:mod:`tsfuzzy.laws`): PDC, or with a
        :class:`~tsfuzzy.FuzzyLyapunov` family the non-PDC law ``u = -F(w)
        X(w)^-1 x`` (then ``gains`` holds the ``F_k``, ``X`` the ``X_k`` and
        ``P`` their inverses, each of shape ``(r, n, n)``, and
        ``V = x' X(w)^-1 x``).
    lyapunov_variables : mapping
        The family's own variables at the solution (the slack ``R`` of a
        fuzzy Lyapunov design), read-only.

    Notes
    -----
    The guarantee (stability, decay rate, cost bound) holds for trajectories
    that stay inside the validity box of the TS model, where the model is
    exact (see :meth:`TSSystem.check_exact`), and for every value of its
    uncertain parameters in their ranges (``ts.uncertain``).

    Examples
    --------
    >>> ctrl = tsfuzzy.pdc(ts, tsfuzzy.DecayRate(0.2))
    >>> ctrl.gains.shape, ctrl.control([0.1, 0.0]).shape
    ((2, 1, 2), (1,))

    """

    ts: object
    gains: np.ndarray
    P: np.ndarray
    X: np.ndarray
    eta: float | None
    alpha: float
    relaxation: str
    spectral_radius: float
    solver_stats: dict
    certificate: object
    criteria: tuple = field(default_factory=tuple)
    variables: tuple = field(default_factory=tuple)
    formulation: str = 'general'
    relaxation_function: Callable | None = None
    family: LyapunovFamily = quadratic
    law: ControlLaw = pdc_law
    lyapunov_variables: Mapping = field(default_factory=dict)

    def __post_init__(self) -> None:
        for name in ('gains', 'P', 'X'):
            object.__setattr__(self, name, _readonly(getattr(self, name)))
        object.__setattr__(self, 'lyapunov_variables', MappingProxyType(
            {k: _readonly(v) for k, v in dict(self.lyapunov_variables).items()}))
        if self.relaxation_function is None:
            object.__setattr__(self, 'relaxation_function', RELAXATIONS[self.relaxation])
        if not self.variables:
            object.__setattr__(self, 'variables', tuple({} for _ in self.criteria))

    def __getstate__(self) -> dict:
        # read-only views do not pickle: plain dicts, made read-only again on loading
        state = dict(self.__dict__)
        state['variables'] = tuple(dict(v) for v in self.variables)
        state['lyapunov_variables'] = dict(self.lyapunov_variables)
        return state

    def __setstate__(self, state: dict) -> None:
        state = dict(state, variables=tuple(MappingProxyType(v) for v in state['variables']))
        for key, val in state.items():
            object.__setattr__(self, key, val)
        self.__post_init__()

    def certify(self) -> Certificate:
        """Re-check every LMI and the cost bound from the public fields (a new Certificate).

        Examples
        --------
        >>> import numpy as np, tsfuzzy
        >>> A = np.array([[[2.0, -10], [1, 0]], [[-1.0, -10], [1, 0]]])
        >>> ts = tsfuzzy.TSSystem.from_vertices(A, np.array([[1.0], [0]]),
        ...                                     [tsfuzzy.Premise('x0', bounds=(-1, 1))])
        >>> ctrl = tsfuzzy.pdc(ts, tsfuzzy.DecayRate(0.2))
        >>> ctrl.certify().passed
        True
        """
        return certify(self)

    def control(self, x, s=None) -> np.ndarray:
        """Control ``u = -sum_k w_k(z) F_k x`` at one point or N points.

        Parameters
        ----------
        x : array_like, shape (n,) or (N, n)
            States.
        s : array_like, shape (ns,) or (N, ns), optional
            Scheduling signals (if the model has any).

        Returns
        -------
        ndarray, shape (m,) or (N, m)

        """
        x = np.asarray(x, dtype=float)
        _check_finite(x, self.ts.states, "state")
        if s is not None:
            _check_finite(np.asarray(s, dtype=float), self.ts.scheduling, "scheduling signal")
        w = self.ts.measured_weights(x, s)
        if x.ndim == 1 and self.law is pdc_law:      # the common case, without einsum
            r, m, n = self.gains.shape
            return -(w @ self.gains.reshape(r, m * n)).reshape(m, n) @ x
        u = self.law.control(self.gains, self.X, np.atleast_2d(w), np.atleast_2d(x))
        return u[0] if x.ndim == 1 else u

    @property
    def gamma(self) -> float | None:
        """The certified L2 gain of an :class:`~tsfuzzy.HInfinity` criterion (None
        without one): the enforced level, or ``sqrt(g)`` of the minimised one."""
        for crit, values in zip(self.criteria, self.variables, strict=False):
            if hasattr(crit, 'gain_bound'):
                return crit.gain_bound(values)
        return None

    def vertex_closed_loops(self) -> np.ndarray:
        """``A_k - B_k F_k`` of every rule ``k``, shape (rules, n, n): each rule with its own
        gain (with unmeasured premises, the gain of the measured rule it belongs to,
        :attr:`TSSystem.gain_rules`; a non-PDC law's vertex gains).

        Examples
        --------
        >>> import numpy as np, tsfuzzy
        >>> ts = tsfuzzy.TSSystem.from_vertices(np.array([[[1.0]], [[2.0]]]), np.ones((1, 1)),
        ...                                     [tsfuzzy.Premise('x0', bounds=(-1, 1))])
        >>> closed = tsfuzzy.pdc(ts, tsfuzzy.DecayRate(0.5)).vertex_closed_loops()
        >>> closed.shape, bool(np.all(closed[:, 0, 0] < -0.5))
        ((2, 1, 1), True)
        """
        K = self.law.vertex_gains(self.gains, self.X)[self.ts.gain_rules]
        return self.ts.A - self.ts.B @ K

    def lyapunov(self, x, s=None) -> np.ndarray:
        """``V(x)`` at one point or N points (rows): ``x' P x``, or ``x' X(w)^-1 x`` for a
        fuzzy Lyapunov design (the certificate's family)."""
        return self.family.controller_lyapunov(self, x, s)

    def iosys(self, name: str | None = None) -> control.NonlinearIOSystem:
        """The controller as a static :class:`control.NonlinearIOSystem`.

        Inputs are the states then the scheduling signals; outputs are the
        control inputs of the model.  Its time base is the model's (``dt``).
        """
        ts = self.ts
        n = len(ts.states)

        def output(t, x, u, params):
            return self.control(u[:n], u[n:] if len(ts.scheduling) else None)

        return control.nlsys(
            None, output, name=name or f"{ts.name}_pdc",
            inputs=[str(s) for s in ts.states + ts.scheduling],
            outputs=[str(s) for s in ts.inputs], dt=ts.dt)

    def __repr__(self) -> str:
        eta = "" if self.eta is None else f", eta={self.eta:.6g}"
        cert = "uncertified" if self.certificate is None else \
            ("certified" if self.certificate.passed else "CERTIFICATE FAILED")
        family = "" if self.family.name == 'quadratic' else f", lyapunov={self.family!r}"
        return (f"<PDCController {self.ts.name}: {self.gains.shape[0]} rules, "
                f"relaxation={self.relaxation}{family}, alpha={self.alpha:g}{eta}, "
                f"spectral_radius={self.spectral_radius:.4g}, {cert}>")


def create_pdc_iosystem(ts, ctrl: PDCController, name: str | None = None,
                        disturbance: bool = False
                        ) -> tuple[control.NonlinearIOSystem, control.InterconnectedSystem]:
    """Controller and closed loop of a TS system under PDC feedback.

    Like :func:`control.create_statefbk_iosystem`: returns the controller as
    an I/O system and the closed loop, whose inputs are the scheduling
    signals (if any) and whose outputs are the states then the controls.
    With `disturbance`, the closed loop has an input ``w_<u>`` per control
    channel added to the controller's output at the plant input (an input
    disturbance, or an open-loop feed-forward ``u_d``), listed before the
    scheduling signals.

    Parameters
    ----------
    ts : TSSystem
        The plant (usually the model the controller was designed for).
    ctrl : PDCController
        The controller.
    name : str, optional
        Name of the closed loop.
    disturbance : bool
        Add the inputs ``w_<u>`` to the plant input.

    Returns
    -------
    (control.NonlinearIOSystem, control.InterconnectedSystem)

    Examples
    --------
    >>> import numpy as np, sympy as sp, control, tsfuzzy
    >>> x1, x2 = sp.symbols('x1 x2')
    >>> A = sp.Matrix([[0, 1], [9.81 * sp.sin(x1) / x1, -0.5]])
    >>> ts = tsfuzzy.tssys(A, sp.Matrix([[0], [1]]), [x1, x2], ['u'], {x1: (-1, 1)})
    >>> ctrl = tsfuzzy.pdc(ts, tsfuzzy.DecayRate(0.5))
    >>> _, clsys = tsfuzzy.create_pdc_iosystem(ts, ctrl)
    >>> resp = control.input_output_response(clsys, np.linspace(0, 10, 101), 0, [0.5, 0])
    >>> bool(abs(resp.states[0, -1]) < 1e-2)
    True
    >>> _, clw = tsfuzzy.create_pdc_iosystem(ts, ctrl, disturbance=True)
    >>> clw.input_labels
    ['w_u']

    """
    if ctrl.gains.shape[1:] != ts.B.shape[:0:-1]:
        raise ValueError(f"controller gains have shape {ctrl.gains.shape[1:]} but the system "
                         f"needs (m, n) = {ts.B.shape[:0:-1]}")
    ctrl_sys = ctrl.iosys()
    sched = [str(s) for s in ts.scheduling]
    extra = [str(u) for u in ts.inputs] if disturbance else []
    clsys = control.interconnect(
        [ts, ctrl_sys], inplist=[f"{ts.name}.{u}" for u in extra] + sched,
        inputs=[f"w_{u}" for u in extra] + sched,
        outlist=[str(s) for s in ts.states + ts.inputs],
        outputs=[str(s) for s in ts.states + ts.inputs],
        name=name or f"{ts.name}_closed_loop")
    return ctrl_sys, clsys


def _readonly(a) -> np.ndarray:
    arr = np.array(a, dtype=float)
    arr.flags.writeable = False
    return arr


def _check_finite(x: np.ndarray, names, what: str) -> None:
    """Refuse NaN or infinite entries, naming the first culprit."""
    if np.all(np.isfinite(x)):
        return
    bad = np.argwhere(~np.isfinite(np.atleast_2d(x)))[0]
    col = int(bad[-1])
    name = str(names[col]) if col < len(names) else f"#{col}"
    raise ValueError(f"controller: {what} {name} is {np.atleast_2d(x)[tuple(bad)]} (not finite)"
                     + (f" at point {int(bad[0])}" if np.ndim(x) > 1 else ""))
