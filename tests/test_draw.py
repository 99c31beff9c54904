"""The block diagram: symbols, layered layout without overlaps, feedback, SVG/PNG output."""
import itertools
import os
import struct
import types

import pytest

from analogsim import draw
from analogsim.draw import draw_patch, layout_patch

PORTS = {
    "reference": ((), ("pos", "neg"), "pos"),
    "summer": (tuple(f"in{i}" for i in range(1, 7)), ("out",), "out"),
    "inverter": (("in",), ("out",), "out"),
    "highgain": (tuple(f"in{i}" for i in range(1, 7)), ("out",), "out"),
    "integrator": (tuple(f"in{i}" for i in range(1, 7)) + ("ic",), ("out",), "out"),
    "pot": (("in", "low"), ("out",), "out"),
    "servo_multiplier": (("shaft",) + tuple(f"in{i}" for i in range(1, 6)),
                         tuple(f"out{i}" for i in range(1, 6)), "out1"),
    "resolver": (("r", "theta", "c1", "c2"), ("sin", "cos", "c1_sin", "c1_cos"), "sin"),
    "squarer": (("in",), ("out",), "out"),
    "function_generator": (("in",), ("out",), "out"),
    "comparator": (("in1", "in2", "a", "b"), ("out", "state"), "out"),
    "step": ((), ("out",), "out"),
    "sine_cosine": (("r",), ("sin", "cos"), "sin"),
}


def comp(name, kind, **params):
    ins, outs, dflt = PORTS[kind]
    text = {"pot": f"{params.get('setting', 0.5):.4f}", "function_generator": "5 pts",
            "step": "10 V @ 0 s"}.get(kind, "")
    return types.SimpleNamespace(name=name, type_name=kind, inputs=ins, outputs=outs,
                                 default_output=dflt, default_input=ins[0] if ins else None,
                                 params=params, static_values=lambda: text,
                                 setting=params.get("setting"), ic=params.get("ic"),
                                 gains=params.get("gains", {}))


def make_patch(parts, wires, title="test patch"):
    comps = {"REF": comp("REF", "reference")}
    comps.update({n: comp(n, k, **p) for n, (k, p) in parts.items()})
    ws = []
    for i, text in enumerate(wires):
        src, dst = (s.strip() for s in text.split("->"))
        s, sp = src.split(".")
        d, dp = dst.split(".")
        ws.append(types.SimpleNamespace(src=s, src_port=sp, dst=d, dst_port=dp, line=i + 1))
    return types.SimpleNamespace(components=comps, wires=ws, title=title, file="t.yaml",
                                 recorders={}, beta=1.0, problem_time_unit="s")


def oscillator():
    return make_patch(
        {"I01": ("integrator", {"ic": -100.0}), "I02": ("integrator", {"ic": 0.0}),
         "A01": ("inverter", {}), "P01": ("pot", {"setting": 0.25}),
         "A02": ("summer", {"gains": {"in2": 10.0}}), "P02": ("pot", {"setting": 0.1})},
        ["I01.out -> I02.in1", "I02.out -> A01.in", "A01.out -> P01.in", "P01.out -> I01.in1",
         "REF.pos -> P02.in", "P02.out -> A02.in2", "I01.out -> A02.in1",
         "REF.neg -> A02.in3"])


def big_patch(stages=15):
    """~150 blocks: a chain of coupled stages, like the mooring's nodes."""
    parts, wires = {"SIN": ("sine_cosine", {})}, []
    for k in range(1, stages + 1):
        parts.update({f"I{k}1": ("integrator", {"ic": 0.0}), f"I{k}2": ("integrator", {}),
                      f"P{k}1": ("pot", {"setting": 0.3}), f"P{k}2": ("pot", {"setting": 0.6}),
                      f"P{k}3": ("pot", {"setting": 0.2}),
                      f"A{k}1": ("summer", {"gains": {"in3": 10.0}}),
                      f"A{k}2": ("inverter", {}), f"M{k}": ("servo_multiplier", {}),
                      f"Q{k}": ("squarer", {}), f"F{k}": ("function_generator", {})})
        wires += [f"A{k}1.out -> I{k}1.in1", f"I{k}1.out -> I{k}2.in1",
                  f"I{k}2.out -> A{k}2.in", f"A{k}2.out -> P{k}1.in", f"P{k}1.out -> A{k}1.in1",
                  f"I{k}1.out -> M{k}.shaft", f"I{k}1.out -> M{k}.in1", f"M{k}.out1 -> Q{k}.in",
                  f"Q{k}.out -> A{k}1.in2", f"REF.neg -> P{k}3.in", f"P{k}3.out -> I{k}2.ic",
                  f"M{k}.out2 -> P{k}2.in", f"I{k}2.out -> M{k}.in2", f"P{k}2.out -> F{k}.in",
                  f"F{k}.out -> A{k}1.in5"]
        wires += ([f"I{k-1}2.out -> A{k}1.in3", f"I{k}2.out -> A{k-1}1.in4"] if k > 1
                  else ["SIN.sin -> A11.in3"])
    return make_patch(parts, wires, title="chain")


def assert_no_overlap(lay):
    boxes = {n: nd.bbox() for n, nd in lay.blocks().items()}
    for (a, ba), (b, bb) in itertools.combinations(boxes.items(), 2):
        apart = ba[2] <= bb[0] + 1e-9 or bb[2] <= ba[0] + 1e-9 or \
            ba[3] <= bb[1] + 1e-9 or bb[3] <= ba[1] + 1e-9
        assert apart, f"{a} {ba} overlaps {b} {bb}"


def test_oscillator_layout():
    lay = layout_patch(oscillator())
    assert set(lay.blocks()) == {"I01", "I02", "A01", "P01", "A02", "P02"}  # REF is no block
    assert sorted((r.dst, r.dst_port, r.sign) for r in lay.refs) == [
        ("A02", "in3", "-"), ("P02", "in", "+")]
    fb = [e for e in lay.edges if e.feedback]
    assert len(fb) == 1 and lay.nodes[fb[0].dst].kind == "integrator"  # cut at an integrator
    for e in lay.edges:
        if not e.feedback:
            assert lay.nodes[e.src].layer < lay.nodes[e.dst].layer
            assert len(e.chain) == lay.nodes[e.dst].layer - lay.nodes[e.src].layer - 1
    # the pot on the reference sits just before the summer it feeds
    assert lay.nodes["P02"].layer == lay.nodes["A02"].layer - 1
    assert lay.nodes["I01"].layer < lay.nodes["I02"].layer < lay.nodes["A01"].layer
    assert_no_overlap(lay)
    # the feedback wire runs below every block it passes
    lane_y = fb[0].points[2][1]
    assert lane_y > max(nd.bbox()[3] for nd in lay.blocks().values())


def test_big_patch_has_no_overlaps_and_grows_the_figure():
    small, big = layout_patch(oscillator()), layout_patch(big_patch())
    assert len(big.blocks()) >= 150
    assert_no_overlap(big)
    assert big.width > 5 * small.width
    for e in big.edges:
        if e.feedback:
            xs = [p[0] for p in e.points]
            assert all(0 <= x <= big.width for x in xs)
            assert all(0 <= p[1] <= big.height for p in e.points)


def test_self_loop_and_isolated_and_unknown_blocks():
    p = make_patch({"A01": ("summer", {}), "F01": ("function_generator", {}),
                    "C01": ("comparator", {}), "S01": ("step", {}),
                    "R01": ("resolver", {}), "H01": ("highgain", {})},
                   ["A01.out -> A01.in1", "S01.out -> C01.in1", "C01.state -> R01.theta",
                    "REF.pos -> R01.r", "R01.sin -> H01.in1", "H01.out -> R01.c1"])
    lay = layout_patch(p)
    assert "F01" in lay.nodes  # wired to nothing, still drawn
    loops = [e for e in lay.edges if e.src == e.dst]
    assert loops and loops[0].feedback
    assert lay.nodes["R01"].in_ports == ["r", "theta", "c1"]
    assert_no_overlap(lay)


def test_crossings_are_reduced():
    lay = layout_patch(big_patch(4), sweeps=0)
    better = layout_patch(big_patch(4))
    assert better.crossings <= lay.crossings


def test_png_and_svg(tmp_path):
    png = tmp_path / "osc.png"
    draw_patch(oscillator(), png)
    data = png.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) > 5000
    w, h = struct.unpack(">II", data[16:24])
    assert w > h > 100
    svg = tmp_path / "osc.svg"
    draw_patch(oscillator(), svg)
    text = svg.read_text()
    assert text.lstrip().startswith("<?xml")
    for label in ("I01", "P01", "A02", "+REF", "-REF", "0.2500", "IC -100"):
        assert label in text
    assert sorted(os.listdir(tmp_path)) == ["osc.png", "osc.svg"]


@pytest.mark.slow
def test_big_png_stays_legible(tmp_path):
    path = tmp_path / "big.png"
    draw_patch(big_patch(), path)
    w, h = struct.unpack(">II", path.read_bytes()[16:24])
    lay = layout_patch(big_patch())
    dpi = w / (lay.width * draw.UNIT_IN)
    assert dpi >= 99  # 7.5-pt names stay at least 10 pixels high
    assert max(w, h) <= 12100


def test_other_suffix_refused(tmp_path):
    with pytest.raises(ValueError, match="svg or .png"):
        draw_patch(oscillator(), tmp_path / "x.pdf")
    assert list(tmp_path.iterdir()) == []


def test_failed_write_leaves_no_file(tmp_path, monkeypatch):
    from matplotlib.figure import Figure

    def broken(self, fh, **kw):
        fh.write(b"<?xml half a drawing")
        raise OSError("disk full")

    monkeypatch.setattr(Figure, "savefig", broken)
    with pytest.raises(OSError):
        draw_patch(oscillator(), tmp_path / "d.svg")
    assert list(tmp_path.iterdir()) == []


def test_real_components_if_available(tmp_path):
    from analogsim.component import MachineContext, component_class
    try:
        kinds = {k: component_class(k) for k in ("reference", "integrator", "inverter", "pot",
                                                "summer")}
    except Exception as err:  # pragma: no cover - components still being written
        pytest.skip(f"components not importable: {err}")
    if None in kinds.values():
        pytest.skip("component families not registered yet")
    ctx = MachineContext()
    comps = {"REF": kinds["reference"]("REF", {}, ctx),
             "I1": kinds["integrator"]("I1", {"ic": 50.0}, ctx),
             "I2": kinds["integrator"]("I2", {}, ctx),
             "A1": kinds["inverter"]("A1", {}, ctx),
             "P1": kinds["pot"]("P1", {"setting": 0.5}, ctx),
             "S1": kinds["summer"]("S1", {"gains": {"in2": 10}}, ctx)}
    wires = [("I1", "out", "I2", "in1"), ("I2", "out", "A1", "in"), ("A1", "out", "I1", "in1"),
             ("REF", "neg", "P1", "in"), ("P1", "out", "I2", "ic"), ("I1", "out", "S1", "in2"),
             ("I2", "out", "S1", "in1")]
    ws = [types.SimpleNamespace(src=a, src_port=b, dst=c, dst_port=d, line=None)
          for a, b, c, d in wires]
    patch = types.SimpleNamespace(components=comps, wires=ws, title="real", file="r.yaml")
    lay = draw_patch(patch, tmp_path / "real.svg")
    assert lay.nodes["I2"].bottom_ports == ["ic"]
    text = (tmp_path / "real.svg").read_text()
    assert "0.5000" in text and "IC 50" in text and "10" in text
