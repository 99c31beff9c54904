"""The native backend (engine/native.py) against the numpy paths and the peers, in one process.

    python benchmarks/bench_native.py [--repeat 3] [--segments 4,10,20,40] [--skip-process]

1. Size scaling: seconds per wave period (Case A, 50 ft / 16 s) of the machine's RK4 on the
   native backend and on the numpy matrix form, and of the hand-written numpy RK4
   (``tools/phase2_numpy.py``), at 4, 10, 20 and 40 segments.
2. Case A, 10 segments, 50 ft / 16 s, 12 periods as a whole process (a warm cache: the same
   command run once before; numba's machine code, the compiled program, the valid-document
   marker and Python's byte-code cached): ``analogsim mooring dynamic ... --periods 12``
   against ``python tools/phase2_numpy.py --periods 12`` (which integrates 12 periods by its
   RK4 and 12 by solve_ivp). Wall and CPU seconds of the child processes (CPU time travels
   better on a shared machine), best of ``--repeat``.
3. MoorDyn per simulated second (``benchmarks/bench_moordyn.py``; skipped with a message where
   the ``moordyn`` package is not installed) against the native machine's OPERATE.
"""
from __future__ import annotations

import argparse
import os
import resource
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "benchmarks"))
sys.path.insert(0, str(ROOT / "tools"))

from bench_phase2 import hand_periods, machine_period  # noqa: E402

from analogsim.engine import native  # noqa: E402
from analogsim.mooring import phase2  # noqa: E402

CASE_A = ["-m", "analogsim.cli", "mooring", "dynamic", "--case", "A", "--height", "50",
          "--period", "16", "--periods", "12"]
HAND = [str(ROOT / "tools" / "phase2_numpy.py"), "--periods", "12"]


def child_env():
    """The children's environment: this tree on the path, and Python's byte-code cache on (a
    warm cache includes it, as an installed package has its .pyc files); where the caller turned
    byte-code writing off (PYTHONDONTWRITEBYTECODE), the .pyc files go to a cache folder
    (PYTHONPYCACHEPREFIX) instead of the tree."""
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    if env.pop("PYTHONDONTWRITEBYTECODE", None) and not env.get("PYTHONPYCACHEPREFIX"):
        env["PYTHONPYCACHEPREFIX"] = str(native.cache_dir().parent / "pycache")
    return env


def child(argv):
    """(wall, CPU) seconds of one child process."""
    env = child_env()
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    subprocess.run([sys.executable, *argv], env=env, cwd=ROOT, check=True,
                   stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    wall = time.perf_counter() - t0
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    return wall, cpu


def best_child(argv, repeat):
    runs = [child(argv) for _ in range(repeat)]
    return min(r[0] for r in runs), min(r[1] for r in runs)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--segments", default="4,10,20,40")
    ap.add_argument("--skip-process", action="store_true", help="skip the whole-process rows")
    a = ap.parse_args(argv)
    print(f"{os.cpu_count()} cores, load average {os.getloadavg()[0]:.2f}; numba "
          f"{'installed' if native.available() else 'NOT installed (native rows = numpy)'}")

    print("\n1. seconds per wave period, Case A 50 ft / 16 s (best of %d)" % a.repeat)
    print(f"{'segments':>8s} {'native':>8s} {'numpy MF':>9s} {'hand RK4':>9s} "
          f"{'numpy/native':>13s} {'native/hand':>12s}")
    per10 = None
    for N in [int(v) for v in a.segments.split(",") if v]:
        d = phase2.design("A", 50.0, 16.0, N, ic="prerun")
        machine_period(d, True)                     # the native module compiled or loaded
        nat = min(machine_period(d, True)[0] for _ in range(a.repeat))
        vec = min(machine_period(d, True, native=False)[0] for _ in range(a.repeat))
        hand = hand_periods(d.cm, a.repeat)[0]
        if N == 10:
            per10 = nat
        print(f"{N:8d} {nat:8.4f} {vec:9.4f} {hand:9.4f} {vec / nat:13.1f} {nat / hand:12.3f}")

    if not a.skip_process:
        print(f"\n2. Case A 10 segments, 50 ft / 16 s, 12 periods, whole process "
              f"(best of {a.repeat}; load {os.getloadavg()[0]:.2f})")
        child(CASE_A)                                # warm the caches
        mw, mc = best_child(CASE_A, a.repeat)
        hw, hc = best_child(HAND, a.repeat)
        print(f"{'':40s} {'wall s':>7s} {'CPU s':>7s}")
        print(f"{'analogsim mooring dynamic --periods 12':40s} {mw:7.2f} {mc:7.2f}")
        print(f"{'tools/phase2_numpy.py --periods 12':40s} {hw:7.2f} {hc:7.2f}")
        print(f"ratio machine / hand-written: wall {mw / hw:.2f}, CPU {mc / hc:.2f} "
              f"(goal: at most 0.5)")

    print("\n3. MoorDyn, 10 segments, per simulated second")
    from bench_moordyn import moordyn_seconds
    md = moordyn_seconds(64.0, 0.001)
    if md is None:
        print("moordyn is not installed (pip install moordyn, or '.[bench]'): skipped")
        return 0
    md = min([md] + [moordyn_seconds(64.0, 0.001) for _ in range(a.repeat - 1)])
    if per10 is None:
        d = phase2.design("A", 50.0, 16.0, 10, ic="prerun")
        machine_period(d, True)
        per10 = min(machine_period(d, True)[0] for _ in range(a.repeat))
    em = per10 / 16.0
    print(f"MoorDyn (dtM 0.001 s) {1e3 * md:.2f} ms, machine native OPERATE {1e3 * em:.2f} ms "
          f"per simulated s; ratio machine / MoorDyn {em / md:.2f} (goal: below 1)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
