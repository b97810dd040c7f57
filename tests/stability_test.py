"""Stability analysis (is_stable) against independent answers: Lyapunov's theorem for one
rule, unstable blends, a textbook counterexample, designed closed loops."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import tsfuzzy
from tsfuzzy import TSSystem, is_stable


@settings(max_examples=40, deadline=None)
@given(seed=st.integers(0, 2**31 - 1), n=st.integers(1, 4), dt=st.sampled_from([0.0, 0.1]))
def test_one_rule_answers_lyapunovs_theorem(seed, n, dt):
    """One rule: a common quadratic Lyapunov function exists iff A is Hurwitz (Schur)."""
    A = np.random.default_rng(seed).normal(size=(n, n))
    ts = TSSystem.from_vertices(A[None], np.zeros((n, 1)), [], dt=dt)
    eig = np.linalg.eigvals(A)
    margin = np.max(np.abs(eig)) - 1 if dt else np.max(eig.real)
    if abs(margin) < 1e-3:
        return                                    # too close to the boundary to be decided
    assert is_stable(ts) is bool(margin < 0)


@settings(max_examples=30, deadline=None)
@given(seed=st.integers(0, 2**31 - 1))
def test_never_stable_when_a_blend_is_unstable(seed):
    rng = np.random.default_rng(seed)
    A = rng.normal(size=(2, 2, 2)) - 1.0 * np.eye(2)
    ts = TSSystem.from_vertices(A, np.zeros((2, 2, 1)), [tsfuzzy.Premise('x0', bounds=(-1, 1))])
    blends = [w * A[0] + (1 - w) * A[1] for w in np.linspace(0, 1, 101)]
    if max(np.max(np.linalg.eigvals(G).real) for G in blends) > 1e-6:
        assert is_stable(ts) is not True
    if is_stable(ts):
        assert all(np.max(np.linalg.eigvals(G).real) < 0 for G in blends)


def test_tanaka_sugeno_counterexample_is_refused_with_a_proof():
    """Tanaka & Sugeno (1992) / Tanaka & Wang (2001), Example 2.2: two stable discrete-time
    subsystems without a common quadratic Lyapunov function."""
    A = np.array([[[1.0, -0.5], [1.0, 0.0]], [[-1.0, -0.5], [1.0, 0.0]]])
    assert all(np.max(np.abs(np.linalg.eigvals(Ak))) < 1 for Ak in A)
    ts = TSSystem.from_vertices(A, np.zeros((2, 2, 1)), [tsfuzzy.Premise('x0', bounds=(-1, 1))],
                                dt=1.0)
    assert is_stable(ts) is False


def test_designed_closed_loops_are_stable_and_wrong_gains_are_not():
    A = np.array([[[2.0, -10], [1, 0]], [[-1.0, -10], [1, 0]]])
    B = np.array([[[1.0], [0]], [[3.0], [0]]])
    ts = TSSystem.from_vertices(A, B, [tsfuzzy.Premise('x0', bounds=(-1, 1))])
    assert is_stable(ts) is False                  # open loop: A_1 is unstable
    ctrl = tsfuzzy.pdc(ts, tsfuzzy.DecayRate(0.2))
    assert is_stable(ts, ctrl.gains) is True
    assert is_stable(ts, -ctrl.gains) is False
    assert is_stable(ts, ctrl.gains, relaxation=tsfuzzy.polya(2)) is True


def test_bad_gains_are_named():
    ts = TSSystem.from_vertices(np.array([[[-1.0]]]), np.array([[1.0]]), [])
    with pytest.raises(ValueError, match=r"gains must have shape \(1, 1, 1\)"):
        is_stable(ts, np.zeros((2, 1, 1)))
    with pytest.raises(ValueError, match="unknown Lyapunov family"):
        is_stable(ts, lyapunov="fuzzy")
