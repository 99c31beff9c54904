"""traces.csv: the columns, their values, deduplication, whole-file writing."""
import csv
import os
import types

import numpy as np
import pytest

from analogsim.engine.result import Result
from analogsim.recorders import recorded_channels
from analogsim.recorders.traces import traces_table, write_traces_csv


def fake_result(recorders=None, n=101, cycles=1, unit="min"):
    t = np.linspace(0.0, 5.0, n)
    signals = {"I01.out": -100.0 * np.cos(t), "I02.out": 100.0 * np.sin(t),
               "A01.out": 100.0 * np.cos(t), "P01.out": 25.0 * np.sin(t),
               "REF.pos": np.full(n, 100.0), "REF.neg": np.full(n, -100.0)}
    comps = {name: types.SimpleNamespace(default_output="out", limits={"out": 100.0})
             for name in ("I01", "I02", "A01")}
    comps["P01"] = types.SimpleNamespace(default_output="out", limits={})
    comps["REF"] = types.SimpleNamespace(default_output="pos", limits={})
    patch = types.SimpleNamespace(recorders=recorders or {}, components=comps, wires=[],
                                  title="t", file="t.yaml", beta=2.0, problem_time_unit=unit)
    peaks = {"I02.out": 100.0, "I01.out": 100.0, "A01.out": 100.0}  # limited outputs
    cyc = np.repeat(np.arange(cycles), int(np.ceil(n / cycles)))[:n]
    return Result(t=t, t_problem=t / 2.0, signals=signals, patch=patch, peaks=peaks, cycle=cyc)


RECORDERS = {
    "stripchart": {"channels": [{"signal": "I01", "label": "x", "scale": 0.01, "unit": "m"},
                                {"signal": "I02.out"}]},
    "xy": [{"x": "I01", "y": "P01", "y_scale": 2.0, "y_unit": "lbs", "label": "pen"}],
    "printout": {"signals": ["I02", "A01", "I01"], "at": ["end"]},
}


def read(path):
    with open(path, newline="") as fh:
        rows = list(csv.reader(fh))
    return rows[0], np.array(rows[1:], dtype=float)


def test_columns_in_order_deduplicated(tmp_path):
    r = fake_result(RECORDERS)
    path = write_traces_csv(r, tmp_path / "traces.csv")
    header, data = read(path)
    assert header == ["t_machine_s", "t_problem_min", "I01.out_V", "x_m", "I02.out_V",
                      "P01.out_V", "P01_lbs", "A01.out_V"]
    assert data.shape == (101, len(header))
    col = {h: data[:, i] for i, h in enumerate(header)}
    np.testing.assert_allclose(col["t_machine_s"], r.t, rtol=1e-8)
    np.testing.assert_allclose(col["t_problem_min"], r.t / 2.0, rtol=1e-8)
    np.testing.assert_allclose(col["I01.out_V"], r.signals["I01.out"], rtol=1e-8, atol=1e-9)
    np.testing.assert_allclose(col["x_m"], r.signals["I01.out"] * 0.01, rtol=1e-8, atol=1e-9)
    np.testing.assert_allclose(col["P01_lbs"], r.signals["P01.out"] * 2.0, rtol=1e-8,
                               atol=1e-9)


def test_no_recorders_means_every_limited_amplifier_output(tmp_path):
    header, data = read(write_traces_csv(fake_result(), tmp_path / "traces.csv"))
    assert header == ["t_machine_s", "t_problem_min", "A01.out_V", "I01.out_V", "I02.out_V"]


def test_a_later_mention_fills_in_the_scale():
    r = fake_result({"stripchart": {"channels": ["I01"]},
                     "printout": {"signals": [{"signal": "I01.out", "scale": 0.5,
                                               "unit": "ft", "label": "depth"}]}})
    (ch,) = recorded_channels(r)
    assert (ch.ref, ch.scale, ch.unit, ch.label) == ("I01.out", 0.5, "ft", "depth")
    header, _ = traces_table(r)
    assert header[2:] == ["I01.out_V", "depth_ft"]


def test_repeated_labels_and_spaces_in_names():
    r = fake_result({"stripchart": {"channels": [
        {"signal": "I01", "label": "x node", "scale": 1.0, "unit": "ft"},
        {"signal": "I02", "label": "x node", "scale": 1.0, "unit": "ft"},
        {"signal": "A01", "scale": 3.0}]}}, unit="s")
    header, _ = traces_table(r)
    assert header == ["t_machine_s", "t_problem_s", "I01.out_V", "x_node_ft", "I02.out_V",
                      "x_node_ft_2", "A01.out_V", "A01_problem"]


def test_rep_op_cycles_get_a_column(tmp_path):
    header, data = read(write_traces_csv(fake_result(RECORDERS, cycles=3),
                                         tmp_path / "traces.csv"))
    assert header[-1] == "cycle"
    assert sorted(set(data[:, -1])) == [0.0, 1.0, 2.0]


def test_unknown_signal_is_a_one_line_error(tmp_path):
    from analogsim.errors import RunError
    with pytest.raises(RunError, match="Z99"):
        write_traces_csv(fake_result({"stripchart": {"channels": ["Z99"]}}), tmp_path / "x.csv")
    assert list(tmp_path.iterdir()) == []


class HalfWriter:
    """A file that gets half of what is written to it onto the disk, then fails."""

    def __init__(self, fh, after=3):
        self.fh, self.left = fh, after

    def write(self, data):
        self.left -= 1
        if self.left > 0:
            return self.fh.write(data)
        self.fh.write(data[: len(data) // 2])
        self.fh.flush()
        raise OSError("disk full")

    def __getattr__(self, name):
        return getattr(self.fh, name)

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        return self.fh.__exit__(*exc)


def test_failed_write_leaves_no_partial_file(tmp_path, monkeypatch):
    target = tmp_path / "traces.csv"
    target.write_text("previous,complete\n1,2\n")
    real = os.fdopen
    monkeypatch.setattr(os, "fdopen", lambda *a, **k: HalfWriter(real(*a, **k), after=20))
    with pytest.raises(OSError, match="disk full"):
        write_traces_csv(fake_result(RECORDERS), target)
    monkeypatch.undo()
    assert target.read_text() == "previous,complete\n1,2\n"
    assert [p.name for p in tmp_path.iterdir()] == ["traces.csv"]
    write_traces_csv(fake_result(RECORDERS), target)
    assert read(target)[1].shape[0] == 101
    umask = os.umask(0)
    os.umask(umask)
    assert target.stat().st_mode & 0o777 == 0o666 & ~umask  # not the temporary file's 0600
