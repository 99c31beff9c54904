"""The emulated machine against MoorDyn on a 10-segment deep-sea line, per simulated second.

    python benchmarks/bench_moordyn.py [--seconds 64] [--dtm 0.001] [--repeat 3]

MoorDyn (C++, a full nonlinear lumped-mass model, the `moordyn` Python package; an optional
benchmark extra: ``pip install '.[bench]'``) integrates one line of ten segments, 18,000 ft of
1/2-in steel wire from the anchor to a fairlead moved as the buoy of TR65-79 Case A at 50 ft /
16 s. The emulator runs the Case A, 10-segment Figure 29 patch at the same wave. Both are timed
in this process, one after the other, best of ``--repeat``; the line printed last is the ratio
(emulator / MoorDyn, wall seconds per simulated second). Without the package the benchmark says
so and exits 0.

The two models are not the same physics (MoorDyn: absolute coordinates, large motions, seabed;
the report's circuit: perturbation equations about the static shape); the figure compared is
the cost of one simulated second of a 10-segment line, which is what a user choosing a tool
weighs.
"""
from __future__ import annotations

import argparse
import math
import os
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "benchmarks"))
FT = 0.3048
#: 1/2-in steel wire rope: mass in air (kg/m), axial stiffness EA (N); diameter (m).
STEEL_MASS_KG_M = 0.68
STEEL_EA_N = 1.0e7
STEEL_DIAMETER_M = 0.0127
DEPTH_M = 18000 * FT
#: unstretched length and fairlead offset giving a top tension of the order of Case A's 10,000 lb
LINE_LENGTH_M = 1.02 * DEPTH_M
FAIRLEAD_OFFSET_M = 900.0
SEGMENTS = 10

INPUT = """--------------------- MoorDyn Input File -------------------------------------
analogsim benchmark: a {segments}-segment deep-sea line (TR65-79 Case A geometry)
----------------------- LINE TYPES ------------------------------------------
TypeName   Diam    Mass/m     EA     BA/-zeta    EI    Cd     Ca    CdAx    CaAx
(name)     (m)     (kg/m)     (N)    (N-s/-)     (-)   (-)    (-)   (-)     (-)
steel      {d}     {m}        {ea}   -1.0        0     1.8    1.0   0.02    0.0
---------------------- POINTS --------------------------------
ID   Attachment  X       Y     Z      Mass   Volume  CdA    CA
(#)   (-)        (m)     (m)   (m)    (kg)   (m^3)   (m^2)  (-)
1     Fixed      0       0     {zb}   0      0       0      0
2     Coupled    {xf}    0     0      0      0       0      0
---------------------- LINES --------------------------------------
ID    LineType   AttachA  AttachB  UnstrLen  NumSegs  LineOutputs
(#)   (name)     (#)      (#)      (m)       (-)      (-)
1     steel      1        2        {length}  {segments}  -
---------------------- OPTIONS -----------------------------------------
{dtm}    dtM
3.0e6    kb
3.0e5    cb
9.81     g
1025     rho
{depth}  WtrDpth
0        TmaxIC
------------------------- OUTPUTS --------------------------------
END
"""


class _Quiet:
    """MoorDyn's C++ core prints every step on the process's standard output: silence fd 1."""

    def __enter__(self):
        sys.stdout.flush()
        self.saved = os.dup(1)
        self.null = os.open(os.devnull, os.O_WRONLY)
        os.dup2(self.null, 1)

    def __exit__(self, *exc):
        os.dup2(self.saved, 1)
        os.close(self.saved)
        os.close(self.null)
        return False


def moordyn_seconds(seconds, dtm, height_ft=50.0, period=16.0, coupling=0.01):
    """Wall seconds per simulated second of MoorDyn on the line, or None without the package."""
    try:
        import moordyn
    except ImportError:
        return None
    text = INPUT.format(segments=SEGMENTS, d=STEEL_DIAMETER_M, m=STEEL_MASS_KG_M, ea=STEEL_EA_N,
                        zb=-DEPTH_M, xf=FAIRLEAD_OFFSET_M, length=LINE_LENGTH_M, dtm=dtm,
                        depth=DEPTH_M)
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "line.txt"
        path.write_text(text)
        with _Quiet():
            return _moordyn_run(moordyn, path, seconds, height_ft, period, coupling)


def _moordyn_run(moordyn, path, seconds, height_ft, period, coupling):
    system = moordyn.Create(str(path))
    try:
        x = [FAIRLEAD_OFFSET_M, 0.0, 0.0]
        moordyn.Init(system, x, [0.0, 0.0, 0.0])
        a, w = 0.5 * height_ft * FT, 2 * math.pi / period
        steps = int(round(seconds / coupling))
        t0 = time.perf_counter()
        for k in range(steps):
            t = k * coupling
            x = [FAIRLEAD_OFFSET_M + a * math.cos(w * t), 0.0, a * math.sin(w * t)]
            v = [-a * w * math.sin(w * t), 0.0, a * w * math.cos(w * t)]
            moordyn.Step(system, x, v, t, coupling)
        return (time.perf_counter() - t0) / seconds
    finally:
        moordyn.Close(system)


def machine_seconds(periods=4, case="A", height=50.0, period=16.0):
    """Wall seconds per simulated (problem) second of the emulated machine's OPERATE."""
    from bench_phase2 import machine_period
    from analogsim.mooring import phase2
    dsg = phase2.design(case, height, period, SEGMENTS, ic="prerun")
    per_period = machine_period(dsg, True, periods=periods)[0]
    return per_period / period


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--seconds", type=float, default=64.0, help="simulated seconds for MoorDyn")
    ap.add_argument("--dtm", type=float, default=0.001, help="MoorDyn's internal step (s)")
    ap.add_argument("--repeat", type=int, default=3)
    a = ap.parse_args(argv)
    print(f"{os.cpu_count()} cores, load average {os.getloadavg()[0]:.2f}")
    md = moordyn_seconds(a.seconds, a.dtm)
    if md is None:
        print("moordyn is not installed (pip install moordyn, or '.[bench]'): MoorDyn skipped")
        return 0
    md = min([md] + [moordyn_seconds(a.seconds, a.dtm) for _ in range(a.repeat - 1)])
    em = min(machine_seconds() for _ in range(a.repeat))
    print(f"{'':44s} {'ms per simulated s':>19s}")
    print(f"{'MoorDyn, 10 segments, dtM = %g s' % a.dtm:44s} {1e3 * md:19.2f}")
    print(f"{'emulated machine, Case A 10 segments, OPERATE':44s} {1e3 * em:19.2f}")
    print(f"ratio emulator / MoorDyn: {em / md:.2f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
