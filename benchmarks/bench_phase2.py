"""TR65-79 Phase II on the emulated machine against a hand-written numpy/scipy solution.

    python benchmarks/bench_phase2.py                 # Case A, 10 segments, 50 ft / 16 s
    python benchmarks/bench_phase2.py --segments 4,10,20,40 --repeat 3
    python benchmarks/bench_phase2.py --quick         # fewer repeats, no 40-segment circuit

Prints seconds per simulated wave period (16 s of problem time) of

* the machine, compiled: the generated array program (for these patches the matrix form of
  ``engine/vector.py``), and the same with the matrix form off (the generated scalar code);
* the machine, component by component (the reference path), one period;
* ``tools/phase2_numpy.py``: the perturbation equations written by hand in numpy, fixed-step
  RK4 at the model's stable step, and ``scipy.integrate.solve_ivp`` (RK45, rtol 1e-6);
* the model's own matrix-assembled right-hand side (``dynamics.rhs_fast``), RK4;

and the ratios against the hand-written RK4. Then the cost per wave period against the number
of segments (4, 10, 20, 40; 20 and 40 on the hypothetical larger consoles). Everything runs in
one process, one after the other; each time is the best of ``--repeat`` runs. The one-off
costs (digital pre-run and scaling, patch generation, code generation) are printed apart.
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
sys.path.insert(0, str(ROOT / "tools"))

from analogsim.engine import compile_fast, compile_patch  # noqa: E402
from analogsim.engine.driver import Driver  # noqa: E402
from analogsim.mooring import dynamics as dyn  # noqa: E402
from analogsim.mooring import phase2  # noqa: E402

import phase2_numpy as hand  # noqa: E402

sys.path.insert(0, str(ROOT / "benchmarks"))
from bench_engine import best  # noqa: E402


def machine_period(dsg, vector=True, periods=1, native=True):
    """Seconds per wave period of the compiled machine (after RESET, from the pre-run ICs);
    ``native``: the matrix form's segments on the native backend where numba is installed."""
    patch = phase2.load_design_patch(dsg)
    t0 = time.perf_counter()
    prog = compile_fast(patch)
    prog.use_vector = None if vector else False
    prog.use_native = None if native else False
    x, LS, rec = prog.start()
    prog.vector()                     # the matrix form is built on first use: one-off
    prog.ns["evald"]                  # so is the scalar program's evaluation
    setup = time.perf_counter() - t0
    t = 0.0
    t0 = time.perf_counter()
    for _ in range(periods):
        t, x = prog.advance(t, x, dsg.machine_period, LS, rec, dsg.step)
    used = prog.vector() is not None
    return (time.perf_counter() - t0) / periods, setup, used


def reference_period(dsg):
    patch = phase2.load_design_patch(dsg)
    drv = Driver(compile_patch(patch))
    x, lamps, rec = drv.start()
    t0 = time.perf_counter()
    drv.advance(0.0, x, dsg.machine_period, lamps, rec, dsg.step)
    return time.perf_counter() - t0


def hand_periods(cm, repeat, periods=1):
    cm = cm.with_excitation(ramp_periods=0.0)
    o = hand.ops_from_model(cm)
    P, n = dyn._period_steps(cm)
    u0 = np.zeros(4 * cm.M)
    rk = best(lambda: hand.rk4(o, u0, 0.0, P / n, n * periods), repeat) / periods
    ivp = best(lambda: hand.ivp(o, u0, 0.0, P * periods), repeat) / periods
    fast = best(lambda: dyn.rk4(cm, 0.0, u0, P / n, n * periods), repeat) / periods
    return rk, ivp, fast, n


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--case", default="A")
    ap.add_argument("--height", type=float, default=50.0)
    ap.add_argument("--period", type=float, default=16.0)
    ap.add_argument("--segments", default="4,10,20,40", help="segment counts for the scaling table")
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--no-reference", action="store_true", help="skip the component-by-component path")
    ap.add_argument("--quick", action="store_true", help="repeat 1, segments 4,10,20")
    a = ap.parse_args(argv)
    if a.quick:
        a.repeat, a.segments = 1, "4,10,20"
    segs = [int(v) for v in a.segments.split(",") if v]
    print(f"{os.cpu_count()} cores, load average {os.getloadavg()[0]:.2f}; "
          f"case {a.case}, {a.height:g} ft / {a.period:g} s")

    # -- the flagship: ten segments -------------------------------------------------------------
    t0 = time.perf_counter()
    dsg = phase2.design(a.case, a.height, a.period, 10, ic="prerun")
    t_design = time.perf_counter() - t0
    print(f"one-off: design (digital pre-run, scaling) {t_design:.2f} s; "
          f"RK4 {dsg.steps_per_period} steps per period")
    vec = min(machine_period(dsg, True)[0] for _ in range(a.repeat))
    _, setup, used = machine_period(dsg, True)
    sca = min(machine_period(dsg, False)[0] for _ in range(a.repeat))
    ref = None if a.no_reference else reference_period(dsg)
    rk, ivp, fast, n = hand_periods(dsg.cm, a.repeat)
    print(f"one-off: patch load, code generation and compile, matrix form, RESET {setup:.2f} s")
    rows = [("machine, compiled (matrix form)" if used else "machine, compiled", vec),
            ("machine, compiled (scalar code)", sca)]
    if ref is not None:
        rows.append(("machine, component by component", ref))
    rows += [(f"hand-written numpy, RK4 ({n} steps)", rk),
             ("hand-written, scipy solve_ivp RK45", ivp),
             ("model's matrix rhs (dynamics.rhs_fast), RK4", fast)]
    print(f"\nseconds per wave period, ten segments ({a.period:g} s of problem time)")
    print(f"{'':46s} {'s/period':>9s} {'x hand RK4':>11s}")
    for name, v in rows:
        print(f"{name:46s} {v:9.4f} {v / rk:11.2f}")

    # -- cost against size ------------------------------------------------------------------------
    print("\nseconds per wave period against the number of segments")
    print(f"{'segments':>8s} {'machine':>9s} {'hand RK4':>9s} {'ratio':>6s} {'amps':>5s} "
          f"{'console':>16s} {'design s':>9s}")
    for N in segs:
        t0 = time.perf_counter()
        d = dsg if N == 10 else phase2.design(a.case, a.height, a.period, N, ic="prerun")
        td = t_design if N == 10 else time.perf_counter() - t0
        m = min(machine_period(d, True)[0] for _ in range(a.repeat))
        h = hand_periods(d.cm, a.repeat)[0]
        p = phase2.load_design_patch(d)
        amps = sum(c.resources.get("amplifier", 0) for c in p.components.values())
        print(f"{N:8d} {m:9.4f} {h:9.4f} {m / h:6.2f} {amps:5d} {phase2.machine_for(N):>16s} "
              f"{td:9.1f}")


if __name__ == "__main__":
    main()
