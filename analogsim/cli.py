"""The ``analogsim`` command: run, check and draw patch files (and the mooring studies).

Everything printed on failure is one line on stderr: a mistake a user can make (a bad file, a
bad option, an output that cannot be written, a full disk) names the file, the component and
the field, with exit status 2; the program's own failure says so, with exit status 1, and
leaves its traceback in a log file it names (``crash_log_dir``). Never a traceback on the
terminal.
"""
from __future__ import annotations

import argparse
import datetime
import os
import sys
import tempfile
import traceback
from pathlib import Path

import numpy as np

from .budget import add_budget_options
from .errors import AnalogsimError, PatchError
from .output import OutputDir, check_output_dir, check_output_file  # noqa: F401 (OutputDir)

EXIT_USER_ERROR = 2
EXIT_PROGRAM_ERROR = 1
#: --set values longer than this are refused before they are read as numbers.
MAX_SET_VALUE_LENGTH = 100


def _parse_sets(items):
    out = {}
    for item in items or []:
        if "=" not in item:
            raise PatchError(f"--set expects NAME=VALUE, got {item!r}", field="--set")
        name, value = item.split("=", 1)
        name = name.strip()
        text = value.strip()
        if len(text) > MAX_SET_VALUE_LENGTH:
            raise PatchError(f"--set {name}: a value of {len(text)} characters is not a number "
                             f"this machine can set (at most {MAX_SET_VALUE_LENGTH})",
                             field=name)
        try:
            num = int(text) if text.lstrip("+-").isdigit() else float(text)
            finite = float(num) not in (float("inf"), float("-inf")) and num == num
        except (ValueError, OverflowError):
            raise PatchError(f"--set {name}: {value!r} is not a number", field=name) from None
        if not finite:
            raise PatchError(f"--set {name}: {value!r} is not a finite number", field=name)
        out[name] = num
    return out


def _load(args):
    from .patch import load_patch
    kwargs = {}
    if getattr(args, "machine", None):
        kwargs["machine"] = args.machine
    return load_patch(args.patch, overrides=_parse_sets(getattr(args, "set", None)), **kwargs)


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
        for r in getattr(patch, "regenerative", None) or []:
            lines.append(f"  REGENERATIVE {r.text()}")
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
    from .budget import Budget
    from .engine import compile_fast, compile_patch
    from .engine.stability import mark
    from .recorders import write_all
    if args.out:
        check_output_dir(args.out)  # a file or an unwritable place: refused before the run
    budget = Budget.from_args(args)
    patch = _load(args)
    patch.machine.check_fits(patch)
    budget.check_run(patch, args.method)  # steps, records, cycles, memory: before any of it
    realism = getattr(args, "realism", None) or "ideal"
    if realism != "ideal":
        from . import realism as real
        profile = real.load_profile(realism)
        with budget.guard():
            result = real.run(patch, profile, seed=args.seed, method=args.method,
                              fast=not getattr(args, "reference", False))
    else:
        program = compile_patch(patch) if getattr(args, "reference", False) else \
            compile_fast(patch)
        result = budget.run(program, method=args.method)
    mark(result)  # a regenerative high-gain loop: its amplifier's lamp, as on the machine
    if args.out:
        with OutputDir(args.out) as tmp:
            write_all(result, tmp)
    print("\n".join(summary_lines(patch, result)))
    print(f"engine: {result.path}", file=sys.stderr)  # which path ran (stdout: the machine's)
    return 0


def cmd_check(args):
    from .checking import check_patch
    patch = _load(args)
    patch.machine.check_fits(patch)  # the one-line refusal, before the loops are analysed
    report = check_patch(patch)
    print("\n".join(report.lines()))
    return 0


def cmd_draw(args):
    from .draw import draw_panel, draw_patch, draw_sheets, has_sheets
    patch = _load(args)
    out = Path(args.output)
    if out.suffix.lower() not in (".svg", ".png", ".pdf"):
        raise PatchError(f"draw writes .svg, .png or .pdf, not {out.suffix or 'no suffix'}",
                         file=str(out), field="-o")
    check_output_file(out)
    patch.machine.check_fits(patch)  # a patch that does not fit is refused before it is laid out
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
    sp.add_argument("--seed", type=_seed, default=None,
                    help="seed of the realism profile's noise and offsets (repeatable runs)")


def _seed(text):
    from .realism.profile import check_seed
    try:
        return check_seed(text)
    except ValueError as exc:
        raise argparse.ArgumentTypeError(str(exc)) from None


class OneLineParser(argparse.ArgumentParser):
    """argparse, with its refusals as one line (``analogsim: error: ...``) and exit status 2
    instead of the usage text and the message."""

    def error(self, message):
        sub = self.prog.split(" ", 1)[1] if " " in self.prog else ""
        where = f"{sub}: " if sub else ""
        print(f"analogsim: error: {where}{' '.join(message.split())} (see analogsim "
              f"{sub + ' ' if sub else ''}--help)", file=sys.stderr)
        sys.exit(EXIT_USER_ERROR)


def build_parser():
    from . import __version__
    p = OneLineParser(prog="analogsim",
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
    add_budget_options(sp)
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

    # The mooring studies' own parser is built only when the command is ``mooring``: start-up
    # imports only what the command needs (the mooring package loads numpy and its tables).
    mp = sub.add_parser("mooring", help="the TR65-79 buoy-mooring studies", add_help=False,
                        prefix_chars="\0")  # every word after "mooring" is for its parser
    mp.add_argument("mooring_args", nargs=argparse.REMAINDER)
    mp.set_defaults(func=cmd_mooring)
    return p


def _error_line(text):
    print(f"analogsim: error: {' '.join(str(text).split())}", file=sys.stderr)


def _quiet_stdout():
    """After stdout failed (a closed pipe, a full disk): nothing more goes to it, and the
    interpreter's own flush at exit has nothing left to fail on."""
    try:
        sys.stdout = open(os.devnull, "w")
    except OSError:
        pass


def cmd_mooring(args):
    """``analogsim mooring ...``: parse the rest with the mooring package's parser (same
    program name and messages as one parser would give) and run its command."""
    from .mooring.cli import add_mooring_parser
    parser = argparse.ArgumentParser(prog="analogsim")
    add_mooring_parser(parser.add_subparsers(dest="command", required=True))
    inner = parser.parse_args(["mooring", *args.mooring_args])
    return inner.func(inner)


def main(argv=None):
    """Run one command; a user's mistake (AnalogsimError) and an environment failure (an
    OSError with an errno: a full disk, no permission) are one line and exit status 2. Any
    other exception propagates (``program`` turns it into one line and a log file)."""
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        status = args.func(args)
        sys.stdout.flush()
        return status
    except AnalogsimError as err:
        _error_line(err.one_line())
        return EXIT_USER_ERROR
    except KeyboardInterrupt:
        print("analogsim: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:  # `analogsim check ... | head`
        _quiet_stdout()
        return 0
    except OSError as exc:
        if exc.errno is None:
            raise
        what = exc.filename if exc.filename is not None else "the output"
        reason = "no space left on the device" if exc.errno == 28 else (exc.strerror or exc)
        _quiet_stdout()
        _error_line(f"cannot write to {what}: {reason}")
        return EXIT_USER_ERROR


def crash_log_dir():
    """Where ``program`` leaves the traceback of the program's own failure: $ANALOGSIM_LOG_DIR,
    else ~/.cache/analogsim, else the temporary folder."""
    for cand in (os.environ.get("ANALOGSIM_LOG_DIR"),
                 os.path.join(os.environ.get("XDG_CACHE_HOME") or
                              os.path.join(os.path.expanduser("~"), ".cache"), "analogsim"),
                 tempfile.gettempdir()):
        if not cand:
            continue
        try:
            os.makedirs(cand, exist_ok=True)
            if os.access(cand, os.W_OK):
                return cand
        except OSError:
            continue
    return None


def _write_crash_log(exc, argv):
    folder = crash_log_dir()
    if folder is None:
        return None
    stamp = datetime.datetime.now().strftime("%Y%m%d-%H%M%S")
    try:
        fd, path = tempfile.mkstemp(prefix=f"crash-{stamp}-", suffix=".log", dir=folder)
        with os.fdopen(fd, "w", encoding="utf-8") as fh:
            fh.write(f"analogsim {' '.join(argv)}\n")
            fh.writelines(traceback.format_exception(exc))
        return path
    except OSError:
        return None


def program(argv=None):
    """The ``analogsim`` program: ``main``, and for the program's own failure (a bug, memory
    exhausted) one line naming the log file that holds the traceback, and exit status 1."""
    argv = sys.argv[1:] if argv is None else list(argv)
    try:
        return main(argv)
    except SystemExit:
        raise
    except MemoryError as exc:
        log = _write_crash_log(exc, argv)
        _error_line(f"out of memory (a limit the budgets did not foresee; please report it)"
                    + (f"; traceback in {log}" if log else ""))
        return EXIT_PROGRAM_ERROR
    except BaseException as exc:  # noqa: BLE001 - the last line of defence
        if isinstance(exc, KeyboardInterrupt):
            print("analogsim: interrupted", file=sys.stderr)
            return 130
        log = _write_crash_log(exc, argv)
        text = " ".join(f"{type(exc).__name__}: {exc}".split())[:300]
        _error_line(f"internal error ({text}); this is a fault of analogsim, please report it"
                    + (f"; traceback in {log}" if log else ""))
        return EXIT_PROGRAM_ERROR


if __name__ == "__main__":
    sys.exit(program())
