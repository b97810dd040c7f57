# maps.py - feasibility maps: which conditions prove which models of a family
"""Feasibility maps, the figure of every relaxation paper: over a grid of two model
parameters, which method (relaxation, Lyapunov family, criteria) proves the design
feasible, which proves it infeasible, and where neither is established.

Every grid point is an independent task: a local process pool by default (serial when
the model builder cannot be pickled, e.g. a lambda), or a ``distributed.Client``
(``python -m pip install -e '.[dask]'``), which ships closures with cloudpickle.

"""

from __future__ import annotations

import os
import pickle
from collections.abc import Callable, Mapping
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.figure import Figure

from .criteria import Stability
from .synthesis import is_feasible

__all__ = ['feasibility_map', 'FeasibilityMap', 'plot_feasibility_map']


@dataclass(frozen=True)
class FeasibilityMap:
    """The result of :func:`feasibility_map`.

    Attributes
    ----------
    names : (str, str)
        The two grid parameters.
    axes : (ndarray, ndarray)
        Their values.
    results : dict
        ``{method label: object array (len(axes[0]), len(axes[1]))}`` of
        True (feasible, a certified point), False (a verified proof of
        infeasibility) or None (undecided).
    executor : str
        Where the tasks ran ('serial', 'processes', or the Dask client).

    Examples
    --------
    >>> m = FeasibilityMap(('a', 'b'), (np.zeros(1), np.zeros(2)),
    ...                    {'x': np.array([[True, None]], dtype=object)}, 'serial')
    >>> m.counts()
    {'x': {'feasible': 1, 'infeasible': 0, 'undecided': 1}}
    """

    names: tuple
    axes: tuple
    results: dict
    executor: str

    def counts(self) -> dict:
        """Per method: the number of feasible, infeasible and undecided points."""
        return {label: {'feasible': int(sum(v is True for v in r.ravel())),
                        'infeasible': int(sum(v is False for v in r.ravel())),
                        'undecided': int(sum(v is None for v in r.ravel()))}
                for label, r in self.results.items()}


def feasibility_map(build: Callable, grid: Mapping, methods: Mapping,
                    criteria=None, client=None, workers: int | None = None) -> FeasibilityMap:
    """Decide feasibility over a grid of two model parameters, for several methods.

    Parameters
    ----------
    build : callable
        ``build(**point) -> TSSystem``: the model at one grid point (keyword
        arguments named after the grid's keys).
    grid : dict
        Exactly two entries ``{name: 1-D array}``.
    methods : dict
        ``{label: keyword arguments of tsfuzzy.is_feasible}`` (``relaxation``,
        ``lyapunov``, ...).
    criteria : sequence of Criterion, optional
        The design's criteria (default ``(Stability(),)``).
    client : distributed.Client, optional
        Run the points on a Dask cluster.
    workers : int, optional
        Local processes (default: the CPUs).

    Returns
    -------
    FeasibilityMap

    Examples
    --------
    >>> import numpy as np, tsfuzzy
    >>> def build(a, b):
    ...     A = np.array([[[2.0, -10], [1, 0]], [[a, -10], [1, 0]]])
    ...     B = np.array([[[1.0], [0]], [[b], [0]]])
    ...     return tsfuzzy.TSSystem.from_vertices(A, B, [tsfuzzy.Premise('x0', bounds=(-1, 1))])
    >>> m = feasibility_map(build, {'a': np.array([-1.0]), 'b': np.array([0.5, 3.0])},
    ...                     {'pairwise': dict(relaxation='pairwise')}, workers=1)
    >>> m.results['pairwise'].tolist()
    [[True, True]]

    """
    names, axes = _grid(grid)
    if not methods or not isinstance(methods, Mapping):
        raise ValueError("feasibility_map: methods must map labels to keyword arguments of "
                         "tsfuzzy.is_feasible, e.g. {'pairwise': dict(relaxation='pairwise')}")
    criteria = (Stability(),) if criteria is None else tuple(criteria)
    points = [{names[0]: float(a), names[1]: float(b)} for a in axes[0] for b in axes[1]]
    tasks = [(build, p, dict(methods), criteria) for p in points]
    if client is not None:
        futures = client.map(_decide_point, tasks, pure=False)
        answers = client.gather(futures)
        where = f"dask: {client.scheduler.address}"
    elif (workers or os.cpu_count() or 1) > 1 and _picklable(build):
        with ProcessPoolExecutor(max_workers=workers or os.cpu_count()) as pool:
            answers = list(pool.map(_decide_point, tasks))
        where = 'processes'
    else:
        answers = [_decide_point(t) for t in tasks]
        where = 'serial'
    shape = (len(axes[0]), len(axes[1]))
    results = {}
    for label in methods:
        arr = np.empty(shape, dtype=object)
        for i, ans in enumerate(answers):
            arr[np.unravel_index(i, shape)] = ans[label]
        results[label] = arr
    return FeasibilityMap(names, axes, results, where)


def plot_feasibility_map(result: FeasibilityMap) -> Figure:
    """The feasibility map: the points each method proves feasible, one marker each.

    Parameters
    ----------
    result : FeasibilityMap

    Returns
    -------
    matplotlib.figure.Figure

    Examples
    --------
    >>> m = FeasibilityMap(('a', 'b'), (np.arange(2.0), np.arange(3.0)),
    ...                    {'x': np.array([[True, False, None], [True, True, False]],
    ...                                   dtype=object)}, 'serial')
    >>> fig = plot_feasibility_map(m)
    >>> fig.axes[0].get_xlabel(), fig.axes[0].get_ylabel()
    ('a', 'b')
    """
    fig, ax = plt.subplots(figsize=(6.4, 4.8))
    markers = ['o', 'x', '+', 's', '^', 'D', 'v', '*']
    sizes = np.linspace(90, 20, max(len(result.results), 1))
    A, Bv = np.meshgrid(result.axes[0], result.axes[1], indexing='ij')
    counts = result.counts()
    for j, (label, res) in enumerate(result.results.items()):
        ok = np.vectorize(lambda v: v is True, otypes=[bool])(res)
        ax.scatter(A[ok], Bv[ok], marker=markers[j % len(markers)], s=sizes[j],
                   facecolors='none' if markers[j % len(markers)] in 'osD^v' else None,
                   edgecolors=f"C{j}", color=f"C{j}",
                   label=f"{label}: {counts[label]['feasible']} feasible, "
                         f"{counts[label]['undecided']} undecided")
    ax.set_xlabel(result.names[0])
    ax.set_ylabel(result.names[1])
    ax.set_title("points proven feasible")
    ax.legend(loc='best', fontsize='small')
    fig.tight_layout()
    return fig


#
# Private helpers
#

def _grid(grid) -> tuple[tuple, tuple]:
    if not isinstance(grid, Mapping) or len(grid) != 2:
        raise ValueError("feasibility_map: grid must map exactly two parameter names to 1-D "
                         f"arrays, got {grid!r}")
    names = tuple(str(k) for k in grid)
    axes = []
    for name, values in grid.items():
        arr = np.asarray(values, dtype=float)
        if arr.ndim != 1 or arr.size == 0 or not np.all(np.isfinite(arr)):
            raise ValueError(f"feasibility_map: grid[{name!r}] must be a non-empty 1-D array "
                             f"of finite numbers, got shape {arr.shape}")
        axes.append(arr)
    return names, tuple(axes)


def _picklable(obj) -> bool:
    try:
        pickle.dumps(obj)
        return True
    except (pickle.PicklingError, AttributeError, TypeError):
        return False


def _decide_point(task) -> dict:
    """One grid point: ``{label: True / False / None}``."""
    build, point, methods, criteria = task
    ts = build(**point)
    return {label: is_feasible(ts, *criteria, **kwargs) for label, kwargs in methods.items()}
