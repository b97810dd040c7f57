# conditions.py - the LMIs of one design: criteria x Lyapunov family x law x relaxation
"""The conditions of one design: pair blocks, relaxed constraints, the LMI problem.

One function writes every LMI of a design, for the solver (on
:class:`~tsfuzzy.lmi.Affine` variables) and for the certificate (on numpy
arrays) alike:

* :func:`pair_block` -- ``T_km``: the Lyapunov family's core for the
  control law's closed-loop product, the criteria's terms and Schur columns;
* :func:`design_constraints` -- the relaxation applied to the ``T_km`` and to
  the criteria's own pair families, and the criteria's own constraints;
* :func:`assemble` -- the :class:`~tsfuzzy.lmi.LMIProblem` of a design: the
  variables of the family, the law and the criteria, the constraints, the
  normalisation and the objective.

"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from ._doc import TWO_RULE_EXAMPLE, insert_at_examples
from .criteria import BoundedDisturbance, DecayRate, PoleRegion, SynthesisVariables
from .laws import ControlLaw, pdc_law
from .lmi import Affine, LMIProblem, bmat
from .lyapunov import LyapunovFamily, quadratic
from .relaxations import relax_rules

__all__ = ['pair_block', 'design_constraints', 'assemble', 'resolve_formulation',
           'cost_bound', 'decay_rate_of', 'GAIN_BOUND']

#: Key of the gain-bound variable (the objective of designs without one of their own).
GAIN_BOUND = (None, 'gain bound')


@insert_at_examples(TWO_RULE_EXAMPLE, before=False)
def pair_block(ts, criteria, v: SynthesisVariables, k: int, m: int, fold: bool = False,
               lyapunov: LyapunovFamily = quadratic, j=None) -> Affine | np.ndarray:
    """The pair block ``T_km`` of the given criteria (Affine or ndarray).

    ``T_km = [[Ups_km + terms, C_1, ...], [C_1', -D_1, ...], ...]`` with
    ``Ups_km`` the Lyapunov family's core for the law's closed-loop product
    ``M_km`` (quadratic and PDC: ``A_k X + X A_k' - B_k Y_m - Y_m' B_k'``).
    With `fold`, Schur columns that are constant are folded into the first
    block, ``H + C D^-1 C'``: for the block alone an exact equivalence
    (``D > 0``), but not for sums of blocks, so it is used only with the
    single-sum relaxation of the eliminated formulation.

    Parameters
    ----------
    ts : TSSystem
    criteria : sequence of Criterion
    v : SynthesisVariables
        Symbolic or numeric variables (and the control law).
    k, m : int
        The rule pair.
    fold : bool
        Fold constant Schur columns.
    lyapunov : LyapunovFamily
        The Lyapunov family (default quadratic).
    j : optional
        One of the family's ``outer(ts)`` indices (the next step's rule of a
        discrete fuzzy Lyapunov function).

    Returns
    -------
    Affine or ndarray

    Examples
    --------
    >>> from tsfuzzy.criteria import SynthesisVariables
    >>> v = SynthesisVariables(np.eye(2), [np.zeros((1, 2))] * 2)
    >>> T = pair_block(ts, [tsfuzzy.DecayRate(0.5)], v, 0, 0)
    >>> T.tolist()                      # A_0 + A_0' + 2 alpha I with X = I, Y = 0
    [[5.0, -9.0], [-9.0, 1.0]]

    """
    view = lyapunov.pair_view(v, k, m)
    M = view.closed_loop(ts, k, m)
    H, nxt, Xnext = lyapunov.pair_core(ts, v, M, k, m, j)
    for c in criteria:
        for term in c.pair_terms(ts, view, k, m):
            H = H + term
    cols = []
    for c in criteria:
        for C, D in c.pair_columns(ts, view, k, m):
            if not fold or isinstance(C, Affine):
                cols.append((C, D))
            else:
                H = H + C @ np.linalg.solve(D, C.T)
    if nxt is not None:     # [[H, M'], [M, -X]]: x[k] and x[k+1] rows, then the columns
        later = [col for c in criteria for col in c.pair_columns_next(ts, view, k, m)]
        cols = [(C, D, 0) for C, D in cols] + [(C, D, 1) for C, D in later]
        head = [[H, nxt.T] + [C if r == 0 else None for C, _, r in cols],
                [nxt, -Xnext] + [C if r == 1 else None for C, _, r in cols]]
        return bmat(head + [[C.T if r == 0 else None, C.T if r == 1 else None]
                            + [-D if j == i else None for j in range(len(cols))]
                            for i, (C, D, r) in enumerate(cols)])
    if not cols:
        return H
    rows = [[H] + [C for C, _ in cols]]
    for i, (C, D) in enumerate(cols):
        rows.append([C.T] + [-D if j == i else None for j in range(len(cols))])
    return bmat(rows)


@insert_at_examples(TWO_RULE_EXAMPLE, before=False)
def design_constraints(ts, criteria, relax: Callable, v: SynthesisVariables,
                       fold: bool = False, lyapunov: LyapunovFamily = quadratic) -> list:
    """Every constraint of a design as ``(name, M, sense)``, sense '<0', '<=0' or '>=0'.

    The relaxation turns the pair blocks ``T_km`` and each criterion's own
    pair families (:meth:`Criterion.pair_lmis`) into constraints; the
    criteria's own constraints follow.  The Lyapunov family's normalisation
    is not among them (see :func:`assemble`).

    Parameters
    ----------
    ts : TSSystem
    criteria : sequence of Criterion
    relax : callable
        A relaxation (:mod:`tsfuzzy.relaxations`).
    v : SynthesisVariables
    fold : bool
        See :func:`pair_block`.
    lyapunov : LyapunovFamily

    Returns
    -------
    list of (str, matrix, str)

    Examples
    --------
    >>> from tsfuzzy.criteria import SynthesisVariables
    >>> v = SynthesisVariables(np.eye(2), [np.zeros((1, 2))] * 2)
    >>> [name for name, _, _ in design_constraints(ts, [tsfuzzy.Stability()],
    ...                                            tsfuzzy.single, v)]
    ['T[0,0]', 'T[1,1]']

    """
    out = []
    outer = lyapunov.outer(ts)
    for j in outer:
        cache = {}

        def T(k, m, j=j, cache=cache):
            if (k, m) not in cache:
                cache[(k, m)] = pair_block(ts, criteria, v, k, m, fold, lyapunov, j)
            return cache[(k, m)]
        prefix = "" if len(outer) == 1 else f"next rule {j}: "
        out += [(prefix + name, M, '<0' if strict else '<=0')
                for name, M, strict in relax_rules(relax, T, ts)]
    for c in criteria:                  # a criterion's own pair families, relaxed alike
        blocks: dict = {}

        def family(k, m, c=c, blocks=blocks):
            if (k, m) not in blocks:
                blocks[(k, m)] = c.pair_lmis(ts, lyapunov.pair_view(v, k, m), k, m)
            return blocks[(k, m)]
        for i, (label, _) in enumerate(family(0, 0)):
            out += [(f"{label}: {name}", M, '<0' if strict else '<=0')
                    for name, M, strict in relax_rules(
                        relax, lambda k, m, i=i: family(k, m)[i][1], ts)]
    views = lyapunov.rule_views(v)
    for c in criteria:
        for idx, view in enumerate(views):
            suffix = "" if len(views) == 1 else f" (X[{idx}])"
            out += [(name + suffix, M, '>=0') for name, M in c.constraints(ts, view)]
    out += [(name, M, '>=0') for name, M in lyapunov.constraints(ts, v)]
    return out


def assemble(ts, criteria, relax: Callable, formulation: str, gain_bound: bool = True,
             lyapunov: LyapunovFamily = quadratic, law: ControlLaw = pdc_law) -> tuple:
    """The LMI problem of a design: ``(lmi, variables, homogeneous)``.

    Without an objective of their own, the criteria minimise a bound on the
    gains (unless `gain_bound` is False, as for phase I).

    Parameters
    ----------
    ts : TSSystem
    criteria : sequence of Criterion
    relax : callable
        A relaxation.
    formulation : {"general", "eliminated"}
    gain_bound : bool
        Minimise a gain bound when no criterion has an objective.
    lyapunov : LyapunovFamily
    law : ControlLaw

    Returns
    -------
    (LMIProblem, SynthesisVariables, bool)
        The problem, its variables, and whether every criterion is
        homogeneous in them.

    Examples
    --------
    >>> import numpy as np, tsfuzzy
    >>> ts = tsfuzzy.TSSystem.from_vertices(np.array([[[1.0]]]), np.array([[1.0]]), [])
    >>> lmi, v, homogeneous = assemble(ts, [tsfuzzy.Stability()], tsfuzzy.single, 'general')
    >>> [name for name, _, _ in lmi.constraints], homogeneous
    (['T[0,0]', 'X >= I (normalisation)', 'gain bound'], True)
    """
    lmi = LMIProblem()
    X = lyapunov.variables(lmi, ts)
    v = SynthesisVariables(X, [], law=law)
    v.Y = law.variables(lmi, ts, criteria, formulation)
    lyapunov.setup(lmi, ts, v)
    for c in criteria:
        c.setup(lmi, ts, lyapunov.rule_views(v)[0])
    for name, M, sense in design_constraints(ts, criteria, relax, v,
                                             formulation == 'eliminated', lyapunov):
        if sense == '>=0':
            lmi.psd(M, name)
        else:
            lmi.psd(-M, name, strict=sense == '<0')
    homogeneous = all(c.homogeneous for c in criteria)
    for name, M, strict in lyapunov.normalisation(v, homogeneous):
        lmi.psd(M, name, strict=strict)
    objectives = [obj for c in criteria if (obj := c.objective(v)) is not None]
    if objectives:                  # several (a cost and an L2 gain): their sum
        lmi.minimize(sum(objectives[1:], objectives[0]))
    elif gain_bound:
        v.extra[GAIN_BOUND] = _gain_bound(lmi, lyapunov.rule_views(v))
        lmi.minimize((1.0 / v.Y[0].shape[0]) * LMIProblem.trace(v.extra[GAIN_BOUND]))
    return lmi, v, homogeneous


def resolve_formulation(ts, criteria, relaxation: str, formulation: str) -> str:
    """``'general'`` or ``'eliminated'`` for a design (``'auto'`` resolved).

    Parameters
    ----------
    ts : TSSystem
    criteria : sequence of Criterion
    relaxation : str
        The relaxation's name.
    formulation : {"auto", "general", "eliminated"}

    Returns
    -------
    str

    Examples
    --------
    >>> import numpy as np, tsfuzzy
    >>> ts = tsfuzzy.TSSystem.from_vertices(np.array([[[1.0]]]), np.array([[1.0]]), [])
    >>> resolve_formulation(ts, [tsfuzzy.Stability()], 'single', 'auto')
    'eliminated'
    """
    exact = ts.common_B and relaxation == 'single' and not ts.isdtime(strict=True) and \
        all(c.eliminable for c in criteria)
    if formulation == 'auto':
        return 'eliminated' if exact else 'general'
    if formulation == 'eliminated' and not exact:
        raise ValueError("formulation 'eliminated' is exact only for a common B, the 'single' "
                         "relaxation and criteria without per-rule gain constraints "
                         "(InputBound); use formulation='general'")
    if formulation not in ('general', 'eliminated'):
        raise ValueError(f"unknown formulation {formulation!r}; use 'auto', 'general' or "
                         "'eliminated'")
    return formulation


def cost_bound(criteria, P: np.ndarray, values: dict | None = None) -> float | None:
    """The cost bound the design's cost criterion certifies at ``P`` (None without one).

    For the rule matrices ``P_k = X_k^-1`` of a fuzzy Lyapunov design, the
    largest of their bounds (``x0' X(w)^-1 x0 <= max_k x0' X_k^-1 x0``).

    Parameters
    ----------
    criteria : sequence of Criterion
    P : ndarray, shape (n, n) or (r, n, n)
    values : dict, optional
        The criteria's own variables, keyed like ``v.extra`` (the ``gamma`` of a
        :class:`~tsfuzzy.LevelCost`).

    Returns
    -------
    float or None

    Examples
    --------
    >>> import numpy as np, tsfuzzy
    >>> cost = tsfuzzy.GuaranteedCost(np.eye(2), np.eye(1), x0=[1.0, 2.0])
    >>> cost_bound([tsfuzzy.DecayRate(0.1), cost], np.diag([1.0, 3.0]))
    13.0
    >>> level = tsfuzzy.LevelCost(np.eye(2), np.eye(1), x0=[1.0, 2.0])
    >>> cost_bound([level], np.diag([1.0, 3.0]), {(id(level), 'gamma'): np.array([[2.0]])})
    26.0
    """
    values = {} if values is None else values
    P = np.asarray(P, dtype=float)    # rule matrices of a fuzzy Lyapunov function: the worst
    for c in criteria:
        bounds = [c.cost_bound(Pk, values) for Pk in (P if P.ndim == 3 else P[None])]
        if bounds[0] is not None:
            return max(bounds)
    return None


def decay_rate_of(criteria) -> float:
    """The decay rate of ``V`` the criteria certify: the largest of a DecayRate's alpha, a
    continuous-time PoleRegion's half-plane alpha (its LMI ``M + M' + 2 alpha X < 0`` is
    the decay condition itself) and a BoundedDisturbance's alpha (its rate without
    disturbance); 0 without any.

    Parameters
    ----------
    criteria : sequence of Criterion

    Returns
    -------
    float

    Examples
    --------
    >>> import tsfuzzy
    >>> decay_rate_of([tsfuzzy.Stability(), tsfuzzy.DecayRate(0.3)])
    0.3
    >>> decay_rate_of([tsfuzzy.PoleRegion(alpha=0.4, radius=10)])
    0.4
    """
    rates = [c.alpha for c in criteria if isinstance(c, DecayRate)]
    rates += [c.alpha for c in criteria
              if isinstance(c, PoleRegion) and c.alpha is not None and c.alpha > 0]
    rates += [c.alpha for c in criteria if isinstance(c, BoundedDisturbance)]
    return max(rates, default=0.0)


def _gain_bound(lmi, views) -> Affine:
    """``t I`` with ``[[X, Y_k'], [Y_k, t I]] >= 0`` at every view's X: keeps ``|F_k|^2 <=
    t`` (X >= I)."""
    tI = lmi.scaled(np.eye(views[0].Y[0].shape[0]))
    for v in views:
        for Y in {id(Y): Y for Y in v.Y}.values():
            lmi.psd(bmat([[v.X, Y.T], [Y, tI]]), "gain bound")
    return tI
