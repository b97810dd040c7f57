"""Feasibility maps: the same answers serially, on local processes and on a Dask cluster."""

import numpy as np
import pytest
from conftest import tanaka_wang

import tsfuzzy

GRID = {'a': np.array([-12.0, -1.0]), 'b': np.array([0.5, 4.0, 12.0])}
METHODS = {'pairwise': dict(relaxation='pairwise'), 'tuan2001': dict(relaxation='tuan2001'),
           'polya(2)': dict(relaxation=tsfuzzy.polya(2))}


def build(a, b):
    return tanaka_wang(a, b)


def test_map_answers_are_is_feasible_and_nested_and_local_pools_agree():
    serial = tsfuzzy.feasibility_map(build, GRID, METHODS, workers=1)
    pooled = tsfuzzy.feasibility_map(build, GRID, METHODS, workers=2)
    assert serial.executor == 'serial' and pooled.executor == 'processes'
    for label, kwargs in METHODS.items():
        assert serial.results[label].tolist() == pooled.results[label].tolist()
        for i, a in enumerate(GRID['a']):
            for j, b in enumerate(GRID['b']):
                assert serial.results[label][i, j] is tsfuzzy.is_feasible(tanaka_wang(a, b),
                                                                          **kwargs)
    # pairwise is polya(0): every point it proves, polya(2) proves too
    pw, p2 = serial.results['pairwise'], serial.results['polya(2)']
    assert all(p2[i, j] is True for i in range(pw.shape[0]) for j in range(pw.shape[1])
               if pw[i, j] is True)
    counts = serial.counts()
    assert sum(counts['pairwise'].values()) == GRID['a'].size * GRID['b'].size
    fig = tsfuzzy.plot_feasibility_map(serial)
    assert fig.axes[0].get_xlabel() == 'a' and len(fig.axes[0].collections) == 3


@pytest.mark.slow
def test_map_on_a_dask_local_cluster_equals_the_local_one():
    distributed = pytest.importorskip("distributed")
    local = tsfuzzy.feasibility_map(build, GRID, METHODS, workers=1)
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=None) as cluster, \
            distributed.Client(cluster) as client:
        remote = tsfuzzy.feasibility_map(lambda a, b: tanaka_wang(a, b), GRID, METHODS,
                                         client=client)
    assert remote.executor.startswith('dask')
    for label in METHODS:
        assert remote.results[label].tolist() == local.results[label].tolist()


@pytest.mark.parametrize("grid, match", [
    ({'a': [1.0]}, "exactly two parameter names"),
    ({'a': [[1.0]], 'b': [1.0]}, r"grid\['a'\] must be a non-empty 1-D array"),
    ({'a': [], 'b': [1.0]}, r"grid\['a'\] must be a non-empty 1-D array"),
])
def test_bad_grids_are_named(grid, match):
    with pytest.raises(ValueError, match=match):
        tsfuzzy.feasibility_map(build, grid, METHODS)
