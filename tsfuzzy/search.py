# search.py - the two searches every design loop is made of
"""Searches over designs: a feasibility edge by bisection, and the first candidate that works.

Every search of tsfuzzy and of the applications built on it is one of two loops:

* :func:`bisect` -- the edge between feasible and infeasible values of a
  scalar (the largest decay rate, the largest domain scale, the smallest
  input-bound scaling);
* :func:`first_certified` -- candidates tried in a fixed order (Lyapunov
  levels, box scales, speeds) until one gives a certified result, with a
  record of every attempt for the message when none does.

"""

from __future__ import annotations

from collections.abc import Callable, Iterable
from dataclasses import dataclass, field

from .exceptions import CertificateError, InfeasibleError

__all__ = ['bisect', 'first_certified', 'Attempts']


def bisect(feasible: Callable[[float], bool | None], lo: float, hi: float, tol: float,
           largest: bool = True) -> float | None:
    """The feasibility edge between `lo` and `hi`, by bisection.

    Parameters
    ----------
    feasible : callable
        ``feasible(value) -> bool``; a falsy answer (False or None) counts as
        infeasible.
    lo, hi : float
        The bracket.
    tol : float
        Width of the final bracket (> 0).
    largest : bool
        True: the largest feasible value, feasible below it (the answer is
        None if no tested value was feasible).  False: the smallest feasible
        value, feasible at `hi` and above (the answer is `hi` if no smaller
        tested value was feasible).

    Returns
    -------
    float or None

    Examples
    --------
    >>> round(bisect(lambda a: a <= 0.3, 0.0, 1.0, 1e-3), 2)
    0.3
    >>> round(bisect(lambda s: s >= 2.5, 1.0, 4.0, 1e-3, largest=False), 2)
    2.5
    >>> bisect(lambda a: False, 0.0, 1.0, 0.1) is None
    True

    """
    if not tol > 0:
        raise ValueError(f"bisect: tol must be positive, got {tol}")
    good = None if largest else hi
    while hi - lo > tol:
        mid = 0.5 * (lo + hi)
        ok = bool(feasible(mid))
        if ok:
            good = mid
        if ok == largest:
            lo = mid
        else:
            hi = mid
    return good


@dataclass
class Attempts:
    """The record of a :func:`first_certified` search.

    Attributes
    ----------
    found : bool
        True if a candidate was accepted.
    candidate : object
        The accepted candidate (None if none was).
    value : object
        Its result (None if none was accepted).
    tried : list of (candidate, result or exception)
        Every attempt, in order; refused ones hold the exception.

    Examples
    --------
    >>> run = first_certified([1, 2, 3], lambda c: c * 10, accept=lambda v: v > 15)
    >>> run.found, run.candidate, run.value, [v for _, v in run.tried]
    (True, 2, 20, [10, 20])
    """

    found: bool = False
    candidate: object = None
    value: object = None
    tried: list = field(default_factory=list)

    def results(self) -> list:
        """``(candidate, result)`` of the attempts that returned (refusals left out).

        Examples
        --------
        >>> first_certified([1, 2], lambda c: c, accept=lambda v: False).results()
        [(1, 1), (2, 2)]
        """
        return [(c, v) for c, v in self.tried if not isinstance(v, BaseException)]

    def describe(self, fmt: Callable = repr) -> str:
        """Every attempt as ``candidate (outcome)``, comma-separated.

        Examples
        --------
        >>> def attempt(c):
        ...     raise InfeasibleError("no")
        >>> first_certified([0.5], attempt).describe()
        '0.5 (InfeasibleError)'
        """
        last = len(self.tried) - 1

        def outcome(i, v):
            if isinstance(v, BaseException):
                return type(v).__name__
            return "accepted" if self.found and i == last else "not accepted"
        return ", ".join(f"{fmt(c)} ({outcome(i, v)})" for i, (c, v) in enumerate(self.tried))


def first_certified(candidates: Iterable, attempt: Callable,
                    accept: Callable | None = None,
                    errors: tuple = (InfeasibleError, CertificateError)) -> Attempts:
    """Try candidates in order until one gives an accepted, certified result.

    Parameters
    ----------
    candidates : iterable
        Tried in order; the iteration stops at the first accepted one (so a
        generator may depend on what came before).
    attempt : callable
        ``attempt(candidate) -> result``; raising one of `errors` refuses the
        candidate (recorded, the search goes on).
    accept : callable, optional
        ``accept(result) -> bool``; default: every result that returned.
    errors : tuple of exception types
        The refusals (default :class:`InfeasibleError` and
        :class:`CertificateError`); any other exception propagates.

    Returns
    -------
    Attempts
        ``found``, the accepted ``candidate`` and ``value``, and every
        attempt in ``tried``.

    Examples
    --------
    >>> import tsfuzzy
    >>> def design(level):
    ...     if level < 4:
    ...         raise tsfuzzy.InfeasibleError(f"level {level} too small")
    ...     return f"design at {level}"
    >>> run = first_certified([2, 4, 8], design)
    >>> run.candidate, run.value, run.describe()
    (4, 'design at 4', '2 (InfeasibleError), 4 (accepted)')

    """
    out = Attempts()
    for cand in candidates:
        try:
            value = attempt(cand)
        except errors as err:
            out.tried.append((cand, err))
            continue
        out.tried.append((cand, value))
        if accept is None or accept(value):
            out.found, out.candidate, out.value = True, cand, value
            return out
    return out
