"""The squarer as N diode segments (analogsim/realism/dfg.py)."""
import numpy as np
import pytest

from analogsim.component import MachineContext
from analogsim.realism.dfg import RealSquarer

from .helpers import patch, run


def sq(function="square", segments=10, fit="chord"):
    return RealSquarer("Q01", {"function": function}, MachineContext(),
                       segments={"segments": segments, "fit": fit})


def test_chord_segments_hand_values():
    q = sq()
    # breakpoints every 10 V are exact; mid-segment the chord is h^2 / (4 v_ref) = 0.25 V high
    for x in (0.0, 10.0, 30.0, -40.0, 100.0):
        assert q.output(0.0, [x], [])[0] == pytest.approx(x * x / 100, abs=1e-12)
    assert q.output(0.0, [5.0], [])[0] == pytest.approx(0.5)  # chord (0,0)-(10,1)
    assert q.output(0.0, [55.0], [])[0] == pytest.approx((25 + 36) / 2)
    xs = np.linspace(-100, 100, 4001)
    err = np.array([q.output(0.0, [x], [])[0] for x in xs]) - xs ** 2 / 100
    assert err.min() >= -1e-12
    assert err.max() == pytest.approx(0.25, abs=1e-9)  # 0.25 % of full scale for N = 10
    k = np.floor(np.abs(xs) / 10)
    np.testing.assert_allclose(err, (np.abs(xs) - 10 * k) * (10 * (k + 1) - np.abs(xs)) / 100,
                               atol=1e-9)


def test_equal_ripple_and_segment_count():
    q = sq(fit="equal_ripple")
    xs = np.linspace(0, 100, 2001)
    err = q.output(0.0, [xs], [])[0] - xs ** 2 / 100
    assert err.max() == pytest.approx(0.125, abs=1e-9)
    assert err.min() == pytest.approx(-0.125, abs=1e-9)
    q20 = sq(segments=20)
    err20 = q20.output(0.0, [xs], [])[0] - xs ** 2 / 100
    assert err20.max() == pytest.approx(25.0 / 4 / 100, abs=1e-9)  # h = 5 V


def test_abs_square_keeps_the_sign():
    q = sq("abs_square")
    assert q.output(0.0, [-5.0], [])[0] == pytest.approx(-0.5)
    assert q.output(0.0, [5.0], [])[0] == pytest.approx(0.5)


def test_squarer_in_a_patch_through_the_profile():
    p = patch(["R01: {type: ramp, slope: 100}", "Q01: {type: squarer}"], ["R01 -> Q01"],
              duration=1.0, record_interval=0.0025)
    _, _, r = run(p, effects=["squarer_segments"])
    x = r.signal("R01")
    err = r.signal("Q01") - x ** 2 / 100
    assert err.max() == pytest.approx(0.25, abs=1e-3)
    assert err.min() >= -1e-12
