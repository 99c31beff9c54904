"""Rope shapes compared at half breaking strength: the report's Figures 16 and 17, on the machine.

TR65-79, "Comparison of Rope Shapes": ropes of different materials and diameters in current
profile 3 with the tension at the buoy at half the breaking strength, in 18,000 ft (Figure 16)
and 6,000 ft (Figure 17) of water. The report's check figure: in 18,000 ft the 1/2-in nylon is
carried out to a horizontal displacement 3.7 times that of the 2-in nylon.

Every shape is the Phase I circuit relaxed to equilibrium on the emulated machine
(``analogsim.mooring.phase1.run_case``), reduced from its typewriter print-out; the printed
page is drawn beside it where the case is one of the transcribed pages.

    python tools/rope_shapes.py --out runs/rope_shapes [--relax node|cascade]

writes ``figure16.png``, ``figure17.png`` and ``rope_shapes.csv`` and prints the 3.7 check.
"""
from __future__ import annotations

import argparse
import csv
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from analogsim.errors import AnalogsimError  # noqa: E402
from analogsim.mooring import phase1 as p1  # noqa: E402
from analogsim.recorders import atomic_write, save_figure  # noqa: E402

#: Half the breaking strength of each rope (report line 1013; 2-in nylon: the page-28 case).
HALF_STRENGTH = {("STEEL", 0.5): 10000.0, ("NYLON", 0.5): 3600.0, ("GLASS", 0.5): 16150.0,
                 ("NYLON", 2.0): 53000.0}
#: The figures' ropes, and the transcribed page of the same case where there is one.
FIGURES = {
    16: (18000.0, [("STEEL", 0.5, 6), ("GLASS", 0.5, 7), ("NYLON", 0.5, 23), ("NYLON", 2.0, 28)]),
    17: (6000.0, [("STEEL", 0.5, 38), ("GLASS", 0.5, None), ("NYLON", 0.5, 55)]),
}
PROFILE = 3


def shapes(relax="cascade"):
    """Run every rope of both figures on the machine: {(figure, material, diameter): table}."""
    consts = p1.constants()
    out = {}
    for fig, (depth, ropes) in FIGURES.items():
        for material, diameter, page in ropes:
            if page:  # the page's own T1 pot (printed on its node-1 line), as fitted
                case = p1.page_case(p1.load_page(page), 10)
            else:
                case = p1.make_case(material, diameter, PROFILE, depth,
                                    HALF_STRENGTH[(material, diameter)], 10)
            try:
                run = p1.run_case(case, consts, relax_mode=relax)
            except AnalogsimError as err:
                print(f"figure {fig}: {diameter:g}-in {material.lower()}: not drawn: "
                      f"{err.one_line()}", file=sys.stderr)
                continue
            printed = p1.load_page(page) if page else None
            out[(fig, material, diameter)] = (run.table, printed, page)
    return out


def plot(fig_no, runs, path):
    depth = FIGURES[fig_no][0]
    fig, ax = plt.subplots(figsize=(8, 9))
    for (f, material, diameter), (table, printed, page) in runs.items():
        if f != fig_no:
            continue
        label = f"{diameter:g}-in {material.lower()}, T1 {HALF_STRENGTH[(material, diameter)]:,.0f} lb"
        line, = ax.plot(table.y, table.x, "-o", ms=3, label=f"{label} (machine)")
        if printed:
            ys = [r["y"] for r in printed["rows"]]
            xs = [r["x"] for r in printed["rows"]]
            ax.plot(ys, xs, "x", color=line.get_color(), ms=7, label=f"page {page} (printed)")
    ax.set_ylim(depth, 0)
    ax.set_xlabel("horizontal displacement from the anchor (ft)")
    ax.set_ylabel("depth (ft)")
    ax.set_title(f"Figure {fig_no}: rope shapes at half breaking strength\n"
                 f"current profile {PROFILE}, {depth:,.0f} ft (PACE 231-R, Phase I circuit)")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8, loc="lower right")
    save_figure(fig, path)
    plt.close(fig)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--out", default="runs/rope_shapes")
    ap.add_argument("--relax", default="cascade", choices=p1.RELAX_MODES)
    args = ap.parse_args(argv)
    try:
        runs = shapes(args.relax)
    except AnalogsimError as err:
        print(f"rope_shapes: error: {err.one_line()}", file=sys.stderr)
        return 2
    out = Path(args.out)
    for fig_no in FIGURES:
        plot(fig_no, runs, out / f"figure{fig_no}.png")
    with atomic_write(out / "rope_shapes.csv") as fh:
        w = csv.writer(fh)
        w.writerow(["figure", "material", "diameter_in", "t1_lb", "node", "x_ft", "y_ft",
                    "tension_lb"])
        for (f, material, diameter), (table, _, _) in runs.items():
            for n, x, y, t in zip(table.node, table.x, table.y, table.tension):
                w.writerow([f, material, diameter, HALF_STRENGTH[(material, diameter)], int(n),
                            f"{x:.0f}", f"{y:.1f}", f"{t:.0f}"])
    if (16, "NYLON", 0.5) in runs and (16, "NYLON", 2.0) in runs:
        y_half = runs[(16, "NYLON", 0.5)][0].y[0]
        y_two = runs[(16, "NYLON", 2.0)][0].y[0]
        print(f"18,000 ft: 1/2-in nylon buoy offset {y_half:.0f} ft, 2-in nylon {y_two:.0f} ft,"
              f" ratio {y_half / y_two:.2f} (report: 3.7)")
    print(f"wrote {out}/figure16.png, figure17.png, rope_shapes.csv")
    return 0


if __name__ == "__main__":
    sys.exit(main())
