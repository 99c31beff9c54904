"""The Agg canvas the recorders draw with: matplotlib's, with the per-string text work cached.

A study redraws the same figure (its plots' sheets are reused, ``mooring/phase2.py``) with
the same tick labels, titles and legends over and over. Matplotlib's Agg renderer lays every
string out again at each draw (the font looked up by its properties, the glyphs placed with
kerning: ``FT2Font._layout``), and every Text reads its font's line metrics from the font's
tables again. :class:`TextCacheRenderer` keeps both per renderer (one renderer per reused
figure's canvas): the layout of a string in a font and the font's height metrics are pure
functions of the string, the font properties and the dpi, so the cached values are the ones
matplotlib computes and the pixels are the same (``tests/recorders/test_agg.py``). The glyph
bitmaps of unrotated antialiased text are kept too, by glyph and sub-pixel position (1/64 px):
FreeType renders a glyph moved by whole pixels as the same bitmap, moved; rotated, slanted or
unantialiased text is rendered as matplotlib renders it.

Both canvases write a PNG with :func:`png_bytes` (the same pixels as Pillow's encoder, in
half its time: one filter for every row instead of Pillow's choice of five per row).

Where this matplotlib's renderer lacks the hooks used here (``_layout``, ``_prepare_font``,
``_draw_text_glyphs_and_boxes``), :func:`canvas_class` gives :class:`PngCanvas`, matplotlib's
``FigureCanvasAgg`` with that PNG writer.
"""
from __future__ import annotations

import functools
import struct
import zlib

import numpy as np
from matplotlib.backends import backend_agg
from matplotlib.backends.backend_agg import FigureCanvasAgg, RendererAgg
from matplotlib.ft2font import RenderMode


#: FreeType's identity transform (16.16 fixed point)
_UNIT = np.array([[0x10000, 0], [0, 0x10000]])


class TextCacheRenderer(RendererAgg):
    """``RendererAgg`` with the layout of each (string, font) and each font's height metrics
    kept across draws."""

    def __init__(self, width, height, dpi):
        super().__init__(width, height, dpi)
        self._layouts = {}
        self._heights = {}
        self._glyphs = {}

    def draw_text(self, gc, x, y, s, prop, angle, ismath=False, mtext=None):
        if ismath:
            return super().draw_text(gc, x, y, s, prop, angle, ismath, mtext)
        features = mtext.get_fontfeatures() if mtext is not None else None
        language = mtext.get_language() if mtext is not None else None
        flags = backend_agg.get_hinting_flag()
        key = (s, prop.copy(), self.dpi, flags,
               None if features is None else tuple(features), language)
        glyphs = self._layouts.get(key)
        if glyphs is None:
            font = self._prepare_font(prop)
            glyphs = self._layouts[key] = [
                (item.ft_object, item.glyph_index, item.x, item.y)
                for item in font._layout(s, flags=flags, features=features, language=language)]
        size = prop.get_size_in_points()
        self._draw_text_glyphs_and_boxes(
            gc, x, y, angle, ((ft, size, g, 0, 1, gx, gy) for ft, g, gx, gy in glyphs), [])

    def _draw_text_glyphs_and_boxes(self, gc, x, y, angle, glyphs, boxes):
        if boxes or angle or not gc.get_antialiased():
            return super()._draw_text_glyphs_and_boxes(gc, x, y, angle, glyphs, boxes)
        # an unrotated glyph at a pen position (26.6 fixed point) renders as the same glyph
        # at the position's sub-pixel part, moved by whole pixels
        flags = backend_agg.get_hinting_flag()
        height = self.height
        for font, size, glyph_index, slant, extend, dx, dy in glyphs:
            if slant or extend != 1:
                super()._draw_text_glyphs_and_boxes(
                    gc, x, y, angle, [(font, size, glyph_index, slant, extend, dx, dy)], boxes)
                continue
            px, py = round(0x40 * (x + dx)), round(0x40 * (height - y + dy))
            key = (font, size, glyph_index, px & 63, py & 63, flags)
            got = self._glyphs.get(key)
            if got is None:
                font.set_size(size, self.dpi)
                font._set_transform(_UNIT, [px & 63, py & 63])
                bitmap = font._render_glyph(glyph_index, flags, RenderMode.NORMAL)
                got = self._glyphs[key] = (np.array(bitmap.buffer), bitmap.left, bitmap.top)
            buffer, left, top = got
            self._renderer.draw_text_image(
                buffer, left + (px >> 6), int(height) - (top + (py >> 6)) + buffer.shape[0], 0, gc)

    def _get_font_height_metrics(self, prop):
        """(min ascent, min descent, line gap) of ``prop``'s font at this dpi, from its OS/2 or
        hhea table, as ``Text._get_layout`` reads them; (None, None, None) when neither table
        is there (matplotlib then measures "lp")."""
        key = (prop.copy(), self.dpi)
        got = self._heights.get(key)
        if got is None:
            got = self._heights[key] = _font_height_metrics(prop, self.dpi)
        return got


def _font_height_metrics(prop, dpi):
    from matplotlib.font_manager import fontManager, get_font
    font = get_font(fontManager._find_fonts_by_props(prop))
    for table_name, linegap_key, ascent_key, descent_key in (
            ('OS/2', 'sTypoLineGap', 'sTypoAscender', 'sTypoDescender'),
            ('hhea', 'lineGap', 'ascent', 'descent')):
        table = font.get_sfnt_table(table_name)
        if table is None:
            continue
        fontsize = prop.get_size_in_points()
        units_per_em = font.get_sfnt_table('head')['unitsPerEm']
        scale = 1 / units_per_em * fontsize * dpi / 72
        return (table[ascent_key] * scale, -table[descent_key] * scale,
                table[linegap_key] * scale)
    return None, None, None


def _chunk(kind, data):
    return struct.pack(">I", len(data)) + kind + data + \
        struct.pack(">I", zlib.crc32(data, zlib.crc32(kind)))


def png_bytes(rgba, dpi, text=(), level=6):
    """An 8-bit RGBA image (rows top first, ``(height, width, 4)``) as PNG bytes: the
    ``text`` items (key, value) as tEXt chunks, ``dpi`` as the pixel size (pHYs), the rows
    filtered "Up" (PNG filter 2: each byte less the byte above it, which makes the blank
    paper and the straight lines of a plot runs of zeros) and deflated at zlib ``level``."""
    rgba = np.asarray(rgba, dtype=np.uint8)
    h, w = rgba.shape[:2]
    rows = rgba.reshape(h, w * 4)
    filtered = np.empty((h, w * 4 + 1), dtype=np.uint8)
    filtered[:, 0] = 2
    filtered[:1, 1:] = rows[:1]
    np.subtract(rows[1:], rows[:-1], out=filtered[1:, 1:])
    ppm = int(dpi / 0.0254 + 0.5)        # as Pillow writes the dpi matplotlib gives it
    return b"".join([
        b"\x89PNG\r\n\x1a\n",
        _chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, 8, 6, 0, 0, 0)),
        *(_chunk(b"tEXt", key.encode("latin-1") + b"\0" + value.encode("latin-1"))
          for key, value in text),
        _chunk(b"pHYs", struct.pack(">IIB", ppm, ppm, 1)),
        _chunk(b"IDAT", zlib.compress(filtered, level)),
        _chunk(b"IEND", b"")])


class PngCanvas(FigureCanvasAgg):
    """``FigureCanvasAgg`` writing its PNGs with :func:`png_bytes` (matplotlib's metadata,
    ``pil_kwargs`` of at most a ``compress_level``; anything else as matplotlib writes it)."""

    def print_png(self, filename_or_obj, *, metadata=None, pil_kwargs=None, **_ignored):
        # _ignored: what print_figure passes a third party's writer and applies itself (dpi,
        # facecolor, edgecolor, orientation, bbox_inches_restore), as matplotlib's drops it
        import matplotlib
        from matplotlib import cbook
        extra = dict(pil_kwargs or {})
        level = extra.pop("compress_level", 6)
        text = {"Software": f"Matplotlib version{matplotlib.__version__}, "
                            "https://matplotlib.org/", **(metadata or {})}
        text = {k: v for k, v in text.items() if v is not None}
        if extra or not all(isinstance(v, str) and k.isascii() and v.isascii()
                            for k, v in text.items()):
            return super().print_png(filename_or_obj, metadata=metadata, pil_kwargs=pil_kwargs)
        FigureCanvasAgg.draw(self)
        data = png_bytes(self.buffer_rgba(), self.figure.dpi, text.items(), level)
        with cbook.open_file_cm(filename_or_obj, "wb") as fh:
            fh.write(data)


class TextCacheCanvas(PngCanvas):
    """:class:`PngCanvas` drawing with a :class:`TextCacheRenderer` (one per size and dpi,
    kept as matplotlib keeps its renderer)."""

    def get_renderer(self):
        w, h = self.get_width_height(physical=True)
        key = w, h, self.figure.dpi
        if self._lastKey != key:
            self.renderer = TextCacheRenderer(w, h, self.figure.dpi)
            self._lastKey = key
        return self.renderer


@functools.cache
def canvas_class():
    """:class:`TextCacheCanvas` where this matplotlib has the renderer's hooks it relies on,
    else :class:`PngCanvas`."""
    import inspect
    from matplotlib import text
    hooks = all(hasattr(RendererAgg, name) for name in
                ("_prepare_font", "_draw_text_glyphs_and_boxes", "get_text_width_height_descent"))
    try:
        layout = hasattr(backend_agg, "get_hinting_flag") and \
            "_layout" in inspect.getsource(RendererAgg.draw_text)
        heights = "_get_font_height_metrics" in inspect.getsource(text.Text._get_layout)
    except (OSError, TypeError):          # matplotlib installed without its sources
        return PngCanvas
    return TextCacheCanvas if hooks and layout and heights else PngCanvas
