"""The hand-written parts of the reference agree with the code: the traces.csv example and
the step and record rules in docs/patch-format.md."""
import re
from pathlib import Path

import numpy as np

import analogsim
from analogsim import defaults
from analogsim.patch import load_patch_text
from analogsim.recorders.traces import write_traces_csv

ROOT = Path(__file__).resolve().parents[1]
DOC = (ROOT / "docs" / "patch-format.md").read_text(encoding="utf-8")


def section(title):
    return DOC.split(f"## {title}\n", 1)[1].split("\n## ", 1)[0]


def test_traces_csv_example_is_what_the_writer_writes(tmp_path):
    block = re.search(r"```\n(t_machine_s.*?)```", section("traces.csv"), re.S).group(1)
    shown = [ln for ln in block.splitlines() if ln != "..."]
    result = analogsim.run(analogsim.load(ROOT / "patches/examples/misscaled.yaml"))
    rows = write_traces_csv(result, tmp_path / "t.csv").read_text().splitlines()
    assert shown == rows[:3] + rows[-2:]
    assert rows[-1].split(",")[0] == rows[-2].split(",")[0]  # the HOLD record repeats t


def test_step_rule_numbers_are_the_defaults():
    text = section("Steps and events")
    assert f"min({defaults.RK4_MAX_STEP:g}, 1 / ({defaults.RK4_STEPS_PER_TIME_CONSTANT:g} " \
           f"* rate))" in text
    assert f"default {defaults.RECORD_INTERVAL:g} machine s" in text
    rtol = float(re.search(r"`rtol`/`atol` \(default ([0-9.e+-]+)\)", text).group(1))
    assert rtol == defaults.ADAPTIVE_RTOL == defaults.ADAPTIVE_ATOL


def lag(run):
    return load_patch_text(f"""
analogsim: 1
machine: pace-231r
components:
  I01: {{type: integrator, ic: 0}}
  P01: {{type: pot, setting: 0.5}}
wires:
  - I01 -> P01
  - P01 -> I01.in1
run: {run}
""", file="lag.yaml")


def test_record_interval_fills_the_duration_and_step_is_auto():
    patch = lag("{duration: 1.0, record_interval: 0.03}")
    r = analogsim.run(patch)
    dt = np.diff(r.t[:-1])                       # the last row is the HOLD record
    assert np.allclose(dt, 1.0 / round(1.0 / 0.03))   # 1/33 s, not 0.03 s
    prog = analogsim.compile(patch)
    assert abs(prog.auto_step() - min(defaults.RK4_MAX_STEP,
                                      1.0 / (defaults.RK4_STEPS_PER_TIME_CONSTANT * 0.5))) \
        < 1e-12


def test_hold_on_fires_on_a_change_only():
    text = """
analogsim: 1
machine: pace-231r
components:
  I01: {type: integrator, ic: 20}
  C01: {type: comparator}
wires:
  - -REF -> I01.in1
  - I01 -> C01.in1
run: {duration: 1.0, hold_on: C01}
"""
    # I01 starts at -20 V and rises at 100 V/s: the comparator turns at t = 0.2 s
    r = analogsim.run(load_patch_text(text, file="h.yaml"))
    assert r.stopped_by == "C01" and abs(r.t[-1] - 0.2) < 1e-9
    # from +20 V it is set at t = 0 and never turns: no HOLD
    r = analogsim.run(load_patch_text(text.replace("ic: 20", "ic: -20"), file="h.yaml"))
    assert r.stopped_by is None and r.t[-1] == 1.0
