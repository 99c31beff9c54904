"""Start-up cost of the ``analogsim`` command: each command's wall time in a fresh interpreter
against the bare interpreter and against ``import numpy`` (ratios measured in this one run).

    python benchmarks/bench_startup.py [--repeat 5]

The "eager" row imports what every command loaded before the CLI imported lazily (the mooring
package's Phase II module, the engine, the patch loader), for comparison.
"""
from __future__ import annotations

import argparse
import os
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
OSC = str(ROOT / "patches" / "examples" / "oscillator.yaml")

ROWS = [
    ("python -c pass", ["-c", "pass"]),
    ("python -c 'import numpy'", ["-c", "import numpy"]),
    ("eager imports (before)", ["-c", "import analogsim.mooring.phase2, analogsim.engine, "
                                      "analogsim.patch, analogsim.sweep"]),
    ("analogsim --help", ["-m", "analogsim.cli", "--help"]),
    ("analogsim check oscillator", ["-m", "analogsim.cli", "check", OSC]),
    ("analogsim run oscillator", ["-m", "analogsim.cli", "run", OSC]),
    ("analogsim mooring --help", ["-m", "analogsim.cli", "mooring", "--help"]),
]


def wall(argv, repeat):
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    best = float("inf")
    for _ in range(repeat):
        t0 = time.perf_counter()
        subprocess.run([sys.executable, *argv], env=env, cwd=ROOT, check=True,
                       stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        best = min(best, time.perf_counter() - t0)
    return best


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=5, help="runs per row (the best is kept)")
    args = ap.parse_args(argv)
    times = {name: wall(a, args.repeat) for name, a in ROWS}
    bare, npy = times["python -c pass"], times["python -c 'import numpy'"]
    print(f"load {os.getloadavg()[0]:.2f}; best of {args.repeat}")
    print(f"{'command':<30s} {'s':>7s} {'/ bare':>7s} {'/ numpy':>8s}")
    for name, t in times.items():
        print(f"{name:<30s} {t:7.3f} {t / bare:7.2f} {t / npy:8.2f}")


if __name__ == "__main__":
    main()
