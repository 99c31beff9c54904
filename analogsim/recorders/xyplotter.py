"""The 11 x 17-inch X-Y plotter (TR65-79: "plotted successively by an 11 by 17-inch x-y
plotter"), one panel per pen pair on one landscape sheet.

Each panel's axes are in volts, -100 V to +100 V (the reference) unless the pen sets
``full_scale`` (or ``x_full_scale`` / ``y_full_scale``: a number of volts, or ``auto`` to fit
the trace), with the problem units of ``x_scale`` / ``y_scale`` as secondary axes (top and
right). The pen lifts between rep-op cycles. The start of the trace is a small open square.

Phase marks: the report's loops carry "two phase marks ... when the input ellipse was at its
maximum at the top or its minimum at the bottom", marked 0 and 180 degrees. Here a phase mark
is a dot on the trace at a given time, given per pen (``phase_marks:`` in the pen entry) or for
every pen (``write_xy(..., phase_marks=...)``), as

* a list of machine times ``[1.5, 4.6]``;
* ``{"times": [...], "label": "0 deg", "time": "machine" | "problem"}``;
* ``{"period": T, "phases": [0, 180], "t0": 0.0, "time": "machine" | "problem"}``: a mark at
  ``t0 + T * (k + phase/360)`` for every whole ``k`` within the record, each phase in its own
  style (first phase filled dots, second open dots, ...);
* a list of such dicts.
"""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from . import beta_of, cycle_breaks, save_figure, v_ref_of, xy_specs

SHEET_IN = (17.0, 11.0)  # landscape
PEN = "#1b3f8f"
MARK_STYLES = [
    {"marker": "o", "color": "#c0392b", "mfc": "#c0392b"},
    {"marker": "o", "color": "#c0392b", "mfc": "white"},
    {"marker": "s", "color": "#16803c", "mfc": "#16803c"},
    {"marker": "D", "color": "#7d3c98", "mfc": "white"},
]


def _grid_shape(n):
    if n <= 1:
        return 1, 1
    if n == 2:
        return 1, 2
    cols = math.ceil(math.sqrt(n * 17.0 / 11.0))
    rows = math.ceil(n / cols)
    while (rows - 1) * cols >= n:
        rows -= 1
    return rows, cols


def phase_mark_times(spec, result):
    """``[(label, [machine times])]`` for a phase-mark spec (see the module doc)."""
    if spec is None:
        return []
    t = np.asarray(result.t, dtype=float)
    beta = beta_of(result)
    tmin, tmax = (float(t[0]), float(t[-1])) if len(t) else (0.0, 0.0)
    if isinstance(spec, dict):
        spec = [spec]
    spec = list(spec)
    if spec and all(isinstance(s, (int, float)) for s in spec):
        return [("", [float(s) for s in spec])]
    out = []
    for s in spec:
        if isinstance(s, (int, float)):
            out.append(("", [float(s)]))
            continue
        mul = beta if str(s.get("time", "machine")).lower() == "problem" else 1.0
        if "times" in s:
            out.append((str(s.get("label", "")), [float(x) * mul for x in s["times"]]))
            continue
        period = float(s["period"]) * mul
        if period <= 0:
            raise ValueError("phase_marks: period must be positive")
        t0 = float(s.get("t0", 0.0)) * mul
        for ph in s.get("phases", [0.0]):
            off = t0 + period * float(ph) / 360.0
            k0 = math.ceil((tmin - off) / period - 1e-9)
            k1 = math.floor((tmax - off) / period + 1e-9)
            times = [off + k * period for k in range(k0, k1 + 1)]
            out.append((f"{float(ph):g}\N{DEGREE SIGN}", times))
    return out


def _segments(result):
    """Sample index ranges of the separate pen strokes (rep-op cycles)."""
    n = len(result.t)
    cuts = [0, *cycle_breaks(result).tolist(), n]
    return [(a, b) for a, b in zip(cuts[:-1], cuts[1:]) if b > a]


def _interp_at(result, x, y, times):
    t = np.asarray(result.t, dtype=float)
    px, py = [], []
    for tm in times:
        for a, b in _segments(result):
            if t[a] - 1e-12 <= tm <= t[b - 1] + 1e-12:
                px.append(float(np.interp(tm, t[a:b], x[a:b])))
                py.append(float(np.interp(tm, t[a:b], y[a:b])))
    return px, py


def _limits(fs, values, v_ref):
    if isinstance(fs, str) and fs.lower() == "auto":
        lo, hi = float(np.nanmin(values)), float(np.nanmax(values))
        pad = 0.06 * max(hi - lo, 1e-6 * v_ref)
        return lo - pad, hi + pad
    fs = float(fs) if fs else v_ref
    return -fs, fs


def write_xy(result, path, *, phase_marks=None, dpi=100):
    """Write the X-Y plot of every pen pair as one 17 x 11-inch sheet at ``path`` (PNG, or
    SVG/PDF by suffix). ``phase_marks`` applies to every pen without its own. Returns the path."""
    from matplotlib.figure import Figure

    pens = xy_specs(result)
    v_ref = v_ref_of(result)
    patch = getattr(result, "patch", None)
    ptitle = getattr(patch, "title", None) if patch is not None else None
    rows, cols = _grid_shape(max(len(pens), 1))
    fig = Figure(figsize=SHEET_IN, facecolor="white")
    fig.suptitle(f"{ptitle or 'X-Y plotter'}", fontsize=11, fontweight="bold", y=0.985)
    gs = fig.add_gridspec(rows, cols, left=0.06, right=0.94, bottom=0.06, top=0.90,
                          wspace=0.45, hspace=0.55)
    if not pens:
        ax = fig.add_subplot(gs[0, 0])
        ax.text(0.5, 0.5, "no pen pairs in the patch's recorders", ha="center", va="center",
                transform=ax.transAxes)
        ax.set_axis_off()
    for k, (pen, xc, yc) in enumerate(pens):
        ax = fig.add_subplot(gs[k // cols, k % cols])
        x = np.asarray(result.signals[xc.ref], dtype=float)
        y = np.asarray(result.signals[yc.ref], dtype=float)
        xs, ys = x.copy(), y.copy()
        breaks = cycle_breaks(result)
        if len(breaks):
            xs, ys = np.insert(xs, breaks, np.nan), np.insert(ys, breaks, np.nan)
        ax.set_xlim(*_limits(xc.full_scale or pen.get("x_full_scale") or pen.get("full_scale"),
                             x, v_ref))
        ax.set_ylim(*_limits(yc.full_scale or pen.get("y_full_scale") or pen.get("full_scale"),
                             y, v_ref))
        ax.set_box_aspect(1.0)  # square panels; equal scales when both are full scale
        ax.grid(True, color="#dddddd", lw=0.5)
        ax.axhline(0, color="#aaaaaa", lw=0.6)
        ax.axvline(0, color="#aaaaaa", lw=0.6)
        ax.plot(xs, ys, color=PEN, lw=0.8)
        if len(x):
            ax.plot([x[0]], [y[0]], marker="s", ms=4, mfc="white", mec=PEN, ls="none")
        ax.tick_params(labelsize=7)
        ax.set_xlabel(f"{xc.ref} (V)", fontsize=8)
        ax.set_ylabel(f"{yc.ref} (V)", fontsize=8)
        ax.set_title(pen.get("label") or f"{yc.signal} against {xc.signal}", fontsize=9)
        if xc.scale:
            sx = ax.secondary_xaxis("top", functions=(lambda v, s=xc.scale: v * s,
                                                      lambda p, s=xc.scale: p / s))
            sx.tick_params(labelsize=7)
            sx.set_xlabel(f"{xc.name} ({xc.unit})" if xc.unit else xc.name, fontsize=8)
        if yc.scale:
            sy = ax.secondary_yaxis("right", functions=(lambda v, s=yc.scale: v * s,
                                                        lambda p, s=yc.scale: p / s))
            sy.tick_params(labelsize=7)
            sy.set_ylabel(f"{yc.name} ({yc.unit})" if yc.unit else yc.name, fontsize=8)
        own = pen.get("phase_marks")
        marks = phase_mark_times(own if own is not None else phase_marks, result)
        handles = []
        for j, (label, times) in enumerate(marks):
            px, py = _interp_at(result, x, y, times)
            st = MARK_STYLES[j % len(MARK_STYLES)]
            h, = ax.plot(px, py, ls="none", marker=st["marker"], ms=5, mec=st["color"],
                         mfc=st["mfc"], zorder=4, label=label or "phase mark")
            handles.append(h)
        if handles:
            ax.legend(handles=handles, fontsize=7, loc="upper right", framealpha=0.8)
    return save_figure(fig, Path(path), dpi=dpi)
