"""The automatic RK4 step of a realistic patch (engine/driver.py ``auto_step``): self-settling
states (servo shafts, overload recovery) are stepped for stability only, h wn <= 1, the step's
accuracy chosen on the circuit's slow modes. Checked against the servo's analytic response
(2nd order, rate limited) and against the same realistic runs at the old step 1/(100 wn)."""
import math
from types import SimpleNamespace

import numpy as np
import pytest

import analogsim
from analogsim import defaults
from analogsim import realism as rl
from analogsim.engine.driver import auto_step
from analogsim.realism.servos import ServoShaft

from .helpers import fit_sine, run
from .test_servos import WN, ZETA, servo_patch

EXAMPLES = analogsim.__path__[0] + "/../patches/examples/"


def block(x0, nx, rate, settling=None):
    comp = SimpleNamespace(rate_hint=lambda: rate)
    if settling is not None:
        comp.settling_rates = lambda: [(j, settling) for j in range(nx)]
    return SimpleNamespace(x0=x0, nx=nx, comp=comp)


def oscillator_on_a_shaft(k, wn):
    """x' = -k p, y' = k x, the shaft p'' = wn^2 (y - p) - 2 zeta wn p': a slow oscillator
    (rate k) whose feedback goes through a servo shaft; its Jacobian."""
    return np.array([[0.0, 0.0, -k, 0.0],
                     [k, 0.0, 0.0, 0.0],
                     [0.0, 0.0, 0.0, 1.0],
                     [0.0, wn * wn, -wn * wn, -2 * ZETA * wn]])


def test_rule_slaves_the_fast_states_and_bounds_them_for_stability():
    wn, slack = 300.0, 1.0 + defaults.RK4_STEP_SLACK
    blocks = [block(0, 1, 1.0), block(1, 1, 1.0), block(2, 2, wn, settling=wn)]
    # slaved (p = y) the oscillator has rate k: accuracy asks 1 / (100 k) ...
    assert auto_step(blocks, oscillator_on_a_shaft(10.0, wn)) == pytest.approx(
        slack / (100 * 10.0), rel=1e-6)
    # ... unless the shaft's stability asks less: h wn = 2.6 / 2.6 = 1
    assert auto_step(blocks, oscillator_on_a_shaft(1.0, wn)) == pytest.approx(slack / wn,
                                                                               rel=1e-3)
    # without the declaration the shaft is a slow mode: 100 steps per 1/wn, as before
    plain = [block(0, 1, 1.0), block(1, 1, 1.0), block(2, 2, wn)]
    assert auto_step(plain, oscillator_on_a_shaft(1.0, wn)) == pytest.approx(
        slack / (100 * wn), rel=1e-3)
    # no Jacobian: the rate hints, the settling block's left to the stability bound
    assert auto_step(blocks, None) == pytest.approx(slack / wn)
    assert auto_step(plain, None) == pytest.approx(slack / (100 * wn))


def shaft_run(source, duration, interval):
    p = servo_patch(source, duration=duration, step=None, interval=interval)
    return run(p, effects=["servo_dynamics"])


@pytest.mark.parametrize("f_hz", [0.5, 1.0, 3.0])
def test_small_signal_lag_and_gain_at_the_automatic_step(f_hz):
    # nothing slow in the patch: the step is RK4_MAX_STEP, h wn = 0.94. RK4 then follows the
    # linear servo to (w / wn)^2 / 70 of its gain (6e-4 at w = wn / 5), 1e-4 rad of its lag
    _, prog, r = shaft_run(f"{{type: sine_cosine, frequency: {f_hz}, amplitude: 10}}", 4.0,
                           0.01)
    h = prog.auto_step()
    assert h == defaults.RK4_MAX_STEP and h * WN <= 1.0
    w = 2 * math.pi * f_hz
    keep = r.t > 0.5
    amp, lag, _ = fit_sine(r.t[keep], r.signal("SM1.out1")[keep], w)
    shaft = ServoShaft(15.0, ZETA)
    assert lag == pytest.approx(shaft.phase_lag(w), abs=1e-4)
    assert amp / 10.0 == pytest.approx(shaft.gain(w), rel=1e-3)


def test_rate_limited_step_is_a_ramp_at_w_max_at_the_automatic_step():
    src = "{type: step, t0: 0.05, amplitude: 100}"
    _, prog, r = shaft_run(src, 0.5, 0.01)
    assert prog.auto_step() == defaults.RK4_MAX_STEP
    fine = run(servo_patch(src, duration=0.5, step=5e-4, interval=0.01),
               effects=["servo_dynamics"])[2]
    op = np.r_[True, np.diff(r.t) > 0]  # the HOLD sample repeats the last time
    t, pos, ref = r.t[op], r.signal("SM1.out1")[op], fine.signal("SM1.out1")[op]
    rate = np.diff(pos) / np.diff(t)
    ramp = (t[1:] > 0.055) & (t[1:] < 0.14)  # the 0.1-s ramp less its corners
    np.testing.assert_allclose(rate[ramp], 1000.0, rtol=1e-9)  # w_max exactly
    assert rate.max() <= 1000.0 * (1 + 1e-9)
    # the ramp's corners last wn^-1-ish (the shaft reaches w_max in w_max / (wn^2 100 V) =
    # 1.1 ms, a tenth of a step): unresolved there, within 1 % of the step; settled, exact
    assert np.max(np.abs(pos - ref)) < 1.0
    assert np.max(np.abs(pos - ref)[t > 0.3]) < 1e-2


def realistic(name, duration):
    p = analogsim.load(EXAMPLES + f"{name}.yaml")
    p.run.duration = duration
    return rl.compile(p, "pace-231r", seed=1)


@pytest.mark.slow
@pytest.mark.parametrize("name, duration", [("vanderpol", 10.0), ("lorenz", 10.0),
                                            ("division", 3.0)])
def test_example_patch_at_the_automatic_step_agrees_with_the_old_step(name, duration):
    # the old rule stepped the servos for accuracy: 1 / (100 wn). Agreement within 1e-3 of
    # full scale: below the smallest imperfection the profile models (multiplier static
    # error 0.1 % FS, squarer segments 0.25 %), so the step adds no error one could see
    prog = realistic(name, duration)
    h = prog.auto_step()
    assert h * WN <= 1.0 + defaults.RK4_STEP_SLACK
    assert h > 40.0 / (100 * WN)  # 40 times fewer steps at least
    new, old = prog.run(), realistic(name, duration).run(step=1.0 / (100 * WN))
    assert new.t.shape == old.t.shape
    dev = max(np.max(np.abs(new.signals[k] - old.signals[k])) for k in old.signals)
    assert dev < 1e-3 * defaults.V_REF


@pytest.mark.slow
def test_adaptive_method_on_a_realistic_patch():
    prog = realistic("vanderpol", 10.0)
    new = prog.run(method="adaptive")
    old = realistic("vanderpol", 10.0).run(step=1.0 / (100 * WN))
    dev = max(np.max(np.abs(new.signals[k] - old.signals[k])) for k in old.signals)
    assert dev < 1e-3 * defaults.V_REF
