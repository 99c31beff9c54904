#!/usr/bin/env python3
"""Which of the report's dynamic runs go slack: the direct model (``dynamics.run_periodic``) of
every case and wave of the study (``phase2.study_cases``), one CSV row per run with the
segments whose total tension goes through zero (``dynamics.slack_segments``) and the least total
tension of any segment over the period (docs/phase2.md, "Slack rope").

    python tools/slack_study.py --out docs/figures/slack_study.csv [--cases ABCDEFGHIJKL]
"""
from __future__ import annotations

import argparse
import csv
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from analogsim.mooring import dynamics as dyn  # noqa: E402
from analogsim.mooring import phase2 as p2  # noqa: E402


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--out", default="slack_study.csv")
    ap.add_argument("--cases", default="ABCDEFGHIJKL")
    a = ap.parse_args(argv)
    bad = [c for c in a.cases.upper() if c not in "ABCDEFGHIJKL"]
    if bad:
        ap.error(f"--cases: unknown case(s) {''.join(bad)!r}")
    rows = []
    for spec in p2.study_cases(a.cases.upper()):
        c, seg, H, P = spec["tr_case"], spec["segments"], spec["height_ft"], spec["period_s"]
        cm = dyn.build_case_model(c, segments=seg, height=H, period=P)
        run = dyn.run_periodic(cm)
        slack = dyn.slack_segments(run)
        tmin = float(np.min(cm.rest.T[1:] + run.Tp[:, :, 0].min(0)))
        rows.append([c, seg, H, P, " ".join(str(s["segment"]) for s in slack), round(tmin, 1)])
        print(*rows[-1], flush=True)
    with open(a.out, "w", newline="") as fh:
        wr = csv.writer(fh)
        wr.writerow(["case", "segments", "height_ft", "period_s", "slack_segments", "min_tension_lb"])
        wr.writerows(rows)
    print(f"{sum(bool(r[4]) for r in rows)} of {len(rows)} runs slack; wrote {a.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
