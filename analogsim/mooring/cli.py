"""``analogsim mooring ...``: the TR65-79 mooring studies on the emulated machine.

``analogsim mooring static``: Phase I, the static rope shape (Figure 24) on the PACE 231-R::

    analogsim mooring static --material steel --diameter 0.5 --profile 3 --depth 18000 \\
        --t1 10000 [--segments 10|4] [--csv PATH|-] [--out DIR]
    analogsim mooring static --page 6 [--segments 4]

prints the reduced print-out in the report's layout ("Cable configurations and tensions"), or,
with ``--page``, the machine's table beside the printed reference page with the differences.
Every mistake is one line and exit status 2 (``AnalogsimError``, caught by ``analogsim.cli``).
"""
from __future__ import annotations

import math
import sys
from dataclasses import dataclass

from ..errors import AnalogsimError


@dataclass(frozen=True)
class Range:
    """The values a mooring input may take: what the model holds (``lo``..``hi``, ``lo``
    excluded when ``open_lo``), and what the report covered (``report``), for the message."""

    name: str
    unit: str
    lo: float
    hi: float
    report: str
    open_lo: bool = False
    whole: bool = False


#: Every numeric mooring input and its range. The report (TR65-79) covered T1 from 460 lb
#: (nylon, 18,000 ft) to 53,000 lb (2-in nylon), waves of 5 to 50 ft and 2 to 32 s; the model
#: holds about twice that either way (beyond, the linearised rope and the machine's scaling
#: lose their meaning, and a wave of 1e6 ft or 1e9 s only runs for ever). Depths, diameters
#: and segment counts are the report's own sets, checked where the case is built.
RANGES = {
    "--t1": Range("T1", "lb", 100.0, 100_000.0, "460 to 53,000 lb"),
    "--height": Range("the wave height", "ft", 0.0, 100.0, "5 to 50 ft", open_lo=True),
    "--design-height": Range("the design wave height", "ft", 0.0, 100.0, "5 to 50 ft", open_lo=True),
    "--period": Range("the wave period", "s", 1.0, 64.0, "2 to 32 s"),
    "--periods": Range("the number of wave periods", "wave periods", 2, 500, "runs of 2 to 80 periods", whole=True),
}


def check_range(option, text, error):
    """The number ``text`` given for ``option``, or ``error`` (one line) when it is not a
    number or lies outside ``RANGES[option]``. None stays None."""
    if text is None:
        return None
    r = RANGES[option]
    shown = str(text) if len(str(text)) <= 30 else str(text)[:27] + "..."
    try:
        value = float(str(text)) if len(str(text)) <= 100 else float("nan")
    except ValueError:
        raise error(f"{option} expects a number, got {shown!r}", field=option) from None
    low_ok = value > r.lo if r.open_lo else value >= r.lo
    if not (math.isfinite(value) and low_ok and value <= r.hi):
        span = f"{'above' if r.open_lo else 'from'} {r.lo:g} {'and up' if r.open_lo else ''}" \
            f" to {r.hi:,g} {r.unit}".replace("  ", " ")
        raise error(f"{r.name} ({option}) {shown} is outside what the model holds ({span}; "
                    f"the report covered {r.report})", field=option)
    if r.whole:
        if value != int(value):
            raise error(f"{option} expects a whole number, got {shown!r}", field=option)
        return int(value)
    return value


def _checked_dynamic(cmd):
    """``mooring dynamic`` with its numbers range-checked before the case is designed."""
    def run(args):
        from .phase2 import Phase2Error
        for option in ("--height", "--period", "--periods", "--design-height"):
            check_range(option, getattr(args, option[2:].replace("-", "_"), None), Phase2Error)
        return cmd(args)
    run.__doc__ = cmd.__doc__
    return run


def add_mooring_parser(subparsers):
    """Add ``mooring`` (with its ``static`` command) to the ``analogsim`` command line."""
    mp = subparsers.add_parser("mooring", help="the TR65-79 buoy-mooring studies")
    msub = mp.add_subparsers(dest="mooring_command", required=True)
    sp = msub.add_parser(
        "static", help="Phase I: the static rope shape on the machine (Figure 24)",
        description="Generate the Figure 24 circuit for one case, run it to equilibrium on the "
                    "emulated PACE 231-R, read the typewriter print-out and reduce it to the "
                    "report's table.")
    # values are checked by phase1.make_case (one-line errors), not by argparse choices
    sp.add_argument("--material", help="steel, nylon or glass")
    sp.add_argument("--diameter", help="rope diameter, inches: 0.5 or 2.0")
    sp.add_argument("--profile", help="current profile: 2, 3, 4 or 5")
    sp.add_argument("--depth", help="water depth, feet: 18000, 6000 or 1800")
    sp.add_argument("--t1", help="T1, the tension at the midpoint of segment 1, lb")
    sp.add_argument("--segments", default="10", help="10 (default) or 4")
    sp.add_argument("--page", help="run the case of a reference page (static_pages.csv) and "
                                   "print computed beside printed")
    sp.add_argument("--page-t1", default="printed",
                    help="with --page: T1 from the node-1 line of the page (printed, "
                         "default: as the constants were fitted) or from its header")
    sp.add_argument("--csv", metavar="PATH|-", help="write the table as CSV (- for stdout)")
    sp.add_argument("--out", metavar="DIR", help="also write the patch, the print-out, the "
                                                  "table and a plot of the rope shape")
    sp.add_argument("--shape", default="machine",
                    help="4 segments: the 10-segment shape divided, from the machine "
                         "(default) or the direct solve ('direct')")
    sp.add_argument("--relax", default="node",
                    help="how the node forces drive the rope: node (default; eq 1 with rate "
                         "damping: each node moves under its own unbalance) or cascade (the "
                         "force unbalance at a node swings the segment below it: the same "
                         "equilibrium in fewer steps)")
    sp.add_argument("--ideal-pots", action="store_true",
                    help="leave pot settings unrounded (an ideal dial instead of 4 digits)")
    sp.add_argument("--constants", metavar="PATH",
                    help="fitted constants (default analogsim/mooring/data/constants.yaml)")
    sp.add_argument("--printout", action="store_true",
                    help="also print the typewriter print-out")
    from ..cli import add_realism_args
    add_realism_args(sp)
    sp.set_defaults(func=cmd_static)
    from .phase2 import add_phase2_parsers   # Phase II: 'dynamic' and 'study --phase dynamic'
    add_phase2_parsers(msub)
    dynamic = msub.choices.get("dynamic")
    if dynamic is not None:
        dynamic.set_defaults(func=_checked_dynamic(dynamic.get_default("func")))
    return mp


def _segments(text):
    from .phase1 import Phase1Error
    try:
        n = int(str(text))
    except ValueError:
        raise Phase1Error(f"segments must be 10 or 4, got {text!r}", field="--segments") from None
    if n not in (10, 4):
        raise Phase1Error(f"segments must be 10 or 4, got {text!r}", field="--segments")
    return n


def cmd_static(args):
    from . import phase1 as p1
    from ..recorders import atomic_write
    segments = _segments(args.segments)
    case_opts = {k: getattr(args, k) for k in ("material", "diameter", "profile", "depth", "t1")}
    page = None
    if args.page is not None:
        given = [f"--{k}" for k, v in case_opts.items() if v is not None]
        if given:
            raise p1.Phase1Error(f"--page names the case; drop {', '.join(given)}",
                                 field="--page")
        try:
            num = int(str(args.page))
        except ValueError:
            raise p1.Phase1Error(f"--page expects a page number, got {args.page!r}",
                                 field="--page") from None
        page = p1.load_page(num)
        case = p1.page_case(page, segments, args.page_t1)
    else:
        missing = [f"--{k}" for k, v in case_opts.items() if v is None]
        if missing:
            raise p1.Phase1Error(f"missing {', '.join(missing)} (or give --page N)",
                                 field=missing[0])
        case = p1.make_case(args.material, args.diameter, args.profile, args.depth, args.t1,
                            segments)
        check_range("--t1", args.t1, p1.Phase1Error)
    if args.shape not in ("machine", "direct"):
        raise p1.Phase1Error(f"--shape must be machine or direct, got {args.shape!r}",
                             field="--shape")
    if args.relax not in p1.RELAX_MODES:
        raise p1.Phase1Error(f"--relax must be one of {', '.join(p1.RELAX_MODES)}, got "
                             f"{args.relax!r}", field="--relax")
    from ..output import check_output_dir, check_output_file
    if args.csv and args.csv != "-":
        check_output_file(args.csv)  # refused before the case runs, not after
    if args.out:
        check_output_dir(args.out)
    consts = p1.constants(args.constants)
    run = p1.run_case(case, consts, shape=args.shape, file=f"static_{segments}seg",
                      relax_mode=args.relax,
                      pot_digits=None if args.ideal_pots else p1.POT_DIGITS,
                      realism=args.realism, seed=args.seed)
    to_stdout_csv = args.csv == "-"
    out = sys.stdout
    if not to_stdout_csv:
        if page is not None:
            out.write(p1.format_page_comparison(page, run.table, t1=case.t1_lb))
        else:
            out.write(p1.format_table(case, run.table, t1=run.design.t1, segments=segments))
        if args.printout:
            out.write("\n" + run.printout)
        out.write("\n" + p1.machine_summary(run) + "\n")
    else:
        print(p1.machine_summary(run), file=sys.stderr)
    if args.csv:
        text = p1.table_csv(run.table)
        if to_stdout_csv:
            out.write(text)
        else:
            with atomic_write(args.csv) as fh:
                fh.write(text)
    if args.out:
        try:
            p1.write_outputs(run, args.out, page=page)
        except OSError as exc:
            raise p1.Phase1Error(f"cannot write into {args.out}: {exc}", file=args.out) from None
    if not run.converged:
        raise p1.Phase1Error(f"the machine was not at rest at HOLD (residual rate "
                             f"{run.residual_volts:.3g} V); the table above is not an "
                             f"equilibrium")
    return 0


__all__ = ["add_mooring_parser", "cmd_static", "check_range", "RANGES", "AnalogsimError"]
