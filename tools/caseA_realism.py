#!/usr/bin/env python3
"""Case A (steel, 18,000 ft, 10 segments) at 15 ft / 16 s under ``--realism pace-231r``: the
effect of each circuit change the machine as it was needs (docs/realism.md).

Variants: ``as-was`` (the circuit before the changes), ``boost`` (the slow nodes' drag
velocities at gain 10, ``phase2.drag_gains``), ``load-trim`` (the ungrounded constant pots
trimmed under load, ``phase2.trim_constant_pots``), ``trim`` (that and the rest-drag pots nulled
in RESET, ``phase2.null_rest_drag``), ``boost+load-trim``, ``both`` (boost and trim). Each run starts on the pre-run's orbit
and runs until two periods agree within 0.5 % (``phase2.TOL``) or ``--max-periods``; one CSV row
per run (written as each finishes): periods, steady, the median over the nodes of
|major axis / report - 1|, the worst node against the direct model, the lamps.

    python tools/caseA_realism.py --out caseA_realism.csv [--variants both,as-was] [--seeds 1,2,3]
"""
from __future__ import annotations

import argparse
import csv
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from analogsim.mooring import dynamics as dyn  # noqa: E402
from analogsim.mooring import phase2 as p2  # noqa: E402

VARIANTS = {"as-was": dict(drag_boost=False, trim=False), "boost": dict(drag_boost=True, trim=False),
            "load-trim": dict(drag_boost=False, trim="load"), "trim": dict(drag_boost=False, trim=True),
            "boost+load-trim": dict(drag_boost=True, trim="load"), "both": dict(drag_boost=True, trim=True)}
FIELDS = ("variant", "seed", "periods", "steady", "change_pct", "report_major_median_pct",
          "direct_worst_pct", "lamps", "seconds")


def report_median(mr, case, H, P):
    """Median over the nodes of |major axis / report - 1| (the Phase II bar's measure)."""
    ref = [r for r in dyn.load_node_motions(case) if r["wave_height_ft"] == H
           and r["wave_period_s"] == P and np.isfinite(r["major_axis_ft"])
           and r["major_axis_ft"] > 0 and "suspect:major" not in r["flag"]]
    return float(np.median([abs(mr.motions[r["node"] - 1]["major_axis_ft"] / r["major_axis_ft"] - 1)
                            for r in ref]))


def one(variant, seed, H=15.0, P=16.0, max_periods=12, profile="pace-231r"):
    t0 = time.perf_counter()
    kw = VARIANTS[variant]
    mr = p2.run_case("A", H, P, 10, realism=profile, seed=seed, max_periods=max_periods, **kw)
    direct = dyn.motions_table(p2.direct_run(mr.design))
    worst = max(abs(a["major_axis_ft"] / b["major_axis_ft"] - 1) for a, b in zip(mr.motions, direct))
    return {"variant": variant, "seed": seed, "periods": mr.periods, "steady": mr.converged,
            "change_pct": round(100 * mr.change, 2),
            "report_major_median_pct": round(100 * report_median(mr, "A", H, P), 2),
            "direct_worst_pct": round(100 * worst, 2),
            "lamps": " ".join(sorted({o.component for o in mr.overloads})),
            "seconds": round(time.perf_counter() - t0, 1)}


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--out", default="caseA_realism.csv")
    ap.add_argument("--variants", default="as-was,boost,load-trim,trim,boost+load-trim,both")
    ap.add_argument("--seeds", default="1,2,3")
    ap.add_argument("--max-periods", type=int, default=12)
    a = ap.parse_args(argv)
    variants = a.variants.split(",")
    bad = [v for v in variants if v not in VARIANTS]
    if bad:
        ap.error(f"--variants: unknown {bad}; known: {', '.join(VARIANTS)}")
    seeds = [int(s) for s in a.seeds.split(",")]
    with open(a.out, "w", newline="") as fh:
        wr = csv.DictWriter(fh, FIELDS)
        wr.writeheader()
        for v in variants:
            for sd in seeds:
                row = one(v, sd, max_periods=a.max_periods)
                wr.writerow(row)
                fh.flush()
                print(row, flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
