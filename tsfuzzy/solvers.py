# solvers.py - the solver contract: statuses, a registry, one dispatcher
"""The contract between tsfuzzy and its conic solvers.

A back end is a :class:`Solver`: a name, whether its dual point can serve as
an infeasibility certificate, and ``solve(prob, settings) -> ConicResult``
on the sparse conic data of :class:`~tsfuzzy.conic.ConicProblem`.  It maps
its own statuses to the constants below (defined in :mod:`tsfuzzy.conic`,
beside :class:`~tsfuzzy.conic.ConicResult`) and nothing else.  The back ends
register themselves (:func:`register_solver`); :func:`solve` is the one
dispatcher, and :func:`get_solver` refuses an unknown name up front with the
list of choices.

=========================  ===============================================
status                     meaning
=========================  ===============================================
``OPTIMAL``                solved to the requested accuracy
``OPTIMAL_INACCURATE``     solved to a reduced accuracy
``INFEASIBLE``             primal infeasible (``z`` a candidate proof)
``INFEASIBLE_INACCURATE``  nearly proven infeasible
``UNBOUNDED``              dual infeasible: the objective is unbounded
``UNBOUNDED_INACCURATE``   nearly proven unbounded
``ITERATION_LIMIT``        stopped at the iteration limit, undecided
``TIME_LIMIT``             stopped at the time limit, undecided
``SOLVER_ERROR``           numerical failure, undecided
=========================  ===============================================

Registered here: ``"clarabel"`` (Clarabel on the sparse data,
:mod:`tsfuzzy.backend_clarabel`), ``"ipm"`` (tsfuzzy's structured
interior-point method, :mod:`tsfuzzy.ipm`); any solver cvxpy has installed is
reached through cvxpy by its cvxpy name (``"SCS"``, ``"CLARABEL"``, ...;
:mod:`tsfuzzy.backend_cvxpy`).

"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

from . import backend_cvxpy
from .backend_clarabel import solve_clarabel
from .conic import STATUSES, ConicProblem, ConicResult
from .ipm import solve_ipm

__all__ = ['Solver', 'register_solver', 'get_solver', 'solver_names', 'solve', 'cvxpy_solver']

@dataclass(frozen=True)
class Solver:
    """A conic solver back end (the subclass contract of tsfuzzy's solvers).

    A back end provides ``solve(prob, settings)`` that

    * takes a :class:`~tsfuzzy.conic.ConicProblem` (``min q'x`` subject to
      ``b - A x`` in the product of PSD blocks, in Clarabel's scaled ``svec``
      layout, and non-negative scalars) and a dict of its own settings,
      refusing an unknown setting with a ValueError that names it;
    * returns a :class:`~tsfuzzy.conic.ConicResult` whose ``status`` is one
      of :data:`STATUSES` (never its own strings: the raw status goes to
      ``stats['raw_status']``), ``x`` and ``z`` its last iterates in the
      problem's coordinates when finite (else None), and ``stats`` with at
      least ``solver``, ``backend``, ``setup_time``, ``solve_time``,
      ``iterations``, ``raw_status``;
    * never raises for a numerical failure: it returns ``SOLVER_ERROR``
      (or ``ITERATION_LIMIT`` / ``TIME_LIMIT``).

    Attributes
    ----------
    name : str
        Registry key (lower case for tsfuzzy's own back ends).
    solve : callable
        ``solve(prob, settings) -> ConicResult``.
    certifies_infeasibility : bool
        True if ``z`` on an infeasible status is the dual ray of the
        problem (checked by :func:`tsfuzzy.verify_infeasibility`).
    description : str
        One line for messages.

    Examples
    --------
    >>> import tsfuzzy
    >>> solver = tsfuzzy.get_solver('clarabel')
    >>> solver.name, solver.certifies_infeasibility
    ('clarabel', True)
    """

    name: str
    solve: Callable[[ConicProblem, dict], ConicResult]
    certifies_infeasibility: bool = False
    description: str = ""


_REGISTRY: dict[str, Solver] = {}


def register_solver(solver: Solver) -> Solver:
    """Add a back end to the registry (replacing one of the same name).

    Parameters
    ----------
    solver : Solver

    Returns
    -------
    Solver

    Examples
    --------
    >>> import tsfuzzy
    >>> def never(prob, settings):
    ...     return tsfuzzy.ConicResult(tsfuzzy.SOLVER_ERROR, None, None, None,
    ...                                dict(solver='never', backend='never', setup_time=0.0,
    ...                                     solve_time=0.0, iterations=0, raw_status='no'))
    >>> _ = register_solver(Solver('never', never, description="always fails"))
    >>> 'never' in solver_names()
    True
    >>> _ = _REGISTRY.pop('never')
    """
    if not isinstance(solver, Solver):
        raise TypeError(f"register_solver needs a tsfuzzy.Solver, got {solver!r}")
    _REGISTRY[solver.name] = solver
    return solver


def solver_names() -> list[str]:
    """The names of tsfuzzy's registered back ends (cvxpy's solvers come on top).

    Examples
    --------
    >>> {'clarabel', 'ipm'} <= set(solver_names())
    True
    """
    return sorted(_REGISTRY)


def get_solver(name: str) -> Solver:
    """The back end of a name: a registered one, or a solver cvxpy has installed.

    Parameters
    ----------
    name : str
        ``"clarabel"``, ``"ipm"``, or a cvxpy solver name (``"SCS"``, ...).

    Returns
    -------
    Solver

    Raises
    ------
    ValueError
        For a name that is neither registered nor installed in cvxpy, with
        the list of choices.

    Examples
    --------
    >>> get_solver('ipm').name
    'ipm'
    >>> get_solver('NOPE')
    Traceback (most recent call last):
    ...
    ValueError: unknown solver 'NOPE'; choose one of ...

    """
    if not isinstance(name, str):
        raise TypeError(f"solver must be a name (str), got {name!r}")
    if name in _REGISTRY:
        return _REGISTRY[name]
    installed = backend_cvxpy.installed_solvers()
    if name.upper() in installed:
        return register_solver(cvxpy_solver(name.upper()))
    raise ValueError(f"unknown solver {name!r}; choose one of {solver_names()} (tsfuzzy's own) "
                     f"or a solver installed in cvxpy: {sorted(installed)}")


def cvxpy_solver(name: str) -> Solver:
    """The back end of one cvxpy solver: the same conic data rebuilt in cvxpy.

    Parameters
    ----------
    name : str
        A cvxpy solver name.

    Returns
    -------
    Solver

    Examples
    --------
    >>> cvxpy_solver('SCS').certifies_infeasibility
    False
    """
    return Solver(name, lambda prob, settings: backend_cvxpy.solve_cvxpy(prob, name, settings),
                  certifies_infeasibility=False, description=f"{name} through cvxpy")


def solve(prob: ConicProblem, solver: str = 'clarabel', settings: dict | None = None
          ) -> ConicResult:
    """Solve a conic problem with the named back end (the one dispatcher).

    Parameters
    ----------
    prob : ConicProblem
    solver : str
        A name accepted by :func:`get_solver`.
    settings : dict, optional
        The back end's own settings.

    Returns
    -------
    ConicResult
        With ``status`` one of :data:`STATUSES` (checked).

    Examples
    --------
    >>> import numpy as np
    >>> from tsfuzzy.lmi import LMIProblem
    >>> lmi = LMIProblem()
    >>> t = lmi.scalar()
    >>> lmi.psd(t - 2.0 * np.ones((1, 1)), "t >= 2")
    >>> lmi.minimize(t)
    >>> res = solve(lmi.conic(), 'ipm')
    >>> res.status, round(res.objective, 6)
    ('optimal', 2.0)

    """
    backend = get_solver(solver)
    res = backend.solve(prob, dict(settings or {}))
    if res.status not in STATUSES:
        raise RuntimeError(f"solver {backend.name!r} broke the contract: status "
                           f"{res.status!r} is not one of {STATUSES}")
    return res


register_solver(Solver('clarabel', solve_clarabel, certifies_infeasibility=True,
                       description="Clarabel called directly on the sparse conic data"))
register_solver(Solver('ipm', solve_ipm, certifies_infeasibility=False,
                       description="tsfuzzy's structured primal-dual interior-point method"))
