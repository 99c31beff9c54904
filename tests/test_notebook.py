"""Notebook use: Result.plot(), Result.to_dataframe(), analogsim.loads (text and mapping),
the inline displays, and docs/notebook.ipynb run end to end."""
import os
from pathlib import Path

import numpy as np
import pytest

import analogsim

ROOT = Path(__file__).resolve().parents[1]
LAG = """
analogsim: 1
title: lag
machine: pace-231r
components:
  I01: {type: integrator, ic: 0}
  P01: {type: pot, setting: 0.5}
wires:
  - -REF -> P01
  - P01 -> I01.in1
recorders:
  stripchart: {channels: [{signal: I01, label: y, scale: 0.01, unit: m}]}
run: {duration: 1.0}
"""


def test_loads_text_and_mapping_give_the_same_patch():
    import yaml
    a = analogsim.loads(LAG)
    b = analogsim.loads(yaml.safe_load(LAG))
    assert list(a.components) == list(b.components)
    ra, rb = analogsim.run(a), analogsim.run(b)
    assert ra.final("I01") == rb.final("I01") == pytest.approx(50.0)  # 50 V/s for 1 s
    with pytest.raises(analogsim.PatchError, match="<dict>.*P01.*setting"):
        bad = yaml.safe_load(LAG)
        bad["components"]["P01"]["setting"] = 1.5
        analogsim.loads(bad)
    with pytest.raises(analogsim.PatchError, match="YAML text or a mapping"):
        analogsim.loads(42)


def test_to_dataframe_has_the_traces_csv_columns(tmp_path):
    pytest.importorskip("pandas")
    from analogsim.recorders.traces import write_traces_csv
    r = analogsim.run(analogsim.loads(LAG))
    df = r.to_dataframe()
    header = write_traces_csv(r, tmp_path / "t.csv").read_text().splitlines()[0]
    assert list(df.columns) == header.split(",")
    assert np.allclose(df["y_m"], r.signal("I01") * 0.01)
    full = r.to_dataframe(all=True)
    assert {"t_machine_s", "I01.out", "P01.out", "REF.pos"} <= set(full.columns)


def test_plot_draws_the_recorded_channels_in_problem_units():
    r = analogsim.run(analogsim.loads(LAG))
    fig = r.plot()
    (line,) = fig.axes[0].lines
    assert np.allclose(line.get_ydata(), r.signal("I01") * 0.01)
    assert "y (m)" == line.get_label()
    fig = r.plot(["I01", "P01"], problem_units=False)
    assert len(fig.axes[0].lines) == 2


def test_inline_displays():
    patch = analogsim.loads(LAG)
    svg = patch._repr_svg_()
    assert svg.lstrip().startswith("<?xml") and "I01" in svg and "P01" in svg
    assert "lag" in patch._repr_html_() and "integrator" in patch._repr_html_()
    html = analogsim.run(patch)._repr_html_()
    assert "Overload lamps: none" in html and "data:image/png;base64," in html
    big = analogsim.load(ROOT / "patches/mooring/static_4seg.yaml")
    assert "overview" in big._repr_svg_()      # a patch with instances: its overview sheet


@pytest.mark.slow
def test_example_notebook_runs(monkeypatch):
    nbformat = pytest.importorskip("nbformat")
    nbclient = pytest.importorskip("nbclient")
    monkeypatch.setenv("PYTHONPATH", str(ROOT) + os.pathsep + os.environ.get("PYTHONPATH", ""))
    monkeypatch.setenv("MPLBACKEND", "Agg")
    nb = nbformat.read(str(ROOT / "docs" / "notebook.ipynb"), as_version=4)
    nbclient.NotebookClient(nb, timeout=300, kernel_name="python3",
                            resources={"metadata": {"path": "/"}}).execute()
    outputs = [o for c in nb.cells if c.cell_type == "code" for o in c.outputs]
    assert not [o for o in outputs if o.output_type == "error"]
    shown = [o for o in outputs if o.output_type == "execute_result"]
    assert any("image/svg+xml" in o.data for o in shown)        # the patch
    assert any("text/html" in o.data and "Overload lamps" in o.data["text/html"]
               for o in shown)                                   # the result
