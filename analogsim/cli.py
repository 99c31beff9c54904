"""The ``analogsim`` command: run, check and draw patch files (and the mooring studies).

Every mistake a user can make ends as one line on stderr naming the file, the component and the
field, and exit status 2; never a traceback.
"""
from __future__ import annotations

import argparse
import os
import shutil
import sys
import tempfile
from pathlib import Path

from .errors import AnalogsimError, PatchError

EXIT_USER_ERROR = 2


def _parse_sets(items):
    out = {}
    for item in items or []:
        if "=" not in item:
            raise PatchError(f"--set expects NAME=VALUE, got {item!r}", field="--set")
        name, value = item.split("=", 1)
        name = name.strip()
        try:
            num = float(value)
            out[name] = int(num) if value.strip().lstrip("+-").isdigit() else num
        except ValueError:
            raise PatchError(f"--set {name}: {value!r} is not a number", field=name) from None
    return out


def _load(args):
    from .patch import load_patch
    kwargs = {}
    if getattr(args, "machine", None):
        kwargs["machine"] = args.machine
    return load_patch(args.patch, overrides=_parse_sets(getattr(args, "set", None)), **kwargs)


class OutputDir:
    """Write every result file into a temporary folder, then move them into place together:
    results are written whole or not at all."""

    def __init__(self, target):
        self.target = Path(target)

    def __enter__(self):
        self.target.mkdir(parents=True, exist_ok=True)
        self.tmp = Path(tempfile.mkdtemp(prefix=".analogsim-", dir=self.target))
        return self.tmp

    def __exit__(self, exc_type, exc, tb):
        try:
            if exc_type is None:
                for f in sorted(self.tmp.iterdir()):
                    os.replace(f, self.target / f.name)
        finally:
            shutil.rmtree(self.tmp, ignore_errors=True)
        return False


def summary_lines(patch, result):
    """The end-of-run summary: inventory, overload lamps, scaling check (peak |V| %)."""
    lines = [f"{patch.title or patch.file}: {len(result.t)} samples, "
             f"{result.t[-1]:.6g} machine s ({result.t_problem[-1]:.6g} {patch.problem_time_unit})"]
    if result.stopped_by:
        lines.append(f"HOLD by comparator {result.stopped_by} at t = {result.t[-1]:.6g} s")
    lines.append("Inventory used:")
    for res, used, avail in patch.machine.inventory(patch):
        if used:
            lines.append(f"  {res:<20s} {used:4d} of {avail if avail is not None else '-'}")
    if result.overloads:
        lines.append(f"OVERLOAD lamps: {len(result.overloads)}")
        for o in result.overloads:
            lines.append(f"  {o.signal:<14s} first at {o.first_time:.6g} s, over for "
                         f"{o.time_over:.6g} s, asked for {o.peak:.4g} V")
    else:
        lines.append("Overload lamps: none")
    lines.append("Peak |V| per amplifier (% of reference):")
    for name, pct in sorted(result.peak_percent().items()):
        note = "  overload" if pct > 100.0 + 1e-9 else ("  low (< 10 %)" if pct < 10.0 else "")
        lines.append(f"  {name:<14s} {pct:7.2f}{note}")
    return lines


def cmd_run(args):
    from .engine import compile_fast, compile_patch
    from .recorders import write_all
    patch = _load(args)
    patch.machine.check_fits(patch)
    realism = getattr(args, "realism", None) or "ideal"
    if realism != "ideal":
        from . import realism as real
        result = real.run(patch, real.load_profile(realism), seed=args.seed, method=args.method,
                          fast=not getattr(args, "reference", False))
    else:
        program = compile_patch(patch) if getattr(args, "reference", False) else \
            compile_fast(patch)
        result = program.run(method=args.method)
    if args.out:
        with OutputDir(args.out) as tmp:
            write_all(result, tmp)
    print("\n".join(summary_lines(patch, result)))
    print(f"engine: {result.path}", file=sys.stderr)  # which path ran (stdout: the machine's)
    return 0


def cmd_check(args):
    from .checking import check_patch
    patch = _load(args)
    report = check_patch(patch)
    print("\n".join(report.lines()))
    if not report.fits:
        patch.machine.check_fits(patch)  # raises the one-line refusal
    return 0


def cmd_draw(args):
    from .draw import draw_patch
    patch = _load(args)
    out = Path(args.output)
    if out.suffix.lower() not in (".svg", ".png"):
        raise PatchError(f"draw writes .svg or .png, not {out.suffix or 'no suffix'}",
                         file=str(out), field="-o")
    draw_patch(patch, out)
    print(f"wrote {out}")
    return 0


def build_parser():
    p = argparse.ArgumentParser(prog="analogsim",
                                description="An emulated EAI PACE 231-R analog computer.")
    sub = p.add_subparsers(dest="command", required=True)

    def common(sp):
        sp.add_argument("patch", help="patch file (YAML)")
        sp.add_argument("--set", action="append", metavar="NAME=VALUE",
                        help="set a named parameter of the patch (repeatable)")
        sp.add_argument("--machine", help="machine description to use instead of the patch's")

    sp = sub.add_parser("run", help="run a patch and write its records")
    common(sp)
    sp.add_argument("--out", help="folder for traces.csv, stripchart.png, xy.png, printout.txt")
    sp.add_argument("--method", choices=["rk4", "adaptive"], help="integration method")
    sp.add_argument("--realism", default="ideal", metavar="PROFILE",
                    help="ideal (default) or pace-231r, or a profile YAML: the machine's "
                         "imperfections (docs/realism.md)")
    sp.add_argument("--seed", type=int, default=None,
                    help="seed of the realism profile's noise and offsets (repeatable runs)")
    sp.add_argument("--reference", action="store_true",
                    help="run the reference (component-by-component) path, not the compiled one")
    sp.set_defaults(func=cmd_run)

    sp = sub.add_parser("check", help="validate, inventory and static check")
    common(sp)
    sp.set_defaults(func=cmd_check)

    sp = sub.add_parser("draw", help="draw the patch as a block diagram")
    common(sp)
    sp.add_argument("-o", "--output", required=True, help="FILE.svg or FILE.png")
    sp.set_defaults(func=cmd_draw)

    from .sweep import add_sweep_parser
    add_sweep_parser(sub)

    # The mooring studies' own parser is built only when the command is ``mooring``: start-up
    # imports only what the command needs (the mooring package loads numpy and its tables).
    mp = sub.add_parser("mooring", help="the TR65-79 buoy-mooring studies", add_help=False,
                        prefix_chars="\0")  # every word after "mooring" is for its parser
    mp.add_argument("mooring_args", nargs=argparse.REMAINDER)
    mp.set_defaults(func=cmd_mooring)
    return p


def cmd_mooring(args):
    """``analogsim mooring ...``: parse the rest with the mooring package's parser (same
    program name and messages as one parser would give) and run its command."""
    from .mooring.cli import add_mooring_parser
    parser = argparse.ArgumentParser(prog="analogsim")
    add_mooring_parser(parser.add_subparsers(dest="command", required=True))
    inner = parser.parse_args(["mooring", *args.mooring_args])
    return inner.func(inner)


def main(argv=None):
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return args.func(args)
    except AnalogsimError as err:
        print(f"analogsim: error: {err.one_line()}", file=sys.stderr)
        return EXIT_USER_ERROR
    except KeyboardInterrupt:
        print("analogsim: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:  # `analogsim check ... | head`
        try:
            sys.stdout = open(os.devnull, "w")
        except OSError:
            pass
        return 0


if __name__ == "__main__":
    sys.exit(main())
