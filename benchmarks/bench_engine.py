"""Time the reference path against the compiled path (single case and a batch of 64).

    python benchmarks/bench_engine.py                 # oscillator, Van der Pol, Lorenz
    python benchmarks/bench_engine.py --duration 20 --batch 64 --repeat 3 division

Prints, per patch, wall seconds per machine second of each path and the ratios. Everything runs
in one process, one after the other; the compile step (code generation + ``compile``) is timed
apart from the run. The batch varies a setting of each patch across its cases (so the cases
differ in pot settings, and in the automatic RK4 step where that follows).
"""
from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

import analogsim  # noqa: E402
from analogsim.engine import BatchProgram, compile_fast, compile_patch, load_batch  # noqa: E402

#: patch -> (parameter varied over the batch, low, high)
SWEEPS = {
    "oscillator": ("omega", 0.5, 2.0),
    "vanderpol": ("mu", 0.2, 1.0),
    "lorenz": (None, None, None),  # no parameters: the ICs of I01 vary instead
    "spring_mass": ("c", 0.1, 1.0),
    "misscaled": ("omega", 1.0, 3.0),
    "division": ("f", 0.05, 0.3),
    "lag": ("tau", 1.0, 5.0),
}


def load(name, duration, overrides=None):
    p = analogsim.load(ROOT / "patches" / "examples" / f"{name}.yaml", set=overrides)
    p.run.duration = duration
    return p


def batch_patches(name, n, duration):
    path = ROOT / "patches" / "examples" / f"{name}.yaml"
    key, lo, hi = SWEEPS.get(name, (None, None, None))
    if key:
        patches = load_batch(path, [{key: float(v)} for v in np.linspace(lo, hi, n)])
    else:
        patches = load_batch(path, [{}] * n)
        for p, ic in zip(patches, np.linspace(-3.0, 3.0, n)):
            p.components["I01"].set_param("ic", float(ic))
    for p in patches:
        p.run.duration = duration
    return patches


def best(fn, repeat):
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return min(times)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("patches", nargs="*", default=["oscillator", "vanderpol", "lorenz"])
    ap.add_argument("--duration", type=float, default=10.0, help="machine seconds per run")
    ap.add_argument("--batch", type=int, default=64, help="cases in the batch")
    ap.add_argument("--repeat", type=int, default=3, help="best of this many (compiled runs)")
    ap.add_argument("--reference-repeat", type=int, default=1)
    args = ap.parse_args(argv)
    d, n = args.duration, args.batch
    print(f"{d:g} machine seconds per run, batch of {n}; wall seconds per machine second "
          f"(best of {args.repeat}; reference best of {args.reference_repeat})")
    head = (f"{'patch':<12s} {'reference':>10s} {'compiled':>10s} {'ref/comp':>9s} "
            f"{'compile':>8s} {'batch':>10s} {'per case':>10s} {'n*single/batch':>15s}")
    print(head)
    print("-" * len(head))
    for name in args.patches:
        ref_prog = compile_patch(load(name, d))
        t_ref = best(lambda: ref_prog.run(), args.reference_repeat)
        t0 = time.perf_counter()
        fast = compile_fast(load(name, d))
        t_compile = time.perf_counter() - t0
        t_fast = best(lambda: fast.run(), args.repeat)
        bprog = BatchProgram(batch_patches(name, n, d))
        bprog.run()  # first run compiles the batch program
        t_batch = best(lambda: bprog.run(), args.repeat)
        singles = [compile_fast(p) for p in batch_patches(name, n, d)]
        t0 = time.perf_counter()
        for prog in singles:  # the same n cases, one compiled run each
            prog.run()
        t_singles = time.perf_counter() - t0
        print(f"{name:<12s} {t_ref / d:10.4f} {t_fast / d:10.5f} {t_ref / t_fast:8.1f}x "
              f"{t_compile:7.3f}s {t_batch / d:10.4f} {t_batch / d / n:10.6f} "
              f"{t_singles / t_batch:14.1f}x")
    print("ref/comp: reference time / compiled single-case time (one case, default settings);"
          "\nn*single/batch: the n cases run one by one (compiled) / the same n cases as one batch")
    return 0


if __name__ == "__main__":
    sys.exit(main())
