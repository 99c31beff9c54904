"""TR65-79 Phase I, the circuit: Figure 24 as patch data (the node and segment templates,
the top and bottom blocks, the recorders) and its patch file. ``phase1`` re-exports it."""
from __future__ import annotations

import math

from ..scaling import builder
from .phase1_relax import SETTLE_TOL, V_REF, _aid, _pid

# ==============================================================================================
# The patch file
# ==============================================================================================

#: Figure 24's circuits (node, segment on a resolver, segment on a servo multiplier) as
#: patch-template data.
NODE_TEMPLATE = {
    "note": (
        "Node n (1..N-1) of Figure 24. Velocity integrator I(n+1) carries -v_n: m_n v_n' = F_n - "
        'K_R,n v_n with F_n = H_n - H_(n+1) + L_n cos^2 th_n + U_(n+1) cos^2 th_(n+1) (eq 1 with '
        'rate damping). I(10+n) integrates v_(n-1) - v_n into D_n = kt_n tan th_n (segment n, '
        "above the node). A(10n+9) sums the node's load G_n = W_n + Q_xn (eqs 6, 9), A(10n+1) "
        'gives V_(n+1) = V_n - G_n (eq 3) and A(10n+2) its negative for the next stage. The '
        'segment templates plug H, cos^2, s and sin cos of the segments above and below into pots '
        '1-4, 8, 9, 11, 12.'
    ),
    "parameters": ["n"] + [f"s{k}" for k in range(1, 14)] + [f"g{k}" for k in range(1, 14)],
    "components": {
        'I{n+1:02d}': {'type': 'integrator', 'ic': 0, 'gains': {'in1': '=g1', 'in2': '=g2', 'in3': '=g3', 'in4': '=g4', 'in5': '=g5'}, 'note': '-v_{n}'},
        'A{10*n:03d}': {'type': 'inverter', 'note': '+v_{n}'},
        'I{10+n:02d}': {'type': 'integrator', 'ic': 0, 'gains': {'in1': '=g6', 'in2': '=g7'}, 'note': 'D_{n} = kt tan theta_{n} (dy_{n})'},
        'A{10*n+9:03d}': {'type': 'summer', 'gains': {'in1': '=g8', 'in2': '=g9', 'in3': '=g10', 'in4': '=g11', 'in5': '=g12'}, 'note': '+G_{n} = W_{n} + Q_x{n}'},
        'A{10*n+1:03d}': {'type': 'summer', 'gains': {'in2': '=g13'}, 'note': '+V_{n+1} = V_{n} - G_{n}'},
        'A{10*n+2:03d}': {'type': 'inverter', 'note': '-V_{n+1}'},
        'P{100*n+1:04d}': {'type': 'pot', 'setting': '=s1', 'note': '+H_{n}'},
        'P{100*n+2:04d}': {'type': 'pot', 'setting': '=s2', 'note': '-H_{n+1}'},
        'P{100*n+3:04d}': {'type': 'pot', 'setting': '=s3', 'note': 'L_{n} cos^2 th_{n}'},
        'P{100*n+4:04d}': {'type': 'pot', 'setting': '=s4', 'note': 'U_{n+1} cos^2 th_{n+1}'},
        'P{100*n+5:04d}': {'type': 'pot', 'setting': '=s5', 'note': 'rate damping'},
        'P{100*n+6:04d}': {'type': 'pot', 'setting': '=s6', 'note': '-v_{n-1} into D_{n}'},
        'P{100*n+7:04d}': {'type': 'pot', 'setting': '=s7', 'note': '+v_{n} into D_{n}'},
        'P{100*n+8:04d}': {'type': 'pot', 'setting': '=s8', 'note': 'w s_{n} / 2'},
        'P{100*n+9:04d}': {'type': 'pot', 'setting': '=s9', 'note': 'w s_{n+1} / 2'},
        'P{100*n+10:04d}': {'type': 'pot', 'setting': '=s10', 'note': 'current meter weight'},
        'P{100*n+11:04d}': {'type': 'pot', 'setting': '=s11', 'note': 'L_{n} sin cos th_{n}'},
        'P{100*n+12:04d}': {'type': 'pot', 'setting': '=s12', 'note': 'U_{n+1} sin cos th_{n+1}'},
        'P{100*n+13:04d}': {'type': 'pot', 'setting': '=s13', 'note': 'G_{n} into the tension chain'},
    },
    "wires": [
        'P{100*n+1:04d} -> I{n+1:02d}.in1',
        'P{100*n+2:04d} -> I{n+1:02d}.in2',
        'P{100*n+3:04d} -> I{n+1:02d}.in3',
        'P{100*n+4:04d} -> I{n+1:02d}.in4',
        'I{n+1:02d} -> P{100*n+5:04d}, A{10*n:03d}',
        'P{100*n+5:04d} -> I{n+1:02d}.in5',
        'I{n:02d} -> P{100*n+6:04d}',
        'P{100*n+6:04d} -> I{10+n:02d}.in1',
        'A{10*n:03d} -> P{100*n+7:04d}',
        'P{100*n+7:04d} -> I{10+n:02d}.in2',
        'P{100*n+8:04d} -> A{10*n+9:03d}.in1',
        'P{100*n+9:04d} -> A{10*n+9:03d}.in2',
        '-REF -> P{100*n+10:04d}',
        'P{100*n+10:04d} -> A{10*n+9:03d}.in3',
        'P{100*n+11:04d} -> A{10*n+9:03d}.in4',
        'P{100*n+12:04d} -> A{10*n+9:03d}.in5',
        'A{10*n+9:03d} -> P{100*n+13:04d}',
        'P{100*n+13:04d} -> A{10*n+1:03d}.in2',
        'A{10*n+1:03d} -> A{10*n+2:03d}',
        'A{10*n+2:03d} -> A{10*(n+1)+1:03d}.in1',
    ],
}

RESOLVER_TEMPLATE = {
    "note": (
        "Segment n on a servo resolver (the report's way for th_1). SR(n) inverse: (y, x) = (D_n, "
        'kt_n) -> theta_n and r = (kt_n/dh_n) s_n. Cup 1 carries the tension T_n, the output of '
        'high-gain A(10n+3), which forces T_n cos th_n = V_n (the stage above supplies -V_n); cup '
        '1 sin is H_n = T_n sin th_n. Cup 2 carries the reference: 100 cos th, 100 sin th drive '
        'the servo multiplier SM(n), whose cups give 100 cos^2 th and 100 sin th cos th. '
        'Inverters give -H_n, -sin cos, -s for the nodes above and below.'
    ),
    "parameters": ['n', 's20'],
    "components": {
        'SR{n}': {'type': 'resolver', 'mode': 'inverse', 'note': 'theta_{n}, s_{n}; cup1 T_{n}; cup2 REF'},
        'A{10*n+3:03d}': {'type': 'highgain', 'note': 'T_{n} from T cos th = V_{n}'},
        'SM{n}': {'type': 'servo_multiplier', 'note': 'shaft 100 cos th_{n}'},
        'A{10*n+4:03d}': {'type': 'inverter', 'note': '-H_{n}'},
        'A{10*n+5:03d}': {'type': 'inverter', 'note': '-100 sin cos th_{n}'},
        'A{10*n+6:03d}': {'type': 'inverter', 'note': '-s_{n}'},
        'P{100*n+20:04d}': {'type': 'pot', 'setting': '=s20', 'note': 'dh_{n} on x'},
    },
    "wires": [
        'I{10+n:02d} -> SR{n}.y',
        '+REF -> P{100*n+20:04d}, SR{n}.c2',
        'P{100*n+20:04d} -> SR{n}.x',
        'A{10*n+3:03d} -> SR{n}.c1',
        'SR{n}.c1_cos -> A{10*n+3:03d}.in1',
        'A{10*(n-1)+2:03d} -> A{10*n+3:03d}.in2',
        'SR{n}.c2_cos -> SM{n}.shaft, SM{n}.in1',
        'SR{n}.c2_sin -> SM{n}.in2',
        'SR{n}.c1_sin -> A{10*n+4:03d}, P{100*n+1:04d}',
        'A{10*n+4:03d} -> P{100*(n-1)+2:04d}',
        'SM{n}.out1 -> P{100*n+3:04d}, P{100*(n-1)+4:04d}',
        'SM{n}.out2 -> A{10*n+5:03d}',
        'A{10*n+5:03d} -> P{100*n+11:04d}, P{100*(n-1)+12:04d}',
        'SR{n}.r -> A{10*n+6:03d}',
        'A{10*n+6:03d} -> P{100*n+8:04d}, P{100*(n-1)+9:04d}',
    ],
}

SERVO_TEMPLATE = {
    "note": (
        'Segment n on a servo multiplier. SM(n) shaft D_n = kt_n tan th_n. Cup 1: V_n (through '
        'A(140+n), gain gv = 1 or 10 where V_n is small) -> H_n = V_n tan th_n (eq 4). Cup 2: '
        't^2. Cups 3-4 with high-gain A(10n+3) (output 50 cos^2 th): c + c t^2 = 1, cup 3 also '
        'gives c t = sin th cos th. Square root (eq 7): integrator I(20+n) carries -s_n and is '
        'driven by dh_n^2 (1 + t^2) - s_n^2 through the diode squarer SQ(n) (x|x|): it settles on '
        's_n = dh_n sqrt(1 + t^2), starting from s_n = dh_n.'
    ),
    "parameters": ['n', 's21', 's22', 's23', 's24', 's25', 's27', 'ic', 'gv', 'g22', 'g24', 'g25', 'g27'],
    "components": {
        'SM{n}': {'type': 'servo_multiplier', 'note': 'shaft tan th_{n}'},
        'A{140+n:03d}': {'type': 'summer', 'gains': {'in1': '=gv'}, 'note': 'gv V_{n} for cup 1'},
        'A{10*n+3:03d}': {'type': 'highgain', 'gains': {'in2': '=g22'}, 'note': '50 cos^2 th_{n}'},
        'I{20+n:02d}': {'type': 'integrator', 'ic': '=ic', 'gains': {'in1': '=g27', 'in2': '=g24', 'in3': '=g25'}, 'note': '-s_{n}'},
        'SQ{n}': {'type': 'squarer', 'function': 'abs_square', 'note': '-s_{n}^2'},
        'A{10*n+4:03d}': {'type': 'inverter', 'note': '-H_{n}'},
        'A{10*n+5:03d}': {'type': 'inverter', 'note': '-sin cos th_{n}'},
        'P{100*n+21:04d}': {'type': 'pot', 'setting': '=s21', 'note': 'cos^2 loop: own feedback'},
        'P{100*n+22:04d}': {'type': 'pot', 'setting': '=s22', 'note': 'cos^2 loop: c t^2'},
        'P{100*n+23:04d}': {'type': 'pot', 'setting': '=s23', 'note': 'cos^2 loop: reference'},
        'P{100*n+24:04d}': {'type': 'pot', 'setting': '=s24', 'note': 'square root: dh^2'},
        'P{100*n+25:04d}': {'type': 'pot', 'setting': '=s25', 'note': 'square root: dh^2 t^2'},
        'P{100*n+27:04d}': {'type': 'pot', 'setting': '=s27', 'note': 'square root: s^2'},
    },
    "wires": [
        'I{10+n:02d} -> SM{n}.shaft, SM{n}.in2',
        'A{10*(n-1)+2:03d} -> A{140+n:03d}',
        'A{140+n:03d} -> SM{n}.in1',
        'A{10*n+3:03d} -> SM{n}.in3, P{100*n+21:04d}, P{100*n+3:04d}, P{100*(n-1)+4:04d}',
        'SM{n}.out3 -> SM{n}.in4, A{10*n+5:03d}',
        'P{100*n+21:04d} -> A{10*n+3:03d}.in1',
        'SM{n}.out4 -> P{100*n+22:04d}',
        'P{100*n+22:04d} -> A{10*n+3:03d}.in2',
        '-REF -> P{100*n+23:04d}',
        'P{100*n+23:04d} -> A{10*n+3:03d}.in3',
        'I{20+n:02d} -> SQ{n}, P{100*n+8:04d}, P{100*(n-1)+9:04d}',
        'SQ{n} -> P{100*n+27:04d}',
        'P{100*n+27:04d} -> I{20+n:02d}.in1',
        '+REF -> P{100*n+24:04d}',
        'P{100*n+24:04d} -> I{20+n:02d}.in2',
        'SM{n}.out2 -> P{100*n+25:04d}',
        'P{100*n+25:04d} -> I{20+n:02d}.in3',
        'SM{n}.out1 -> A{10*n+4:03d}, P{100*n+1:04d}',
        'A{10*n+4:03d} -> P{100*(n-1)+2:04d}',
        'A{10*n+5:03d} -> P{100*n+11:04d}, P{100*(n-1)+12:04d}',
    ],
}

CASCADE_NOTE = (
    'Node n (1..N-1) of Figure 24, cascade relaxation. Velocity integrator I(n+1) carries '
    "-u_n: m_n u_n' = F_n - K_R,n u_n with F_n = H_n - H_(n+1) + L_n cos^2 th_n + U_(n+1) "
    'cos^2 th_(n+1) (eq 1 with rate damping), and u_n is the rate of the segment below the '
    'node: I(11+n) integrates it into D_(n+1) = kt tan th_(n+1) (the unbalance at node n '
    'swings the rope above the segment below it; see docs/phase1.md). I(10+n) holds D_n of '
    "the segment above, driven by the node above. A(10n+9) sums the node's load G_n = W_n + "
    'Q_xn (eqs 6, 9), A(10n+1) gives V_(n+1) = V_n - G_n (eq 3) and A(10n+2) its negative for '
    'the next stage. The segment templates plug H, cos^2, s and sin cos of the segments above '
    'and below into pots 1-4, 8, 9, 11, 12.'
)


def node_template(mode):
    """The node template (data): ``node`` relaxation (eq 1 literally: I(10+n) integrates
    v_(n-1) - v_n) or ``cascade`` (I(10+n) integrates u_(n-1) only; no inverter, no pot 7)."""
    import copy
    t = copy.deepcopy(NODE_TEMPLATE)
    if mode == "node":
        return t
    gone = ("A{10*n:03d}", "P{100*n+7:04d}")
    t["note"] = CASCADE_NOTE
    t["parameters"] = [k for k in t["parameters"] if k not in ("s7", "g7")]
    t["components"] = {k: v for k, v in t["components"].items() if k not in gone}
    t["components"]["I{n+1:02d}"]["note"] = "-u_{n}, the rate of segment {n+1}"
    t["components"]["P{100*n+6:04d}"]["note"] = "-u_{n-1} into D_{n}"
    del t["components"]["I{10+n:02d}"]["gains"]["in2"]
    t["wires"] = [w.replace(", A{10*n:03d}", "") for w in t["wires"]
                  if not any(g in w.split(" -> ")[0] or w.split(" -> ")[1].startswith(g)
                             for g in gone)]
    return t


def signals(dsg):
    """The machine variables read by the typewriter, as (row, column, signal, scale), where
    scale is volts per problem unit (negative where the amplifier carries the negative)."""
    N = dsg.N
    out = [(0, "tsin", "A008", dsg.aH0), (0, "tcos", "A007", -dsg.aV)]
    for n in range(1, N + 1):
        s = dsg.seg(n)
        out.append((n, "dy", f"I{10 + n:02d}", s.ady))
        if s.kind == "resolver":
            out.append((n, "s", f"SR{n}.r", s.ady))
            out.append((n, "tsin", f"SR{n}.c1_sin", dsg.aV))
        else:
            out.append((n, "s", f"I{20 + n:02d}", -s.as_))
            out.append((n, "tsin", f"SM{n}.out1", s.sH))
        out.append((n, "tcos", "SR1.c1_cos" if n == 1 else _aid(n - 1, 1), dsg.aV))
    out.append(("anchor", "tsin", _aid(N, 8), -dsg.aHA))
    out.append(("anchor", "tcos", _aid(N, 1), dsg.aVA))
    return out


#: significant digits of the numbers in the generated patches
PATCH_DIGITS = 10


def patch_document(dsg, *, title=None):
    """The patch (format 1) of the circuit, as data."""
    N = dsg.N
    case = dsg.case
    pots = dsg.pots
    kinds = [s.kind for s in dsg.segments]

    def sv(name):
        return pots[name]["setting"]

    def gv(name):
        return pots[name]["gain"]

    def pot(name, note, setting=None):
        return {"type": "pot", "setting": sv(name) if setting is None else setting, "note": note}

    title = title or (f"TR65-79 Phase I static mooring circuit (Figure 24), {N}-segment: "
                      f"{case.material} {case.diameter_in:g} in, profile {case.profile}, "
                      f"{int(case.depth_ft)} ft, T1 {dsg.t1:.0f} lb")
    g15 = gv(_pid(0, 15))
    parameters = {"T1": round(dsg.t1, 6), "DB": round(float(dsg.coef.d_b), 6),
                  "FS_T": V_REF / dsg.aV, "B0": dsg.nodes[0].B}
    templates = {"node": node_template(dsg.relax)}
    if "resolver" in kinds[1:]:
        templates["segment_resolver"] = RESOLVER_TEMPLATE
    if "servo" in kinds:
        templates["segment_servo"] = SERVO_TEMPLATE
    inner = list(range(1, N))
    node = {"template": "node", "n": inner}
    ks = [k for k in range(1, 14) if k != 7 or dsg.relax == "node"]
    for k in ks:
        node[f"s{k}"] = [pots[_pid(n, k)]["setting"] for n in inner]
    for k in ks:
        node[f"g{k}"] = [pots[_pid(n, k)]["gain"] for n in inner]
    instances = [node]
    res = [n for n in range(2, N + 1) if kinds[n - 1] == "resolver"]
    if res:
        instances.append({"template": "segment_resolver", "n": res,
                          "s20": [pots[_pid(n, 20)]["setting"] for n in res]})
    srv = [n for n in range(1, N + 1) if kinds[n - 1] == "servo"]
    if srv:
        inst = {"template": "segment_servo", "n": srv}
        for k in (21, 22, 23, 24, 25, 27):
            inst[f"s{k}"] = [pots[_pid(n, k)]["setting"] for n in srv]
        inst["ic"] = [round(dsg.seg(n).as_ * dsg.seg(n).dh, 6) for n in srv]
        inst["gv"] = [dsg.seg(n).vg for n in srv]
        for k in (22, 24, 25, 27):
            inst[f"g{k}"] = [pots[_pid(n, k)]["gain"] for n in srv]
        instances.append(inst)
    rnd = (lambda e: f"round({e}, {dsg.pot_digits})") if dsg.pot_digits else (lambda e: e)
    # top: node 0 (the buoy end) and segment 1 on servo resolver SR1 with the chosen T1
    c = {"I01": {"type": "integrator", "ic": 0,
                 "gains": {"in1": gv("P0002"), "in2": gv("P0004"), "in3": g15,
                           "in4": gv("P0005")}, "note": "-v_0"},
         "P0002": pot("P0002", "-H_1 into node 0"),
         "P0004": pot("P0004", "U_1 cos^2 th_1 into node 0"),
         "P0005": pot("P0005", "rate damping"),
         "P0015": pot("P0015", "buoy drag D_B into node 0",
                      "=" + rnd(f"DB * B0 / {100 * g15}")),
         "SR1": {"type": "resolver", "mode": "inverse",
                 "note": "theta_1, s_1; cup1 T_1; cup2 REF"},
         "P0120": pot("P0120", "dh_1 on x"),
         "P0121": pot("P0121", "T_1, the chosen tension, on cup 1", "=" + rnd("T1 / FS_T")),
         "SM1": {"type": "servo_multiplier", "note": "shaft 100 cos th_1"},
         "A014": {"type": "inverter", "note": "-H_1"},
         "A015": {"type": "inverter", "note": "-100 sin cos th_1"},
         "A016": {"type": "inverter", "note": "-s_1"},
         "A006": {"type": "inverter", "note": "-V_1 into the first stage"},
         "A009": {"type": "summer", "gains": {"in1": gv("P0009"), "in2": gv("P0012")},
                  "note": "+G_0 = w s_1/2 + U_1 sin cos th_1"},
         "P0009": pot("P0009", "w s_1 / 2"),
         "P0012": pot("P0012", "U_1 sin cos th_1"),
         "A007": {"type": "summer", "gains": {"in2": gv("P0013")},
                  "note": "-T0 cos th_0 = -(T1 cos th_1 + Q_x0 + W_0), eq 18"},
         "P0013": pot("P0013", "G_0 into T0 cos"),
         "A008": {"type": "summer", "gains": {"in1": gv("P0016"), "in2": gv("P0017")},
                  "note": "T0 sin th_0 = T1 sin th_1 - Q_y0 (= D_B), eq 18"},
         "P0016": pot("P0016", "-H_1 into T0 sin"),
         "P0017": pot("P0017", "U_1 cos^2 th_1 into T0 sin")}
    # bottom: node N at the anchor depth (y_N = 0): D_N and the anchor components, eqs 19-20
    b = N
    c[f"I{10 + N:02d}"] = {"type": "integrator", "ic": 0, "gains": {"in1": gv(_pid(b, 6))},
                           "note": f"D_{N} (dy_{N})"}
    c[_pid(b, 6)] = pot(_pid(b, 6), f"-v_{N - 1} into D_{N}")
    c[_aid(b, 9)] = {"type": "summer", "gains": {"in1": gv(_pid(b, 8)), "in2": gv(_pid(b, 11))},
                     "note": f"+G_{N} = w s_{N}/2 + L_{N} sin cos th_{N}"}
    c[_pid(b, 8)] = pot(_pid(b, 8), f"w s_{N} / 2")
    c[_pid(b, 11)] = pot(_pid(b, 11), f"L_{N} sin cos th_{N}")
    c[_aid(b, 1)] = {"type": "summer", "gains": {"in1": int(round(dsg.aVA / dsg.aV)),
                                                 "in2": gv(_pid(b, 13))},
                     "note": f"T_A cos th_A = V_{N} - G_{N} (U), eq 20"}
    c[_pid(b, 13)] = pot(_pid(b, 13), f"G_{N} into T_A cos")
    c[_aid(b, 8)] = {"type": "summer", "gains": {"in1": gv(_pid(b, 1)), "in2": gv(_pid(b, 3))},
                     "note": f"-T_A sin th_A = -(H_{N} + Q_y{N}) (H), eq 19"}
    c[_pid(b, 1)] = pot(_pid(b, 1), f"+H_{N} into T_A sin")
    c[_pid(b, 3)] = pot(_pid(b, 3), f"L_{N} cos^2 th_{N} into T_A sin")
    wires = ["P0002 -> I01.in1", "P0004 -> I01.in2", "+REF -> P0015", "P0015 -> I01.in3",
             "I01 -> P0005", "P0005 -> I01.in4",
             "I11 -> SR1.y", "+REF -> P0120, P0121, SR1.c2", "P0120 -> SR1.x", "P0121 -> SR1.c1",
             "SR1.c2_cos -> SM1.shaft, SM1.in1", "SR1.c2_sin -> SM1.in2",
             "SR1.c1_sin -> A014, P0101", "A014 -> P0002, P0016",
             "SM1.out1 -> P0103, P0004, P0017", "SM1.out2 -> A015",
             "A015 -> P0111, P0012", "SR1.r -> A016", "A016 -> P0108, P0009",
             "SR1.c1_cos -> A006, A007.in1", "A006 -> A011.in1",
             "P0009 -> A009.in1", "P0012 -> A009.in2", "A009 -> P0013", "P0013 -> A007.in2",
             "P0016 -> A008.in1", "P0017 -> A008.in2",
             f"I{N:02d} -> {_pid(b, 6)}", f"{_pid(b, 6)} -> I{10 + N:02d}.in1",
             f"{_pid(b, 8)} -> {_aid(b, 9)}.in1", f"{_pid(b, 11)} -> {_aid(b, 9)}.in2",
             f"{_aid(b, 9)} -> {_pid(b, 13)}", f"{_pid(b, 13)} -> {_aid(b, 1)}.in2",
             f"{_pid(b, 1)} -> {_aid(b, 8)}.in1", f"{_pid(b, 3)} -> {_aid(b, 8)}.in2"]
    # recorders
    dys = [(f"I{10 + n:02d}", f"dy{n}", 1.0 / dsg.seg(n).ady, "ft") for n in range(1, N + 1)]
    vel = [(f"I{n + 1:02d}", f"v{n}", -1.0 / dsg.nodes[n].av, "ft/s") for n in range(0, N)]
    charts = []
    for ttl, chans in (("dy_n (segment projections)", dys[:8]),
                       ("dy_n, node velocities", (dys[8:] + vel[::max(1, N // 4)])[:8])):
        if chans:
            charts.append({"title": ttl, "channels": [
                {"signal": sig, "label": label, "scale": float(f"{scale:.8g}"), "unit": unit}
                for sig, label, scale, unit in chans]})
    return {"analogsim": 1, "title": title, "machine": "pace-231r",
            "time_scale": dsg.time_scale, "problem_time": {"beta": 1.0, "unit": "s"},
            "parameters": parameters, "templates": templates, "instances": instances,
            "components": c, "wires": wires,
            "recorders": {"stripchart": charts,
                          "printout": {"signals": [sig for _, _, sig, _ in signals(dsg)],
                                       "at": ["end"],
                                       "label": "typewriter read-out at HOLD"}},
            "run": {"duration": dsg.duration, "step": dsg.step,
                    "record_interval": dsg.record_interval, "method": "rk4",
                    "modes": ["IC", "OPERATE", "HOLD"]}}


def patch_text(dsg, *, title=None, source="analogsim.mooring.phase1"):
    """The patch file (format 1) of the circuit, as text: ``patch_document`` dumped as YAML
    after the sheet's margin notes (scales, masses, relaxation)."""
    N = dsg.N
    notes = [f"Generated by {source}; do not edit by hand (tools/make_phase1_patches.py).",
             "Units: pounds, feet, machine seconds. Scales (volts per unit; negative = the "
             "amplifier", "carries the negative of the quantity):",
             f"  tension T, V (and H on resolver segments): {dsg.aV:.6g} V/lb "
             f"(100 V = {V_REF / dsg.aV:.6g} lb)"]
    for s in dsg.segments:
        extra = (f", s {-s.sS:.6g} V/ft" if s.kind == "resolver" else
                 f", s {s.as_:.6g} V/ft (I{20 + s.n:02d} = -s), H {s.sH:.6g} V/lb"
                 + (f" (cup 1 gets {s.vg} V_n)" if s.vg != 1 else ""))
        notes.append(f"  segment {s.n:2d} ({s.kind:8s}) dh {s.dh:6g} ft: D = {s.kt:.6g} V per "
                     f"unit tan (dy {s.ady:.6g} V/ft){extra}")
    notes.append(f"  buoy T0 sin {dsg.aH0:.6g} V/lb; anchor T_A sin {dsg.aHA:.6g} V/lb "
                 f"(A{10 * N + 8:03d} = -T_A sin)")
    notes.append("Time scale: node masses m_n (lb s^2/ft) = "
                 + ", ".join(f"{nd.m:.4g}" for nd in dsg.nodes[:N]))
    if dsg.relax_fallback:
        notes.append(str(dsg.relax_fallback))
    notes.append(f"Relaxation: {dsg.relax} (docs/phase1.md); masses from the "
                 f"{'equilibrium' if dsg.mass_basis == 'eq' else 'larger of equilibrium and start'}"
                 f" stiffness; damping ratio {dsg.zeta:g} on the "
                 f"{'slowest mode' if dsg.relax == 'node' else 'stiffest stage'}")
    notes.append(f"  rate damping K_R,n = {dsg.gamma:.4g} m_n /s; omega0 {dsg.omega0:g} rad/s; "
                 f"slowest/fastest node mode {math.sqrt(dsg.lam[0]):.4g}/"
                 f"{math.sqrt(dsg.lam[1]):.4g} rad/s")
    notes.append(f"  digital estimate: settled (|dD|, |v| < {SETTLE_TOL * V_REF:g} V) after "
                 f"{dsg.settle_time:.4g} machine s")
    return builder.document_text(patch_document(dsg, title=title), notes, digits=PATCH_DIGITS)
