"""analogsim in a notebook: plots, DataFrames, patches from text or a dict, inline display.

* ``result.plot()``: the recorded traces against problem time (a matplotlib Figure);
* ``result.to_dataframe()``: the columns of ``traces.csv`` (``all=True``: every output) as a
  pandas DataFrame (pandas is the optional extra ``analogsim[notebook]``);
* ``analogsim.loads(text)`` / ``analogsim.loads({...})``: a patch from YAML text or a mapping;
* a patch shows itself as its block diagram (``_repr_svg_``, the overview sheet of a patch with
  template instances) with its title and inventory (``_repr_html_``); a result as its run
  summary with the traces plotted.

``docs/notebook.ipynb`` is an example, run by the tests.
"""
from __future__ import annotations

import base64
import html
import io

import numpy as np


def loads(source, set=None, file=None):  # noqa: A002  (the CLI's --set)
    """Load a patch from YAML text or from a mapping (the same keys as a patch file).

    A mapping is written out as YAML and read like a file, so it is validated the same way;
    error messages name ``file`` (default ``<text>`` / ``<dict>``)."""
    import yaml

    from .errors import PatchError
    from .patch import load_patch_text
    if isinstance(source, dict):
        try:
            text = yaml.safe_dump(source, sort_keys=False)
        except yaml.YAMLError as exc:
            raise PatchError(f"the mapping is not plain data: {exc}",
                             file=file or "<dict>") from None
        return load_patch_text(text, file=file or "<dict>", overrides=set)
    if isinstance(source, (str, bytes)):
        return load_patch_text(source, file=file or "<text>", overrides=set)
    raise PatchError(f"loads takes YAML text or a mapping, not {type(source).__name__}",
                     file=file or "<patch>")


def to_dataframe(result, all=False):  # noqa: A002
    """The run as a pandas DataFrame: the columns of ``traces.csv`` (time in machine and
    problem units, every recorded channel in volts and problem units, ``cycle`` for rep-op),
    or with ``all=True`` every output of every component in volts (``COMP.port``)."""
    try:
        import pandas as pd
    except ImportError:
        from .errors import AnalogsimError
        raise AnalogsimError("to_dataframe needs pandas: pip install 'analogsim[notebook]'") \
            from None
    if all:
        data = {"t_machine_s": np.asarray(result.t, dtype=float),
                "t_problem": np.asarray(result.t_problem, dtype=float)}
        data.update({k: np.asarray(v, dtype=float) for k, v in result.signals.items()})
        return pd.DataFrame(data)
    from .recorders.traces import traces_table
    header, cols = traces_table(result)
    return pd.DataFrame(dict(zip(header, cols)))


def plot(result, signals=None, ax=None, problem_units=True):
    """The traces against problem time on one set of axes; returns the Figure.

    ``signals``: names (``"I01"``, ``"SM1.out2"``) to plot; default the recorded channels
    (strip-chart, X-Y and print-out signals, or the amplifiers when none are named). With
    ``problem_units`` a channel with a scale is drawn in its problem units."""
    from matplotlib.figure import Figure

    from .recorders import recorded_channels, time_unit
    if ax is None:
        fig = Figure(figsize=(8, 4))
        ax = fig.add_subplot(1, 1, 1)
    else:
        fig = ax.figure
    t = np.asarray(result.t_problem, dtype=float)
    if signals is None:
        channels = [(ch.ref, ch) for ch in recorded_channels(result)]
    else:
        channels = [(result.ref(s), None) for s in signals]
    for ref, ch in channels:
        v = np.asarray(result.signals[ref], dtype=float)
        if problem_units and ch is not None and ch.scale is not None:
            ax.plot(t, ch.problem(v), label=f"{ch.name} ({ch.unit or 'problem units'})")
        else:
            ax.plot(t, v, label=f"{ch.name if ch is not None else ref} (V)")
    ax.set_xlabel(f"problem time ({time_unit(result)})")
    ax.grid(True, lw=0.3)
    if channels:
        ax.legend(fontsize=8, loc="best")
    title = getattr(result.patch, "title", "") if result.patch is not None else ""
    ax.set_title(title or "run", fontsize=10)
    return fig


def _svg_of(fig):
    import matplotlib
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    FigureCanvasAgg(fig)
    buf = io.StringIO()
    with matplotlib.rc_context({"svg.fonttype": "none"}):
        fig.savefig(buf, format="svg")
    return buf.getvalue()


def patch_figure(patch):
    """The Figure a notebook shows for a patch: its block diagram, or for a patch with
    template instances the overview sheet."""
    from . import draw
    if draw.has_sheets(patch):
        return draw.sheet_figures(patch, overview_only=True)[0][1]
    from matplotlib.figure import Figure
    lay = draw.layout_patch(patch)
    fig = Figure(figsize=(max(lay.width * draw.UNIT_IN, 3.0), max(lay.height * draw.UNIT_IN,
                                                                  2.0)))
    ax = fig.add_axes((0, 0, 1, 1))
    ax.set_xlim(0, max(lay.width, 3.0 / draw.UNIT_IN))
    ax.set_ylim(max(lay.height, 2.0 / draw.UNIT_IN), 0)
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_axis_off()
    draw._render_layout(ax, lay)
    return fig


def patch_svg(patch):
    return _svg_of(patch_figure(patch))


def patch_html(patch):
    """Title, file, inventory and the diagram, as HTML."""
    rows = "".join(f"<tr><td>{html.escape(str(r))}</td><td>{u}</td><td>"
                   f"{'-' if a is None else a}</td></tr>"
                   for r, u, a in patch.machine.inventory(patch) if u)
    return (f"<div><b>{html.escape(str(patch.title or patch.file))}</b> "
            f"<small>({html.escape(str(patch.file))}, {len(patch.components) - 1} components, "
            f"{len(patch.wires)} cords)</small>"
            f"<table><tr><th>resource</th><th>used</th><th>machine</th></tr>{rows}</table>"
            f"{patch_svg(patch)}</div>")


def result_html(result):
    """The run summary (lamps, peaks) and the traces plotted, as HTML."""
    from .cli import summary_lines
    summary = "\n".join(summary_lines(result.patch, result)) if result.patch is not None \
        else f"{len(result.t)} samples"
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    fig = plot(result)
    FigureCanvasAgg(fig)
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=80)
    png = base64.b64encode(buf.getvalue()).decode("ascii")
    return (f"<div><pre>{html.escape(summary)}</pre>"
            f"<img src='data:image/png;base64,{png}'/></div>")
