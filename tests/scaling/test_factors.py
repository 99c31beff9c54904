"""The one scaling: series, pot x gain, time scale, recovery."""
import math

import pytest

from analogsim.scaling import (SERIES, ScalingError, choose_time_scale, coefficient,
                               gain_and_setting, nice_ceil, nice_floor, scale_factor)
from analogsim.scaling.factors import Recovery, is_exact


def test_series_is_one_two_five():
    assert SERIES == (1.0, 2.0, 5.0)
    assert [nice_floor(x) for x in (0.99, 1.0, 3.7, 4.99, 9.99, 250.0)] == [0.5, 1, 2, 2, 5, 200]
    assert [nice_ceil(x) for x in (0.99, 1.0, 1.01, 2.8, 5.01)] == [1, 1, 2, 5, 10]


def test_scale_factor_puts_the_peak_at_or_below_the_reference_within_a_factor_2_5():
    for peak in (0.013, 0.5, 0.763, 2.0086, 27.0, 48.0, 1234.0):
        for margin in (1.0, 1.1, 1.25):
            s = scale_factor(peak, margin)
            assert s * peak * margin <= 100.0 * (1 + 1e-12)
            assert s * peak * margin > 100.0 / 2.5 * (1 - 1e-12)  # the widest gap, 2 -> 5
    with pytest.raises(ScalingError):
        scale_factor(0.0)


def test_coefficients_as_pot_times_gain():
    c = coefficient(4.0, "k")
    assert (c.gain, c.setting) == (10, 0.4) and c.error == 0
    assert coefficient(1.0, "one").setting is None          # a direct cord
    assert coefficient(10.0 * (1 + 1e-12), "ten").setting is None
    c = coefficient(0.123456, "c")
    assert (c.gain, c.setting) == (1, 0.1235) and c.error == pytest.approx(4.4e-5 / 0.123456, rel=1e-2)
    assert is_exact(c.setting)
    with pytest.raises(ScalingError, match="exceeds gain 10"):
        coefficient(10.5, "too big")
    with pytest.raises(ScalingError, match="below the smallest pot setting"):
        coefficient(4e-5, "too small")
    assert gain_and_setting(0.0, "zero") == (1, 0.0)
    with pytest.raises(ScalingError, match="sign error"):
        gain_and_setting(-0.1, "negative")


def test_time_scale_real_time_unless_the_rates_or_servos_need_slower():
    ts = choose_time_scale(4.0, 0.8, 2.0, servos=False)
    assert (ts.beta, ts.switch) == (1.0, 1)
    ts = choose_time_scale(28.0, 1.0, 20.0, servos=False)
    assert (ts.beta, ts.switch) == (5.0, 1)                    # 28/5 = 5.6 <= 10
    ts = choose_time_scale(28.0, 1.0, 20.0, servos=True)       # 20 rad/s / 3 -> beta 10
    assert ts.beta == 10.0
    ts = choose_time_scale(1.0, 1.0, 1.0, servos=False, beta=0.05)
    assert (ts.beta, ts.switch) == (0.05, 10)                  # 1/0.05 = 20 -> x10
    with pytest.raises(ScalingError):
        choose_time_scale(1.0, 1.0, 1.0, servos=False, beta=0.001)


def test_recovery_is_the_inverse_of_the_scaling():
    r = Recovery(scale=40.0, beta=5.0)
    assert r.value(80.0) == 2.0 and r.time(10.0) == 2.0
    assert math.isclose(r.value(40.0 * 0.5), 0.5)
