"""The console: a patch run interactively in the browser, as at the machine.

``analogsim console PATCH [--port N] [--realism PROFILE]`` serves one page on 127.0.0.1: the
patch drawn with its overload lamps and live pot settings, the pots as four-digit dials, the
mode buttons RESET / OPERATE / HOLD, rep-op with its period, the time-scale switch, a strip
chart, an X-Y plotter and a DVM, and "save patch". The machine behind it is the emulator's own
compiled program stepped by :mod:`.machine` (the only module here that touches the engine);
:mod:`.server` runs it and feeds the page; :mod:`.savepatch` writes the dialled settings back.
See docs/console.md.
"""
from __future__ import annotations


def add_console_parser(sub):
    """``analogsim console``: its arguments (called by analogsim.cli)."""
    from .. import defaults
    sp = sub.add_parser("console", help="run a patch interactively in the browser")
    sp.add_argument("patch", help="patch file (YAML)")
    sp.add_argument("--set", action="append", metavar="NAME=VALUE",
                    help="set a named parameter of the patch (repeatable)")
    sp.add_argument("--port", type=int, default=defaults.CONSOLE_PORT,
                    help=f"port on 127.0.0.1 (default {defaults.CONSOLE_PORT}; 0: any free port)")
    sp.add_argument("--realism", default="ideal", metavar="PROFILE",
                    help="ideal (default) or pace-231r, or a profile YAML (docs/realism.md)")
    sp.add_argument("--seed", type=int, default=None, help="seed of the realism profile")
    sp.set_defaults(func=cmd_console)


def cmd_console(args):
    from ..cli import _parse_sets
    from ..errors import AnalogsimError
    from .server import serve
    if not 0 <= args.port <= 65535:
        raise AnalogsimError(f"port {args.port} is not a port number (0 to 65535)", field="--port")
    try:
        return serve(args.patch, port=args.port, realism=args.realism, seed=args.seed,
                     overrides=_parse_sets(args.set),
                     announce=lambda line: print(line, flush=True))
    except KeyboardInterrupt:
        print("analogsim console: stopped", flush=True)
        return 0
