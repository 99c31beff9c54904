"""``analogsim check``: the static check covers every output, and the warnings (a component
wired to nothing, a hold_on comparator already at +100 V at t = 0)."""
from analogsim.checking import check_patch
from analogsim.patch import load_patch_text

PATCH = """
analogsim: 1
title: every kind of output
machine: pace-231r
components:
  P01: {type: pot, setting: 0.5}
  P02: {type: pot, setting: 0.25}
  SM1: {type: servo_multiplier}
  SR1: {type: resolver, mode: forward}
  C01: {type: comparator}
  A01: {type: inverter}
  I01: {type: integrator, ic: 10}
  A09: {type: inverter}
wires:
  - +REF -> P01
  - P01 -> SM1.shaft, SM1.in1, SR1.r, SR1.c1, A01
  - -REF -> P02
  - P02 -> SR1.theta
  - A01 -> C01.in1
  - SM1.out1 -> I01.in1
  - SR1.c1_sin -> I01.in2
run: {duration: 1.0, hold_on: C01}
"""


def test_static_check_lists_pots_cups_resolver_and_comparator_outputs():
    report = check_patch(load_patch_text(PATCH, file="every.yaml"))
    assert report.static["A01.out"] == -50.0
    assert report.static["I01.out"] == -10.0
    o = report.other
    assert o["P01.out"] == 50.0 and o["P02.out"] == -25.0           # pots: a * in
    assert abs(o["SM1.out1"] - 25.0) < 1e-12                        # shaft * in / 100
    # 100 V = 180 deg: -25 V is -45 deg; sin and cos are amplifier outputs, the cups are not
    assert abs(report.static["SR1.sin"] + 50.0 * 2 ** -0.5) < 1e-9
    assert abs(report.static["SR1.cos"] - 50.0 * 2 ** -0.5) < 1e-9
    assert abs(o["SR1.c1_sin"] + 50.0 * 2 ** -0.5) < 1e-9
    assert o["C01.state"] == -100.0                                 # in1 + in2 = -50 < 0
    text = "\n".join(report.lines())
    for name in ("P01.out", "SM1.out1", "SR1.c1_sin", "C01.out", "C01.state"):
        assert name in text
    assert "REF" not in o and "REF.pos" not in o


def test_warns_on_a_component_wired_to_nothing():
    report = check_patch(load_patch_text(PATCH, file="every.yaml"))
    assert report.warnings == ["A09 is wired to nothing (no cord in or out)"]
    assert "Warnings: 1" in report.lines()


def test_warns_on_hold_on_comparator_already_set():
    text = PATCH.replace("- A01 -> C01.in1", "- P01 -> C01.in1")   # +50 V: state +100 at t = 0
    report = check_patch(load_patch_text(text, file="set.yaml"))
    held = [w for w in report.warnings if w.startswith("run.hold_on")]
    assert len(held) == 1 and "C01 is already at +100 V at t = 0" in held[0]
