import math

import numpy as np
import pytest

from analogsim.component import MachineContext
from analogsim.components.sources import Ramp, SineCosine, Step
from analogsim.errors import PatchError


def test_step():
    s = Step("S01", {"t0": 1.0, "amplitude": 40.0}, MachineContext())
    assert s.inputs == () and s.outputs == ("out",) and s.nstates == 0
    assert s.output(0.5, [], [])[0] == 0.0
    assert s.output(1.0, [], [])[0] == 40.0
    np.testing.assert_allclose(s.output(np.array([0.0, 1.0, 2.0]), [], [])[0], [0, 40, 40])
    assert Step("S02", {}, MachineContext()).output(0.0, [], [])[0] == 100.0
    with pytest.raises(PatchError) as err:
        Step("S03", {"amplitude": 200.0}, MachineContext())
    assert "component S03" in err.value.one_line() and "field amplitude" in err.value.one_line()


def test_ramp():
    r = Ramp("S04", {"t0": 2.0, "slope": 5.0}, MachineContext())
    assert r.outputs == ("out",) and r.limits == {"out": 100.0}
    assert r.output(1.0, [], [])[0] == 0.0
    assert r.output(6.0, [], [])[0] == pytest.approx(20.0)
    np.testing.assert_allclose(r.output(np.array([0.0, 2.0, 4.0]), [], [])[0], [0, 0, 10])
    with pytest.raises(PatchError):
        Ramp("S05", {}, MachineContext())


def test_sine_cosine_free_running():
    g = SineCosine("G01", {"frequency": 0.5, "phase_deg": 90.0, "amplitude": 50.0},
                   MachineContext())
    assert g.inputs == ("r",) and g.outputs == ("sin", "cos")
    assert g.feedthrough == frozenset({"r"})
    assert g.limits == {"sin": 100.0, "cos": 100.0}
    assert g.resources == {"resolver": 1}
    g.bind_wiring(set())
    # at t = 0.5 s, 0.5 Hz: angle = pi/2 + pi/2 = pi -> sin 0, cos -50
    s, c = g.output(0.5, [0.0], [])
    assert s == pytest.approx(0.0, abs=1e-12) and c == pytest.approx(-50.0)
    t = np.array([0.0, 0.25, 1.0])
    s, c = g.output(t, [0.0], [])
    ang = 2 * math.pi * 0.5 * t + math.pi / 2
    np.testing.assert_allclose(s, 50 * np.sin(ang), atol=1e-12)
    np.testing.assert_allclose(c, 50 * np.cos(ang), atol=1e-12)


def test_sine_cosine_default_amplitude():
    g = SineCosine("G01", {"frequency": 1.0}, MachineContext())
    s, c = g.output(0.25, [0.0], [])  # quarter turn
    assert s == pytest.approx(100.0) and c == pytest.approx(0.0, abs=1e-12)


def test_sine_cosine_r_input():
    g = SineCosine("G01", {"frequency": 1.0}, MachineContext())
    g.bind_wiring({"r"})
    s, c = g.output(0.0, [np.array([10.0, -20.0, 30.0])], [])
    np.testing.assert_allclose(s, [0.0, 0.0, 0.0], atol=1e-12)
    np.testing.assert_allclose(c, [10.0, -20.0, 30.0])
    h = SineCosine("G02", {"frequency": 1.0, "amplitude": 10.0}, MachineContext())
    with pytest.raises(PatchError) as err:
        h.bind_wiring({"r"})
    assert "field amplitude" in err.value.one_line()


def test_sine_cosine_frequency_required():
    with pytest.raises(PatchError) as err:
        SineCosine("G03", {}, MachineContext())
    assert "field frequency" in err.value.one_line()
