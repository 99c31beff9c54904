"""Servo multipliers and resolvers as servos; static error; wiper noise
(analogsim/realism/servos.py)."""
import math

import numpy as np
import pytest

from analogsim.component import MachineContext
from analogsim.realism.servos import RealResolver, RealServoMultiplier, ServoShaft
from analogsim.realism.signals import PeriodicError, SmoothError

from .helpers import PACE, fit_sine, patch, run

WN = 2 * math.pi * 15.0
ZETA = 0.7


def servo_patch(source, duration, step=5e-4, interval=0.002):
    """A servo multiplier whose shaft follows ``source``; cup 1 on +REF reads the shaft."""
    return patch([f"S01: {source}", "SM1: {type: servo_multiplier}"],
                 [f"S01 -> SM1.shaft", "+REF -> SM1.in1"], duration=duration,
                 record_interval=interval, step=step)


def test_contract_drops_the_shaft_feedthrough_and_adds_two_states():
    m = RealServoMultiplier("SM1", {}, MachineContext(),
                            dynamics=dict(PACE.effects["servo_dynamics"].params))
    assert m.nstates == 2 and not m.mode_controlled
    assert "shaft" not in m.feedthrough and "in1" in m.feedthrough
    assert m.inputs[0] == "shaft" and len(m.outputs) == 5
    assert m.rate_hint() == pytest.approx(WN)
    u = [40.0, 100.0, 0, 0, 0, 0]
    np.testing.assert_allclose(m.reset_state(0.0, u, np.zeros(2)), [40.0, 0.0])
    assert m.output(0.0, u, np.array([10.0, 0.0]))[0] == pytest.approx(10.0)  # the shaft, not u


@pytest.mark.slow
@pytest.mark.parametrize("f_hz", [1.0, 3.0, 6.0])
def test_servo_lags_a_sine_by_the_second_order_phase(f_hz):
    # 10 V sine: peak rate 2 pi f 10 <= 377 V/s, well below the 1000 V/s rate limit
    p = servo_patch(f"{{type: sine_cosine, frequency: {f_hz}, amplitude: 10}}", duration=2.0)
    _, _, r = run(p, effects=["servo_dynamics"])
    w = 2 * math.pi * f_hz
    keep = r.t > 0.5  # after the start transient (decays as exp(-zeta wn t))
    amp, lag, _ = fit_sine(r.t[keep], r.signal("SM1.out1")[keep], w)
    q = w / WN
    expected_lag = math.atan2(2 * ZETA * q, 1 - q * q)
    expected_gain = 1 / math.hypot(1 - q * q, 2 * ZETA * q)
    assert lag == pytest.approx(expected_lag, abs=2e-4)
    assert amp == pytest.approx(10 * expected_gain, rel=2e-4)
    assert ServoShaft(15.0, 0.7).phase_lag(w) == pytest.approx(expected_lag)


def test_rate_limit_caps_the_shaft_velocity():
    # a full-scale step: the shaft ramps at the rate limit (1000 V/s), 100 V in about 0.1 s
    p = servo_patch("{type: step, t0: 0.05, amplitude: 100}", duration=0.4, interval=0.001)
    _, _, r = run(p, effects=["servo_dynamics"])
    op = np.r_[True, np.diff(r.t) > 0]  # the HOLD sample repeats the last time
    pos, t = r.signal("SM1.out1")[op], r.t[op]
    rate = np.diff(pos) / np.diff(t)
    assert rate.max() <= 1000.0 * (1 + 1e-9)
    assert rate.max() >= 999.0  # it does reach the limit
    t10 = t[np.argmax(pos >= 10)]
    t90 = t[np.argmax(pos >= 90)]
    assert t90 - t10 == pytest.approx(0.08, abs=0.006)
    assert pos[-1] == pytest.approx(100.0, abs=0.05)


def test_small_step_is_linear_second_order_overshoot():
    p = servo_patch("{type: step, t0: 0.01, amplitude: 1}", duration=0.4, interval=0.0005,
                    step=2.5e-4)
    _, _, r = run(p, effects=["servo_dynamics"])
    overshoot = r.signal("SM1.out1").max() - 1.0
    assert overshoot == pytest.approx(math.exp(-ZETA * math.pi / math.sqrt(1 - ZETA ** 2)),
                                      rel=2e-3)


def test_without_rate_limit_the_large_step_is_linear_too():
    p = servo_patch("{type: step, t0: 0.01, amplitude: 100}", duration=0.2, interval=0.0005,
                    step=2.5e-4)
    _, _, r = run(p, effects=["servo_dynamics"], servo_dynamics={"max_rate_v_per_s": None})
    assert r.signal("SM1.out1").max() == pytest.approx(104.6, abs=0.05)


def test_settle_starts_the_shaft_on_its_input():
    p = patch(["P01: {type: pot, setting: 0.6}", "SM1: {type: servo_multiplier}"],
              ["+REF -> P01", "P01 -> SM1.shaft", "+REF -> SM1.in1"], duration=0.1, step=1e-3)
    real, prog, r = run(p, effects=["servo_dynamics"])
    assert real.components["SM1"].preset[0] == pytest.approx(60.0)
    np.testing.assert_allclose(r.signal("SM1.out1"), 60.0, atol=1e-9)


def test_engine_reset_settles_servos_by_itself():
    from analogsim.engine import compile_patch
    from analogsim.realism import apply
    p = patch(["P01: {type: pot, setting: 0.6}", "SM1: {type: servo_multiplier}"],
              ["+REF -> P01", "P01 -> SM1.shaft", "+REF -> SM1.in1"], duration=0.1, step=1e-3)
    r = compile_patch(apply(p, PACE.only("servo_dynamics"))).run()
    np.testing.assert_allclose(r.signal("SM1.out1"), 60.0, atol=1e-6)


def test_multiplier_static_error_follows_its_curve_and_bound():
    m = RealServoMultiplier("SM1", {}, MachineContext(), static_error={"fraction_fs": 0.001},
                            seed=3)
    m.bind_wiring({"shaft", "in1", "in2"})
    curve = SmoothError(3, "multiplier_static_error", "SM1", 0)
    shafts = np.linspace(-100, 100, 401)
    errs = []
    for s in shafts:
        out = m.output(0.0, [s, 100.0, -50.0, 0, 0, 0], [])
        assert out[0] == pytest.approx((s / 100 + 0.001 * curve(s / 100)) * 100.0, abs=1e-12)
        errs.append(out[0] - s)
    errs = np.abs(errs)
    assert errs.max() <= 0.1 + 1e-12  # 0.1 % of the 100 V excitation
    assert errs.max() > 0.09
    assert errs[0] < 1e-12 and errs[-1] < 1e-12  # exact at the winding ends
    # each cup has its own curve
    out = m.output(0.0, [37.0, 100.0, 100.0, 0, 0, 0], [])
    assert out[0] != out[1]


def inverse_patch(f_hz, amplitude=100.0, duration=2.0, step=5e-4):
    return patch([f"SC1: {{type: sine_cosine, frequency: {f_hz}, amplitude: {amplitude}}}",
                  "SR1: {type: resolver, mode: inverse}"],
                 ["SC1.sin -> SR1.y", "SC1.cos -> SR1.x"], duration=duration,
                 record_interval=0.002, step=step)


def wrap(v):
    return (v + 100.0) % 200.0 - 100.0


@pytest.mark.slow
def test_inverse_resolver_theta_lags_a_turning_vector():
    # (x, y) turns at 0.5 Hz: a ramp in angle of 100 V/s (180 deg/s). The servo nulling
    # r sin(dtheta) settles at sin(dtheta) = 2 zeta Omega / wn behind (type-1 velocity lag).
    f = 0.5
    _, _, r = run(inverse_patch(f), effects=["resolver_dynamics"])
    keep = r.t > 0.5
    ideal = wrap(np.degrees(2 * np.pi * f * r.t) * 100 / 180)
    lag_v = wrap(ideal - r.signal("SR1.theta"))[keep]
    expected = math.degrees(math.asin(2 * ZETA * 2 * math.pi * f / WN)) * 100 / 180
    np.testing.assert_allclose(lag_v, expected, rtol=2e-3)
    # r is the in-line component through the lagging shaft: 100 cos(dtheta)
    np.testing.assert_allclose(r.signal("SR1.r")[keep], 100 * math.cos(math.radians(
        expected * 180 / 100)), rtol=1e-5)
    assert r.signal("SR1.theta").max() <= 100.0 and r.signal("SR1.theta").min() > -100.0


@pytest.mark.slow
def test_inverse_resolver_servo_is_slower_at_small_radius():
    f = 0.5
    _, _, r100 = run(inverse_patch(f, 100.0), effects=["resolver_dynamics"])
    _, _, r25 = run(inverse_patch(f, 25.0), effects=["resolver_dynamics"])
    keep = r100.t > 1.0
    ideal = wrap(np.degrees(2 * np.pi * f * r100.t) * 100 / 180)
    lag100 = np.mean(wrap(ideal - r100.signal("SR1.theta"))[keep])
    lag25 = np.mean(wrap(ideal - r25.signal("SR1.theta"))[keep])
    # loop gain ~ r: sin(lag) = 2 zeta wn Omega / (wn^2 r / v_ref)  -> 4x at r = 25 V
    assert math.sin(math.radians(lag25 * 1.8)) == pytest.approx(
        4 * math.sin(math.radians(lag100 * 1.8)), rel=5e-3)


@pytest.mark.slow
def test_forward_resolver_shaft_lags_theta():
    f = 2.0
    p = patch([f"SC1: {{type: sine_cosine, frequency: {f}, amplitude: 20}}",
               "SR1: {type: resolver, mode: forward}"],
              ["SC1.sin -> SR1.theta", "+REF -> SR1.r"], duration=2.0, record_interval=0.002,
              step=5e-4)
    real, _, r = run(p, effects=["resolver_dynamics"])
    assert "theta" not in real.components["SR1"].feedthrough
    keep = r.t > 0.5
    shaft_v = np.degrees(np.arctan2(r.signal("SR1.sin"), r.signal("SR1.cos"))) * 100 / 180
    w = 2 * math.pi * f
    amp, lag, _ = fit_sine(r.t[keep], shaft_v[keep], w)
    q = w / WN
    assert lag == pytest.approx(math.atan2(2 * ZETA * q, 1 - q * q), abs=2e-4)
    assert amp == pytest.approx(20 / math.hypot(1 - q * q, 2 * ZETA * q), rel=2e-4)


def test_resolver_static_error_follows_its_curves():
    res = RealResolver("SR1", {"mode": "forward"}, MachineContext(),
                       static_error={"fraction_fs": 0.002}, seed=5)
    res.bind_wiring({"r", "theta", "c1"})
    es = PeriodicError(5, "resolver_static_error", "SR1", 0, "sin")
    ec = PeriodicError(5, "resolver_static_error", "SR1", 0, "cos")
    worst = 0.0
    for th_v in np.linspace(-100, 100, 181):
        th = math.radians(th_v * 1.8)
        out = res.output(0.0, [100.0, th_v, 50.0, 0.0], [])
        assert out[0] == pytest.approx(100 * (math.sin(th) + 0.002 * es(th)), abs=1e-12)
        assert out[1] == pytest.approx(100 * (math.cos(th) + 0.002 * ec(th)), abs=1e-12)
        worst = max(worst, abs(out[0] - 100 * math.sin(th)), abs(out[1] - 100 * math.cos(th)))
    assert 0.15 < worst <= 0.2 + 1e-12  # 0.2 % of the 100 V excitation


def noise_patch(duration=2.0):
    return patch(["P01: {type: pot, setting: 0.2}", "SR1: {type: resolver, mode: forward}"],
                 ["+REF -> P01", "P01 -> SR1.theta", "+REF -> SR1.r"], duration=duration,
                 record_interval=0.001)


@pytest.mark.slow
def test_wiper_noise_same_seed_same_trace_other_seed_other_trace():
    p = noise_patch()
    _, _, a = run(p, seed=11, effects=["resolver_wiper_noise"])
    _, _, b = run(p, seed=11, effects=["resolver_wiper_noise"])
    _, _, c = run(p, seed=12, effects=["resolver_wiper_noise"])
    np.testing.assert_array_equal(a.signal("SR1.sin"), b.signal("SR1.sin"))
    assert np.max(np.abs(a.signal("SR1.sin") - c.signal("SR1.sin"))) > 0.05
    ideal = 100 * math.sin(math.radians(20 * 1.8))
    noise = a.signal("SR1.sin") - ideal
    # rms 0.05 % of the 100 V excitation (1000 noise samples: +-10 %)
    assert np.sqrt(np.mean(noise ** 2)) == pytest.approx(0.05, rel=0.15)
    # sin and cos carry independent noise
    other = a.signal("SR1.cos") - 100 * math.cos(math.radians(36))
    assert abs(np.corrcoef(noise, other)[0, 1]) < 0.15


def test_wiper_noise_does_not_depend_on_the_step():
    p = noise_patch(duration=0.3)
    _, _, a = run(p, seed=4, effects=["resolver_wiper_noise"])
    p.run.step = 1e-4
    _, _, b = run(p, seed=4, effects=["resolver_wiper_noise"])
    np.testing.assert_allclose(a.signal("SR1.sin"), b.signal("SR1.sin"), atol=1e-12)


def test_wiper_noise_on_the_constant_speed_resolver():
    p = patch(["SC1: {type: sine_cosine, frequency: 1.0, amplitude: 50}"], [], duration=1.0,
              record_interval=0.001)
    _, _, r = run(p, effects=["resolver_wiper_noise"])
    noise = r.signal("SC1.sin") - 50 * np.sin(2 * np.pi * r.t)
    assert np.sqrt(np.mean(noise ** 2)) == pytest.approx(0.025, rel=0.2)


def test_inverse_resolver_static_error_shifts_the_null_and_r():
    res = RealResolver("SR1", {"mode": "inverse"}, MachineContext(),
                       static_error={"fraction_fs": 0.002}, seed=5)
    res.bind_wiring({"y", "x"})
    es = PeriodicError(5, "resolver_static_error", "SR1", 0, "sin")
    ec = PeriodicError(5, "resolver_static_error", "SR1", 0, "cos")
    worst_r = worst_th = 0.0
    for deg in np.linspace(-170, 170, 35):
        th0 = math.radians(deg)
        y, x = 80 * math.sin(th0), 80 * math.cos(th0)
        r_out, th_v = res.output(0.0, [y, x, 0.0, 0.0], [])[:2]
        th = math.radians(th_v * 1.8)
        s, c = math.sin(th) + 0.002 * es(th), math.cos(th) + 0.002 * ec(th)
        assert y * c - x * s == pytest.approx(0.0, abs=1e-6)  # the servo sits on the null
        assert r_out == pytest.approx(x * c + y * s, abs=1e-12)
        worst_r = max(worst_r, abs(r_out - 80))
        worst_th = max(worst_th, abs(th - th0))
    assert 0.02 < worst_r < 0.25 and 1e-4 < worst_th < 5e-3
