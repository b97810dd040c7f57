"""Shared fixtures: small TS benchmark models."""

import matplotlib
import numpy as np
import pytest
import sympy as sp
from hypothesis import settings

matplotlib.use("Agg")
# reproducible property tests: the same pseudo-random examples on every run and in CI
settings.register_profile("tsfuzzy", derandomize=True, print_blob=True)
settings.load_profile("tsfuzzy")


@pytest.fixture(scope="session")
def pendulum():
    """Pendulum-like 2-state model with a sin(x1)/x1 term, xdot = A(x) x + B u."""
    x1, x2 = sp.symbols('x1 x2')
    A = sp.Matrix([[0, 1], [9.81 * sp.sin(x1) / x1, -0.5]])
    B = sp.Matrix([[0], [1]])
    return dict(A=A, B=B, states=(x1, x2), domain={x1: (-np.pi / 2, np.pi / 2)})


def tanaka_wang(a: float, b: float):
    """Tanaka & Wang's 2-rule benchmark with non-common B (rule 0: A1, B1)."""
    import tsfuzzy

    A = np.array([[[2.0, -10.0], [1.0, 0.0]], [[a, -10.0], [1.0, 0.0]]])
    B = np.array([[[1.0], [0.0]], [[b], [0.0]]])
    return tsfuzzy.TSSystem.from_vertices(A, B, [tsfuzzy.Premise('x0', bounds=(-1, 1))],
                                          name="tanaka_wang")


@pytest.fixture(scope="session")
def baseline_eq24():
    import sys
    from pathlib import Path
    sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "benchmarks"))
    from baseline_eq24 import solve_eq24
    return solve_eq24
