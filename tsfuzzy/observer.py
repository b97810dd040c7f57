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

Premises of unmeasured states are evaluated at the estimate, and the
error obeys ``e' = sum_k w_k(xhat) (A_k - L_k C) e + omega`` with the
membership mismatch ``omega = sum_k (w_k(x) - w_k(xhat)) (A_k x + B_k u)``.
Where ``|omega| <= gamma |e|`` (a Lipschitz bound, :func:`mismatch_bound`
computes one on a region of states and inputs), the observer of Ichalal,
Marx, Ragot & Maquin (IET CTA 4(5), 2010) adds to every dual pair block
``gamma^2 delta I`` and the Schur column ``(X, delta I)``, ``delta > 0`` a
variable: ``He(P (A_k - L_k C)) + 2 alpha P + P P / delta + gamma^2 delta I
< 0`` with ``P = X``, so ``V(e) = e' P e`` decays at the rate ``alpha``
for every mismatch within the bound, while ``x``, ``xhat`` and ``u`` stay
in the region.  The separation principle is then lost: the loop of
:func:`output_feedback` is built, but only the observer is certified.

"""

from __future__ import annotations

from dataclasses import dataclass, field

import control
import numpy as np
import sympy as sp

from ._doc import PENDULUM_EXAMPLE, insert_at_examples
from .criteria import Criterion, DecayRate, PoleRegion, Stability
from .premise import expression_range
from .synthesis import pdc
from .tsmodel import TSSystem

__all__ = ['FuzzyObserver', 'observer', 'output_feedback', 'mismatch_bound']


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
    mismatch : float
        The Lipschitz bound ``gamma`` of the membership mismatch the design
        covers (0 when every premise is measured).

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
    mismatch: float = 0.0

    def error_bound(self, e0, t) -> np.ndarray:
        """Certified bound on ``|e(t)|`` from ``e(0) = e0``: ``sqrt(e0' P e0 / lambda_min(P))
        exp(-alpha t)`` (while the plant, the estimate and the input stay where the design
        holds).

        Parameters
        ----------
        e0 : array_like, shape (n,)
            Initial estimation error.
        t : float or array_like
            Times.

        Returns
        -------
        ndarray
            The bound at every time.

        Examples
        --------
        >>> import numpy as np, sympy as sp, tsfuzzy
        >>> x1, x2 = sp.symbols('x1 x2')
        >>> A = sp.Matrix([[0, 1], [9.81 * sp.sin(x1) / x1, -0.5]])
        >>> ts = tsfuzzy.tssys(A, sp.Matrix([[0], [1]]), [x1, x2], ['u'], {x1: (-1, 1)})
        >>> obs = tsfuzzy.observer(ts, [[1.0, 0.0]], tsfuzzy.DecayRate(1.0))
        >>> b = obs.error_bound([0.1, 0.0], [0.0, 1.0])
        >>> bool(b[0] >= 0.1 and np.isclose(b[1], b[0] * np.exp(-1.0)))
        True
        """
        e0 = np.asarray(e0, dtype=float)
        lam = float(np.linalg.eigvalsh(self.P)[0])
        return np.sqrt(e0 @ self.P @ e0 / lam) * np.exp(-self.alpha * np.asarray(t, float))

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
        gap = f", mismatch<={self.mismatch:.4g}|e|" if self.mismatch else ""
        return (f"<FuzzyObserver {self.ts.name}: {self.gains.shape[0]} rules, "
                f"{self.C.shape[1]} outputs, alpha={self.alpha:g}{gap}, {cert}>")


@insert_at_examples(PENDULUM_EXAMPLE, before=False)
def observer(ts: TSSystem, C, *criteria: Criterion, relaxation: str = "auto",
             mismatch: float | None = None, region: dict | None = None,
             **pdc_kw) -> FuzzyObserver:
    """Design a certified fuzzy observer for ``y = C x`` (C constant or per rule).

    Parameters
    ----------
    ts : TSSystem
        The plant.  Premises of states that ``C`` does not measure (no row
        of C equal to a unit vector selects them) need `mismatch` or
        `region`; premises of uncertain parameters are refused.
    C : array_like, shape (p, n) or (r, p, n)
        Output matrix (constant when a premise is unmeasured).
    *criteria : Criterion
        :class:`~tsfuzzy.Stability` (default), :class:`~tsfuzzy.DecayRate`,
        :class:`~tsfuzzy.PoleRegion` (measured premises only), applied to
        the estimation error.
    relaxation : str
        As for :func:`tsfuzzy.pdc` (``"auto"``: ``single`` for a common C).
    mismatch : float, optional
        ``gamma`` with ``|omega| <= gamma |e|`` for the membership mismatch
        ``omega`` of unmeasured premises (see :mod:`tsfuzzy.observer`).
    region : dict, optional
        ``{state or input name: (lo, hi)}`` bounding every state (and the
        inputs whose B depends on an unmeasured premise): `mismatch` is then
        computed by :func:`mismatch_bound`, and the guarantee holds while
        the plant, the estimate and the input stay in it.
    **pdc_kw
        Passed to :func:`tsfuzzy.pdc` (solver, backoff, ...).

    Returns
    -------
    FuzzyObserver

    Raises
    ------
    ValueError
        If a premise depends on a state that is not measured and neither
        `mismatch` nor `region` is given, on an uncertain parameter, or C
        has the wrong shape.
    tsfuzzy.InfeasibleError
        If the observer LMIs are infeasible (proven, as for :func:`pdc`).

    Examples
    --------
    >>> obs = tsfuzzy.observer(ts, [[1.0, 0.0]], tsfuzzy.DecayRate(1.0))
    >>> obs.certificate.passed, obs.gains.shape
    (True, (2, 2, 1))

    Measuring only the velocity: the premise sin(x1)/x1 is evaluated at the
    estimate, and the mismatch bounded on a region of the states.

    >>> obs2 = tsfuzzy.observer(ts, [[0.0, 1.0]], tsfuzzy.DecayRate(0.2),
    ...                         region={'x1': (-1, 1), 'x2': (-2, 2)})
    >>> obs2.certificate.passed, round(obs2.mismatch, 3)
    (True, 2.954)

    """
    r, n = ts.A.shape[0], ts.A.shape[1]
    C = np.asarray(C, dtype=float)
    if C.ndim == 2:
        C = np.broadcast_to(C, (r,) + C.shape).copy()
    if C.ndim != 3 or C.shape[0] != r or C.shape[2] != n or not np.all(np.isfinite(C)):
        raise ValueError(f"observer: C must have shape (p, {n}) or ({r}, p, {n}) and be "
                         f"finite, got {np.shape(C)}")
    if ts.user_weights:
        raise ValueError("observer: a model with weights= memberships cannot be checked for "
                         "measured premises; build it from premises")
    measured = _measured_states(C)
    hidden = _hidden_premises(ts, measured)
    for c in criteria:
        if not isinstance(c, (Stability, DecayRate, PoleRegion)):
            raise ValueError(f"observer: {c!r} has no meaning for the estimation error; use "
                             "Stability, DecayRate or PoleRegion")
    extra = []
    if hidden:
        if mismatch is None and region is None:
            z, states = hidden[0]
            raise ValueError(
                f"observer: premise {z.name} depends on {states}, which {C.shape[1]} output(s) "
                "do not measure (no row of C selects them): give region={state: (lo, hi)} "
                "(or mismatch=gamma, a Lipschitz bound of the membership mismatch) to design "
                "with the premise evaluated at the estimate, or measure them")
        if not np.allclose(C, C[:1]):
            raise ValueError("observer: with unmeasured premises C must be constant (the "
                             "output's memberships would be unknown)")
        if any(isinstance(c, PoleRegion) for c in criteria):
            raise ValueError("observer: PoleRegion places the eigenvalues of the linear part "
                             "only, not those of the error with the membership mismatch; use "
                             "DecayRate")
        gamma = mismatch_bound(ts, C[0], region) if mismatch is None else float(mismatch)
        if not np.isfinite(gamma) or gamma < 0:
            raise ValueError(f"observer: mismatch must be a finite bound >= 0, got {gamma}")
        extra = [_Mismatch(gamma)]
    dual = TSSystem.from_vertices(np.transpose(ts.A, (0, 2, 1)), np.transpose(C, (0, 2, 1)),
                                  ts.premises, states=ts.states,
                                  inputs=[f"y{i}" for i in range(C.shape[1])],
                                  scheduling=ts.scheduling, name=f"{ts.name}_dual",
                                  overlap=ts.overlap, dt=ts.dt)
    ctrl = pdc(dual, *(criteria or (Stability(),)), *extra, relaxation=relaxation, **pdc_kw)
    return FuzzyObserver(ts=ts, C=C, gains=np.transpose(ctrl.gains, (0, 2, 1)).copy(),
                         P=np.linalg.inv(ctrl.P), alpha=ctrl.alpha,
                         certificate=ctrl.certificate, measured=tuple(measured), dual=ctrl,
                         mismatch=extra[0].gamma if extra else 0.0)


@insert_at_examples(PENDULUM_EXAMPLE, before=False)
def mismatch_bound(ts: TSSystem, C, region: dict) -> float:
    """A Lipschitz bound ``gamma`` of the membership mismatch of a fuzzy observer.

    ``omega = sum_k (w_k(x) - w_k(xhat)) (A_k x + B_k u)``, the memberships at
    ``xhat`` taken with the measured states from ``y = C x``.  The blended
    matrices are multi-affine in the premises, so, changing one premise at a
    time, ``|omega| <= sum_p |z_p(x) - z_p(xhat)| max_v |D_pv (x, u)|`` with
    ``D_pv`` the difference of the vertex matrices at the two ends of premise
    ``p`` over its width, at every vertex ``v`` of the other premises; and
    ``|z_p(x) - z_p(xhat)| <= G_p |e|`` with ``G_p`` the largest gradient of
    the premise in the unmeasured states over the (convex) region
    (:func:`tsfuzzy.expression_range` of its partial derivatives).  The
    largest ``|D_pv (x, u)|`` over the region is taken at its corners.

    Parameters
    ----------
    ts : TSSystem
    C : array_like, shape (p, n)
        Output matrix.
    region : dict
        ``{name: (lo, hi)}`` for every state, and every input whose column
        of B depends on a premise of unmeasured states.

    Returns
    -------
    float
        ``gamma``: ``|omega| <= gamma |x - xhat|`` for ``x``, ``xhat`` and
        ``u`` in the region.

    Examples
    --------
    >>> round(tsfuzzy.mismatch_bound(ts, [[0.0, 1.0]], {'x1': (-1, 1), 'x2': (-2, 2)}), 3)
    2.954

    """
    C = np.atleast_2d(np.asarray(C, dtype=float))
    measured = _measured_states(C[None])
    hidden = {str(z.expr): z for z, _ in _hidden_premises(ts, measured)}
    if not hidden:
        return 0.0
    known = {i for i in measured if i is not None}
    names = [str(s) for s in ts.states] + [str(u) for u in ts.inputs]
    q = len(ts.premises)
    box = {sym: tuple(map(float, region[str(sym)])) for sym in ts.states + ts.inputs
           if str(sym) in region}
    box.update({sym: rng for sym, rng in (ts.domain or {}).items() if sym in ts.scheduling})
    corners, gamma = {}, 0.0
    for p, z in enumerate(ts.premises):
        if str(z.expr) not in hidden:
            continue
        bits = (np.arange(ts.nrules) >> (q - 1 - p)) & 1
        D = (np.concatenate([ts.A, ts.B], axis=2)[bits == 1]
             - np.concatenate([ts.A, ts.B], axis=2)[bits == 0]) / (z.bounds[1] - z.bounds[0])
        cols = np.flatnonzero(np.any(np.abs(D) > 0, axis=(0, 1)))
        missing = [names[j] for j in cols if names[j] not in region]
        if missing:
            raise ValueError(f"mismatch_bound: region must bound {missing}: the vertex "
                             f"matrices of premise {z.name} act on them")
        key = tuple(cols)
        if key not in corners:
            ranges = [tuple(map(float, region[names[j]])) for j in cols]
            corners[key] = np.array(np.meshgrid(*ranges, indexing='ij')).reshape(len(cols), -1)
        reach = max(float(np.max(np.linalg.norm(Dv[:, cols] @ corners[key], axis=0)))
                    for Dv in D)
        grad = 0.0
        for j, sym in enumerate(ts.states):
            if j in known or sym not in z.expr.free_symbols:
                continue
            lo, hi = expression_range(sp.diff(z.expr, sym), box, name=f"d({z.name})/d{sym}")
            grad += max(abs(lo), abs(hi)) ** 2
        gamma += np.sqrt(grad) * reach
    return float(gamma)


class _Mismatch(Criterion):
    """The membership mismatch of an observer in the dual design: the pair term
    ``gamma^2 delta I`` and the Schur column ``(X, delta I)`` (see :mod:`tsfuzzy.observer`)."""

    homogeneous = True

    def __init__(self, gamma: float) -> None:
        self.gamma = float(gamma)

    def setup(self, lmi, ts, v):
        v.extra[(id(self), 'delta')] = lmi.scalar()

    def _dI(self, v, n: int):
        d, e = self._var(v, 'delta'), np.eye(n)
        return sum((e[:, [i]] @ d @ e[[i]] for i in range(n)), np.zeros((n, n)))

    def pair_terms(self, ts, v, k, m):
        return [self.gamma ** 2 * self._dI(v, ts.A.shape[1])]

    def pair_columns(self, ts, v, k, m):
        return [(v.X, self._dI(v, ts.A.shape[1]))]

    def constraints(self, ts, v):
        return [("delta >= 0", self._dI(v, 1))]

    def transformed(self, L):
        return None

    def certified_values(self, P):
        X = np.linalg.inv(P)
        return {(id(self), 'delta'): np.array([[float(np.linalg.norm(X, 2))
                                                / max(self.gamma, 1e-12)]])}

    def __repr__(self) -> str:
        return f"MembershipMismatch(gamma={self.gamma:g})"


@insert_at_examples(PENDULUM_EXAMPLE, before=False)
def output_feedback(ts: TSSystem, ctrl, obs: FuzzyObserver, name: str | None = None
                    ) -> control.NonlinearIOSystem:
    """The observer-based PDC controller as one dynamic python-control system.

    ``xhat' = sum_k w_k (A_k xhat + B_k u + L_k (y - C_k xhat))`` and
    ``u = -sum_k w_k F_k xhat``, the memberships from the measured signals.
    Inputs ``y`` (and the scheduling signals); outputs ``u``; states
    ``xhat``.  With measured premises the separation principle makes the
    closed loop with the plant stable (:mod:`tsfuzzy.observer`).  With an
    observer of unmeasured premises (``obs.mismatch > 0``) the memberships
    of both are taken at the estimate; the observer's error bound holds
    while the loop stays in its region, but the loop itself is not
    certified (the separation principle does not hold).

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


def _hidden_premises(ts, measured) -> list:
    """``(premise, [states])`` of the premises that depend on states no output measures;
    premises of uncertain parameters are refused."""
    known = {str(s) for s in ts.scheduling} | {str(ts.states[i]) for i in measured
                                               if i is not None}
    out = []
    for z, ok in zip(ts.premises, ts.measured, strict=True):
        if not ok:
            raise ValueError(f"observer: premise {z.name} depends on the uncertain "
                             f"parameter(s) {sorted(map(str, set(z.symbols) & set(ts.uncertain)))}"
                             ": observers of uncertain models are not supported")
        hidden = sorted(str(s) for s in z.symbols if str(s) not in known)
        if hidden:
            out.append((z, hidden))
    return out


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
