"""The recorders' Agg canvas (analogsim/recorders/agg.py) caches text layouts and font
height metrics: a figure drawn with it has the pixels of matplotlib's own Agg canvas, drawn
once or redrawn after its texts and limits changed."""
import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from analogsim.recorders import agg


def _figure(shift):
    fig = Figure(figsize=(5, 3), dpi=100, facecolor="white")
    ax = fig.add_subplot(1, 1, 1)
    ax.plot([0, 1, 2], [shift, 2 + shift, 1], label="trace, \u2192 downstream")
    ax.set_title(f"H {15 + shift:g} ft, mean 12,345 lb", fontsize=9, loc="left")
    ax.set_xlabel("y' downstream (ft) \u2192", fontsize=8)
    ax.set_ylabel("T1 (lb)\nrotated, two lines", fontsize=8)
    ax.text(0.5, 0.5, r"$x_1^2$ mathtext", transform=ax.transAxes)
    ax.legend(fontsize=6, loc="upper right")
    fig.suptitle("Case A: node loops", fontweight="bold")
    return fig, ax


def _pixels(fig, canvas):
    canvas(fig)
    fig.canvas.draw()
    return np.asarray(fig.canvas.buffer_rgba()).copy()


def test_text_cache_canvas_draws_matplotlibs_pixels():
    assert agg.canvas_class() is agg.TextCacheCanvas     # the hooks of this matplotlib
    for shift in (0.0, 0.37):
        plain = _pixels(_figure(shift)[0], FigureCanvasAgg)
        cached = _pixels(_figure(shift)[0], agg.TextCacheCanvas)
        assert np.array_equal(plain, cached)


def test_redrawn_with_new_texts_and_limits_same_pixels():
    fig, ax = _figure(0.0)
    agg.TextCacheCanvas(fig)
    fig.canvas.draw()                                    # fills the caches
    ax.set_title("H 50 ft, mean 99,001 lb", fontsize=9, loc="left")
    ax.set_ylim(-3.3, 7.1)
    fig.canvas.draw()
    again = np.asarray(fig.canvas.buffer_rgba()).copy()
    fresh, fax = _figure(0.0)
    fax.set_title("H 50 ft, mean 99,001 lb", fontsize=9, loc="left")
    fax.set_ylim(-3.3, 7.1)
    assert np.array_equal(again, _pixels(fresh, FigureCanvasAgg))
    assert fig.canvas.get_renderer()._layouts            # the layouts were kept


def test_png_writer_same_pixels_as_pillows(tmp_path):
    """``PngCanvas`` (the recorders' PNG writer, agg.png_bytes) writes the pixels, the
    metadata and the dpi that matplotlib's Agg canvas writes through Pillow."""
    from PIL import Image
    paths = {}
    for name, canvas in (("plain", FigureCanvasAgg), ("ours", agg.PngCanvas),
                         ("cached", agg.TextCacheCanvas)):
        fig = _figure(0.37)[0]
        canvas(fig)
        paths[name] = tmp_path / f"{name}.png"
        fig.savefig(paths[name], format="png", pil_kwargs={"compress_level": 1})
    images = {name: Image.open(p) for name, p in paths.items()}
    ref = images.pop("plain")
    for im in images.values():
        assert (im.mode, im.size, im.info) == (ref.mode, ref.size, ref.info)
        assert np.array_equal(np.asarray(im), np.asarray(ref))


def test_png_bytes_round_trip():
    from io import BytesIO

    from PIL import Image
    rgba = np.random.default_rng(7).integers(0, 256, (5, 3, 4), dtype=np.uint8)
    data = agg.png_bytes(rgba, 72, [("Title", "noise")], level=1)
    im = Image.open(BytesIO(data))
    assert im.info["Title"] == "noise" and round(im.info["dpi"][0]) == 72
    assert np.array_equal(np.asarray(im), rgba)
