"""Phase II on the machine (analogsim.mooring.phase2): the Figure 29 circuit as a patch.

Machine vs the direct model (same CaseModel), machine vs the report's node motions, the
inventory and the mass-matrix loops, the 50-ft overload, Case D 10 vs 4 segments, the CLI.
Every run uses the compiled (fast) path; the slowest test takes ~40 s on one core.
"""
from __future__ import annotations

import csv
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from analogsim.mooring import dynamics as dyn
from analogsim.mooring import phase2 as p2

ROOT = Path(__file__).resolve().parents[2]


def _rel_major(mr, direct):
    """|machine - direct| / direct major axis per node; a floor of 0.002 ft (far below the
    plotter's resolution) for the nearly round, tiny loops next to the anchor, whose sampled
    extent along the moment axis depends on the sampling instants (128 vs 256 per period)."""
    out = []
    for a, b in zip(mr.motions, dyn.motions_table(direct)):
        d = abs(a["major_axis_ft"] - b["major_axis_ft"])
        out.append(max(d - 0.002, 0.0) / b["major_axis_ft"])
    return np.array(out)


def _vs_report(mr, case, H, P):
    ref = [r for r in dyn.load_node_motions(case)
           if r["wave_height_ft"] == H and r["wave_period_s"] == P]
    use = [r for r in ref if np.isfinite(r["major_axis_ft"]) and r["major_axis_ft"] > 0
           and "suspect:major" not in r["flag"]]
    rel = np.array([mr.motions[r["node"] - 1]["major_axis_ft"] / r["major_axis_ft"] - 1 for r in use])
    mins = [r for r in ref if np.isfinite(r["minor_axis_ft"])]
    dmin = np.array([mr.motions[r["node"] - 1]["minor_axis_ft"] - r["minor_axis_ft"] for r in mins])
    return float(np.median(np.abs(rel))), float(np.median(np.abs(dmin)))


@pytest.fixture(scope="module")
def c_rest():
    """Case C (steel, 4 segments), 15 ft / 8 s, from rest with the start-up ramp."""
    return p2.run_case("C", 15, 8, 4, ic="rest")


@pytest.mark.slow
@pytest.mark.parametrize("case,H,P", [("A", 15.0, 8.0), ("G", 5.0, 16.0), ("I", 15.0, 16.0)])
def test_machine_vs_report_and_direct(case, H, P):
    mr = p2.run_case(case, H, P, 10)
    assert mr.converged and not mr.overloads
    rel = _rel_major(mr, p2.direct_run(mr.design))
    assert rel.max() < 0.005, f"machine vs direct: major axes differ by up to {100 * rel.max():.2f} %"
    med, dmin = _vs_report(mr, case, H, P)
    print(f"\n{case} {H:g} ft / {P:g} s: median |rel err| of major axes {100 * med:.1f} %, "
          f"minor axes median |err| {dmin:.2f} ft; {mr.periods} periods, {mr.seconds:.1f} s")
    assert med < 0.10, f"case {case}: median relative error of the major axes {100 * med:.1f} % (report)"


@pytest.mark.slow
def test_case_c_from_rest(c_rest):
    mr = c_rest
    assert mr.converged and mr.periods > 2 and not mr.overloads
    rel = _rel_major(mr, p2.direct_run(mr.design))
    assert rel.max() < 0.005, f"machine vs direct (from rest): {100 * rel.max():.2f} %"
    med, dmin = _vs_report(mr, "C", 15.0, 8.0)
    print(f"\nC 15 ft / 8 s from rest: {mr.periods} periods; median |rel err| {100 * med:.1f} %, "
          f"minor {dmin:.2f} ft")
    assert med < 0.10
    # tensions: machine strip chart vs the direct model
    dt = {r["position"]: r for r in dyn.tension_table(p2.direct_run(mr.design))}
    for r in mr.tensions:
        d = dt[r["where"]]
        assert abs(r["mean_lb"] - d["mean_lb"]) < 0.005 * d["mean_lb"]
        assert abs(r["amplitude_lb"] - d["amplitude_lb"]) < 0.01 * d["amplitude_lb"] + 5


def test_ten_segment_patch_fits_and_loops():
    from analogsim.checking import check_patch
    from analogsim.patch import load_patch
    patch = load_patch(ROOT / "patches" / "mooring" / "dynamic_A_10seg.yaml")
    rep = check_patch(patch)
    inv = {res: (used, avail) for res, used, avail in rep.inventory}
    print("\n" + "\n".join(rep.lines()[:12]))
    assert inv["amplifier"][0] <= 150 and inv["integrator"][0] <= 40
    assert inv["amplifier"][0] >= 140, "the report: 'nearly saturated' the machine"
    assert inv["integrator"][0] == 36
    assert inv["pot"][0] <= inv["pot"][1] and inv["squarer"][0] <= inv["squarer"][1]
    assert rep.fits
    assert len(rep.loops) == 9
    for n in range(1, 10):
        assert any(f"A{10 * n:03d}" in lp and f"A{10 * n + 1:03d}" in lp and f"P{100 * n + 1:04d}" in lp
                   for lp in rep.loops), f"mass-matrix loop of node {n} not found"


@pytest.mark.slow
def test_scaled_for_30ft_overloads_at_50ft():
    """The report substituted 30 or 40 ft for 50 ft 'when amplifier limiting demanded'."""
    low = p2.run_design(p2.design("C", 50, 8, 4, design_height=30, ic="rest"), periods=3)
    full = p2.run_design(p2.design("C", 50, 8, 4, ic="rest"), periods=3)
    lit = sorted({o.component for o in low.overloads})
    print(f"\nscaled for 30 ft, run at 50 ft: {len(lit)} lamps: {', '.join(lit)}; "
          f"scaled for 50 ft: {len(full.overloads)}")
    assert lit, "scaled for 30 ft, the 50-ft wave must overload the machine"
    assert not full.overloads


@pytest.mark.slow
def test_case_d_4_vs_10_segments_at_50ft_32s():
    m10 = p2.run_case("D", 50, 32, 10, periods=3)
    m4 = p2.run_case("D", 50, 32, 4, periods=3)
    a10 = {r["where"]: r["amplitude_lb"] for r in m10.tensions}
    a4 = {r["where"]: r["amplitude_lb"] for r in m4.tensions}
    ratio = a4["top"] / a10["top"]
    print(f"\nD 10 seg: change {100 * m10.change:.2f} %, lamps {[o.component for o in m10.overloads]}; "
          f"4 seg: change {100 * m4.change:.2f} %, lamps {[o.component for o in m4.overloads]}")
    print(f"\nCase D 50 ft / 32 s top tension amplitude: 4 seg {a4['top']:.0f} lb, 10 seg "
          f"{a10['top']:.0f} lb, ratio {ratio:.2f} (report: a factor of 3)")
    assert 2.5 < ratio < 4.0, f"ratio {ratio:.2f}; the report says the 4-segment tension is 3x"


@pytest.mark.slow
def test_cli_dynamic(tmp_path):
    out = tmp_path / "run"
    cmd = [sys.executable, "-c", "import sys; from analogsim.cli import main; sys.exit(main())",
           "mooring", "dynamic", "--case", "C", "--height", "15", "--period", "8", "--out", str(out),
           "--csv", str(tmp_path / "m.csv")]
    r = subprocess.run(cmd, capture_output=True, text=True, cwd=ROOT, timeout=300)
    assert r.returncode == 0, r.stderr
    assert "MOTIONS OF NODES" in r.stdout and "TENSIONS" in r.stdout
    for name in ("motions.csv", "tensions.csv", "xy.png", "stripchart.png", "dynamic_C_4seg.yaml"):
        assert (out / name).is_file(), name
    rows = list(csv.DictReader(open(tmp_path / "m.csv")))
    assert list(rows[0]) == list(p2.MOTION_COLUMNS) and len(rows) == 3
    t = list(csv.DictReader(open(out / "tensions.csv")))
    assert [x["where"] for x in t] == ["top", "middle", "bottom"]
    bad = subprocess.run(cmd[:3] + ["mooring", "dynamic", "--case", "Q", "--height", "5",
                                    "--period", "4"], capture_output=True, text=True, cwd=ROOT)
    assert bad.returncode == 2 and "case" in bad.stderr


@pytest.mark.slow
def test_fast_path_equals_reference_path():
    """The compiled path (used for every run above) against the component-by-component one."""
    dsg = p2.design("C", 15, 8, 4, ic="rest")
    a = p2.run_design(dsg, periods=2)
    b = p2.run_design(dsg, periods=2, fast=False)
    for x, y in zip(a.motions, b.motions):
        assert abs(x["major_axis_ft"] - y["major_axis_ft"]) < 1e-3 * y["major_axis_ft"]
        assert abs(x["minor_axis_ft"] - y["minor_axis_ft"]) < 5e-3 * y["major_axis_ft"]


@pytest.mark.slow
def test_study_smoke(tmp_path):
    rep = p2.run_study(tmp_path, cases="C", waves=((15, 8),), progress=False)
    assert rep.failed == 0 and rep.ran == 1
    row = rep.rows[0]
    assert row["tr_case"] == "C" and row["segments"] == 4 and row["overloads"] == 0
    folder = tmp_path / "C_4seg_H15_T8"
    for name in ("motions.csv", "tensions.csv", "xy.png", "stripchart.png", "dynamic_C_4seg.yaml"):
        assert (folder / name).is_file(), name


def test_slack_rope_case_b_at_50ft(tmp_path):
    """Case B at 50 ft / 16 s on the machine: the tension summers of the lower segments go
    through zero as in the direct model (the same segments); the run, the nodes and the
    bottom tension are marked in the tables, the CSV files and the summary."""
    mr = p2.run_case("B", 50, 16, 10, periods=3)
    direct = dyn.slack_segments(p2.direct_run(mr.design))
    segs = [s["segment"] for s in mr.slack]
    assert segs and segs == [s["segment"] for s in direct]
    for a, b in zip(mr.slack, direct):     # the least tension, within 5 % of the rest tension
        assert abs(a["min_lb"] - b["min_lb"]) < 0.05 * mr.design.cm.rest.T[a["segment"]]
    assert "not valid" in p2.machine_summary(mr) and "SLACK" in p2.format_tables(mr)
    p2.write_outputs(mr, tmp_path, plots=False)
    rows = list(csv.DictReader(open(tmp_path / "motions.csv")))
    assert {int(r["node"]) for r in rows if r["slack"] == "X"} == \
        {n for s in segs for n in (s - 1, s) if 1 <= n <= 9}
    t = {r["where"]: r["slack"] for r in csv.DictReader(open(tmp_path / "tensions.csv"))}
    assert t["bottom"] == "X" and t["top"] == ""


def test_case_a_operators_changes_for_the_machine_as_it_was():
    """The circuit changes Case A needs under pace-231r (docs/realism.md), checked in RESET
    without a run: the slow lower nodes take their normal drag velocity at gain 10 (their
    squarer input then above a tenth of the range, the rest as before); the ungrounded constant
    pots trimmed under load give the unloaded output to the dial's resolution (0.02 V on the
    200-V span); the nulled rest-drag pots bring every node acceleration in RESET from volts to
    the dial's resolution times the path gain (< 0.05 V)."""
    from dataclasses import replace
    from analogsim import realism as rl
    plain = p2.design("A", 15, 16, 10, ic="prerun")
    dsg = p2.design("A", 15, 16, 10, ic="prerun", drag_boost=True)
    pk = p2.prerun_peaks(dsg.cm, dsg.prerun)
    sw = dsg.scales.s_w
    boosted = dsg.scales.g_wN == 10
    assert boosted.any() and not np.any(plain.scales.g_wN == 10)
    assert np.all(10 * pk["VN"][boosted] * sw[boosted] <= p2.V_REF / p2.MARGIN)
    assert np.all(10 * pk["VN"][~boosted] * sw[~boosted] > p2.V_REF / p2.MARGIN)
    patch = rl.apply(p2.load_design_patch(dsg), "pace-231r", seed=1)
    wanted = {n: 2 * float(c.setting) - 1 for n, c in patch.components.items()
              if n.startswith("P") and not getattr(c, "grounded", True)}
    assert p2.trim_constant_pots(patch, dsg.N) == len(wanted) == 4 * 9

    def loaded(c):
        a, k = c._state()
        return k * (2 * a - 1)
    from analogsim.engine import compile_patch
    compile_patch(patch)
    assert max(abs(loaded(patch.components[n]) - v) for n, v in wanted.items()) < 2e-4

    def reset_accelerations(pt):
        prog = rl.compile(pt)
        _, _, rec = prog.start()
        idx = {name: i for i, name in enumerate(prog.slot_names)}
        return np.array([rec[0][idx[f"A{10 * n + k:03d}.out"]] for n in range(1, 10) for k in (0, 1)])
    rest = rl.apply(p2.load_design_patch(replace(dsg, ic="rest")), "pace-231r", seed=1)
    before = np.abs(reset_accelerations(rest)).max()
    p2.trim_constant_pots(rest, dsg.N)
    p2.null_rest_drag(dsg, rest, "pace-231r", seed=1)
    after = np.abs(reset_accelerations(rest)).max()
    assert before > 1.0 and after < 0.05, (before, after)


def test_slack_stamp_on_a_plot(tmp_path):
    """A slack run's plots carry the slack sentence in red across the top, the rest unchanged."""
    import matplotlib.image as mpimg
    from matplotlib.figure import Figure
    fig = Figure(figsize=(8, 5), facecolor="white")
    fig.add_subplot().plot([0, 1], [0, 1])
    png = tmp_path / "xy.png"
    fig.savefig(png, dpi=100)
    before = mpimg.imread(png)
    p2.stamp_slack(png, "SLACK ROPE: segment 10; the perturbation result is not valid there")
    after = mpimg.imread(png)
    assert after.shape == before.shape
    top, rest = slice(0, 30), slice(60, None)
    red = (after[top, :, 0] > 0.8) & (after[top, :, 1] < 0.3) & (after[top, :, 2] < 0.3)
    assert red.sum() > 50
    assert np.abs(after[rest, :, :3] - before[rest, :, :3]).mean() < 0.01
