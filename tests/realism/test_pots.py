"""Loaded pots, dial resolution and pot-set mode (analogsim/realism/pots.py)."""
import numpy as np
import pytest

from analogsim.engine import compile_patch
from analogsim.realism import apply
from analogsim.realism.pots import loaded_ratio, pot_set_dial

from .helpers import PACE, patch, run


def one_pot(setting, gain=1, grounded=True, extra_components=(), extra_wires=()):
    comps = [f"P01: {{type: pot, setting: {setting}" + ("" if grounded else ", grounded: false")
             + "}", f"A01: {{type: summer, gains: {{in1: {gain}}}}}", *extra_components]
    wires = ["+REF -> P01", "P01 -> A01.in1", *extra_wires]
    return patch(comps, wires, duration=0.02)


def test_loaded_pot_063_with_r_equal_rl_gives_about_half():
    # Pease: "to get 50 % ... you'd typically set 63 %": 0.63 / (1 + 0.63 * 0.37) = 0.5109
    # (research notes 3.1: "gives 0.51")
    p = one_pot(0.63)
    real, prog, r = run(p, effects=["pot_loading"],
                        pot_loading={"resistance_ohm": 1.0e6, "gain1_input_ohm": 1.0e6})
    expected = 0.63 / (1 + 0.63 * 0.37)
    assert expected == pytest.approx(0.5109, abs=1e-4)
    assert real.components["P01"].ratio() == pytest.approx(expected, rel=1e-12)
    assert r.signal("P01")[-1] == pytest.approx(100 * expected, rel=1e-12)
    assert r.signal("A01")[-1] == pytest.approx(-100 * expected, rel=1e-12)


def test_load_from_the_wiring_gain_10_input_is_a_tenth_of_a_megohm():
    # 30 kohm pot into a gain-10 input (100 kohm): R/R_L = 0.3
    real, prog, r = run(one_pot(0.5, gain=10), effects=["pot_loading"])
    pot = real.components["P01"]
    assert pot.loads == {"out": 10.0}
    assert pot.load_r() == pytest.approx(0.3)
    assert pot.ratio() == pytest.approx(0.5 / (1 + 0.25 * 0.3))
    assert r.signal("P01")[-1] == pytest.approx(100 * 0.5 / 1.075)


def test_two_inputs_add_their_conductances():
    p = patch(["P01: {type: pot, setting: 0.4}", "A01: {type: summer, gains: {in1: 10}}",
               "A02: {type: inverter}"],
              ["+REF -> P01", "P01 -> A01.in1, A02"], duration=0.02)
    real, _, r = run(p, effects=["pot_loading"])
    assert real.components["P01"].load_r() == pytest.approx(0.03 * 11)
    assert r.signal("P01")[-1] == pytest.approx(100 * loaded_ratio(0.4, 0.33))


def test_unloaded_pot_is_ideal_and_compiling_twice_does_not_double_the_load():
    p = patch(["P01: {type: pot, setting: 0.3}", "P02: {type: pot, setting: 0.7}",
               "A01: {type: inverter}"], ["+REF -> P01, P02", "P02 -> A01"], duration=0.02)
    real = apply(p, PACE.only("pot_loading"))
    compile_patch(real)
    r = compile_patch(real).run()
    assert real.components["P02"].loads == {"out": 1.0}
    assert r.signal("P01")[-1] == pytest.approx(30.0, rel=1e-15)  # drives nothing
    assert r.signal("P02")[-1] == pytest.approx(100 * loaded_ratio(0.7, 0.03))


def test_pot_driving_a_pot_sees_its_winding():
    # P01 feeds the top of P02 (a 30 kohm winding): R/R_L = 1 for P01
    p = patch(["P01: {type: pot, setting: 0.5}", "P02: {type: pot, setting: 0.5}",
               "A01: {type: inverter}"], ["+REF -> P01", "P01 -> P02", "P02 -> A01"],
              duration=0.02)
    real, _, r = run(p, effects=["pot_loading"])
    assert real.components["P01"].load_r() == pytest.approx(1.0)
    assert r.signal("P01")[-1] == pytest.approx(100 * 0.5 / 1.25)
    real2, _, _ = run(p, effects=["pot_loading"], pot_loading={"windings_load": False})
    assert real2.components["P01"].load_r() == pytest.approx(0.03)


def test_ungrounded_pot_divides_its_thevenin_voltage():
    comps = ["P01: {type: pot, setting: 0.25, grounded: false}", "A01: {type: inverter}"]
    p = patch(comps, ["+REF -> P01.in", "-REF -> P01.low", "P01 -> A01"], duration=0.02)
    _, _, r = run(p, effects=["pot_loading"],
                  pot_loading={"resistance_ohm": 1.0e5, "gain1_input_ohm": 1.0e6})
    thevenin = -100 + 0.25 * 200
    assert r.signal("P01")[-1] == pytest.approx(thevenin / (1 + 0.25 * 0.75 * 0.1))


def test_dial_resolution_rounds_to_four_digits():
    real, _, r = run(one_pot(0.123456), effects=["pot_resolution"])
    assert real.components["P01"].dial == 0.1235
    assert r.signal("P01")[-1] == pytest.approx(12.35, rel=1e-14)
    real, _, _ = run(one_pot(0.123456), effects=["pot_resolution"],
                     pot_resolution={"digits": 2})
    assert real.components["P01"].dial == 0.12


@pytest.mark.parametrize("c, gain", [(0.5, 10), (0.1, 10), (0.05, 1), (0.63, 1), (0.9, 10),
                                     (0.0123, 10), (0.999, 10)])
def test_pot_set_recovers_the_coefficient_within_1e4(c, gain):
    real, _, r = run(one_pot(c, gain=gain), effects=["pot_loading", "pot_set", "pot_resolution"])
    pot = real.components["P01"]
    assert abs(pot.ratio() - c) <= 1e-4
    assert abs(r.signal("P01")[-1] / 100 - c) <= 1e-4
    assert pot.dial == round(pot.dial, 4)
    assert pot.dial >= c  # a loaded pot is set above its coefficient
    # without pot-set a gain-10 load costs far more than 1e-4 (except near the ends)
    real2, _, _ = run(one_pot(c, gain=gain), effects=["pot_loading", "pot_resolution"])
    if 0.05 <= c <= 0.9 and gain == 10:
        assert abs(real2.components["P01"].ratio() - c) > 1e-3


def test_pot_set_solution_is_exact_before_rounding():
    for c in np.linspace(0.0, 1.0, 21):
        for rr in (0.0, 0.03, 0.3, 1.0, 3.0):
            a = pot_set_dial(c, rr)
            assert 0.0 <= a <= 1.0
            assert loaded_ratio(a, rr) == pytest.approx(c, abs=1e-14)


def test_pot_set_without_loading_leaves_the_dial_at_the_coefficient():
    real, _, _ = run(one_pot(0.37, gain=10), effects=["pot_set"])
    assert real.components["P01"].ratio() == 0.37
