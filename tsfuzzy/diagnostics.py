# diagnostics.py - what a refusal says: the proof, what would work
"""Messages of refused designs, and the hints that say what would work.

The hints are found with a few more feasibility decisions, passed in as a
callable (``feasible(criteria) -> bool``) so that this module needs no solver.

"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from .criteria import DecayRate, InputBound
from .search import bisect

__all__ = ['describe', 'infeasible_message', 'design_hints', 'premise_hint']


def describe(criteria) -> str:
    """The criteria of a design as one line.

    Parameters
    ----------
    criteria : sequence of Criterion

    Returns
    -------
    str

    Examples
    --------
    >>> import tsfuzzy
    >>> describe([tsfuzzy.Stability(), tsfuzzy.DecayRate(0.5)])
    'Stability() + DecayRate(alpha=0.5)'
    """
    return " + ".join(repr(c) for c in criteria)


def infeasible_message(design, proven, cert) -> str:
    """The message of an InfeasibleError: what was proven, on which problem, what to try.

    Parameters
    ----------
    design
        The refused design (``criteria``, ``relaxation``).
    proven
        The design the certificate proves (the same, or its feasibility
        problem without a cost).
    cert : InfeasibilityCertificate

    Returns
    -------
    str

    Examples
    --------
    >>> import tsfuzzy
    >>> from types import SimpleNamespace
    >>> d = SimpleNamespace(criteria=(tsfuzzy.DecayRate(2.0),), relaxation='single')
    >>> infeasible_message(d, d, "certificate valid")[:60]
    'the LMIs are infeasible: criteria DecayRate(alpha=2), relaxa'
    """
    what = (f"criteria {describe(design.criteria)}, relaxation '{design.relaxation}'")
    if proven is not design:
        what += (f" (proven on the feasibility problem {describe(proven.criteria)}: a cost "
                 "criterion only adds constraints)")
    hints = []
    if design.relaxation == 'pairwise':
        hints.append("a less conservative relaxation (relaxation='tuan2001')")
    ts = getattr(design, 'user_ts', None)
    if ts is None or ts.nrules > 1:     # a one-rule model has no premises to tighten
        hints.append("a smaller validity domain (tighter premise bounds)")
    for c in design.criteria:
        if isinstance(c, DecayRate):
            hints.append(f"a smaller decay rate than alpha={c.alpha:g}")
        if isinstance(c, InputBound):
            hints.append("larger input bounds mu or initial states closer to the origin")
    return (f"the LMIs are infeasible: {what}; {cert}. Try " + "; or ".join(hints) + "."
            + (" (With a common B, 'single' is already exact: another relaxation will not "
               "help.)" if design.relaxation == 'single' else ""))


def design_hints(criteria: tuple, feasible: Callable[[tuple], bool]) -> list[str]:
    """What would work, found with a few feasibility decisions.

    Parameters
    ----------
    criteria : tuple of Criterion
        The refused design's criteria.
    feasible : callable
        ``feasible(criteria) -> bool`` for other criteria on the same model
        and relaxation (an empty tuple means stabilisation alone).

    Returns
    -------
    list of str

    Examples
    --------
    >>> import tsfuzzy
    >>> feasible = lambda crit: all(c.alpha <= 0.4 for c in crit
    ...                             if isinstance(c, tsfuzzy.DecayRate))
    >>> design_hints((tsfuzzy.DecayRate(1.0),), feasible)
    ['the largest feasible decay rate is about alpha=0.3906']
    """
    out = []
    if len(criteria) > 1:
        out += [f"without {c!r} the LMIs are feasible" for c in criteria
                if feasible(tuple(x for x in criteria if x is not c))]
    for i, c in enumerate(criteria):
        others = criteria[:i] + criteria[i + 1:]
        if isinstance(c, DecayRate):
            out.append(_decay_hint(c, lambda a, o=others: feasible(o + (DecayRate(a),))))
        elif isinstance(c, InputBound):
            hint = _input_bound_hint(
                c, lambda s, o=others, c=c: feasible(o + (InputBound(c.mu * s, c.x0, c.level),)))
            out += [hint] if hint else []
    return out


def premise_hint(premise) -> str:
    """The hint that a premise's interval drives a refusal.

    Parameters
    ----------
    premise : Premise

    Returns
    -------
    str

    Examples
    --------
    >>> import tsfuzzy
    >>> premise_hint(tsfuzzy.Premise('x0', bounds=(-1, 2)))[:54]
    'the interval of premise x0 in [-1, 2] drives the refus'
    """
    lo, hi = premise.bounds
    return (f"the interval of premise {premise.name} in [{lo:.4g}, {hi:.4g}] drives the "
            "refusal: with it frozen at its centre the LMIs are feasible (a smaller domain "
            "for its symbols, or that premise as a scheduling signal, would help)")


def _decay_hint(c: DecayRate, feasible: Callable) -> str:
    best = bisect(feasible, 0.0, c.alpha, c.alpha / 64)
    return ("no decay rate is feasible (not even stabilisation)" if best is None else
            f"the largest feasible decay rate is about alpha={best:.4g}")


def _input_bound_hint(c: InputBound, feasible: Callable) -> str | None:
    """The smallest scaling of mu that is feasible, if any below 1e6."""
    if not feasible(1e6):
        return None
    lo, hi = 1.0, 4.0
    while not feasible(hi):
        lo, hi = hi, hi * 4
    scale = bisect(feasible, lo, hi, (hi - lo) / 8, largest=False)
    return (f"InputBound is feasible with mu about {scale:.3g} times larger "
            f"(mu={np.array2string(c.mu * scale, precision=4)})")
