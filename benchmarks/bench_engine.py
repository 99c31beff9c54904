"""Time the reference path against the compiled path (single case and a batch of 64).

    python benchmarks/bench_engine.py                 # oscillator, Van der Pol, Lorenz
    python benchmarks/bench_engine.py --duration 20 --batch 64 --repeat 3 division
    python benchmarks/bench_engine.py --base 6798744 --realism pace-231r  # against a commit

Prints, per patch, wall seconds per machine second of each path and the ratios. Everything runs
in one process, one after the other; the compile step (code generation + ``compile``) is timed
apart from the run. The batch varies a setting of each patch across its cases (so the cases
differ in pot settings, and in the automatic RK4 step where that follows).

``--base REV``: the compiled single-case run of each patch is also timed on the engine of git
revision REV (``git archive`` into a temporary directory, run there in a subprocess, CPU time,
best of ``--repeat``) and the ratio this tree / REV printed: below 1 is faster than REV.
``--realism PROFILE``: each patch also runs under that realism profile on the compiled path;
the ratio realistic / ideal is printed with the automatic steps each took (``driver.auto_step``:
the realistic servos are stepped for stability, h wn <= 1; goal: realistic / ideal <= 3).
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


def cpu_best(name, duration, repeat):
    """CPU seconds of the best of ``repeat`` compiled single-case runs (after a first run)."""
    prog = compile_fast(load(name, duration))
    prog.run()
    times = []
    for _ in range(repeat):
        t0 = time.process_time()
        prog.run()
        times.append(time.process_time() - t0)
    return min(times)


def at_revision(rev, names, duration, repeat):
    """``cpu_best`` of every patch on the engine of git revision ``rev`` -> {name: seconds}."""
    import json
    import subprocess
    import tempfile
    with tempfile.TemporaryDirectory() as tmp:
        archive = subprocess.run(["git", "-C", str(ROOT), "archive", rev],
                                 check=True, capture_output=True).stdout
        subprocess.run(["tar", "-x", "-C", tmp], input=archive, check=True)
        code = ("import json, sys; sys.path.insert(0, sys.argv[1]); "
                "import importlib.util as u; s = u.spec_from_file_location('b', sys.argv[1] + "
                "'/benchmarks/bench_engine.py'); b = u.module_from_spec(s); "
                "s.loader.exec_module(b); "
                "print(json.dumps({n: b.cpu_best(n, float(sys.argv[2]), int(sys.argv[3])) "
                "for n in sys.argv[4:]}))")
        # the revision's own copy of this script may predate cpu_best: use this one's
        subprocess.run(["cp", __file__, f"{tmp}/benchmarks/bench_engine.py"], check=True)
        out = subprocess.run([sys.executable, "-c", code, tmp, str(duration), str(repeat),
                              *names], check=True, capture_output=True, text=True,
                             env={**__import__("os").environ, "PYTHONPATH": tmp}).stdout
    return json.loads(out.strip().splitlines()[-1])


def realism_ratio(name, duration, profile, repeat):
    """(ideal CPU s, realistic CPU s, ideal step, realistic step) on the compiled path."""
    from analogsim import realism as rl
    ideal = cpu_best(name, duration, repeat)
    prog = rl.compile(load(name, duration), profile, seed=1)
    prog.run()
    times = []
    for _ in range(repeat):  # as cpu_best: each run takes its automatic step afresh
        t0 = time.process_time()
        prog.run()
        times.append(time.process_time() - t0)
    return ideal, min(times), compile_fast(load(name, duration)).auto_step(), prog.auto_step()


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("patches", nargs="*", default=["oscillator", "vanderpol", "lorenz"])
    ap.add_argument("--duration", type=float, default=10.0, help="machine seconds per run")
    ap.add_argument("--batch", type=int, default=64, help="cases in the batch")
    ap.add_argument("--repeat", type=int, default=3, help="best of this many (compiled runs)")
    ap.add_argument("--reference-repeat", type=int, default=1)
    ap.add_argument("--base", help="also time the compiled runs on this git revision")
    ap.add_argument("--realism", help="also time each patch under this realism profile")
    args = ap.parse_args(argv)
    if args.base or args.realism:
        return compare(args)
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


def compare(args):
    d, names = args.duration, args.patches
    print(f"{d:g} machine seconds per run, CPU seconds, best of {args.repeat}; "
          f"load {' '.join(f'{v:.1f}' for v in __import__('os').getloadavg())}")
    base = at_revision(args.base, names, d, args.repeat) if args.base else {}
    worst = {}
    for name in names:
        now = cpu_best(name, d, args.repeat)
        line = f"{name:<12s} compiled {now:8.4f} s"
        if base:
            r = now / base[name]
            worst["now/base"] = max(worst.get("now/base", 0.0), r)
            line += f"   {args.base} {base[name]:8.4f} s   now/base {r:5.2f}"
        if args.realism:
            ideal, real, h0, h1 = realism_ratio(name, d, args.realism, args.repeat)
            worst["real/ideal"] = max(worst.get("real/ideal", 0.0), real / ideal)
            line += (f"   {args.realism} {real:8.4f} s  real/ideal {real / ideal:6.2f}"
                     f" (steps {h0:.2g} -> {h1:.2g} s)")
        print(line, flush=True)
    goals = {"now/base": 1.0, "real/ideal": 3.0}  # issue 10: none slower; realism <= 3x
    for key, v in worst.items():
        print(f"worst {key} {v:.2f} (goal <= {goals[key]:g})")
    return 0


if __name__ == "__main__":
    sys.exit(main())
