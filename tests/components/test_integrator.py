import numpy as np
import pytest

from analogsim.component import MachineContext
from analogsim.components.integrator import Integrator
from analogsim.errors import PatchError

INS = ("in1", "in2", "in3", "in4", "in5", "in6")


def integ(params=None, machine=None):
    return Integrator("I01", params or {"ic": 0.0}, machine or MachineContext())


def test_ports_and_contract():
    i = integ()
    assert i.inputs == INS + ("ic",)
    assert i.outputs == ("out",)
    assert i.feedthrough == frozenset()  # the ic input matters only in RESET
    assert i.nstates == 1 and i.mode_controlled is True
    assert i.limits == {"out": 100.0}
    assert i.state_limits == ((-100.0, 100.0),)
    assert i.state_outputs == ("out",)
    assert i.resources == {"amplifier": 1, "integrator": 1}
    np.testing.assert_array_equal(i.initial_state(), [0.0])


def test_output_is_state():
    assert integ().output(0.0, [0.0] * 7, np.array([42.0])) == [42.0]


def test_derivative():
    # dx/dt = -k * sum(g u) = -1 * (1*3 + 10*(-1)) = 7
    i = integ({"ic": 0.0, "gains": {"in2": 10}})
    u = [3.0, -1.0, 0, 0, 0, 0, 55.0]  # the ic input does not enter the derivative
    np.testing.assert_allclose(i.deriv(0.0, u, np.array([0.0])), [7.0])


def test_time_scale():
    i = integ({"ic": 0.0, "time_scale": 10})
    np.testing.assert_allclose(i.deriv(0.0, [1.0] + [0.0] * 6, np.array([0.0])), [-10.0])
    m = MachineContext(time_scale=10.0)
    np.testing.assert_allclose(integ(machine=m).deriv(0.0, [1.0] + [0.0] * 6, [0.0]), [-10.0])
    with pytest.raises(PatchError) as err:
        integ({"ic": 0.0, "time_scale": 3})
    assert "field time_scale" in err.value.one_line()


def test_reset_from_parameter():
    i = integ({"ic": -100.0})
    np.testing.assert_allclose(i.reset_state(0.0, [0.0] * 7, np.array([5.0])), [100.0])


def test_reset_from_wired_ic():
    i = Integrator("I01", {}, MachineContext())
    i.bind_wiring({"in1", "ic"})
    u = [0.0] * 6 + [30.0]
    np.testing.assert_allclose(i.reset_state(0.0, u, np.array([0.0])), [-30.0])


def test_missing_ic_rejected():
    i = Integrator("I03", {}, MachineContext())
    with pytest.raises(PatchError) as err:
        i.bind_wiring({"in1"})
    line = err.value.one_line()
    assert "component I03" in line and "field ic" in line and "missing IC" in line


def test_ic_twice_rejected():
    i = Integrator("I03", {"ic": 10.0}, MachineContext())
    with pytest.raises(PatchError) as err:
        i.bind_wiring({"in1", "ic"})
    assert "field ic" in err.value.one_line()


def test_ic_beyond_reference_rejected():
    with pytest.raises(PatchError) as err:
        integ({"ic": 150.0})
    assert "field ic" in err.value.one_line()


def test_bad_gain_rejected():
    with pytest.raises(PatchError) as err:
        integ({"ic": 0.0, "gains": {"in1": 5}})
    line = err.value.one_line()
    assert "component I01" in line and "field gains" in line
    with pytest.raises(PatchError):
        integ({"ic": 0.0, "gains": {"ic": 10}})


def test_batch():
    i = Integrator("I01", {"gains": {"in1": 10}}, MachineContext())
    i.bind_wiring({"in1", "ic"})
    u = np.zeros((7, 3))
    u[0] = [1.0, 0.0, -2.0]
    u[6] = [10.0, 20.0, 30.0]
    x = np.zeros((1, 3))
    np.testing.assert_allclose(i.deriv(0.0, u, x), [[-10.0, 0.0, 20.0]])
    np.testing.assert_allclose(i.reset_state(0.0, u, x), [[-10.0, -20.0, -30.0]])
    # a parameter IC broadcasts to the batch of the state
    j = integ({"ic": 50.0})
    np.testing.assert_allclose(j.reset_state(0.0, u, x), [[-50.0, -50.0, -50.0]])
    np.testing.assert_allclose(j.output(0.0, u, np.array([[1.0, 2.0, 3.0]]))[0], [1, 2, 3])


def test_euler_ramp_matches_equation():
    # a constant -1 V on in1 ramps the output up at 1 V/s from the IC: x(2) = -(-10) + 2 = 12
    i = integ({"ic": -10.0})
    u = [-1.0] + [0.0] * 6
    x = i.reset_state(0.0, u, i.initial_state())
    dt = 0.01
    for n in range(200):
        x = x + dt * i.deriv(n * dt, u, x)
    assert i.output(2.0, u, x)[0] == pytest.approx(12.0)


def test_static_values():
    i = integ({"ic": -100.0, "gains": {"in1": 10}})
    i.bind_wiring({"in1"})
    assert i.static_values() == "ic=-100 x10"


def test_rate_hint():
    i = integ({"ic": 0.0, "gains": {"in2": 10}, "time_scale": 10})
    i.bind_wiring({"in1", "in2"})
    assert i.rate_hint() == pytest.approx(10 * (1 + 10))


def test_set_param_reruns_setup_and_wiring_check():
    i = integ({"ic": 0.0})
    i.bind_wiring({"in1"})
    i.set_param("ic", -50.0)
    np.testing.assert_allclose(i.reset_state(0.0, [0.0] * 7, np.array([0.0])), [50.0])
    with pytest.raises(PatchError) as err:
        i.set_param("ic", 500.0)
    assert "field ic" in err.value.one_line()


def test_mode_control_selects_operate_or_hold_by_the_logic_level():
    from analogsim.component import MachineContext
    from analogsim.components.integrator import Integrator
    c = Integrator("I01", {"ic": 0.0, "mode_control": {"high": "operate", "low": "RESET"}},
                   MachineContext())
    assert c.inputs[-1] == "mc" and c.mc_modes == ("OPERATE", "RESET")
    assert c.reset_levels == (False,) and c.rate_gate == ("mc", 1.0, 0.0)
    u = [1.0] + [0.0] * 5 + [0.0]
    assert c.deriv(0.0, u + [100.0], [0.0])[0] == -1.0   # high: integrates
    assert c.deriv(0.0, u + [-100.0], [0.0])[0] == 0.0   # low: held (re-set at the throw)


def test_mode_control_refuses_bad_modes_and_a_missing_cord():
    import pytest
    from analogsim.component import MachineContext
    from analogsim.components.integrator import Integrator
    from analogsim.errors import PatchError
    with pytest.raises(PatchError, match="not one of"):
        Integrator("I01", {"ic": 0.0, "mode_control": {"high": "RUN"}}, MachineContext())
    with pytest.raises(PatchError, match="high and/or low"):
        Integrator("I01", {"ic": 0.0, "mode_control": {"up": "HOLD"}}, MachineContext())
    c = Integrator("I01", {"ic": 0.0, "mode_control": {"low": "HOLD"}}, MachineContext())
    with pytest.raises(PatchError, match="wire a comparator's state to .mc"):
        c.bind_wiring(set())
