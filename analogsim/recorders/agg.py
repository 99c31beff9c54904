"""The Agg canvas the recorders draw with: matplotlib's, with the per-string text work cached.

A study redraws the same figure (its plots' sheets are reused, ``mooring/phase2.py``) with
the same tick labels, titles and legends over and over. Matplotlib's Agg renderer lays every
string out again at each draw (the font looked up by its properties, the glyphs placed with
kerning: ``FT2Font._layout``), and every Text reads its font's line metrics from the font's
tables again. :class:`TextCacheRenderer` keeps both per renderer (one renderer per reused
figure's canvas): the layout of a string in a font and the font's height metrics are pure
functions of the string, the font properties and the dpi, so the cached values are the ones
matplotlib computes and the pixels are the same (``tests/recorders/test_agg.py``). Glyphs are
still rendered at each draw (their sub-pixel positions change with the ticks).

Where this matplotlib's renderer lacks the hooks used here (``_layout``, ``_prepare_font``,
``_draw_text_glyphs_and_boxes``), :func:`canvas_class` gives the plain ``FigureCanvasAgg``.
"""
from __future__ import annotations

import functools

from matplotlib.backends import backend_agg
from matplotlib.backends.backend_agg import FigureCanvasAgg, RendererAgg


class TextCacheRenderer(RendererAgg):
    """``RendererAgg`` with the layout of each (string, font) and each font's height metrics
    kept across draws."""

    def __init__(self, width, height, dpi):
        super().__init__(width, height, dpi)
        self._layouts = {}
        self._heights = {}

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


class TextCacheCanvas(FigureCanvasAgg):
    """``FigureCanvasAgg`` drawing with a :class:`TextCacheRenderer` (one per size and dpi,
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
    else ``FigureCanvasAgg``."""
    import inspect
    from matplotlib import text
    hooks = all(hasattr(RendererAgg, name) for name in
                ("_prepare_font", "_draw_text_glyphs_and_boxes", "get_text_width_height_descent"))
    layout = hasattr(backend_agg, "get_hinting_flag") and \
        "_layout" in inspect.getsource(RendererAgg.draw_text)
    heights = "_get_font_height_metrics" in inspect.getsource(text.Text._get_layout)
    return TextCacheCanvas if hooks and layout and heights else FigureCanvasAgg
