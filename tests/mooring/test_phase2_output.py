"""Phase II output: the machine's motions beside the report's printed values with the
differences, the loop sense filled (cw / ccw), the X-Y loops in feet with downstream to the
right, the tension strip chart in lb with its mean, and --realism/--seed on the command line."""
import csv
import io

import numpy as np
import pytest

from analogsim import cli
from analogsim.mooring import dynamics as dyn
from analogsim.mooring import phase1 as p1
from analogsim.mooring import phase2 as p2

pytestmark = pytest.mark.slow  # a module fixture runs case C on the machine


@pytest.fixture(scope="module")
def run_c():
    return p2.run_design(p2.design("C", 15, 8, 4))


def test_report_values_beside_the_machine_with_differences(run_c):
    text = p2.format_tables(run_c)
    assert "BESIDE THE REPORT" in text
    printed = {r["node"]: r for r in dyn.load_node_motions("C")
               if r["wave_height_ft"] == 15 and r["wave_period_s"] == 8}
    lines = text.split("BESIDE THE REPORT")[1].splitlines()
    rows = [ln for ln in lines if ln[:1].isdigit()]
    assert len(rows) == len(run_c.motions) == len(printed)
    for ln, m in zip(rows, run_c.motions):
        cells = ln.split()
        assert int(cells[0]) == m["node"]
        p = printed[m["node"]]
        # major axis: machine, page, difference, then the difference in percent
        mach, page, diff = (float(c) for c in cells[7:10])
        assert mach == pytest.approx(m["major_axis_ft"], abs=0.005)
        assert page == p["major_axis_ft"] and diff == pytest.approx(mach - page, abs=0.011)
        want = 100 * (m["major_axis_ft"] - page) / page
        assert float(cells[13]) == pytest.approx(want, abs=0.051)
        assert cells[-2:] == [p2._sense(m["cw"]), p2._sense(p["cw"])]


def test_no_comparison_where_the_project_holds_no_printed_values(run_c):
    other = p2.MachineRun(**{**run_c.__dict__, "design": p2.design("C", 15, 2, 4)})
    assert p2.report_motions(other.design) == []
    assert "BESIDE THE REPORT" not in p2.format_tables(other)


def test_sense_column_is_filled(run_c):
    rows = list(csv.DictReader(io.StringIO(p2.motions_csv(run_c.motions))))
    assert rows and all(r["sense"] in ("cw", "ccw") for r in rows)
    assert "SENSE" in p2.format_tables(run_c) and "ccw" in p2.format_tables(run_c)


def test_xy_loops_in_feet_downstream_to_the_right(run_c, tmp_path):
    loops = p2.xy_loops(run_c)
    nrec = run_c.design.nrec
    for n, (label, h, v, _) in enumerate(loops, 1):
        # the horizontal pen is the downstream displacement y' in feet, the vertical one x'
        assert np.allclose(h[-nrec - 1:], run_c.run.y[:, n, 0], atol=1e-6)
        assert np.allclose(v[-nrec - 1:], run_c.run.x[:, n, 0], atol=1e-6)
    path = p2.write_xy_loops(run_c, tmp_path / "xy.png")
    assert path.stat().st_size > 10000


def test_xy_axes_orientation(run_c):
    import matplotlib.figure as mf
    made = []
    orig = mf.Figure.add_subplot

    def spy(self, *a, **k):
        ax = orig(self, *a, **k)
        made.append(ax)
        return ax
    mf.Figure.add_subplot = spy
    try:
        import tempfile
        with tempfile.TemporaryDirectory() as d:
            p2.write_xy_loops(run_c, f"{d}/xy.svg")
    finally:
        mf.Figure.add_subplot = orig
    assert len(made) == len(run_c.motions)
    for ax in made:
        x0, x1 = ax.get_xlim()
        y0, y1 = ax.get_ylim()
        assert x0 < x1          # downstream to the right
        assert y0 > y1          # down downward (up upward)
        assert "downstream" in ax.get_xlabel()


def test_tension_chart_in_lb_with_the_mean(run_c, tmp_path):
    traces = p2.tension_traces(run_c)
    assert [row["where"] for row, _, _ in traces] == ["top", "middle", "bottom"]
    for row, t, lb in traces:
        one = lb[-run_c.design.nrec:]
        assert np.mean(one) == pytest.approx(row["mean_lb"], rel=1e-9)
        assert row["mean_lb"] > 1000          # total tension in lb, not a perturbation in V
    path = p2.write_tension_chart(run_c, tmp_path / "stripchart.svg")
    text = path.read_text()
    assert "mean 9" in text and "(lb)" in text


def test_realism_and_seed_on_mooring_dynamic(tmp_path, capsys):
    args = ["mooring", "dynamic", "--case", "C", "--height", "15", "--period", "8",
            "--periods", "2", "--csv", "-"]
    assert cli.main(args) == 0
    ideal = capsys.readouterr().out
    assert cli.main(args + ["--realism", "pace-231r", "--seed", "3"]) == 0
    real = capsys.readouterr().out
    assert cli.main(args + ["--realism", "pace-231r", "--seed", "3"]) == 0
    again = capsys.readouterr().out
    assert real == again and real != ideal     # seeded: repeatable, and not the ideal machine
    assert cli.main(args + ["--realism", "no-such-profile"]) == 2


def test_realism_and_seed_reach_mooring_static(monkeypatch, capsys):
    seen = {}

    def fake(case, consts, **kw):
        seen.update(kw)
        raise p1.Phase1Error("stop here")
    monkeypatch.setattr(p1, "run_case", fake)
    assert cli.main(["mooring", "static", "--page", "38", "--realism", "pace-231r",
                     "--seed", "7"]) == 2
    assert seen["realism"] == "pace-231r" and seen["seed"] == 7
