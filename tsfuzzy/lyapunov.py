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
``pair_core(ts, v, M, k, m, j)``
    The core of the pair block for the closed-loop product ``M = M_km``:
    ``(H, next_row, next_X)`` with ``H`` the (n x n) block of ``x`` and
    ``next_row`` None in continuous time (``H = M + M'``: ``V' < 0``), or
    the row of ``x[k+1]`` in discrete time (``H = -X``, ``next_row = M``,
    ``next_X = X``: ``V(x[k+1]) < V(x[k])`` by a Schur complement); ``j`` is
    one of ``outer(ts)``.
``outer(ts)``
    The indices over which the relaxed double sum is repeated: ``(None,)``,
    or the rules of the next step's weights for a discrete fuzzy function.
``pair_view(v, k, m)``
    The variables the criteria see in the pair ``(k, m)``: ``v`` itself, or
    ``v`` with ``X`` the matrix of rule ``m``.
``rule_views(v)``
    The variables the criteria's own constraints must hold for: ``[v]``, or
    one view per rule (an LMI affine in ``X`` that holds at every ``X_k``
    holds at their convex combinations).
``setup(lmi, ts, v)`` and ``constraints(ts, v)``
    Further variables (kept in ``v.extra`` under ``(None, name)``) and the
    constraints ``(name, M)`` meaning ``M >= 0`` that soundness needs (the
    certificate re-checks them).
``matrix(X)`` and ``variables_at(P)``
    The Lyapunov matrix from the variable's value, and back (the
    certificate rebuilds every LMI from the public ``P`` of a controller).
``controller_lyapunov(ctrl, x, s)``
    ``V(x)`` of a controller of the family.

For stability analysis (:func:`tsfuzzy.is_stable`), written in the P form
of the literature:

``analysis_variables(lmi, ts)``
    A dict of its variables (matrices or lists of matrices).
``analysis_constraints(ts, var, gains, relax)``
    Every constraint ``(name, M, sense)`` (sense '<0', '<=0' or '>=0') on
    those variables, symbolic or numeric alike: positivity of ``V`` and the
    relaxed decrease conditions.  They must be homogeneous in the variables.
``evaluate(var, x, w)``
    ``V(x)`` from the variables' values and the weights at ``x``.

A family must be sound: every LMI it writes, evaluated by the certificate at
the returned point, must imply ``V > 0`` and the decrease of ``V`` along the
closed loop for every convex weight vector that the relaxation covers.

"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import replace

import numpy as np

from .conic import symmetric_part
from .laws import non_pdc_law, pdc_law
from .lmi import Affine, LMIProblem, bmat
from .relaxations import polya_multi, relax_rules

__all__ = ['LyapunovFamily', 'QuadraticLyapunov', 'quadratic', 'FuzzyLyapunov',
           'resolve_lyapunov', 'stability_blocks', 'closed_loop_matrix', 'SLACK', 'RATE_BOUND']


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
    #: True if designs may be solved in the Riccati coordinates of
    #: :class:`tsfuzzy.coordinates.Coordinates` (the family's variables and
    #: its law's gains transform like the quadratic PDC ones).
    transformable = True

    def variables(self, lmi: LMIProblem, ts) -> Affine:
        raise NotImplementedError

    def normalisation(self, v, homogeneous: bool) -> list:
        raise NotImplementedError

    def pair_core(self, ts, v, M, k: int, m: int, j=None) -> tuple:
        raise NotImplementedError

    def outer(self, ts) -> tuple:
        return (None,)

    def pair_view(self, v, k: int, m: int):
        return v

    def rule_views(self, v) -> list:
        return [v]

    def setup(self, lmi: LMIProblem, ts, v) -> None:
        """Create the family's further variables (none by default)."""

    #: The control law of the family's designs.
    law = pdc_law

    def check_design(self, ts, criteria, relaxation: str, formulation: str) -> None:
        """Refuse a design the family cannot certify (ValueError naming the culprit)."""

    def constraints(self, ts, v) -> list:
        return []

    def matrix(self, X: np.ndarray) -> np.ndarray:
        raise NotImplementedError

    def variables_at(self, P: np.ndarray) -> np.ndarray:
        raise NotImplementedError

    def analysis_variables(self, lmi: LMIProblem, ts) -> dict:
        raise NotImplementedError

    def analysis_constraints(self, ts, var: dict, gains, relax) -> list:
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
    >>> H, nxt, _ = quadratic.pair_core(None, v, np.array([[-1.0, 2.0], [0.0, -3.0]]), 0, 0)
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

    def pair_core(self, ts, v, M, k, m, j=None):
        if ts is not None and ts.isdtime(strict=True):
            return -v.X, M, v.X
        return M + M.T, None, None

    def matrix(self, X):
        return symmetric_part(np.linalg.inv(X))

    def variables_at(self, P):
        return symmetric_part(np.linalg.inv(P))

    def controller_lyapunov(self, ctrl, x, s=None) -> np.ndarray:
        return self.evaluate(ctrl.P, x)

    def evaluate(self, P, x, w=None) -> np.ndarray:
        """``V(x) = x' P x`` at one point or N points (rows); `P` a matrix or the
        analysis variables ``{'P': P}`` (the weights `w` are not needed).

        Examples
        --------
        >>> float(quadratic.evaluate(np.diag([1.0, 2.0]), [1.0, 1.0]))
        3.0
        """
        P = P['P'] if isinstance(P, dict) else P
        x = np.asarray(x, dtype=float)
        return np.einsum('...i,ij,...j->...', x, P, x)

    def analysis_variables(self, lmi, ts):
        return {'P': lmi.symmetric(ts.A.shape[1])}

    def analysis_constraints(self, ts, var, gains, relax):
        """``P > 0`` and the relaxed ``T_km`` of :func:`tsfuzzy.stability_blocks`.

        Examples
        --------
        >>> import tsfuzzy
        >>> ts = tsfuzzy.TSSystem.from_vertices(np.array([[[-1.0]]]), np.array([[1.0]]), [])
        >>> [(n, M.tolist(), s) for n, M, s in
        ...  quadratic.analysis_constraints(ts, {'P': np.eye(1)}, None, tsfuzzy.single)]
        [('P > 0', [[1.0]], '>0'), ('T[0,0]', [[-2.0]], '<0')]
        """
        T = stability_blocks(ts, var['P'], gains)
        return [("P > 0", var['P'], '>0')] + _senses(relax_rules(relax, T, ts))


#: The default family: one common quadratic Lyapunov function.
quadratic = QuadraticLyapunov()

#: Key of a fuzzy Lyapunov design's slack matrix ``R`` among the variables.
SLACK = (None, 'R')
#: Key of the bound ``S >= sum_k phi_k (X_k + R)`` of ``-X'`` among the variables (one
#: matrix in every pair block instead of all the ``X_k``: sparse conic data).
RATE_BOUND = (None, 'S')


class FuzzyLyapunov(LyapunovFamily):
    """A fuzzy Lyapunov function ``V(x) = x' P(w) x``, ``P(w) = sum_k w_k P_k``.

    Continuous time (Tanaka, Hori & Wang, IEEE TFS 11(4), 2003), in the slack
    form of Mozelli, Palhares & Avellar (Inf. Sci. 179, 2009): with
    ``|dw_k/dt| <= phi_k`` and ``sum_k dw_k/dt = 0``, for any symmetric ``R``
    with ``P_k + R >= 0``, ``x' P' x = sum_k (dw_k/dt) x'(P_k + R) x <= x' P_phi
    x``, ``P_phi = sum_k phi_k (P_k + R)``, so ``V' < 0`` follows from the sum
    over the weights of

    * inputs at zero: ``T_kl = A_k' P_l + P_l A_k + S`` (a double sum,
      relaxed like any other);
    * a PDC loop: ``T_kml = G_km' P_l + P_l G_km + S``, ``G_km = A_k -
      B_k F_m`` (a triple sum, relaxed by :func:`tsfuzzy.polya_multi` of the
      relaxation's Pólya degree, 0 for the others),

    with ``S >= P_phi`` a variable of its own (lossless; every block then
    holds one matrix instead of all the ``P_k``, which keeps the conic data
    sparse).

    ``P_k = P``, ``R = -P`` gives the quadratic conditions back: the family is
    never more conservative than :data:`quadratic`.  The bound on ``dw/dt``
    is an assumption of the conditions: it holds only in part of the state
    space, and :func:`tsfuzzy.lyapunov_region` computes the Lyapunov sublevel
    set where it is proven.

    Discrete time needs no bound (``phi`` may be None): ``V(x[k+1]) < V(x[k])``
    is, for every rule ``j`` of the next step's weights, the sum over the
    present weights of ``[[-P_l, G_km' P_j], [P_j G_km, -P_j]] < 0`` (Schur
    complement; after Guerra & Vermeiren, Automatica 40, 2004).

    Synthesis (:func:`tsfuzzy.pdc` with ``lyapunov=FuzzyLyapunov(phi)``) is
    written in the dual form ``V = x' X(w)^-1 x``, ``X(w) = sum_k w_k X_k``,
    with the non-PDC law ``u = -F(w) X(w)^-1 x`` (:data:`tsfuzzy.non_pdc_law`):
    with ``z = X(w)^-1 x``, ``V' = z'(M(w) + M(w)' - X')z``, ``M(w) = sum_km w_k
    w_m (A_k X_m - B_k F_m)``, and ``-X' <= sum_k phi_k (X_k + R)`` when
    ``X_k + R >= 0``: the pair blocks are the quadratic ones written in
    ``X_m`` plus ``S >= X_phi = sum_k phi_k (X_k + R)``, relaxed over ``(k, m)``.
    In discrete time, for every rule ``j`` of the next step,
    ``[[-X_m, M_km'], [M_km, -X_j]]`` (Guerra & Vermeiren 2004), with no
    bound.  Every ``X_k = X``, ``R = -X`` is the quadratic PDC design.

    Parameters
    ----------
    phi : float or sequence of float, optional
        Bounds ``phi_k >= 0`` of ``|dw_k/dt|`` (one for all rules, or one per
        rule); required in continuous time.

    Examples
    --------
    >>> fuzzy = FuzzyLyapunov(0.5)
    >>> fuzzy.phi_for(3).tolist(), fuzzy
    ([0.5, 0.5, 0.5], FuzzyLyapunov(phi=0.5))
    >>> FuzzyLyapunov(-1)
    Traceback (most recent call last):
    ...
    ValueError: FuzzyLyapunov: phi must be finite and >= 0, got -1

    """

    name = "fuzzy"
    transformable = False

    def __init__(self, phi=None) -> None:
        if phi is not None:
            arr = np.asarray(phi, dtype=float) if _numeric(phi) else None
            if arr is None or arr.ndim > 1 or not np.all(np.isfinite(arr)) or np.any(arr < 0):
                raise ValueError(f"FuzzyLyapunov: phi must be finite and >= 0, got {phi!r}")
            phi = float(arr) if arr.ndim == 0 else arr
        self.phi = phi

    def phi_for(self, r: int) -> np.ndarray:
        """The bounds ``phi_k`` of a model of `r` rules.

        Examples
        --------
        >>> FuzzyLyapunov([0.1, 0.2]).phi_for(2).tolist()
        [0.1, 0.2]
        """
        if self.phi is None:
            raise ValueError("FuzzyLyapunov: a continuous-time model needs phi, the bound of "
                             "|dw_k/dt| (e.g. FuzzyLyapunov(phi=tsfuzzy.membership_rate_bounds("
                             "ts).max()))")
        phi = np.broadcast_to(np.asarray(self.phi, dtype=float), (r,)) \
            if np.ndim(self.phi) == 0 else np.asarray(self.phi, dtype=float)
        if phi.shape != (r,):
            raise ValueError(f"FuzzyLyapunov: phi has {phi.size} entries but the model has {r} "
                             "rules; give one bound or one per rule")
        return phi

    def analysis_variables(self, lmi, ts):
        _require_measured(self, ts)
        n = ts.A.shape[1]
        var = {'P': [lmi.symmetric(n) for _ in range(ts.nrules)]}
        if not ts.isdtime(strict=True):
            var['R'] = lmi.symmetric(n)
            var['S'] = lmi.symmetric(n)
        return var

    def analysis_constraints(self, ts, var, gains, relax):
        """``P_k > 0``, ``P_k + R >= 0`` and the relaxed sums (see the class).

        Examples
        --------
        >>> import tsfuzzy
        >>> z = tsfuzzy.Premise('x0', (-1, 1))
        >>> A = np.array([[[-1.0]], [[-2.0]]])
        >>> ts = tsfuzzy.TSSystem.from_vertices(A, np.ones((1, 1)), [z])
        >>> var = {'P': [np.eye(1), 2 * np.eye(1)], 'R': -np.eye(1), 'S': np.eye(1)}
        >>> [(n, float(M[0, 0])) for n, M, _ in
        ...  FuzzyLyapunov(1.0).analysis_constraints(ts, var, None, tsfuzzy.pairwise)][-3:]
        [('T[0,0]', -1.0), ('T[1,1]', -7.0), ('T[0,1]+T[1,0]', -6.0)]
        """
        Ps, r = var['P'], ts.nrules
        out = [(f"P[{k}] > 0", P, '>0') for k, P in enumerate(Ps)]
        d = getattr(relax, 'd', 0)
        if ts.isdtime(strict=True):
            for j, Pj in enumerate(Ps):
                def T(*idx, Pj=Pj):
                    G = closed_loop_matrix(ts, gains, idx[0], idx[-2])
                    return bmat([[-1.0 * Ps[idx[-1]], G.T @ Pj], [Pj @ G, -1.0 * Pj]])
                out += [(f"next rule {j}: {name}", M, sense)
                        for name, M, sense in self._relaxed(T, ts, gains, relax, d)]
            return out
        R, S = var['R'], var['S']
        out += [(f"P[{k}] + R >= 0", P + R, '>=0') for k, P in enumerate(Ps)]
        out.append(("S >= sum_k phi_k (P_k + R)", S - _weighted(self.phi_for(r), Ps, R), '>=0'))

        def T(*idx):
            G = closed_loop_matrix(ts, gains, idx[0], idx[-2])
            PG = Ps[idx[-1]] @ G
            return PG + PG.T + S
        return out + self._relaxed(T, ts, gains, relax, d)

    @staticmethod
    def _relaxed(T, ts, gains, relax, d) -> list:
        """The double sum (no gains: plant rule, Lyapunov rule) relaxed by `relax`; the
        triple sum of a PDC loop by Pólya's conditions of degree `d`."""
        if gains is None:
            return _senses(relax(T, ts.nrules, ts.overlap))
        return _senses(polya_multi(T, ts.nrules, ts.overlap, 3, d))

    # --- synthesis: V = x' X(w)^-1 x with the non-PDC law ---------------

    law = non_pdc_law

    #: Criteria whose conditions keep their meaning with ``X(w)``: the pair
    #: blocks carry the bound of ``-X'``, and constraints affine in ``X`` that
    #: hold at every ``X_k`` hold at ``X(w)``.
    SUPPORTED = ('Stability', 'DecayRate', 'GuaranteedCost', 'InputBound', 'OutputBound',
                 'RegionContains')

    def check_design(self, ts, criteria, relaxation, formulation):
        """Refuse the single relaxation, the eliminated formulation and criteria whose
        conditions are not derivative conditions of ``V`` (PoleRegion's disc, HInfinity's
        columns of the next step).

        Examples
        --------
        >>> import tsfuzzy
        >>> FuzzyLyapunov(1.0).check_design(None, [tsfuzzy.PoleRegion(radius=5)], 'pairwise',
        ...                                 'general')       # doctest: +ELLIPSIS
        Traceback (most recent call last):
        ...
        ValueError: FuzzyLyapunov(phi=1.0) cannot certify PoleRegion(...): ...
        """
        for c in criteria:
            if type(c).__name__ not in self.SUPPORTED:
                raise ValueError(f"{self!r} cannot certify {c!r}: with X(w) its conditions are "
                                 "no longer conditions on V; use one of "
                                 f"{', '.join(self.SUPPORTED)}, or lyapunov='quadratic'")
        if relaxation == 'single':
            raise ValueError(f"relaxation 'single' is not sufficient for {self!r}: A_k X_m makes "
                             "the conditions a sum over pairs of rules; use 'pairwise', "
                             "'tuan2001' or tsfuzzy.polya(d)")
        if formulation == 'eliminated':
            raise ValueError(f"{self!r} designs one gain per rule: formulation='general'")
        _require_measured(self, ts)

    def variables(self, lmi, ts):
        return [lmi.symmetric(ts.A.shape[1]) for _ in range(ts.nrules)]

    def setup(self, lmi, ts, v):
        if not ts.isdtime(strict=True):
            v.extra[SLACK] = lmi.symmetric(ts.A.shape[1])
            v.extra[RATE_BOUND] = lmi.symmetric(ts.A.shape[1])

    def pair_view(self, v, k, m):
        return replace(v, X=v.X[m])

    def rule_views(self, v):
        return [replace(v, X=Xk) for Xk in v.X]

    def outer(self, ts):
        return tuple(range(ts.nrules)) if ts.isdtime(strict=True) else (None,)

    def pair_core(self, ts, v, M, k, m, j=None):
        if ts.isdtime(strict=True):
            return -v.X[m], M, v.X[j]
        return M + M.T + v.extra[RATE_BOUND], None, None

    def constraints(self, ts, v):
        if ts.isdtime(strict=True):
            return []
        R, S = v.extra[SLACK], v.extra[RATE_BOUND]
        return [(f"X[{k}] + R >= 0", Xk + R) for k, Xk in enumerate(v.X)] + \
            [("S >= sum_k phi_k (X_k + R)", S - _weighted(self.phi_for(len(v.X)), v.X, R))]

    def normalisation(self, v, homogeneous):
        n = v.X[0].shape[0]
        if homogeneous:
            return [(f"X[{k}] >= I (normalisation)", Xk - np.eye(n), False)
                    for k, Xk in enumerate(v.X)]
        return [(f"X[{k}] > 0", Xk, True) for k, Xk in enumerate(v.X)]

    def matrix(self, X):
        return np.array([symmetric_part(np.linalg.inv(Xk)) for Xk in X])

    def variables_at(self, P):
        return [symmetric_part(np.linalg.inv(Pk)) for Pk in P]

    def controller_lyapunov(self, ctrl, x, s=None) -> np.ndarray:
        """``V(x) = x' X(w)^-1 x`` of a non-PDC controller, at one point or N points."""
        x = np.asarray(x, dtype=float)
        w = np.atleast_2d(ctrl.ts.weights(x, s))
        xs = np.atleast_2d(x)
        Xw = np.einsum('nk,kij->nij', w, ctrl.X)
        V = np.einsum('ni,ni->n', xs, np.linalg.solve(Xw, xs[..., None])[..., 0])
        return V[0] if x.ndim == 1 else V

    def upper_matrix(self, P) -> np.ndarray:
        """A matrix ``U >= P_k`` for every k (a multiple of their mean)."""
        return _scaled_mean(np.asarray(P, dtype=float), upper=True)

    def evaluate(self, P, x, w) -> np.ndarray:
        """``V(x) = x' (sum_k w_k P_k) x`` at one point or N points (rows of `x` and `w`);
        `P` the matrices ``P_k`` (r, n, n) or the analysis variables ``{'P': [...]}``.

        Examples
        --------
        >>> P = np.array([np.eye(2), 3 * np.eye(2)])
        >>> float(FuzzyLyapunov(1.0).evaluate(P, [1.0, 1.0], [0.5, 0.5]))
        4.0
        """
        P = np.asarray(P['P'] if isinstance(P, dict) else P, dtype=float)
        x, w = np.asarray(x, dtype=float), np.asarray(w, dtype=float)
        return np.einsum('...i,...k,kij,...j->...', x, w, P, x)

    def lower_matrix(self, P) -> np.ndarray:
        """A matrix ``L <= P_k`` for every k, so that ``V(x) >= x' L x`` (a multiple of the
        mean of the ``P_k``).

        Examples
        --------
        >>> P = np.array([np.eye(2), np.diag([1.0, 3.0])])
        >>> FuzzyLyapunov(1.0).lower_matrix(P).round(6).tolist()
        [[0.5, 0.0], [0.0, 1.0]]
        """
        return _scaled_mean(np.asarray(P['P'] if isinstance(P, dict) else P, dtype=float),
                            upper=False)

    def __repr__(self) -> str:
        phi = self.phi.tolist() if isinstance(self.phi, np.ndarray) else self.phi
        return f"FuzzyLyapunov(phi={phi})"


_FAMILIES = {'quadratic': quadratic}


def stability_blocks(ts, P, gains=None) -> Callable:
    """``T(k, m)`` of the quadratic stability analysis, for a symbolic or a numeric ``P``.

    With ``G_km = A_k - B_k F_m`` (``G_k = A_k`` without gains): ``T_km = G_km' P +
    P G_km`` in continuous time, ``[[-P, G_km' P], [P G_km, -P]]`` in discrete time.

    Parameters
    ----------
    ts : TSSystem
    P : Affine or ndarray, shape (n, n)
    gains : ndarray, shape (ngains, m, n), optional
        PDC gains of the closed loop ``u = -sum_i h_i F_i x`` (one per measured rule;
        None: inputs at zero).

    Returns
    -------
    callable
        ``T(k, m)``, the pair block.

    Examples
    --------
    >>> import numpy as np, tsfuzzy
    >>> ts = tsfuzzy.TSSystem.from_vertices(np.array([[[-1.0]]]), np.array([[1.0]]), [])
    >>> stability_blocks(ts, np.eye(1))(0, 0).tolist()
    [[-2.0]]
    """
    discrete = ts.isdtime(strict=True)

    def T(k, m):
        G = closed_loop_matrix(ts, gains, k, m)
        if discrete:
            return bmat([[-1.0 * P, G.T @ P], [P @ G, -1.0 * P]])
        PG = P @ G
        return PG + PG.T
    return T


def closed_loop_matrix(ts, gains, k: int, m: int) -> np.ndarray:
    """``G_km = A_k - B_k F_m`` (``A_k`` without gains).

    Parameters
    ----------
    ts : TSSystem
    gains : ndarray, shape (ngains, m, n), or None
    k, m : int
        Plant rule and gain (measured rule).

    Returns
    -------
    ndarray, shape (n, n)

    Examples
    --------
    >>> import tsfuzzy
    >>> ts = tsfuzzy.TSSystem.from_vertices(np.array([[[1.0]]]), np.array([[2.0]]), [])
    >>> closed_loop_matrix(ts, np.array([[[1.5]]]), 0, 0).tolist()
    [[-2.0]]
    """
    return ts.A[k] if gains is None else ts.A[k] - ts.B[k] @ gains[m]


def _require_measured(family, ts) -> None:
    """Refuse a family whose ``X(w)`` needs the weights of unmeasured premises."""
    if ts is not None and getattr(ts, 'ngains', ts.nrules) != ts.nrules:
        raise ValueError(f"{family!r} needs every rule weight, but the model has premises "
                         "the controller cannot measure (ts.measured); use "
                         "lyapunov='quadratic'")


def _scaled_mean(P: np.ndarray, upper: bool) -> np.ndarray:
    """``c mean_k P_k`` with ``c`` the largest (`upper`) or smallest eigenvalue of
    ``mean^-1/2 P_k mean^-1/2`` over k: above (or below) every ``P_k``."""
    mean = P.mean(axis=0)
    w, V = np.linalg.eigh(mean)
    half = V @ np.diag(w ** -0.5) @ V.T
    eigs = [np.linalg.eigvalsh(half @ Pk @ half) for Pk in P]
    c = max(float(e[-1]) for e in eigs) if upper else min(float(e[0]) for e in eigs)
    return c * mean


def _weighted(phi: np.ndarray, Ms: list, R):
    """``sum_k phi_k (M_k + R)`` (Affine or numeric)."""
    return sum((phi[k] * (M + R) for k, M in enumerate(Ms) if phi[k] != 0), 0.0 * (Ms[0] + R))


def _senses(constraints: list) -> list:
    """A relaxation's ``(name, M, strict)`` as ``(name, M, '<0' or '<=0')``."""
    return [(name, M, '<0' if strict else '<=0') for name, M, strict in constraints]


def _numeric(value) -> bool:
    try:
        np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        return False
    return True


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
    >>> resolve_lyapunov('fuzzy')       # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    ValueError: unknown Lyapunov family 'fuzzy'; use one of ['quadratic'] or a LyapunovFamily ...

    """
    if isinstance(lyapunov, LyapunovFamily):
        return lyapunov
    if isinstance(lyapunov, str) and lyapunov in _FAMILIES:
        return _FAMILIES[lyapunov]
    raise ValueError(f"unknown Lyapunov family {lyapunov!r}; use one of {sorted(_FAMILIES)} or "
                     "a LyapunovFamily (e.g. tsfuzzy.FuzzyLyapunov(phi))")

