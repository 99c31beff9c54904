"""Dynamic tension against wave height, log-log, as in the report's Section VI, from the machine.

For one case and period, the Phase II circuit is run on the emulated machine at the report's
wave heights (5, 15, 50 ft), each scaled for its own wave, and the amplitude of the tension at
top, middle and bottom (the strip-chart channels) is plotted against wave height on log-log
axes; a slope of 1 is a linear rope, the drag nonlinearity and slackening bend the lines.

    python tools/tension_vs_height.py --case C --period 16 --out runs/tension_C16

writes ``tension_vs_height.csv`` and ``tension_vs_height.png``.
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

HEIGHTS = (5.0, 15.0, 50.0)


def tensions(case, period, heights=HEIGHTS, segments=None):
    """{height: machine tension rows (top, middle, bottom)}"""
    out = {}
    for h in heights:
        kw = {} if segments is None else {"segments": segments}
        mr = phase2.run_case(case, h, period, **kw)
        out[h] = mr.tensions
    return out


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--case", default="C")
    ap.add_argument("--period", type=float, default=16.0)
    ap.add_argument("--segments", type=int, default=None)
    ap.add_argument("--out", default="runs/tension_vs_height")
    args = ap.parse_args(argv)
    segments = args.segments
    if segments is None:
        import csv as _csv
        from analogsim.mooring.rest_state import data_dir
        with open(data_dir() / "dynamic_cases.csv", newline="") as fh:
            segments = {r["case"]: int(r["segments"]) for r in _csv.DictReader(fh)}[args.case]
    try:
        data = tensions(args.case, args.period, segments=segments)
    except AnalogsimError as err:
        print(f"tension_vs_height: error: {err.one_line()}", file=sys.stderr)
        return 2
    out = Path(args.out)
    with atomic_write(out / "tension_vs_height.csv") as fh:
        w = csv.writer(fh)
        w.writerow(["height_ft", "where", "mean_lb", "min_lb", "max_lb", "amplitude_lb"])
        for h, rows in data.items():
            for r in rows:
                w.writerow([f"{h:g}", r["where"], f"{r['mean_lb']:.0f}", f"{r['min_lb']:.0f}",
                            f"{r['max_lb']:.0f}", f"{r['amplitude_lb']:.0f}"])
    fig, ax = plt.subplots(figsize=(7, 6))
    for where in ("top", "middle", "bottom"):
        hs = np.array(list(data))
        amp = np.array([[r for r in data[h] if r["where"] == where][0]["amplitude_lb"]
                        for h in hs])
        ax.loglog(hs, amp, "o-", label=where)
        slope = np.polyfit(np.log(hs), np.log(amp), 1)[0]
        print(f"{where:>6s}: amplitude {', '.join(f'{a:.0f}' for a in amp)} lb at "
              f"{', '.join(f'{h:g}' for h in hs)} ft (log-log slope {slope:.2f})")
    ax.set_xlabel("wave height, peak to trough (ft)")
    ax.set_ylabel("dynamic tension amplitude (lb)")
    ax.set_title(f"Case {args.case}, {segments} segments, {args.period:g}-s period "
                 f"(PACE 231-R, Phase II circuit)")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend()
    save_figure(fig, out / "tension_vs_height.png")
    plt.close(fig)
    print(f"wrote {out}/tension_vs_height.csv, .png")
    return 0


if __name__ == "__main__":
    sys.exit(main())
