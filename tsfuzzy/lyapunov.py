# lyapunov.py - Lyapunov families: their variables and their terms in the pair blocks
"""Lyapunov families: the Lyapunov variables of a design and the core of its pair blocks.

A design's pair block ``T_km`` (see :mod:`tsfuzzy.criteria`) is the core
that the Lyapunov family writes for the closed-loop product ``M_km`` of the
control law (:mod:`tsfuzzy.laws`), plus the terms and Schur columns of the
criteria.  Criteria see the family only through ``v.X`` (the matrix the
core is written in) and ``v.closed_loop(ts, k, m)``, so a new family adds
no line to any criterion.

Writing a family
----------------
A family is a subclass of :class:`LyapunovFamily` that provides:

``variables(lmi, ts)``
    Create its decision variables with the :class:`~tsfuzzy.lmi.LMIProblem`
    and return the matrix ``X`` in which the criteria are written (for the
    quadratic family ``X = P^-1``).
``normalisation(v, homogeneous)``
    Its own constraints as ``(name, M, strict)`` meaning ``M >= 0`` (or
    ``> 0``): positivity of ``V``, or ``X >= I`` when every criterion is
    homogeneous in the variables (then scaling loses nothing).
``pair_core(ts, v, M, k, m)``
    The core of the pair block for the closed-loop product ``M = M_km``:
    ``(H, next_row)`` with ``H`` the (n x n) block of ``x`` and
    ``next_row`` None in continuous time (``H = M + M'``: ``V' < 0``), or
    the row of ``x[k+1]`` in discrete time (``H = -X``, ``next_row = M``:
    ``V(x[k+1]) < V(x[k])`` by a Schur complement).
``matrix(X)`` and ``variables_at(P)``
    The Lyapunov matrix from the variable's value, and back (the
    certificate rebuilds every LMI from the public ``P`` of a controller).

A family must be sound: every LMI it writes, evaluated by the certificate at
the returned point, must imply ``V > 0`` and the decrease of ``V`` along the
closed loop for every convex weight vector that the relaxation covers.

"""

from __future__ import annotations

import numpy as np

from .lmi import Affine, LMIProblem

__all__ = ['LyapunovFamily', 'QuadraticLyapunov', 'quadratic', 'resolve_lyapunov']


class LyapunovFamily:
    """Base class of Lyapunov families (the contract is in :mod:`tsfuzzy.lyapunov`).

    Examples
    --------
    >>> import tsfuzzy
    >>> isinstance(tsfuzzy.quadratic, LyapunovFamily)
    True
    """

    #: Name shown in the controller and its messages.
    name = "lyapunov"

    def variables(self, lmi: LMIProblem, ts) -> Affine:
        raise NotImplementedError

    def normalisation(self, v, homogeneous: bool) -> list:
        raise NotImplementedError

    def pair_core(self, ts, v, M, k: int, m: int) -> tuple:
        raise NotImplementedError

    def matrix(self, X: np.ndarray) -> np.ndarray:
        raise NotImplementedError

    def variables_at(self, P: np.ndarray) -> np.ndarray:
        raise NotImplementedError

    def __repr__(self) -> str:
        return f"{type(self).__name__}()"


class QuadraticLyapunov(LyapunovFamily):
    """One common quadratic Lyapunov function ``V(x) = x' P x``, written in ``X = P^-1``.

    Continuous time: ``V' < 0`` is ``M_km + M_km' < 0`` with ``M_km = A_k X -
    B_k Y_m`` (congruence by ``X``).  Discrete time: ``V(x[k+1]) < V(x[k])``
    is ``[[-X, M_km'], [M_km, -X]] < 0`` (Schur complement).

    Examples
    --------
    >>> import numpy as np
    >>> from tsfuzzy.criteria import SynthesisVariables
    >>> v = SynthesisVariables(np.eye(2), [np.zeros((1, 2))])
    >>> H, nxt = quadratic.pair_core(None, v, np.array([[-1.0, 2.0], [0.0, -3.0]]), 0, 0)
    >>> H.tolist(), nxt is None
    ([[-2.0, 2.0], [2.0, -6.0]], True)
    """

    name = "quadratic"

    def variables(self, lmi, ts):
        return lmi.symmetric(ts.A.shape[1])

    def normalisation(self, v, homogeneous):
        n = v.X.shape[0]
        if homogeneous:     # scale invariant: X >= I and margin 1 lose nothing
            return [("X >= I (normalisation)", v.X - np.eye(n), False)]
        return [("X > 0", v.X, True)]

    def pair_core(self, ts, v, M, k, m):
        if ts is not None and ts.isdtime(strict=True):
            return -v.X, M
        return M + M.T, None

    def matrix(self, X):
        return _sym(np.linalg.inv(X))

    def variables_at(self, P):
        return _sym(np.linalg.inv(P))

    def evaluate(self, P: np.ndarray, x) -> np.ndarray:
        """``V(x) = x' P x`` at one point or N points (rows).

        Examples
        --------
        >>> float(quadratic.evaluate(np.diag([1.0, 2.0]), [1.0, 1.0]))
        3.0
        """
        x = np.asarray(x, dtype=float)
        return np.einsum('...i,ij,...j->...', x, P, x)


#: The default family: one common quadratic Lyapunov function.
quadratic = QuadraticLyapunov()

_FAMILIES = {'quadratic': quadratic}


def resolve_lyapunov(lyapunov: str | LyapunovFamily) -> LyapunovFamily:
    """The Lyapunov family of a name or an instance.

    Parameters
    ----------
    lyapunov : str or LyapunovFamily
        ``"quadratic"`` or a family object.

    Returns
    -------
    LyapunovFamily

    Examples
    --------
    >>> resolve_lyapunov('quadratic').name
    'quadratic'
    >>> resolve_lyapunov('fuzzy')
    Traceback (most recent call last):
    ...
    ValueError: unknown Lyapunov family 'fuzzy'; use one of ['quadratic'] or a LyapunovFamily

    """
    if isinstance(lyapunov, LyapunovFamily):
        return lyapunov
    if isinstance(lyapunov, str) and lyapunov in _FAMILIES:
        return _FAMILIES[lyapunov]
    raise ValueError(f"unknown Lyapunov family {lyapunov!r}; use one of {sorted(_FAMILIES)} or "
                     "a LyapunovFamily")


def _sym(M: np.ndarray) -> np.ndarray:
    return 0.5 * (M + M.T)
