"""Case D's longitudinal resonance, scanned on the machine: node-1 tension against wave period.

TR65-79 discusses a resonance of Case D (1/2-in steel, 6,000 ft, four segments) near the
quarter-wave period of the rope, (4)(6580)/10,350 = 2.54 s (undamped longitudinal wave speed
10,350 ft/s). This tool runs the Phase II circuit of Case D on the emulated machine at wave
periods from 2 to 6 s (each a separate patch, scaled for its own wave, run to its steady
periodic state) and records the amplitude of the tension in the top segment (at node 1), as the
strip chart shows it, per foot of wave height.

    python tools/resonance_scan.py --out runs/resonance [--height 5] [--from 2 --to 6 --step 0.25]

writes ``resonance.csv`` and ``resonance.png`` and prints the period of the extreme.
"""
from __future__ import annotations

import argparse
import csv
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from analogsim.errors import AnalogsimError  # noqa: E402
from analogsim.mooring import phase2  # noqa: E402
from analogsim.recorders import atomic_write, save_figure  # noqa: E402

QUARTER_WAVE_S = 4 * 6580 / 10350  # the report's estimate for Case D


def scan(periods, height=5.0, case="D", segments=4):
    """[(period, top amplitude lb, top mean lb, overload lamps)] from machine runs."""
    rows = []
    for period in periods:
        mr = phase2.run_case(case, height, float(period), segments)
        top = [r for r in mr.tensions if r["where"] == "top"][0]
        rows.append((float(period), top["amplitude_lb"], top["mean_lb"], len(mr.overloads),
                     mr.converged))
    return rows


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--out", default="runs/resonance")
    ap.add_argument("--height", type=float, default=5.0)
    ap.add_argument("--from", dest="p0", type=float, default=2.0)
    ap.add_argument("--to", dest="p1", type=float, default=6.0)
    ap.add_argument("--step", type=float, default=0.25)
    args = ap.parse_args(argv)
    periods = np.round(np.arange(args.p0, args.p1 + 1e-9, args.step), 6)
    try:
        rows = scan(periods, args.height)
    except AnalogsimError as err:
        print(f"resonance_scan: error: {err.one_line()}", file=sys.stderr)
        return 2
    out = Path(args.out)
    with atomic_write(out / "resonance.csv") as fh:
        w = csv.writer(fh)
        w.writerow(["period_s", "top_amplitude_lb", "top_mean_lb", "overloads", "steady"])
        for r in rows:
            w.writerow([f"{r[0]:g}", f"{r[1]:.1f}", f"{r[2]:.1f}", r[3], r[4]])
    p = np.array([r[0] for r in rows])
    a = np.array([r[1] for r in rows]) / args.height
    fig, ax = plt.subplots(figsize=(8, 5))
    ax.plot(p, a, "o-")
    ax.axvline(QUARTER_WAVE_S, color="grey", ls="--",
               label=f"(4)(6580)/10,350 = {QUARTER_WAVE_S:.2f} s")
    ax.set_xlabel("wave period (s)")
    ax.set_ylabel("top tension amplitude per foot of wave height (lb/ft)")
    ax.set_title(f"Case D, 4 segments, {args.height:g}-ft wave: node-1 tension on the machine")
    ax.grid(True, alpha=0.3)
    ax.legend()
    save_figure(fig, out / "resonance.png")
    plt.close(fig)
    i_max, i_min = int(np.argmax(a)), int(np.argmin(a))
    print(f"largest node-1 tension amplitude at {p[i_max]:g} s, smallest at {p[i_min]:g} s "
          f"(quarter-wave estimate {QUARTER_WAVE_S:.2f} s); wrote {out}/resonance.csv, .png")
    return 0


if __name__ == "__main__":
    sys.exit(main())
