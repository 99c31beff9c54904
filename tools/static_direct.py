#!/usr/bin/env python3
"""Run the direct Phase I static solver (no analog computer) and print the page's table.

For a case::

    python tools/static_direct.py --material steel --diameter 0.5 --profile 3 \\
        --depth 18000 --t1 10000

or for a printed page, beside the printed values::

    python tools/static_direct.py --page 6            # T1 = the printed node-1 tension
    python tools/static_direct.py --page 6 --t1-source header    # T1 from the page header
    python tools/static_direct.py --all               # summary line per page

Columns as the report prints them: node, x (depth), y (horizontal offset from the point above
the anchor), rope length from the anchor, tension just above the node, angle from the vertical
just above the node; then the anchor row (eqs 19-20). The buoy row uses the printed pages'
convention (``--buoy-row report`` for eq 18 as written). Constants: ``--constants`` (default
``analogsim/mooring/data/constants.yaml``).
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from analogsim.mooring import statics as st  # noqa: E402


def fmt(v, spec):
    return f"{v:{spec}}" if v is not None and np.isfinite(v) else " " * len(f"{0:{spec}}")


def print_table(tab, page=None, cmp_=None, out=sys.stdout):
    hdr = f"{'node':>6} {'x':>7} {'y':>8} {'length':>8} {'tension':>8} {'theta':>6}"
    if page is not None:
        hdr += (f" | {'y print':>8} {'len prt':>8} {'T print':>8} {'th prt':>6} |"
                f" {'dy %max':>7} {'dT %T1':>7} {'dth':>5}")
    print(hdr, file=out)
    for n in range(len(tab.node)):
        line = (f"{n:6d} {tab.x[n]:7.0f} {tab.y[n]:8.0f} {tab.length[n]:8.0f} "
                f"{tab.tension[n]:8.0f} {tab.theta_deg[n]:6.1f}")
        if page is not None:
            line += (f" | {fmt(page.y[n], '8.0f')} {fmt(page.length[n], '8.0f')} "
                     f"{fmt(page.tension[n], '8.0f')} {fmt(page.theta_deg[n], '6.1f')} |"
                     f" {fmt(cmp_['y_err_pct'][n] if n < 10 else np.nan, '7.2f')}"
                     f" {fmt(cmp_['tension_err_pct'][n], '7.2f')}"
                     f" {fmt(cmp_['theta_err_deg'][n], '5.1f')}")
        print(line, file=out)
    line = (f"{'anchor':>6} {'':7} {'':8} {'':8} {tab.t_anchor:8.0f} "
            f"{tab.theta_anchor_deg:6.1f}")
    if page is not None:
        line += (f" | {'':8} {'':8} {fmt(page.t_anchor, '8.0f')} "
                 f"{fmt(page.theta_anchor_deg, '6.1f')} | {'':7}"
                 f" {fmt(cmp_['t_anchor_err_pct'], '7.2f')}"
                 f" {fmt(cmp_['theta_anchor_err_deg'], '5.1f')}")
    print(line, file=out)


def run_case(case, consts, buoy_row):
    coef = st.coefficients(case, consts)
    sol = st.solve(coef, case.t1_lb)
    return sol, st.reduce_table(sol, buoy_row=buoy_row)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--page", type=int)
    ap.add_argument("--all", action="store_true", help="one summary line per printed page")
    ap.add_argument("--pages-csv", default=None)
    ap.add_argument("--material", default="steel")
    ap.add_argument("--diameter", type=float, default=0.5)
    ap.add_argument("--profile", type=int, default=3)
    ap.add_argument("--depth", type=float, default=18000.0)
    ap.add_argument("--t1", type=float, default=None, help="T1 (lb); with --page overrides")
    ap.add_argument("--t1-source", choices=("header", "printed"), default="printed",
                    help="a page's T1: the printed node-1 tension (default: the tension the "
                         "machine ran with) or the header (the nominal setting)")
    ap.add_argument("--buoy-row", choices=("report", "printed"), default="printed")
    ap.add_argument("--constants", default=None)
    ap.add_argument("--no-carryover", action="store_true",
                    help="ignore the pot settings carried over from another depth's set-up")
    args = ap.parse_args(argv)
    consts = st.load_constants(args.constants)
    if args.no_carryover:
        consts.carryover = {"entries": []}

    if args.all:
        pages = st.load_pages(args.pages_csv)
        print(f"{'page':>4} {'rope':>9} {'prof':>4} {'depth':>5} {'T1':>6} {'ymax':>6} "
              f"{'y max%':>7} {'y rms%':>7} {'T max%':>7} {'thA':>6}")
        for k, pg in sorted(pages.items()):
            case = pg.case(args.t1_source)
            try:
                _, tab = run_case(case, consts, args.buoy_row)
            except st.StaticsError as e:
                print(f"{k:4d} {pg.rope:>9} {pg.profile:4d} {pg.depth_ft:5.0f} "
                      f"{case.t1_lb:6.0f}  no solution: {e}")
                continue
            c = st.compare(tab, pg)
            print(f"{k:4d} {pg.rope:>9} {pg.profile:4d} {pg.depth_ft:5.0f} {case.t1_lb:6.0f} "
                  f"{pg.max_offset:6.0f} {c['y_max_pct']:7.2f} {c['y_rms_pct']:7.2f} "
                  f"{c['tension_max_pct']:7.2f} {c['theta_anchor_err_deg']:6.2f}")
        return 0

    page = None
    if args.page is not None:
        pages = st.load_pages(args.pages_csv)
        if args.page not in pages:
            ap.error(f"page {args.page} is not in the transcription; have {sorted(pages)}")
        page = pages[args.page]
        case = page.case(args.t1_source)
        if args.t1 is not None:
            case = st.Case(case.material, case.diameter_in, case.profile, case.depth_ft, args.t1)
    else:
        if args.t1 is None:
            ap.error("--t1 is required without --page")
        case = st.Case(args.material.upper(), args.diameter, args.profile, args.depth, args.t1)
    try:
        sol, tab = run_case(case, consts, args.buoy_row)
    except st.StaticsError as e:
        print(f"{case}: no static equilibrium: {e}")
        return 1
    print(f"{case.rope} profile {case.profile} depth {case.depth_ft:.0f} ft T1 {case.t1_lb:.0f} lb"
          f"  D_B {sol.coef.d_b:.1f} lb  buoyancy {tab.buoyancy:.0f} lb"
          f"  Newton iterations {sol.iterations}, max|F| {sol.residual_norm:.2e} lb")
    if sol.coef.meta.get("carryover"):
        print("carried-over pots:", sol.coef.meta["carryover"])
    cmp_ = st.compare(tab, page) if page is not None else None
    if page is not None:
        print(f"page {page.page}: y max error {cmp_['y_max_pct']:.2f} % of the max offset "
              f"{page.max_offset:.0f} ft (rms {cmp_['y_rms_pct']:.2f} %), tension max "
              f"{cmp_['tension_max_pct']:.2f} % of T1, length max {cmp_['length_max_pct']:.2f} %")
    print_table(tab, page, cmp_)
    return 0


if __name__ == "__main__":
    sys.exit(main())
