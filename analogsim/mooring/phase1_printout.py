"""TR65-79 Phase I, the run and the typewriter: the circuit run to equilibrium, the
print-out of the digital voltmeter, its reduction to the report's table (the IBM 7040 step),
whole cases and the transcribed reference pages. ``phase1`` re-exports it."""
from __future__ import annotations

import csv
import dataclasses
import io
import math
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from . import statics as st
from .phase1_circuit import patch_text, signals
from .phase1_relax import (
    DEFAULT_RELAX, Design, POT_DIGITS, Phase1Error, SERIES_125, SETTLE_TOL, V_REF, constants,
    design, four_segment_coefficients, make_case, nice_ceil, ten_segment_coefficients)

# ==============================================================================================
# Running the machine, the typewriter, the reduction
# ==============================================================================================

@dataclass
class MachineRun:
    """One run of the circuit: the design, the patch text, the engine's result, the print-out
    page and its reduction."""

    design: Design
    patch_text: str
    result: object
    printout: str
    table: "Table"
    converged: bool
    residual_volts: float       # largest |velocity| or |dD/dt * step| left at HOLD
    seconds: float              # wall-clock time of the engine run
    overloads: list


def load_design_patch(dsg, file="<phase1>"):
    from ..patch import load_patch_text
    return load_patch_text(patch_text(dsg), file=file)


def run_design(dsg, *, file="<phase1>", patch=None, realism=None, seed=None, fast=True):
    """IC, OPERATE for the planned duration, HOLD; read the typewriter; reduce.

    ``realism`` (a profile name, path or Profile; None or "ideal": the ideal machine) runs the
    circuit on the machine as it really was (``analogsim.realism``, seeded by ``seed``), on the
    compiled path, with the step cut so that RK4 follows the servos (``servo_step``).
    ``fast=False`` runs the ideal machine on the reference (component-by-component) path."""
    from ..engine import compile_fast, compile_patch
    text = patch_text(dsg)
    if patch is None:
        from ..patch import load_patch_text
        patch = load_patch_text(text, file=file)
    patch.machine.check_fits(patch)
    t0 = time.perf_counter()
    if realism is not None and realism != "ideal":
        from .. import realism as rl
        patch = rl.apply(patch, realism, seed=seed)
        result = rl.compile(patch).run(step=rl.servo_step(patch, dsg.step))
    else:
        result = (compile_fast(patch) if fast else compile_patch(patch)).run()
    secs = time.perf_counter() - t0
    conv, resid = equilibrium_check(dsg, result)
    page = typewriter_page(dsg, result)
    table = reduce_printout(page)
    return MachineRun(dsg, text, result, page, table, conv, resid, secs,
                      list(result.overloads))


def equilibrium_check(dsg, result, tol_volts=None):
    """Is the machine at rest at HOLD? Velocities (volts) and the last record interval's change
    of every D_n and -s_n must be below ``tol_volts`` (default 10 x the settling tolerance)."""
    tol = 10 * SETTLE_TOL * V_REF if tol_volts is None else tol_volts
    worst = 0.0
    N = dsg.N
    for n in range(N):
        worst = max(worst, abs(result.final(f"I{n + 1:02d}")))
    for n in range(1, N + 1):
        names = [f"I{10 + n:02d}"] + ([f"I{20 + n:02d}"] if dsg.seg(n).kind == "servo" else [])
        for name in names:
            sig = result.signal(name)
            if len(sig) > 2:
                worst = max(worst, abs(float(sig[-1]) - float(sig[-3])))
    return worst <= tol, worst


def design_patches(dsg, overrides_list, *, file="<phase1>"):
    """The design's patch loaded once per set of parameter overrides (``T1``, ``DB``: the T1
    dial and the buoy-drag pot are set from them): patches of one structure, for
    ``engine.run_batch`` (one row per case) or ``engine.compile_fast`` one by one."""
    from ..patch import load_patch_text
    text = patch_text(dsg)
    return [load_patch_text(text, file=file, overrides=dict(o or {})) for o in overrides_list]


def machine_run(dsg, result, *, seconds=0.0, text=None):
    """The :class:`MachineRun` of an engine result of the design's patch run elsewhere (the
    compiled path, ``engine.compile_fast``, or a case of ``engine.run_batch``): equilibrium
    check, typewriter page and reduction, as :func:`run_design` does after its run."""
    conv, resid = equilibrium_check(dsg, result)
    page = typewriter_page(dsg, result)
    return MachineRun(dsg, patch_text(dsg) if text is None else text, result, page,
                      reduce_printout(page), conv, resid, float(seconds),
                      list(result.overloads))


def _read(result, ref):
    return result.final(ref)


TYPE_COLUMNS = ("dy", "x", "s", "tsin", "tcos")
TYPE_HEADINGS = ("YSUB(N-1)-YSUB(N)", "XSUB(N)", "S SUB(N)", "T SIN THETA", "T COS THETA")
AMP_WIDTH = 12
READING_WIDTH = 16
CELL = AMP_WIDTH + READING_WIDTH


def _factor(scale):
    """Print-out factor: problem units per reference volt (signed like the scale)."""
    return V_REF / scale


def typewriter_page(dsg, result, *, page=None):
    """The digital voltmeter read-out on the typewriter (the report's Tables 7-8): one line per
    node, ``N`` and per column the amplifier read and its reading ``0.2765/2E3`` (four-digit
    fraction of the reference, factor = problem units per reference, negative where the
    amplifier carries the negative). XSUB(N) is typed from the set-up sheet (the fixed depths
    are pot settings, not amplifier outputs): amplifier field ``SET``."""
    from ..recorders.printout import format_value
    case = dsg.case
    N = dsg.N
    cells = {}
    for row, col, sig, scale in signals(dsg):
        volts = _read(result, sig)
        f = _factor(scale)
        cells[(row, col)] = (sig.upper(), format_value(volts / V_REF * f, factor=f))
    xfs = nice_ceil(float(np.max(dsg.coef.x)), SERIES_125)
    for n in range(N + 1):
        cells[(n, "x")] = ("SET", format_value(float(dsg.coef.x[n]), factor=xfs))
    t_end = float(result.t[-1])
    lines = ["EAI PACE 231-R DIGITAL VOLTMETER PRINT-OUT",
             f"ROPE STATICS {N} SEGMENTS  CABLE MATERIAL {case.material}  DIAMETER "
             f"{case.diameter_in:g} IN  CURRENT PROFILE {case.profile}  OCEAN DEPTH "
             f"{int(case.depth_ft)} FEET  T SUB(1) {dsg.t1:.0f} LBS",
             f"HOLD AT T = {t_end:.6g} MACHINE S",
             "READING = FOUR-DIGIT DECIMAL X FACTOR: 0.2765/2E3 = 0.2765 X 2 X 10**3",
             "",
             f"{'N':<7s}" + "".join(f"{h:<{CELL}s}" for h in TYPE_HEADINGS)]
    blank = ("-", "-")

    def fmt_row(label, key):
        out = f"{label:<7s}"
        for col in TYPE_COLUMNS:
            amp, reading = cells.get((key, col), blank)
            out += f"{amp:<{AMP_WIDTH - 1}s} {reading:<{READING_WIDTH - 1}s} "
        return out.rstrip()

    for n in range(N + 1):
        lines.append(fmt_row(str(n), n))
    lines.append(fmt_row("ANCHOR", "anchor"))
    lines += ["", f"PAGE {page}".rjust(7 + CELL * 5) if page is not None else ""]
    return "\n".join(line.upper() for line in lines).rstrip() + "\n"


@dataclass
class Table(st.PageColumns):
    """The reduced table (the report's "Cable configurations and tensions" page), with the
    print-out ``readings`` it was reduced from."""

    readings: dict = field(default_factory=dict)   # (row, column) -> value


def parse_typewriter(text):
    """The print-out page back to numbers: {(row, column): value}, row an int or "anchor"."""
    from ..recorders.printout import parse_value
    vals = {}
    in_table = False
    for line in str(text).splitlines():
        toks = line.split()
        if not toks:
            continue
        if toks[0] == "N" and "XSUB(N)" in line:
            in_table = True
            continue
        if not in_table:
            continue
        if toks[0] == "PAGE":
            break
        label = toks[0]
        if label == "ANCHOR":
            row = "anchor"
        elif label.isdigit():
            row = int(label)
        else:
            continue
        cells = toks[1:]
        if len(cells) != 2 * len(TYPE_COLUMNS):
            raise Phase1Error(f"print-out line {line.strip()!r} does not have "
                              f"{len(TYPE_COLUMNS)} readings")
        for k, col in enumerate(TYPE_COLUMNS):
            reading = cells[2 * k + 1]
            if reading == "-":
                continue
            vals[(row, col)] = parse_value(reading)
    return vals


def reduce_printout(text):
    """The IBM 7040 reduction of a print-out page: y = sum of dy from the anchor, cable length
    from the anchor = sum of s, tension just above node n = hypot(T sin, T cos), angle = atan2
    (T sin, T cos); node 0 from the buoy components (eq 18), the anchor row from eqs 19-20."""
    v = parse_typewriter(text)
    rows = sorted(r for r, _ in v if r != "anchor")
    if not rows:
        raise Phase1Error("the print-out has no node lines")
    N = max(rows)
    try:
        dy = np.array([v[(n, "dy")] for n in range(1, N + 1)])
        s = np.array([v[(n, "s")] for n in range(1, N + 1)])
        x = np.array([v[(n, "x")] for n in range(0, N + 1)])
        H = np.array([v[(n, "tsin")] for n in range(0, N + 1)])
        V = np.array([v[(n, "tcos")] for n in range(0, N + 1)])
        HA, VA = v[("anchor", "tsin")], v[("anchor", "tcos")]
    except KeyError as exc:
        raise Phase1Error(f"the print-out lacks the reading {exc.args[0]}") from None
    y = np.concatenate([np.cumsum(dy[::-1])[::-1], [0.0]])
    length = np.concatenate([np.cumsum(s[::-1])[::-1], [0.0]])
    return Table(node=list(range(N + 1)), x=x, y=y, length=length, tension=np.hypot(H, V),
                 theta_deg=np.degrees(np.arctan2(H, V)), t_anchor=float(math.hypot(HA, VA)),
                 theta_anchor_deg=float(math.degrees(math.atan2(HA, VA))), readings=v)



# ==============================================================================================
# Whole cases, the report's table, CSV, reference pages
# ==============================================================================================

def run_case(case, consts=None, *, shape="machine", pot_digits=POT_DIGITS, file="<phase1>",
             relax_mode=DEFAULT_RELAX, realism=None, seed=None):
    """A case on the machine, 10 or 4 segments (``case.segments``). The 4-segment circuit is
    built from a 10-segment shape: ``shape="machine"`` runs the 10-segment circuit first (as
    the report plotted its 10-segment solutions), ``"direct"`` takes the direct solve.
    ``realism``/``seed``: see :func:`run_design` (both runs of a 4-segment case).
    Returns the :class:`MachineRun` (with ``.shape_run`` for the 10-segment run, if any)."""
    consts = consts or constants()
    if int(case.segments) == 10:
        dsg = design(case, consts, pot_digits=pot_digits, relax_mode=relax_mode)
        run = run_design(dsg, file=file, realism=realism, seed=seed)
        run.shape_run = None
        return run
    c10 = dataclasses.replace(case, segments=10)
    shape_run = None
    if shape == "machine":
        shape_run = run_case(c10, consts, pot_digits=pot_digits, file=file,
                             relax_mode=relax_mode, realism=realism, seed=seed)
        sol = solution_from_table(shape_run.table, shape_run.design.coef, case.t1_lb)
    elif shape == "direct":
        sol = design_estimate(c10, consts)
    else:
        raise Phase1Error(f"shape {shape!r} is not machine or direct", field="--shape")
    coef4, t14 = four_segment_coefficients(case, consts, sol)
    dsg = design(case, consts, segments=4, coef=coef4, t1=t14, pot_digits=pot_digits,
                 relax_mode=relax_mode)
    run = run_design(dsg, file=file, realism=realism, seed=seed)
    run.shape_run = shape_run
    return run


def design_estimate(case, consts):
    coef = ten_segment_coefficients(case, consts)
    try:
        return st.solve(coef, case.t1_lb)
    except st.StaticsError as exc:
        raise Phase1Error(f"no static equilibrium for this case ({exc})") from None


def solution_from_table(table, coef, t1):
    """A :class:`statics.Solution`-like record of a machine-reduced table (for the 4-segment
    construction from the machine's 10-segment shape): node offsets from the table, the
    segment lengths and tensions from the print-out readings."""
    v = table.readings
    N = len(table.node) - 1
    s = np.array([v[(n, "s")] for n in range(1, N + 1)])
    T = np.array([math.hypot(v[(n, "tsin")], v[(n, "tcos")]) for n in range(1, N + 1)])
    return st.Solution(y=np.asarray(table.y, float), coef=coef, t1=float(t1),
                       forces=dict(s=s, T=T))


def format_table(case, table, *, t1=None, segments=None):
    """The reduced table in the report's layout ("Cable configurations and tensions")."""
    t1 = case.t1_lb if t1 is None else t1
    seg = segments or (len(table.node) - 1)
    out = ["CABLE CONFIGURATIONS AND TENSIONS",
           f"CABLE MATERIAL {case.material}  CABLE DIAMETER {case.diameter_in:g} IN  CURRENT "
           f"PROFILE {case.profile}  OCEAN DEPTH {int(case.depth_ft)} FEET  T SUB(1) "
           f"{t1:.0f} LBS" + ("" if seg == 10 else f"  ({seg} SEGMENTS)"),
           "",
           f"{'':8s}{'X SUB(N)':>10s}{'Y SUB(N)':>10s}{'CABLE':>10s}{'MEAN':>10s}"
           f"{'THETA SUB(N)':>14s}",
           f"{'':8s}{'BAR':>10s}{'BAR':>10s}{'LENGTH':>10s}{'TENSION':>10s}{'BAR':>14s}",
           f"{'N':<8s}{'FEET':>10s}{'FEET':>10s}{'FEET':>10s}{'LBS':>10s}{'DEGREES':>14s}"]
    for r in table.rows():
        if r["node"] == "anchor":
            out.append(f"{'ANCHOR':<8s}{'':>30s}{r['tension']:>10.0f}{r['theta_deg']:>14.1f}")
        else:
            out.append(f"{r['node']:<8d}{r['x']:>10.0f}{r['y']:>10.0f}{r['length']:>10.0f}"
                       f"{r['tension']:>10.0f}{r['theta_deg']:>14.1f}")
    return "\n".join(out) + "\n"


CSV_COLUMNS = ("node", "x_ft", "y_ft", "length_ft", "tension_lb", "theta_deg")


def table_csv(table):
    """The table as CSV text: nodes 0..N, then the ``anchor`` row (tension and angle only)."""
    buf = io.StringIO()
    wr = csv.writer(buf, lineterminator="\n")
    wr.writerow(CSV_COLUMNS)
    for r in table.rows():
        if r["node"] == "anchor":
            wr.writerow(["anchor", "", "", "", f"{r['tension']:.6g}", f"{r['theta_deg']:.6g}"])
        else:
            wr.writerow([r["node"], f"{r['x']:.6g}", f"{r['y']:.6g}", f"{r['length']:.6g}",
                         f"{r['tension']:.6g}", f"{r['theta_deg']:.6g}"])
    return buf.getvalue()


def machine_summary(run):
    """One or two lines on the run: time, equilibrium, overloads, inventory, wall time."""
    d = run.design
    inv = _inventory_text(run.result.patch)
    lamps = ("no overload" if not run.overloads else
             "OVERLOAD " + ", ".join(o.signal for o in run.overloads))
    state = "equilibrium" if run.converged else "NOT AT REST"
    return (f"machine: {d.N} segments, HOLD at {float(run.result.t[-1]):.6g} machine s "
            f"({state}, largest residual rate {run.residual_volts:.2g} V), {lamps}; "
            f"{inv}; engine {run.seconds:.1f} s")


def _inventory_text(patch):
    parts = []
    for row in patch.machine.inventory(patch):
        if row.used and row.resource in ("amplifier", "integrator", "servo_multiplier",
                                         "resolver", "pot", "squarer"):
            parts.append(f"{row.resource.replace('_', ' ')} {row.used}/{row.available}")
    return ", ".join(parts)


# -- reference pages ---------------------------------------------------------------------------

def _f(v):
    try:
        return float(v)
    except (TypeError, ValueError):
        return float("nan")


def load_page(page, path=None):
    """A printed reference page of ``static_pages.csv``: dict(case fields, rows, anchor)."""
    from .rest_state import data_dir
    try:
        p = Path(path) if path else data_dir() / "static_pages.csv"
    except FileNotFoundError as exc:
        raise Phase1Error(str(exc)) from None
    try:
        with open(p, newline="") as fh:
            rows = [r for r in csv.DictReader(fh) if r["page"].strip() == str(int(page))]
    except (OSError, KeyError, ValueError) as exc:
        raise Phase1Error(f"cannot read {p}: {exc}", file=str(p)) from None
    if not rows:
        raise Phase1Error(f"page {page} is not among the transcribed reference pages",
                          file=str(p), field="--page")
    r0 = rows[0]
    nodes = sorted((r for r in rows if r["node"] != "anchor"), key=lambda r: int(r["node"]))
    anchor = [r for r in rows if r["node"] == "anchor"]
    return dict(page=int(page), material=r0["material"], diameter_in=_f(r0["diameter_in"]),
                profile=int(r0["profile"]), depth_ft=_f(r0["depth_ft"]), t1_lb=_f(r0["t1_lb"]),
                rows=[dict(node=int(r["node"]), x=_f(r["x_ft"]), y=_f(r["y_ft"]),
                           length=_f(r["length_ft"]), tension=_f(r["tension_lb"]),
                           theta_deg=_f(r["theta_deg"]), flag=r.get("flag", ""))
                      for r in nodes],
                anchor=dict(tension=_f(anchor[0]["tension_lb"]) if anchor else float("nan"),
                            theta_deg=_f(anchor[0]["theta_deg"]) if anchor else float("nan")))


PAGE_T1 = ("printed", "header")


def page_t1(pg, t1="printed"):
    """T1 of a reference page: ``printed`` (default) the tension printed on the node-1 line
    when it is legible, as the fitted constants were fitted (``tools/fit_constants.py``: the
    pages were computed with a T1 pot a little off the header's round number, e.g. 10,129 lb
    on page 6 for 10,000); ``header`` the page header's T SUB(1)."""
    if t1 not in PAGE_T1:
        raise Phase1Error(f"page T1 must be printed or header, got {t1!r}", field="--page-t1")
    if t1 == "printed":
        row1 = [r for r in pg["rows"] if r["node"] == 1]
        if row1 and math.isfinite(row1[0]["tension"]):
            return float(row1[0]["tension"])
    return float(pg["t1_lb"])


def page_case(pg, segments=10, t1="printed"):
    return make_case(pg["material"], pg["diameter_in"], pg["profile"], pg["depth_ft"],
                     page_t1(pg, t1), segments)


def format_page_comparison(pg, table, t1=None):
    """Computed (machine) beside printed (the reference page) with differences."""
    def cell(v, fmt):
        return f"{v:{fmt}}" if v is not None and math.isfinite(v) else ""

    head = (f"REFERENCE PAGE {pg['page']}: {pg['material']} {pg['diameter_in']:g} IN, PROFILE "
            f"{pg['profile']}, {int(pg['depth_ft'])} FT, T SUB(1) {pg['t1_lb']:.0f} LBS "
            f"(MACHINE {len(table.node) - 1} SEGMENTS, T1 {t1 if t1 else pg['t1_lb']:.0f} LBS)")
    cols = ("Y", "LENGTH", "TENSION", "THETA")
    out = [head, "",
           f"{'N':<7s}{'X':>7s}" + "".join(f"{c + ' MACH':>14s}{'PAGE':>8s}{'DIFF':>8s}"
                                            for c in cols)]
    printed = {r["node"]: r for r in pg["rows"]}
    N = len(table.node) - 1
    for r in table.rows():
        if r["node"] == "anchor":
            p = pg["anchor"]
            line = f"{'ANCHOR':<7s}{'':>7s}" + " " * 60
            for key, fmt in (("tension", ".0f"), ("theta_deg", ".1f")):
                m, q = r[key], p[key]
                line += (f"{cell(m, fmt):>14s}{cell(q, fmt):>8s}"
                         f"{cell(m - q if math.isfinite(q) else float('nan'), '+' + fmt):>8s}")
            out.append(line)
            continue
        n = r["node"]
        # 4-segment machine nodes do not sit on the printed grid: compare by interpolation
        p = printed.get(n) if N == 10 else None
        line = f"{n:<7d}{r['x']:>7.0f}"
        for key, fmt in (("y", ".0f"), ("length", ".0f"), ("tension", ".0f"),
                         ("theta_deg", ".1f")):
            m = r[key]
            q = p[key] if p is not None else _interp_page(pg, key, r["x"])
            line += (f"{cell(m, fmt):>14s}{cell(q, fmt):>8s}"
                     f"{cell(m - q if math.isfinite(q) else float('nan'), '+' + fmt):>8s}")
        out.append(line)
    if N != 10:
        out += ["", "(4-segment nodes are not on the printed depth grid: the PAGE columns are "
                "the printed values interpolated in depth)"]
    return "\n".join(out) + "\n"


def _interp_page(pg, key, x):
    xs = np.array([r["x"] for r in pg["rows"]])
    vs = np.array([r[key] for r in pg["rows"]])
    ok = np.isfinite(xs) & np.isfinite(vs)
    if ok.sum() < 2:
        return float("nan")
    return float(np.interp(x, xs[ok], vs[ok]))


# -- files ---------------------------------------------------------------------------------------
