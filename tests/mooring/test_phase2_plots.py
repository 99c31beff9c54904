"""Phase II plots in a study: the X-Y sheet and the strip chart are built once per process and
layout and redrawn with each run's data (``write_xy_loops(..., reuse=True)``,
``write_tension_chart``); a reused figure draws exactly the pixels of a new one, for a run
drawn after another run of another wave on the same figure; a slack run's stamp drawn with the
plot is the stamp put on the written plot."""
import matplotlib.image as mpimg
import numpy as np
import pytest

from analogsim.mooring import phase2 as p2

pytestmark = pytest.mark.slow  # two machine runs of case D


@pytest.fixture(scope="module")
def runs():
    return [p2.run_design(p2.design("D", h, p, 4)) for h, p in ((15, 8), (5, 16))]


@pytest.mark.parametrize("write, cache", [(p2.write_xy_loops, "_XY_SHEETS"),
                                          (p2.write_tension_chart, "_STRIP_SHEETS")],
                         ids=["xy sheet", "strip chart"])
def test_reused_xy_sheet_draws_the_pixels_of_a_new_one(runs, tmp_path, monkeypatch, write, cache):
    monkeypatch.setattr(p2, cache, {})
    first, other = runs
    write(first, tmp_path / "new.png")
    write(other, tmp_path / "other.png", reuse=True)
    assert len(getattr(p2, cache)) == 1       # one layout, built by the first reuse
    write(first, tmp_path / "reused.png", reuse=True)
    assert len(getattr(p2, cache)) == 1
    new, reused = (mpimg.imread(tmp_path / f"{n}.png") for n in ("new", "reused"))
    assert new.shape == reused.shape
    assert np.array_equal(new, reused)
    assert not np.array_equal(new, mpimg.imread(tmp_path / "other.png"))


def test_study_case_reuses_its_sheet(runs, tmp_path, monkeypatch):
    monkeypatch.setattr(p2, "_XY_SHEETS", {})
    for k, mr in enumerate(runs):
        p2.write_outputs(mr, tmp_path / f"run{k}", reuse=True)
        assert (tmp_path / f"run{k}" / "xy.png").stat().st_size > 10000
    assert len(p2._XY_SHEETS) == 1


def test_stamp_drawn_with_the_plot_is_the_stamp_on_the_written_plot(runs, tmp_path):
    """A slack run's plots are stamped as they are drawn (one rendering): the same pixels as
    the written plot stamped afterwards (``stamp_slack``), and the reused sheet keeps no
    stamp."""
    text = "SLACK ROPE: segment 4; the perturbation result is not valid there"
    mr = runs[0]
    for name, write in (("xy", p2.write_xy_loops), ("strip", p2.write_tension_chart)):
        write(mr, tmp_path / f"{name}_after.png")
        p2.stamp_slack(tmp_path / f"{name}_after.png", text)
        write(mr, tmp_path / f"{name}_with.png", reuse=True, stamp=text)
        write(mr, tmp_path / f"{name}_plain.png", reuse=True)
        after, with_, plain = (mpimg.imread(tmp_path / f"{name}_{k}.png")
                               for k in ("after", "with", "plain"))
        assert np.array_equal(after, with_)
        assert not np.array_equal(with_, plain)
        write(mr, tmp_path / f"{name}_new.png")
        assert np.array_equal(plain, mpimg.imread(tmp_path / f"{name}_new.png"))
