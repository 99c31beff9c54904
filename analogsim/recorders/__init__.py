"""The machine's recording equipment, fed from a run's :class:`~analogsim.engine.Result`.

* ``stripchart``: the eight-channel direct-writing oscillograph (Brush), 20-mm channels;
* ``xyplotter``: the 11 x 17-inch X-Y plotter, one panel per pen pair, with phase marks;
* ``printout``: the digital voltmeter read out on the electric typewriter
  (``0.2765/2E3`` = 0.2765 x 2 x 10^3);
* ``traces``: every recorded channel as ``traces.csv`` (volts and problem units).

What each recorder shows comes from the patch's ``recorders:`` section (``patch.recorders``)::

    stripchart: {title: ..., channels: [{signal: I01, label: x, scale: 0.01, unit: m}]}
                # or a list of such charts; each at most 8 channels
    xy: [{x: I01, y: I02, label: ..., x_scale: ..., y_scale: ..., x_unit: ..., y_unit: ...}]
    printout: {signals: [I01, I02], at: [end, 10.0]}

``scale`` is problem units per volt: the problem value is ``volts * scale``.

Every writer writes its file through :func:`analogsim.output.atomic_write`: whole or not at
all, a symlink followed, a FIFO or a device written to, never replaced.

This module holds what the recorders share (channel lists, the atomic write); the writers are
imported lazily so that ``import analogsim.recorders`` does not load matplotlib.
"""
from __future__ import annotations

import re
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..output import atomic_write

#: File names ``write_all`` uses in a run's output folder.
FILE_NAMES = {
    "traces": "traces.csv",
    "stripchart": "stripchart.png",
    "xy": "xy.png",
    "printout": "printout.txt",
}

#: Channels on one oscillograph (the report's recorders had eight).
STRIPCHART_CHANNELS = 8
#: With no stripchart recorder: chart the first limited outputs on two oscillographs.
DEFAULT_CHART_CHANNELS = 16


@dataclass
class Channel:
    """One recorded signal: what the patch wrote and what it resolves to."""

    signal: str  # as written in the patch ("I01" or "I01.out")
    ref: str  # the recorded signal it names ("I01.out")
    label: str | None = None
    scale: float | None = None  # problem units per volt
    unit: str | None = None
    full_scale: float | str | None = None  # volts at the chart's edge (None: the reference;
    #                                        "auto": fit the trace)

    @property
    def name(self):
        """The label if there is one, else the signal as written."""
        return self.label or self.signal

    def problem(self, volts):
        """Volts to problem units (``None`` when the channel has no scale)."""
        if self.scale is None:
            return None
        return np.asarray(volts, dtype=float) * self.scale

    def scale_text(self, v_ref=100.0):
        """``"100 V = 1 m"``: what a reference's worth of volts means in problem units."""
        if self.scale is None:
            return f"{v_ref:.4g} V full scale"
        unit = f" {self.unit}" if self.unit else ""
        return f"{v_ref:.4g} V = {v_ref * self.scale:.4g}{unit}"


# -- the patch's recorder section --------------------------------------------------------------
def recorder_config(result):
    """The patch's ``recorders`` mapping (empty when there is no patch or no section)."""
    patch = getattr(result, "patch", None)
    rec = getattr(patch, "recorders", None) if patch is not None else None
    return rec or {}


def _num(value):
    if value is None:
        return None
    return float(value)


def _full_scale(value):
    if value is None:
        return None
    if isinstance(value, str) and value.strip().lower() == "auto":
        return "auto"
    return float(value)


def make_channel(result, spec, *, label=None, scale=None, unit=None):
    """A Channel from a recorder entry: a signal name or a ``{signal, label, scale, unit}``."""
    if isinstance(spec, str):
        spec = {"signal": spec}
    spec = dict(spec)
    signal = str(spec["signal"])
    return Channel(signal=signal, ref=result.ref(signal),
                   label=spec.get("label", label),
                   scale=_num(spec.get("scale", scale)),
                   unit=spec.get("unit", unit),
                   full_scale=_full_scale(spec.get("full_scale")))


def natural_key(text):
    """Sort "A2" before "A10"."""
    return [int(p) if p.isdigit() else p for p in re.split(r"(\d+)", str(text))]


def default_refs(result):
    """Every limited amplifier output (what is recorded when a patch names no recorders)."""
    refs = [r for r in (getattr(result, "peaks", None) or {}) if r in result.signals]
    if not refs:
        patch = getattr(result, "patch", None)
        for name, comp in (getattr(patch, "components", None) or {}).items():
            for port in (getattr(comp, "limits", None) or {}):
                ref = f"{name}.{port}"
                if ref in result.signals:
                    refs.append(ref)
    if not refs:
        refs = list(result.signals)
    return sorted(dict.fromkeys(refs), key=natural_key)


def stripchart_specs(result):
    """The strip charts to draw: ``[(title, [Channel])]``, each at most 8 channels.

    A chart given more than eight channels is split over several oscillographs (as the report
    used two). With no ``stripchart`` recorder, the first 16 limited amplifier outputs (in name
    order) are charted.
    """
    cfg = recorder_config(result).get("stripchart")
    charts = []
    if cfg:
        for i, chart in enumerate(cfg if isinstance(cfg, list) else [cfg]):
            chans = [make_channel(result, c) for c in chart.get("channels", [])]
            charts.append((chart.get("title"), chans))
    else:
        refs = default_refs(result)[:DEFAULT_CHART_CHANNELS]
        charts.append((None, [Channel(signal=r, ref=r) for r in refs]))
    out = []
    for title, chans in charts:
        groups = [chans[i:i + STRIPCHART_CHANNELS]
                  for i in range(0, len(chans), STRIPCHART_CHANNELS)] or [[]]
        for k, group in enumerate(groups):
            t = title
            if len(groups) > 1:
                t = f"{title or 'Strip chart'} ({k + 1} of {len(groups)})"
            out.append((t, group))
    return out


def xy_specs(result):
    """The X-Y pen pairs: ``[(pen dict, x Channel, y Channel)]``."""
    cfg = recorder_config(result).get("xy") or []
    if isinstance(cfg, dict):
        cfg = [cfg]
    out = []
    for pen in cfg:
        label = pen.get("label")
        x = make_channel(result, {"signal": pen["x"], "label": pen.get("x_label"),
                                  "scale": pen.get("x_scale"), "unit": pen.get("x_unit"),
                                  "full_scale": pen.get("x_full_scale", pen.get("full_scale"))})
        y = make_channel(result, {"signal": pen["y"], "label": pen.get("y_label"),
                                  "scale": pen.get("y_scale"), "unit": pen.get("y_unit"),
                                  "full_scale": pen.get("y_full_scale", pen.get("full_scale"))})
        out.append((dict(pen, label=label), x, y))
    if out and cfg_charts(result):
        # a pen without a scale takes the one its signal has on a strip chart
        known = {}
        for _, group in stripchart_specs(result):
            for ch in group:
                known.setdefault(ch.ref, ch)
        for _, x, y in out:
            for ch in (x, y):
                k = known.get(ch.ref)
                if k is not None and ch.scale is None and k.scale is not None:
                    ch.scale, ch.unit = k.scale, ch.unit or k.unit
                    ch.label = ch.label or k.label
    return out


def cfg_charts(result):
    return bool(recorder_config(result).get("stripchart"))


def printout_spec(result):
    """``([Channel], at)`` of the typewriter read-out; scales come from the other recorders
    when the print-out names a bare signal."""
    cfg = recorder_config(result).get("printout") or {}
    known = {c.ref: c for c in recorded_channels(result, include_printout=False)
             if c.scale is not None or c.label}
    chans = []
    for s in cfg.get("signals", []) or []:
        ch = make_channel(result, s)
        if isinstance(s, str) and ch.ref in known:
            k = known[ch.ref]
            ch = Channel(ch.signal, ch.ref, k.label, k.scale, k.unit, k.full_scale)
        chans.append(ch)
    return chans, list(cfg.get("at", ["end"]) or ["end"])


def recorded_channels(result, include_printout=True):
    """Every channel some recorder records, deduplicated by signal, first mention first
    (strip charts, then X-Y pens, then the print-out). With no recorders at all: every
    limited amplifier output. A later mention fills in a label or scale an earlier one lacks."""
    cfg = recorder_config(result)
    chans = []
    if cfg.get("stripchart"):
        for _, group in stripchart_specs(result):
            chans.extend(group)
    for _, x, y in xy_specs(result):
        chans.extend([x, y])
    if include_printout and cfg.get("printout"):
        chans.extend(printout_spec(result)[0])
    if not cfg or not any(cfg.get(k) for k in ("stripchart", "xy", "printout")):
        chans = [Channel(signal=r, ref=r) for r in default_refs(result)]
    merged = {}
    for ch in chans:
        if ch.ref not in merged:
            merged[ch.ref] = Channel(ch.signal, ch.ref, ch.label, ch.scale, ch.unit,
                                     ch.full_scale)
        else:
            m = merged[ch.ref]
            if m.scale is None and ch.scale is not None:
                m.scale, m.unit = ch.scale, ch.unit if ch.unit else m.unit
            if m.label is None and ch.label:
                m.label = ch.label
    return list(merged.values())


# -- time ---------------------------------------------------------------------------------------
def beta_of(result):
    """Machine seconds per problem second."""
    patch = getattr(result, "patch", None)
    beta = getattr(patch, "beta", None) if patch is not None else None
    if beta:
        return float(beta)
    t = np.asarray(result.t, dtype=float)
    tp = np.asarray(result.t_problem, dtype=float)
    ok = np.abs(tp) > 0
    if ok.any():
        return float(np.median(t[ok] / tp[ok]))
    return 1.0


def time_unit(result):
    """The problem's time unit (``s`` unless the patch says otherwise)."""
    patch = getattr(result, "patch", None)
    return str(getattr(patch, "problem_time_unit", None) or "s") if patch is not None else "s"


def v_ref_of(result):
    return float(getattr(result, "v_ref", None) or 100.0)


def cycle_breaks(result):
    """Indices where a new rep-op cycle starts (a pen lifts there)."""
    cyc = getattr(result, "cycle", None)
    if cyc is None or len(cyc) != len(result.t):
        return np.array([], dtype=int)
    cyc = np.asarray(cyc)
    return np.nonzero(cyc[1:] != cyc[:-1])[0] + 1


def n_cycles(result):
    cyc = getattr(result, "cycle", None)
    if cyc is None or len(cyc) == 0:
        return 1
    return int(len(np.unique(np.asarray(cyc))))


# -- writing files whole or not at all ----------------------------------------------------------
def save_figure(fig, path, fmt=None, dpi=None, png_level=None):
    """Render a matplotlib Figure with the Agg canvas and write it atomically.

    The canvas is ``agg.canvas_class()`` (Agg with the text layouts cached, the same pixels).
    A figure drawn again (a study's reused sheet) keeps its canvas, so its renderer, the text
    metrics matplotlib caches per renderer and the layouts are reused. ``png_level``: the zlib
    level of a PNG (0-9; None: Pillow's default, 6); a lower level writes the same pixels
    faster, in more bytes."""
    from .agg import canvas_class

    path = Path(path)
    fmt = fmt or (path.suffix.lstrip(".").lower() or "png")
    canvas = canvas_class()
    if type(fig.canvas) is not canvas:
        canvas(fig)
    extra = {"pil_kwargs": {"compress_level": int(png_level)}} \
        if png_level is not None and fmt == "png" else {}
    try:
        with atomic_write(path, binary=True) as fh:
            fig.savefig(fh, format=fmt, dpi=dpi, **extra)
    except ValueError:
        # a label matplotlib reads as mathtext and cannot parse ("x_$$"): draw every text
        # as written instead
        from matplotlib.text import Text
        for text in fig.findobj(Text):
            text.set_parse_math(False)
        with atomic_write(path, binary=True) as fh:
            fig.savefig(fh, format=fmt, dpi=dpi, **extra)
    return path


# -- everything at once -------------------------------------------------------------------------
def write_all(result, folder):
    """Write into ``folder``: traces.csv always; stripchart.png when the patch has a strip
    chart or names no recorder at all (then the default channels); xy.png when it has pen
    pairs; printout.txt when it has a print-out. Returns the paths written."""
    from .printout import write_printout
    from .stripchart import write_stripchart
    from .traces import write_traces_csv
    from .xyplotter import write_xy

    folder = Path(folder)
    cfg = recorder_config(result)
    written = [write_traces_csv(result, folder / FILE_NAMES["traces"])]
    if cfg.get("stripchart") or not any(cfg.get(k) for k in ("xy", "printout")):
        written.append(write_stripchart(result, folder / FILE_NAMES["stripchart"]))
    if cfg.get("xy"):
        written.append(write_xy(result, folder / FILE_NAMES["xy"]))
    if cfg.get("printout") or getattr(result, "printouts", None):
        written.append(write_printout(result, folder / FILE_NAMES["printout"]))
    return written


_LAZY = {
    "write_stripchart": "stripchart", "write_xy": "xyplotter", "phase_mark_times": "xyplotter",
    "format_value": "printout", "parse_value": "printout", "format_printout": "printout",
    "write_printout": "printout", "parse_printout": "printout",
    "write_traces_csv": "traces", "traces_table": "traces",
}


def __getattr__(name):
    if name in _LAZY:
        import importlib
        mod = importlib.import_module(f".{_LAZY[name]}", __name__)
        return getattr(mod, name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


__all__ = ["Channel", "atomic_write", "write_all", "recorded_channels", "stripchart_specs",
           "xy_specs", "printout_spec", *_LAZY]
