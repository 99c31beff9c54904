"""The eight-channel direct-writing oscillograph (the report's Brush recorders).

TR65-79: "read out on two eight-channel oscillographs, each channel 20 millimeters in width,
full-scale". Each channel is drawn as its own horizontal strip exactly 20 mm high on chart
paper with a 1-mm grid; the pen's full-scale swing (the edges of the strip) is the reference,
+-100 V, unless the channel sets ``full_scale`` (volts; the report turned the gain down when
an offset was too large). Overloaded channels are tagged ``OVERLOAD``.

Left of each strip: the channel number and signal (``CH1 I01.out``), its label and its scale
(``100 V = 1 m``). The time axis is in machine seconds below the last strip and in problem time
above the first. Rep-op cycles are marked by thin vertical lines.

Several charts (a list under ``stripchart:``, or more than eight channels) are stacked in one
figure, one oscillograph under the other, each with its title and time axes: one PNG per call.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

from . import (beta_of, cycle_breaks, save_figure, stripchart_specs, time_unit, v_ref_of)

MM = 1.0 / 25.4  # inches per millimetre
CHANNEL_MM = 20.0  # full-scale width of one channel
GAP_MM = 3.0  # between channels
CHART_MM = 230.0  # length of paper shown
LEFT_MM = 38.0  # channel labels
RIGHT_MM = 14.0  # tick labels
TOP_MM = 17.0  # title and problem-time axis
BOTTOM_MM = 14.0  # machine-time axis
PAPER = "#fbfaf3"
GRID_MINOR = "#e7d9c6"
GRID_MAJOR = "#c9ab8a"
INK = "#1b3f8f"


def _chart_height_mm(n):
    return TOP_MM + BOTTOM_MM + max(n, 1) * CHANNEL_MM + max(n - 1, 0) * GAP_MM


def _full_scale(ch, result, v_ref):
    fs = ch.full_scale if ch is not None else None
    if fs == "auto":
        peak = float(np.nanmax(np.abs(result.signals[ch.ref]))) if len(result.t) else 0.0
        return 1.1 * peak if peak > 0 else v_ref
    return float(fs) if fs else v_ref


def write_stripchart(result, path, *, dpi=150):
    """Write the strip chart(s) of ``result`` as one PNG (or SVG/PDF by suffix) at ``path``.

    Returns the path. The figure is ``CHART_MM`` of paper wide and 20 mm per channel high."""
    from matplotlib.figure import Figure

    charts = stripchart_specs(result)
    v_ref = v_ref_of(result)
    beta = beta_of(result)
    unit = time_unit(result)
    t = np.asarray(result.t, dtype=float)
    over = {o.signal: o for o in (getattr(result, "overloads", None) or [])}
    breaks = cycle_breaks(result)
    patch = getattr(result, "patch", None)
    ptitle = getattr(patch, "title", None) if patch is not None else None

    heights = [_chart_height_mm(len(ch)) for _, ch in charts]
    width_mm = LEFT_MM + CHART_MM + RIGHT_MM
    total_mm = sum(heights)
    fig = Figure(figsize=(width_mm * MM, total_mm * MM), facecolor="white")
    t0, t1 = (float(t[0]), float(t[-1])) if len(t) else (0.0, 1.0)
    if t1 <= t0:
        t1 = t0 + 1.0

    y_top = total_mm
    for k, (title, chans) in enumerate(charts):
        h = heights[k]
        base = y_top - h  # bottom of this chart, mm from figure bottom
        head = title or (ptitle if k == 0 else None) or "Strip chart"
        if len(charts) > 1 and not title:
            head = f"{head} - recorder {k + 1}"
        fig.text(LEFT_MM / width_mm, (y_top - 4.0) / total_mm, head, ha="left", va="center",
                 fontsize=9, fontweight="bold")
        axes = []
        for i, ch in enumerate(chans or [None]):
            top = y_top - TOP_MM - i * (CHANNEL_MM + GAP_MM)
            rect = (LEFT_MM / width_mm, (top - CHANNEL_MM) / total_mm, CHART_MM / width_mm,
                    CHANNEL_MM / total_mm)
            ax = fig.add_axes(rect, sharex=axes[0] if axes else None)
            axes.append(ax)
            fs = _full_scale(ch, result, v_ref)
            ax.set_facecolor(PAPER)
            ax.set_xlim(t0, t1)
            ax.set_ylim(-fs, fs)
            # chart paper: 1 mm minor lines (10 per half channel), centre line and edges major
            ax.set_yticks(np.linspace(-fs, fs, 21), minor=True)
            ax.set_yticks([-fs, 0.0, fs])
            ax.set_yticklabels([f"{-fs:+g}", "0", f"{fs:+g}"], fontsize=5)
            ax.yaxis.tick_right()
            ax.grid(True, which="minor", axis="y", color=GRID_MINOR, lw=0.3)
            ax.grid(True, which="major", axis="both", color=GRID_MAJOR, lw=0.5)
            ax.tick_params(axis="y", which="both", length=1.5, pad=1)
            ax.tick_params(axis="x", labelsize=6, length=2)
            for spine in ax.spines.values():
                spine.set_color(GRID_MAJOR)
            if i < len(chans) - 1:
                ax.tick_params(axis="x", labelbottom=False)
            for b in breaks:
                ax.axvline(t[b], color="#888888", lw=0.4, ls=":")
            if ch is None:
                ax.text(0.5, 0.5, "no channels", transform=ax.transAxes, ha="center",
                        va="center", fontsize=7, color="#777777")
                continue
            y = np.asarray(result.signals[ch.ref], dtype=float)
            yy = np.clip(y, -fs, fs)  # the pen stops at the edge of its channel
            if len(breaks):
                yy = np.insert(yy, breaks, np.nan)
                tt = np.insert(t, breaks, np.nan)
            else:
                tt = t
            ax.plot(tt, yy, color=INK, lw=0.6, zorder=3, clip_on=False)
            x_lab = -2.5 / CHART_MM
            ax.text(x_lab, 0.80, f"CH{i + 1}  {ch.ref}", transform=ax.transAxes,
                    ha="right", va="center", fontsize=6.5, fontweight="bold")
            if ch.label:
                ax.text(x_lab, 0.50, ch.label, transform=ax.transAxes, ha="right",
                        va="center", fontsize=6.5)
            ax.text(x_lab, 0.20, ch.scale_text(fs), transform=ax.transAxes,
                    ha="right", va="center", fontsize=6, color="#444444")
            if ch.ref in over:
                o = over[ch.ref]
                ax.text(0.995, 0.92, f"OVERLOAD at {o.first_time:.4g} s", transform=ax.transAxes,
                        ha="right", va="top", fontsize=5.5, color="#c0392b", fontweight="bold")
        axes[-1].set_xlabel("machine time (s)", fontsize=7, labelpad=1)
        top_ax = axes[0].secondary_xaxis("top", functions=(lambda x: x / beta,
                                                           lambda x: x * beta))
        top_ax.tick_params(labelsize=6, length=2)
        top_ax.set_xlabel(f"problem time ({unit})", fontsize=7, labelpad=1)
        y_top = base
    return save_figure(fig, Path(path), dpi=dpi)
