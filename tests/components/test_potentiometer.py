import numpy as np
import pytest

from analogsim.component import MachineContext
from analogsim.components.potentiometer import Potentiometer
from analogsim.errors import PatchError


def pot(**params):
    return Potentiometer("P01", params, MachineContext())


def test_ports_and_contract():
    p = pot(setting=0.25)
    assert p.inputs == ("in", "low")
    assert p.outputs == ("out",)
    assert p.feedthrough == frozenset({"in", "low"})
    assert p.limits == {}  # a divider, not an amplifier
    assert p.resources == {}
    assert p.nstates == 0


def test_grounded_output():
    p = pot(setting=0.25)
    assert p.output(0.0, [80.0, 0.0], []) == [pytest.approx(20.0)]
    assert p.ratio() == 0.25


def test_ungrounded_output():
    # low + a (in - low) = -20 + 0.25 * (80 - (-20)) = 5
    p = pot(setting=0.25, grounded=False)
    assert p.output(0.0, [80.0, -20.0], []) == [pytest.approx(5.0)]


def test_setting_extremes():
    assert pot(setting=0.0).output(0, [100.0, 0.0], [])[0] == 0.0
    assert pot(setting=1.0).output(0, [100.0, 0.0], [])[0] == 100.0


@pytest.mark.parametrize("bad", [1.2, -0.1])
def test_setting_out_of_range_rejected(bad):
    with pytest.raises(PatchError) as err:
        pot(setting=bad)
    line = err.value.one_line()
    assert "component P01" in line and "field setting" in line


def test_setting_required():
    with pytest.raises(PatchError) as err:
        Potentiometer("P02", {}, MachineContext())
    assert "field setting" in err.value.one_line()


def test_low_wired_on_grounded_pot_rejected():
    p = pot(setting=0.5)
    with pytest.raises(PatchError) as err:
        p.bind_wiring({"in", "low"})
    assert "field low" in err.value.one_line()
    pot(setting=0.5, grounded=False).bind_wiring({"in", "low"})


def test_batch():
    p = pot(setting=0.5, grounded=False)
    out = p.output(0.0, [np.array([100.0, 0.0, -100.0]), np.array([0.0, 10.0, 20.0])], [])
    np.testing.assert_allclose(out[0], [50.0, 5.0, -40.0])


def test_static_values():
    assert pot(setting=0.5).static_values() == "0.5000"


def test_set_param():
    p = pot(setting=0.5)
    p.set_param("setting", 0.1)
    assert p.output(0.0, [100.0, 0.0], [])[0] == pytest.approx(10.0)
    with pytest.raises(PatchError):
        p.set_param("setting", 1.5)
