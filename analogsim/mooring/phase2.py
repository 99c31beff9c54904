"""Phase II of TR65-79 on the machine: the Figure 29 node circuit, generated as a patch.

The perturbation model (:mod:`analogsim.mooring.dynamics`, ``docs/phase2-model.md``) gives
every coefficient (:class:`~analogsim.mooring.dynamics.CaseModel`); this module turns one case
and one wave (height, period) into a PACE 231-R patch (templates: the node circuit written
once, instantiated per moving node, and the segment difference summers), chooses amplitude
and time scales as a programmer would, runs the machine to its steady periodic state (whole
wave periods in OPERATE until two successive periods' node loops agree), and reduces the X-Y
record of the last period to the report's "Motions of nodes" table and the strip chart of
tensions to the tension table.  ``docs/phase2.md`` describes the circuit.

Signs.  Every amplifier inverts; the circuit is arranged so that every pot is positive.  Node n
carries the sign alpha_n = (-1)^(n+1) (alternating along the rope):

=============  =================================  ==========================================
amplifier      output (volts)                     inputs
=============  =================================  ==========================================
A(10n)   Ay    +alpha s_a y''_n                   4 tension pots, Qy, loop pot K/J from A(10n+3)
A(10n+1) Ax    -alpha s_a x''_n                   4 tension pots, Qx, loop pot K/I from A(10n+2)
A(10n+2)       -alpha s_a y''_n                   inverter of Ay
A(10n+3)       +alpha s_a x''_n                   inverter of Ax
I(4n-3)        +alpha s_v y._n                    A(10n+2)
I(4n-2)        -alpha s_d y'_n                    I(4n-3)
I(4n-1)        -alpha s_v x._n                    A(10n+3)
I(4n)          +alpha s_d x'_n                    I(4n-1)
A(10n+6)       +alpha s_v x._n                    inverter of I(4n-1)
A(10n+4) VN    -alpha s_w V_N                     I(4n-3) (gain 1), A(10n+6) x tan phi, V_c
A(10n+5) VT    -alpha s_w V_T                     I(4n-1) (gain 1), I(4n-3) x tan phi, V_c
SQ(2n-1)       -alpha s_DN D_N                    abs_square of VN
SQ(2n)         -alpha s_DT D_T                    abs_square of VT
A(10n+9)       +alpha s_DN D_N                    inverter of SQ(2n-1)
A(10n+7) Qy    -alpha s_Qy Q'_y                   SQ(2n-1), SQ(2n), rest drag
A(10n+8) Qx    +alpha s_Qx Q'_x                   A(10n+9), SQ(2n), rest drag
A(100+2n-1)    -alpha_n s_dd (y'_(n-1) - y'_n)    segment n: I(4n-6), I(4n-2) (gain r)
A(100+2n)      -alpha_n s_dd (x'_n - x'_(n-1))    segment n: I(4n), I(4n-4) (gain r)
A(130+n)       +alpha_n s_T T'_n                  the two differences of segment n
=============  =================================  ==========================================

with s_w = s_v / cos(phi_n) (the cos phi inputs of VN and VT are then plain gain-1 cords);
the two tan phi_n coefficients are servo-set pots: two cups of servo multiplier SM(n) whose
shaft is held by a reference pot (this keeps the 10-segment patch within 180 pots).
The constants (current V_c, rest-state drag) come from ungrounded pots across +REF/-REF.
The buoy (node 0) is a ``sine_cosine`` resolver at the wave frequency whose radius winding is
fed by a start-up ramp that saturates at the reference after ``RAMP_PERIODS`` periods.
"""
from __future__ import annotations

import csv
import functools
import io
import math
import operator
import time
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np

from ..errors import AnalogsimError
from . import dynamics as dyn
from ..scaling import builder, factors
from .yamltext import clean, flow, num

PATCH_DIR = Path(__file__).resolve().parents[2] / "patches" / "mooring"

#: the preferred series of analogsim.scaling (1, 2, 5 per decade)
SERIES_125 = factors.SERIES
V_REF = 100.0
#: programmer's margin on the estimated peaks (the peak is put at 100/MARGIN volts)
MARGIN = 1.25
POT_DIGITS = 4
#: start-up: the buoy's ellipse grows linearly over this many wave periods
RAMP_PERIODS = 2
#: convergence: the last two periods' loops agree within this fraction of each node's major axis
TOL = 0.005
MAX_PERIODS = 80
MIN_PERIODS = RAMP_PERIODS + 3
#: significant digits of the numbers in the generated patches
PATCH_DIGITS = 10
#: records per wave period (the X-Y reduction samples)
NREC = 128
BETAS = tuple(m * 10.0 ** k for k in range(-1, 3) for m in SERIES_125)


class Phase2Error(AnalogsimError):
    """A Phase II machine problem (scaling, case, convergence)."""


# ----------------------------------------------------------------------------------------------
# Scaling helpers
# ----------------------------------------------------------------------------------------------
_clean = clean


def nice_floor(x, series=SERIES_125):
    """Largest value of ``series`` x 10^k that is <= x (x > 0)."""
    return factors.nice_floor(x, series, Phase2Error)


def gain_and_setting(k, what, digits=None):
    """A coefficient k = gain x pot (gain 1 or 10, pot in [0, 1], rounded to the dial;
    ``analogsim.scaling.factors.gain_and_setting``)."""
    return factors.gain_and_setting(k, what, POT_DIGITS if digits is None else digits,
                                    Phase2Error)


def const_setting(volts, gain=1):
    """Ungrounded pot between +REF (in) and -REF (low) giving ``volts`` at a gain-``gain`` input:
    out = -100 + 200 a."""
    v = volts / gain
    if abs(v) > V_REF * (1 + 1e-9):
        raise Phase2Error(f"constant {volts:.4g} V exceeds the reference at gain {gain}")
    return round((1.0 + v / V_REF) / 2.0, POT_DIGITS + 1)


# ----------------------------------------------------------------------------------------------
# The design
# ----------------------------------------------------------------------------------------------
@dataclass
class Scales:
    """Amplitude scales (volts per problem unit) and the time scale of one patch."""

    s_d: float            # V/ft, node displacements x', y'
    ry: np.ndarray        # gains of the y-difference summers (segment n): s_ddy = ry s_d
    rx: np.ndarray        # gains of the x-difference summers
    s_v: float            # V/(ft/s), node velocities
    s_a: float            # V/(ft/s^2), node accelerations
    beta: float           # machine seconds per problem second
    g_pos: int            # gain of the position integrators (s_d = g_pos beta s_v)
    g_vel: int            # gain of the velocity integrators (s_v = g_vel beta s_a)
    s_w: np.ndarray       # V/(ft/s) of the V_N, V_T summers, per node (s_v / cos phi)
    s_Qy: np.ndarray      # V/lb of the drag summers, per node
    s_Qx: np.ndarray
    g_Qy: np.ndarray      # gain of the Qy -> Ay input (exact: no pot)
    g_Qx: np.ndarray
    s_T: dict             # V/lb of the tension outputs, segment -> scale
    design_height: float
    estimates: dict = field(default_factory=dict)
    g_wN: np.ndarray = None  # gain of the V_N summer's inputs per node (1, or 10: drag_gains)
    g_wT: np.ndarray = None  # gain of the V_T summer's inputs per node

    @property
    def s_ddy(self):
        return self.ry * self.s_d

    @property
    def s_ddx(self):
        return self.rx * self.s_d


class NodeTiming:
    """What a dynamic design knows of its rope and its clock: N segments, M moving nodes, the
    machine seconds of a wave period (time scale beta) and of an RK4 step (shared by the
    Figure 29 design here and the absolute-coordinates design, ``absolute.AbsDesign``)."""

    @property
    def N(self):
        return self.segments

    @property
    def M(self):
        return self.segments - 1

    @property
    def machine_period(self):
        return self.scales.beta * self.period

    @property
    def step(self):
        return self.machine_period / self.steps_per_period


@dataclass
class Design(NodeTiming):
    case: str
    segments: int
    height: float
    period: float
    cm: dyn.CaseModel
    scales: Scales
    steps_per_period: int
    nrec: int = NREC
    ic: str = "rest"                # "rest" (the report: start at rest, ramp the ellipse in) or
    #                                 "prerun" (integrator ICs from the digital pre-run's orbit)
    prerun: object = None           # the direct model's periodic run at the design height

    @property
    def alpha(self):
        return np.array([(-1.0) ** (n + 1) for n in range(self.N + 1)])


#: segment counts the generator builds: the report's 10 and 4, and 20 and 40 for the
#: segment-count scaling benchmark (the report's secant construction, on finer secants of the
#: same printed rope shape; on the hypothetical larger consoles, see ``machine_for``)
SEGMENTS = (4, 10, 20, 40)


def case_model(case, segments=10, height=0.0, period=16.0):
    """The CaseModel the machine implements (the node-1 higher-order terms are not patched)."""
    case = str(case).upper()
    if case not in "ABCDEFGHIJKL" or len(case) != 1:
        raise Phase2Error(f"case must be one of A..L, got {case!r}", field="--case")
    if segments not in SEGMENTS:
        raise Phase2Error(f"segments must be 10 or 4 (20 or 40: the scaling study), got "
                          f"{segments!r}", field="--segments")
    return dyn.build_case_model(case, segments, height=height, period=period,
                                node1_higher_order=False, ramp_periods=float(RAMP_PERIODS))


def prerun_peaks(cm: dyn.CaseModel, run: dyn.PeriodicRun | None = None, b: int = 0) -> dict:
    """The digital pre-run: peaks of every machine variable over the steady period of the
    direct model (RK4 shooting, ``dynamics.run_periodic``), per node / per segment.

    ``run``: a periodic run already made (e.g. one batch over several wave heights, member
    ``b``; ``cm`` then has that member's height); default: run it here."""
    cm = cm.with_excitation(ramp_periods=0.0)
    if run is None:
        run = dyn.run_periodic(cm)
    elif run.x.shape[-1] > 1 or b:
        run = replace(run, cm=cm, x=run.x[..., b:b + 1], y=run.y[..., b:b + 1],
                      xd=run.xd[..., b:b + 1], yd=run.yd[..., b:b + 1],
                      Tp=run.Tp[..., b:b + 1], converged=np.atleast_1d(run.converged)[b:b + 1],
                      change=np.atleast_1d(run.change)[b:b + 1])
    M = cm.M
    X, Y = run.x[:, :, 0], run.y[:, :, 0]
    xd, yd = run.xd[:, :, 0], run.yd[:, :, 0]
    st = np.concatenate([X[:, 1:-1], Y[:, 1:-1], xd, yd], axis=1)      # (nt, 4M)
    from . import native
    acc = native.rates(cm, run.t, st)                                  # (nt, 4M)
    xdd, ydd = acc[:, 2 * M:3 * M], acc[:, 3 * M:]
    sp, cp = np.sin(cm.phi), np.cos(cm.phi)
    yr = yd - cm.Vc
    VN = yr * cp + xd * sp
    VT = yr * sp - xd * cp
    DN, DT = cm.kN * np.abs(VN) * VN, cm.kT * np.abs(VT) * VT
    qx, qy = dyn.drag_perturbation(cm, xd.T, yd.T)
    dY = Y[:, :-1] - Y[:, 1:]
    dX = X[:, 1:] - X[:, :-1]
    pk = lambda a, ax=0: np.max(np.abs(a), axis=ax)   # noqa: E731
    return {"disp": float(max(pk(X).max(), pk(Y).max())), "vel": np.maximum(pk(xd), pk(yd)),
            "VN": pk(VN), "VT": pk(VT), "acc": np.maximum(pk(xdd), pk(ydd)),
            "DN": pk(DN), "DT": pk(DT), "Qx": pk(qx, 1), "Qy": pk(qy, 1),
            "dY": pk(dY), "dX": pk(dX), "Tp": pk(run.Tp[:, :, 0]),
            "run": run}


def design(case, height, period, segments=10, *, design_height=None, cm=None, peaks=None,
           ic="rest", drag_boost=False):
    """Scale the circuit of one case for waves of ``design_height`` (default ``height``) and
    set the buoy for ``height``.

    Displacements: the quick estimate H/2 (the buoy's vertical half-axis), raised to the
    pre-run's largest node excursion; velocities: H pi / period + the largest current, raised
    to the pre-run's relative velocities; accelerations, drag forces, differences, tensions:
    the digital pre-run (the direct model's harmonic-balance solution at ``design_height``).
    ``drag_boost``: the slow nodes' drag velocities at gain 10 (:func:`drag_gains`; off by
    default: the circuit as first patched; Case A under pace-231r needs it, docs/realism.md)."""
    Hd = float(design_height if design_height is not None else height)
    cm_run = cm if cm is not None else case_model(case, segments, height, period)
    cm_d = cm_run.with_excitation(height=Hd, period=period)
    pk = peaks if peaks is not None else prerun_peaks(cm_d)
    M, N = cm_run.M, cm_run.N
    lim = V_REF / MARGIN
    cphi = np.cos(cm_run.phi)
    disp = max(Hd / 2, pk["disp"])
    s_d = nice_floor(lim / disp)
    vq = Hd * math.pi / period + float(np.max(np.abs(cm_run.Vc)))
    # velocity scale: integrator outputs (|x.|, |y.|) and the V_N, V_T summers (s_w = s_v/cos phi)
    vneed = max(vq, float(np.max(pk["vel"])), float(np.max(np.maximum(pk["VN"], pk["VT"]) / cphi)))
    sv_max = lim / vneed
    sa_max = lim / float(np.max(pk["acc"]))
    # difference summers: gain 10 where the segment's difference stays small (per direction)
    ry = np.ones(N + 1, int)
    rx = np.ones(N + 1, int)
    ry[1:] = np.where(10 * s_d * pk["dY"] <= lim, 10, 1)
    rx[1:] = np.where(10 * s_d * pk["dX"] <= lim, 10, 1)
    sdy, sdx = ry * s_d, rx * s_d
    # the tension pots (s_a a_n / (J_n s_dd) ...) must stay within gain 10 x pot 1
    a, b, c = cm_run.a, cm_run.b, cm_run.c
    kq = np.concatenate([a[1:-1] / sdy[1:-1], a[2:] / sdy[2:], b[1:-1] / sdx[1:-1], b[2:] / sdx[2:]]
                        ) / np.tile(cm_run.J, 4)
    kr = np.concatenate([b[1:-1] / sdy[1:-1], b[2:] / sdy[2:], c[1:-1] / sdx[1:-1], c[2:] / sdx[2:]]
                        ) / np.tile(cm_run.I, 4)
    sa_max = min(sa_max, 10.0 / max(float(kq.max()), float(kr.max())))
    kdrag = np.maximum(cm_run.kN, cm_run.kT)
    mI = np.minimum(cm_run.I, cm_run.J)
    # time scale and integrator gains: s_v = s_d / (g_pos beta), s_a = s_v / (g_vel beta)
    best = None
    for beta in BETAS:
        for gp in (10, 1):
            for gv in (10, 1):
                sv = s_d / (gp * beta)
                sa = sv / (gv * beta)
                if sv > sv_max * (1 + 1e-9) or sa > sa_max * (1 + 1e-9):
                    continue
                # the drag pots (D_N, D_T into Qy/Qx) must fit gain 10 x pot 1 with a gain-10 cord
                swc = sv / cphi
                if np.any(sa * V_REF * kdrag / (10.0 * mI * swc ** 2) > 10.0 * (1 - 1e-6)):
                    continue
                score = min(sv / sv_max, sa / sa_max)
                key = (round(score, 9), round(sv / sv_max + sa / sa_max, 9), -beta)
                if best is None or key > best[0]:
                    best = (key, beta, gp, gv, sv, sa)
    if best is None:
        raise Phase2Error("no time scale fits the velocity and acceleration ranges")
    _, beta, gp, gv, s_v, s_a = best
    s_v, s_a = _clean(s_v), _clean(s_a)
    s_w = s_v / cphi
    g_wN, g_wT = drag_gains(cm_run, pk, s_w, lim) if drag_boost else (np.ones(M, int),) * 2
    # drag summers: the Qy/Qx -> Ay/Ax cords are plain gains (1 or 10), no pot
    sphi = np.sin(cm_run.phi)
    dq = V_REF * np.maximum(cm_run.kN / g_wN ** 2, cm_run.kT / g_wT ** 2) / s_w ** 2   # drag pots x s_Q
    f0 = cm_run.fast()
    qy0, qx0 = np.abs(f0["qy0"][:, 0]), np.abs(f0["qx0"][:, 0])     # the rest drag constants
    g_Qy = np.where((s_a / cm_run.J * np.maximum(pk["Qy"], qy0) <= lim) & (s_a / cm_run.J * dq <= 10), 1, 10)
    g_Qx = np.where((s_a / cm_run.I * np.maximum(pk["Qx"], qx0) <= lim) & (s_a / cm_run.I * dq <= 10), 1, 10)
    s_Qy = s_a / (cm_run.J * g_Qy)
    s_Qx = s_a / (cm_run.I * g_Qx)
    which = {1, (N + 1) // 2, N}
    s_T = {}
    for n in sorted(which):
        th, kap, sn = cm_run.rest.theta[n], cm_run.kappa[n], cm_run.rest.s[n]
        cap = min(10.0 * sn * sdx[n] / (kap * abs(math.cos(th))),
                  10.0 * sn * sdy[n] / max(kap * abs(math.sin(th)), 1e-30))
        s_T[n] = nice_floor(min(lim / max(float(pk["Tp"][n - 1]), 1.0), cap))
    est = {"displacement_ft": disp, "velocity_quick_ft_s": vq, "velocity_ft_s": vneed,
           "acceleration_ft_s2": float(np.max(pk["acc"])),
           "difference_y_ft": pk["dY"].tolist(), "difference_x_ft": pk["dX"].tolist(),
           "tension_lb": {n: float(pk["Tp"][n - 1]) for n in sorted(which)}}
    sc = Scales(s_d=s_d, ry=ry, rx=rx, s_v=s_v, s_a=s_a, beta=beta, g_pos=gp, g_vel=gv, s_w=s_w,
                s_Qy=s_Qy, s_Qx=s_Qx, g_Qy=g_Qy.astype(int), g_Qx=g_Qx.astype(int), s_T=s_T,
                design_height=Hd, estimates=est, g_wN=g_wN, g_wT=g_wT)
    P, n = dyn._period_steps(cm_run.with_excitation(height=max(float(height), Hd)))
    n = int(math.ceil(n / NREC) * NREC)
    if ic not in ("rest", "prerun"):
        raise Phase2Error(f"ic must be rest or prerun, got {ic!r}", field="--ic")
    if ic == "prerun" and Hd != float(height):
        raise Phase2Error("--ic prerun needs the pre-run at the run's own wave height")
    return Design(str(case).upper(), N, float(height), float(period), cm_run, sc, n, ic=ic,
                  prerun=pk.get("run"))


def drag_gains(cm, pk, s_w, lim):
    """Per node, the gains (1 or 10) of the V_N and of the V_T summer's inputs.

    One velocity scale serves the whole rope, so at the slow lower nodes of a deep mooring the
    drag velocities use a few volts of the squarers' range, where a diode squarer's first
    segment is a straight line (slope h / v_ref: 1 V in, 0.1 V out instead of 0.01 V) and
    overstates the drag many times (docs/realism.md, Case A). The operators' remedy: a node
    whose drag velocities stay below a tenth of the range (the pre-run's peaks) takes them at
    gain 10 on every input of the two summers (the velocity cords, the servo-set tan phi cup,
    the current pot), and its drag pots come down by 100. Not where the tan phi cup already
    needs gain 10. Returns ``(g_N, g_T)``."""
    tan_ok = np.abs(np.tan(cm.phi)) <= 1.0
    return tuple(np.where((10.0 * pk[k] * s_w <= lim) & tan_ok, 10, 1).astype(int)
                 for k in ("VN", "VT"))


# ----------------------------------------------------------------------------------------------
# The patch
# ----------------------------------------------------------------------------------------------
def seg_base(N):
    """First number of the segment difference summers: A(100+2n-1), A(100+2n) on the 231-R
    (N <= 10); above the node circuits A(10n+k) for the larger circuits of the scaling study."""
    return max(100, 10 * N)


def seg_amp(N, n, axis):
    """The difference summer of segment n: 'y' (y'_(n-1) - y'_n) or 'x'."""
    return seg_base(N) + 2 * n - (1 if axis == "y" else 0)


def tension_amp(N, n):
    """The tension summer of segment n: A(130+n) on the 231-R, after the segments beyond."""
    return seg_base(N) + max(30, 2 * N + 10) + n


def tension_pot(N, n, k):
    """Pot k (1: sin, 2: cos) of segment n's tension summer: P(1000+10n+k), P(5000+...) beyond
    ten segments (the node pots P(100n+k) reach P1013 there)."""
    return (1000 if N <= 10 else 5000) + 10 * n + k


def machine_for(N):
    """The console the circuit fits: the 231-R of TR65-79 up to ten segments, else a
    hypothetical five-console installation (analogsim/machines/pace-231r-x5.yaml: the
    40-segment circuit needs about 630 amplifiers)."""
    return "pace-231r" if N <= 10 else "pace-231r-x5"


#: The per-node template parameters (the node circuit's settings, one list over n = 1..N-1).
NODE_COLUMNS = ("n", "icvy", "icy", "icvx", "icx", "gp", "gv", "gy", "gx", "kj", "ki", "ay1",
                "ay2", "by1", "by2", "bx1", "bx2", "cx1", "cx2", "tn", "vcn", "vct", "qyn",
                "qyt", "qy0", "qxn", "qxt", "qx0", "gqn", "gqt", "gyn", "gyt", "gxn", "gxt", "gt",
                "gwn", "gwt")

#: Figure 29's node circuit and the segment differences, as patch-template data.
NODE_TEMPLATE = {
    "note": (
        'Figure 29, the n-th node circuit (n = 1..N-1). Mass matrix eq 40 as an algebraic loop: '
        "A(10n) forms y'' = (Fy' - K x'')/J, A(10n+1) forms x'' = (Fx' - K y'')/I, each fed from "
        "the other's inverter through a pot (K/J, K/I). Tension forces eqs 72-74 from the segment "
        'differences above (n) and below (n+1); drag eqs 52-60 through two diode squarers (|V|V) '
        'with constant phi_n; the rest-state current and drag from ungrounded pots across the '
        'reference.'
    ),
    "parameters": {"sa": 100, "n": None, **{k: None for k in NODE_COLUMNS[1:]}},
    "components": {
        'A{10*n:03d}': {'type': 'summer', 'gains': {'in1': '=gy', 'in2': '=gy', 'in3': '=gy', 'in4': '=gy', 'in5': '=gqn'}, 'note': "+a y''_{n} (Ay)"},
        'A{10*n+1:03d}': {'type': 'summer', 'gains': {'in1': '=gx', 'in2': '=gx', 'in3': '=gx', 'in4': '=gx', 'in5': '=gqt'}, 'note': "-a x''_{n} (Ax)"},
        'A{10*n+2:03d}': {'type': 'inverter', 'note': "-a y''_{n}"},
        'A{10*n+3:03d}': {'type': 'inverter', 'note': "+a x''_{n}"},
        'I{4*n-3:02d}': {'type': 'integrator', 'ic': '=icvy', 'gains': {'in1': '=gv'}, 'note': '+a y._{n}'},
        'I{4*n-2:02d}': {'type': 'integrator', 'ic': '=icy', 'gains': {'in1': '=gp'}, 'note': "-a y'_{n}"},
        'I{4*n-1:02d}': {'type': 'integrator', 'ic': '=icvx', 'gains': {'in1': '=gv'}, 'note': '-a x._{n}'},
        'I{4*n:02d}': {'type': 'integrator', 'ic': '=icx', 'gains': {'in1': '=gp'}, 'note': "+a x'_{n}"},
        'A{10*n+6:03d}': {'type': 'inverter', 'note': '+a x._{n}'},
        'A{10*n+4:03d}': {'type': 'summer', 'gains': {'in1': '=gwn', 'in2': '=gt*gwn', 'in3': '=gwn'}, 'note': '-a V_N{n}'},
        'A{10*n+5:03d}': {'type': 'summer', 'gains': {'in1': '=gwt', 'in2': '=gt*gwt', 'in3': '=gwt'}, 'note': '-a V_T{n}'},
        'SQ{2*n-1:02d}': {'type': 'squarer', 'function': 'abs_square', 'note': '-a D_N{n}'},
        'SQ{2*n:02d}': {'type': 'squarer', 'function': 'abs_square', 'note': '-a D_T{n}'},
        'A{10*n+9:03d}': {'type': 'inverter', 'note': '+a D_N{n}'},
        'A{10*n+7:03d}': {'type': 'summer', 'gains': {'in1': '=gyn', 'in2': '=gyt'}, 'note': "-a Qy'_{n}"},
        'A{10*n+8:03d}': {'type': 'summer', 'gains': {'in1': '=gxn', 'in2': '=gxt'}, 'note': "+a Qx'_{n}"},
        'P{100*n+1:04d}': {'type': 'pot', 'setting': '=kj', 'note': 'K/J node {n}'},
        'P{100*n+2:04d}': {'type': 'pot', 'setting': '=ki', 'note': 'K/I node {n}'},
        'P{100*n+3:04d}': {'type': 'pot', 'setting': '=ay1', 'note': 'a_{n}/J'},
        'P{100*n+4:04d}': {'type': 'pot', 'setting': '=ay2', 'note': 'a_{n+1}/J'},
        'P{100*n+5:04d}': {'type': 'pot', 'setting': '=by1', 'note': 'b_{n}/J'},
        'P{100*n+6:04d}': {'type': 'pot', 'setting': '=by2', 'note': 'b_{n+1}/J'},
        'P{100*n+7:04d}': {'type': 'pot', 'setting': '=bx1', 'note': 'b_{n}/I'},
        'P{100*n+8:04d}': {'type': 'pot', 'setting': '=bx2', 'note': 'b_{n+1}/I'},
        'P{100*n+9:04d}': {'type': 'pot', 'setting': '=cx1', 'note': 'c_{n}/I'},
        'P{100*n+10:04d}': {'type': 'pot', 'setting': '=cx2', 'note': 'c_{n+1}/I'},
        'P{100*n+11:04d}': {'type': 'pot', 'setting': '=tn', 'note': 'tan phi_{n}: the shaft of SM{n}'},
        'SM{n}': {'type': 'servo_multiplier', 'note': 'servo-set pots: tan phi_{n} on two cups'},
        'P{100*n+13:04d}': {'type': 'pot', 'setting': '=vcn', 'grounded': False, 'note': 'V_c cos phi'},
        'P{100*n+14:04d}': {'type': 'pot', 'setting': '=vct', 'grounded': False, 'note': 'V_c sin phi'},
        'P{100*n+15:04d}': {'type': 'pot', 'setting': '=qyn', 'note': 'D_N cos phi into Qy'},
        'P{100*n+16:04d}': {'type': 'pot', 'setting': '=qyt', 'note': 'D_T sin phi into Qy'},
        'P{100*n+17:04d}': {'type': 'pot', 'setting': '=qy0', 'grounded': False, 'note': 'rest drag Qy'},
        'P{100*n+18:04d}': {'type': 'pot', 'setting': '=qxn', 'note': 'D_N sin phi into Qx'},
        'P{100*n+19:04d}': {'type': 'pot', 'setting': '=qxt', 'note': 'D_T cos phi into Qx'},
        'P{100*n+20:04d}': {'type': 'pot', 'setting': '=qx0', 'grounded': False, 'note': 'rest drag Qx'},
    },
    "wires": [
        'A{10*n:03d} -> A{10*n+2:03d}',
        'A{10*n+1:03d} -> A{10*n+3:03d}',
        'A{10*n+3:03d} -> P{100*n+1:04d}',
        'P{100*n+1:04d} -> A{10*n:03d}.in6',
        'A{10*n+2:03d} -> P{100*n+2:04d}',
        'P{100*n+2:04d} -> A{10*n+1:03d}.in6',
        'A{10*n+2:03d} -> I{4*n-3:02d}.in1',
        'I{4*n-3:02d} -> I{4*n-2:02d}.in1',
        'A{10*n+3:03d} -> I{4*n-1:02d}.in1',
        'I{4*n-1:02d} -> I{4*n:02d}.in1, A{10*n+6:03d}',
        'A{sa+2*n-1:03d} -> P{100*n+3:04d}, P{100*n+7:04d}',
        'A{sa+2*n+1:03d} -> P{100*n+4:04d}, P{100*n+8:04d}',
        'A{sa+2*n:03d} -> P{100*n+5:04d}, P{100*n+9:04d}',
        'A{sa+2*n+2:03d} -> P{100*n+6:04d}, P{100*n+10:04d}',
        'P{100*n+3:04d} -> A{10*n:03d}.in1',
        'P{100*n+4:04d} -> A{10*n:03d}.in2',
        'P{100*n+5:04d} -> A{10*n:03d}.in3',
        'P{100*n+6:04d} -> A{10*n:03d}.in4',
        'P{100*n+7:04d} -> A{10*n+1:03d}.in1',
        'P{100*n+8:04d} -> A{10*n+1:03d}.in2',
        'P{100*n+9:04d} -> A{10*n+1:03d}.in3',
        'P{100*n+10:04d} -> A{10*n+1:03d}.in4',
        '+REF -> P{100*n+11:04d}',
        'P{100*n+11:04d} -> SM{n}.shaft',
        'I{4*n-3:02d} -> A{10*n+4:03d}.in1, SM{n}.in2',
        'A{10*n+6:03d} -> SM{n}.in1',
        'SM{n}.out1 -> A{10*n+4:03d}.in2',
        '+REF -> P{100*n+13:04d}.in, P{100*n+14:04d}.in, P{100*n+17:04d}.in, P{100*n+20:04d}.in',
        '-REF -> P{100*n+13:04d}.low, P{100*n+14:04d}.low, P{100*n+17:04d}.low, P{100*n+20:04d}.low',
        'P{100*n+13:04d} -> A{10*n+4:03d}.in3',
        'I{4*n-1:02d} -> A{10*n+5:03d}.in1',
        'SM{n}.out2 -> A{10*n+5:03d}.in2',
        'P{100*n+14:04d} -> A{10*n+5:03d}.in3',
        'A{10*n+4:03d} -> SQ{2*n-1:02d}',
        'A{10*n+5:03d} -> SQ{2*n:02d}',
        'SQ{2*n-1:02d} -> P{100*n+15:04d}, A{10*n+9:03d}',
        'SQ{2*n:02d} -> P{100*n+16:04d}, P{100*n+19:04d}',
        'A{10*n+9:03d} -> P{100*n+18:04d}',
        'P{100*n+15:04d} -> A{10*n+7:03d}.in1',
        'P{100*n+16:04d} -> A{10*n+7:03d}.in2',
        'P{100*n+17:04d} -> A{10*n+7:03d}.in3',
        'P{100*n+18:04d} -> A{10*n+8:03d}.in1',
        'P{100*n+19:04d} -> A{10*n+8:03d}.in2',
        'P{100*n+20:04d} -> A{10*n+8:03d}.in3',
        'A{10*n+7:03d} -> A{10*n:03d}.in5',
        'A{10*n+8:03d} -> A{10*n+1:03d}.in5',
    ],
}

SEGMENT_TEMPLATE = {
    "note": (
        "Segment n (2..N-1): the differences y'_(n-1) - y'_n and x'_n - x'_(n-1) (eqs 48, 50, "
        '72-74), each shared by the node above and the node below. Plain gain-1 or gain-10 cords '
        '(ry, rx).'
    ),
    "parameters": {'n': None, 'ry': None, 'rx': None, 'sa': 100},
    "components": {
        'A{sa+2*n-1:03d}': {'type': 'summer', 'gains': {'in1': '=ry', 'in2': '=ry'}, 'note': '-a dy_{n}'},
        'A{sa+2*n:03d}': {'type': 'summer', 'gains': {'in1': '=rx', 'in2': '=rx'}, 'note': '-a dx_{n}'},
    },
    "wires": [
        'I{4*n-6:02d} -> A{sa+2*n-1:03d}.in1',
        'I{4*n-2:02d} -> A{sa+2*n-1:03d}.in2',
        'I{4*n:02d} -> A{sa+2*n:03d}.in1',
        'I{4*n-4:02d} -> A{sa+2*n:03d}.in2',
    ],
}


_num = num


def node_settings(dsg: Design) -> dict:
    """Template parameters per node: gains and pot settings (lists over n = 1..N-1)."""
    cm, sc = dsg.cm, dsg.scales
    M, N = dsg.M, dsg.N
    al = dsg.alpha
    cols = {k: [] for k in NODE_COLUMNS}
    a, b, c = cm.a, cm.b, cm.c
    sdy, sdx = sc.s_ddy, sc.s_ddx
    for i in range(M):
        n = i + 1
        J, I, K = cm.J[i], cm.I[i], cm.K[i]
        phi = cm.phi[i]
        sp, cp = math.sin(phi), math.cos(phi)
        kN, kT, Vc = cm.kN[i], cm.kT[i], cm.Vc[i]
        alpha = al[n]
        # tension pots: one gain per summer (the largest coefficient decides)
        ky = [sc.s_a * a[n] / (J * sdy[n]), sc.s_a * a[n + 1] / (J * sdy[n + 1]),
              sc.s_a * b[n] / (J * sdx[n]), sc.s_a * b[n + 1] / (J * sdx[n + 1])]
        kx = [sc.s_a * b[n] / (I * sdy[n]), sc.s_a * b[n + 1] / (I * sdy[n + 1]),
              sc.s_a * c[n] / (I * sdx[n]), sc.s_a * c[n + 1] / (I * sdx[n + 1])]
        gy = 10 if max(ky) > 1 else 1
        gx = 10 if max(kx) > 1 else 1
        for name, k, g in zip(("ay1", "ay2", "by1", "by2"), ky, [gy] * 4):
            cols[name].append(_pot(k / g, f"node {n} {name}"))
        for name, k, g in zip(("bx1", "bx2", "cx1", "cx2"), kx, [gx] * 4):
            cols[name].append(_pot(k / g, f"node {n} {name}"))
        cols["gy"].append(gy)
        cols["gx"].append(gx)
        cols["kj"].append(_pot(K / J, f"node {n} K/J"))
        cols["ki"].append(_pot(K / I, f"node {n} K/I"))
        gt, tn = gain_and_setting(sp / cp, f"node {n} tan phi")
        cols["tn"].append(tn)
        cols["gt"].append(gt)
        gwn = 1 if sc.g_wN is None else int(sc.g_wN[i])
        gwt = 1 if sc.g_wT is None else int(sc.g_wT[i])
        swn, swt = sc.s_w[i] * gwn, sc.s_w[i] * gwt
        # V_N summer: out = -gwn (alpha s_v y. + tan phi alpha s_v x. + c) = -alpha swn V_N
        #   -> c = -alpha swn V_c cos phi;   V_T: c = -alpha swt V_c sin phi
        cols["vcn"].append(const_setting(-alpha * swn * Vc * cp, gwn))
        cols["vct"].append(const_setting(-alpha * swt * Vc * sp, gwt))
        cols["gwn"].append(gwn)
        cols["gwt"].append(gwt)
        sDN, sDT = swn * swn / (V_REF * kN), swt * swt / (V_REF * kT)
        # Qy summer: out = -(p DNv + q DTv + c) = -alpha s_Qy Qy',  DNv = -alpha s_DN D_N
        sQy, sQx = sc.s_Qy[i], sc.s_Qx[i]
        for gname, pname, k in (("gyn", "qyn", sQy * cp / sDN), ("gyt", "qyt", sQy * sp / sDT),
                                ("gxn", "qxn", sQx * sp / sDN), ("gxt", "qxt", sQx * cp / sDT)):
            g, pset = gain_and_setting(k, f"node {n} {pname}")
            cols[gname].append(g)
            cols[pname].append(pset)
        f = cm.fast()
        qy0, qx0 = float(f["qy0"][i, 0]), float(f["qx0"][i, 0])
        cols["qy0"].append(const_setting(-alpha * sQy * qy0))
        # Qx summer: out = -(p (+alpha s_DN D_N) + q DTv + c) = +alpha s_Qx Qx'
        cols["qx0"].append(const_setting(alpha * sQx * qx0))
        cols["gqn"].append(int(sc.g_Qy[i]))
        cols["gqt"].append(int(sc.g_Qx[i]))
        cols["n"].append(n)
        if dsg.ic == "prerun":
            pr = dsg.prerun          # phase 0 of the orbit (the buoy on the crest); ic = -output
            cols["icvy"].append(round(-alpha * sc.s_v * float(pr.yd[0, i, 0]), 4))
            cols["icy"].append(round(alpha * sc.s_d * float(pr.y[0, n, 0]), 4))
            cols["icvx"].append(round(alpha * sc.s_v * float(pr.xd[0, i, 0]), 4))
            cols["icx"].append(round(-alpha * sc.s_d * float(pr.x[0, n, 0]), 4))
        else:
            for k in ("icvy", "icy", "icvx", "icx"):
                cols[k].append(0)
        cols["gp"].append(sc.g_pos)
        cols["gv"].append(sc.g_vel)
    return cols


def _pot(k, what):
    if not math.isfinite(k) or k < -1e-12:
        raise Phase2Error(f"{what}: pot setting {k!r} is negative (sign error)")
    if k > 1.0 + 1e-9:
        raise Phase2Error(f"{what}: pot setting {k:.4g} exceeds 1 (rescale)")
    return round(min(max(k, 0.0), 1.0), POT_DIGITS)


def tension_channels(dsg: Design):
    N = dsg.N
    return {"top": 1, "middle": (N + 1) // 2, "bottom": N}


def patch_document(dsg: Design, *, title=None, periods=None) -> dict:
    """The whole patch of one design, as data. Its structure depends only on the case family
    (segments, the start: from rest or from the pre-run); every number of the case (scales,
    pots, gains, ICs, the period) is a named parameter, so patches of one family differ only in
    ``parameters:`` (and their title), as a batch run wants."""
    cm, sc = dsg.cm, dsg.scales
    N = dsg.N
    al = dsg.alpha
    Pm = dsg.machine_period
    cols = node_settings(dsg)
    H = dsg.height
    par = {"period_machine": Pm, "beta": sc.beta}

    def p(name, value):
        """A parameter of the case, used as an expression."""
        par[name] = builder.number(value, PATCH_DIGITS)
        return f"={name}"

    # the buoy: SC1 (r from the ramp R1) -> pots into the segment-1 difference summers
    ky0 = sc.s_ddy[1] * (H / (2 * cm.excitation.ratio)) / V_REF     # y'_0 = (H/8) sin
    kx0 = sc.s_ddx[1] * (H / 2) / V_REF                              # -x'_0 = (H/2) cos
    gy0, py0 = gain_and_setting(ky0, "buoy y'_0")
    gx0, px0 = gain_and_setting(kx0, "buoy x'_0")
    ry, rx = sc.ry, sc.rx
    sy1, sx1, syN, sxN = (seg_amp(N, 1, "y"), seg_amp(N, 1, "x"), seg_amp(N, N, "y"),
                          seg_amp(N, N, "x"))
    comps = {}
    wires = []
    if dsg.ic == "rest":
        comps["R1"] = {"type": "ramp", "slope": p("ramp_slope", V_REF / (RAMP_PERIODS * Pm)),
                       "note": f"start-up: the ellipse grows over {RAMP_PERIODS} periods, then "
                               f"the ramp rests at the reference"}
        comps["SC1"] = {"type": "sine_cosine", "frequency": p("frequency", 1.0 / Pm),
                        "note": "buoy ellipse: resolver at the wave frequency"}
        wires.append("R1 -> SC1.r")
    else:
        comps["SC1"] = {"type": "sine_cosine", "frequency": p("frequency", 1.0 / Pm),
                        "amplitude": 100,
                        "note": "buoy ellipse: resolver at the wave frequency (ICs from the "
                                "pre-run: no start-up ramp)"}
    comps["P0001"] = {"type": "pot", "setting": p("py0", py0),
                      "note": "buoy y'_0 = (H/8) sin wt"}
    comps["P0002"] = {"type": "pot", "setting": p("px0", px0),
                      "note": "buoy -x'_0 = (H/2) cos wt"}
    # segment 1 (buoy above) and segment N (anchor below): written out, the rest from the
    # template
    comps[f"A{sy1:03d}"] = {"type": "summer", "gains": {"in1": p("gy0", gy0),
                                                        "in2": p("ry_1", ry[1])},
                            "note": "-a dy_1"}
    comps[f"A{sx1:03d}"] = {"type": "summer", "gains": {"in1": p("rx_1", rx[1]),
                                                        "in2": p("gx0", gx0)},
                            "note": "-a dx_1"}
    comps[f"A{syN:03d}"] = {"type": "summer", "gains": {"in1": p(f"ry_{N}", ry[N])},
                            "note": f"-a dy_{N} (anchor)"}
    comps[f"A{sxN:03d}"] = {"type": "summer", "gains": {"in2": p(f"rx_{N}", rx[N])},
                            "note": f"-a dx_{N} (anchor)"}
    wires += ["SC1.sin -> P0001", "SC1.cos -> P0002", f"P0001 -> A{sy1:03d}.in1",
              f"I02 -> A{sy1:03d}.in2", f"I04 -> A{sx1:03d}.in1", f"P0002 -> A{sx1:03d}.in2",
              f"I{4 * (N - 1) - 2:02d} -> A{syN:03d}.in1",
              f"I{4 * (N - 1):02d} -> A{sxN:03d}.in2"]
    channels = []
    for pos, n in tension_channels(dsg).items():
        th = cm.rest.theta[n]
        kap, s = cm.kappa[n], cm.rest.s[n]
        k1 = sc.s_T[n] * kap * math.sin(th) / (s * sc.s_ddy[n])
        k2 = sc.s_T[n] * kap * math.cos(th) / (s * sc.s_ddx[n])
        g1, p1 = gain_and_setting(k1, f"T'_{n} sin")
        g2, p2 = gain_and_setting(k2, f"T'_{n} cos")
        amp, pot1, pot2 = tension_amp(N, n), tension_pot(N, n, 1), tension_pot(N, n, 2)
        comps[f"A{amp:03d}"] = {"type": "summer", "gains": {"in1": p(f"gts_{n}", g1),
                                                            "in2": p(f"gtc_{n}", g2)},
                                "note": f"T'_{n} ({pos})"}
        comps[f"P{pot1:04d}"] = {"type": "pot", "setting": p(f"pts_{n}", p1),
                                 "note": f"kappa sin th / s, segment {n}"}
        comps[f"P{pot2:04d}"] = {"type": "pot", "setting": p(f"ptc_{n}", p2),
                                 "note": f"kappa cos th / s, segment {n}"}
        wires += [f"A{seg_amp(N, n, 'y'):03d} -> P{pot1:04d}",
                  f"A{seg_amp(N, n, 'x'):03d} -> P{pot2:04d}",
                  f"P{pot1:04d} -> A{amp:03d}.in1", f"P{pot2:04d} -> A{amp:03d}.in2"]
        channels.append({"signal": f"A{amp:03d}", "label": f"T'_{n} {pos}",
                         "scale": p(f"tscale_{n}", al[n] / sc.s_T[n]), "unit": "lb"})
    node = {"template": "node"}
    if seg_base(N) != 100:
        node["sa"] = seg_base(N)
    for k, values in cols.items():
        node[k] = values if k == "n" else [p(f"{k}_{n}", v) for n, v in zip(cols["n"], values)]
    instances = [node]
    if N > 2:
        seg = {"template": "segment", "n": list(range(2, N)),
               "ry": [p(f"ry_{n}", ry[n]) for n in range(2, N)],
               "rx": [p(f"rx_{n}", rx[n]) for n in range(2, N)]}
        if seg_base(N) != 100:
            seg["sa"] = seg_base(N)
        instances.append(seg)
    xy = []
    for n in range(1, N):
        xy.append({"x": f"I{4 * n - 2:02d}", "y": f"I{4 * n:02d}", "label": f"node {n}",
                   "x_scale": p(f"xscale_{n}", -al[n] / sc.s_d),
                   "y_scale": p(f"yscale_{n}", al[n] / sc.s_d), "x_unit": "ft", "y_unit": "ft",
                   "x_label": "y' (downstream)", "y_label": "x' (down)",
                   "phase_marks": {"period": "=period_machine", "phases": [0, 180]}})
    nper = periods if periods else MIN_PERIODS
    run = {"duration": p("duration", nper * Pm), "method": "rk4", "step": p("step", dsg.step),
           "record_interval": p("record_interval", Pm / dsg.nrec)}
    return {"analogsim": 1,
            "title": title or (f"TR65-79 Phase II (Figure 29): case {dsg.case}, {N} segments, "
                               f"H {H:g} ft, T {dsg.period:g} s"),
            "machine": machine_for(N), "time_scale": 1,
            "problem_time": {"beta": "=beta", "unit": "s"},
            "parameters": par,
            "templates": {"node": NODE_TEMPLATE, "segment": SEGMENT_TEMPLATE},
            "components": comps, "wires": wires, "instances": instances,
            "recorders": {"stripchart": {"title": f"Case {dsg.case}: tension perturbations T' "
                                                  f"(top, middle, bottom)",
                                         "channels": channels},
                          "xy": xy},
            "run": run}


def patch_text(dsg: Design, *, title=None, periods=None, document=None) -> str:
    """The whole patch (YAML text) of one design: ``patch_document`` dumped as YAML
    (``document``: that document, already made)."""
    sc = dsg.scales
    if document is None:
        document = patch_document(dsg, title=title, periods=periods)
    return builder.document_text(document, [
        "generated by analogsim.mooring.phase2 (tools/make_phase2_patches.py); do not edit by "
        "hand",
        f"scales: s_d {sc.s_d:g} V/ft, s_v {sc.s_v:g} V/(ft/s), s_a {sc.s_a:g} V/(ft/s^2), "
        f"differences x{flow(sc.ry[1:])} / x{flow(sc.rx[1:])}; beta {sc.beta:g}; designed "
        f"for H = {sc.design_height:g} ft",
        "the structure depends only on the case family (segments, start); the case is in "
        "parameters:"], digits=PATCH_DIGITS)


# ----------------------------------------------------------------------------------------------
# Running and reducing
# ----------------------------------------------------------------------------------------------
@dataclass
class MachineRun:
    design: Design
    patch_text: str
    result: object
    run: dyn.PeriodicRun            # the last period, in problem units (dynamics conventions)
    motions: list
    tensions: list
    periods: int
    converged: bool
    change: float                   # largest period-to-period change / major axis
    seconds: float
    overloads: list
    slack: list = field(default_factory=list)   # dynamics.slack_segments of the machine's run


def load_design_patch(dsg, text=None, file="<phase2>"):
    from ..patch import load_patch_text
    return load_patch_text(text or patch_text(dsg), file=file)


def run_design(dsg: Design, *, periods=None, max_periods=MAX_PERIODS, tol=TOL, fast=True,
               text=None, realism=None, seed=None, trim=False, program=None) -> MachineRun:
    """RESET, then OPERATE whole wave periods: until the last two periods' node loops agree
    within ``tol`` of each node's major axis (after at least MIN_PERIODS), or exactly
    ``periods`` periods; then reduce the last period.

    ``realism`` (a profile name, path or Profile; None or "ideal": the ideal machine) runs the
    circuit on the machine as it really was (``analogsim.realism``, seeded by ``seed``), with
    the step cut so that RK4 follows the servos (``realism.servo_step``); ``trim``: the
    constant pots trimmed under load and the rest-drag pots nulled in RESET first
    (:func:`trim_constant_pots`, :func:`null_rest_drag`; ``trim="load"``: the first only;
    default off: the dials as the set-up sheet gives them).

    ``program``: ``(patch, FastProgram)`` already carrying this design's values (a shared
    program of the case family, ``phase2_shared.SharedPrograms``) instead of loading and
    compiling the design's patch; the ideal machine's compiled path only. The MachineRun's
    ``patch_text`` is then None (no text was written)."""
    if program is not None:
        if realism not in (None, "ideal") or not fast:
            raise Phase2Error("a shared program runs the ideal machine's compiled path only")
        patch, shared = program
    else:
        text = text or patch_text(dsg, periods=periods)
        patch = load_design_patch(dsg, text)
        shared = None
    t0 = time.perf_counter()
    nrec = dsg.nrec
    Pm = dsg.machine_period
    N = dsg.N
    h = dsg.step
    real = realism is not None and realism != "ideal"
    if real:
        from .. import realism as rl
        patch = rl.apply(patch, realism, seed=seed)
        if trim:
            trim_constant_pots(patch, dsg.N)
        if trim is True:
            null_rest_drag(dsg, patch, realism, seed)
        h = rl.servo_step(patch, dsg.step)
    if fast:
        from ..engine import compile_fast
        prog = rl.compile(patch) if real else (shared or compile_fast(patch))
        x, LS, rec = prog.start()
        idx = {name: i for i, name in enumerate(prog.slot_names)}
        pos = [idx[f"I{4 * n - 2:02d}.out"] for n in range(1, N)] + \
              [idx[f"I{4 * n:02d}.out"] for n in range(1, N)]
        take = operator.itemgetter(*pos)
        t = 0.0
        k = 0
        change = math.inf
        conv = False
        limit = periods or max_periods
        while k < limit:
            t, x = prog.advance(t, x, Pm, LS, rec, h)
            k += 1
            if k >= 2:
                # only the node displacements of the last two periods (a record row holds
                # every signal: converting whole rows would cost more than the period)
                rows = np.array([take(r) for r in rec[-2 * nrec - 1:]])
                last, prev = rows[nrec:], rows[:nrec + 1]
                change, conv = _loop_change(last, prev, N, tol)
                if periods is None and k >= (MIN_PERIODS if dsg.ic == "rest" else 2) and conv:
                    break
        result = prog.finish(LS, rec)
    else:
        from ..engine import compile_patch
        if periods is None:
            raise Phase2Error("the reference path runs exactly --periods periods")
        result = rl.compile(patch, fast=False).run(step=h) if real else compile_patch(patch).run()
        k = periods
        change, conv = math.nan, False
    secs = time.perf_counter() - t0
    if fast is False:
        sig = lambda n, c: result.signal(f"I{4 * n - c:02d}")  # noqa: E731
        last = np.stack([sig(n, 2) for n in range(1, N)] + [sig(n, 0) for n in range(1, N)], 1)[-nrec - 1:]
        prev = np.stack([sig(n, 2) for n in range(1, N)] + [sig(n, 0) for n in range(1, N)], 1)[-2 * nrec - 1:-nrec]
        change, conv = _loop_change(last, prev, N, tol)
    prun = reduce_result(dsg, result, k)
    prun.converged = np.array([conv])
    prun.change = np.array([change])
    motions = dyn.motions_table(prun)
    tensions = machine_tension_table(dsg, result, prun)
    slack = dyn.mark_slack(prun, motions, tensions)
    return MachineRun(dsg, text, result, prun, motions, tensions, k, bool(conv), float(change),
                      secs, _overloads(result), slack)


#: the ungrounded pots of the node template between +REF and -REF: V_c cos phi, V_c sin phi,
#: the rest drag Qy and Qx (pot numbers 100 n + k)
CONSTANT_POTS = (13, 14, 17, 20)


def trim_constant_pots(patch, N):
    """The operators' trim of the ungrounded constant pots, with their loads connected.

    An ungrounded pot across +REF and -REF gives ``-100 + 200 a`` unloaded; its load divides
    the whole output, and pot-set (which reads the ratio with the bottom grounded) corrects
    only the ``a`` term, so a small constant (a rest drag of a few volts) is off by about
    ``25 R/R_L`` volts - a mean force at every node (docs/realism.md, Case A). The operators
    set these dials in RESET, with the load connected, until the output (the node's
    acceleration) read right. Here each such pot of a realistic patch is given the setting
    whose pot-set dial ``a`` makes the loaded output ``(-100 + 200 a) / (1 + a (1 - a) r)``
    equal the wanted ``-100 + 200 c`` (r = R/R_L of its wiring). Pots without loading or
    pot-set are left alone. Returns the number of pots trimmed."""
    from scipy.optimize import brentq
    from ..engine import compile_patch
    compile_patch(patch)                  # the compile step counts every pot's load
    count = 0
    for n in range(1, N):
        for k in CONSTANT_POTS:
            pot = patch.components.get(f"P{100 * n + k:04d}")
            if pot is None or getattr(pot, "grounded", True) or not getattr(pot, "fx_pot_set", False):
                continue
            r = pot.load_r()
            if r <= 0.0:
                continue
            v = 2.0 * float(pot.setting) - 1.0
            a = brentq(lambda a: (2.0 * a - 1.0) / (1.0 + a * (1.0 - a) * r) - v, 0.0, 1.0,
                       xtol=1e-12)
            pot.setting = a / (1.0 + a * (1.0 - a) * r)     # pot-set's target; its dial is a
            count += 1
    return count


def null_rest_drag(dsg: Design, patch, realism, seed=None, passes=3):
    """The operators' null of the node accelerations in RESET: the rest-drag pots trimmed.

    With the rope at its rest state (every perturbation integrator at zero, the buoy still)
    the node accelerations ``A(10n)``, ``A(10n+1)`` must read zero; on the machine as it was
    they do not (the squarers' chord error at the rest velocity, the amplifier offsets, the
    loaded pots), and the mean force drives the nodes off their rest positions. The operators
    turned the rest-drag dials (``P(100n+17)`` into Qy, ``P(100n+20)`` into Qx) in RESET until
    the accelerations nulled. Here the same circuit with zero ICs and the start-up ramp at 0
    (the ``ic="rest"`` patch: same pots, same seeded machine) is read in RESET, each rest-drag
    setting moved by the reading over its path gain (``A(10n)`` takes ``P(100n+17)`` through the
    Qy summer and a gain-``g_Qy`` cord: +g_Qy x its output, 200 V per unit of setting), three
    passes for the mass-matrix coupling; the settings found go onto ``patch``'s pots."""
    from .. import realism as rl
    from dataclasses import replace as dc_replace
    rest = rl.apply(load_design_patch(dc_replace(dsg, ic="rest")), realism, seed=seed)
    trim_constant_pots(rest, dsg.N)
    sc = dsg.scales
    for _ in range(passes):
        prog = rl.compile(rest)
        _, _, rec = prog.start()
        idx = {name: i for i, name in enumerate(prog.slot_names)}
        for n in range(1, dsg.N):
            for acc, k, g in ((10 * n, 17, sc.g_Qy[n - 1]), (10 * n + 1, 20, sc.g_Qx[n - 1])):
                e = float(rec[0][idx[f"A{acc:03d}.out"]])
                pot = rest.components[f"P{100 * n + k:04d}"]
                pot.setting = min(max(float(pot.setting) - e / (float(g) * 2.0 * V_REF), 0.0), 1.0)
    for n in range(1, dsg.N):
        for k in (17, 20):
            name = f"P{100 * n + k:04d}"
            patch.components[name].setting = rest.components[name].setting


def _loop_change(last, prev, N, tol=TOL):
    M = N - 1
    ys, xs = last[:, :M], last[:, M:]
    major = np.maximum(np.sqrt(np.ptp(ys, 0) ** 2 + np.ptp(xs, 0) ** 2), 1e-9)
    d = np.sqrt((last[:, :M] - prev[:, :M]) ** 2 + (last[:, M:] - prev[:, M:]) ** 2).max(0)
    ch = d / major
    return float(ch.max()), bool(np.all(ch <= tol))


def _overloads(result):
    """Overload lamps, except the start-up ramp R1 (it rests at the reference by design)."""
    return [o for o in result.overloads if o.component != "R1"]


def reduce_result(dsg: Design, result, periods) -> dyn.PeriodicRun:
    """The last wave period of the record in problem units, as a dynamics.PeriodicRun (so the
    report's reductions, ``dynamics.motions_table``/``tension_table``, apply unchanged)."""
    cm, sc = dsg.cm, dsg.scales
    N, M, nrec = dsg.N, dsg.M, dsg.nrec
    al = dsg.alpha
    sl = slice(-nrec - 1, None)
    tm = result.t[sl]
    tp = tm / sc.beta
    X = np.zeros((nrec + 1, N + 1, 1))
    Y = np.zeros_like(X)
    ex = replace(cm.excitation, ramp_periods=0.0)
    x0, y0 = dyn.excitation(tp, ex)
    X[:, 0, 0], Y[:, 0, 0] = x0, y0
    xd = np.zeros((nrec + 1, M, 1))
    yd = np.zeros_like(xd)
    for n in range(1, N):
        Y[:, n, 0] = result.signal(f"I{4 * n - 2:02d}")[sl] / (-al[n] * sc.s_d)
        X[:, n, 0] = result.signal(f"I{4 * n:02d}")[sl] / (al[n] * sc.s_d)
        yd[:, n - 1, 0] = result.signal(f"I{4 * n - 3:02d}")[sl] / (al[n] * sc.s_v)
        xd[:, n - 1, 0] = result.signal(f"I{4 * n - 1:02d}")[sl] / (-al[n] * sc.s_v)
    # T'_n of every segment from the machine's difference summers (eqs 44/45, 48)
    Tp = np.zeros((nrec + 1, N, 1))
    for n in range(1, N + 1):
        dy = result.signal(f"A{seg_amp(N, n, 'y'):03d}")[sl] / (-al[n] * sc.s_ddy[n])
        dx = result.signal(f"A{seg_amp(N, n, 'x'):03d}")[sl] / (-al[n] * sc.s_ddx[n])
        th = cm.rest.theta[n]
        Tp[:, n - 1, 0] = cm.kappa[n] * (dy * math.sin(th) + dx * math.cos(th)) / cm.rest.s[n]
    return dyn.PeriodicRun(cm=cm, t=tp, x=X, y=Y, xd=xd, yd=yd, Tp=Tp, periods=periods,
                           converged=np.array([False]), change=np.array([np.nan]))


def machine_tension_table(dsg: Design, result, prun) -> list[dict]:
    """Top / middle / bottom from the strip-chart channels (the tension summers A13x):
    mean = rest tension + mean perturbation; min, max; amplitude = (max - min)/2 (lb)."""
    rs = dsg.cm.rest
    al = dsg.alpha
    rows = []
    sl = slice(-dsg.nrec, None)      # one period, the repeated end point dropped
    for pos, n in tension_channels(dsg).items():
        Tp = result.signal(f"A{tension_amp(dsg.N, n):03d}")[sl] * al[n] / dsg.scales.s_T[n]
        Tt = rs.T[n] + Tp
        rows.append({"where": pos, "segment": n, "rest_lb": float(rs.T[n]), "mean_lb": float(Tt.mean()),
                     "min_lb": float(Tt.min()), "max_lb": float(Tt.max()),
                     "amplitude_lb": float((Tt.max() - Tt.min()) / 2)})
    return rows


def _slack_mark(r):
    return "X" if r.get("slack") else ""


def run_case(case, height, period, segments=10, *, periods=None, design_height=None,
             max_periods=MAX_PERIODS, fast=True, ic="prerun", realism=None,
             seed=None, drag_boost=False, trim=False) -> MachineRun:
    """Design, generate, run and reduce one case; ``ic='prerun'`` (default) starts the
    integrators on the pre-run's orbit, ``ic='rest'`` at rest with the start-up ramp.
    ``realism``/``seed``: the machine as it really was (see :func:`run_design`)."""
    dsg = design(case, height, period, segments, design_height=design_height, ic=ic,
                 drag_boost=drag_boost)
    return run_design(dsg, periods=periods, max_periods=max_periods, fast=fast,
                      realism=realism, seed=seed, trim=trim)


def direct_run(dsg: Design) -> dyn.PeriodicRun:
    """The direct model's periodic solution of the same CaseModel (RK4 shooting)."""
    if dsg.prerun is not None and dsg.scales.design_height == dsg.height:
        return dsg.prerun
    return dyn.run_periodic(dsg.cm.with_excitation(height=dsg.height, period=dsg.period))


# ----------------------------------------------------------------------------------------------
# Tables, CSV, files
# ----------------------------------------------------------------------------------------------
MOTION_COLUMNS = ("node", "rope_angle_deg", "major_axis_angle_deg", "major_axis_ft", "minor_axis_ft",
                  "sense", "slack")
TENSION_COLUMNS = ("where", "mean_lb", "min_lb", "max_lb", "amplitude_lb", "slack")
#: The motion columns compared with the report's printed "Motions of nodes" (key, heading,
#: format, difference as a percentage of the printed value).
REPORT_COLUMNS = (("rope_angle_deg", "ROPE ANGLE", ".1f", False),
                  ("major_axis_angle_deg", "MAJOR ANGLE", ".1f", False),
                  ("major_axis_ft", "MAJOR FT", ".2f", True),
                  ("minor_axis_ft", "MINOR FT", ".2f", False))
SENSE_NOTE = ("SENSE: the loop's direction in the report's picture (downstream to the right, "
              "up upward); the report prints X for cw and nothing for ccw")


def _sense(cw):
    return "cw" if cw else "ccw"


def report_motions(d) -> list[dict]:
    """The report's printed motions of nodes for this case and wave (node_motions.csv), or
    ``[]`` when the project holds none for it."""
    return [r for r in dyn.load_node_motions(d.case)
            if r["wave_height_ft"] == float(d.height) and r["wave_period_s"] == float(d.period)]


def format_report_comparison(mr: MachineRun) -> str:
    """The machine's motions beside the report's printed values, with the differences (the
    major axis also in percent), as ``mooring static --page`` prints Phase I; empty when the
    project holds no printed values for the case and wave."""
    ref = {r["node"]: r for r in report_motions(mr.design)}
    if not ref:
        return ""

    def cell(v, fmt):
        return f"{v:{fmt}}" if v is not None and math.isfinite(v) else ""

    d = mr.design
    out = [f"BESIDE THE REPORT (Motions of nodes, case {d.case}, {d.height:g} ft, "
           f"{d.period:g} s): MACH machine, PAGE printed, DIFF machine - printed", "",
           f"{'':<5s}" + "".join(f"{h:>24s}" for _, h, _, _ in REPORT_COLUMNS) +
           f"{'MAJOR':>7s}{'SENSE':>12s}",
           f"{'NODE':<5s}" + f"{'MACH':>8s}{'PAGE':>8s}{'DIFF':>8s}" * len(REPORT_COLUMNS) +
           f"{'DIFF %':>7s}{'MACH':>6s}{'PAGE':>6s}"]
    for r in mr.motions:
        p = ref.get(r["node"])
        line = f"{r['node']:<5d}"
        pct = ""
        for key, _, fmt, percent in REPORT_COLUMNS:
            m, q = r[key], (p[key] if p else float("nan"))
            diff = m - q if math.isfinite(q) else float("nan")
            line += f"{cell(m, fmt):>8s}{cell(q, fmt):>8s}{cell(diff, '+' + fmt):>8s}"
            if percent and math.isfinite(q) and q > 0:
                pct = f"{100.0 * diff / q:+.1f}"
        line += f"{pct:>7s}{_sense(r['cw']):>6s}{_sense(p['cw']) if p else '':>6s}"
        if p and p.get("flag"):
            line += f"  ({p['flag']})"
        out.append(line)
    out += ["", "(printed values as transcribed in node_motions.csv; a flag says how a value "
            "was read)"]
    return "\n".join(out) + "\n"


def format_tables(mr: MachineRun) -> str:
    d = mr.design
    out = io.StringIO()
    w = out.write
    w(f"MOTIONS OF NODES   case {d.case}, {d.N} segments, wave height {d.height:g} ft, "
      f"period {d.period:g} s\n")
    w(f"{'NODE':>4} {'ROPE ANGLE':>11} {'MAJOR AXIS':>11} {'MAJOR AXIS':>11} {'MINOR AXIS':>11} "
      f"{'SENSE':>6}{' SLACK' if mr.slack else ''}\n")
    w(f"{'':>4} {'DEG':>11} {'ANGLE DEG':>11} {'FT':>11} {'FT':>11}\n")
    for r in mr.motions:
        w(f"{r['node']:>4} {r['rope_angle_deg']:>11.1f} {r['major_axis_angle_deg']:>11.1f} "
          f"{r['major_axis_ft']:>11.2f} {r['minor_axis_ft']:>11.2f} {_sense(r['cw']):>6}"
          f"{'  ' + _slack_mark(r) if mr.slack else ''}\n")
    w(f"({SENSE_NOTE})\n")
    w("\nTENSIONS (lb)\n")
    w(f"{'':>8} {'MEAN':>9} {'MIN':>9} {'MAX':>9} {'AMPLITUDE':>10}\n")
    for r in mr.tensions:
        w(f"{r['where']:>8} {r['mean_lb']:>9.0f} {r['min_lb']:>9.0f} {r['max_lb']:>9.0f} {r['amplitude_lb']:>10.0f}"
          f"{'  SLACK' if r.get('slack') else ''}\n")
    if mr.slack:
        w("\n" + dyn.slack_text(mr.slack) + "\n")
    comparison = format_report_comparison(mr)
    if comparison:
        w("\n" + comparison)
    return out.getvalue()


def machine_summary(mr: MachineRun) -> str:
    sc = mr.design.scales
    st = "steady" if mr.converged else "NOT steady"
    lamps = ", ".join(f"{o.component}" for o in mr.overloads[:8]) or "none"
    return (f"machine: {mr.periods} wave periods of OPERATE ({st}: last two periods differ by "
            f"{100 * mr.change:.2f} % of a major axis), {mr.seconds:.1f} s "
            f"({getattr(mr.result, 'path', '')}); beta {sc.beta:g}, "
            f"s_d {sc.s_d:g} V/ft, s_v {sc.s_v:g} V/(ft/s), s_a {sc.s_a:g} V/(ft/s^2); "
            f"overload lamps: {lamps}" + (f"; {dyn.slack_text(mr.slack)}" if mr.slack else ""))


def motions_csv(rows) -> str:
    buf = io.StringIO()
    wr = csv.writer(buf, lineterminator="\n")
    wr.writerow(MOTION_COLUMNS)
    for r in rows:
        wr.writerow([r["node"], f"{r['rope_angle_deg']:.2f}", f"{r['major_axis_angle_deg']:.2f}",
                     f"{r['major_axis_ft']:.3f}", f"{r['minor_axis_ft']:.3f}", _sense(r["cw"]),
                     _slack_mark(r)])
    return buf.getvalue()


def tensions_csv(rows) -> str:
    buf = io.StringIO()
    wr = csv.writer(buf, lineterminator="\n")
    wr.writerow(TENSION_COLUMNS)
    for r in rows:
        wr.writerow([r["where"]] + [f"{r[k]:.1f}" for k in TENSION_COLUMNS[1:-1]] + [_slack_mark(r)])
    return buf.getvalue()


def xy_loops(mr: MachineRun):
    """``[(label, downstream_ft, down_ft, phase_marks)]`` of every node pen of the X-Y record:
    each pen's volts times its scale, the downstream pen (``y'``) first."""
    from ..recorders import xy_specs
    out = []
    for pen, xc, yc in xy_specs(mr.result):
        h = np.asarray(mr.result.signals[xc.ref], dtype=float) * (xc.scale or 1.0)
        v = np.asarray(mr.result.signals[yc.ref], dtype=float) * (yc.scale or 1.0)
        out.append((pen.get("label") or yc.signal, h, v, pen.get("phase_marks")))
    return out


#: The X-Y sheets a study has built in this process, by layout (``write_xy_loops(...,
#: reuse=True)``): drawing a sheet of many panels is most of a run's time, and building its
#: figure, axes, ticks and labels again for every run is a third of that. A sheet of the same
#: layout is reused with its data, limits and titles replaced; it draws the same pixels as a
#: new one (``tests/mooring/test_phase2_plots.py``).
_XY_SHEETS = {}


def _kept(cache, key, build):
    """``cache[key]`` (a sheet of one layout), built by ``build()`` and kept there where
    missing; built anew every time without a cache."""
    if cache is None:
        return build()
    if key not in cache:
        cache[key] = build()
    return cache[key]


def _xy_sheet(rows, cols, panels, cache=None):
    """(figure, suptitle, [(axes, whole line, last-period line, [mark lines])]) of the sheet
    with ``panels`` (each panel's phase-mark labels, or None for no legend); from ``cache``
    (a dict) when it holds one of this layout, else built (and put there)."""
    return _kept(cache, (rows, cols, panels), lambda: _new_xy_sheet(rows, cols, panels))


def _new_xy_sheet(rows, cols, panels):
    from matplotlib.figure import Figure

    from ..recorders.xyplotter import SHEET_IN
    fig = Figure(figsize=SHEET_IN, facecolor="white")
    title = fig.suptitle("", fontsize=11, fontweight="bold", y=0.985)
    gs = fig.add_gridspec(rows, cols, left=0.06, right=0.97, bottom=0.06, top=0.90,
                          wspace=0.4, hspace=0.5)
    axes = []
    for k, marks in enumerate(panels):
        ax = fig.add_subplot(gs[k // cols, k % cols])
        whole, = ax.plot([], [], color="#b8c4dc", lw=0.5)
        last, = ax.plot([], [], color="#1b3f8f", lw=1.1)
        ax.set_aspect("equal")
        ax.grid(True, color="#dddddd", lw=0.5)
        ax.tick_params(labelsize=7)
        ax.set_xlabel("y' downstream (ft) \u2192", fontsize=8)
        ax.set_ylabel("x' down (ft)", fontsize=8)
        ax.set_title("", fontsize=9)
        dots = [ax.plot([], [], ls="none", marker="o", ms=4, mec="#c0392b",
                        mfc="#c0392b" if j == 0 else "white", label=mark)[0]
                for j, mark in enumerate(marks or ())]
        if marks is not None:
            ax.legend(fontsize=6, loc="upper right")
        axes.append((ax, whole, last, dots))
    return fig, title, axes


def write_xy_loops(mr: MachineRun, path, dpi=100, reuse=False, stamp=None):
    """The X-Y record as the report drew it: one panel per node, in feet, downstream to the
    right and down downward (up upward), equal scales, the last wave period bold over the
    whole record, the phase marks of the last period. ``reuse``: draw on this process's
    sheet of the same layout, if a study has built one (see ``_XY_SHEETS``); ``stamp``: a
    sentence drawn in red across the top (:func:`stamp_slack`)."""
    from ..recorders.xyplotter import _grid_shape, _interp_at, phase_mark_times
    loops = xy_loops(mr)
    d = mr.design
    rows, cols = _grid_shape(max(len(loops), 1))
    last = slice(-d.nrec - 1, None)
    t_last = float(mr.result.t[-d.nrec - 1]) if len(mr.result.t) > d.nrec else 0.0
    marks = [phase_mark_times(m, mr.result) for _, _, _, m in loops]
    fig, title, axes = _xy_sheet(rows, cols, tuple(
        tuple(label for label, _ in mk) if spec else None
        for (_, _, _, spec), mk in zip(loops, marks)), _XY_SHEETS if reuse else None)
    title.set_text(f"Case {d.case}, {d.N} segments: node loops, H {d.height:g} ft, T "
                   f"{d.period:g} s (downstream to the right, up upward)")
    for (label, h, v, _), mk, (ax, whole, bold, dots) in zip(loops, marks, axes):
        whole.set_data(h, v)
        bold.set_data(h[last], v[last])
        span = max(float(np.ptp(h[last])), float(np.ptp(v[last])), 1e-3) * 0.65
        hc, vc = float(np.mean(h[last])), float(np.mean(v[last]))
        ax.set_xlim(hc - span, hc + span)
        ax.set_ylim(vc + span, vc - span)  # down downward
        ax.set_title(label, fontsize=9)
        for dot, (_, times) in zip(dots, mk):
            times = [tm for tm in times if tm >= t_last - 1e-9]
            dot.set_data(*_interp_at(mr.result, h, v, times))
    return _save_stamped(fig, Path(path), dpi, stamp)


def tension_traces(mr: MachineRun):
    """``[(row, t_problem, lb)]``: the total tension T = T_rest + T' of each strip-chart
    channel (top, middle, bottom) in lb over the whole record."""
    rs, al = mr.design.cm.rest, mr.design.alpha
    t = np.asarray(mr.result.t_problem, dtype=float)
    out = []
    for row in mr.tensions:
        n = row["segment"]
        Tp = mr.result.signal(f"A{tension_amp(mr.design.N, n):03d}") * al[n] / \
            mr.design.scales.s_T[n]
        out.append((row, t, rs.T[n] + Tp))
    return out


#: The strip-chart figures a study has built in this process, by number of channels
#: (``write_tension_chart(..., reuse=True)``), as ``_XY_SHEETS``: building the figure, its axes
#: and ticks again for every run costs a third of drawing it; a reused chart is redrawn with the
#: run's traces, means, limits (autoscaled again) and titles and draws the same pixels as a new
#: one (``tests/mooring/test_phase2_plots.py``).
_STRIP_SHEETS = {}


def _strip_sheet(rows, cache=None):
    """(figure, suptitle, [(axes, trace, mean line, mean label)]) of a strip chart of ``rows``
    channels; from ``cache`` (a dict) when it holds one, else built (and put there)."""
    return _kept(cache, rows, lambda: _new_strip_sheet(rows))


def _new_strip_sheet(rows):
    from matplotlib.figure import Figure
    fig = Figure(figsize=(11.0, 2.2 * rows + 0.8), facecolor="white")
    title = fig.suptitle("", fontsize=11, fontweight="bold")
    axes = []
    for k in range(rows):
        ax = fig.add_subplot(rows, 1, k + 1)
        trace, = ax.plot([], [], color="#1b3f8f", lw=0.9)
        mean = ax.axhline(0.0, color="#c0392b", lw=0.8, ls="--")
        label = ax.text(1.0, 0.0, "", transform=ax.get_yaxis_transform(), va="center",
                        ha="left", fontsize=8, color="#c0392b")
        ax.tick_params(labelsize=7)
        ax.grid(True, color="#dddddd", lw=0.5)
        axes.append((ax, trace, mean, label))
    if rows:
        ax.set_xlabel("time (s)", fontsize=8)
    fig.subplots_adjust(right=0.88, hspace=0.6, top=0.88)
    return fig, title, axes


def write_tension_chart(mr: MachineRun, path, dpi=100, reuse=False, stamp=None):
    """The strip chart of the tensions at top, middle and bottom in lb (total tension: rest
    plus perturbation), the last two wave periods, each with its mean as a dashed line.
    ``reuse``: draw on this process's chart of as many channels, if a study has built one
    (see ``_STRIP_SHEETS``); ``stamp``: as :func:`write_xy_loops`."""
    d = mr.design
    traces = tension_traces(mr)
    fig, title, axes = _strip_sheet(len(traces), _STRIP_SHEETS if reuse else None)
    title.set_text(f"Case {d.case}: tension at top, middle and bottom (lb), H {d.height:g} ft, "
                   f"T {d.period:g} s")
    t_end = float(traces[0][1][-1]) if traces else 0.0
    for (row, t, lb), (ax, trace, mean, label) in zip(traces, axes):
        keep = t >= t_end - 2 * d.period - 1e-9
        trace.set_data(t[keep], lb[keep])
        mean.set_ydata([row["mean_lb"], row["mean_lb"]])
        label.set_position((1.0, row["mean_lb"]))
        label.set_text(f" mean {row['mean_lb']:,.0f} lb")
        ax.set_ylabel(f"{row['where']}\nT{row['segment']} (lb)", fontsize=8)
        ax.set_title(f"{row['where']}: mean {row['mean_lb']:,.0f} lb, amplitude "
                     f"{row['amplitude_lb']:,.0f} lb (rest {row['rest_lb']:,.0f} lb)",
                     fontsize=8, loc="left")
        ax.relim()
        ax.autoscale_view()
    return _save_stamped(fig, Path(path), dpi, stamp)


def write_outputs(mr: MachineRun, folder, plots=True, reuse=False) -> list:
    """motions.csv, tensions.csv, tables.txt, xy.png (the node loops in feet, downstream to
    the right), stripchart.png (the tensions in lb with their means) and the patch, each
    written whole; the plots of a slack run stamped with ``dynamics.slack_text``. ``reuse``:
    the plots drawn on the process's figures of their layout (a study's runs, see
    :func:`write_xy_loops`)."""
    from ..recorders import atomic_write
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    d = mr.design
    files = {"motions.csv": motions_csv(mr.motions), "tensions.csv": tensions_csv(mr.tensions),
             f"dynamic_{d.case}_{d.N}seg.yaml": mr.patch_text, "tables.txt": format_tables(mr)}
    written = []
    for name, text in files.items():
        with atomic_write(folder / name) as fh:
            fh.write(text)
        written.append(folder / name)
    if plots:
        stamp = dyn.slack_text(mr.slack) if mr.slack else None
        written.append(write_xy_loops(mr, folder / "xy.png", reuse=reuse, stamp=stamp))
        written.append(write_tension_chart(mr, folder / "stripchart.png", reuse=reuse,
                                           stamp=stamp))
    return written


def _stamp_text(fig, text, w):
    """The red sentence of a slack run across the top of ``fig`` (``w`` pixels wide)."""
    return fig.text(0.5, 0.995, text, color="red", fontsize=max(7, int(w / 230)), ha="center",
                    va="top", wrap=True, bbox=dict(facecolor="white", edgecolor="red"))


def _save_stamped(fig, path, dpi, stamp=None):
    """Save ``fig`` (``recorders.save_figure``), with ``stamp`` (a sentence, or None) drawn
    over it as :func:`stamp_slack` draws it on the written plot: the same pixels, one
    rendering. The stamp is taken off again (the figure may be a study's reused one)."""
    from .. import defaults
    from ..recorders import save_figure
    mark = None if stamp is None else _stamp_text(fig, stamp, round(fig.get_figwidth() * dpi))
    try:
        return save_figure(fig, path, dpi=dpi, png_level=defaults.PLOT_PNG_LEVEL)
    finally:
        if mark is not None:
            mark.remove()


def stamp_slack(path, text):
    """Mark a written plot of a slack run: the sentence of ``dynamics.slack_text`` in red
    across its top, the plot otherwise unchanged (rewritten whole)."""
    import matplotlib.image as mpimg
    from matplotlib.figure import Figure
    from ..recorders import atomic_write
    img = mpimg.imread(str(path))
    h, w = img.shape[:2]
    fig = Figure(figsize=(w / 100.0, h / 100.0), dpi=100)
    ax = fig.add_axes([0, 0, 1, 1])
    ax.imshow(img)
    ax.set_axis_off()
    _stamp_text(fig, text, w)
    with atomic_write(path, binary=True) as fh:
        fig.savefig(fh, format="png", dpi=100)


#: the report's ten height/period combinations (ft, s)
STUDY_WAVES = ((5, 2), (5, 4), (15, 4), (5, 8), (15, 8), (50, 8), (5, 16), (15, 16), (50, 16),
               (15, 32), (50, 32))


class StudyCase:
    """``sweep.run_cases`` case function: one (case, height, period) on the machine; writes the
    tables, the patch and the plots into ``OUT/<case>_<seg>seg_H<h>_T<p>/`` and returns the
    summary columns."""

    fieldnames = ("periods", "converged", "seconds", "overloads", "node1_major_ft",
                  "top_amplitude_lb", "top_mean_lb", "middle_amplitude_lb", "bottom_amplitude_lb",
                  "slack", "min_tension_lb")

    #: draw the plots on the process's figures of their layout (see ``_XY_SHEETS``)
    reuse_sheets = True
    #: run each case on the process's loaded and compiled program of its family, its values
    #: set on it (``phase2_shared.SharedPrograms``), instead of loading and compiling the
    #: case's patch; the patch text is still written, and the run is the run of that text
    share_programs = True

    def __init__(self, out_dir, ic="prerun", plots=True):
        self.out_dir = str(out_dir)
        self.ic = ic
        self.plots = plots

    def __call__(self, p):
        dsg = design(p["tr_case"], float(p["height_ft"]), float(p["period_s"]),
                     int(p["segments"]), ic=self.ic)
        if self.share_programs:
            doc = patch_document(dsg)
            mr = run_design(dsg, text=patch_text(dsg, document=doc),
                            program=_study_programs().program(dsg, doc))
        else:
            mr = run_design(dsg)
        folder = Path(self.out_dir) / (f"{p['tr_case']}_{int(p['segments'])}seg_H{_num(p['height_ft'])}"
                                       f"_T{_num(p['period_s'])}")
        write_outputs(mr, folder, plots=self.plots, reuse=self.reuse_sheets)
        t = {r["where"]: r for r in mr.tensions}
        return {"periods": mr.periods, "converged": mr.converged, "seconds": round(mr.seconds, 2),
                "overloads": len(mr.overloads), "node1_major_ft": round(mr.motions[0]["major_axis_ft"], 3),
                "top_amplitude_lb": round(t["top"]["amplitude_lb"], 1),
                "top_mean_lb": round(t["top"]["mean_lb"], 1),
                "middle_amplitude_lb": round(t["middle"]["amplitude_lb"], 1),
                "bottom_amplitude_lb": round(t["bottom"]["amplitude_lb"], 1),
                # segments through zero tension ("" when none): the result is not valid there
                "slack": " ".join(str(s["segment"]) for s in mr.slack),
                "min_tension_lb": round(float(np.min(mr.run.cm.rest.T[1:] + mr.run.Tp[:, :, 0].min(0))), 1)}


@functools.cache
def _study_programs():
    """This process's ``SharedPrograms`` of the dynamic study (made on first use)."""
    from .phase2_shared import SharedPrograms
    return SharedPrograms()


def study_cases(cases="ABCDEFGHIJKL", waves=STUDY_WAVES):
    """The twelve cases (Table 9: C, D, E, F, K, L on 4 segments) at the report's waves.
    The case letter is the value ``tr_case`` (``case`` is the sweep's case-id column)."""
    out = []
    for c in cases:
        seg = dyn.rest_state(c).segments
        for H, P in waves:
            out.append({"tr_case": c, "segments": seg, "height_ft": H, "period_s": P})
    return out


def run_study(out_dir, jobs=1, cases="ABCDEFGHIJKL", ic="prerun", progress=True, waves=STUDY_WAVES):
    """The study on the machine: ``OUT/results.csv`` (resumable) and one folder per run."""
    from ..sweep import run_cases
    return run_cases(study_cases(cases, waves), StudyCase(out_dir, ic=ic), out_dir, jobs=jobs,
                     progress=progress, label="mooring study --phase dynamic",
                     fingerprint=f"phase2 ic={ic}")


# ----------------------------------------------------------------------------------------------
# Command line: analogsim mooring dynamic / study --phase dynamic
# ----------------------------------------------------------------------------------------------
def add_phase2_parsers(msub):
    """Add ``dynamic`` and ``study`` to the ``analogsim mooring`` subcommands."""
    dp = msub.add_parser(
        "dynamic", help="Phase II: the node motions and tensions in waves on the machine (Figure 29)",
        description="Generate the Figure 29 circuit for one case and wave, run it on the emulated "
                    "PACE 231-R for whole wave periods until the node loops repeat, and reduce the "
                    "X-Y record and the strip chart to the report's tables.")
    dp.add_argument("--case", required=True, help="Table 9 case, A..L")
    dp.add_argument("--height", required=True, help="wave height, ft (peak to trough)")
    dp.add_argument("--period", required=True, help="wave period, s")
    dp.add_argument("--segments", default=None, help="10 or 4 (default: Table 9's)")
    dp.add_argument("--periods", default=None, help="run exactly N wave periods")
    dp.add_argument("--design-height", default=None,
                    help="scale the circuit for this wave height (ft) instead of --height")
    dp.add_argument("--ic", default="prerun",
                    help="prerun (default: integrator ICs from the digital pre-run's orbit) or "
                         "rest (start at rest and ramp the ellipse in, as the report did)")
    dp.add_argument("--trim", action="store_true",
                    help="with --realism: the operators' set-up, the constant pots trimmed "
                         "under load and the rest-drag pots nulled in RESET (docs/realism.md)")
    dp.add_argument("--drag-boost", action="store_true",
                    help="the slow nodes' drag velocities at gain 10, off the squarers' first "
                         "segment (docs/realism.md)")
    dp.add_argument("--csv", metavar="PATH|-", help="write the motions table as CSV (- for stdout)")
    dp.add_argument("--out", metavar="DIR", help="write motions.csv, tensions.csv, xy.png, "
                                                  "stripchart.png and the patch")
    from ..cli import add_realism_args
    add_realism_args(dp)
    dp.set_defaults(func=cmd_dynamic)
    sp = msub.add_parser("study", help="a whole study of the report on the machine",
                         description="Run the report's cases and waves on the machine "
                                     "(analogsim.sweep.run_cases: resumable results.csv).")
    sp.add_argument("--phase", required=True, help="static (every transcribed page, Phase I) "
                                                     "or dynamic (Table 9 cases x waves)")
    sp.add_argument("--out", default="study_dynamic", metavar="DIR", help="results folder")
    sp.add_argument("--jobs", default="1", help="processes")
    sp.add_argument("--cases", default="ABCDEFGHIJKL", help="subset of the cases, e.g. ACGI")
    sp.add_argument("--ic", default="prerun", help="prerun (default) or rest")
    sp.set_defaults(func=cmd_study)


def _number(text, what, kind=float):
    try:
        v = kind(str(text))
    except ValueError:
        raise Phase2Error(f"{what} expects a number, got {text!r}", field=what) from None
    if not (v > 0 and math.isfinite(v)):
        raise Phase2Error(f"{what} must be positive, got {text!r}", field=what)
    return v


def cmd_dynamic(args):
    import sys
    from ..recorders import atomic_write
    case = str(args.case).upper()
    if len(case) != 1 or case not in "ABCDEFGHIJKL":
        raise Phase2Error(f"--case must be one of A..L, got {args.case!r}", field="--case")
    H = _number(args.height, "--height")
    P = _number(args.period, "--period")
    seg = dyn.rest_state(case).segments if args.segments is None else _number(args.segments, "--segments", int)
    if seg not in (10, 4):
        raise Phase2Error(f"--segments must be 10 or 4, got {args.segments!r}", field="--segments")
    periods = None if args.periods is None else _number(args.periods, "--periods", int)
    if periods is not None and periods < 2:
        raise Phase2Error("--periods must be at least 2 (two periods are compared)", field="--periods")
    Hd = None if args.design_height is None else _number(args.design_height, "--design-height")
    if args.ic not in ("prerun", "rest"):
        raise Phase2Error(f"--ic must be prerun or rest, got {args.ic!r}", field="--ic")
    if args.trim and args.realism in (None, "ideal"):
        raise Phase2Error("--trim sets the dials of the machine as it was: give --realism",
                          field="--trim")
    dsg = design(case, H, P, seg, design_height=Hd, ic=args.ic, drag_boost=args.drag_boost)
    mr = run_design(dsg, periods=periods, realism=args.realism, seed=args.seed,
                    trim=args.trim)
    to_stdout = args.csv == "-"
    if not to_stdout:
        sys.stdout.write(format_tables(mr) + "\n" + machine_summary(mr) + "\n")
    else:
        print(machine_summary(mr), file=sys.stderr)
    if args.csv:
        text = motions_csv(mr.motions)
        if to_stdout:
            sys.stdout.write(text)
        else:
            with atomic_write(args.csv) as fh:
                fh.write(text)
    if args.out:
        try:
            write_outputs(mr, args.out)
        except OSError as exc:
            raise Phase2Error(f"cannot write into {args.out}: {exc}", file=args.out) from None
    return 0


def cmd_study(args):
    if args.phase == "static":
        from .phase1 import run_static_study
        out = args.out if args.out != "study_dynamic" else "study_static"
        rep = run_static_study(out, jobs=_number(args.jobs, "--jobs", int))
        print(f"{rep.cases} pages ({rep.ran} run now, {rep.resumed} resumed, {rep.failed} failed)"
              f" in {rep.elapsed:.0f} s; results in {Path(out) / 'results.csv'}")
        return 1 if rep.failed else 0
    if args.phase != "dynamic":
        raise Phase2Error(f"--phase must be static or dynamic, got {args.phase!r}",
                          field="--phase")
    jobs = _number(args.jobs, "--jobs", int)
    cases = str(args.cases).upper()
    bad = [c for c in cases if c not in "ABCDEFGHIJKL"]
    if bad or not cases:
        raise Phase2Error(f"--cases: unknown case(s) {''.join(bad)!r}", field="--cases")
    rep = run_study(args.out, jobs=jobs, cases=cases, ic=args.ic)
    lamps = [r for r in rep.rows if (r.get("overloads") or 0) > 0]
    unsteady = [r for r in rep.rows if r.get("converged") is False]
    slack = [r for r in rep.rows if r.get("slack")]
    print(f"{rep.cases} runs ({rep.ran} run now, {rep.resumed} resumed, {rep.failed} failed) in "
          f"{rep.elapsed:.0f} s: {len(lamps)} with overload lamps, {len(unsteady)} not steady, "
          f"{len(slack)} with a slack rope (the perturbation result not valid there: column "
          f"slack); results in {Path(args.out) / 'results.csv'}")
    return 1 if rep.failed else 0
