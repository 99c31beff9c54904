import numpy as np
import pytest

from analogsim.component import MachineContext
from analogsim.components.amplifiers import HighGain, Inverter, Summer
from analogsim.errors import PatchError

INS = ("in1", "in2", "in3", "in4", "in5", "in6")


def u_with(**vals):
    return [vals.get(p, 0.0) for p in INS]


def test_summer_ports_limits_feedthrough():
    s = Summer("A01", {}, MachineContext())
    assert s.inputs == INS
    assert s.outputs == ("out",)
    assert s.feedthrough == frozenset(INS)
    assert s.limits == {"out": 100.0}
    assert s.resources == {"amplifier": 1}
    assert s.nstates == 0


def test_summer_inputs_follow_machine():
    s = Summer("A01", {}, MachineContext(amplifier_inputs=3))
    assert s.inputs == ("in1", "in2", "in3")


def test_summer_equation():
    # -(1*10 + 10*2 + 1*(-5)) = -25
    s = Summer("A01", {"gains": {"in2": 10}}, MachineContext())
    assert s.output(0.0, u_with(in1=10.0, in2=2.0, in3=-5.0), []) == [pytest.approx(-25.0)]


def test_summer_bad_gain_rejected():
    with pytest.raises(PatchError) as err:
        Summer("A07", {"gains": {"in1": 5}}, MachineContext())
    line = err.value.one_line()
    assert "component A07" in line and "field gains" in line and "5" in line


def test_summer_unknown_port_rejected():
    with pytest.raises(PatchError) as err:
        Summer("A07", {"gains": {"in9": 10}}, MachineContext())
    assert "field gains" in err.value.one_line() and "in9" in err.value.one_line()


def test_summer_non_numeric_gain_rejected():
    with pytest.raises(PatchError) as err:
        Summer("A07", {"gains": {"in1": "ten"}}, MachineContext())
    assert "field gains" in err.value.one_line()


def test_summer_gains_not_mapping_rejected():
    with pytest.raises(PatchError) as err:
        Summer("A07", {"gains": [1, 10]}, MachineContext())
    assert "field gains" in err.value.one_line()


def test_summer_batch():
    s = Summer("A01", {"gains": {"in1": 10}}, MachineContext())
    u = np.zeros((6, 3))
    u[0] = [1.0, 2.0, 3.0]
    u[1] = [-10.0, 0.0, 10.0]
    out = s.output(0.0, u, [])
    np.testing.assert_allclose(out[0], [0.0, -20.0, -40.0])


def test_summer_static_values():
    s = Summer("A01", {"gains": {"in2": 10}}, MachineContext())
    s.bind_wiring({"in1", "in2"})
    assert s.static_values() == "x1,x10"


def test_inverter():
    a = Inverter("A02", {}, MachineContext())
    assert a.inputs == ("in",) and a.outputs == ("out",)
    assert a.feedthrough == frozenset({"in"})
    assert a.limits == {"out": 100.0}
    assert a.resources == {"amplifier": 1}
    assert a.output(0.0, [37.5], []) == [-37.5]
    np.testing.assert_allclose(a.output(0.0, [np.array([1.0, -2.0, 0.0])], [])[0], [-1, 2, 0])


def test_highgain_equation_and_contract():
    h = HighGain("A03", {"gains": {"in2": 10}}, MachineContext())
    assert h.inputs == INS
    assert h.feedthrough == frozenset(INS)
    assert h.limits == {"out": 100.0}
    assert h.resources == {"amplifier": 1}
    # -1e7 * (1e-6 + 10 * (-2e-7)) = -1e7 * (-1e-6) = 10
    assert h.output(0.0, u_with(in1=1e-6, in2=-2e-7), [])[0] == pytest.approx(10.0)


def test_highgain_override_and_machine_gain():
    assert HighGain("A03", {}, MachineContext(high_gain=1e5)).open_loop_gain == 1e5
    h = HighGain("A03", {"gain": 1000.0}, MachineContext())
    assert h.output(0.0, u_with(in1=0.01), [])[0] == pytest.approx(-10.0)
    with pytest.raises(PatchError) as err:
        HighGain("A03", {"gain": 0.0}, MachineContext())
    assert "field gain" in err.value.one_line()


def test_highgain_batch():
    h = HighGain("A03", {"gain": 100.0}, MachineContext())
    u = [np.array([0.1, 0.0, -0.1])] + [0.0] * 5
    np.testing.assert_allclose(h.output(0.0, u, [])[0], [-10.0, 0.0, 10.0])
