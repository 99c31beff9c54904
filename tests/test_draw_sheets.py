"""Large patches drawn as the programmer's sheets (one per template instance, off-sheet
connectors named by signal, an overview) and the patch-panel view, on the four mooring
patches: every sheet an A4 / letter page, no two blocks overlapping, every cord's ends on its
sheet or on a named connector, every title whole on the page."""
import itertools
from pathlib import Path

import pytest

import analogsim
from analogsim import cli, draw

ROOT = Path(__file__).resolve().parents[1]
MOORING = sorted((ROOT / "patches" / "mooring").glob("*.yaml"))
A4, LETTER = (8.27, 11.69), (8.5, 11.0)


@pytest.fixture(scope="module", params=MOORING, ids=lambda p: p.stem)
def drawn(request):
    patch = analogsim.load(request.param)
    return patch, draw.sheet_figures(patch)


def fits_a4_and_letter(size):
    w, h = sorted(size)
    return all(w <= pw + 1e-9 and h <= ph + 1e-9 for pw, ph in (A4, LETTER))


@pytest.mark.slow
def test_every_sheet_is_an_a4_and_letter_page_at_a_legible_scale(drawn):
    _, figs = drawn
    assert len(figs) > 2
    for sh, fig in figs:
        assert fits_a4_and_letter(fig.get_size_inches())
        assert sh.scale >= draw.MIN_SCALE, (sh.number, sh.title, sh.scale)
        sizes = [t.get_fontsize() for ax in fig.axes for t in ax.texts]
        assert min(sizes) >= 4.0 * draw.FONT_FLOOR - 1e-9  # the port numbers, the smallest
        named = {t.get_text() for ax in fig.axes for t in ax.texts
                 if t.get_fontsize() >= 6.0 - 1e-9}
        if sh.kind == "circuit":  # every block named at 6 pt or more
            assert set(sh.names) <= named, sh.title


@pytest.mark.slow
def test_no_two_blocks_overlap_and_all_on_the_sheet(drawn):
    _, figs = drawn
    for sh, _ in figs:
        if sh.kind == "overview":
            continue
        W, H = sh.size
        boxes = {n: nd.bbox() for n, nd in sh.blocks().items()}
        for n, (x0, y0, x1, y1) in boxes.items():
            assert 0 <= x0 and x1 <= W and 0 <= y0 and y1 <= H, (sh.title, n)
        for (a, ba), (b, bb) in itertools.combinations(boxes.items(), 2):
            apart = ba[2] <= bb[0] + 1e-9 or bb[2] <= ba[0] + 1e-9 or \
                ba[3] <= bb[1] + 1e-9 or bb[3] <= ba[1] + 1e-9
            assert apart, f"sheet {sh.number}: {a} {ba} overlaps {b} {bb}"


@pytest.mark.slow
def test_every_cord_ends_on_its_sheet_or_on_a_named_connector(drawn):
    patch, figs = drawn
    sheets = [sh for sh, _ in figs if sh.kind == "circuit"]
    home = {n: sh.number for sh in sheets for n in sh.names}
    assert set(home) == {n for n in patch.components if n != "REF"}
    drawn_cords = {}
    for sh in sheets:
        blocks = sh.blocks()
        for part in sh.parts:
            for e in part.edges:  # both ends are blocks drawn on this sheet
                assert e.src in blocks and e.dst in blocks
                drawn_cords.setdefault(sh.number, []).append(e)
            for r in part.refs:
                assert r.dst in blocks
    for w in patch.wires:
        if w.src == "REF":
            continue
        s, d = home[w.src], home[w.dst]
        signal = f"{w.src}.{w.src_port}"
        if s == d:
            continue
        out = sheets[s - sheets[0].number].connectors.get(f">{signal}")
        assert out is not None and d in out.sheets, (signal, s, d)
        cin = sheets[d - sheets[0].number].connectors.get(f"<{signal}>{w.dst}")
        assert cin is not None and cin.sheets == [s]
        assert out.label == cin.label and cin.label.startswith(w.src)  # named by signal
        assert f"from sheet {s}" in cin.below


@pytest.mark.slow
def test_titles_are_whole_on_the_page(drawn):
    patch, figs = drawn
    for sh, fig in figs:
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        canvas = FigureCanvasAgg(fig)
        renderer = canvas.get_renderer()
        W, H = fig.bbox.width, fig.bbox.height
        texts = list(fig.texts) + [t for ax in fig.axes for t in ax.texts]
        for t in texts:
            bb = t.get_window_extent(renderer)
            assert bb.x0 >= -0.5 and bb.x1 <= W + 0.5 and bb.y0 >= -0.5 and bb.y1 <= H + 0.5, \
                (sh.number, t.get_text())
        heading = " ".join(t.get_text() for t in fig.texts)
        assert f"Sheet {sh.number} of {len(figs)}" in heading
        assert " ".join(patch.title.split()) in " ".join(heading.split())


@pytest.mark.slow
def test_figure_24_and_29_node_circuits_each_on_one_page(drawn):
    patch, figs = drawn
    nodes = [sh for sh, _ in figs if sh.title.startswith("node ")]
    origins = {o for o in patch.origins.values() if o.startswith("template node ")}
    assert len(nodes) == len(origins) > 0
    for sh in nodes:  # the whole node circuit on its one page
        assert len(sh.names) == sum(1 for n, o in patch.origins.items()
                                    if o.startswith("template node ") and
                                    n in sh.names)


@pytest.mark.slow
def test_overview_lists_every_sheet_and_link(drawn):
    _, figs = drawn
    over = figs[0][0]
    assert over.kind == "overview"
    assert [e[0] for e in over.entries] == [sh.number for sh, _ in figs[1:]]
    assert over.links and all(a != b for a, b in over.links)


@pytest.mark.slow
def test_pdf_has_a_page_per_sheet_and_svg_a_file_per_sheet(tmp_path):
    path = ROOT / "patches/mooring/static_4seg.yaml"
    assert cli.main(["draw", str(path), "-o", str(tmp_path / "s.pdf")]) == 0
    pdf = (tmp_path / "s.pdf").read_bytes()
    sheets = draw.patch_sheets(analogsim.load(path))
    assert pdf.count(b"/Type /Page\n") + pdf.count(b"/Type /Page ") + \
        pdf.count(b"/Type/Page") >= len(sheets)
    assert cli.main(["draw", str(path), "-o", str(tmp_path / "s.svg")]) == 0
    svgs = sorted(p.name for p in tmp_path.glob("s-*.svg"))
    assert len(svgs) == len(sheets) and svgs[0] == "s-01-overview.svg"
    assert "I01" in (tmp_path / svgs[2]).read_text()
    assert not [p for p in tmp_path.iterdir() if p.name.startswith(".")]


def test_small_patch_stays_one_diagram(tmp_path):
    path = ROOT / "patches/examples/oscillator.yaml"
    assert not draw.has_sheets(analogsim.load(path))
    assert cli.main(["draw", str(path), "-o", str(tmp_path / "o.svg")]) == 0
    assert [p.name for p in tmp_path.iterdir()] == ["o.svg"]


@pytest.mark.slow
@pytest.mark.parametrize("path", MOORING, ids=lambda p: p.stem)
def test_panel_places_every_unit_and_draws_every_cord(path):
    patch = analogsim.load(path)
    panel = draw.panel_layout(patch)
    assert set(panel.jacks) == set(patch.components)
    assert len(panel.cords) == len(patch.wires)
    for (src, dst, a, b), w in zip(panel.cords, patch.wires):
        assert (src, dst) == (w.src, w.dst)
        assert a == panel.jacks[src] and b == panel.jacks[dst]
    spots = list(panel.jacks.values())
    assert len(set(spots)) == len(spots)  # one unit per jack
    for res, (_, slots) in panel.fields.items():  # as many jacks as the machine has
        if res in patch.machine.resources:
            assert len(slots) >= patch.machine.resources[res]
        for _, x, y in slots:
            assert 0 < x < panel.page[0] and 0 < y < panel.page[1]
    # numbers in their places: amplifier 12 at the 12th jack of the amplifier field
    for name, res in panel.field_of.items():
        slots = panel.fields[res][1]
        num = draw._number(name)
        if res in ("amplifier", "integrator") and num <= len(slots):
            assert panel.jacks[name] == slots[num - 1][1:]


def test_panel_cli(tmp_path):
    out = tmp_path / "panel.svg"
    assert cli.main(["draw", str(ROOT / "patches/mooring/dynamic_C_4seg.yaml"), "--panel",
                     "-o", str(out)]) == 0
    text = out.read_text()
    assert "Patch panel" in text and "A010" in text and "P0101" in text


def test_long_title_of_a_small_diagram_is_wrapped_not_cut(tmp_path):
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure
    saved = {}
    orig = Figure.savefig

    def keep(self, *a, **k):
        saved["fig"] = self
        return orig(self, *a, **k)
    patch = analogsim.load(ROOT / "patches/examples/lag.yaml")
    patch.title = "A first-order lag whose title goes on and on " * 4
    import unittest.mock
    with unittest.mock.patch.object(Figure, "savefig", keep):
        draw.draw_patch(patch, tmp_path / "lag.svg")
    fig = saved["fig"]
    renderer = FigureCanvasAgg(fig).get_renderer()
    texts = [t for ax in fig.axes for t in ax.texts]
    heading = " ".join(t.get_text() for t in texts if t.get_fontsize() == 11)
    assert " ".join(patch.title.split()) in " ".join(heading.split())
    for t in texts:
        bb = t.get_window_extent(renderer)
        assert bb.x1 <= fig.bbox.width + 0.5 and bb.x0 >= -0.5, t.get_text()
