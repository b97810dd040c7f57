"""Shared fixtures: small TS benchmark models."""

import matplotlib
import numpy as np
import pytest
import sympy as sp

matplotlib.use("Agg")


@pytest.fixture(scope="session")
def pendulum():
    """Pendulum-like 2-state model with a sin(x1)/x1 term, xdot = A(x) x + B u."""
    x1, x2 = sp.symbols('x1 x2')
    A = sp.Matrix([[0, 1], [9.81 * sp.sin(x1) / x1, -0.5]])
    B = sp.Matrix([[0], [1]])
    return dict(A=A, B=B, states=(x1, x2), domain={x1: (-np.pi / 2, np.pi / 2)})
