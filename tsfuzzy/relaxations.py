# relaxations.py - from per-pair blocks T_km to LMI constraints
"""Relaxations of the double-sum condition ``sum_km w_k w_m T_km < 0``.

A relaxation is a function ``(T, r, overlap) -> list of (name, M, strict)``
where ``T(k, m)`` returns the pair block, and each returned constraint means
``M < 0`` (strict) or ``M <= 0``.  All of them are sufficient for the double
sum to be negative definite for every convex weight vector.

================ ==================================== ========================
relaxation       conditions                           LMIs (r rules)
================ ==================================== ========================
``single``       ``T_kk < 0``                         r; exact when all B_k
                                                      are equal (Remark 4)
``pairwise``     ``T_kk < 0``, ``T_km + T_mk <= 0``   r + r(r-1)/2
                 (k < m, rules that fire together)
``tuan2001``     ``T_kk < 0``,                        r + r(r-1)
                 ``2/(r-1) T_kk + T_km + T_mk < 0``
                 (k != m)
================ ==================================== ========================

``"auto"`` picks ``single`` when B is common and ``pairwise`` otherwise.

Pair conditions implied by the diagonal ones are dropped: when
``T_km + T_mk = T_kk + T_mm`` identically (as for every pair of rules with
the same B, for the criteria of :mod:`tsfuzzy.criteria`), ``T_kk < 0`` and
``T_mm < 0`` already imply the pair condition (checked exactly on the affine
expressions, not assumed).

References: Tanaka & Wang, *Fuzzy Control Systems Design and Analysis*
(2001); Tuan, Apkarian, Narikiyo & Yamamoto, IEEE TFS 9(2), 2001.

"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from ._doc import insert_at_examples

__all__ = ['single', 'pairwise', 'tuan2001', 'RELAXATIONS', 'resolve_relaxation']


_SIGNATURE_DOC = """    Parameters
    ----------
    T : callable
        ``T(k, m)`` returns the pair block of rules k and m.
    r : int
        Number of rules.
    overlap : ndarray of bool, shape (r, r)
        Which rule pairs can fire together.

    Returns
    -------
    list of (str, matrix, bool)
        Constraints ``(name, M, strict)`` meaning ``M < 0`` or ``M <= 0``.

"""


@insert_at_examples(_SIGNATURE_DOC)
def single(T: Callable, r: int, overlap: np.ndarray) -> list:
    """Diagonal conditions ``T_kk < 0`` only.

    Sufficient for the double sum only when ``B_k`` is common (then
    ``T_km`` does not depend on k's input matrix and the closed loop is the
    single sum ``sum_k w_k (A_k - B F_k)``).

    Examples
    --------
    >>> import numpy as np
    >>> [c[0] for c in single(lambda k, m: -np.eye(1), 2, np.ones((2, 2), bool))]
    ['T[0,0]', 'T[1,1]']

    """
    return [(f"T[{k},{k}]", T(k, k), True) for k in range(r)]


@insert_at_examples(_SIGNATURE_DOC)
def pairwise(T: Callable, r: int, overlap: np.ndarray) -> list:
    """Tanaka & Wang's relaxed conditions: ``T_kk < 0``, ``T_km + T_mk <= 0`` (k < m).

    Pairs whose rules never fire together (``overlap[k, m]`` False) are
    skipped.

    Examples
    --------
    >>> import numpy as np
    >>> T = lambda k, m: -np.eye(1) * (1 + k * m)
    >>> [c[0] for c in pairwise(T, 2, np.ones((2, 2), bool))]
    ['T[0,0]', 'T[1,1]', 'T[0,1]+T[1,0]']

    """
    out = single(T, r, overlap)
    out += [(f"T[{k},{m}]+T[{m},{k}]", S, False)
            for k in range(r) for m in range(k + 1, r)
            if overlap[k, m] and not _implied(S := T(k, m) + T(m, k), T(k, k) + T(m, m))]
    return out


@insert_at_examples(_SIGNATURE_DOC)
def tuan2001(T: Callable, r: int, overlap: np.ndarray) -> list:
    """Tuan et al. (2001): ``T_kk < 0``, ``2/(r-1) T_kk + T_km + T_mk < 0`` (k != m).

    Never more conservative than :func:`pairwise` for ``r >= 2``.

    Examples
    --------
    >>> import numpy as np
    >>> len(tuan2001(lambda k, m: -np.eye(1) * (1 + k * m), 3, np.ones((3, 3), bool)))
    9

    """
    out = single(T, r, overlap)
    if r < 2:
        return out
    c = 2.0 / (r - 1)
    out += [(f"{c:.3g} T[{k},{k}]+T[{k},{m}]+T[{m},{k}]", c * T(k, k) + S, True)
            for k in range(r) for m in range(r)
            if m != k and not _implied(S := T(k, m) + T(m, k), T(k, k) + T(m, m))]
    return out


def _implied(pair_sum, diag_sum, rtol: float = 1e-12) -> bool:
    """True if ``T_km + T_mk`` equals ``T_kk + T_mm`` identically."""
    diff = pair_sum - diag_sum
    parts = [diff.const, *diff.terms.values()] if hasattr(diff, 'terms') else [diff]
    ref = [diag_sum.const, *diag_sum.terms.values()] if hasattr(diag_sum, 'terms') \
        else [diag_sum]
    scale = max(float(np.max(np.abs(p))) if p.size else 0.0 for p in ref)
    return all(float(np.max(np.abs(p), initial=0.0)) <= rtol * max(scale, 1.0) for p in parts)


RELAXATIONS: dict[str, Callable] = {'single': single, 'pairwise': pairwise,
                                    'tuan2001': tuan2001}


def resolve_relaxation(relaxation: str | Callable, ts) -> tuple[str, Callable]:
    """Name and function of a relaxation; ``"auto"`` depends on the system.

    Parameters
    ----------
    relaxation : str or callable
        ``"auto"``, a key of :data:`RELAXATIONS`, or a function with the
        relaxation signature.
    ts : TSSystem
        The system (``"auto"`` looks at ``ts.common_B``).

    Returns
    -------
    (str, callable)

    Raises
    ------
    ValueError
        For an unknown name, or ``"single"`` on a system whose B_k differ.

    Examples
    --------
    >>> resolve_relaxation('tuan2001', None)[0]
    'tuan2001'

    """
    if callable(relaxation):
        return getattr(relaxation, '__name__', 'custom'), relaxation
    if relaxation == 'auto':
        relaxation = 'single' if ts.common_B else 'pairwise'
    if relaxation not in RELAXATIONS:
        raise ValueError(f"unknown relaxation {relaxation!r}; use 'auto' or one of "
                         f"{sorted(RELAXATIONS)}")
    if relaxation == 'single' and ts is not None and not ts.common_B:
        raise ValueError("relaxation 'single' is only sufficient when all B_k are equal; "
                         "this system's B_k differ: use 'pairwise' or 'tuan2001'")
    return relaxation, RELAXATIONS[relaxation]
