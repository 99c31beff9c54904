"""The digital pre-run (``phase2.prerun_peaks``: RK4 shooting to the periodic state, the
peaks that scale a Phase II case), compiled (``analogsim.mooring.native``, numba) against the
numpy stages (``dynamics.rhs_fast``), per case, in one process.

    python benchmarks/bench_prerun.py [--repeat 3]

The compiled loop's first call in a process loads it from numba's disk cache (or compiles it
on the very first run); that one-off cost is printed apart.
"""
from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from analogsim.mooring import dynamics as dyn  # noqa: E402
from analogsim.mooring import native, phase2 as p2  # noqa: E402

CASES = [("A", 10, 50.0, 16.0), ("A", 10, 5.0, 8.0), ("H", 10, 15.0, 8.0), ("D", 4, 15.0, 8.0)]


def best(fn, repeat):
    out = float("inf")
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        out = min(out, time.perf_counter() - t0)
    return out


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=3)
    args = ap.parse_args(argv)
    if not native.available():
        print("numba is not installed: only the numpy pre-run exists here")
        return 0
    cm0 = p2.case_model("A", 10, 50.0, 16.0)
    t0 = time.perf_counter()
    dyn.rk4(cm0, 0.0, np.zeros(cm0.nstate), 0.01, 1)
    print(f"load {os.getloadavg()[0]:.2f}; first compiled call (cache load or compile) "
          f"{time.perf_counter() - t0:.2f} s")
    print(f"{'case':<22s} {'numpy s':>8s} {'native s':>9s} {'speed-up':>9s}")
    real = native.available
    for case, seg, H, P in CASES:
        cm = p2.case_model(case, seg, H, P)
        tn = best(lambda: p2.prerun_peaks(cm), args.repeat)
        native.available = lambda: False
        try:
            tr = best(lambda: p2.prerun_peaks(cm), args.repeat)
        finally:
            native.available = real
        print(f"{case} {seg:2d} seg {H:4g} ft/{P:3g} s  {tr:8.3f} {tn:9.3f} {tr / tn:8.1f}x")


if __name__ == "__main__":
    main()
