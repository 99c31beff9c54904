"""Phase II in absolute coordinates: why TR65-79 needed two phases (issue 6).

The report (Sect. II): the dynamic simulation was "calculated as a perturbation of the static
condition. This was necessary because the dynamic range of the analog computer was not great
enough to show accurately a small perturbation on a background of an already large
displacement"; and (Appendix, before eq. 36) "to simplify scaling and, in particular, to obtain
a higher degree of accuracy in the calculation of tensions, recourse is now made to the
perturbation technique."

This module builds the circuit the report did *not* build: the lumped rope as a full nonlinear
simulation in absolute coordinates.  The integrators carry the node positions X_n (depth) and
Y_n (offset), rest state plus motion, scaled so that the rest state (thousands of feet) fits the
reference; a 15-ft wave then moves the nodes by tens of millivolts.  Per segment the length and
angle come from a servo resolver in inverse mode, the tension from an elastic law whose
unstretched length makes the rest state an equilibrium, and the force components with a spare
cup of the same resolver.  The drag is the absolute k |V| V of the node velocity relative
to the current (diode squarers), the weight in water a constant per node, the mass matrix that of
``phase2`` (constant, eq. 61, as an algebraic loop).  ``docs/absolute.md`` describes it.

Signals (volts; every amplifier inverts)

==================  ================================  =========================================
amplifier           output                            inputs
==================  ================================  =========================================
I(4n-3)  VY         +s_v y._n                         Ay through a pot (s_v / (beta s_a))
I(4n-2)  PY         -s_Y Y_n  (IC: s_Y Y_rest)        VY through a pot (s_Y / (beta s_v))
I(4n-1)  VX         +s_v x._n                         Ax through a pot
I(4n)    PX         -s_X X_n  (IC: s_X X_rest)        VX through a pot
A(20n+10), +11      +s_Y Y_n, +s_X X_n                inverters of PY, PX
A(20n)   Ay         -s_a y''_n                        T_n sin th_n (segment n), -T_(n+1) sin th_(n+1),
                                                      Qy, the rest-balance constant, loop K/J
A(20n+1) Ax         -s_a x''_n                        -T_n cos th_n, T_(n+1) cos th_(n+1),
                                                      Qx, the weight constant, loop K/I
A(20n+4), +5        -s_w V_N, -s_w V_T                eq 60 (as phase2: servo-set tan phi pots)
A(20n+6)            -s_v x._n                         inverter of VX
SQ(2n-1), SQ(2n)    -s_DN D_N, -s_DT D_T              abs_square (|V| V), eqs 53-54
A(20n+8), +9        +s_DN D_N, +s_DT D_T              inverters
A(20n+7), +12       +s_Qy Qy, +s_Qx Qx                eq 52: the whole drag (not Q - Q_rest)
A(200+20n)   DX     +s_D (X_n - X_(n-1))              segment n: position differences
A(200+20n+1) DY     +s_D (Y_(n-1) - Y_n)
SR(n) (inverse)     r = s_D L_n, theta = th_n         x <- DX, y <- DY; cup c1 <- -s_D s0_n
A(200+20n+5), +6    -10 s_D (dX - s0 cos th), +s_T T_n cos th_n    DX, cup c1_cos; then kappa/s
A(200+20n+8), +9    -10 s_D (dY - s0 sin th), +s_T T_n sin th_n    DY, cup c1_sin; then kappa/s
A(200+20n+7), +10   -s_T T_n cos th_n, -s_T T_n sin th_n           inverters (the node above)
A(200+20n+2), +3    -10 s_D (L_n - s0_n), +s_T T_n    r minus s0, then kappa/s: the strip chart
==================  ================================  =========================================

The elastic law is T_n = (kappa_n / s_n) (L_n - s0_n) with s0_n = L_rest,n - T_rest,n s_n/kappa_n:
the rest tension at the rest length, the perturbation model's T'_n = kappa s'_n / s_n for small
motions.  Its force components are T cos th = T dX / L = (kappa/s)(dX - s0 cos th) and
T sin th = (kappa/s)(dY - s0 sin th): the segment vector less the unstretched length resolved
along it (cup c1 of the segment's resolver, fed from the reference).  So no algebraic loop
passes through the resolver, and each force is, as the tension is, a difference of two
nearly equal large voltages (dX ~ 1,500 ft against s0 cos th, 10 ft apart) times ~100.

The weight constant of node n is W_n = T_n cos th_n - T_(n+1) cos th_(n+1) - Qx_rest,n
(its wet weight: 680-720 lb for Case C, against 706 lb from the rope and meter weights); the
horizontal constant is the small residual of the current inversion (the perturbation model drops
it by eq. 39).  With both, the rest state is an equilibrium of the circuit.

Case C (4 segments) needs 5 resolvers (4 segments and the buoy drive); the 231-R had 4, so the
patch runs on ``pace-231r-large`` (an integrator oscillator for the buoy would free one).
"""
from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import numpy as np

from . import dynamics as dyn
from . import phase2 as p2
from ..scaling import builder

V_REF = 100.0
LIM = V_REF / p2.MARGIN
MACHINE = "pace-231r-large"
#: RK4 steps per wave period; on a realism profile the step is cut further so that h wn <= 1
#: for every servo shaft (RK4 follows a servo there; docs/realism.md, engine notes)
STEPS_PER_PERIOD = 384
SERVO_HW = 1.0


class AbsoluteError(p2.Phase2Error):
    """An absolute-coordinates patch problem (scaling, case)."""


@dataclass
class AbsScales:
    s_X: float            # V/ft, absolute depth X_n
    s_Y: float            # V/ft, absolute offset Y_n
    s_D: float            # V/ft, segment components and length (resolver inputs, r)
    s_T: float            # V/lb, absolute tensions
    s_v: float            # V/(ft/s)
    s_a: float            # V/(ft/s^2)
    beta: float
    s_w: np.ndarray
    s_Qy: np.ndarray
    s_Qx: np.ndarray
    g_Qy: np.ndarray
    g_Qx: np.ndarray
    estimates: dict = field(default_factory=dict)


@dataclass
class AbsDesign(p2.NodeTiming):
    case: str
    segments: int
    height: float
    period: float
    cm: dyn.CaseModel
    scales: AbsScales
    X: np.ndarray         # rest positions, nodes 0..N (ft)
    Y: np.ndarray
    L: np.ndarray         # rest segment lengths (chords), index 1..N
    theta: np.ndarray     # rest chord angles
    s0: np.ndarray        # unstretched lengths of the elastic law
    Cx: np.ndarray        # weight constant per moving node (lb)
    Cy: np.ndarray        # horizontal rest-balance constant (lb)
    steps_per_period: int
    ic: str = "prerun"
    prerun: object = None
    nrec: int = p2.NREC



def rest_geometry(cm: dyn.CaseModel):
    """Rest positions, chord lengths and angles, unstretched lengths and the node constants that
    make the rest state an equilibrium of the absolute equations."""
    rs = cm.rest
    X, Y = np.asarray(rs.x, float), np.asarray(rs.y, float)
    dX = X[1:] - X[:-1]
    dY = Y[:-1] - Y[1:]
    L = np.concatenate([[np.nan], np.hypot(dX, dY)])
    th = np.concatenate([[np.nan], np.arctan2(dY, dX)])
    T, s, kap = rs.T, rs.s, cm.kappa
    s0 = L - T * s / kap
    f = cm.fast()
    qx0, qy0 = f["qx0"][:, 0], f["qy0"][:, 0]
    Tn, Tp = T[1:-1], T[2:]
    Cx = Tn * np.cos(th[1:-1]) - Tp * np.cos(th[2:]) - qx0
    Cy = -(Tn * np.sin(th[1:-1]) - Tp * np.sin(th[2:])) - qy0
    return X, Y, L, th, s0, Cx, Cy


def design(case, height, period, segments=4, *, design_height=None, ic="prerun",
           steps_per_period=STEPS_PER_PERIOD, p2design=None) -> AbsDesign:
    """Scale the absolute circuit: positions, lengths and tensions to their absolute ranges;
    velocities as phase2 (the same motions); accelerations within the cup pots' range; the
    time scale the slowest of phase2's and what the integrator pots allow."""
    d2 = p2design if p2design is not None else p2.design(
        case, height, period, segments, design_height=design_height,
        ic="prerun" if design_height is None or float(design_height) == float(height) else "rest")
    cm = d2.cm
    pk = d2.prerun
    if pk is None:
        raise AbsoluteError("the phase2 design has no pre-run")
    X, Y, L, th, s0, Cx, Cy = rest_geometry(cm)
    N, M = cm.N, cm.M
    Hd = d2.scales.design_height
    rs = cm.rest
    disp = max(Hd / 2, float(np.max(np.abs(pk.x))), float(np.max(np.abs(pk.y))))
    s_X = p2.nice_floor(LIM / (float(np.max(X)) + disp))
    s_Y = p2.nice_floor(LIM / (float(np.max(Y)) + disp))
    s_D = p2.nice_floor(LIM / (float(np.nanmax(L)) + disp))
    Tmax = float(np.max(rs.T[1:] + np.max(np.abs(pk.Tp[:, :, 0]), axis=0)))
    s_T = p2.nice_floor(LIM / Tmax)
    peaks = p2.prerun_peaks(cm)
    # accelerations: the pre-run's peaks, and the cup pots s_a / (J s_T) <= 10 (gain 10 x pot 1)
    sa_lim = 10.0 * float(min(np.min(cm.J), np.min(cm.I))) * s_T
    acc = float(np.max(peaks["acc"]))  # 0 at rest (no wave): only the cup pots bound it
    sa_max = min(LIM / acc, sa_lim) if acc > 0 else sa_lim
    s_a = p2.nice_floor(sa_max)
    s_v = d2.scales.s_v
    # the velocity integrators' pots s_v / (beta s_a) <= 10: the machine runs slower if needed
    beta = None
    for b in p2.BETAS:
        if b >= d2.scales.beta * (1 - 1e-9) and s_v / (b * s_a) <= 10.0 * (1 + 1e-9):
            beta = b
            break
    if beta is None:
        raise AbsoluteError("no time scale fits the velocity integrators")
    cphi = np.cos(cm.phi)
    s_w = s_v / cphi
    dq = V_REF * np.maximum(cm.kN, cm.kT) / s_w ** 2
    f0 = cm.fast()
    qy0, qx0 = np.abs(f0["qy0"][:, 0]), np.abs(f0["qx0"][:, 0])
    qyabs = qy0 + peaks["Qy"]
    qxabs = qx0 + peaks["Qx"]
    g_Qy = np.where((s_a / cm.J * qyabs <= LIM) & (s_a / cm.J * dq <= 10), 1, 10)
    g_Qx = np.where((s_a / cm.I * qxabs <= LIM) & (s_a / cm.I * dq <= 10), 1, 10)
    sc = AbsScales(s_X=s_X, s_Y=s_Y, s_D=s_D, s_T=s_T, s_v=s_v, s_a=s_a, beta=beta, s_w=s_w,
                   s_Qy=s_a / (cm.J * g_Qy), s_Qx=s_a / (cm.I * g_Qx), g_Qy=g_Qy, g_Qx=g_Qx,
                   estimates={"disp_ft": disp, "T_max_lb": Tmax, "sa_cup_limit": sa_lim,
                              "phase2_beta": d2.scales.beta, "phase2_s_a": d2.scales.s_a})
    return AbsDesign(case=d2.case, segments=N, height=float(height), period=float(period), cm=cm,
                     scales=sc, X=X, Y=Y, L=L, theta=th, s0=s0, Cx=Cx, Cy=Cy,
                     steps_per_period=int(steps_per_period), ic=ic, prerun=pk)


# ----------------------------------------------------------------------------------------------
# The patch
# ----------------------------------------------------------------------------------------------
#: The node and segment circuits in absolute coordinates, as patch-template data.
NODE_TEMPLATE = {
    "note": (
        'Node n in absolute coordinates: X_n, Y_n (rest + motion) on the position integrators. '
        "Ay/Ax form y'' = (Fy - K x'')/J, x'' = (Fx - K y'')/I (eq 40 with 61, an algebraic "
        'loop); Fy, Fx from the cups of the resolvers of segment n (above) and n+1 (below), the '
        'absolute drag (eqs 52-60, |V|V by diode squarers), and the weight / rest-balance '
        'constants.'
    ),
    "parameters": ['n', 'icvy', 'icy', 'icvx', 'icx', 'kvy', 'gvy', 'kpy', 'gpy', 'kvx', 'gvx', 'kpx', 'gpx', 'kj', 'ki', 'ky', 'kx', 'cy', 'cx', 'gc', 'tn', 'gt', 'vcn', 'vct', 'qyn', 'gyn', 'qyt', 'gyt', 'qxn', 'gxn', 'qxt', 'gxt', 'gqy', 'gqx'],
    "components": {
        'I{4*n-3:02d}': {'type': 'integrator', 'ic': '=icvy', 'gains': {'in1': '=gvy'}, 'note': '+s_v y._{n}'},
        'I{4*n-2:02d}': {'type': 'integrator', 'ic': '=icy', 'gains': {'in1': '=gpy'}, 'note': '-s_Y Y_{n}'},
        'I{4*n-1:02d}': {'type': 'integrator', 'ic': '=icvx', 'gains': {'in1': '=gvx'}, 'note': '+s_v x._{n}'},
        'I{4*n:02d}': {'type': 'integrator', 'ic': '=icx', 'gains': {'in1': '=gpx'}, 'note': '-s_X X_{n}'},
        'A{20*n+10:03d}': {'type': 'inverter', 'note': '+s_Y Y_{n}'},
        'A{20*n+11:03d}': {'type': 'inverter', 'note': '+s_X X_{n}'},
        'A{20*n:03d}': {'type': 'summer', 'gains': {'in1': 10, 'in2': 10, 'in3': '=gqy', 'in4': '=gc', 'in5': 1}, 'note': "-s_a y''_{n} (Ay)"},
        'A{20*n+1:03d}': {'type': 'summer', 'gains': {'in1': 10, 'in2': 10, 'in3': '=gqx', 'in4': '=gc', 'in5': 1}, 'note': "-s_a x''_{n} (Ax)"},
        'A{20*n+4:03d}': {'type': 'summer', 'gains': {'in2': '=gt'}, 'note': '-s_w V_N{n}'},
        'A{20*n+5:03d}': {'type': 'summer', 'gains': {'in1': '=gt'}, 'note': '-s_w V_T{n}'},
        'A{20*n+6:03d}': {'type': 'inverter', 'note': '-s_v x._{n}'},
        'SQ{2*n-1:02d}': {'type': 'squarer', 'function': 'abs_square', 'note': '-s_DN D_N{n}'},
        'SQ{2*n:02d}': {'type': 'squarer', 'function': 'abs_square', 'note': '-s_DT D_T{n}'},
        'A{20*n+8:03d}': {'type': 'inverter', 'note': '+s_DN D_N{n}'},
        'A{20*n+9:03d}': {'type': 'inverter', 'note': '+s_DT D_T{n}'},
        'A{20*n+7:03d}': {'type': 'summer', 'gains': {'in1': '=gyn', 'in2': '=gyt'}, 'note': '+s_Qy Qy{n} (whole drag)'},
        'A{20*n+12:03d}': {'type': 'summer', 'gains': {'in1': '=gxn', 'in2': '=gxt'}, 'note': '+s_Qx Qx{n} (whole drag)'},
        'SM{n}': {'type': 'servo_multiplier', 'note': 'servo-set pots: tan phi_{n} on two cups'},
        'P{100*n+1:04d}': {'type': 'pot', 'setting': '=kj', 'note': 'K/J node {n}'},
        'P{100*n+2:04d}': {'type': 'pot', 'setting': '=ki', 'note': 'K/I node {n}'},
        'P{100*n+3:04d}': {'type': 'pot', 'setting': '=ky', 'note': 's_a/(10 J s_T): T_{n} sin th_{n}'},
        'P{100*n+4:04d}': {'type': 'pot', 'setting': '=ky', 'note': 's_a/(10 J s_T): -T_(n+1) sin th_(n+1)'},
        'P{100*n+5:04d}': {'type': 'pot', 'setting': '=kx', 'note': 's_a/(10 I s_T): -T_{n} cos th_{n}'},
        'P{100*n+6:04d}': {'type': 'pot', 'setting': '=kx', 'note': 's_a/(10 I s_T): T_(n+1) cos th_(n+1)'},
        'P{100*n+7:04d}': {'type': 'pot', 'setting': '=cy', 'grounded': False, 'note': 'rest balance, horizontal'},
        'P{100*n+8:04d}': {'type': 'pot', 'setting': '=cx', 'grounded': False, 'note': 'weight in water'},
        'P{100*n+9:04d}': {'type': 'pot', 'setting': '=kvy', 'note': 'velocity integrator y'},
        'P{100*n+10:04d}': {'type': 'pot', 'setting': '=kpy', 'note': 'position integrator Y'},
        'P{100*n+11:04d}': {'type': 'pot', 'setting': '=kvx', 'note': 'velocity integrator x'},
        'P{100*n+12:04d}': {'type': 'pot', 'setting': '=kpx', 'note': 'position integrator X'},
        'P{100*n+13:04d}': {'type': 'pot', 'setting': '=tn', 'note': 'tan phi_{n}: the shaft of SM{n}'},
        'P{100*n+14:04d}': {'type': 'pot', 'setting': '=vcn', 'grounded': False, 'note': 'V_c into V_N'},
        'P{100*n+15:04d}': {'type': 'pot', 'setting': '=vct', 'grounded': False, 'note': 'V_c into V_T'},
        'P{100*n+16:04d}': {'type': 'pot', 'setting': '=qyn', 'note': 'D_N cos phi into Qy'},
        'P{100*n+17:04d}': {'type': 'pot', 'setting': '=qyt', 'note': 'D_T sin phi into Qy'},
        'P{100*n+18:04d}': {'type': 'pot', 'setting': '=qxn', 'note': 'D_N sin phi into Qx'},
        'P{100*n+19:04d}': {'type': 'pot', 'setting': '=qxt', 'note': 'D_T cos phi into Qx'},
    },
    "wires": [
        'A{20*n:03d} -> P{100*n+9:04d}, P{100*n+2:04d}',
        'P{100*n+9:04d} -> I{4*n-3:02d}.in1',
        'I{4*n-3:02d} -> P{100*n+10:04d}, A{20*n+4:03d}.in1, SM{n}.in2',
        'P{100*n+10:04d} -> I{4*n-2:02d}.in1',
        'I{4*n-2:02d} -> A{20*n+10:03d}',
        'A{20*n+1:03d} -> P{100*n+11:04d}, P{100*n+1:04d}',
        'P{100*n+11:04d} -> I{4*n-1:02d}.in1',
        'I{4*n-1:02d} -> P{100*n+12:04d}, A{20*n+6:03d}, SM{n}.in1',
        'P{100*n+12:04d} -> I{4*n:02d}.in1',
        'I{4*n:02d} -> A{20*n+11:03d}',
        'P{100*n+1:04d} -> A{20*n:03d}.in5',
        'P{100*n+2:04d} -> A{20*n+1:03d}.in5',
        'SR{n}.c1_sin -> P{100*n+3:04d}',
        'A{200+20*n+24:03d} -> P{100*n+4:04d}',
        'A{200+20*n+5:03d} -> P{100*n+5:04d}',
        'SR{n+1}.c1_cos -> P{100*n+6:04d}',
        'P{100*n+3:04d} -> A{20*n:03d}.in1',
        'P{100*n+4:04d} -> A{20*n:03d}.in2',
        'P{100*n+5:04d} -> A{20*n+1:03d}.in1',
        'P{100*n+6:04d} -> A{20*n+1:03d}.in2',
        '+REF -> P{100*n+7:04d}.in, P{100*n+8:04d}.in, P{100*n+13:04d}, P{100*n+14:04d}.in, P{100*n+15:04d}.in',
        '-REF -> P{100*n+7:04d}.low, P{100*n+8:04d}.low, P{100*n+14:04d}.low, P{100*n+15:04d}.low',
        'P{100*n+7:04d} -> A{20*n:03d}.in4',
        'P{100*n+8:04d} -> A{20*n+1:03d}.in4',
        'P{100*n+13:04d} -> SM{n}.shaft',
        'SM{n}.out1 -> A{20*n+4:03d}.in2',
        'P{100*n+14:04d} -> A{20*n+4:03d}.in3',
        'SM{n}.out2 -> A{20*n+5:03d}.in1',
        'A{20*n+6:03d} -> A{20*n+5:03d}.in2',
        'P{100*n+15:04d} -> A{20*n+5:03d}.in3',
        'A{20*n+4:03d} -> SQ{2*n-1:02d}',
        'A{20*n+5:03d} -> SQ{2*n:02d}',
        'SQ{2*n-1:02d} -> A{20*n+8:03d}',
        'SQ{2*n:02d} -> A{20*n+9:03d}, P{100*n+19:04d}',
        'A{20*n+8:03d} -> P{100*n+16:04d}, P{100*n+18:04d}',
        'A{20*n+9:03d} -> P{100*n+17:04d}',
        'P{100*n+16:04d} -> A{20*n+7:03d}.in1',
        'P{100*n+17:04d} -> A{20*n+7:03d}.in2',
        'P{100*n+18:04d} -> A{20*n+12:03d}.in1',
        'P{100*n+19:04d} -> A{20*n+12:03d}.in2',
        'A{20*n+7:03d} -> A{20*n:03d}.in3',
        'A{20*n+12:03d} -> A{20*n+1:03d}.in3',
    ],
}

SEGMENT_TEMPLATE = {
    "note": (
        'Segment n: the resolver SR(n) in inverse mode turns the position differences (DX, DY, '
        'written per segment) into the length r = s_D L_n and the angle th_n; E = -10 s_D (L_n - '
        's0_n) (the unstretched length s0_n from the reference); T_n = kappa_n (L_n - s0_n)/s_n; '
        'the cups c1 (T_n) and c2 (-T_n) give T_n sin th_n, T_n cos th_n for the nodes below and '
        'above.'
    ),
    "parameters": ['n', 'ks0', 'kt', 'gkt'],
    "components": {
        'SR{n}': {'type': 'resolver', 'mode': 'inverse', 'note': 'segment {n}: L, theta; cups T sin, T cos'},
        'A{200+20*n+2:03d}': {'type': 'summer', 'gains': {'in1': 10, 'in2': 10}, 'note': '-10 s_D (L_{n} - s0_{n})'},
        'A{200+20*n+3:03d}': {'type': 'summer', 'gains': {'in1': '=gkt'}, 'note': '+s_T T_{n}'},
        'A{200+20*n+4:03d}': {'type': 'inverter', 'note': '-s_T T_{n} sin th_{n}'},
        'A{200+20*n+5:03d}': {'type': 'inverter', 'note': '-s_T T_{n} cos th_{n}'},
        'P{2000+20*n+6:04d}': {'type': 'pot', 'setting': '=ks0', 'note': 'unstretched length s0_{n}'},
        'P{2000+20*n+7:04d}': {'type': 'pot', 'setting': '=kt', 'note': 'kappa/s_{n} (stretch -> tension)'},
    },
    "wires": [
        'A{200+20*n:03d} -> SR{n}.x',
        'A{200+20*n+1:03d} -> SR{n}.y',
        'SR{n}.r -> A{200+20*n+2:03d}.in1',
        '-REF -> P{2000+20*n+6:04d}',
        'P{2000+20*n+6:04d} -> A{200+20*n+2:03d}.in2',
        'A{200+20*n+2:03d} -> P{2000+20*n+7:04d}',
        'P{2000+20*n+7:04d} -> A{200+20*n+3:03d}.in1',
        'A{200+20*n+3:03d} -> SR{n}.c1',
        'SR{n}.c1_sin -> A{200+20*n+4:03d}',
        'SR{n}.c1_cos -> A{200+20*n+5:03d}',
    ],
}


def _pot(k, what):
    return p2._pot(k, what)


def node_settings(d: AbsDesign) -> dict:
    cm, sc = d.cm, d.scales
    keys = ("n icvy icy icvx icx kvy gvy kpy gpy kvx gvx kpx gpx kj ki ky kx cy cx gc tn gt vcn vct "
            "qyn gyn qyt gyt qxn gxn qxt gxt gqy gqx").split()
    cols = {k: [] for k in keys}
    pr = d.prerun
    for i in range(d.M):
        n = i + 1
        J, I, K = cm.J[i], cm.I[i], cm.K[i]
        phi = cm.phi[i]
        sp, cp = math.sin(phi), math.cos(phi)
        kN, kT, Vc = cm.kN[i], cm.kT[i], cm.Vc[i]
        cols["n"].append(n)
        if d.ic == "prerun":
            cols["icvy"].append(round(-sc.s_v * float(pr.yd[0, i, 0]), 6))
            cols["icy"].append(round(sc.s_Y * (d.Y[n] + float(pr.y[0, n, 0])), 6))
            cols["icvx"].append(round(-sc.s_v * float(pr.xd[0, i, 0]), 6))
            cols["icx"].append(round(sc.s_X * (d.X[n] + float(pr.x[0, n, 0])), 6))
        else:
            cols["icvy"].append(0)
            cols["icy"].append(round(sc.s_Y * d.Y[n], 6))
            cols["icvx"].append(0)
            cols["icx"].append(round(sc.s_X * d.X[n], 6))
        for name, k in (("vy", sc.s_v / (sc.beta * sc.s_a)), ("py", sc.s_Y / (sc.beta * sc.s_v)),
                        ("vx", sc.s_v / (sc.beta * sc.s_a)), ("px", sc.s_X / (sc.beta * sc.s_v))):
            g, p = p2.gain_and_setting(k, f"node {n} integrator {name}")
            cols["k" + name].append(p)
            cols["g" + name].append(g)
        cols["kj"].append(_pot(K / J, f"node {n} K/J"))
        cols["ki"].append(_pot(K / I, f"node {n} K/I"))
        cols["ky"].append(_pot(sc.s_a / (10 * J * sc.s_T), f"node {n} cup y"))
        cols["kx"].append(_pot(sc.s_a / (10 * I * sc.s_T), f"node {n} cup x"))
        # constants: Ay input sum = s_a y'' -> contribution (s_a/J) Cy;  Ax: (s_a/I) Cx
        vy, vx = sc.s_a / J * d.Cy[i], sc.s_a / I * d.Cx[i]
        gc = 10 if max(abs(vy), abs(vx)) > V_REF else 1
        cols["gc"].append(gc)
        cols["cy"].append(p2.const_setting(vy, gc))
        cols["cx"].append(p2.const_setting(vx, gc))
        gt, tn = p2.gain_and_setting(sp / cp, f"node {n} tan phi")
        cols["tn"].append(tn)
        cols["gt"].append(gt)
        sw = sc.s_w[i]
        # V_N: out = -(s_v y. + tan phi s_v x. + c) = -s_w V_N  ->  c = -s_w Vc cos phi
        cols["vcn"].append(p2.const_setting(-sw * Vc * cp))
        # V_T: out = -(tan phi s_v y. - s_v x. + c) = -s_w V_T  ->  c = -s_w Vc sin phi
        cols["vct"].append(p2.const_setting(-sw * Vc * sp))
        sDN, sDT = sw * sw / (V_REF * kN), sw * sw / (V_REF * kT)
        sQy, sQx = sc.s_Qy[i], sc.s_Qx[i]
        for gname, pname, k in (("gyn", "qyn", sQy * cp / sDN), ("gyt", "qyt", sQy * sp / sDT),
                                ("gxn", "qxn", sQx * sp / sDN), ("gxt", "qxt", sQx * cp / sDT)):
            g, pset = p2.gain_and_setting(k, f"node {n} {pname}")
            cols[gname].append(g)
            cols[pname].append(pset)
        cols["gqy"].append(int(sc.g_Qy[i]))
        cols["gqx"].append(int(sc.g_Qx[i]))
    return cols


def _small_coefficient(k, what):
    """gain, pot[, first pot]: a coefficient below 0.1 is set as two pots in series (the
    first a power of ten), so the dial keeps four significant digits; (g, p, None) otherwise."""
    if k <= 0 or k >= 0.1 or round(k, p2.POT_DIGITS) == k:
        g, p = p2.gain_and_setting(k, what)
        return g, p, None
    j = 0
    while k * 10 ** j < 0.1:
        j += 1
    return 1, round(k * 10 ** j, p2.POT_DIGITS), 10.0 ** -j


def _const_pot(volts):
    """A grounded pot on +REF or -REF and an input gain giving ``volts`` at the input."""
    g = 10 if abs(volts) > V_REF else 1
    src = "+REF" if volts >= 0 else "-REF"
    return src, g, round(abs(volts) / (g * V_REF), p2.POT_DIGITS)


def patch_document(d: AbsDesign, *, periods=None, title=None) -> dict:
    """The whole patch of the absolute circuit, as data."""
    cm, sc = d.cm, d.scales
    N = d.N
    Pm = d.machine_period
    H = d.height
    cols = node_settings(d)
    comps = {}
    # the buoy: phase 180 deg gives -100 sin wt, -100 cos wt
    comps["SC1"] = {"type": "sine_cosine", "frequency": 1.0 / Pm, "phase_deg": 180,
                    "amplitude": 100, "note": "buoy ellipse: -100 sin wt, -100 cos wt"}
    wires = []
    gXD = sc.s_D / sc.s_X
    gYD = sc.s_D / sc.s_Y
    gx, px = p2.gain_and_setting(gXD, "s_D/s_X")
    gy, py = p2.gain_and_setting(gYD, "s_D/s_Y")

    def pot(name, setting, note):
        comps[name] = {"type": "pot", "setting": setting, "note": note}

    def patch_in(pots, amp):
        """Pots (name, setting, source, port, gain, note) into summer ``amp``: its gains."""
        gains = {}
        for name, p, src, port, g, note in pots:
            gains[port] = g
            pot(name, p, note)
            wires.append(f"{src} -> {name}")
            wires.append(f"{name} -> {amp}.{port}")
        return dict(sorted(gains.items()))

    for n in range(1, N + 1):
        base = 200 + 20 * n
        pots = []
        # DX_n = +s_D (X_n - X_(n-1)):  -(g p (-s_X X_n)) - (g p (+s_X X_(n-1)))
        if n < N:
            pots.append((f"P{2000 + 20 * n:04d}", px, f"I{4 * n:02d}", "in1", gx, "s_D/s_X: X_n"))
        else:
            src, g, p = _const_pot(-sc.s_D * d.X[N])
            pots.append((f"P{2000 + 20 * n:04d}", p, src, "in1", g, "anchor depth X_N"))
        if n > 1:
            pots.append((f"P{2000 + 20 * n + 1:04d}", px, f"A{20 * (n - 1) + 11:03d}", "in2", gx,
                         "s_D/s_X: X_(n-1)"))
        else:
            g0, p0, p00 = _small_coefficient(sc.s_D * H / 2 / V_REF, "buoy x_0")
            src = "SC1.cos"
            if p00 is not None:     # a 4-digit dial cannot set a coefficient ~0.004: two pots
                pot(f"P{2000 + 20 * n + 8:04d}", p00, "buoy x_0, first stage")
                wires.append(f"SC1.cos -> P{2000 + 20 * n + 8:04d}")
                src = f"P{2000 + 20 * n + 8:04d}"
            pots.append((f"P{2000 + 20 * n + 1:04d}", p0, src, "in2", g0,
                         "buoy -X_0 = (H/2) cos wt"))
            if d.X[0] != 0:
                src, g, p = _const_pot(-sc.s_D * (-d.X[0]))
                pots.append((f"P{2000 + 20 * n + 2:04d}", p, src, "in3", g, "buoy rest depth"))
        dx_gains = patch_in(pots, f"A{base:03d}")
        pots = []
        # DY_n = +s_D (Y_(n-1) - Y_n):  -(g p (-s_Y Y_(n-1))) - (g p (+s_Y Y_n))
        if n > 1:
            pots.append((f"P{2000 + 20 * n + 3:04d}", py, f"I{4 * (n - 1) - 2:02d}", "in1", gy,
                         "s_D/s_Y: Y_(n-1)"))
        else:
            src, g, p = _const_pot(-sc.s_D * d.Y[0])
            pots.append((f"P{2000 + 20 * n + 3:04d}", p, src, "in1", g, "buoy rest offset Y_0"))
            g0, p0, p00 = _small_coefficient(sc.s_D * H / (2 * cm.excitation.ratio) / V_REF,
                                             "buoy y_0")
            src = "SC1.sin"
            if p00 is not None:
                pot(f"P{2000 + 20 * n + 9:04d}", p00, "buoy y_0, first stage")
                wires.append(f"SC1.sin -> P{2000 + 20 * n + 9:04d}")
                src = f"P{2000 + 20 * n + 9:04d}"
            pots.append((f"P{2000 + 20 * n + 5:04d}", p0, src, "in3", g0,
                         "buoy Y_0' = (H/8) sin wt"))
        if n < N:
            pots.append((f"P{2000 + 20 * n + 4:04d}", py, f"A{20 * n + 10:03d}", "in2", gy,
                         "s_D/s_Y: Y_n"))
        elif d.Y[N] != 0:
            src, g, p = _const_pot(sc.s_D * d.Y[N])
            pots.append((f"P{2000 + 20 * n + 4:04d}", p, src, "in2", g, "anchor offset Y_N"))
        dy_gains = patch_in(pots, f"A{base + 1:03d}")
        comps[f"A{base:03d}"] = {"type": "summer", "gains": dx_gains, "note": f"+s_D dX_{n}"}
        comps[f"A{base + 1:03d}"] = {"type": "summer", "gains": dy_gains,
                                     "note": f"+s_D dY_{n}"}
    seg = {"template": "segment", "n": [], "ks0": [], "kt": [], "gkt": []}
    for n in range(1, N + 1):
        seg["n"].append(n)
        seg["ks0"].append(_pot(sc.s_D * d.s0[n] / V_REF, f"segment {n} s0"))
        g, p = p2.gain_and_setting(sc.s_T * cm.kappa[n] / (cm.rest.s[n] * 10 * sc.s_D),
                                   f"segment {n} kappa/s")
        seg["kt"].append(p)
        seg["gkt"].append(g)
    channels = [{"signal": f"A{200 + 20 * n + 3:03d}", "label": f"T_{n}", "scale": 1 / sc.s_T,
                 "unit": "lb"} for n in range(1, N + 1)]
    xy = [{"x": f"I{4 * n - 2:02d}", "y": f"I{4 * n:02d}", "label": f"node {n}",
           "x_scale": -1 / sc.s_Y, "y_scale": -1 / sc.s_X, "x_unit": "ft", "y_unit": "ft",
           "x_label": "Y (offset)", "y_label": "X (depth)"} for n in range(1, N)]
    nper = periods or 4
    return {"analogsim": 1,
            "title": title or (f"TR65-79 Phase II in absolute coordinates: case {d.case}, {N} "
                               f"segments, H {H:g} ft, T {d.period:g} s"),
            "machine": MACHINE, "time_scale": 1, "problem_time": {"beta": sc.beta, "unit": "s"},
            "parameters": {"period_machine": Pm},
            "templates": {"node": NODE_TEMPLATE, "segment": SEGMENT_TEMPLATE},
            "components": comps,
            "instances": [{"template": "node", **cols}, seg],
            "wires": wires,
            "recorders": {"stripchart": {"title": f"Case {d.case}, absolute coordinates: "
                                                  f"tensions T_n", "channels": channels},
                          "xy": xy},
            "run": {"duration": nper * Pm, "method": "rk4", "step": d.step,
                    "record_interval": Pm / d.nrec}}


def patch_text(d: AbsDesign, *, periods=None, title=None) -> str:
    """The whole patch (YAML text): ``patch_document`` dumped as YAML."""
    sc = d.scales
    return builder.document_text(patch_document(d, periods=periods, title=title), [
        "generated by analogsim.mooring.absolute; do not edit by hand",
        f"scales: s_X {sc.s_X:g} V/ft, s_Y {sc.s_Y:g} V/ft, s_D {sc.s_D:g} V/ft, s_T {sc.s_T:g} "
        f"V/lb, s_v {sc.s_v:g} V/(ft/s), s_a {sc.s_a:g} V/(ft/s^2); beta {sc.beta:g}"],
        digits=p2.PATCH_DIGITS)


def load_patch(d: AbsDesign, text=None):
    from ..patch import load_patch_text
    return load_patch_text(text or patch_text(d), file="<absolute>")


# ----------------------------------------------------------------------------------------------
# Running (ideal or realistic), period by period
# ----------------------------------------------------------------------------------------------
def _set_pots(patch, settings):
    for name, value in (settings or {}).items():
        comp = patch.components[name]
        comp.params["setting"] = value
        comp.setting = value


def run_periods(patch, period_machine, step, periods, *, profile=None, seed=None, settings=None):
    """RESET, then OPERATE ``periods`` wave periods on the compiled path; with ``profile`` the
    patch runs on the machine as it really was (``analogsim.realism``: apply, then the servos
    settle in RESET; the step is cut to h wn <= SERVO_HW).  ``settings``: pot settings
    {name: value} put on the (realistic) patch before compiling (a trim, ``trim_constants``).
    Returns (result, seconds, realism info or None)."""
    from ..engine import compile_fast
    info = None
    if profile is not None:
        from .. import realism
        patch = realism.apply(patch, profile, seed=seed)
        info = patch.realism
        wn = max((c.shaft.wn for c in patch.components.values()
                  if getattr(c, "shaft", None) is not None), default=0.0)
        if wn > 0 and step * wn > SERVO_HW:
            step = step / math.ceil(step * wn / SERVO_HW)
    _set_pots(patch, settings)
    t0 = time.perf_counter()
    prog = compile_fast(patch)
    # the scalar compiled program: the resolver loops keep the matrix form (engine/vector.py)
    # from this patch anyway
    prog.use_vector = False
    if profile is not None:
        from ..realism import settle
        settle(prog.program)
    x, LS, rec = prog.start()
    t = 0.0
    for _ in range(int(periods)):
        t, x = prog.advance(t, x, period_machine, LS, rec, step)
    result = prog.finish(LS, rec)
    return result, time.perf_counter() - t0, info


def reduce_result(d: AbsDesign, result, periods=0, last=1) -> dyn.PeriodicRun:
    """The last period of the record as motions about the rest state (a dynamics.PeriodicRun):
    x'_n = X_n - X_rest,n read off the position integrators; T'_n = T_n - T_rest,n off the
    tension summers.  ``last``: which period from the end (1 = the last)."""
    cm, sc = d.cm, d.scales
    N, M, nrec = d.N, d.M, d.nrec
    end = len(result.t) - (last - 1) * nrec
    sl = slice(end - nrec - 1, end)
    tp = result.t[sl] / sc.beta
    X = np.zeros((nrec + 1, N + 1, 1))
    Y = np.zeros_like(X)
    ex = cm.excitation.__class__(**{**cm.excitation.__dict__, "ramp_periods": 0.0})
    x0, y0 = dyn.excitation(tp, ex)
    X[:, 0, 0], Y[:, 0, 0] = x0, y0
    xd = np.zeros((nrec + 1, M, 1))
    yd = np.zeros_like(xd)
    for n in range(1, N):
        Y[:, n, 0] = -result.signal(f"I{4 * n - 2:02d}")[sl] / sc.s_Y - d.Y[n]
        X[:, n, 0] = -result.signal(f"I{4 * n:02d}")[sl] / sc.s_X - d.X[n]
        yd[:, n - 1, 0] = result.signal(f"I{4 * n - 3:02d}")[sl] / sc.s_v
        xd[:, n - 1, 0] = result.signal(f"I{4 * n - 1:02d}")[sl] / sc.s_v
    Tp = np.zeros((nrec + 1, N, 1))
    for n in range(1, N + 1):
        Tp[:, n - 1, 0] = result.signal(f"A{200 + 20 * n + 3:03d}")[sl] / sc.s_T - cm.rest.T[n]
    return dyn.PeriodicRun(cm=cm, t=tp, x=X, y=Y, xd=xd, yd=yd, Tp=Tp, periods=periods,
                           converged=np.array([False]), change=np.array([np.nan]))


def p2_reduce(d2: p2.Design, result, periods=0) -> dyn.PeriodicRun:
    """The phase2 record's last period (phase2.reduce_result; T'_n of every segment)."""
    return p2.reduce_result(d2, result, periods)


def trim_constants(patch, trims, *, profile, seed, samples=500, span=10.0, iterations=6):
    """Balance the circuit with the wave off, as an operator would before a run: in RESET (the
    rest state, no motion) each acceleration summer should read zero; the constant pot feeding
    it is trimmed until the reading, averaged over ``samples`` instants of ``span`` machine
    seconds (the resolvers' noise), is zero.  ``patch`` is the no-wave patch; ``trims`` maps
    pot name -> acceleration amplifier.  Returns {pot: setting} (the dial keeps its digits)."""
    from .. import realism
    from ..engine import compile_fast
    from ..realism import settle
    real = realism.apply(patch, profile, seed=seed)
    prog = compile_fast(real)
    prog.use_vector = False
    settle(prog.program)
    ts = np.linspace(0.0, span, samples)
    slots = {pot: prog.slot_index[f"{amp}.out"] if f"{amp}.out" in prog.slot_index
             else prog.slot_names.index(f"{amp}.out") for pot, amp in trims.items()}

    def readings():
        prog._build()
        x = prog.reset(0.0)
        vals = np.array([prog.evaluate(t, x) for t in ts]).mean(0)
        return {pot: float(vals[i]) for pot, i in slots.items()}

    base = {pot: float(real.components[pot].setting) for pot in trims}
    cur = dict(base)
    r0 = readings()
    d = 1e-3
    _set_pots(real, {pot: v + d for pot, v in cur.items()})
    r1 = readings()
    slope = {pot: (r1[pot] - r0[pot]) / d for pot in trims}
    _set_pots(real, cur)
    r = r0
    for _ in range(iterations):
        prev, rprev = dict(cur), dict(r)
        for pot in trims:
            if abs(slope[pot]) > 1e-12:
                cur[pot] = min(max(cur[pot] - r[pot] / slope[pot], 0.0), 1.0)
        _set_pots(real, cur)
        r = readings()
        for pot in trims:          # secant: the slope from the last two readings
            if abs(cur[pot] - prev[pot]) > 5e-4 and abs(r[pot] - rprev[pot]) > 1e-9:
                slope[pot] = (r[pot] - rprev[pot]) / (cur[pot] - prev[pot])
    return {pot: round(v, p2.POT_DIGITS + 1) for pot, v in cur.items()}, r0, r


def trims_perturbation(d2: p2.Design) -> dict:
    """phase2: the rest-drag pots (qy0, qx0) into Qy, Qx; nulled at Ay, Ax."""
    return {**{f"P{100 * n + 17:04d}": f"A{10 * n:03d}" for n in range(1, d2.N)},
            **{f"P{100 * n + 20:04d}": f"A{10 * n + 1:03d}" for n in range(1, d2.N)}}


def trims_absolute(d: AbsDesign) -> dict:
    """absolute: the rest-balance and weight pots (cy, cx) into Ay, Ax."""
    return {**{f"P{100 * n + 7:04d}": f"A{20 * n:03d}" for n in range(1, d.N)},
            **{f"P{100 * n + 8:04d}": f"A{20 * n + 1:03d}" for n in range(1, d.N)}}


@dataclass
class Comparison:
    """One wave: the reference and the two machine runs, each reduced to per-node motions and
    per-segment tension amplitudes."""
    case: str
    height: float
    period: float
    profile: str
    seed: int
    reference: dyn.PeriodicRun
    perturbation: dyn.PeriodicRun
    absolute: dyn.PeriodicRun
    seconds: dict
    overloads: dict
    designs: tuple


def tension_amplitudes(run: dyn.PeriodicRun):
    Tp = run.Tp[:, :, 0]
    return (Tp.max(0) - Tp.min(0)) / 2


def read_amplitudes(run: dyn.PeriodicRun, harmonics=5):
    """Tension amplitudes (lb) "read" through the noise, as the report read its strip charts
    ("the middle of the densest portion of the trace"): the last period's T'_n kept to its
    first ``harmonics`` Fourier harmonics, then (max - min)/2."""
    Tp = run.Tp[:-1, :, 0]                      # one period, the repeated end point dropped
    F = np.fft.rfft(Tp, axis=0)
    F[harmonics + 1:] = 0.0
    sm = np.fft.irfft(F, n=Tp.shape[0], axis=0)
    return (sm.max(0) - sm.min(0)) / 2


def tension_means(run: dyn.PeriodicRun):
    return run.cm.rest.T[1:] + run.Tp[:, :, 0][:-1].mean(0)


def compare(case="C", height=15.0, period=8.0, segments=4, *, profile="pace-231r", seed=1965,
            periods=6, steps_per_period=None, trim=False) -> Comparison:
    """(a) the phase2 perturbation patch and (b) the absolute patch, both on ``profile`` with
    the same seed, from the pre-run's orbit for ``periods`` wave periods; (c) the direct model's
    periodic solution (``dynamics.run_periodic`` of the same CaseModel).  ``trim``: each
    machine patch is first balanced with the wave off (``trim_constants``)."""
    d2 = p2.design(case, height, period, segments, ic="prerun")
    if steps_per_period:
        d2.steps_per_period = int(steps_per_period)
    da = design(case, height, period, segments, p2design=d2,
                steps_per_period=steps_per_period or STEPS_PER_PERIOD)
    ref = p2.direct_run(d2)
    prof = None if profile in (None, "ideal") else profile
    set_a = set_b = None
    if trim and prof is not None:
        z2 = p2.design(case, 0.0, period, segments, design_height=height, ic="rest")
        set_a = trim_constants(p2.load_design_patch(z2, p2.patch_text(z2, periods=1)),
                               trims_perturbation(z2), profile=prof, seed=seed)[0]
        za = design(case, 0.0, period, segments, design_height=height, ic="rest")
        set_b = trim_constants(load_patch(za, patch_text(za, periods=1)), trims_absolute(za),
                               profile=prof, seed=seed)[0]
    pa = p2.load_design_patch(d2, p2.patch_text(d2, periods=periods))
    ra, ta, _ = run_periods(pa, d2.machine_period, d2.step, periods, profile=prof, seed=seed,
                            settings=set_a)
    pb = load_patch(da, patch_text(da, periods=periods))
    rb, tb, _ = run_periods(pb, da.machine_period, da.step, periods, profile=prof, seed=seed,
                            settings=set_b)
    return Comparison(case=d2.case, height=float(height), period=float(period),
                      profile=profile or "ideal", seed=int(seed), reference=ref,
                      perturbation=p2_reduce(d2, ra, periods), absolute=reduce_result(da, rb, periods),
                      seconds={"perturbation": ta, "absolute": tb},
                      overloads={"perturbation": [o.component for o in p2._overloads(ra)],
                                 "absolute": [o.component for o in rb.overloads]},
                      designs=(d2, da))


def rows(cmp: Comparison) -> list[dict]:
    """Per node: major, minor axis (ft); per segment: tension amplitude (lb); for the
    reference, (a) perturbation and (b) absolute, and the errors of (a), (b) against it."""
    out = []
    mt = {k: dyn.motions_table(getattr(cmp, k)) for k in ("reference", "perturbation", "absolute")}
    for i, r in enumerate(mt["reference"]):
        for q in ("major_axis_ft", "minor_axis_ft"):
            row = {"what": f"node {r['node']} {q.split('_')[0]} axis", "unit": "ft",
                   "reference": r[q], "perturbation": mt["perturbation"][i][q],
                   "absolute": mt["absolute"][i][q]}
            out.append(row)
    ta = {k: tension_amplitudes(getattr(cmp, k)) for k in ("reference", "perturbation", "absolute")}
    tm = {k: tension_means(getattr(cmp, k)) for k in ("reference", "perturbation", "absolute")}
    N = cmp.reference.cm.N
    for n in range(1, N + 1):
        out.append({"what": f"segment {n} tension amplitude", "unit": "lb",
                    **{k: float(ta[k][n - 1]) for k in ta}})
    tr = {k: read_amplitudes(getattr(cmp, k)) for k in ("reference", "perturbation", "absolute")}
    for n in range(1, N + 1):
        out.append({"what": f"segment {n} tension amplitude, read", "unit": "lb",
                    **{k: float(tr[k][n - 1]) for k in tr}})
    for n in range(1, N + 1):
        out.append({"what": f"segment {n} mean tension", "unit": "lb",
                    **{k: float(tm[k][n - 1]) for k in tm}})
    for r in out:
        ref = r["reference"]
        for k in ("perturbation", "absolute"):
            r[f"{k}_err"] = r[k] - ref
            r[f"{k}_err_pct"] = 100.0 * (r[k] - ref) / ref if abs(ref) > 1e-9 else math.nan
    return out


def motion_error(cmp: Comparison, which: str) -> float:
    """The largest |error| of the major axes over the nodes, in % of the reference's."""
    ref = dyn.motions_table(cmp.reference)
    got = dyn.motions_table(getattr(cmp, which))
    return max(100.0 * abs(g["major_axis_ft"] / r["major_axis_ft"] - 1) for g, r in zip(got, ref))


def rest_check(case="C", period=8.0, segments=4, *, design_height=15.0, periods=4,
               profile=None, seed=1965) -> dict:
    """No wave (H = 0), integrators at the rest state: how far the nodes move (ft) and the
    tensions change (lb) in ``periods`` wave periods of OPERATE (scaled as for
    ``design_height``).  Ideal: the dial error of the generated patch; with a profile: where
    the machine's own errors put the equilibrium."""
    d = design(case, 0.0, period, segments, design_height=design_height, ic="rest")
    prof = None if profile in (None, "ideal") else profile
    res, secs, _ = run_periods(load_patch(d, patch_text(d, periods=periods)), d.machine_period,
                               d.step, periods, profile=prof, seed=seed)
    run = reduce_result(d, res, periods)
    N = d.N
    dx = np.abs(run.x[:, 1:N, 0])
    dy = np.abs(run.y[:, 1:N, 0])
    dT = np.abs(run.Tp[:, :, 0])
    return {"max_dx_ft": float(dx.max()), "max_dy_ft": float(dy.max()),
            "end_dx_ft": run.x[-1, 1:N, 0].tolist(), "end_dy_ft": run.y[-1, 1:N, 0].tolist(),
            "max_dT_lb": float(dT.max()), "seconds": secs, "periods": periods,
            "overloads": sorted({o.component for o in res.overloads}), "design": d}
