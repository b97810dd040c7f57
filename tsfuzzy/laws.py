# laws.py - control laws: their variables and the closed loop they give
"""Control laws of a design: their variables and the closed-loop products of the pair blocks.

A law is a :class:`ControlLaw` that provides:

``variables(lmi, ts, criteria, formulation)``
    One gain variable per rule (``Y_k``), or a common one; with
    ``formulation="eliminated"`` a constant or a scaled constant that makes
    the variables disappear (see :func:`tsfuzzy.pdc`).
``closed_loop(ts, v, k, m)``
    The product ``M_km`` of the closed loop and the Lyapunov variable of
    the pair ``(k, m)``; the Lyapunov family (:mod:`tsfuzzy.lyapunov`)
    writes the pair block's core from it.
``gains(X, Y)`` and ``variables_at(gains, X)``
    The controller's gains from the variables' values, and back.

The parallel distributed compensation ``u = -sum_k w_k F_k x`` is the law
of every design today (:data:`pdc_law`).

"""

from __future__ import annotations

import numpy as np

__all__ = ['ControlLaw', 'PDCLaw', 'pdc_law']


class ControlLaw:
    """Base class of control laws (the contract is in :mod:`tsfuzzy.laws`).

    Examples
    --------
    >>> import tsfuzzy
    >>> isinstance(tsfuzzy.pdc_law, ControlLaw)
    True
    """

    name = "law"

    def variables(self, lmi, ts, criteria, formulation: str) -> list:
        raise NotImplementedError

    def closed_loop(self, ts, v, k: int, m: int):
        raise NotImplementedError

    def gains(self, X: np.ndarray, Y: list) -> np.ndarray:
        raise NotImplementedError

    def variables_at(self, gains: np.ndarray, X: np.ndarray) -> list:
        raise NotImplementedError

    def __repr__(self) -> str:
        return f"{type(self).__name__}()"


class PDCLaw(ControlLaw):
    """Parallel distributed compensation ``u = -sum_k w_k F_k x``, in ``Y_k = F_k X``.

    The pair product is ``M_km = A_k X - B_k Y_m`` (rule ``k`` of the plant
    under gain ``m``).  In the eliminated formulation (common B, single
    relaxation) every ``Y_k`` is one optimal common gain: ``R^-1 B'`` with a
    cost criterion that provides ``optimal_gain``, else ``sigma B' / 2``
    (Finsler's lemma, ``sigma`` a scalar variable).

    Examples
    --------
    >>> import numpy as np
    >>> X, Y = np.eye(2), [np.array([[1.0, 2.0]])]
    >>> pdc_law.gains(X, Y).tolist()
    [[[1.0, 2.0]]]
    """

    name = "pdc"

    def variables(self, lmi, ts, criteria, formulation):
        r, n, m = ts.B.shape
        if formulation == 'general':
            return [lmi.full(m, n) for _ in range(r)]
        cost = next((c for c in criteria if hasattr(c, 'optimal_gain')), None)
        Y = cost.optimal_gain(ts.B[0]) if cost is not None else lmi.scaled(0.5 * ts.B[0].T)
        return [Y] * r

    def closed_loop(self, ts, v, k, m):
        return ts.A[k] @ v.X - ts.B[k] @ v.Y[m]

    def gains(self, X, Y):
        return np.array([np.linalg.solve(X, np.asarray(Yk, dtype=float).T).T for Yk in Y])

    def variables_at(self, gains, X):
        return [F @ X for F in gains]


#: The parallel distributed compensation law (the default).
pdc_law = PDCLaw()
