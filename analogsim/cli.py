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

import numpy as np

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
    """The end-of-run summary: inventory, overload lamps (with what each input asked for),
    scaling check (peak |V| % of every amplifier), and the peaks of every other output
    (servo-multiplier and resolver cups, comparators, sources; pots left out) at the record
    points."""
    from .overloads import asked_for
    lines = [f"{patch.title or patch.file}: {len(result.t)} samples, "
             f"{result.t[-1]:.6g} machine s ({result.t_problem[-1]:.6g} {patch.problem_time_unit})"]
    if result.stopped_by:
        lines.append(f"HOLD by comparator {result.stopped_by} at t = {result.t[-1]:.6g} s")
    hold_on = getattr(patch.run, "hold_on", None)
    if hold_on and not result.stopped_by:
        comp = patch.components[hold_on]
        port = "state" if "state" in comp.outputs else comp.default_output
        trace = result.signals.get(f"{hold_on}.{port}")
        if trace is not None and len(trace) and trace[0] > 0:
            lines.append(f"hold_on {hold_on} was at {trace[0]:+.0f} V from t = 0: HOLD fires "
                         f"when it turns to +100 V, and it never did")
    lines.append("Inventory used:")
    for res, used, avail in patch.machine.inventory(patch):
        if used:
            lines.append(f"  {res:<20s} {used:4d} of {avail if avail is not None else '-'}")
    if result.overloads:
        lines.append(f"OVERLOAD lamps: {len(result.overloads)}")
        for o in result.overloads:
            lines.append(f"  {o.signal:<14s} first at {o.first_time:.6g} s, over for "
                         f"{o.time_over:.6g} s, asked for {asked_for(patch, result, o):.4g} V")
    else:
        lines.append("Overload lamps: none")
    lines.append("Peak |V| per amplifier (% of reference):")
    for name, pct in sorted(result.peak_percent().items()):
        note = "  overload" if pct > 100.0 + 1e-9 else ("  low (< 10 %)" if pct < 10.0 else "")
        lines.append(f"  {name:<14s} {pct:7.2f}{note}")
    skip = {n for n, c in patch.components.items() if c.type_name in ("reference", "pot")}
    used = {f"{w.src}.{w.src_port}" for w in patch.wires}
    others = {k: v for k, v in result.signals.items()
              if k not in result.peaks and k.split(".")[0] not in skip and k in used}
    if others:
        lines.append("Peak |V| of the other outputs in use (servo and resolver cups, "
                     "comparators, sources; % of reference, at the record points):")
        for name in sorted(others):
            pct = 100.0 * float(np.max(np.abs(others[name]))) / result.v_ref
            lines.append(f"  {name:<14s} {pct:7.2f}")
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
    from .draw import draw_panel, draw_patch, draw_sheets, has_sheets
    patch = _load(args)
    out = Path(args.output)
    if out.suffix.lower() not in (".svg", ".png", ".pdf"):
        raise PatchError(f"draw writes .svg, .png or .pdf, not {out.suffix or 'no suffix'}",
                         file=str(out), field="-o")
    if args.panel:
        written = draw_panel(patch, out)
    elif out.suffix.lower() == ".pdf" or (has_sheets(patch) and not args.whole):
        written = draw_sheets(patch, out)
    else:
        draw_patch(patch, out)
        written = [out]
    for path in written:
        print(f"wrote {path}")
    return 0


def cmd_examples(args):
    """``analogsim examples [list|copy DIR]``: the patches installed with the package."""
    from .examples import copy_examples, list_examples
    if args.action == "copy":
        if not args.dir:
            raise PatchError("examples copy needs a folder: analogsim examples copy DIR",
                             field="DIR")
        for path in copy_examples(args.dir):
            print(f"wrote {path}")
        return 0
    if args.dir:
        raise PatchError(f"examples list takes no folder (got {args.dir!r})", field="DIR")
    rows = list_examples()
    width = max(len(n) for n, _ in rows)
    for name, title in rows:
        print(f"{name:<{width}s}  {title}")
    return 0


def add_examples_parser(sub):
    sp = sub.add_parser("examples", help="list the example and mooring patches, or copy them")
    sp.add_argument("action", nargs="?", default="list", choices=["list", "copy"])
    sp.add_argument("dir", nargs="?", metavar="DIR", help="with copy: the folder to copy into")
    sp.set_defaults(func=cmd_examples)


def add_realism_args(sp):
    """``--realism PROFILE --seed N``: the machine as it really was (run, mooring static and
    dynamic)."""
    sp.add_argument("--realism", default="ideal", metavar="PROFILE",
                    help="ideal (default) or pace-231r, or a profile YAML: the machine's "
                         "imperfections (docs/realism.md)")
    sp.add_argument("--seed", type=int, default=None,
                    help="seed of the realism profile's noise and offsets (repeatable runs)")


def build_parser():
    from . import __version__
    p = argparse.ArgumentParser(prog="analogsim",
                                description="An emulated EAI PACE 231-R analog computer.")
    p.add_argument("--version", action="version", version=f"analogsim {__version__}")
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
    add_realism_args(sp)
    sp.add_argument("--reference", action="store_true",
                    help="run the reference (component-by-component) path, not the compiled one")
    sp.set_defaults(func=cmd_run)

    sp = sub.add_parser("check", help="validate, inventory and static check")
    common(sp)
    sp.set_defaults(func=cmd_check)

    sp = sub.add_parser("draw", help="draw the patch as a block diagram")
    common(sp)
    sp.add_argument("-o", "--output", required=True,
                    help="FILE.pdf (every sheet, one page each), FILE.svg or FILE.png (a patch "
                         "with template instances: one file per sheet, FILE-01-overview.svg, "
                         "...)")
    sp.add_argument("--whole", action="store_true",
                    help="draw the whole patch as one diagram, not as sheets")
    sp.add_argument("--panel", action="store_true",
                    help="the PACE 231-R patch board as corded: amplifiers and pots in their "
                         "places, every cord")
    sp.set_defaults(func=cmd_draw)

    from .sweep import add_sweep_parser
    add_sweep_parser(sub)
    add_examples_parser(sub)

    from .console import add_console_parser  # the console (issue 14): its own block
    add_console_parser(sub)

    from .scaling.cli import add_scaling_parsers  # analogsim scale, analogsim compare
    add_scaling_parsers(sub)

    try:
        from .mooring.cli import add_mooring_parser
    except ImportError:
        pass
    else:
        add_mooring_parser(sub)
    return p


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
