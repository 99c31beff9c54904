import numpy as np

from analogsim.component import MachineContext
from analogsim.components.switching import Comparator


def test_ports_and_contract():
    c = Comparator("C01", {}, MachineContext())
    assert c.inputs == ("in1", "in2", "a", "b")
    assert c.outputs == ("out", "state")
    # in1 + in2 act through the relay's position (a state thrown at located events), so only
    # the contacts a and b pass through at once
    assert c.feedthrough == frozenset(("a", "b"))
    assert c.nstates == 1 and c.relay_states == (0,) and not c.mode_controlled
    assert c.limits == {}
    assert c.resources == {"comparator": 1}


def test_switching():
    c = Comparator("C01", {}, MachineContext())
    assert c.output(0.0, [10.0, -5.0, 7.0, -3.0], []) == [7.0, 100.0]
    assert c.output(0.0, [10.0, -15.0, 7.0, -3.0], []) == [-3.0, -100.0]
    assert c.output(0.0, [10.0, -10.0, 7.0, -3.0], []) == [7.0, 100.0]  # sum 0 selects a


def test_batch():
    c = Comparator("C01", {}, MachineContext())
    u = [np.array([1.0, -1.0, 0.0]), 0.0, np.array([5.0, 6.0, 7.0]), -9.0]
    out, state = c.output(0.0, u, [])
    np.testing.assert_allclose(out, [5.0, -9.0, 7.0])
    np.testing.assert_allclose(state, [100.0, -100.0, 100.0])


def test_relay_position_selects_and_switching_function():
    c = Comparator("C01", {}, MachineContext())
    u = [10.0, -15.0, 7.0, -3.0]  # in1 + in2 < 0, yet the relay still sits at +1
    assert c.output(0.0, u, [1.0]) == [7.0, 100.0]
    assert c.output(0.0, u, [-1.0]) == [-3.0, -100.0]
    assert c.switching(0.0, u, [1.0]) == [-5.0]
    assert c.reset_state(0.0, u, [1.0]) == [-1.0]
    assert c.reset_state(0.0, [5.0, -5.0, 0, 0], [-1.0]) == [-1.0]  # on zero: keeps position
    # a sliding mode holds q between the ends: the duty-cycle average of the contacts
    out, state = c.output(0.0, u, [0.5])
    assert out == (7.0 - 3.0) / 2 + (7.0 + 3.0) / 4 and state == 50.0
