import numpy as np

from analogsim.component import MachineContext
from analogsim.components.switching import Comparator


def test_ports_and_contract():
    c = Comparator("C01", {}, MachineContext())
    assert c.inputs == ("in1", "in2", "a", "b")
    assert c.outputs == ("out", "state")
    assert c.feedthrough == frozenset(c.inputs)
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
