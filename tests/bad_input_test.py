"""Bad inputs get a clear error that names the culprit (a catalogue, tried as a user would)."""

import numpy as np
import pytest
from conftest import tanaka_wang

import tsfuzzy


def test_decay_rate_names_alpha():
    with pytest.raises(ValueError, match="DecayRate: alpha must be a number, got 'fast'"):
        tsfuzzy.DecayRate("fast")


def test_simulate_pdc_refuses_an_initial_state_of_the_wrong_length():
    ts = tanaka_wang(-1.0, 3.0)
    ctrl = tsfuzzy.pdc(ts, tsfuzzy.DecayRate(0.2))
    with pytest.raises(ValueError, match=r"x0 must be 2 finite numbers.*got \[0.2, 0.0, 5.0\]"):
        tsfuzzy.simulate_pdc(ts, ctrl, np.linspace(0, 1, 11), [0.2, 0, 5.0])


def test_control_refuses_nan_naming_the_state():
    ts = tanaka_wang(-1.0, 3.0)
    ctrl = tsfuzzy.pdc(ts, tsfuzzy.DecayRate(0.2))
    with pytest.raises(ValueError, match="state x0 is nan"):
        ctrl.control([np.nan, 0.0])
    with pytest.raises(ValueError, match=r"state x1 is inf \(not finite\) at point 1"):
        ctrl.control([[0.0, 0.0], [0.0, np.inf]])


def test_certify_names_the_missing_variable():
    ts = tanaka_wang(-1.0, 3.0)
    cost = tsfuzzy.GuaranteedCost(np.eye(2), np.eye(1), x0=[0.5, 0.0])
    ctrl = tsfuzzy.pdc(ts, tsfuzzy.DecayRate(0.2), cost)
    with pytest.raises(ValueError, match=r"extra lacks the variable\(s\) 'eta' of GuaranteedCost"):
        tsfuzzy.certify(ts, ctrl.criteria, ctrl.relaxation_function, ctrl.P, ctrl.gains,
                        extra={})
    # omitted, the smallest values at P are used, and the design certifies
    assert tsfuzzy.certify(ts, ctrl.criteria, ctrl.relaxation_function, ctrl.P,
                           ctrl.gains).passed


def test_unknown_lyapunov_family_is_refused():
    with pytest.raises(ValueError, match="unknown Lyapunov family 'fuzzy'"):
        tsfuzzy.pdc(tanaka_wang(-1.0, 3.0), lyapunov="fuzzy")
