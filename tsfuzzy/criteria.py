# criteria.py - LMI design criteria for PDC synthesis
"""Design criteria: small objects that contribute LMI blocks.

PDC synthesis works in the variables ``X = P^-1`` and ``Y_k = F_k X``.  For
every rule pair ``(k, m)`` the core block is

    Ups_km = A_k X + X A_k' - B_k Y_m - Y_m' B_k'

and each criterion may add to it (:meth:`Criterion.pair_terms`), append
Schur-complement columns with their negative-definite diagonal
(:meth:`Criterion.pair_columns`), add constraints of its own
(:meth:`Criterion.constraints`) and an objective (:meth:`Criterion.objective`).
The pair block is then

    T_km = [[Ups_km + sum(terms), C_1, C_2, ...],
            [C_1',               -D_1,  0,  ...],
            [C_2',                0,  -D_2, ...]]

and a relaxation (:mod:`tsfuzzy.relaxations`) turns the ``T_km`` into
constraints.  In discrete time (a model with ``dt > 0``), with
``M_km = A_k X - B_k Y_m``, the pair block is

    T_km = [[-X + sum(terms), M_km',  C_1, ...,  0,   ...],
            [M_km,            -X,      0,  ...,  N_1, ...],
            [C_1',             0,    -D_1, ...            ],
            [0,               N_1',          ...,  -G_1, ...]]

(``A_cl' P A_cl - P + ... < 0`` by Schur complements): the columns ``C`` of
:meth:`Criterion.pair_columns` attach to the row of ``x[k]``, those ``N`` of
:meth:`Criterion.pair_columns_next` to the row of ``x[k+1]``.  Criteria are
written with plain operators, so the same code
builds the LMIs (on :class:`~tsfuzzy.lmi.Affine` variables) and evaluates them
numerically for the certificate (on numpy arrays).

"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from .analysis import validity_box
from .conic import symmetric_part
from .laws import ControlLaw, pdc_law
from .lmi import Affine, LMIProblem, bmat
from .search import bisect

__all__ = ['Criterion', 'Stability', 'DecayRate', 'GuaranteedCost', 'LevelCost', 'InputBound',
           'OutputBound', 'RegionContains', 'EllipsoidContains', 'HInfinity',
           'BoundedDisturbance', 'PoleRegion', 'SynthesisVariables']


@dataclass
class SynthesisVariables:
    """The LMI variables (symbolic :class:`~tsfuzzy.lmi.Affine` or numeric arrays).

    Attributes
    ----------
    X : Affine or ndarray, shape (n, n)
        ``P^-1``.
    Y : list of Affine or ndarray, shape (m, n) each
        ``Y_k = F_k X``.
    extra : dict
        Variables of the criteria, keyed by ``(id(criterion), name)``.
    law : ControlLaw
        The control law (default PDC): :meth:`closed_loop` is its product
        ``M_km`` of the closed loop and ``X``.

    Examples
    --------
    >>> v = SynthesisVariables(np.eye(2), [np.zeros((1, 2))])
    >>> v.X.shape, len(v.Y)
    ((2, 2), 1)
    """

    X: object
    Y: list
    extra: dict = field(default_factory=dict)
    law: ControlLaw = pdc_law

    def closed_loop(self, ts, k: int, m: int):
        """``M_km``: rule k of the plant under gain m, times ``X`` (``A_k X - B_k Y_m`` for
        PDC).

        Examples
        --------
        >>> import numpy as np, tsfuzzy
        >>> ts = tsfuzzy.TSSystem.from_vertices(np.array([[[1.0]]]), np.array([[1.0]]), [])
        >>> SynthesisVariables(np.eye(1), [np.array([[3.0]])]).closed_loop(ts, 0, 0).tolist()
        [[-2.0]]
        """
        return self.law.closed_loop(ts, self, k, m)


class Criterion:
    """Base class of LMI design criteria.

    Subclasses override the hooks they need; each hook receives the TS
    system and the :class:`SynthesisVariables`.

    Attributes
    ----------
    homogeneous : bool
        True if the criterion's conditions are invariant under scaling of
        ``(X, Y)`` (pure stability conditions); problems made only of such
        criteria are normalised with ``X >= I``.
    preserves_feasibility : bool
        True if adding the criterion to homogeneous ones never changes
        feasibility (its conditions can always be met by scaling ``X, Y``
        down, as a cost bound can); pdc then decides infeasibility on the
        problem without it.

    Examples
    --------
    A criterion of one's own: keep ``X = P^-1 <= kappa I``.

    >>> import numpy as np, tsfuzzy
    >>> z = tsfuzzy.Premise('x0', bounds=(-1, 1))
    >>> A = np.array([[[2.0, -10], [1, 0]], [[-1.0, -10], [1, 0]]])
    >>> ts = tsfuzzy.TSSystem.from_vertices(A, np.array([[1.0], [0]]), [z])
    >>> class MaxX(tsfuzzy.Criterion):
    ...     def __init__(self, kappa):
    ...         self.kappa = kappa
    ...     def constraints(self, ts, v):
    ...         return [("X <= kappa I", self.kappa * np.eye(v.X.shape[0]) - v.X)]
    >>> ctrl = tsfuzzy.pdc(ts, tsfuzzy.DecayRate(0.2), MaxX(5.0))
    >>> bool(np.linalg.eigvalsh(ctrl.X).max() <= 5.0)
    True

    """

    homogeneous = False
    preserves_feasibility = False
    #: True if, for a common B and the single relaxation, the criterion stays
    #: exact when every Y_k is replaced by one optimal common gain (see pdc).
    eliminable = True

    def check(self, ts) -> None:
        """Validate the criterion against a TS system (shapes); raise ValueError."""

    def setup(self, lmi, ts, v: SynthesisVariables) -> None:
        """Create extra variables with ``lmi`` and store them in ``v.extra``."""

    def pair_terms(self, ts, v: SynthesisVariables, k: int, m: int) -> list:
        """n x n terms added to ``Ups_km``."""
        return []

    def pair_columns(self, ts, v: SynthesisVariables, k: int, m: int) -> list:
        """Schur columns ``(C, D)``: ``C`` is n x p, ``D`` a constant p x p matrix > 0."""
        return []

    def pair_columns_next(self, ts, v: SynthesisVariables, k: int, m: int) -> list:
        """Discrete time only: Schur columns ``(N, G)`` on the row of ``x[k+1]``."""
        return []

    def constraints(self, ts, v: SynthesisVariables) -> list:
        """Own constraints ``(name, M)`` meaning ``M >= 0``."""
        return []

    def pair_lmis(self, ts, v: SynthesisVariables, k: int, m: int) -> list:
        """Further pair blocks ``(name, M_km)`` of their own size: each family must
        satisfy ``sum_km w_k w_m M_km < 0``, and the relaxation turns it into
        constraints exactly as it does the ``T_km`` (see :class:`PoleRegion`)."""
        return []

    def objective(self, v: SynthesisVariables):
        """A 1 x 1 expression to minimise, or None."""
        return None

    def transformed(self, L: np.ndarray) -> Criterion | None:
        """The same criterion in the state coordinates ``x = L x~``.

        pdc solves every design in coordinates where the Lyapunov matrix of
        a Riccati surrogate is the identity, then maps the solution back
        (``P = L^-T P~ L^-1``, ``F = F~ L^-1``) and certifies it in the
        user's coordinates.  A criterion that cannot be expressed
        in the new coordinates returns None (the default) and the design is
        then solved in the user's coordinates.  The criterion's own
        variables must keep their values (keys follow the new object).
        """
        return self if self.homogeneous else None

    def surrogate_weights(self) -> tuple | None:
        """``(Q, R)`` for the Riccati surrogate that sets pdc's state coordinates (the
        first criterion giving them is used; identities without one; ``R`` None:
        ``trace(Q)/n`` times the identity)."""
        return None

    def certified_values(self, P: np.ndarray) -> dict:
        """Values of the criterion's own variables implied by a Lyapunov matrix ``P``.

        Used by :func:`tsfuzzy.certify` when no variable values are given;
        keyed like ``v.extra``.
        """
        return {}

    def cost_bound(self, P: np.ndarray, values: dict) -> float | None:
        """The cost bound the criterion certifies at ``P`` and its variables' `values`
        (keyed like ``v.extra``), or None for a criterion that bounds no cost."""
        return None

    def gain_values(self, certifies: Callable[[dict], bool]) -> dict | None:
        """Values of the criterion's own variables that depend on the gains, not on ``P``
        alone, for a point lifted to a design from the design without the criterion.

        `certifies(values)` re-checks the whole design at the point with these values
        (numpy, :func:`tsfuzzy.certify`).  Returns the values it accepts, ``{}`` for a
        criterion without such variables (the default), or None if no value is accepted.
        """
        return {}

    def _var(self, v: SynthesisVariables, name: str):
        return v.extra[(id(self), name)]


class Stability(Criterion):
    """Quadratic stabilisation: ``Ups_km`` blocks only (``V' < 0``).

    Examples
    --------
    >>> Stability()
    Stability()

    """

    homogeneous = True

    def __repr__(self) -> str:
        return "Stability()"


class DecayRate(Criterion):
    """Decay rate: ``V' <= -2 alpha V``, adding ``2 alpha X`` to every block.

    In discrete time (sampling period ``dt``), ``V(x[k+1]) <= rho^2 V(x[k])``
    with ``rho = exp(-alpha dt)`` (the same ``V(t) <= V(0) exp(-2 alpha t)``
    at the samples): ``(1 - rho^2) X`` is added to the ``-X`` block, i.e.
    the closed-loop eigenvalues lie in the disk of radius ``rho``.
    :meth:`from_rho` gives the decay rate of a radius.

    Parameters
    ----------
    alpha : float
        Decay rate (> 0); trajectories satisfy
        ``V(t) <= V(0) exp(-2 alpha t)``.

    Examples
    --------
    >>> DecayRate(0.05)
    DecayRate(alpha=0.05)

    """

    homogeneous = True

    def __init__(self, alpha: float) -> None:
        alpha = _number(alpha, "DecayRate: alpha")
        if not np.isfinite(alpha) or alpha <= 0:
            raise ValueError(f"DecayRate: alpha must be a finite positive number, got {alpha}")
        self.alpha = alpha

    @classmethod
    def from_rho(cls, rho: float, dt: float) -> DecayRate:
        """The decay rate of a discrete-time contraction ``rho`` per sample of ``dt``.

        Examples
        --------
        >>> round(DecayRate.from_rho(0.9, 0.1).alpha, 4)
        1.0536
        """
        if not 0 < rho < 1 or not dt > 0:
            raise ValueError(f"DecayRate.from_rho: need 0 < rho < 1 and dt > 0, got rho={rho}, "
                             f"dt={dt}")
        return cls(-np.log(rho) / dt)

    def pair_terms(self, ts, v, k, m):
        if ts.isdtime(strict=True):
            return [(1.0 - np.exp(-2.0 * self.alpha * ts.dt)) * v.X]
        return [2.0 * self.alpha * v.X]

    def __repr__(self) -> str:
        return f"DecayRate(alpha={self.alpha:g})"


class GuaranteedCost(Criterion):
    """Guaranteed cost: minimise ``eta >= J = int(x'Qx + u'Ru) dt``.

    Adds the Schur columns ``[X Q^1/2, -Y_m' R^1/2]`` (diagonal ``-I``) to every
    pair block, i.e. ``Ups_km + X Q X + Y_m' R Y_m < 0`` in the double sum,
    so that ``J <= x0' P x0``.  In discrete time the same columns on the row
    of ``x[k]`` bound the summed cost ``J = sum_k x[k]'Q x[k] + u[k]'R u[k]``
    (``A_cl' P A_cl - P + Q + F'RF < 0``); one rule, unit ball: the
    solution of the discrete Riccati equation (``control.dlqr``).

    Parameters
    ----------
    Q : array_like, shape (n, n)
        State weight, symmetric positive definite.
    R : array_like, shape (m, m)
        Input weight, symmetric positive definite.
    x0 : array_like, shape (n,) or (N, n), optional
        Initial state(s): minimise ``eta`` with ``[[eta, x0'], [x0, X]] >= 0``
        for each.  If omitted, minimise ``trace(M)`` with
        ``[[M, I], [I, X]] >= 0``, a bound on the worst cost over the unit
        ball (``J <= x0' P x0 <= trace(P) <= eta`` for ``|x0| <= 1``).

    Examples
    --------
    >>> import numpy as np
    >>> GuaranteedCost(0.1 * np.eye(2), [[0.03]], x0=[1.0, 0.0])
    GuaranteedCost(n=2, m=1, x0: 1 point)

    """

    def __init__(self, Q, R, x0=None) -> None:
        self.Q = _spd(Q, "GuaranteedCost: Q")
        self.R = _spd(R, "GuaranteedCost: R")
        self.x0 = None if x0 is None else _points(x0, "GuaranteedCost: x0")
        self._Qh = _sqrtm(self.Q)
        self._Rh = _sqrtm(self.R)
        self._ball = np.eye(self.Q.shape[0])   # unit-ball form: [[M, W'], [W, X]] >= 0

    def transformed(self, L):
        new = GuaranteedCost(symmetric_part(L.T @ self.Q @ L), self.R,
                             None if self.x0 is None else np.linalg.solve(L, self.x0.T).T)
        new._ball = np.linalg.solve(L, self._ball)
        return new

    def check(self, ts) -> None:
        n, m = ts.A.shape[1], ts.B.shape[2]
        _check_shape(self.Q, (n, n), "GuaranteedCost: Q")
        _check_shape(self.R, (m, m), "GuaranteedCost: R")
        if self.x0 is not None:
            _check_points(self.x0, n, "GuaranteedCost: x0")

    def setup(self, lmi, ts, v):
        n = ts.A.shape[1]
        v.extra[(id(self), 'eta')] = lmi.scalar() if self.x0 is not None else lmi.symmetric(n)

    def pair_columns(self, ts, v, k, m):
        n, mm = self.Q.shape[0], self.R.shape[0]
        return [(v.X @ self._Qh, np.eye(n)), (-(v.Y[m].T @ self._Rh), np.eye(mm))]

    def constraints(self, ts, v):
        eta = self._var(v, 'eta')
        if self.x0 is None:
            W = self._ball
            return [("[[M, I], [I, X]] >= 0", bmat([[eta, W.T], [W, v.X]]))]
        return [(f"[[eta, x0'], [x0, X]] >= 0 (x0 #{j})",
                 bmat([[eta, x[None, :]], [x[:, None], v.X]])) for j, x in enumerate(self.x0)]

    def objective(self, v):
        eta = self._var(v, 'eta')
        return LMIProblem.trace(eta) if self.x0 is None else eta

    preserves_feasibility = True

    def surrogate_weights(self):
        return self.Q, self.R

    def certified_values(self, P):
        return {(id(self), 'eta'): self._ball.T @ P @ self._ball if self.x0 is None
                else np.array([[self.bound(P)]])}

    def optimal_gain(self, B: np.ndarray) -> np.ndarray:
        """``Y = R^-1 B'``: the Y minimising ``-BY - Y'B' + Y'RY`` (common B)."""
        return np.linalg.solve(self.R, B.T)

    def bound(self, P: np.ndarray) -> float:
        """The certified cost bound at a Lyapunov matrix P."""
        if self.x0 is None:
            return float(np.trace(self._ball.T @ P @ self._ball))
        return float(np.max(np.einsum('ni,ij,nj->n', self.x0, P, self.x0)))

    def cost_bound(self, P, values):
        return self.bound(P)

    def __repr__(self) -> str:
        pts = "unit ball" if self.x0 is None else \
            f"{len(self.x0)} point{'s' if len(self.x0) > 1 else ''}"
        return f"GuaranteedCost(n={self.Q.shape[0]}, m={self.R.shape[0]}, x0: {pts})"


#: The bracket of LevelCost's lifted ``gamma``, ``10^-d .. 10^d``, and the width of the
#: bisection's final bracket, in decades.
_LIFT_DECADES = 30.0
_LIFT_TOL = 0.02


class LevelCost(Criterion):
    """Guaranteed cost on the level set ``V <= 1``: minimise ``gamma`` with ``J <= gamma V``.

    Adds the Schur columns ``[X Q^1/2, -Y_m' R^1/2]`` with the diagonal ``-gamma I``
    to every pair block, i.e. ``Ups_km + (X Q X + Y_m' R Y_m) / gamma < 0``: then
    ``gamma x'Px`` is a Lyapunov function of the cost, ``J = int(x'Qx + u'Ru) dt
    <= gamma x0' P x0`` from every ``x0``, and ``J <= gamma`` on the set ``V <= 1``
    that :class:`InputBound` and :class:`RegionContains` at ``level = 1`` certify.

    It is :class:`GuaranteedCost` with the level left to the solver: the design of
    GuaranteedCost beside criteria on the level ``L`` is, with ``P`` divided by
    ``L``, this one with ``gamma = L``, so one solve replaces the search over fixed
    levels (``level="auto"``).  With ``x0 = e0`` among the level set's points the
    bound is the same kind as GuaranteedCost's, ``J <= gamma e0' P e0 <= gamma``.
    It never changes feasibility: a large enough ``gamma`` meets its conditions at any
    strictly feasible point of the other criteria.  When the design with it is undecided,
    pdc decides the design without it and lifts that point, with the smallest ``gamma``
    the certificate accepts at its gains (found by bisection in log scale,
    :meth:`gain_values`): the cost bound is then certified but not minimised
    (``solver_stats['path']`` says which).  Beside criteria that are all invariant under
    scaling ``(X, Y)`` (Stability, DecayRate, PoleRegion) nothing fixes the level set, the
    infimum of ``gamma`` is not attained, and pdc refuses it (use GuaranteedCost there).

    Parameters
    ----------
    Q, R : array_like, shapes (n, n) and (m, m)
        The weights of the cost, symmetric positive definite (as for GuaranteedCost).
    x0 : array_like, shape (n,) or (N, n)
        Initial state(s) whose cost bound ``ctrl.eta = gamma max x0' P x0`` is reported.

    Examples
    --------
    >>> import numpy as np, tsfuzzy
    >>> z = tsfuzzy.Premise('x0', bounds=(-1, 1))
    >>> A = np.array([[[0.0, 1], [-1, -1]], [[0.0, 1], [-2, -1]]])
    >>> ts = tsfuzzy.TSSystem.from_vertices(A, np.array([[[0.0], [1]]] * 2), [z])
    >>> x0 = [1.0, 0.0]
    >>> ctrl = tsfuzzy.pdc(ts, tsfuzzy.DecayRate(0.1), tsfuzzy.LevelCost(np.eye(2), [[1.0]], x0),
    ...                    tsfuzzy.InputBound(2.0, x0))
    >>> ctrl.certificate.passed, bool(x0 @ ctrl.P @ x0 <= 1 + 1e-9)
    (True, True)
    >>> gamma = ctrl.variables[1]['gamma'].item()
    >>> bool(np.isclose(ctrl.eta, gamma * (x0 @ ctrl.P @ x0)))
    True

    """

    eliminable = False
    preserves_feasibility = True

    def __init__(self, Q, R, x0) -> None:
        self.Q = _spd(Q, "LevelCost: Q")
        self.R = _spd(R, "LevelCost: R")
        self.x0 = _points(x0, "LevelCost: x0")
        self._Qh = _sqrtm(self.Q)
        self._Rh = _sqrtm(self.R)

    def transformed(self, L):
        return LevelCost(symmetric_part(L.T @ self.Q @ L), self.R,
                         np.linalg.solve(L, self.x0.T).T)

    def check(self, ts) -> None:
        n, m = ts.A.shape[1], ts.B.shape[2]
        _check_shape(self.Q, (n, n), "LevelCost: Q")
        _check_shape(self.R, (m, m), "LevelCost: R")
        _check_points(self.x0, n, "LevelCost: x0")

    def setup(self, lmi, ts, v):
        v.extra[(id(self), 'gamma')] = lmi.scalar()

    def _gamma(self, v):
        if (id(self), 'gamma') not in v.extra:
            raise ValueError("LevelCost: its variable 'gamma' depends on the gains, not on P "
                             "alone; give it in extra=, keyed (id(criterion), 'gamma')")
        return self._var(v, 'gamma')

    def pair_columns(self, ts, v, k, m):
        gamma = self._gamma(v)
        n, mm = self.Q.shape[0], self.R.shape[0]
        return [(v.X @ self._Qh, _times_identity(gamma, n)),
                (-(v.Y[m].T @ self._Rh), _times_identity(gamma, mm))]

    def objective(self, v):
        return self._gamma(v)

    def surrogate_weights(self):
        return self.Q, self.R

    def gain_values(self, certifies):
        key = (id(self), 'gamma')
        at = lambda t: bool(certifies({key: np.array([[10.0 ** t]])}))  # noqa: E731
        if not at(_LIFT_DECADES):
            return None
        t = bisect(at, -_LIFT_DECADES, _LIFT_DECADES, _LIFT_TOL, largest=False)
        return {key: np.array([[10.0 ** t]])}

    def cost_bound(self, P, values):
        gamma = float(np.asarray(values[(id(self), 'gamma')]).item())
        return gamma * float(np.max(np.einsum('ni,ij,nj->n', self.x0, P, self.x0)))

    def __repr__(self) -> str:
        pts = f"{self.x0.shape[0]} point{'s' if self.x0.shape[0] > 1 else ''}"
        return f"LevelCost(n={self.Q.shape[0]}, m={self.R.shape[0]}, x0: {pts})"


class InputBound(Criterion):
    """Input bound ``|u(t)| <= mu`` along trajectories from the given x0.

    Tanaka & Wang's conditions, on the level set ``V = x'Px <= level``:
    ``[[level, x0'], [x0, X]] >= 0`` (so that ``x0' P x0 <= level``) and
    ``[[X, Y_k'], [Y_k, (mu^2 / level) I]] >= 0`` for every rule.  While ``V``
    stays below ``level`` (a decreasing Lyapunov function keeps it there)
    every ``|F_k x| <= mu``, and so is the blended PDC input.

    Parameters
    ----------
    mu : float or array_like, shape (m,)
        A bound on the Euclidean norm of ``u`` (scalar), or one bound per
        input channel (one LMI per row of ``Y_k``).
    x0 : array_like, shape (n,) or (N, n)
        Initial state(s) the bound is guaranteed for.
    level : float or "auto"
        The Lyapunov level the bound covers (default 1, Tanaka & Wang's
        normalisation).  With a cost criterion, whose ``P`` is scaled by the
        weights, ``x0' P x0`` is typically well above 1; choose ``level`` of
        the order of the cost bound, or ``"auto"``: :func:`tsfuzzy.pdc` then
        designs without the criterion, takes ``L0 = max x0' P x0`` of that
        design and tries ``level = f L0`` for f in ``AUTO_LEVEL_FACTORS``
        (the first certified design is returned; its level in
        ``ctrl.criteria``).

    Examples
    --------
    >>> InputBound([10.0, 2.0], x0=[1.0, 0.0])
    InputBound(mu=[10, 2], x0: 1 point, level=1)

    """

    eliminable = False

    def __init__(self, mu, x0, level: float | str = 1.0) -> None:
        mu = np.atleast_1d(np.asarray(mu, dtype=float))
        if mu.ndim != 1 or not np.all(np.isfinite(mu)) or np.any(mu <= 0):
            raise ValueError(f"InputBound: mu must be a positive number or a vector of "
                             f"positive numbers, got {mu}")
        level = _level(level, "InputBound")
        self.mu = mu
        self.level = level
        self.per_channel = mu.size > 1
        self.x0 = _points(x0, "InputBound: x0")

    def check(self, ts) -> None:
        n, m = ts.A.shape[1], ts.B.shape[2]
        if self.per_channel and self.mu.size != m:
            raise ValueError(f"InputBound: mu has {self.mu.size} entries but the system has "
                             f"{m} inputs")
        _check_points(self.x0, n, "InputBound: x0")

    def transformed(self, L):
        return InputBound(self.mu, np.linalg.solve(L, self.x0.T).T, self.level)

    def with_level(self, level: float) -> InputBound:
        """The same bound on another Lyapunov level."""
        return InputBound(self.mu, self.x0, level)

    def constraints(self, ts, v):
        out = _starts_inside(self.x0, self.level, v.X)
        for k, Y in enumerate(v.Y):
            out += _peak_lmis(v.X, Y, self.mu, self.level, f"Y{k}")
        return out

    def __repr__(self) -> str:
        mu = f"{self.mu[0]:g}" if not self.per_channel else \
            "[" + ", ".join(f"{v:g}" for v in self.mu) + "]"
        pts = f"{len(self.x0)} point{'s' if len(self.x0) > 1 else ''}"
        return f"InputBound(mu={mu}, x0: {pts}, level={_level_text(self.level)})"


class OutputBound(Criterion):
    """Peak bound ``|z(t)| <= mu`` on an output ``z = C x + D u`` along trajectories from x0.

    The constraint on the output of Tanaka & Wang (Sec. 3.3), with a feed-through and a
    polytope of output maps.  Under the PDC law ``u = -sum_k w_k F_k x`` the output is
    ``z = sum_k w_k (C - D F_k) x``; on the level set ``V = x'Px <= level`` every
    ``|c'x| <= sqrt(level c'Xc)``, so ``[[level, x0'], [x0, X]] >= 0`` and, for every
    rule k and output row j, ``[[X, Z_kj'], [Z_kj, mu_j^2 / level]] >= 0`` with ``Z_k = C X
    - D Y_k`` bound ``|z_j| <= mu_j`` while ``V`` stays below ``level``.  A map ``C(s)``
    that varies within a polytope (e.g. an output that depends on a scheduling signal) is
    given by its vertices: ``z = sum_v lambda_v C_v x + D u`` is a convex combination of
    the vertex outputs, so the LMIs at every vertex and rule bound it.  ``C = 0, D = I`` is
    :class:`InputBound`.

    Parameters
    ----------
    C : array_like, shape (q, n) or (N, q, n)
        The output map, or the N vertices of its polytope.
    D : array_like, shape (q, m), optional
        Feed-through of the input (default zero).
    mu : float or array_like, shape (q,)
        A bound on the Euclidean norm of ``z`` (scalar), or one bound per output row.
    x0 : array_like, shape (n,) or (N, n)
        Initial state(s) the bound is guaranteed for.
    level : float
        The Lyapunov level the bound covers (default 1).

    Examples
    --------
    The thrust of a mass under a force ``u`` against a known drag ``x``, within 4:

    >>> OutputBound([[-0.5, 0.0]], [[1.0]], 4.0, x0=[1.0, 0.0])
    OutputBound(C: 1 vertex 1 x 2, D: yes, mu=[4], x0: 1 point, level=1)

    """

    eliminable = False

    def __init__(self, C, D=None, mu=1.0, x0=None, level: float = 1.0) -> None:
        C = np.asarray(C, dtype=float)
        C = C[None] if C.ndim == 2 else C
        if C.ndim != 3 or 0 in C.shape or not np.all(np.isfinite(C)):
            raise ValueError(f"OutputBound: C must be a finite matrix (q, n) or a stack of "
                             f"vertices (N, q, n), got shape {np.shape(C)}")
        q = C.shape[1]
        mu = np.atleast_1d(np.asarray(mu, dtype=float))
        if mu.ndim != 1 or mu.size not in (1, q) or not np.all(np.isfinite(mu)) \
                or np.any(mu <= 0):
            raise ValueError(f"OutputBound: mu must be a positive number or {q} positive "
                             f"numbers (one per row of C), got {mu}")
        if D is not None:
            D = np.atleast_2d(np.asarray(D, dtype=float))
            if D.ndim != 2 or D.shape[0] != q or not np.all(np.isfinite(D)):
                raise ValueError(f"OutputBound: D must be a finite matrix with {q} rows (as "
                                 f"C), got shape {D.shape}")
        if x0 is None:
            raise ValueError("OutputBound: give x0, the initial state(s) the bound covers")
        level = _level(level, "OutputBound")
        if isinstance(level, str):
            raise ValueError("OutputBound: level must be a number")
        self.C, self.D, self.mu, self.level = C, D, mu, level
        self.x0 = _points(x0, "OutputBound: x0")

    def check(self, ts) -> None:
        n, m = ts.A.shape[1], ts.B.shape[2]
        if self.C.shape[2] != n:
            raise ValueError(f"OutputBound: C must have {n} columns (one per state), got "
                             f"shape {self.C.shape[1:]}")
        if self.D is not None and self.D.shape[1] != m:
            raise ValueError(f"OutputBound: D must have {m} columns (one per input), got "
                             f"shape {self.D.shape}")
        _check_points(self.x0, n, "OutputBound: x0")

    def transformed(self, L):
        return OutputBound(self.C @ L, self.D, self.mu, np.linalg.solve(L, self.x0.T).T,
                           self.level)

    def constraints(self, ts, v):
        out = _starts_inside(self.x0, self.level, v.X)
        for C, D, mu, name in self._maps():
            if D is None:               # the rows do not depend on the gains
                out += _peak_lmis(v.X, C @ v.X, mu, self.level, f"{name} X")
                continue
            for k, Y in enumerate(v.Y):
                out += _peak_lmis(v.X, C @ v.X - D @ Y, mu, self.level,
                                  f"{name} X - D Y{k}")
        return out

    def _maps(self) -> list:
        """``(C, D, mu, name)`` of the distinct maps to bound: per output row its distinct
        rows over the vertices (a row that depends on fewer of a polytope's parameters
        repeats across vertices, and is one LMI per rule), or whole vertices for a bound on
        the norm."""
        q = self.C.shape[1]
        if self.mu.size == 1 and q > 1:
            return [(C, self.D, self.mu, f"C{i}")
                    for i, C in enumerate(np.unique(self.C, axis=0))]
        return [(row[None], None if self.D is None else self.D[j:j + 1], self.mu[j:j + 1]
                 if self.mu.size == q else self.mu, f"C{i}[{j}]")
                for j in range(q) for i, row in enumerate(np.unique(self.C[:, j], axis=0))]

    def bound(self, ctrl) -> np.ndarray:
        """The peak of every output row the design `ctrl` certifies on its level set (numpy).

        With the Lyapunov matrices ``X_k`` of the design (one, ``P^-1``, for a quadratic
        design) and its law's variables ``Y_m``, ``z = Z X^-1 x`` with ``Z = C X - D Y``,
        and ``|z_j| <= sqrt(level Z_j X^-1 Z_j')`` on the level set.  ``(X, Z) -> Z X^-1
        Z'`` is jointly convex and ``(X(w), Z(w))`` a convex combination of the ``(X_k,
        C_v X_k - D Y_m)``, so the largest value over those bounds every blend: for a PDC
        design the largest ``sqrt(level c'P^-1 c)``, ``c' = C_v - D F_m``.

        Examples
        --------
        >>> import tsfuzzy
        >>> ts = tsfuzzy.TSSystem.from_vertices(np.array([[[0.0]]]), np.array([[1.0]]), [])
        >>> crit = OutputBound([[1.0]], [[1.0]], 2.0, x0=[1.0])
        >>> ctrl = tsfuzzy.pdc(ts, tsfuzzy.DecayRate(0.5), crit)
        >>> bool(np.all(crit.bound(ctrl) <= 2.0 + 1e-9))
        True
        """
        X = np.asarray(ctrl.X, dtype=float)
        Y = ctrl.law.variables_at(ctrl.gains, X)
        D = np.zeros((self.C.shape[1], ctrl.gains.shape[1])) if self.D is None else self.D
        peak = np.zeros(self.C.shape[1])
        for Xk in (X if X.ndim == 3 else X[None]):
            Xinv = np.linalg.inv(Xk)
            for C in self.C:
                for Ym in Y:
                    Z = C @ Xk - D @ Ym
                    peak = np.maximum(peak, np.einsum('ij,jk,ik->i', Z, Xinv, Z))
        return np.sqrt(self.level * peak)

    def __repr__(self) -> str:
        N, q, n = self.C.shape
        mu = ", ".join(f"{v:g}" for v in self.mu)
        pts = f"{len(self.x0)} point{'s' if len(self.x0) > 1 else ''}"
        return (f"OutputBound(C: {N} vert{'ex' if N == 1 else 'ices'} {q} x {n}, D: "
                f"{'no' if self.D is None else 'yes'}, mu=[{mu}], x0: {pts}, "
                f"level={_level_text(self.level)})")


class RegionContains(Criterion):
    """Make the certified region contain given initial states (larger regions by design).

    The level set ``{x : x'Px <= level}`` lies inside the validity box iff
    ``level * X_ii <= b_i^2`` for every bounded state (``b_i`` the distance
    from the origin to its nearer bound), and it contains ``x0`` iff
    ``[[level, x0'], [x0, X]] >= 0``; both are linear in ``X``.  Trajectories
    from these ``x0`` then provably stay in the box, so the guarantee holds
    for them a priori.  The price: the Lyapunov matrix is constrained, so the
    cost bound (or the decay rate) may get worse, or the LMIs infeasible.

    Parameters
    ----------
    x0 : array_like, shape (n,) or (N, n)
        States the region must contain.
    level : float or "auto"
        The Lyapunov level of the region (default 1).  With a cost criterion
        choose it of the order of the cost bound, or ``"auto"``, as for
        :class:`InputBound`.
    box : dict, optional
        ``{state name: (lo, hi)}``; default the model's validity box
        (:func:`tsfuzzy.validity_box`: the domain's bounds on the states the
        premises depend on).

    Examples
    --------
    >>> RegionContains([0.5, 0.0])
    RegionContains(x0: 1 point, level=1)

    """

    def __init__(self, x0, level: float = 1.0, box: dict | None = None) -> None:
        self.x0 = _points(x0, "RegionContains: x0")
        self.level = _level(level, "RegionContains")
        self.box = box

    def with_level(self, level: float) -> RegionContains:
        """The same region on another Lyapunov level."""
        return RegionContains(self.x0, level, self.box)

    def check(self, ts) -> None:
        n = ts.A.shape[1]
        _check_points(self.x0, n, "RegionContains: x0")
        if self.box is None and ts.domain is None:
            raise ValueError("RegionContains: the model has no domain; give box=")
        for _, name, lo, hi in ts.state_bounds(self._box(ts)):
            if not lo < 0 < hi:
                raise ValueError(f"RegionContains: the origin must lie strictly inside the "
                                 f"bounds of {name}, got ({lo}, {hi})")

    def constraints(self, ts, v):
        c = self.level
        out = [(f"[[level, x0'], [x0, X]] >= 0 (region, x0 #{j})",
                bmat([[c * np.ones((1, 1)), x[None, :]], [x[:, None], v.X]]))
               for j, x in enumerate(self.x0)]
        for i, name, lo, hi in ts.state_bounds(self._box(ts)):
            e = np.zeros((1, len(ts.states)))
            e[0, i] = 1.0
            out.append((f"level X[{name},{name}] <= {min(-lo, hi):.4g}^2",
                        min(-lo, hi) ** 2 * np.ones((1, 1)) - c * (e @ v.X @ e.T)))
        return out

    def _box(self, ts) -> dict:
        return validity_box(ts) if self.box is None else self.box

    def __repr__(self) -> str:
        pts = f"{len(self.x0)} point{'s' if len(self.x0) > 1 else ''}"
        return f"RegionContains(x0: {pts}, level={_level_text(self.level)})"


class EllipsoidContains(Criterion):
    """Make a level set of ``V`` hold an ellipsoid, at the smallest level.

    The ellipsoid ``E = {c + L u : |u| <= 1}`` (a set of initial states, or the
    set a previous stage of a trajectory is known to lie in, shifted by a jump)
    lies in ``{x : x'Px <= t}`` iff there is ``s >= 0`` with::

        [[X,  c,     L  ],
         [c', t - s, 0  ],
         [L', 0,     s I]] >= 0

    (the S-lemma, exact for one ellipsoid; Boyd et al., *Linear Matrix
    Inequalities in System and Control Theory*, 1994, Sec. 3.7).  It is linear
    in ``X``, ``t`` and ``s``; ``t <= level`` is imposed and ``t`` minimised,
    so that, beside :class:`RegionContains` at level 1 (the set ``V <= 1`` in
    the validity box), the design leaves the most room between ``E`` and the
    box.  :meth:`peak` computes the exact level ``max_E x'Px`` of a given
    ``P`` in numpy (the trust-region problem), independently of the solver.

    Parameters
    ----------
    center : array_like, shape (n,)
        ``c``.
    shape : array_like, shape (n, k)
        ``L`` (zero columns, or ``k = 0``: the point ``c``).
    level : float
        The largest level allowed for ``t`` (default 1).

    Examples
    --------
    >>> import numpy as np, tsfuzzy
    >>> z = tsfuzzy.Premise('x0', bounds=(-1, 1))
    >>> A = np.array([[[0.0, 1], [-1, -1]], [[0.0, 1], [-2, -1]]])
    >>> ts = tsfuzzy.TSSystem.from_vertices(A, np.array([[[0.0], [1]]] * 2), [z],
    ...                                     domain={'x0': (-1, 1)})
    >>> held = EllipsoidContains([0.3, 0.0], 0.1 * np.eye(2))
    >>> ctrl = tsfuzzy.pdc(ts, tsfuzzy.DecayRate(0.1), tsfuzzy.RegionContains([0.0, 0.0]), held)
    >>> t = ctrl.variables[2]['level'].item()
    >>> bool(held.peak(ctrl.P) <= t * (1 + 1e-6)), bool(t < 1)
    (True, True)
    """

    def __init__(self, center, shape, level: float = 1.0) -> None:
        self.center = _points(center, "EllipsoidContains: center")
        if self.center.shape[0] != 1:
            raise ValueError(f"EllipsoidContains: center must be one vector, got shape "
                             f"{self.center.shape}")
        self.center = self.center[0]
        n = self.center.size
        L = np.asarray(shape, dtype=float)
        if L.size == 0:
            L = np.zeros((n, 0))
        elif L.ndim == 1 and L.size == n:
            L = L[:, None]
        if L.ndim != 2 or L.shape[0] != n or not np.all(np.isfinite(L)):
            raise ValueError(f"EllipsoidContains: shape must be a finite ({n}, k) matrix, got "
                             f"shape {np.shape(shape)}")
        self.shape = L
        level = _level(level, "EllipsoidContains")
        if isinstance(level, str):
            raise ValueError("EllipsoidContains: level must be a number")
        self.level = level

    def transformed(self, L):
        return EllipsoidContains(np.linalg.solve(L, self.center), np.linalg.solve(L, self.shape)
                                 if self.shape.shape[1] else self.shape, self.level)

    def check(self, ts) -> None:
        n = ts.A.shape[1]
        if self.center.size != n:
            raise ValueError(f"EllipsoidContains: center must have {n} entries (one per "
                             f"state), got {self.center.size}")

    def setup(self, lmi, ts, v):
        v.extra[(id(self), 'level')] = lmi.scalar()
        v.extra[(id(self), 's')] = lmi.scalar()

    def constraints(self, ts, v):
        t, s = self._var(v, 'level'), self._var(v, 's')
        n, k = self.shape.shape
        c = self.center[:, None]
        rows = [[v.X, c], [c.T, t - s]]
        if k:
            rows = [rows[0] + [self.shape], rows[1] + [np.zeros((1, k))],
                    [self.shape.T, np.zeros((k, 1)), _times_identity(s, k)]]
        return [("[[X, c, L], [c', t - s, 0], [L', 0, s I]] >= 0 (ellipsoid held)",
                 bmat(rows)),
                ("s >= 0 (ellipsoid held)", s),
                (f"t <= {self.level:g} (ellipsoid held)", self.level * np.ones((1, 1)) - t)]

    def objective(self, v):
        return self._var(v, 'level')

    def peak(self, P) -> float:
        """``max x'Px`` over the ellipsoid (numpy; the trust-region problem, exact)."""
        P = np.asarray(P, dtype=float)
        c, L = self.center, self.shape
        base = float(c @ P @ c)
        if not L.shape[1] or not np.any(L):
            return base
        w, V = np.linalg.eigh(symmetric_part(L.T @ P @ L))
        g = V.T @ (L.T @ P @ c)
        # max over |u| <= 1 of u'Hu + 2 g'u: on the sphere, u = (lam - H)^-1 g with
        # lam >= max eig H, sum (g_i / (lam - w_i))^2 = 1 (decreasing in lam)
        top = float(w[-1])
        norm = lambda lam: float(np.sum((g / np.maximum(lam - w, 1e-300)) ** 2))  # noqa: E731
        if norm(top * (1 + 1e-15) + 1e-300) <= 1.0:
            return base + top + float(np.sum(g[w < top] ** 2 / (top - w[w < top])))
        lo, hi = top, top + float(np.linalg.norm(g)) + 1e-300
        for _ in range(200):
            mid = 0.5 * (lo + hi)
            lo, hi = (mid, hi) if norm(mid) > 1.0 else (lo, mid)
        u = g / (hi - w)
        return base + float(u @ (w * u) + 2 * g @ u)

    def __repr__(self) -> str:
        return (f"EllipsoidContains(n={self.center.size}, k={self.shape.shape[1]}, "
                f"level={self.level:g})")


class HInfinity(Criterion):
    """Disturbance attenuation: an L2 gain from ``w`` to ``z`` below ``gamma``.

    For ``xdot = A x + B u + E w`` and ``z = C x + D u`` under ``u = -F x``
    (E, C, D constant or one per rule), the bounded-real lemma in the
    synthesis variables ``X = P^-1``, ``Y = F X`` adds two Schur columns to
    every pair block::

        [[Ups_km,         E_k,      X C_k' - Y_m' D_k'],
         [E_k',          -g I,      0                 ],
         [C_k X - D_k Y_m, 0,      -I                 ]] < 0,

    i.e. ``A_cl' P + P A_cl + P E E' P / g + C_cl' C_cl < 0``: then
    ``V = x'Px`` satisfies ``Vdot + |z|^2 - g |w|^2 < 0`` and the L2 gain is
    below ``gamma = sqrt(g)`` for every membership (and ``x(0) = 0``).
    With ``gamma=None``, ``g`` is a variable and is minimised (``ctrl.gamma``
    the certified bound); with a given ``gamma`` it is enforced.  One rule:
    the optimal state-feedback H-infinity level (the Riccati bisection's
    answer; Gahinet & Apkarian 1994, Boyd et al. 1994, sec. 7.5).  With a
    per-rule E the ``E_k E_k'`` of a pair block bounds ``E(w) E(w)'`` from
    above (convexity), so every relaxation stays sufficient.  In discrete
    time (``x[k+1] = A x + B u + E w``) the column ``E`` (diagonal ``-g I``)
    attaches to the row of ``x[k+1]`` and ``X C' - Y' D'`` to that of
    ``x[k]``: the discrete bounded-real lemma, an l2 gain below ``gamma``.

    Parameters
    ----------
    E : array_like, shape (n, nw) or (r, n, nw)
        Disturbance input matrix.
    C : array_like, shape (nz, n) or (r, nz, n)
        Performance output matrix.
    D : array_like, shape (nz, m) or (r, nz, m), optional
        Feed-through of the input into z (default zero).
    gamma : float, optional
        Enforce this L2 gain instead of minimising it.

    Examples
    --------
    >>> import numpy as np, tsfuzzy
    >>> ts = tsfuzzy.TSSystem.from_vertices(np.array([[[0.0, 1.0], [-1.0, 0.0]]]),
    ...                                     np.array([[0.0], [1.0]]), [])
    >>> hinf = HInfinity(E=[[0.0], [1.0]], C=[[1.0, 0.0], [0.0, 0.0]], D=[[0.0], [1.0]])
    >>> ctrl = tsfuzzy.pdc(ts, hinf)
    >>> round(ctrl.gamma, 3)          # the Riccati bisection gives 1.0 for this plant
    1.0

    """

    eliminable = False

    def __init__(self, E, C, D=None, gamma: float | None = None) -> None:
        self.E = _per_rule(E, "HInfinity: E")
        self.C = _per_rule(C, "HInfinity: C")
        nz = self.C.shape[1]
        self.D = None if D is None else _per_rule(D, "HInfinity: D")
        if self.D is not None and self.D.shape[1] != nz:
            raise ValueError(f"HInfinity: D must have {nz} rows (one per output of C), got "
                             f"shape {self.D.shape[1:]}")
        if gamma is not None:
            gamma = float(gamma)
            if not np.isfinite(gamma) or gamma <= 0:
                raise ValueError(f"HInfinity: gamma must be a finite positive number, got "
                                 f"{gamma}")
        self.gamma = gamma

    def check(self, ts) -> None:
        n, m = ts.A.shape[1], ts.B.shape[2]
        for name, M, rows, cols in (('E', self.E, n, None), ('C', self.C, None, n),
                                    ('D', self.D, None, m)):
            if M is not None:
                _check_per_rule(M, ts, f"HInfinity: {name}", rows, cols)

    def transformed(self, L):
        return HInfinity(np.linalg.solve(L, self.E), self.C @ L, self.D, self.gamma)

    def surrogate_weights(self):
        """``C'C`` and ``D'D`` (averaged over rules), regularised to be definite: the
        surrogate then has the scale of the performance output."""
        Q = np.mean([C.T @ C for C in self.C], axis=0)
        scale = max(float(np.trace(Q)) / Q.shape[0], 1e-300)
        if self.D is None:
            return Q + 1e-3 * scale * np.eye(Q.shape[0]), None
        R = np.mean([D.T @ D for D in self.D], axis=0)
        rs = max(float(np.trace(R)) / R.shape[0], scale)
        return Q + 1e-3 * scale * np.eye(Q.shape[0]), R + 1e-3 * rs * np.eye(R.shape[0])

    def setup(self, lmi, ts, v):
        if self.gamma is None:
            v.extra[(id(self), 'gamma2')] = lmi.scalar()

    def _gI(self, v, nw: int):
        """``g I`` of size nw (``g = gamma^2``, a variable or the given level)."""
        if self.gamma is not None:
            return self.gamma ** 2 * np.eye(nw)
        g, e = self._var(v, 'gamma2'), np.eye(nw)
        return sum((e[:, [i]] @ g @ e[[i]] for i in range(nw)), np.zeros((nw, nw)))

    def pair_columns(self, ts, v, k, m):
        E, C = self.E[k % self.E.shape[0]], self.C[k % self.C.shape[0]]
        nz = C.shape[0]
        Cz = v.X @ C.T
        if self.D is not None:
            Cz = Cz - v.Y[m].T @ self.D[k % self.D.shape[0]].T
        if ts.isdtime(strict=True):
            return [(Cz, np.eye(nz))]
        return [(E, self._gI(v, E.shape[1])), (Cz, np.eye(nz))]

    def pair_columns_next(self, ts, v, k, m):
        if not ts.isdtime(strict=True):
            return []
        E = self.E[k % self.E.shape[0]]
        return [(E, self._gI(v, E.shape[1]))]

    def objective(self, v):
        return self._var(v, 'gamma2') if self.gamma is None else None

    def gain_bound(self, variables) -> float:
        """The certified L2 gain: ``gamma`` if given, else ``sqrt(g)``."""
        if self.gamma is not None:
            return self.gamma
        return float(np.sqrt(np.asarray(variables['gamma2']).item()))

    def __repr__(self) -> str:
        g = "minimised" if self.gamma is None else f"{self.gamma:g}"
        return (f"HInfinity(nw={self.E.shape[2]}, nz={self.C.shape[1]}, gamma={g})")


class BoundedDisturbance(Criterion):
    """Invariance under a bounded disturbance: the level set ``V <= 1`` holds every
    trajectory of ``xdot = A x + B u + E w`` for every ``w`` within its bounds.

    Adds the Schur column ``E`` with the diagonal ``-D`` and ``2 alpha X`` to every
    pair block::

        [[Ups_km + 2 alpha X,  E ],
         [E',                  -D]] < 0,    D = diag(tau_j / b_j^2),  sum_j tau_j <= 2 alpha

    (``tau_j`` the multipliers of the S-procedure, variables).  By congruence with
    ``diag(P, I)``, ``Vdot <= -2 alpha V + sum_j tau_j w_j^2 / b_j^2`` for every
    membership, so ``Vdot <= -2 alpha (V - 1)`` whenever every ``|w_j| <= b_j``: the
    set ``V <= 1`` is invariant and attracts every trajectory at that rate, and with
    ``w = 0`` ``V`` decays as under :class:`DecayRate` ``(alpha)`` (the ellipsoid bound
    of Boyd et al. 1994, sec. 6.1.3, for unit-peak inputs).  With one bound for the
    whole ``w`` (its Euclidean norm) ``D = (2 alpha / b^2) I`` and no multiplier is
    needed.  Beside :class:`InputBound` and :class:`RegionContains` at ``level = 1``:
    from their points the state stays in the box and the input within ``mu`` for
    every such disturbance.  Continuous time; not homogeneous.

    Parameters
    ----------
    E : array_like, shape (n, nw) or (r, n, nw)
        Disturbance input matrix (one per rule or common).
    bound : float or array_like, shape (nw,)
        A bound on the Euclidean norm of ``w`` (scalar), or one bound per component
        (``|w_j| <= bound[j]``).
    alpha : float
        The rate (> 0) at which ``V`` decays outside the set, and to zero without
        disturbance.

    Examples
    --------
    >>> import numpy as np, tsfuzzy
    >>> ts = tsfuzzy.TSSystem.from_vertices(np.array([[[0.0, 1.0], [1.0, 0.0]]]),
    ...                                     np.array([[0.0], [1.0]]), [])
    >>> w = tsfuzzy.BoundedDisturbance(E=[[0.0], [1.0]], bound=0.5, alpha=0.5)
    >>> ctrl = tsfuzzy.pdc(ts, w, tsfuzzy.InputBound(10.0, [0.5, 0.0]))
    >>> ctrl.certificate.passed, bool([0.5, 0] @ ctrl.P @ [0.5, 0] <= 1)
    (True, True)

    """

    eliminable = False

    def __init__(self, E, bound, alpha: float) -> None:
        self.E = _per_rule(E, "BoundedDisturbance: E")
        nw = self.E.shape[2]
        bound = np.atleast_1d(np.asarray(bound, dtype=float))
        if bound.ndim != 1 or bound.size not in (1, nw) or not np.all(np.isfinite(bound)) \
                or np.any(bound <= 0):
            raise ValueError(f"BoundedDisturbance: bound must be a positive number or {nw} "
                             f"positive numbers (one per column of E), got {bound}")
        alpha = _number(alpha, "BoundedDisturbance: alpha")
        if not np.isfinite(alpha) or alpha <= 0:
            raise ValueError(f"BoundedDisturbance: alpha must be a finite positive number, "
                             f"got {alpha}")
        self.bound = bound
        self.alpha = alpha
        self.per_component = bound.size > 1

    def check(self, ts) -> None:
        n = ts.A.shape[1]
        if ts.isdtime(strict=True):
            raise ValueError("BoundedDisturbance: continuous-time models only (the model has "
                             f"dt = {ts.dt})")
        _check_per_rule(self.E, ts, "BoundedDisturbance: E", rows=n)

    def transformed(self, L):
        return BoundedDisturbance(np.linalg.solve(L, self.E), self.bound, self.alpha)

    def setup(self, lmi, ts, v):
        if self.per_component:
            v.extra[(id(self), 'tau')] = lmi.full(self.E.shape[2], 1)

    def _D(self, v):
        """``diag(tau_j / b_j^2)``, or ``(2 alpha / b^2) I`` for one Euclidean bound."""
        nw = self.E.shape[2]
        if not self.per_component:
            return 2.0 * self.alpha / self.bound[0] ** 2 * np.eye(nw)
        if (id(self), 'tau') not in v.extra:
            raise ValueError("BoundedDisturbance: its multipliers 'tau' depend on the gains, "
                             "not on P alone; give them in extra=, keyed (id(criterion), 'tau')")
        tau, e = self._var(v, 'tau'), np.eye(nw)
        return sum((e[:, [j]] @ (e[[j]] @ tau) @ e[[j]] * (1.0 / self.bound[j] ** 2)
                    for j in range(nw)), np.zeros((nw, nw)))

    def pair_terms(self, ts, v, k, m):
        return [2.0 * self.alpha * v.X]

    def pair_columns(self, ts, v, k, m):
        return [(self.E[k % self.E.shape[0]], self._D(v))]

    def constraints(self, ts, v):
        if not self.per_component:
            return []
        tau = self._var(v, 'tau')
        return [("2 alpha - sum(tau) >= 0",
                 2.0 * self.alpha * np.ones((1, 1)) - np.ones((1, self.E.shape[2])) @ tau)]

    def __repr__(self) -> str:
        b = f"{self.bound[0]:g}" if self.bound.size == 1 else \
            "[" + ", ".join(f"{v:g}" for v in self.bound) + "]"
        return f"BoundedDisturbance(nw={self.E.shape[2]}, bound={b}, alpha={self.alpha:g})"


class PoleRegion(Criterion):
    """Closed-loop eigenvalues in an LMI region (Chilali & Gahinet 1996).

    The intersection of the regions given: the half-plane ``Re s < -alpha``,
    the disk ``|s - center| < radius``, the conic sector ``|Im s| < tan(angle)
    (-Re s)`` (damping ratio at least ``cos(angle)``).  With ``M_km = A_k X -
    B_k Y_m`` (the closed loop times ``X``), their pair blocks are::

        half-plane:  M + M' + 2 alpha X < 0,
        disk:        [[-radius X, M - center X], [M' - center X, -radius X]] < 0,
        sector:      [[sin(angle) (M + M'), cos(angle) (M - M')],
                      [cos(angle) (M' - M), sin(angle) (M + M')]] < 0,

    relaxed like the ``T_km`` (:meth:`Criterion.pair_lmis`), with the common
    ``X``: every vertex closed loop ``A_k - B_k F_k`` (and, under the
    relaxation, every blend) has its eigenvalues in the region, certified by
    one Lyapunov matrix (D-stability).  A cure for high-gain designs: a
    disk bounds the spectral radius.  Homogeneous in ``(X, Y)``; invariant
    under a change of state coordinates.

    Parameters
    ----------
    alpha : float, optional
        Half-plane ``Re s < -alpha`` (alpha may be 0 or negative).
    radius : float, optional
        Disk of this radius about ``center``.
    center : float
        Centre of the disk on the real axis (default 0).
    angle : float, optional
        Half-angle of the sector about the negative real axis, in radians,
        in (0, pi/2).

    Examples
    --------
    >>> import numpy as np, tsfuzzy
    >>> ts = tsfuzzy.TSSystem.from_vertices(np.array([[[0.0, 1.0], [2.0, 0.0]]]),
    ...                                     np.array([[0.0], [1.0]]), [])
    >>> ctrl = tsfuzzy.pdc(ts, PoleRegion(alpha=1.0, radius=5.0, angle=np.pi / 4))
    >>> eig = np.linalg.eigvals(ctrl.ts.A[0] - ctrl.ts.B[0] @ ctrl.gains[0])
    >>> bool(np.all(eig.real < -1) and np.all(np.abs(eig) < 5)
    ...      and np.all(np.abs(eig.imag) < -eig.real))
    True

    """

    homogeneous = True
    eliminable = False

    def __init__(self, alpha: float | None = None, radius: float | None = None,
                 center: float = 0.0, angle: float | None = None) -> None:
        if alpha is None and radius is None and angle is None:
            raise ValueError("PoleRegion: give at least one of alpha, radius, angle")
        for name, val in (('alpha', alpha), ('radius', radius), ('center', center),
                          ('angle', angle)):
            if val is not None and not np.isfinite(float(val)):
                raise ValueError(f"PoleRegion: {name} must be finite, got {val}")
        if radius is not None and float(radius) <= 0:
            raise ValueError(f"PoleRegion: radius must be positive, got {radius}")
        if angle is not None and not 0 < float(angle) < np.pi / 2:
            raise ValueError(f"PoleRegion: angle must lie in (0, pi/2) rad, got {angle}")
        self.alpha = None if alpha is None else float(alpha)
        self.radius = None if radius is None else float(radius)
        self.center = float(center)
        self.angle = None if angle is None else float(angle)

    def transformed(self, L):
        return self

    def check(self, ts) -> None:
        if ts.isdtime(strict=True) and (self.alpha is not None or self.angle is not None):
            raise ValueError("PoleRegion: for a discrete-time model give a disk of the z-plane "
                             "(radius=, center=); alpha= and angle= describe s-plane regions "
                             "(use DecayRate for a contraction rate)")

    def contains(self, s) -> np.ndarray:
        """Whether the points ``s`` (complex) lie strictly inside the region."""
        s = np.asarray(s, dtype=complex)
        ok = np.ones(s.shape, bool)
        if self.alpha is not None:
            ok &= s.real < -self.alpha
        if self.radius is not None:
            ok &= np.abs(s - self.center) < self.radius
        if self.angle is not None:
            ok &= np.abs(s.imag) < np.tan(self.angle) * (-s.real)
        return ok

    def pair_lmis(self, ts, v, k, m):
        X = v.X
        M = v.closed_loop(ts, k, m)
        out = []
        if self.alpha is not None:
            out.append(("Re s < -alpha", M + M.T + 2.0 * self.alpha * X))
        if self.radius is not None:
            N = M - self.center * X
            out.append(("|s - center| < radius", bmat([[-self.radius * X, N],
                                                       [N.T, -self.radius * X]])))
        if self.angle is not None:
            sn, cs = np.sin(self.angle), np.cos(self.angle)
            out.append(("sector", bmat([[sn * (M + M.T), cs * (M - M.T)],
                                        [cs * (M.T - M), sn * (M + M.T)]])))
        return out

    def __repr__(self) -> str:
        parts = [f"{k}={getattr(self, k):g}" for k in ('alpha', 'radius', 'angle')
                 if getattr(self, k) is not None]
        if self.radius is not None and self.center:
            parts.append(f"center={self.center:g}")
        return f"PoleRegion({', '.join(parts)})"


#
# Private helpers
#

def _starts_inside(x0: np.ndarray, level: float, X) -> list:
    """``[[level, x0'], [x0, X]] >= 0`` for every point: ``x0'Px <= level``."""
    return [(f"[[level, x0'], [x0, X]] >= 0 (x0 #{j})",
             bmat([[level * np.ones((1, 1)), x[None, :]], [x[:, None], X]]))
            for j, x in enumerate(x0)]


def _peak_lmis(X, Z, mu: np.ndarray, level: float, what: str) -> list:
    """``|z| <= mu`` on ``x'X^-1x <= level`` for ``z = Z X^-1 x`` (``Z`` q x n): one LMI
    ``[[X, Z_j'/mu_j], [Z_j/mu_j, 1/level]] >= 0`` per row, or one for the norm (scalar
    mu); each row divided by its bound, so that outputs in units far from the states'
    (newtons against metres) leave the blocks balanced."""
    q = Z.shape[0]
    if mu.size == 1 and q > 1:
        Zs = np.eye(q) / mu[0] @ Z
        return [(f"[[X, ({what})'/mu], [{what}/mu, I/level]] >= 0",
                 bmat([[X, Zs.T], [Zs, np.eye(q) / level]]))]
    sel = np.eye(q)
    return [(f"[[X, ({what})[{j}]'/mu{j}], [({what})[{j}]/mu{j}, 1/level]] >= 0",
             bmat([[X, (sel[j:j + 1] / mu[j] @ Z).T],
                   [sel[j:j + 1] / mu[j] @ Z, np.ones((1, 1)) / level]]))
            for j in range(q)]


def _times_identity(s, n: int):
    """``s I_n`` for a 1 x 1 expression or a number."""
    if isinstance(s, Affine):
        eye = np.eye(n)
        return Affine(float(s.const.item()) * eye,
                      {k: eye[:, :, None] * c[0, 0][None, None, :] for k, c in s.terms.items()})
    return float(np.asarray(s).item()) * np.eye(n)


def _level(level, what: str) -> float | str:
    """A finite positive Lyapunov level, or "auto"."""
    if isinstance(level, str):
        if level != "auto":
            raise ValueError(f"{what}: level must be a positive number or 'auto', got {level!r}")
        return level
    level = float(level)
    if not np.isfinite(level) or level <= 0:
        raise ValueError(f"{what}: level must be a finite positive number, got {level}")
    return level


def _number(value, what: str) -> float:
    """A real number, or a ValueError naming the argument."""
    try:
        return float(value)
    except (TypeError, ValueError):
        raise ValueError(f"{what} must be a number, got {value!r}") from None


def _level_text(level) -> str:
    return level if isinstance(level, str) else f"{level:g}"


def _per_rule(M, what: str) -> np.ndarray:
    """A matrix or a stack of per-rule matrices as an (r, a, b) array."""
    M = np.asarray(M, dtype=float)
    if M.ndim == 2:
        M = M[None]
    if M.ndim != 3 or 0 in M.shape:
        raise ValueError(f"{what} must be a matrix or a stack of one matrix per rule, got "
                         f"shape {M.shape}")
    if not np.all(np.isfinite(M)):
        raise ValueError(f"{what} must be finite")
    return M


def _check_per_rule(M: np.ndarray, ts, what: str, rows: int | None = None,
                    cols: int | None = None) -> None:
    """Refuse a stack of per-rule matrices (one, or one per rule) that does not fit `ts`."""
    r = ts.A.shape[0]
    if M.shape[0] not in (1, r):
        raise ValueError(f"{what} holds {M.shape[0]} matrices but the model has {r} rules")
    if rows is not None and M.shape[1] != rows:
        raise ValueError(f"{what} must have {rows} rows (one per state), got shape "
                         f"{M.shape[1:]}")
    if cols is not None and M.shape[2] != cols:
        raise ValueError(f"{what} must have {cols} columns, got shape {M.shape[1:]}")


def _check_points(x0: np.ndarray, n: int, what: str) -> None:
    if x0.shape[1] != n:
        raise ValueError(f"{what} must have {n} entries per point, got shape {x0.shape}")


def _check_shape(M: np.ndarray, shape, what: str) -> None:
    if M.shape != shape:
        raise ValueError(f"{what} must have shape {shape}, got {M.shape}")


def _spd(M, what: str) -> np.ndarray:
    M = np.atleast_2d(np.asarray(M, dtype=float))
    if M.ndim != 2 or M.shape[0] != M.shape[1]:
        raise ValueError(f"{what} must be a square matrix, got shape {M.shape}")
    if not np.all(np.isfinite(M)):
        raise ValueError(f"{what} must be finite")
    if not np.allclose(M, M.T, rtol=1e-10, atol=1e-12):
        raise ValueError(f"{what} must be symmetric")
    eig = np.linalg.eigvalsh(M)
    if eig[0] <= 0:
        raise ValueError(f"{what} must be positive definite (smallest eigenvalue {eig[0]:.3g})")
    return 0.5 * (M + M.T)



def _sqrtm(M: np.ndarray) -> np.ndarray:
    w, V = np.linalg.eigh(M)
    return (V * np.sqrt(w)) @ V.T


def _points(x0, what: str) -> np.ndarray:
    x0 = np.asarray(x0, dtype=float)
    if x0.ndim == 1:
        x0 = x0[None, :]
    if x0.ndim != 2 or x0.shape[0] == 0:
        raise ValueError(f"{what} must be a vector or an array of shape (N, n), got {x0.shape}")
    if not np.all(np.isfinite(x0)):
        raise ValueError(f"{what} must be finite")
    return x0
