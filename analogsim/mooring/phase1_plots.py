"""TR65-79 Phase I, the records of a case: the output files and the rope-shape plot.
``phase1`` re-exports it."""
from __future__ import annotations

from pathlib import Path

import numpy as np

from .phase1_printout import format_table, table_csv

def write_outputs(run, folder, *, page=None):
    """``--out DIR``: the patch used, the typewriter print-out, the table (text and CSV) and a
    plot of the rope shape; each file written whole (temporary file + os.replace)."""
    from ..recorders import atomic_write
    folder = Path(folder)
    N = run.design.N
    written = []
    files = {f"static_{N}seg.yaml": run.patch_text, "printout.txt": run.printout,
             "table.txt": format_table(run.design.case, run.table, t1=run.design.t1),
             "table.csv": table_csv(run.table)}
    if getattr(run, "shape_run", None) is not None:
        sr = run.shape_run
        files["static_10seg_shape.yaml"] = sr.patch_text
        files["printout_10seg_shape.txt"] = sr.printout
    for name, text in files.items():
        with atomic_write(folder / name) as fh:
            fh.write(text)
        written.append(folder / name)
    written.append(plot_shape(run, folder / "shape.png", page=page))
    return written


def plot_shape(run, path, *, page=None):
    """The rope shape (offset against depth, depth downward) from the reduced print-out."""
    import matplotlib
    matplotlib.use("Agg", force=False)
    from matplotlib.figure import Figure
    from ..recorders import save_figure
    t = run.table
    case = run.design.case
    fig = Figure(figsize=(6.5, 8.0))
    ax = fig.add_subplot(1, 1, 1)
    ax.plot(t.y, t.x, "o-", color="k", lw=1.2, ms=4, label=f"machine, {run.design.N} segments")
    sr = getattr(run, "shape_run", None)
    if sr is not None:
        ax.plot(sr.table.y, sr.table.x, ".--", color="0.5", lw=0.8,
                label="machine, 10 segments (the shape divided)")
    if page is not None:
        ys = [r["y"] for r in page["rows"]]
        xs = [r["x"] for r in page["rows"]]
        ax.plot(ys, xs, "x", color="tab:red", ms=7, label=f"printed, page {page['page']}")
    ax.invert_yaxis()
    ax.set_xlabel("horizontal offset from the point above the anchor, y (ft)")
    ax.set_ylabel("depth, x (ft)")
    ax.set_title(f"{case.material} {case.diameter_in:g} in, profile {case.profile}, "
                 f"{int(case.depth_ft)} ft, T1 {run.design.t1:.0f} lb", fontsize=10)
    ax.grid(True, lw=0.3)
    ax.legend(fontsize=8, loc="lower right")
    ax.set_xlim(left=min(0.0, float(np.min(t.y))) - 0.02 * max(1.0, float(np.max(t.y))))
    return save_figure(fig, path)


# -- the static study: every transcribed reference page on the machine ---------------------------
