# laws.py - control laws: their variables and the closed loop they give
"""Control laws of a design: their variables and the closed-loop products of the pair blocks.

A law is a :class:`ControlLaw` that provides:

``variables(lmi, ts, criteria, formulation)``
    One gain variable per measured rule (``Y_i``, ``ts.ngains`` of them:
    every rule when all premises are measured), or a common one; with
    ``formulation="eliminated"`` a constant or a scaled constant that makes
    the variables disappear (see :func:`tsfuzzy.pdc`).
``closed_loop(ts, v, k, m)``
    The product ``M_km`` of the closed loop and the Lyapunov variable of
    the pair ``(k, m)``; the Lyapunov family (:mod:`tsfuzzy.lyapunov`)
    writes the pair block's core from it.
``gains(X, Y)`` and ``variables_at(gains, X)``
    The controller's gains from the variables' values, and back.
``control(gains, X, w, x)``
    The control at states ``x`` (rows) with weights ``w`` (rows).

The parallel distributed compensation ``u = -sum_k w_k F_k x``
(:data:`pdc_law`) is the law of quadratic designs; a fuzzy Lyapunov
function ``V = x' X(w)^-1 x`` goes with the non-PDC law ``u = -F(w) X(w)^-1
x`` (:data:`non_pdc_law`), whose closed-loop product ``A_k X_m - B_k F_m``
is the PDC one written in the rule's own ``X_m``.

"""

from __future__ import annotations

import numpy as np

__all__ = ['ControlLaw', 'PDCLaw', 'pdc_law', 'NonPDCLaw', 'non_pdc_law']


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

    def control(self, gains: np.ndarray, X: np.ndarray, w: np.ndarray,
                x: np.ndarray) -> np.ndarray:
        raise NotImplementedError

    def vertex_gains(self, gains: np.ndarray, X: np.ndarray) -> np.ndarray:
        """The state-feedback gain of each rule alone (``w = e_k``): ``u = -K_k x``."""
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
        _, n, m = ts.B.shape
        r = getattr(ts, 'ngains', ts.nrules)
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

    def control(self, gains, X, w, x):
        """``u = -sum_k w_k F_k x`` for rows of `w` and `x`.

        Examples
        --------
        >>> F = np.array([[[1.0, 0.0]], [[0.0, 2.0]]])
        >>> pdc_law.control(F, None, np.array([[0.5, 0.5]]), np.array([[1.0, 1.0]])).tolist()
        [[-1.5]]
        """
        return -np.einsum('nk,kij,nj->ni', w, gains, x)

    def vertex_gains(self, gains, X):
        return np.asarray(gains, dtype=float)


#: The parallel distributed compensation law (the default).
pdc_law = PDCLaw()


class NonPDCLaw(PDCLaw):
    """The non-PDC law ``u = -F(w) X(w)^-1 x``, ``F(w) = sum_k w_k F_k``, ``X(w) = sum_k w_k
    X_k`` (Guerra & Vermeiren, Automatica 40, 2004), with a fuzzy Lyapunov function ``V =
    x' X(w)^-1 x``.

    Its variables are the ``F_k`` themselves (general formulation only); the
    pair product ``A_k X_m - B_k F_m`` is PDC's written in the Lyapunov
    matrix of the gain's rule (:meth:`FuzzyLyapunov.pair_view
    <tsfuzzy.FuzzyLyapunov.pair_view>`).  With every ``X_k`` equal it is the
    PDC law with gains ``F_k X^-1``.

    Examples
    --------
    >>> F = np.array([[[1.0, 0.0]], [[0.0, 2.0]]])
    >>> X = np.array([np.eye(2), 2 * np.eye(2)])
    >>> non_pdc_law.control(F, X, np.array([[0.5, 0.5]]), np.array([[3.0, 3.0]])).tolist()
    [[-3.0]]
    """

    name = "non-pdc"

    def variables(self, lmi, ts, criteria, formulation):
        if formulation != 'general':
            raise ValueError("the non-PDC law has one gain per rule: formulation='general'")
        r, n, m = ts.B.shape
        return [lmi.full(m, n) for _ in range(r)]

    def gains(self, X, Y):
        return np.array([np.asarray(Yk, dtype=float) for Yk in Y])

    def variables_at(self, gains, X):
        return list(np.asarray(gains, dtype=float))

    def control(self, gains, X, w, x):
        Fw = np.einsum('nk,kij->nij', w, gains)
        Xw = np.einsum('nk,kij->nij', w, X)
        return -np.einsum('nij,nj->ni', Fw, np.linalg.solve(Xw, x[..., None])[..., 0])

    def vertex_gains(self, gains, X):
        """``K_k = F_k X_k^-1``.

        Examples
        --------
        >>> non_pdc_law.vertex_gains(np.ones((1, 1, 2)), 2 * np.eye(2)[None]).tolist()
        [[[0.5, 0.5]]]
        """
        return np.array([np.linalg.solve(Xk.T, F.T).T for F, Xk in zip(gains, X, strict=True)])


#: The non-PDC law of fuzzy Lyapunov designs.
non_pdc_law = NonPDCLaw()
