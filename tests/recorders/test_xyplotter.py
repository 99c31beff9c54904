"""The 11 x 17-inch X-Y plotter: one panel per pen pair, phase marks, whole-file writing."""
import math
import struct
import types

import numpy as np
import pytest

from analogsim.engine.result import Result
from analogsim.recorders import xy_specs
from analogsim.recorders import xyplotter as xp
from analogsim.recorders.xyplotter import phase_mark_times, write_xy

PNG_MAGIC = b"\x89PNG\r\n\x1a\n"


def fake_result(recorders=None, n=2001, cycles=1, beta=2.0):
    t = np.linspace(0.0, 4 * math.pi, n)
    signals = {"I01.out": -80.0 * np.cos(t), "I02.out": 60.0 * np.sin(t),
               "A01.out": 80.0 * np.cos(t)}
    comps = {k.split(".")[0]: types.SimpleNamespace(default_output="out", limits={"out": 100.})
             for k in signals}
    patch = types.SimpleNamespace(recorders=recorders or {}, components=comps, wires=[],
                                  title="Buoy motion", file="b.yaml", beta=beta,
                                  problem_time_unit="s")
    cyc = np.repeat(np.arange(cycles), int(np.ceil(n / cycles)))[:n]
    return Result(t=t, t_problem=t / beta, signals=signals, patch=patch, cycle=cyc)


def png_size(path):
    data = path.read_bytes()
    assert data[:8] == PNG_MAGIC
    return struct.unpack(">II", data[16:24])


PENS = [{"x": "I01", "y": "I02", "label": "node 0", "x_scale": 0.5, "x_unit": "ft",
         "y_scale": 0.25, "y_unit": "ft",
         "phase_marks": {"period": 2 * math.pi, "phases": [0, 180]}},
        {"x": "A01", "y": "I02.out"},
        {"x": "I01", "y": "A01", "full_scale": "auto"}]


def test_sheet_is_17_by_11_inches(tmp_path):
    path = write_xy(fake_result({"xy": PENS}), tmp_path / "xy.png", dpi=100)
    assert png_size(path) == (1700, 1100)
    assert path.stat().st_size > 10000


def test_pen_channels():
    (pen, x, y), *_ = xy_specs(fake_result({"xy": PENS}))
    assert (x.ref, x.scale, x.unit, y.ref, y.scale) == ("I01.out", 0.5, "ft", "I02.out", 0.25)
    assert pen["label"] == "node 0"


def test_panel_grid():
    assert xp._grid_shape(1) == (1, 1)
    assert xp._grid_shape(2) == (1, 2)
    for n in range(1, 13):
        rows, cols = xp._grid_shape(n)
        assert rows * cols >= n and (rows - 1) * cols < n


def test_phase_mark_times_every_period():
    r = fake_result()
    marks = phase_mark_times({"period": 2 * math.pi, "phases": [0, 180]}, r)
    assert [label for label, _ in marks] == ["0\N{DEGREE SIGN}", "180\N{DEGREE SIGN}"]
    np.testing.assert_allclose(marks[0][1], [0.0, 2 * math.pi, 4 * math.pi])
    np.testing.assert_allclose(marks[1][1], [math.pi, 3 * math.pi])


def test_phase_mark_times_other_forms():
    r = fake_result(beta=2.0)
    assert phase_mark_times([1.0, 2.5], r) == [("", [1.0, 2.5])]
    assert phase_mark_times({"times": [1.0], "label": "top", "time": "problem"}, r) == \
        [("top", [2.0])]  # problem seconds x beta = machine seconds
    marks = phase_mark_times({"period": math.pi, "phases": [90], "time": "problem"}, r)
    np.testing.assert_allclose(marks[0][1], [math.pi / 2, 5 * math.pi / 2])
    assert phase_mark_times(None, r) == []
    with pytest.raises(ValueError):
        phase_mark_times({"period": 0}, r)


def test_marks_land_on_the_trace():
    r = fake_result(cycles=2)
    x, y = r.signals["I01.out"], r.signals["I02.out"]
    px, py = xp._interp_at(r, x, y, [0.0, math.pi])
    np.testing.assert_allclose(px, [-80.0, 80.0], atol=1e-3)
    np.testing.assert_allclose(py, [0.0, 0.0], atol=1e-2)


def test_write_with_global_marks_rep_op_and_svg(tmp_path):
    r = fake_result({"xy": PENS[1:]}, cycles=3)
    p = write_xy(r, tmp_path / "xy.svg", phase_marks=[0.5, 1.5])
    assert p.read_text().lstrip().startswith("<?xml")


def test_no_pens_still_writes_a_sheet(tmp_path):
    p = write_xy(fake_result(), tmp_path / "xy.png", dpi=20)
    assert png_size(p) == (340, 220)


def test_failed_write_leaves_no_file(tmp_path, monkeypatch):
    from matplotlib.figure import Figure

    target = tmp_path / "xy.png"
    target.write_bytes(b"old plot")

    def broken(self, fh, **kw):
        fh.write(PNG_MAGIC + b"half a plot")
        raise OSError("plotter jammed")

    monkeypatch.setattr(Figure, "savefig", broken)
    with pytest.raises(OSError, match="plotter jammed"):
        write_xy(fake_result({"xy": PENS}), target)
    assert target.read_bytes() == b"old plot"
    assert [p.name for p in tmp_path.iterdir()] == ["xy.png"]


def test_pen_without_scale_takes_the_strip_chart_one():
    r = fake_result({"stripchart": {"channels": [{"signal": "I01", "label": "x", "scale": 0.1,
                                                  "unit": "ft"}]},
                     "xy": [{"x": "I01", "y": "I02"}]})
    (_, x, y), = xy_specs(r)
    assert (x.scale, x.unit, x.label) == (0.1, "ft", "x")
    assert y.scale is None
