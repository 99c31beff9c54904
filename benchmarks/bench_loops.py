"""Time the patches with algebraic loops (the one loop solver, engine/newton.py) on every path.

    python benchmarks/bench_loops.py                  # this tree
    python benchmarks/bench_loops.py --base 5e76a12   # and against a commit: now/base ratios

Cases: the division example (a high-gain loop through a servo multiplier), the same with the
quotient beyond the reference (P03 at 0.8: the amplifier held at its limit, the active set at
every evaluation), the Phase I mooring statics (loops of 11 members); each on the compiled
single-case path, as a batch of 8 cases and on the reference path. CPU seconds, best of
``--repeat`` after a first run; ``--base REV`` runs this script on the engine of git revision
REV (``git archive`` into a temporary directory, a subprocess) and prints now/base.
"""
from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
import timeit
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]

#: case -> (patch, machine seconds, a pot setting changed from the patch's, or None)
CASES = {
    "division": ("patches/examples/division.yaml", 20.0, None),
    "division held": ("patches/examples/division.yaml", 20.0, ("P03", 0.8)),
    "static_4seg": ("patches/mooring/static_4seg.yaml", 14.0, None),
    "static_10seg": ("patches/mooring/static_10seg.yaml", 14.0, None),
}


def _load(root, case):
    import analogsim
    path, duration, pot = CASES[case]
    p = analogsim.load(Path(root) / path)
    p.run.duration = duration
    if pot:
        p.components[pot[0]].set_param("setting", pot[1])
    return p


def _cpu(fn, repeat):
    fn()  # the first run builds the program
    return min(timeit.repeat(fn, timer=time.process_time, number=1, repeat=repeat))


def times(root, repeat):
    """{"case path": CPU seconds} on the engine found on sys.path, patches under root."""
    from analogsim.engine import compile_fast, compile_patch, run_batch
    out = {}
    for case in CASES:
        fast = compile_fast(_load(root, case))
        out[f"{case} compiled"] = _cpu(fast.run, repeat)
        batch = [_load(root, case) for _ in range(8)]
        out[f"{case} batch of 8"] = _cpu(lambda: run_batch(batch), 1)
        out[f"{case} reference"] = _cpu(compile_patch(_load(root, case)).run, 1)
    return out


def at_revision(rev, repeat):
    with tempfile.TemporaryDirectory() as tmp:
        archive = subprocess.run(["git", "-C", str(ROOT), "archive", rev], check=True,
                                 capture_output=True).stdout
        subprocess.run(["tar", "-x", "-C", tmp], input=archive, check=True)
        out = subprocess.run([sys.executable, __file__, "--json", "--root", tmp,
                              "--repeat", str(repeat)], check=True, capture_output=True,
                             text=True, env={**os.environ, "PYTHONPATH": tmp}).stdout
    return json.loads(out.strip().splitlines()[-1])


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--base", help="also time the engine of this git revision")
    ap.add_argument("--root", default=str(ROOT), help=argparse.SUPPRESS)
    ap.add_argument("--json", action="store_true", help=argparse.SUPPRESS)
    args = ap.parse_args(argv)
    if args.json:  # the --base subprocess: the figures only
        print(json.dumps(times(args.root, args.repeat)))
        return 0
    sys.path.insert(0, str(ROOT))
    base = at_revision(args.base, args.repeat) if args.base else {}
    now = times(args.root, args.repeat)
    print(f"CPU seconds, best of {args.repeat}; load "
          f"{' '.join(f'{v:.1f}' for v in os.getloadavg())}")
    for key, t in now.items():
        line = f"{key:<28s} {t:8.4f} s"
        if key in base:
            line += f"   {args.base} {base[key]:8.4f} s   now/base {t / base[key]:5.2f}"
        print(line)
    return 0


if __name__ == "__main__":
    sys.exit(main())
