# coordinates.py - the state coordinates a design is solved in, as one reduction
"""The change of state coordinates of a design: applied and inverted in one place.

Every design is solved in coordinates ``x = L x~`` where the Lyapunov matrix
of a Riccati surrogate is the identity (units and weight scales then do not
matter), and its solution is mapped back to the user's coordinates before it
is certified.  :class:`Coordinates` is that reduction, in the manner of
cvxpy's reductions: :meth:`Coordinates.riccati` applies it to a model and its
criteria, :meth:`Coordinates.invert` maps a solution back, and
:meth:`Coordinates.apply_point` maps a user's point in.

"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.linalg import solve_continuous_are, solve_discrete_are

from .conditions import decay_rate_of
from .conic import symmetric_part

__all__ = ['Coordinates', 'VertexModel']


@dataclass(repr=False)
class VertexModel:
    """The vertex matrices of a TS model in other coordinates (all its LMIs need).

    Examples
    --------
    >>> import numpy as np
    >>> vm = VertexModel(np.zeros((1, 2, 2)), np.ones((1, 2, 1)), 1, np.ones((1, 1), bool), True)
    >>> vm.isdtime(strict=True)
    False
    """

    A: np.ndarray
    B: np.ndarray
    nrules: int
    overlap: np.ndarray
    common_B: bool
    dt: float = 0.0
    rule_table: np.ndarray | None = None

    def __post_init__(self) -> None:
        if self.rule_table is None:
            self.rule_table = np.arange(self.nrules)[:, None]

    @property
    def ngains(self) -> int:
        """Number of measured rules (see :attr:`TSSystem.ngains <tsfuzzy.TSSystem.ngains>`)."""
        return self.rule_table.shape[0]

    def isdtime(self, strict: bool = False) -> bool:
        """True for a discrete-time model (python-control's convention)."""
        return bool(self.dt) and self.dt > 0


@dataclass(repr=False)
class Coordinates:
    """``x = L x~``, ``u = T u~``: a design's model and criteria in new coordinates.

    Attributes
    ----------
    user_ts, user_criteria
        The model and criteria as the user gave them.
    ts, criteria
        The same in the new coordinates (the same objects for the identity).
    L : ndarray, shape (n, n)
    T : ndarray, shape (m, m)

    Examples
    --------
    >>> import numpy as np, tsfuzzy
    >>> ts = tsfuzzy.TSSystem.from_vertices(np.array([[[0.0, 1.0], [2.0, -1.0]]]),
    ...                                     np.array([[0.0], [1.0]]), [])
    >>> coords = Coordinates.riccati(ts, (tsfuzzy.DecayRate(0.5),))
    >>> P, F, X = coords.apply_point(np.eye(2), np.ones((1, 1, 2)))
    >>> back = coords.invert(P, F, X, {})
    >>> bool(np.allclose(back[0], np.eye(2)) and np.allclose(back[1], 1.0))
    True
    """

    user_ts: object
    user_criteria: tuple
    ts: object
    criteria: tuple
    L: np.ndarray
    T: np.ndarray

    @classmethod
    def identity(cls, ts, criteria) -> Coordinates:
        """The user's own coordinates."""
        return cls(ts, tuple(criteria), ts, tuple(criteria), np.eye(ts.A.shape[1]),
                   np.eye(ts.B.shape[2]))

    @classmethod
    def riccati(cls, ts, criteria) -> Coordinates:
        """Coordinates in which a Riccati surrogate has ``P~ = I``.

        The surrogate is the LQR design of the average vertex model, shifted
        by the decay rate, weighted by the cost (or identities); ``L`` is the
        inverse transposed Cholesky factor of its ``P``.  In these
        coordinates the Lyapunov matrix of the design is of order one
        whatever the units of the states and the scale of the weights.  (The
        inputs keep their units: rescaling them to unit gain rows too made
        Clarabel fail on the AUV's general formulation.)  The identity where
        the surrogate or a criterion does not allow the change.
        """
        r, n, m = ts.B.shape
        identity = cls.identity(ts, criteria)
        weights = next((w for c in criteria if (w := c.surrogate_weights()) is not None), None)
        Q, R = weights if weights is not None else (np.eye(n), np.eye(m))
        R = float(np.trace(Q)) / n * np.eye(m) if R is None else R
        A, B = ts.A.mean(axis=0), ts.B.mean(axis=0)
        alpha = decay_rate_of(criteria)
        try:
            with np.errstate(all='ignore'):
                if ts.isdtime(strict=True):          # V[k+1] <= rho^2 V[k]: A / rho stable
                    rho = np.exp(-alpha * ts.dt)
                    P = symmetric_part(solve_discrete_are(A / rho, B / rho, Q, R))
                else:
                    P = symmetric_part(solve_continuous_are(A + alpha * np.eye(n), B, Q, R))
            L = np.linalg.inv(np.linalg.cholesky(P)).T
        except (np.linalg.LinAlgError, ValueError):
            return identity
        new = tuple(c.transformed(L) for c in criteria)
        if not np.all(np.isfinite(L)) or any(c is None for c in new):
            return identity
        Li = np.linalg.inv(L)
        vertices = VertexModel(Li @ ts.A @ L, Li @ ts.B, ts.nrules, ts.overlap, ts.common_B,
                               ts.dt if ts.isdtime(strict=True) else 0.0, ts.rule_table)
        return cls(ts, tuple(criteria), vertices, new, L, np.eye(m))

    @property
    def is_identity(self) -> bool:
        """True if the design is solved in the user's coordinates."""
        return self.ts is self.user_ts

    def invert(self, P: np.ndarray, gains: np.ndarray, X: np.ndarray, extra: dict):
        """``P``, gains, ``X`` and the criteria's variables in the user's coordinates.

        The criteria's variables are keyed by ``(id(criterion), name)``; the
        keys of the transformed criteria become those of the user's.
        """
        Li = np.linalg.inv(self.L)
        keys = {id(t): id(u) for t, u in zip(self.criteria, self.user_criteria, strict=True)}
        keys[None] = None           # the Lyapunov family's own variables (identity only)
        extra = {(keys[cid], name): val for (cid, name), val in extra.items() if cid in keys}
        return (symmetric_part(Li.T @ P @ Li), np.einsum('ij,kjl,lm->kim', self.T, gains, Li),
                symmetric_part(self.L @ X @ self.L.T), extra)

    def apply_point(self, P: np.ndarray, gains: np.ndarray):
        """``P``, gains and ``X`` of the user's coordinates in these."""
        Pd = symmetric_part(self.L.T @ P @ self.L)
        Fd = np.einsum('ij,kjl,lm->kim', np.linalg.inv(self.T), gains, self.L)
        return Pd, Fd, symmetric_part(np.linalg.inv(Pd))

