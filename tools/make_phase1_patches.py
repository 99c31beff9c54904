#!/usr/bin/env python3
"""Regenerate the example Phase I patches (TR65-79 Figure 24) in ``patches/mooring/``.

* ``static_10seg.yaml``: reference page 6 (steel 1/2 in, profile 3, 18,000 ft, T1 10,000 lb),
  the 10-segment circuit (segments 1-4 on servo resolvers, 5-10 on servo multipliers);
* ``static_4seg.yaml``: reference page 38 (steel 1/2 in, profile 3, 6,000 ft, T1 10,000 lb),
  the report's 4-segment construction (all four segments on servo resolvers); the node depths
  come from the direct solve of the 10-segment case (the command line takes them from a
  10-segment machine run instead: the difference is far below the pot resolution).

The patches are generated from the fitted constants (``analogsim/mooring/data/constants.yaml``,
``tools/fit_constants.py``): regenerate them whenever the constants change.

Usage::

    python tools/make_phase1_patches.py              # write both patches
    python tools/make_phase1_patches.py --check      # exit 1 if a committed patch is stale
    python tools/make_phase1_patches.py --run        # also run each on the machine and report
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from analogsim.errors import AnalogsimError  # noqa: E402
from analogsim.mooring import phase1 as p1  # noqa: E402
from analogsim.recorders import atomic_write  # noqa: E402

EXAMPLES = (("static_10seg.yaml", 6, 10), ("static_4seg.yaml", 38, 4))


def design_for(page, segments, consts):
    pg = p1.load_page(page)
    case = p1.page_case(pg, segments)
    if segments == 10:
        return p1.design(case, consts)
    sol = p1.design_estimate(p1.page_case(pg, 10), consts)   # printed T1 (the fit's)
    coef4, t14 = p1.four_segment_coefficients(case, consts, sol)
    return p1.design(case, consts, segments=4, coef=coef4, t1=t14)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--constants", help="fitted constants (default: the package's)")
    ap.add_argument("--out", default=str(p1.PATCH_DIR), help="folder (default patches/mooring)")
    ap.add_argument("--check", action="store_true", help="compare with the files, write nothing")
    ap.add_argument("--run", action="store_true", help="run each patch and print the table")
    args = ap.parse_args(argv)
    try:
        consts = p1.constants(args.constants)
        stale = []
        for name, page, segments in EXAMPLES:
            dsg = design_for(page, segments, consts)
            text = p1.patch_text(dsg, source=f"tools/make_phase1_patches.py (reference page "
                                             f"{page}, {segments} segments)")
            path = Path(args.out) / name
            if args.check:
                old = path.read_text() if path.is_file() else None
                if old != text:
                    stale.append(name)
                print(f"{name}: {'up to date' if old == text else 'STALE'}")
            else:
                with atomic_write(path) as fh:
                    fh.write(text)
                print(f"wrote {path} (page {page}, {segments} segments, {len(dsg.pots)} pots, "
                      f"{dsg.duration:g} machine s in steps of {dsg.step:g} s)")
            if args.run:
                run = p1.run_design(dsg, file=name)
                print(p1.format_table(dsg.case, run.table, t1=dsg.t1, segments=segments))
                print(p1.machine_summary(run))
        return 1 if stale else 0
    except AnalogsimError as err:
        print(f"make_phase1_patches: error: {err.one_line()}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
