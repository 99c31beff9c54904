import math

import numpy as np
import pytest

from analogsim.component import MachineContext
from analogsim.components.resolver import Resolver
from analogsim.errors import PatchError


def res(**params):
    return Resolver("R01", params, MachineContext())


def test_forward_ports():
    r = res(mode="forward")
    assert r.inputs == ("r", "theta", "c1", "c2")
    assert r.outputs == ("sin", "cos", "c1_sin", "c1_cos", "c2_sin", "c2_cos")
    assert r.feedthrough == frozenset(r.inputs)
    assert r.limits == {"sin": 100.0, "cos": 100.0}
    assert r.resources == {"resolver": 1}


def test_inverse_ports():
    r = res(mode="inverse")
    assert r.inputs == ("y", "x", "c1", "c2")
    assert r.outputs == ("r", "theta", "c1_sin", "c1_cos", "c2_sin", "c2_cos")
    assert r.limits == {"r": 100.0, "theta": 100.0}
    assert r.default_output in r.outputs and r.default_input in r.inputs


def test_forward_equation():
    # theta = 50 V = 90 degrees at 100 V per 180 degrees: sin = r, cos = 0
    r = res(mode="forward")
    out = r.output(0.0, [80.0, 50.0, 40.0, 0.0], [])
    np.testing.assert_allclose(out, [80.0, 0.0, 40.0, 0.0, 0.0, 0.0], atol=1e-12)
    # theta = 100/6 V = 30 degrees: sin = r/2, cos = r*sqrt(3)/2
    out = r.output(0.0, [60.0, 100.0 / 6.0, -20.0, 10.0], [])
    s3 = math.sqrt(3.0) / 2.0
    np.testing.assert_allclose(out, [30.0, 60.0 * s3, -10.0, -20.0 * s3, 5.0, 10.0 * s3])


def test_inverse_equation():
    # y = 30, x = 40: r = 50, theta = atan2(30, 40) = 36.87 deg; cup c1 = 50 -> 30, 40
    r = res(mode="inverse")
    out = r.output(0.0, [30.0, 40.0, 50.0, 0.0], [])
    deg = math.degrees(math.atan2(30.0, 40.0))
    np.testing.assert_allclose(out, [50.0, deg * 100.0 / 180.0, 30.0, 40.0, 0.0, 0.0])


def test_inverse_quadrants():
    # y = 0, x = -10: theta = 180 deg = 100 V; y = -10, x = 0: -90 deg = -50 V
    r = res(mode="inverse")
    assert r.output(0.0, [0.0, -10.0, 0, 0], [])[1] == pytest.approx(100.0)
    assert r.output(0.0, [-10.0, 0.0, 0, 0], [])[1] == pytest.approx(-50.0)


def test_round_trip():
    fwd, inv = res(mode="forward"), res(mode="inverse")
    s, c = fwd.output(0.0, [70.0, -30.0, 0, 0], [])[:2]
    rr, th = inv.output(0.0, [s, c, 0, 0], [])[:2]
    assert rr == pytest.approx(70.0) and th == pytest.approx(-30.0)


def test_volts_per_degree():
    r = res(mode="forward", volts_per_degree=1.0)
    np.testing.assert_allclose(r.output(0.0, [10.0, 90.0, 0, 0], [])[:2], [10.0, 0.0],
                               atol=1e-12)
    with pytest.raises(PatchError) as err:
        res(mode="forward", volts_per_degree=-1.0)
    assert "field volts_per_degree" in err.value.one_line()


def test_mode_validation():
    with pytest.raises(PatchError) as err:
        res(mode="sideways")
    assert "component R01" in err.value.one_line() and "field mode" in err.value.one_line()
    with pytest.raises(PatchError):
        Resolver("R01", {}, MachineContext())


def test_missing_inputs_rejected():
    with pytest.raises(PatchError) as err:
        res(mode="forward").bind_wiring({"r"})
    assert "field theta" in err.value.one_line()
    with pytest.raises(PatchError) as err:
        res(mode="inverse").bind_wiring({"y"})
    assert "field x" in err.value.one_line()
    res(mode="inverse").bind_wiring({"y", "x", "c1"})


def test_batch():
    r = res(mode="inverse")
    u = [np.array([0.0, 10.0, -10.0]), np.array([10.0, 0.0, 0.0]),
         np.array([1.0, 2.0, 3.0]), 0.0]
    out = r.output(0.0, u, [])
    np.testing.assert_allclose(out[0], [10.0, 10.0, 10.0])
    np.testing.assert_allclose(out[1], [0.0, 50.0, -50.0])
    np.testing.assert_allclose(out[2], [0.0, 2.0, -3.0], atol=1e-12)
    np.testing.assert_allclose(out[3], [1.0, 0.0, 0.0], atol=1e-12)
    assert np.shape(out[5]) == (3,)
