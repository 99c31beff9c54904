"""The typewriter print-out: the report's 0.2765/2E3 format, reduction, whole-file writing."""
import math
import os
import types

import numpy as np
import pytest

from analogsim.engine.result import Printout, Result
from analogsim.recorders import printout as po
from analogsim.recorders.printout import (format_printout, format_value, parse_printout,
                                          parse_value, write_printout)


def fake_result(recorders=None, printouts=None, n=201):
    t = np.linspace(0.0, 10.0, n)
    signals = {"A067.out": np.full(n, 27.65), "I01.out": -100.0 * np.cos(t),
               "SM1.out2": 50.0 * np.sin(t)}
    comps = {"A067": types.SimpleNamespace(default_output="out", limits={"out": 100.0}),
             "I01": types.SimpleNamespace(default_output="out", limits={"out": 100.0}),
             "SM1": types.SimpleNamespace(default_output="out1", limits={})}
    patch = types.SimpleNamespace(recorders=recorders or {}, components=comps, wires=[],
                                  title="Rope statics, node 1", file="patches/rope.yaml",
                                  beta=2.0, problem_time_unit="s")
    return Result(t=t, t_problem=t / 2.0, signals=signals, patch=patch,
                  printouts=printouts or [], peaks={"A067.out": 27.65, "I01.out": 100.0})


# -- format_value / parse_value -------------------------------------------------------------
def test_report_example_both_ways():
    # "0.2765/2E3 indicates that 0.2765 must be multiplied by 2 x 10^3"
    assert parse_value("0.2765/2E3") == 553.0
    assert format_value(553.0, 20.0) == "0.2765/2E3"  # 20 problem units per volt, 100-V ref
    assert format_value(553.0, factor=2000) == "0.2765/2E3"
    assert parse_value("0. 2765/2E3") == 553.0  # as the report's copy prints it
    assert parse_value("0.2765/2e3") == 553.0


def test_negative_values():
    assert format_value(-553.0, 20.0) == "-0.2765/2E3"
    assert parse_value("-0.2765/2E3") == -553.0
    assert format_value(-27.65) == "-0.2765/1E2"


@pytest.mark.parametrize("value, text", [
    (0.553, "0.5530/1E0"), (5.53, "0.5530/1E1"), (55.3, "0.5530/1E2"), (553.0, "0.5530/1E3"),
    (5530.0, "0.5530/1E4"), (0.0553, "0.5530/1E-1"), (0.0, "0.0000/1E0")])
def test_unscaled_values_choose_their_exponent(value, text):
    assert format_value(value) == text
    assert parse_value(text) == pytest.approx(value)


@pytest.mark.parametrize("scale, factor", [(0.01, "1E0"), (0.1, "1E1"), (1.0, "1E2"),
                                           (100.0, "1E4"), (25.0, "2.5E3"), (-0.5, "-5E1")])
def test_scaled_values_carry_the_scale_factor(scale, factor):
    volts = 27.65
    text = format_value(volts * scale, scale)
    assert text == f"0.2765/{factor}"  # the decimal is always the voltmeter's reading
    assert parse_value(text) == pytest.approx(volts * scale)


def test_rounding_at_the_fourth_digit_moves_the_exponent():
    assert format_value(0.99996) == "0.1000/1E1"
    assert format_value(0.0999996) == "0.1000/1E0"
    assert format_value(-1e-7, 1.0) == "0.0000/1E2"  # no "-0.0000"


def test_round_trip_within_four_digit_resolution():
    rng = np.random.default_rng(65)
    values = np.concatenate([rng.uniform(-1, 1, 400) * 10.0 ** rng.integers(-6, 7, 400),
                             [1.0, -1.0, 10.0, 1e6, 9.99949, 0.100049]])
    for v in values:
        text = format_value(v)
        exp = int(text.split("E")[1])
        assert abs(parse_value(text) - v) <= 0.5e-4 * 10.0 ** exp * (1 + 1e-9), (v, text)
        assert abs(float(text.split("/")[0])) < 1.0 or text.startswith(("1.0000", "-1.0000"))
    for scale in (0.01, 0.37, 20.0, 1234.5):
        for volts in rng.uniform(-100, 100, 50):
            text = format_value(volts * scale, scale)
            factor = float(po.parse_factor(text.split("/")[1]))
            assert abs(parse_value(text) - volts * scale) <= 0.5e-4 * abs(factor) * (1 + 1e-9)


@pytest.mark.parametrize("bad", ["", "0.2765", "0.2765/2", "abc/2E3", "0.2765/E3", "1/2E3.5"])
def test_parse_refuses_what_is_not_a_reading(bad):
    with pytest.raises(ValueError):
        parse_value(bad)


def test_non_finite_is_printed_not_crashed():
    assert format_value(math.inf) == "INF"


# -- the page ---------------------------------------------------------------------------------
RECORDERS = {
    "stripchart": {"channels": [{"signal": "I01", "label": "x", "scale": 0.01, "unit": "ft"}]},
    "printout": {"signals": [{"signal": "A067", "label": "T sin theta", "scale": 20,
                              "unit": "lbs"}, "I01", "SM1.out2"], "at": ["end"]},
}


def test_page_layout_and_reduction():
    r = fake_result(RECORDERS, printouts=[
        Printout(4.0, [("A067.out", 27.65), ("I01.out", -50.0), ("SM1.out2", 12.34)]),
        Printout(10.0, [("A067.out", 27.65), ("I01.out", 100.0), ("SM1.out2", -1.0)])])
    text = format_printout(r)
    lines = text.splitlines()
    assert lines[0] == "EAI PACE 231-R DIGITAL VOLTMETER PRINT-OUT"
    assert lines[1] == "ROPE STATICS, NODE 1"
    assert "PATCH ROPE.YAML" in lines[2] and "BETA 2" in lines[2]
    assert text == text.upper()  # capitals, "because of machine limitations"
    assert "T = 4 MACHINE S = 2 S" in text
    assert any(line.split()[:2] == ["A067", "0.2765/2E3"] for line in lines)
    assert any(line.split()[:2] == ["I01", "-0.5000/1E0"] for line in lines)  # scale from chart
    assert any(line.split()[:2] == ["SM1.OUT2", "0.1234/1E2"] for line in lines)  # unscaled
    assert lines[-1].strip() == "PAGE 1" and len(lines[-1]) == po.LINE_WIDTH
    rows = parse_printout(text)
    assert [(r_["time"], r_["amplifier"]) for r_ in rows[:3]] == [
        (4.0, "A067"), (4.0, "I01"), (4.0, "SM1.OUT2")]
    assert rows[0]["value"] == 553.0 and rows[0]["time_problem"] == 2.0
    assert rows[1]["value"] == pytest.approx(-0.5) and rows[4]["value"] == pytest.approx(1.0)
    assert rows[0]["label"] == "T SIN THETA (LBS)"


def test_default_output_is_printed_by_amplifier_number():
    r = fake_result({"printout": {"signals": ["SM1"], "at": ["end"]}},
                    printouts=[Printout(10.0, [("SM1.out2", 5.0)])])
    # SM1's default output is out1, so out2 is named in full
    assert "SM1.OUT2" in format_printout(r)


def test_readings_from_traces_when_the_engine_left_none():
    r = fake_result({"printout": {"signals": ["I01"], "at": [0.0, "end"]}})
    rows = parse_printout(format_printout(r))
    assert [row["time"] for row in rows] == [0.0, 10.0]
    assert rows[0]["value"] == pytest.approx(-100.0)
    assert rows[1]["value"] == pytest.approx(-100.0 * math.cos(10.0), abs=0.01)


def test_no_readings_still_makes_a_page():
    text = format_printout(fake_result())
    assert "NO READINGS" in text


# -- written whole or not at all --------------------------------------------------------------
def test_write_printout(tmp_path):
    r = fake_result(RECORDERS, printouts=[Printout(10.0, [("A067.out", 27.65)])])
    out = write_printout(r, tmp_path / "printout.txt")
    assert out.read_text() == format_printout(r)
    assert os.listdir(tmp_path) == ["printout.txt"]


class HalfWriter:
    """A file that gets half of what is written to it onto the disk, then fails."""

    def __init__(self, fh):
        self.fh = fh

    def write(self, data):
        self.fh.write(data[: len(data) // 2])
        self.fh.flush()
        raise OSError("disk full")

    def __getattr__(self, name):
        return getattr(self.fh, name)

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        return self.fh.__exit__(*exc)


def break_disk(monkeypatch):
    real = os.fdopen
    monkeypatch.setattr(os, "fdopen", lambda *a, **k: HalfWriter(real(*a, **k)))


def test_failed_write_leaves_no_file_and_keeps_the_old_one(tmp_path, monkeypatch):
    r = fake_result(RECORDERS, printouts=[Printout(10.0, [("A067.out", 27.65)])])
    target = tmp_path / "printout.txt"
    break_disk(monkeypatch)
    with pytest.raises(OSError, match="disk full"):
        write_printout(r, target)
    assert list(tmp_path.iterdir()) == []  # no partial page, no temporary file
    monkeypatch.undo()
    target.write_text("old page\n")
    break_disk(monkeypatch)
    with pytest.raises(OSError):
        write_printout(r, target)
    monkeypatch.undo()
    assert target.read_text() == "old page\n"
    assert [p.name for p in tmp_path.iterdir()] == ["printout.txt"]
