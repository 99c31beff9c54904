"""The eight-channel oscillograph: 20-mm channels, splitting, labels, whole-file writing."""
import os
import struct
import types

import numpy as np
import pytest

from analogsim.engine.result import Overload, Result
from analogsim.recorders import Channel, stripchart_specs
from analogsim.recorders import stripchart as sc
from analogsim.recorders.stripchart import write_stripchart

PNG_MAGIC = b"\x89PNG\r\n\x1a\n"


def fake_result(recorders=None, n=501, cycles=1, nsig=4):
    t = np.linspace(0.0, 10.0, n)
    signals = {f"A{k:02d}.out": 100.0 * np.sin(t + k) for k in range(1, nsig + 1)}
    signals["I01.out"] = np.clip(150.0 * np.cos(t), -100, 100)
    comps = {name.split(".")[0]: types.SimpleNamespace(default_output="out",
                                                       limits={"out": 100.0})
             for name in signals}
    patch = types.SimpleNamespace(recorders=recorders or {}, components=comps, wires=[],
                                  title="Strip test", file="s.yaml", beta=4.0,
                                  problem_time_unit="s")
    cyc = np.repeat(np.arange(cycles), int(np.ceil(n / cycles)))[:n]
    return Result(t=t, t_problem=t / 4.0, signals=signals, patch=patch,
                  peaks={k: 100.0 for k in signals}, cycle=cyc,
                  overloads=[Overload("I01", "out", 0.0, 3.0, 150.0)])


def png_size(path):
    data = path.read_bytes()
    assert data[:8] == PNG_MAGIC
    return struct.unpack(">II", data[16:24])


def test_png_written_with_20_mm_channels(tmp_path):
    chans = [{"signal": "I01", "label": "x", "scale": 0.01, "unit": "m"}, "A01", "A02.out"]
    r = fake_result({"stripchart": {"title": "Tensions", "channels": chans}})
    path = write_stripchart(r, tmp_path / "stripchart.png", dpi=100)
    assert path.stat().st_size > 5000
    w, h = png_size(path)
    mm = sc.TOP_MM + sc.BOTTOM_MM + 3 * sc.CHANNEL_MM + 2 * sc.GAP_MM
    assert h == pytest.approx(mm / 25.4 * 100, abs=2)
    assert w == pytest.approx((sc.LEFT_MM + sc.CHART_MM + sc.RIGHT_MM) / 25.4 * 100, abs=2)
    assert os.listdir(tmp_path) == ["stripchart.png"]


@pytest.mark.slow
def test_more_than_eight_channels_go_on_a_second_recorder(tmp_path):
    names = [f"A{k:02d}" for k in range(1, 12)]
    r = fake_result({"stripchart": {"channels": names}}, nsig=11)
    specs = stripchart_specs(r)
    assert [len(c) for _, c in specs] == [8, 3]
    assert specs[1][0] == "Strip chart (2 of 2)"
    one = fake_result({"stripchart": {"channels": names[:8]}}, nsig=11)
    p1 = write_stripchart(one, tmp_path / "one.png", dpi=50)
    p2 = write_stripchart(r, tmp_path / "two.png", dpi=50)
    assert png_size(p2)[1] > png_size(p1)[1] * 1.3  # stacked, one file


def test_several_charts_stack_in_one_file(tmp_path):
    r = fake_result({"stripchart": [{"title": "Recorder 1", "channels": ["A01", "A02"]},
                                    {"channels": ["I01"]}]}, cycles=2)
    specs = stripchart_specs(r)
    assert [t for t, _ in specs] == ["Recorder 1", None]
    path = write_stripchart(r, tmp_path / "s.png", dpi=60)
    assert path.stat().st_size > 2000


def test_default_channels_without_recorders():
    r = fake_result(nsig=20)
    (title, chans), (_, chans2) = stripchart_specs(r)
    assert [c.ref for c in chans][:3] == ["A01.out", "A02.out", "A03.out"]
    assert len(chans) + len(chans2) == 16  # two oscillographs' worth


def test_scale_text():
    ch = Channel("I01", "I01.out", label="x", scale=0.01, unit="m")
    assert ch.scale_text(100.0) == "100 V = 1 m"
    assert Channel("I01", "I01.out").scale_text(100.0) == "100 V full scale"


def test_svg_by_suffix_and_full_scale_option(tmp_path):
    r = fake_result({"stripchart": {"channels": [{"signal": "A01", "full_scale": 50},
                                                 {"signal": "A02", "full_scale": "auto"}]}})
    path = write_stripchart(r, tmp_path / "s.svg")
    assert path.read_text().lstrip().startswith("<?xml")


def test_failed_write_leaves_no_file(tmp_path, monkeypatch):
    from matplotlib.figure import Figure

    def broken(self, fh, **kw):
        fh.write(PNG_MAGIC + b"half a chart")
        raise OSError("disk full")

    monkeypatch.setattr(Figure, "savefig", broken)
    with pytest.raises(OSError, match="disk full"):
        write_stripchart(fake_result({"stripchart": {"channels": ["A01"]}}),
                         tmp_path / "stripchart.png")
    assert list(tmp_path.iterdir()) == []
