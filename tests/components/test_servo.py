import numpy as np
import pytest

from analogsim.component import MachineContext
from analogsim.components.servo import ServoMultiplier


def test_ports_and_contract():
    m = ServoMultiplier("M01", {}, MachineContext())
    assert m.inputs == ("shaft", "in1", "in2", "in3", "in4", "in5")
    assert m.outputs == ("out1", "out2", "out3", "out4", "out5")
    assert m.feedthrough == frozenset(m.inputs)
    assert m.limits == {}
    assert m.resources == {"servo_multiplier": 1}
    assert m.nstates == 0
    assert ServoMultiplier("M01", {}, MachineContext(servo_cups=2)).outputs == ("out1", "out2")


def test_products():
    m = ServoMultiplier("M01", {}, MachineContext())
    # out_k = shaft * in_k / 100 with shaft = 50: 0.5 * in_k
    out = m.output(0.0, [50.0, 100.0, -40.0, 0.0, 20.0, -100.0], [])
    assert out == [pytest.approx(v) for v in (50.0, -20.0, 0.0, 10.0, -50.0)]
    assert m.shaft_position([50.0] + [0.0] * 5, []) == 50.0


def test_batch():
    m = ServoMultiplier("M01", {}, MachineContext())
    u = np.zeros((6, 3))
    u[0] = [100.0, -50.0, 10.0]
    u[1] = [20.0, 20.0, 20.0]
    out = m.output(0.0, u, [])
    np.testing.assert_allclose(out[0], [20.0, -10.0, 2.0])
    np.testing.assert_allclose(out[1], [0.0, 0.0, 0.0])
