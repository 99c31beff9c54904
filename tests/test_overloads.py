"""The overload lamp says what the input asked for: for an integrator held at the swing, the
limit plus the integral of its rate while held (analogsim/overloads.py)."""
import math
from pathlib import Path

import analogsim
from analogsim.cli import summary_lines
from analogsim.overloads import asked_for
from analogsim.patch import load_patch_text

ROOT = Path(__file__).resolve().parents[1]


def test_misscaled_velocity_asks_for_what_its_input_integrates_to():
    """x'' = -9 x, X(0) = 80 V, V = 100 x' scaled for omega = 1: V reaches -100 V at
    t1 = asin(100/240)/3 with X1 = 80 cos(3 t1); held at -100 V, X falls at 100 V/s to 0 in
    X1/100 s while the input 9 X pushes on: asked = 100 + 9 X1^2 / 200 = 338 V."""
    patch = analogsim.load(ROOT / "patches/examples/misscaled.yaml")
    result = analogsim.run(patch)
    (o,) = result.overloads
    assert o.signal == "I01.out" and o.peak == 100.0  # the lamp's own record: the limit
    x1 = 80.0 * math.cos(math.asin(100.0 / 240.0))
    want = 100.0 + 9.0 * x1 ** 2 / 200.0
    got = asked_for(patch, result, o)
    # one record interval (5 ms) of 9 X at the episode's edges is 3.3 V: 1 %
    assert abs(got - want) < 0.01 * want, (got, want)
    line = [ln for ln in summary_lines(patch, result) if ln.lstrip().startswith("I01.out")
            and "asked for" in ln][0]
    assert f"asked for {got:.4g} V" in line


def test_amplifier_overload_asks_for_its_unlimited_output():
    text = """
analogsim: 1
machine: pace-231r
components:
  A01: {type: summer, gains: {in1: 10}}
  P01: {type: pot, setting: 0.24}
wires:
  - +REF -> P01
  - P01 -> A01.in1
run: {duration: 0.1}
"""
    patch = load_patch_text(text, file="amp.yaml")
    result = analogsim.run(patch)
    (o,) = result.overloads
    assert abs(asked_for(patch, result, o) - 240.0) < 1e-9
