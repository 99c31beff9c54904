#!/usr/bin/env python3
"""A hand-written vectorised numpy/scipy solution of the Phase II perturbation equations.

What a user who skipped the analog machine would write: the TR65-79 perturbation equations
(Appendix, eqs 40 and 52-74, no node-1 higher-order terms: the equations the Figure 29 patch
solves) as array operations over the nodes, integrated by a fixed-step RK4 or by
``scipy.integrate.solve_ivp``. It takes its coefficients from the same CaseModel
(``analogsim.mooring.phase2.case_model``) and nothing else from the package, so it also
cross-checks the model's own right-hand side. ``benchmarks/bench_phase2.py`` times it beside the
emulated machine.

    python tools/phase2_numpy.py --case A --height 50 --period 16 [--periods 3] [--segments 10]

State order: [x'_1..x'_M, y'_1..y'_M, x._1..x._M, y._1..y._M] (ft, ft/s), M = N - 1 moving
nodes; node 0 is the buoy on its ellipse, node N the anchor at rest.
"""
from __future__ import annotations

import argparse
import math
import sys
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))


@dataclass
class Ops:
    """The arrays of one case (segments 1..N, moving nodes 1..M)."""
    a: np.ndarray
    b: np.ndarray
    c: np.ndarray
    jy: np.ndarray          # eq 40 solved: y'' = jy Fy + jk Fx, x'' = jk Fy + jx Fx
    jk: np.ndarray
    jx: np.ndarray
    sp: np.ndarray          # sin, cos of the node's rope angle phi
    cp: np.ndarray
    kN: np.ndarray
    kT: np.ndarray
    Vc: np.ndarray
    qx0: np.ndarray         # the rest-state drag (eqs 58-59)
    qy0: np.ndarray
    H: float
    w: float
    ratio: float
    sense: float
    drag: bool


def ops_from_model(cm) -> Ops:
    """Pull the coefficients of eqs 40, 52-74 out of a CaseModel."""
    D = cm.I * cm.J - cm.K ** 2
    sp, cp = np.sin(cm.phi), np.cos(cm.phi)
    Vr = -cm.Vc                                   # rest: the node still, the water moving
    VT0, VN0 = Vr * sp, Vr * cp
    DN0, DT0 = cm.kN * np.abs(VN0) * VN0, cm.kT * np.abs(VT0) * VT0
    ex = cm.excitation
    return Ops(a=cm.a[1:].copy(), b=cm.b[1:].copy(), c=cm.c[1:].copy(),
               jy=cm.I / D, jk=-cm.K / D, jx=cm.J / D, sp=sp, cp=cp, kN=cm.kN, kT=cm.kT,
               Vc=cm.Vc, qx0=-DN0 * sp + DT0 * cp, qy0=-DN0 * cp - DT0 * sp,
               H=float(ex.height), w=2 * math.pi / float(ex.period), ratio=float(ex.ratio),
               sense=float(ex.sense), drag=bool(cm.drag))


def rhs(t, u, o: Ops):
    M = o.jy.size
    xp, yp, xd, yd = u[:M], u[M:2 * M], u[2 * M:3 * M], u[3 * M:]
    X = np.concatenate(([-0.5 * o.H * math.cos(o.w * t)], xp, [0.0]))
    Y = np.concatenate(([o.sense * 0.5 * o.H / o.ratio * math.sin(o.w * t)], yp, [0.0]))
    dy = Y[:-1] - Y[1:]                           # y'_(n-1) - y'_n, segments 1..N
    dx = X[1:] - X[:-1]                           # x'_n - x'_(n-1)
    gy = o.a * dy + o.b * dx                      # eqs 72-74: segment n's pull on node n
    gx = -(o.b * dy + o.c * dx)
    Fy = gy[:-1] - gy[1:]
    Fx = gx[:-1] - gx[1:]
    if o.drag:
        yr = yd - o.Vc                            # eq 60: velocities relative to the water
        VT = yr * o.sp - xd * o.cp
        VN = yr * o.cp + xd * o.sp
        DN = o.kN * np.abs(VN) * VN               # eqs 53, 54
        DT = o.kT * np.abs(VT) * VT
        Fx = Fx + (-DN * o.sp + DT * o.cp - o.qx0)  # eq 52 minus the rest drag (58, 59)
        Fy = Fy + (-DN * o.cp - DT * o.sp - o.qy0)
    return np.concatenate((xd, yd, o.jk * Fy + o.jx * Fx, o.jy * Fy + o.jk * Fx))


def rk4(o: Ops, u0, t0, h, n):
    """n fixed RK4 steps of size h from (t0, u0); -> the state."""
    u, t = np.array(u0, float), float(t0)
    for _ in range(n):
        k1 = rhs(t, u, o)
        k2 = rhs(t + h / 2, u + h / 2 * k1, o)
        k3 = rhs(t + h / 2, u + h / 2 * k2, o)
        k4 = rhs(t + h, u + h * k3, o)
        u = u + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
        t += h
    return u


def ivp(o: Ops, u0, t0, t1, method="RK45", rtol=1e-6, atol=1e-6):
    from scipy.integrate import solve_ivp
    r = solve_ivp(rhs, (t0, t1), u0, method=method, rtol=rtol, atol=atol, args=(o,))
    return r.y[:, -1], r.nfev


def main(argv=None):
    from analogsim.mooring import dynamics as dyn
    from analogsim.mooring import phase2
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--case", default="A")
    ap.add_argument("--height", type=float, default=50.0)
    ap.add_argument("--period", type=float, default=16.0)
    ap.add_argument("--segments", type=int, default=10)
    ap.add_argument("--periods", type=int, default=3)
    a = ap.parse_args(argv)
    cm = phase2.case_model(a.case, a.segments, a.height, a.period)
    cm = cm.with_excitation(ramp_periods=0.0)
    o = ops_from_model(cm)
    P, n = dyn._period_steps(cm)
    u0 = np.zeros(4 * cm.M)
    err = np.max(np.abs(rhs(0.3, u0 + 0.1, o) - dyn.rhs(0.3, u0 + 0.1, cm)))
    print(f"case {a.case}, {cm.N} segments, {a.height:g} ft / {a.period:g} s; "
          f"|rhs - model rhs| = {err:.2g}")
    t0 = time.perf_counter()
    rk4(o, u0, 0.0, P / n, n * a.periods)
    s = (time.perf_counter() - t0) / a.periods
    print(f"RK4, {n} steps per period: {s:.4f} s per wave period")
    t0 = time.perf_counter()
    _, nfev = ivp(o, u0, 0.0, P * a.periods)
    s = (time.perf_counter() - t0) / a.periods
    print(f"solve_ivp RK45 (rtol 1e-6): {s:.4f} s per wave period ({nfev // a.periods} evaluations)")


if __name__ == "__main__":
    main()
