"""``analogsim scale`` and ``analogsim compare`` (added to the command line by analogsim/cli.py)."""
from __future__ import annotations

import os
import tempfile
from pathlib import Path

from .factors import ScalingError
from .scale import METHODS


def write_atomic(path, text):
    """Write ``text`` whole or not at all, never over something that is not a regular file."""
    path = Path(path)
    if path.exists() and not path.is_file():
        raise ScalingError("exists and is not a regular file; not written", file=str(path))
    folder = path.parent if str(path.parent) else Path(".")
    if not folder.is_dir():
        raise ScalingError("its folder does not exist", file=str(path))
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", dir=folder)
    try:
        with os.fdopen(fd, "w", encoding="utf-8") as fh:
            fh.write(text)
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise


def default_method(problem):
    """bounds when every state has an estimate, else prerun."""
    return "bounds" if all(v.max is not None for v in problem.states) else "prerun"


def _positive(text, what):
    try:
        v = float(text)
    except ValueError:
        raise ScalingError(f"{text!r} is not a number", field=what) from None
    if not v > 0:
        raise ScalingError(f"must be positive, got {text}", field=what)
    return v


def cmd_scale(args):
    from ..patch import load_patch_text
    from .compare import sheet_path
    from .problem import load_problem
    from .scale import scale_problem
    problem = load_problem(args.problem)
    method = args.method or default_method(problem)
    scaled = scale_problem(problem, method, machine=args.machine,
                           amplitude=_positive(args.amp, "--amp") if args.amp else 1.0,
                           beta=_positive(args.beta, "--beta") if args.beta else None,
                           margin=_positive(args.margin, "--margin") if args.margin else None)
    sheet = Path(args.sheet) if args.sheet else sheet_path(args.output)
    where = Path(os.path.relpath(sheet, Path(args.output).parent)).as_posix()
    text = scaled.text(where if args.sheet else None)
    patch = load_patch_text(text, file=str(args.output))   # an ordinary patch ...
    patch.machine.check_fits(patch)                          # ... that fits the machine
    write_atomic(args.output, text)
    write_atomic(sheet, scaled.sheet_text())
    print("\n".join(scaled.lines()))
    print(f"wrote {args.output} and {sheet}")
    return 0


def cmd_compare(args):
    from ..cli import OutputDir
    from .compare import (compare, parse_spec, peaks_line, plot, problem_of, row_line,
                          rows_csv)
    problem = problem_of(args.target)
    method = args.method or default_method(problem)
    specs = [parse_spec(s, method) for s in args.scalings]
    profile = None
    if args.realism and args.realism != "ideal":
        from ..realism import load_profile
        profile = load_profile(args.realism)
    seeds = [int(s) for s in args.seeds.split(",")] if args.seeds else \
        [profile.seed if profile is not None else None]
    print(f"{problem.title}: {len(specs)} scalings on {args.realism or 'ideal'}")
    rows = compare(problem, specs, profile, seeds, machine=args.machine,
                   progress=lambda r: print(row_line(r), flush=True))
    if args.out:
        with OutputDir(args.out) as tmp:
            (tmp / "compare.csv").write_text(rows_csv(rows, problem))
            plot(rows, problem, tmp / "compare.png")
            (tmp / "summary.txt").write_text("".join(f"{row_line(r)}\n{peaks_line(r)}\n"
                                                     for r in rows))
        print(f"wrote {args.out}/compare.csv, compare.png, summary.txt")
    return 0


def add_scaling_parsers(sub):
    sp = sub.add_parser("scale", help="scale a problem file (equations in problem units) into a "
                                      "patch and a scaling sheet")
    sp.add_argument("problem", help="problem file (YAML, docs/scaling.md)")
    sp.add_argument("-o", "--output", required=True, help="the patch to write (YAML)")
    sp.add_argument("--machine", help="machine description (default the problem's)")
    sp.add_argument("--method", choices=METHODS,
                    help="maxima from the estimates (bounds), a digital pre-run (prerun) or an "
                         "optimisation (optimise); default bounds when every state has max:")
    sp.add_argument("--amp", help="amplitude factor on every scale factor (default 1)")
    sp.add_argument("--beta", help="machine seconds per problem second (default: from the rates)")
    sp.add_argument("--margin", help="pre-run peaks at 100/margin volts (default 1.1)")
    sp.add_argument("--sheet", help="the scaling sheet to write (default PATCH.scaling.yaml)")
    sp.set_defaults(func=cmd_scale)

    sp = sub.add_parser("compare", help="one problem under several scalings, run and compared "
                                        "with its ideal answer")
    sp.add_argument("target", metavar="PATCH_OR_PROBLEM",
                    help="a problem file, or a patch written by analogsim scale")
    sp.add_argument("--scalings", nargs="+", required=True, metavar="SCALING",
                    help="each METHOD, a number (amplitude factor), amp=A, beta=B or "
                         "a comma-separated combination")
    sp.add_argument("--method", choices=METHODS, help="the method the scalings start from")
    sp.add_argument("--realism", default="ideal", metavar="PROFILE",
                    help="ideal (default), pace-231r or a profile file")
    sp.add_argument("--seeds", help="comma-separated seeds (errors averaged)")
    sp.add_argument("--machine", help="machine description")
    sp.add_argument("--out", help="folder for compare.csv, compare.png, summary.txt")
    sp.set_defaults(func=cmd_compare)
