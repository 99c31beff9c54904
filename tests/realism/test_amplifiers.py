"""Amplifier junction offset, integrator drift, overload recovery
(analogsim/realism/amplifiers.py)."""
import math

import numpy as np
import pytest

from analogsim.realism.signals import draw_uniform

from .helpers import PACE, patch, run


def test_inverter_and_summer_offsets_times_the_noise_gain():
    p = patch(["P01: {type: pot, setting: 0.5}", "A01: {type: inverter}",
               "A02: {type: summer, gains: {in1: 10, in2: 1}}", "A03: {type: inverter}"],
              ["+REF -> P01", "P01 -> A01, A02.in1, A02.in2"], duration=0.05)
    _, _, r = run(p, effects=["amplifier_offset"],
                  amplifier_offset={"values": {"A01": 0.004, "A02": -0.002, "A03": 0.003}})
    # out = -sum(g u) + (1 + G) e_j; G = wired gains
    assert r.final("A01") == pytest.approx(-50.0 + 2 * 0.004, abs=1e-12)
    assert r.final("A02") == -100.0  # -550 V asked: limited, offset or not
    assert r.final("A03") == pytest.approx(0.003, abs=1e-15)  # input unwired: G = 0


def test_summer_offset_hand_value():
    p = patch(["P01: {type: pot, setting: 0.05}", "A02: {type: summer, gains: {in1: 10, in2: 1}}"],
              ["+REF -> P01", "P01 -> A02.in1, A02.in2"], duration=0.05)
    _, _, r = run(p, effects=["amplifier_offset"], amplifier_offset={"values": {"A02": -0.002}})
    assert r.final("A02") == pytest.approx(-(10 * 5.0 + 5.0) + 12 * -0.002, abs=1e-12)


def test_offsets_are_seeded_and_bounded():
    p = patch([f"A{i:02d}: {{type: inverter}}" for i in range(1, 21)], [], duration=0.01)
    real, _, r = run(p, seed=9, effects=["amplifier_offset"])
    vals = [real.realism.drawn[f"amplifier_offset.A{i:02d}"] for i in range(1, 21)]
    assert max(abs(v) for v in vals) <= 0.005
    assert len(set(vals)) == 20
    assert vals[0] == draw_uniform(9, "amplifier_offset", "A01", 0.005)
    for i, v in enumerate(vals, 1):
        assert r.final(f"A{i:02d}") == pytest.approx(v, abs=1e-15)
    real2, _, _ = run(p, seed=10, effects=["amplifier_offset"])
    assert real2.realism.drawn["amplifier_offset.A01"] != vals[0]


def test_high_gain_loop_nulls_its_offset_division_hand_value():
    # y z / 100 + x = G e_j with G = 2:  z = 100 (2 e_j - x) / y
    p = patch(["P01: {type: pot, setting: 0.3}", "P02: {type: pot, setting: 0.6}",
               "A01: {type: highgain}", "SM1: {type: servo_multiplier}"],
              ["+REF -> P01, P02", "P02 -> SM1.shaft", "A01 -> SM1.in1", "SM1.out1 -> A01.in1",
               "P01 -> A01.in2"], duration=0.05)
    _, _, r = run(p, effects=["amplifier_offset"], amplifier_offset={"values": {"A01": 0.01}})
    assert r.final("A01") == pytest.approx(100 * (0.02 - 30.0) / 60.0, abs=2e-5)


@pytest.mark.parametrize("k", [1, 10])
def test_integrator_drift_ramp(k):
    p = patch(["I01: {type: integrator, ic: 10}", "I02: {type: integrator, ic: -20}"], [],
              duration=5.0, time_scale=k, record_interval=0.1)
    _, _, r = run(p, effects=["integrator_drift"],
                  integrator_drift={"values": {"I01": 0.002, "I02": -0.0005}})
    t = r.t
    np.testing.assert_allclose(r.signal("I01"), -10 + k * 0.002 * t, atol=1e-12)
    np.testing.assert_allclose(r.signal("I02"), 20 - k * 0.0005 * t, atol=1e-12)


def test_drift_adds_to_the_integration():
    # dx/dt = -k (u) + k d with u = 10 V: out = -ic - (10 - d) t
    p = patch(["P01: {type: pot, setting: 0.1}", "I01: {type: integrator, ic: 0}"],
              ["+REF -> P01", "P01 -> I01.in1"], duration=2.0, record_interval=0.1)
    _, _, r = run(p, effects=["integrator_drift"], integrator_drift={"values": {"I01": 0.001}})
    np.testing.assert_allclose(r.signal("I01"), -(10 - 0.001) * r.t, atol=1e-10)


def recovery_summer(after):
    # in1 x10: 15 V from t = 0 (ideal -150: 50 V past the rail); in2 x10 from t = 1 s brings the
    # ideal output to ``after``
    second = -15.0 - after / 10.0
    return patch(["S01: {type: step, t0: 0.0, amplitude: 15}",
                  f"S02: {{type: step, t0: 1.0, amplitude: {second}}}",
                  "A01: {type: summer, gains: {in1: 10, in2: 10}}"],
                 ["S01 -> A01.in1", "S02 -> A01.in2"], duration=2.0, record_interval=0.001,
                 step=1e-3)


def test_overload_recovery_sluggish_after_the_overload():
    _, _, r = run(recovery_summer(-10.0), effects=["overload_recovery"])
    # windup: w = -5 (1 - exp(-t / 0.05)) while overloaded; after t = 1: w decays, tau 0.5 s
    w1 = -5 * (1 - math.exp(-1 / 0.05))
    after = r.t > 1.0 + 1e-9
    t = r.t[after]
    expected = -10.0 + w1 * np.exp(-(t - 1.0) / 0.5)
    # (the step switches within one RK4 step: an error of order h * |dw/dt| = 1e-3 * 10 V/s)
    np.testing.assert_allclose(r.signal("A01")[after], expected, atol=3e-3)
    assert r.signal("A01")[np.searchsorted(r.t, 0.5)] == -100.0
    assert [o.signal for o in r.overloads] == ["A01.out"]


def test_overload_recovery_holds_at_the_rail_first():
    _, _, r = run(recovery_summer(-97.0), effects=["overload_recovery"])
    held_until = 1.0 + 0.5 * math.log(5 / 3)  # -97 - 5 exp(-(t-1)/0.5) = -100
    out = r.signal("A01")
    assert np.all(out[(r.t > 1.0) & (r.t < held_until - 0.005)] == -100.0)
    late = r.t > held_until + 0.005
    np.testing.assert_allclose(out[late], -97.0 - 5 * np.exp(-(r.t[late] - 1.0) / 0.5),
                               atol=3e-3)
    # without the effect the output leaves the rail at once
    _, _, ideal = run(recovery_summer(-97.0), effects=[])
    assert ideal.signal("A01")[np.searchsorted(ideal.t, 1.05)] == pytest.approx(-97.0)


def test_integrator_recovers_after_pushing_on_the_rail():
    # I01 from -90 V at dx/dt = -50 V/s reaches the rail at 0.2 s and pushes until t = 1 s, when
    # S01 reverses its input: dx/dt = +50 V/s. The output is x + w, w decaying from ~-5 V.
    # (the switch inside one RK4 step costs about h * 50 V/s / 6 ~ 0.01 V)
    p = patch(["P01: {type: pot, setting: 0.5}", "S01: {type: step, t0: 1.0, amplitude: -100}",
               "I01: {type: integrator, ic: 90}"],
              ["+REF -> P01", "P01 -> I01.in1", "S01 -> I01.in2"], duration=1.6,
              record_interval=0.001, step=1e-3)
    real, _, r = run(p, effects=["overload_recovery"])
    assert real.components["I01"].nstates == 2
    w1 = -5 * (1 - math.exp(-0.8 / 0.05))
    after = r.t > 1.0 + 1e-9
    t = r.t[after]
    expected = -100 + 50 * (t - 1.0) + w1 * np.exp(-(t - 1.0) / 0.5)
    np.testing.assert_allclose(r.signal("I01")[after], np.maximum(expected, -100), atol=0.015)
    assert r.signal("I01")[np.searchsorted(r.t, 1.2)] == pytest.approx(-90 - 5 * math.exp(-0.4),
                                                                        abs=0.015)


def test_recovery_states_are_not_mode_controlled_but_the_integrators_are():
    p = patch(["A01: {type: inverter}", "I01: {type: integrator, ic: 0}"], [], duration=0.01)
    real, prog, _ = run(p, effects=["overload_recovery"])
    assert real.components["A01"].nstates == 1 and not real.components["A01"].mode_controlled
    assert real.components["I01"].mode_controlled
    assert real.components["I01"].state_limits == ((-100.0, 100.0),)


def test_recovery_rate_is_its_formula_bit_for_bit():
    # dw/dt = (sign(ideal) min(|ideal| - v_ref, w_max) - w) / windup while |ideal| > v_ref,
    # else -w / recovery: the template's nested where()s give exactly these numbers, on the
    # scalar and the batch flavour, at and around both rails and both windup limits
    from analogsim.component import MachineContext
    from analogsim.engine import expr as E
    from analogsim.realism.amplifiers import RealInverter
    rec = {"windup_time_s": 0.05, "recovery_time_s": 0.5, "max_windup_v": 5.0}
    amp = RealInverter("A01", {}, MachineContext(), recovery=rec)
    ideal, w = E.inp(0), E.state(0)
    ev = E.Evaluator([amp.emit_recovery_rate(E.Context(), ideal, w)])
    L = amp.machine.v_ref
    edges = [L, L + 5.0, 0.0, 50.0]
    vals = sorted({s * (e + d) for e in edges for d in (-1e-9, 0.0, 1e-9, 3.0) for s in (1, -1)})
    for v in vals:
        for wv in (-2.0, 0.0, 1.5):
            excess = abs(v) - L
            m = min(excess, 5.0)
            want = ((m if v > 0 else -m) - wv) / 0.05 if excess > 0.0 else -wv / 0.5
            assert ev(0.0, [v], [wv])[0] == want, (v, wv)
            assert ev(0.0, [np.array([v])], [np.array([wv])])[0][0] == want, (v, wv)
