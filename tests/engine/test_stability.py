"""engine/stability.py: the sign of a high-gain loop's return difference.

For the division patch (z = -A (x + y z / 100)), breaking the loop at the high-gain output z
gives dF/dz = -A y / 100, so the return difference is 1 + A y / 100: positive for y > 0 (the
patch as written: y = 30 V at RESET), negative when the loop's sign is reversed (y = -90 V)."""
from pathlib import Path

import pytest

from analogsim.engine import compile_patch
from analogsim.engine.stability import analyse
from analogsim.patch import load_patch_text

DIVISION = (Path(__file__).resolve().parents[2] / "patches" / "examples" /
            "division.yaml").read_text()
REVERSED = DIVISION.replace("  - -REF -> P01", "  - +REF -> P01")  # y = -(60 + 30 cos)


def test_the_division_loop_is_not_regenerative():
    patch = load_patch_text(DIVISION, file="division.yaml")
    assert analyse(compile_patch(patch)) == [] and patch.regenerative == []


def test_the_reversed_division_loop_is_regenerative_with_the_analytic_return_difference():
    patch = load_patch_text(REVERSED, file="reversed.yaml")
    found = analyse(compile_patch(patch))
    assert [(r.component, r.port) for r in found] == [("A01", "out")]
    a = patch.components["A01"].open_loop_gain
    y = -90.0  # A02 at RESET: -(60 + 30 cos 0)
    assert found[0].return_difference == pytest.approx(1.0 + a * y / 100.0, rel=1e-6)
    assert set(found[0].loop) == {"A01", "SM1"}


def test_a_loop_without_a_high_gain_amplifier_is_not_analysed():
    text = ("analogsim: 1\ncomponents:\n  A01: {type: summer}\n  A02: {type: summer}\n"
            "  P01: {type: pot, setting: 0.5}\nwires:\n  - -REF -> A01.in1\n  - A01 -> A02\n"
            "  - A02 -> P01\n  - P01 -> A01.in2\nrun: {duration: 0.1}\n")
    patch = load_patch_text(text, file="loop.yaml")
    assert analyse(compile_patch(patch)) == []
