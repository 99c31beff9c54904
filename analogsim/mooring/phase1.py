"""Phase I on the machine: the static mooring circuit of TR65-79 (Figure 24), generated from data.

What this module does, in the order an analog programmer of 1965 would:

1. **Problem**: a static case (rope, current profile, depth, T1; :class:`statics.Case`) and its
   pot-level coefficients (:func:`statics.coefficients`: depth grid, rope weight, drag halves
   ``U_n = a_n D'_n`` and ``L_n = (1 - a_n) D'_n`` with the current meters, buoy drag). The
   4-segment circuit uses the report's construction (:func:`four_segment_coefficients`).
2. **Estimates and scaling** (:func:`design`): magnitudes of every machine variable are taken
   from a digital estimate (the direct solver of the same equations plus a digital run of the
   relaxation transient), and every variable gets a volts-per-unit scale from a 1-2-5 series;
   every pot lands in [0, 1] behind an input of gain 1 or 10. The time scale (node masses
   ``m_n`` = the force scale of eq 1, rate damping ``K_R``) is chosen so that the machine relaxes
   to equilibrium in a few hundred RK4 steps, without overload.
3. **Patch** (:func:`patch_text`): the circuit as a patch file of format 1, the node circuit
   written once as a template (``node``) and the segment circuits as two templates
   (``segment_resolver`` for the upper segments, ``segment_servo`` for the lower ones), plus the
   special top (buoy, node 0, segment 1) and bottom (anchor) blocks.
4. **Run** (:func:`run_design`): IC, OPERATE until the node velocities are zero, HOLD, then the
   typewriter print-out of the digital voltmeter (:func:`typewriter_page`), in the report's
   columns ``N, YSUB(N-1)-YSUB(N), XSUB(N), S SUB(N), T SIN THETA, T COS THETA``.
5. **Reduction** (:func:`reduce_printout`, the IBM 7040 step): the print-out page, parsed back
   from its ``0.2765/2E3`` readings, becomes the report's "Cable configurations and tensions"
   table (node, x, y, length from the anchor, tension and angle just above the node, anchor row).

The circuit (per node n: integrator pair; per segment n: geometry and tension; see
``docs/phase1.md`` for the component-by-component account and the departures from the report):

* node n (0..N-1): velocity integrator ``I(n+1)`` (``-v_n``), inverter ``A(10n)`` (``+v_n``);
  ``m_n v_n' = F_n - K_R,n v_n`` with ``F_n = H_n - H_(n+1) + L_n c_n + U_(n+1) c_(n+1)``
  (+ ``D_B`` at node 0, where ``H_0`` is replaced by the buoy drag), ``c = cos^2 theta``;
* segment n (1..N): integrator ``I(10+n)`` holds ``D_n = kt_n tan theta_n = (kt_n/dh_n) dy_n``,
  integrating ``v_(n-1) - v_n`` (the position integrators integrate the segment projections
  dy_n rather than the node offsets y_n: the same dynamics, each dy_n on its own scale);
* resolver segments (1..4 of 10, all 4 of 4): servo resolver ``SR(n)`` inverse on
  ``(y, x) = (D_n, kt_n)`` gives theta_n and ``r = s_n``; spare cup 1 carries the tension (the
  chosen T1 for segment 1, else high-gain amplifier ``A(10n+3)`` forcing ``T_n cos theta_n = V_n``)
  and gives ``H_n = T_n sin theta_n``; spare cup 2 carries the reference and feeds a servo
  multiplier ``SM(n)`` on ``100 cos theta``: ``100 cos^2 theta``, ``100 sin theta cos theta``;
* servo segments (5..10 of 10): servo multiplier ``SM(n)`` on ``D_n`` (tan theta): cup 1
  ``V_n -> H_n = V_n tan theta_n`` (eq 4), cup 2 ``t^2``, cups 3-4 with high-gain ``A(10n+3)``:
  ``c + c t^2 = 1`` (c = cos^2), cup 3 also ``c t = sin cos``; high-gain ``A(10n+7)`` with diode
  squarer ``SQ(n)`` in its feedback: ``s_n = dh_n sqrt(1 + t^2)``;
* tension chain (eqs 3, 6, 9): node n's load summer ``A(10n+9)``: ``G_n = W_n + Q_xn``
  (``W_n = (w s_n + w s_(n+1))/2 + W_meter``), stage ``A(10n+1)``: ``V_(n+1) = V_n - G_n``,
  inverter ``A(10n+2)``;
* buoy (eqs 16-18): ``A008 = T0 sin theta0 = H_1 - U_1 c_1``, ``A007 = -T0 cos theta0 =
  -(V_1 + U_1 p_1 + w s_1/2)``; anchor (eqs 19-20): ``A(10N+8) = -(H_N + L_N c_N)``,
  ``A(10N+1) = V_N - G_N``.
"""
from __future__ import annotations

import csv
import dataclasses
import io
import math
import os
import re
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..errors import AnalogsimError
from . import statics as st
from ..scaling import builder, factors
from .yamltext import clean

#: Where the generated example patches live.
PATCH_DIR = Path(__file__).resolve().parents[2] / "patches" / "mooring"

#: 1-2-5 series for scales whose ratios must be exact on a 4-digit pot.
SERIES_125 = (1.0, 2.0, 2.5, 5.0)
#: finer series (two significant digits) for full scales with no exactness constraint.
SERIES_FINE = (1.0, 1.2, 1.5, 2.0, 2.5, 3.0, 4.0, 5.0, 6.0, 8.0)
#: ratios of load scale to tension scale (the stage pot is then 1/r, exact).
SERIES_RATIO = (1.0, 2.0, 5.0)

V_REF = 100.0
#: Headroom kept between the largest expected |V| of a variable and the reference.
SIGNAL_MARGIN = 1.15
VELOCITY_MARGIN = 1.3
#: Largest coefficient (gain x pot) aimed at when choosing the time scale (10 is the limit).
COEFF_TARGET = 8.0
#: Pot dial digits (the PACE 231-R ten-turn pot reads 0.0000 .. 1.0000).
POT_DIGITS = 4
#: Equilibrium: every segment's D_n within this fraction of the reference of its end value,
#: every velocity below it.
SETTLE_TOL = 2.0e-5
#: RK4 step as a fraction of the stability limit set by the fastest node mode (h * omega).
STEP_OMEGA = 1.8


class Phase1Error(AnalogsimError):
    """A Phase I case that cannot be set up or run (one line, exit 2 on the command line)."""


# ==============================================================================================
# Cases and coefficients
# ==============================================================================================

MATERIALS = ("STEEL", "NYLON", "GLASS")
DIAMETERS = (0.5, 2.0)
PROFILES = (2, 3, 4, 5)
DEPTHS = (18000, 6000, 1800)


def constants(path=None):
    """The fitted constants (``statics.load_constants``), path from the argument or
    ``$ANALOGSIM_MOORING_CONSTANTS``; a missing file is a one-line error."""
    path = path or os.environ.get("ANALOGSIM_MOORING_CONSTANTS") or None
    p = Path(path) if path else st.CONSTANTS_PATH
    if not p.is_file():
        raise Phase1Error(f"fitted constants not found: {p} (run tools/fit_constants.py, or "
                          f"give --constants PATH)", file=str(p))
    try:
        return st.load_constants(p)
    except Exception as exc:  # noqa: BLE001 - a broken constants file is a user error here
        raise Phase1Error(f"cannot read the constants: {exc}", file=str(p)) from None


def make_case(material, diameter, profile, depth, t1, segments=10):
    """A checked :class:`statics.Case` (bad input -> Phase1Error)."""
    mat = str(material).upper()
    if mat == "FIBERGLASS":
        mat = "GLASS"
    if mat not in MATERIALS:
        raise Phase1Error(f"material {material!r} is not one of steel, nylon, glass",
                          field="--material")
    try:
        dia = float(diameter)
        prof = int(profile)
        dep = float(depth)
        t1v = float(t1)
    except (TypeError, ValueError):
        raise Phase1Error("diameter, profile, depth and T1 must be numbers") from None
    if dia not in DIAMETERS:
        raise Phase1Error(f"diameter {diameter} in is not one of 0.5, 2.0", field="--diameter")
    if prof not in PROFILES:
        raise Phase1Error(f"current profile {profile} is not one of 2, 3, 4, 5",
                          field="--profile")
    if int(round(dep)) not in DEPTHS:
        raise Phase1Error(f"depth {depth} ft is not one of 18000, 6000, 1800", field="--depth")
    if not (math.isfinite(t1v) and t1v > 0):
        raise Phase1Error(f"T1 must be a positive number of pounds, got {t1}", field="--t1")
    if int(segments) not in (10, 4):
        raise Phase1Error(f"segments must be 10 or 4, got {segments}", field="--segments")
    return st.Case(mat, dia, prof, int(round(dep)), t1v, int(segments))


def ten_segment_coefficients(case, consts):
    """Coefficients of the 10-segment circuit (the physics helper's :func:`statics.coefficients`)."""
    c10 = dataclasses.replace(case, segments=10)
    try:
        return st.coefficients(c10, consts)
    except KeyError as exc:
        raise Phase1Error(f"no constants for this case: {exc.args[0]}") from None


def four_segment_coefficients(case, consts, shape):
    """The report's 4-segment construction from a 10-segment shape (its Sect. II):

    the 10-segment rope is divided into four equal lengths; the five resulting nodes are the
    nodes of the 4-segment circuit (their depths become the fixed depths of its nodes); "a body
    equivalent to 2-1/2 current meters" sits at each of the three span nodes (weight and drag);
    the rope drag integrals are taken over the new depth intervals; the buoy drag is the same.
    ``shape`` is a :class:`statics.Solution` (or anything with ``y``, ``coef`` and ``forces``),
    the plotted 10-segment rope. Returns ``(coefficients, T1 of the 4-segment circuit)``: the
    chosen tension is the 10-segment tension at the midpoint of the first secant (T1 is by
    definition the tension at the midpoint of segment 1).
    """
    four = st.four_segment_state(shape)
    x = np.asarray(four["x"], float)
    if np.any(np.diff(x) <= 0):
        raise Phase1Error("4-segment construction: the quarter points of the rope are not at "
                          "increasing depths (rope lying on the bottom?)")
    nseg = 4
    rope = consts.rope(case.material, case.diameter_in)
    w = np.full(nseg, float(rope["weight_lb_ft"]))
    meters = float(four.get("meter_weight_lb", 75.0)) / float(consts.meter["wet_weight_lb"])
    w_obj = np.zeros(nseg + 1)
    w_obj[1:-1] = meters * consts.meter["wet_weight_lb"]
    mask = np.zeros(nseg + 1, bool)
    mask[1:-1] = True
    U, L = st.drag_halves(x, consts.current(case.profile),
                          st.rope_drag_per_v2(consts, case.diameter_in),
                          meters * st.meter_drag_per_v2(consts), mask)
    coef10 = shape.coef
    coef = st.Coefficients(x=x, dh=np.diff(x), w=w, w_obj=w_obj, U=U, L=L, d_b=coef10.d_b,
                           meta=dict(case=case, construction="4-segment from 10-segment shape",
                                     meters_per_node=meters))
    s = np.asarray(shape.forces["s"], float)
    arc = np.concatenate([[0.0], np.cumsum(s)])
    mids = 0.5 * (arc[:-1] + arc[1:])
    t1 = float(np.interp(arc[-1] / 8.0, mids, shape.forces["T"]))
    return coef, t1


# ==============================================================================================
# Scaling helpers
# ==============================================================================================

def nice_ceil(x, series=SERIES_125):
    """Smallest value of ``series`` x 10^k that is >= x (x > 0)."""
    return factors.nice_ceil(x, series, Phase1Error)


def nice_floor(x, series=SERIES_125):
    """Largest value of ``series`` x 10^k that is <= x (x > 0)."""
    return factors.nice_floor(x, series, Phase1Error)


_clean = clean
is_exact = factors.is_exact


def gain_and_setting(k, what, digits=POT_DIGITS):
    """An input coefficient k (gain x pot) as (gain, pot setting), gain 1 or 10, setting rounded
    to the dial (``analogsim.scaling.factors.gain_and_setting``)."""
    return factors.gain_and_setting(k, what, digits, Phase1Error)


def _effective(gain, setting):
    return gain * setting


# ==============================================================================================
# The design: scales, time scale, pot settings
# ==============================================================================================

@dataclass
class Segment:
    """Scales of one segment's machine variables (volts per problem unit, signed where the
    amplifier carries the negative)."""

    n: int
    kind: str            # "resolver" or "servo"
    dh: float
    kt: float            # D_n volts per unit tan theta (D_n = kt tan = (kt/dh) dy)
    as_: float           # servo: volts per ft of s at the sqrt amplifier (carries -s)
    cC: float            # volts per unit cos^2
    sP: float            # volts per unit sin cos at the -P inverter (negative)
    sS: float            # volts per ft at the -s signal (negative)
    sH: float            # volts per lb at +H
    vg: int = 1          # servo: gain of the V_n amplifier A(140+n) feeding cup 1 (1 or 10)

    @property
    def ady(self):
        return self.kt / self.dh


@dataclass
class Node:
    n: int
    av: float            # velocity volts per ft/s (the velocity integrator carries -v)
    B: float             # av / (m k): volts/s per lb of force into the velocity integrator
    m: float             # lb s^2/ft: the "force scale" of eq 1
    aG: float            # volts per lb of the load G_n = W_n + Q_xn


@dataclass
class Design:
    """Everything decided for one machine run: the case, scales, dynamics and pot settings."""

    case: st.Case
    coef: st.Coefficients
    t1: float
    nseg: int
    estimate: st.Solution
    aV: float                    # volts per lb of T, V (and H on the resolver segments)
    aH0: float
    aHA: float
    segments: list
    nodes: list
    gamma: float                 # K_R / m (1/machine-s), the same on every node
    omega0: float
    time_scale: float
    step: float
    duration: float
    record_interval: float
    settle_time: float
    lam: tuple                   # (lambda_min, lambda_max) of M^-1 J
    peaks: dict                  # expected peak |V| per machine variable (digital run)
    aVA: float = 0.0             # volts per lb of T_A cos th_A (aV, or 10 aV when small)
    sqrt_rate: dict = field(default_factory=dict)  # servo segment n -> squarer coefficient r
    sim_peaks: dict = field(default_factory=dict)  # the digital run's peaks (problem units)
    relax: str = "node"          # how the velocity integrators drive the projections
    relax_fallback: str = ""     # why the cascade was patched instead of the node relaxation
    zeta: float = 1.0            # damping ratio of the slowest mode
    step_factor: float = 1.5     # step x sqrt(lambda_max)
    pot_digits: int | None = POT_DIGITS   # dial digits the settings are rounded to
    mass_basis: str = "eq"       # masses from the equilibrium stiffness ("eq") or the larger
    #                              of that and the vertical rope's ("max")
    pots: dict = field(default_factory=dict)   # name -> dict(setting, gain, k, what, exact)
    notes: list = field(default_factory=list)

    @property
    def N(self):
        return self.nseg

    def seg(self, n):
        return self.segments[n - 1]


def _kinds(nseg):
    return ["resolver" if (nseg == 4 or n <= 4) else "servo" for n in range(1, nseg + 1)]


RELAX_MODES = ("cascade", "node")
#: The report's own relaxation (eq 1 with rate damping: each node's y_n is an integrator pair
#: driven by its own force unbalance) is the default; ``cascade`` reaches the same equilibrium
#: in fewer steps and is kept for studies and quick tests.
DEFAULT_RELAX = "node"


def jacobian_dy(coef, t1, dy, rel=1e-4):
    """``J[n, j] = dF_n / d(dy_(j+1))`` at the segment projections ``dy`` (N values; y_N = 0),
    by central differences in one vectorised call."""
    dy = np.asarray(dy, float)
    n = len(dy)
    h = rel * max(float(np.abs(dy).max()), 1.0)
    E = np.eye(n) * h

    def free_y(D):
        return np.cumsum(D[..., ::-1], -1)[..., ::-1]

    Fp = st.residual(free_y(dy[None, :] + E), coef, t1)
    Fm = st.residual(free_y(dy[None, :] - E), coef, t1)
    return ((Fp - Fm) / (2.0 * h)).T


def coupling(N, mode):
    """How the velocity integrators drive the projections, ``dy' = P u``: ``node`` (eq 1:
    ``u_n`` is node n's velocity, ``dy_n' = u_(n-1) - u_n``) or ``cascade`` (``u_n`` is the
    rate of the segment below node n, ``dy_(n+1)' = u_n``)."""
    if mode == "node":
        return np.eye(N) - np.eye(N, k=1)
    if mode == "cascade":
        return np.eye(N)
    raise Phase1Error(f"relaxation {mode!r} is not one of {', '.join(RELAX_MODES)}",
                      field="--relax")


def relax(coef, t1, m, gamma, h, t_max, mode="cascade", ref=None, tol_volts=None, scales=None,
          record=True, sqrt_rate=None, stop_rel=None):
    """The digital run of the machine's relaxation (problem units, RK4 with step ``h``):

    ``m_n u_n' = F_n - gamma m_n u_n``, ``dy' = P u`` (:func:`coupling`), from the vertical rope
    at rest. ``sqrt_rate``: per segment ``k r as / 100`` of the square-root integrators (0 where
    s is instantaneous): ``s' = k r as (s_geom^2 - s^2) / 100``, s(0) = dh.
    ``ref``: the equilibrium y; ``tol_volts``/``scales`` = (ady, av, as): settled when
    ``|D_n - D_n*|``, ``|u_n| av_n`` and ``|S_n - S_n*|`` are all below tol. ``stop_rel``: stop
    once every ``|dy_n - dy_n*|`` is below ``stop_rel`` times the largest ``dy*``.
    Returns dict(t, peaks (max |value| per quantity), settle, y, diverged, slack, steps); a run
    on which some vertical tension reaches zero (the rope would lie on the bottom) is
    ``slack`` (and ``diverged``).
    """
    n = len(m)
    P = coupling(n, mode)
    dh = np.asarray(coef.dh, float)
    q = np.zeros(n) if sqrt_rate is None else np.asarray(sqrt_rate, float)
    lagged = q > 0
    dy = np.zeros(n)
    u = np.zeros(n)
    sl = dh.copy()
    keys = ("dy", "s", "T", "V", "H", "c", "p", "G", "H0", "V0", "HA", "VA", "v")
    peaks = {}

    def free_y(D):
        return np.cumsum(D[::-1])[::-1]

    def quantities(f, uu):
        return dict(dy=f["dy"], s=f["s"], T=f["T"], V=f["V"], H=f["H"], c=f["cos"] ** 2,
                    p=f["sin"] * f["cos"], G=f["W"] + f["Qx"], H0=np.atleast_1d(f["H0"]),
                    V0=np.atleast_1d(f["V0"]), HA=np.atleast_1d(f["HA"]),
                    VA=np.atleast_1d(f["VA"]), v=uu)

    def upd(qq):
        for k in keys:
            a = np.abs(np.asarray(qq[k], float))
            peaks[k] = a if k not in peaks else np.maximum(peaks[k], a)

    def rhs(D, uu, ss):
        f, F = forces_lagged_s(coef, t1, np.concatenate([free_y(D), [0.0]]), ss, lagged)
        if record and np.all(np.isfinite(F)):
            upd(quantities(f, uu))      # every RK stage: the overload lamps see them all
        ds = np.where(lagged, q * (dh ** 2 + D ** 2 - ss ** 2), 0.0)
        return P @ uu, F / m - gamma * uu, ds

    def out(**kw):
        return dict(dict(t=t, peaks=peaks, settle=None, y=free_y(dy), diverged=False,
                         slack=False, steps=steps), **kw)

    t = 0.0
    steps = 0
    f0, _ = forces_lagged_s(coef, t1, np.zeros(n + 1), sl, lagged)
    upd(quantities(f0, u))
    settle = None
    if ref is not None:
        dref = ref[:-1] - ref[1:]
        s_ref = np.hypot(dh, dref)
    with np.errstate(all="ignore"):
        while t < t_max - 1e-12:
            a1 = rhs(dy, u, sl)
            a2 = rhs(dy + h / 2 * a1[0], u + h / 2 * a1[1], sl + h / 2 * a1[2])
            a3 = rhs(dy + h / 2 * a2[0], u + h / 2 * a2[1], sl + h / 2 * a2[2])
            a4 = rhs(dy + h * a3[0], u + h * a3[1], sl + h * a3[2])
            dy = dy + h / 6 * (a1[0] + 2 * a2[0] + 2 * a3[0] + a4[0])
            u = u + h / 6 * (a1[1] + 2 * a2[1] + 2 * a3[1] + a4[1])
            sl = sl + h / 6 * (a1[2] + 2 * a2[2] + 2 * a3[2] + a4[2])
            t += h
            steps += 1
            if not (np.all(np.isfinite(dy)) and np.all(np.isfinite(u))
                    and np.all(np.isfinite(sl))):
                return out(diverged=True)
            f, _ = forces_lagged_s(coef, t1, np.concatenate([free_y(dy), [0.0]]), sl, lagged)
            if np.min(f["V"]) <= 0.0 or not np.all(np.isfinite(f["V"])):
                return out(diverged=True, slack=True)
            if record:
                upd(quantities(f, u))
            if ref is not None and stop_rel is not None:
                if np.max(np.abs(dy - dref)) < stop_rel * np.max(np.abs(dref)):
                    break
            if ref is not None and scales is not None:
                ady, av, as_ = scales
                dD = np.abs(dy - dref) * ady
                dv = np.abs(u) * av
                dS = np.where(lagged, np.abs(sl - s_ref) * as_, 0.0)
                if max(dD.max(), dv.max(), dS.max()) < tol_volts:
                    settle = t if settle is None else settle
                    if not record or t > 1.3 * settle + 10 * h:
                        break
                else:
                    settle = None
    return out(settle=settle)


def forces_lagged_s(coef, t1, y, s_state, lagged):
    """:func:`statics.forces` with the segment lengths of the ``lagged`` segments taken from
    ``s_state`` (the machine's square-root integrators) instead of the geometry; everything
    else (angles, drag, the tension chain) as in the statics. Returns (forces, residual)."""
    f = st.forces(y, coef, t1)
    if s_state is None or not np.any(lagged):
        return f, f["residual"]
    s = np.where(lagged, s_state, f["s"])
    zero = np.zeros(1)
    ws = np.asarray(coef.w, float) * s
    W = 0.5 * (np.concatenate([zero, ws]) + np.concatenate([ws, zero])) + coef.w_obj
    V1 = t1 * f["cos"][:1]
    drop = np.cumsum((W + f["Qx"])[1:-1])
    V = np.concatenate([V1, V1 - drop])
    H = V * f["tan"]
    Qy = f["Qy"]
    inner = H[:-1] - H[1:] + Qy[1:-1]
    top = -H[:1] + Qy[:1] + float(coef.d_b)
    res = np.concatenate([top, inner])
    g = dict(f)
    g.update(s=s, W=W, V=V, H=H, T=np.hypot(H, V), residual=res,
             H0=H[0] - Qy[0], V0=V[0] + f["Qx"][0] + W[0],
             HA=H[-1] + Qy[-1], VA=V[-1] - W[-1] - f["Qx"][-1])
    return g, res


#: Candidate time scalings tried on the digital run, in order: (mass basis, damping ratio,
#: step x sqrt(lambda_max)). Basis "eq": masses proportional to the stiffness at the
#: equilibrium estimate; "max": to the larger of that and the stiffness of the vertical rope
#: the run starts from (slack ropes are much stiffer at the start).
CANDIDATES = {
    "cascade": (("eq", 1.0, 1.5), ("eq", 0.8, 1.5), ("max", 0.8, 1.5), ("max", 1.0, 1.0),
                ("max", 1.3, 0.7), ("max", 2.0, 0.5)),
    "node": (("eq", 1.0, 1.8), ("eq", 2.0, 1.8), ("eq", 4.0, 1.8), ("max", 4.0, 1.0)),
}
#: Longest digital run tried (RK4 steps): a time scaling needing more is rejected.
MAX_STEPS = 3000


def design(case, consts, *, relax_mode=DEFAULT_RELAX, **kw):
    """Scale and time-scale the circuit for one case (see :func:`_design`). The default node
    relaxation (eq 1) is used wherever it can be scaled onto the machine; where it cannot
    (a coefficient beyond gain 10 x pot 1, an expected overload, no settling) the cascade
    relaxation, which reaches the same equilibrium, is patched instead and
    ``Design.relax_fallback`` says why."""
    if relax_mode != "node":
        return _design(case, consts, relax_mode=relax_mode, **kw)
    try:
        dsg = _design(case, consts, relax_mode="node", **kw)
        if not dsg.notes:
            return dsg
        why = "; ".join(dsg.notes)
    except Phase1Error as exc:
        if "no static equilibrium" in str(exc):
            raise
        why, dsg = str(exc), None
    try:
        alt = _design(case, consts, relax_mode="cascade", **kw)
    except Phase1Error:
        if dsg is None:
            raise
        return dsg
    if alt.notes and dsg is not None:
        return dsg
    alt.relax_fallback = f"node relaxation not realisable ({why}): cascade patched"
    return alt


def _design(case, consts, *, segments=None, coef=None, t1=None, pot_digits=POT_DIGITS,
            omega_max=None, passes=4, relax_mode=DEFAULT_RELAX):
    """Scale and time-scale the circuit for one case; returns a :class:`Design`.

    ``coef``/``t1`` override the case's coefficients (the 4-segment construction passes its
    own). ``pot_digits=None`` leaves pot settings unrounded (an ideal dial). ``relax_mode``:
    ``node`` (default, eq 1) or ``cascade`` (see :func:`coupling` and docs/phase1.md). The time
    scaling is chosen among :data:`CANDIDATES` by the digital run (fewest steps that settle
    without the rope going slack); for the chosen one the scaling is repeated (at most
    ``passes`` times) until the digital run with the machine's own masses, damping and step
    keeps every amplifier inside the reference."""
    nseg = int(segments or case.segments or 10)
    if coef is None:
        coef = ten_segment_coefficients(case, consts)
    t1 = float(case.t1_lb if t1 is None else t1)
    if coef.nseg != nseg:
        raise Phase1Error(f"coefficients have {coef.nseg} segments, the circuit {nseg}")
    P = coupling(nseg, relax_mode)
    try:
        est = st.solve(coef, t1)
    except st.StaticsError as exc:
        raise Phase1Error(f"no static equilibrium for this case ({exc}); the machine would "
                          f"run the rope onto the bottom") from None
    f = est.forces
    if np.any(f["V"] <= 0) or np.any(~np.isfinite(est.y)):
        raise Phase1Error("the estimate has a slack segment (vertical tension <= 0)")
    Jeq = jacobian_dy(coef, t1, f["dy"]) @ P
    J0 = jacobian_dy(coef, t1, np.zeros(nseg)) @ P     # the vertical rope the run starts at
    deq, d0 = -np.diag(Jeq), -np.diag(J0)
    if np.any(deq <= 0):
        raise Phase1Error("the equilibrium estimate is not stable node by node (dF/dy >= 0)")
    eq = _equilibrium_magnitudes(f)
    best, why = None, []
    for basis, zeta, hf in CANDIDATES[relax_mode]:
        d = deq if basis == "eq" else np.maximum(deq, np.where(d0 > 0, d0, deq))
        try:
            lmin, lmax = _spectrum(Jeq, d)
        except Phase1Error as exc:
            why.append(str(exc))
            continue
        # digital run of the transient at omega0 = 1 (m = d): peaks of every variable
        h1 = hf / math.sqrt(lmax)
        sim = relax(coef, t1, d, _gamma(relax_mode, zeta, lmin, lmax), h1,
                    t_max=min(200.0 / math.sqrt(lmin), MAX_STEPS * h1), mode=relax_mode,
                    record=True, ref=est.y, stop_rel=1e-3)
        if sim["diverged"]:
            why.append(f"{basis}/{zeta}/{hf}: " + ("slack" if sim["slack"] else "diverged"))
            continue
        peaks = {k: np.maximum(sim["peaks"][k], eq[k]) for k in eq}
        vhat = np.asarray(sim["peaks"]["v"], float)
        dsg = None
        try:
            for _ in range(passes):
                dsg = _design_pass(case, coef, t1, est, Jeq, d, zeta, hf, relax_mode, peaks,
                                   vhat, pot_digits, omega_max, basis)
                over = {k: v for k, v in expected_volts(dsg).items() if v > V_REF / 1.02}
                if not over:
                    break
                pk2 = dsg.sim_peaks
                peaks = {k: np.maximum(peaks[k], pk2[k]) for k in peaks}
                vhat = np.maximum(vhat, np.asarray(pk2["v"], float) / dsg.omega0)
            else:
                dsg.notes.append("expected overloads: " + ", ".join(
                    f"{k} {v:.1f} V" for k, v in sorted(over.items())))
        except Phase1Error as exc:
            why.append(f"{basis}/{zeta}/{hf}: {exc}")
            continue
        steps = dsg.duration / dsg.step
        if best is None or (not dsg.notes and (best.notes or steps < best.duration / best.step)):
            best = dsg
        if not best.notes:
            break       # the candidates are in order of speed: the first clean one is taken
    if best is None:
        raise Phase1Error("no time scaling relaxes this case to its equilibrium from the "
                          "vertical rope (" + "; ".join(why[-3:]) + ")")
    best.pot_digits = pot_digits
    best.pots = pot_table(best, pot_digits)
    return best


def _gamma(mode, zeta, lmin, lmax):
    """Rate damping K_R/m: node relaxation (a wide spectrum) damps its slowest mode with
    ratio zeta; the cascade (every stage near omega0) damps its stiffest stage with zeta, so
    that a stage whose mass was sized for the stiffer vertical rope is overdamped, not under."""
    return 2.0 * zeta * math.sqrt(lmin if mode == "node" else lmax)


def _spectrum(J, m):
    """(lambda_min, largest |lambda|) of the stiffness matrix ``-M^-1 J P`` (``J`` = J_dy P)
    at the equilibrium: the slowest mode sets the damping, the fastest the step."""
    lam = -np.linalg.eigvals(np.diag(1.0 / m) @ J)
    if np.any(lam.real <= 0):
        raise Phase1Error("the relaxation would not converge (an unstable node mode)")
    return float(np.min(lam.real)), float(np.max(np.abs(lam)))


def _equilibrium_magnitudes(f):
    return {k: np.abs(np.asarray(v, float)) for k, v in dict(
        dy=f["dy"], s=f["s"], T=f["T"], V=f["V"], H=f["H"], c=f["cos"] ** 2,
        p=f["sin"] * f["cos"], G=f["W"] + f["Qx"], H0=np.atleast_1d(f["H0"]),
        V0=np.atleast_1d(f["V0"]), HA=np.atleast_1d(f["HA"]),
        VA=np.atleast_1d(f["VA"])).items()}


def _design_pass(case, coef, t1, est, J, d, zeta, hf, mode, peaks, vhat, pot_digits,
                 omega_max, basis="eq"):
    """One scaling pass from the given peak magnitudes (problem units; velocities per unit
    omega0) and masses proportional to ``d``. Returns a Design (without the pot table) with
    ``sim_peaks`` of its own digital run."""
    f = est.forces
    N = coef.nseg
    dh = np.asarray(coef.dh, float)
    kinds = _kinds(N)
    U, L, w, wobj = (np.asarray(a, float) for a in (coef.U, coef.L, coef.w, coef.w_obj))
    # -- static scales ------------------------------------------------------------------------
    Tmax = max(float(peaks["T"].max()), float(peaks["V"].max()), float(peaks["V0"].max()), t1)
    FS_T = nice_ceil(SIGNAL_MARGIN * Tmax, SERIES_FINE)
    aV = V_REF / FS_T
    tan_pk = peaks["dy"] / dh
    s_pk = peaks["s"]
    segs = []
    for i in range(N):
        n = i + 1
        if kinds[i] == "resolver":
            # inverse resolver: r = kt / cos theta <= 100 V; x input kt from a pot (<= 100 V)
            sec = s_pk[i] / dh[i]
            kt = min(nice_floor(V_REF / (SIGNAL_MARGIN * max(sec, 1.0)), SERIES_FINE), V_REF)
            seg = Segment(n, "resolver", dh[i], kt, 0.0, 100.0, -100.0, -kt / dh[i], aV)
        else:
            kt = V_REF / nice_ceil(SIGNAL_MARGIN * max(tan_pk[i], 1e-4))
            as_ = V_REF / nice_ceil(SIGNAL_MARGIN * s_pk[i])
            # cup 1 gets V_n through an amplifier of gain 1 or 10 (exact input resistors):
            # 10 where V_n is small (the slack bottom of a rope), so that H_n = D_n (vg V_n) /
            # 100 is read to more than two digits
            vg = 10 if SIGNAL_MARGIN * float(peaks["V"][i]) * aV * 10.0 <= V_REF else 1
            # H = D (vg V) / 100 must stay inside the reference too
            if SIGNAL_MARGIN * float(peaks["H"][i]) * kt * aV * vg / 100.0 > V_REF:
                kt = V_REF / nice_ceil(SIGNAL_MARGIN * float(peaks["H"][i]) * aV * vg)
            seg = Segment(n, "servo", dh[i], kt, as_, 50.0, -kt / 2.0, -as_,
                          kt * aV * vg / 100.0, vg)
        segs.append(seg)
    # buoy and anchor horizontal components: their own scales, but no input gain above 10
    FS_H0 = nice_ceil(max(SIGNAL_MARGIN * float(peaks["H0"].max()),
                          V_REF / segs[0].sH / 10.0,
                          V_REF * U[0] / segs[0].cC / 10.0), SERIES_FINE)
    FS_HA = nice_ceil(max(SIGNAL_MARGIN * float(peaks["HA"].max()),
                          V_REF / segs[-1].sH / 10.0,
                          V_REF * L[-1] / segs[-1].cC / 10.0), SERIES_FINE)
    aVA = aV * (10 if SIGNAL_MARGIN * float(peaks["VA"].max()) * aV * 10.0 <= V_REF else 1)
    aG = []
    for i in range(N + 1):
        # load scale: aG = aV r, r from 1-2-5, G_max aG <= 100 / margin, and no input of the
        # load summer above gain 10 x pot 1.0
        coeffs = []
        if i >= 1:
            coeffs += [0.5 * w[i - 1] / abs(segs[i - 1].sS), L[i - 1] / abs(segs[i - 1].sP)]
        if i < N:
            coeffs += [0.5 * w[i] / abs(segs[i].sS), U[i] / abs(segs[i].sP)]
        if 1 <= i < N:
            coeffs.append(wobj[i] / V_REF)
        cmax = max(coeffs + [1e-30])
        r = min(V_REF / (SIGNAL_MARGIN * max(float(peaks["G"][i]), 1e-6) * aV),
                10.0 / (cmax * aV))
        r = nice_floor(max(r, 1.0), SERIES_RATIO)
        aG.append(aV * r)
    # -- time scale ---------------------------------------------------------------------------
    vhat = np.maximum(vhat, 1e-9 * max(1.0, float(np.abs(est.y).max())))
    k_ts = 1.0

    def fed(j):
        """Segments whose dy integrator node j's velocity integrator drives (0-based)."""
        return [i for i in ((j - 1, j) if mode == "node" else (j,)) if 0 <= i < N]

    def node_scales(om):
        """Velocity scales for omega0 = om, or None if some node has no admissible scale:
        av_n <= 100 / (margin om vhat_n) (no overload), av_n <= TARGET d_n sH / om^2 (H
        coefficient B/sH <= TARGET) and av_n >= kt/(TARGET dh k) (the dy integrators)."""
        av = []
        for j in range(N):
            adj = [segs[i] for i in (j - 1, j) if 0 <= i < N]
            sH_min = min(sg.sH for sg in adj)
            upper = min(V_REF / (VELOCITY_MARGIN * om * vhat[j]),
                        COEFF_TARGET * d[j] * sH_min * k_ts / om ** 2)
            lower = max(segs[i].kt / (COEFF_TARGET * segs[i].dh * k_ts) for i in fed(j))
            a = nice_floor(upper, SERIES_125)
            if a < lower:
                return None
            av.append(a)
        return np.array(av)

    grid = sorted({_clean(m_ * 10.0 ** e) for e in range(-3, 3) for m_ in SERIES_FINE})
    cap = omega_max
    for _ in range(8):
        omega0 = None
        for om in grid:
            if cap is not None and om > cap * (1 + 1e-9):
                break
            if node_scales(om) is not None:
                omega0 = om
        if omega0 is None:
            raise Phase1Error("no time scale fits every node (velocity, force and dy "
                              "coefficients)")
        av = node_scales(omega0)
        Bt = av * omega0 ** 2 / (d * k_ts)
        nodes = []
        for j in range(N):
            adj = [segs[i] for i in (j - 1, j) if 0 <= i < N]
            sH_min = min(s.sH for s in adj)
            B = _exact_B(Bt[j] / sH_min, sH_min, [s.sH for s in adj], pot_digits)
            nodes.append(Node(j, float(av[j]), B, av[j] / (B * k_ts), aG[j]))
        nodes.append(Node(N, 0.0, 0.0, float("inf"), aG[N]))
        m = np.array([nd.m for nd in nodes[:N]])
        lmin, lmax = _spectrum(J, m)
        gam = _gamma(mode, zeta, lmin, lmax)
        if gam / k_ts <= 9.5:
            break
        cap = omega0 * 0.9 * 9.5 / (gam / k_ts)      # the damping pot: slow the machine down
    g_, p_ = gain_and_setting(gam / k_ts, "damping")  # the dial
    gamma = _effective(g_, p_) * k_ts
    step = nice_floor(hf / math.sqrt(lmax), SERIES_FINE)
    ady = np.array([s.ady for s in segs])
    as_arr = np.array([s.as_ for s in segs])
    sim2 = None
    for _ in range(4):
        # square-root integrators (servo segments): rate 2 k r S / 100 about 1.1 x the fastest
        # node mode, and h x rate <= 2 at the largest S (RK4 is stable up to 2.78 on the
        # negative real axis)
        sqrt_rate = {}
        q = np.zeros(N)
        for sg in segs:
            if sg.kind != "servo":
                continue
            S_pk = sg.as_ * float(s_pk[sg.n - 1])
            S_eq = sg.as_ * float(f["s"][sg.n - 1])
            r = min(1.1 * math.sqrt(lmax) * V_REF / (2 * k_ts * S_eq),
                    2.0 * V_REF / (2 * k_ts * step * S_pk), 10.0)
            r = nice_floor(r, SERIES_FINE)
            sqrt_rate[sg.n] = r
            q[sg.n - 1] = k_ts * r * sg.as_ / V_REF
        # the digital run with the machine's own masses, damping and step
        sim2 = relax(coef, t1, m, gamma, step,
                     t_max=min(300.0 / math.sqrt(lmin), MAX_STEPS * step), mode=mode,
                     ref=est.y, tol_volts=SETTLE_TOL * V_REF, scales=(ady, av, as_arr),
                     record=True, sqrt_rate=q)
        if not sim2["diverged"] and sim2["settle"] is not None:
            break
        if sim2["slack"]:
            break
        step = nice_floor(0.7 * step, SERIES_FINE)      # unstable far from the estimate
    if sim2["diverged"] or sim2["settle"] is None:
        raise Phase1Error("the digital estimate of the relaxation does not settle"
                          + (" (the rope goes slack)" if sim2["slack"] else ""))
    settle = float(sim2["settle"])
    rec = step * max(1, int(round(1.0 / step))) if step < 1.0 else step
    duration = rec * math.ceil(1.25 * settle / rec + 4)
    pk2 = {k: np.asarray(v_, float) for k, v_ in sim2["peaks"].items()}
    return Design(case=case, coef=coef, t1=t1, nseg=N, estimate=est, aV=aV, aVA=aVA,
                  aH0=V_REF / FS_H0, aHA=V_REF / FS_HA, segments=segs, nodes=nodes,
                  gamma=gamma, omega0=omega0, time_scale=k_ts, step=step, duration=duration,
                  record_interval=rec, settle_time=settle, lam=(lmin, lmax),
                  sqrt_rate=sqrt_rate, peaks={k: v_.tolist() for k, v_ in pk2.items()},
                  sim_peaks=pk2, relax=mode, zeta=zeta, step_factor=hf, mass_basis=basis)


def expected_volts(dsg, peaks=None):
    """Largest |V| each amplifier is expected to reach (equilibrium or the digital run of the
    transient), by signal name: the scaling check."""
    pk = dsg.sim_peaks if peaks is None else peaks
    eq = _equilibrium_magnitudes(dsg.estimate.forces)
    P = {k: np.maximum(np.asarray(pk[k], float), eq[k]) for k in eq}
    out = {}
    N = dsg.N
    for i, s in enumerate(dsg.segments):
        n = i + 1
        out[f"I{10 + n:02d}"] = P["dy"][i] * s.ady
        out[f"V{n}"] = P["V"][i] * dsg.aV
        if s.kind == "resolver":
            out[f"SR{n}.r"] = P["s"][i] * s.ady
            out[f"A{10 * n + 3:03d}"] = P["T"][i] * dsg.aV
            out[f"SR{n}.c1_sin"] = P["H"][i] * dsg.aV
        else:
            out[f"I{20 + n:02d}"] = P["s"][i] * s.as_
            out[f"SM{n}.out1"] = P["H"][i] * s.sH
            out[f"A{10 * n + 5:03d}"] = P["p"][i] * abs(s.sP)
    for j, nd in enumerate(dsg.nodes):
        out[f"A{10 * j + 9:03d}"] = P["G"][j] * nd.aG
        if j < N:
            out[f"I{j + 1:02d}"] = np.asarray(pk["v"], float)[j] * nd.av
    out["A008"] = float(P["H0"].max()) * dsg.aH0
    out["A007"] = float(P["V0"].max()) * dsg.aV
    out[f"A{10 * N + 8:03d}"] = float(P["HA"].max()) * dsg.aHA
    out[f"A{10 * N + 1:03d}"] = float(P["VA"].max()) * dsg.aVA
    for i, s in enumerate(dsg.segments):
        if s.kind == "servo":
            out[f"A{140 + s.n:03d}"] = P["V"][i] * dsg.aV * s.vg
    return {k: float(v) for k, v in out.items()}


def _exact_B(target, sH_primary, sHs, digits):
    """B near ``target * sH_primary`` (within the fine series) with every H coefficient B/sH
    exactly representable on the dial (the force balance of a node is decided by them)."""
    best = None
    e = math.floor(math.log10(target))
    cands = sorted({_clean(m_ * 10.0 ** k) for k in (e - 1, e, e + 1) for m_ in SERIES_FINE})
    cands = [c for c in cands if c <= 10.0 * (1 + 1e-12)]
    cands.sort(key=lambda c: abs(math.log(c / target)))
    for c in cands:
        B = c * sH_primary
        ok = True
        for sh in sHs:
            k = B / sh
            if k > 10 * (1 + 1e-9):
                ok = False
                break
            g, _ = gain_and_setting(k, "H")
            if digits is not None and not is_exact(k / g, digits):
                ok = False
                break
        if ok:
            return B
        if best is None:
            best = B
    return best


# ==============================================================================================
# Pot settings
# ==============================================================================================

def _pid(n, k):
    return f"P{100 * n + k:04d}"


def _aid(n, k):
    return f"A{10 * n + k:03d}"


def pot_table(dsg, digits=POT_DIGITS):
    """Every pot: name -> dict(k = wanted gain x setting, gain, setting, what, exact)."""
    N = dsg.N
    coef = dsg.coef
    U, L, w, wobj = (np.asarray(a, float) for a in (coef.U, coef.L, coef.w, coef.w_obj))
    pots = {}

    def put(name, k, what, gain_free=True):
        if digits is None:
            g = 10 if k > 1.0 + 1e-12 else 1
            setting = k / g
        else:
            g, setting = gain_and_setting(k, f"{name} ({what})", digits)
        if not gain_free and g != 1:
            raise Phase1Error(f"{name} ({what}): setting {k:.4g} > 1 on an input without gain")
        if setting > 1.0:
            raise Phase1Error(f"{name} ({what}): setting {setting} > 1")
        pots[name] = dict(k=float(k), gain=int(g), setting=float(setting), what=what,
                          exact=bool(abs(g * setting - k) <= 1e-9 * max(k, 1e-30)))

    seg = dsg.seg
    for nd in dsg.nodes[:N]:
        n = nd.n
        B = nd.B
        if n >= 1:
            put(_pid(n, 1), B / seg(n).sH, f"H{n} into node {n}")
            put(_pid(n, 3), B * L[n - 1] / seg(n).cC, f"L{n} c{n} into node {n}")
        put(_pid(n, 2), B / seg(n + 1).sH, f"-H{n + 1} into node {n}")
        put(_pid(n, 4), B * U[n] / seg(n + 1).cC, f"U{n + 1} c{n + 1} into node {n}")
        put(_pid(n, 5), dsg.gamma / dsg.time_scale, f"rate damping K_R/m of node {n}")
        if n == 0:
            put(_pid(0, 15), B * float(coef.d_b) / V_REF, "buoy drag D_B into node 0")
    for n in range(1, N + 1):
        s = seg(n)
        put(_pid(n, 6), s.kt / (s.dh * dsg.time_scale * dsg.nodes[n - 1].av),
            f"-v{n - 1} into dy{n}")
        if n < N and dsg.relax == "node":
            put(_pid(n, 7), s.kt / (s.dh * dsg.time_scale * dsg.nodes[n].av), f"v{n} into dy{n}")
    # load summers G_n = w_n s_n/2 + w_(n+1) s_(n+1)/2 + W_obj,n + L_n p_n + U_(n+1) p_(n+1)
    for n in range(0, N + 1):
        aG = dsg.nodes[n].aG
        if n >= 1:
            put(_pid(n, 8), aG * 0.5 * w[n - 1] / abs(seg(n).sS), f"w s{n}/2 into G{n}")
            put(_pid(n, 11), aG * L[n - 1] / abs(seg(n).sP), f"L{n} p{n} into G{n}")
        if n < N:
            put(_pid(n, 9), aG * 0.5 * w[n] / abs(seg(n + 1).sS), f"w s{n + 1}/2 into G{n}")
            put(_pid(n, 12), aG * U[n] / abs(seg(n + 1).sP), f"U{n + 1} p{n + 1} into G{n}")
        if 1 <= n < N:
            put(_pid(n, 10), aG * wobj[n] / V_REF, f"meter weight at node {n}")
        put(_pid(n, 13), (dsg.aV if n < N else dsg.aVA) / aG,
            "G0 into T0 cos" if n == 0 else (f"G{n} into V{n + 1}" if n < N else "G into V_A"))
    # top: T1, x pot of SR1, buoy summers
    put(_pid(1, 21), dsg.aV * dsg.t1 / V_REF, "T1 on cup 1 of SR1", gain_free=False)
    put(_pid(0, 16), dsg.aH0 / seg(1).sH, "-H1 into T0 sin")
    put(_pid(0, 17), dsg.aH0 * U[0] / seg(1).cC, "U1 c1 into T0 sin")
    for n in range(1, N + 1):
        s = seg(n)
        if s.kind == "resolver":
            put(_pid(n, 20), s.kt / V_REF, f"dh{n} on x of SR{n}", gain_free=False)
        else:
            # c loop on A(10n+3): a C + g b out4 - 100 r = 0, C = 50 c, out4 = kt^2 c t^2 / 200
            # -> 50 a c (1 + (g b kt^2 / (1e4 a)) t^2) = 100 r:  r = a / 2, g b = 1e4 a / kt^2
            a = min(1.0, 10.0 * s.kt ** 2 / 1e4)
            a = nice_floor(a, SERIES_125) if a < 1.0 else 1.0
            put(_pid(n, 21), a, f"own feedback of the cos^2 loop {n}", gain_free=False)
            put(_pid(n, 22), 1e4 * a / s.kt ** 2, f"c t^2 into the cos^2 loop {n}")
            put(_pid(n, 23), a / 2.0, f"reference into the cos^2 loop {n}", gain_free=False)
            # square root by steepest descent: d(-S)/dt = -k (r SQ + 100 g24 p24 + g25 p25 out2)
            # with SQ = -S^2/100, out2 = D^2/100: S -> as dh sqrt(1 + t^2) at the rate
            # 2 k r S / 100 (r = the squarer input coefficient)
            r = dsg.sqrt_rate[n]
            put(_pid(n, 27), r, f"s{n}^2 into the square root")
            put(_pid(n, 24), r * (s.as_ * s.dh / V_REF) ** 2, f"dh{n}^2 into the square root")
            put(_pid(n, 25), r * (s.as_ * s.dh / s.kt) ** 2, f"t{n}^2 into the square root")
    put(_pid(N, 1), dsg.aHA / seg(N).sH, f"H{N} into T_A sin")
    put(_pid(N, 3), dsg.aHA * L[N - 1] / seg(N).cC, f"L{N} c{N} into T_A sin")
    return pots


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
class Table:
    """The reduced table (the report's "Cable configurations and tensions" page)."""

    node: list
    x: np.ndarray
    y: np.ndarray
    length: np.ndarray
    tension: np.ndarray
    theta_deg: np.ndarray
    t_anchor: float
    theta_anchor_deg: float
    readings: dict = field(default_factory=dict)   # (row, column) -> value

    def rows(self):
        out = [dict(node=int(n), x=float(a), y=float(b), length=float(c), tension=float(d),
                    theta_deg=float(e))
               for n, a, b, c, d, e in zip(self.node, self.x, self.y, self.length,
                                           self.tension, self.theta_deg)]
        out.append(dict(node="anchor", tension=float(self.t_anchor),
                        theta_deg=float(self.theta_anchor_deg)))
        return out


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

def write_outputs(run, folder, *, page=None):
    """``--out DIR``: the patch used, the typewriter print-out, the table (text and CSV) and a
    plot of the rope shape; each file written whole (temporary file + os.replace)."""
    from ..recorders import atomic_write
    folder = Path(folder)
    N = run.design.N
    written = []
    files = {f"static_{N}seg.yaml": run.patch_text, "printout.txt": run.printout,
             "table.txt": format_table(run.design.case, run.table, t1=run.design.t1),
             "table.csv": table_csv(run.table)}
    if getattr(run, "shape_run", None) is not None:
        sr = run.shape_run
        files["static_10seg_shape.yaml"] = sr.patch_text
        files["printout_10seg_shape.txt"] = sr.printout
    for name, text in files.items():
        with atomic_write(folder / name) as fh:
            fh.write(text)
        written.append(folder / name)
    written.append(plot_shape(run, folder / "shape.png", page=page))
    return written


def plot_shape(run, path, *, page=None):
    """The rope shape (offset against depth, depth downward) from the reduced print-out."""
    import matplotlib
    matplotlib.use("Agg", force=False)
    from matplotlib.figure import Figure
    from ..recorders import save_figure
    t = run.table
    case = run.design.case
    fig = Figure(figsize=(6.5, 8.0))
    ax = fig.add_subplot(1, 1, 1)
    ax.plot(t.y, t.x, "o-", color="k", lw=1.2, ms=4, label=f"machine, {run.design.N} segments")
    sr = getattr(run, "shape_run", None)
    if sr is not None:
        ax.plot(sr.table.y, sr.table.x, ".--", color="0.5", lw=0.8,
                label="machine, 10 segments (the shape divided)")
    if page is not None:
        ys = [r["y"] for r in page["rows"]]
        xs = [r["x"] for r in page["rows"]]
        ax.plot(ys, xs, "x", color="tab:red", ms=7, label=f"printed, page {page['page']}")
    ax.invert_yaxis()
    ax.set_xlabel("horizontal offset from the point above the anchor, y (ft)")
    ax.set_ylabel("depth, x (ft)")
    ax.set_title(f"{case.material} {case.diameter_in:g} in, profile {case.profile}, "
                 f"{int(case.depth_ft)} ft, T1 {run.design.t1:.0f} lb", fontsize=10)
    ax.grid(True, lw=0.3)
    ax.legend(fontsize=8, loc="lower right")
    ax.set_xlim(left=min(0.0, float(np.min(t.y))) - 0.02 * max(1.0, float(np.max(t.y))))
    return save_figure(fig, path)


# -- the static study: every transcribed reference page on the machine ---------------------------

def transcribed_pages(path=None):
    """The reference pages of ``static_pages.csv`` (the report's pages 3-67 we have)."""
    from .rest_state import data_dir
    p = Path(path) if path else data_dir() / "static_pages.csv"
    with open(p, newline="") as fh:
        return sorted({int(r["page"]) for r in csv.DictReader(fh)})


class StaticStudyCase:
    """``sweep.run_cases`` case function: one reference page on the machine; writes its
    patch, print-out, table and shape into ``OUT/page_<N>/`` and returns the summary
    columns (the machine's buoy offset beside the printed one, the largest difference of y in
    percent of the page's largest offset)."""

    fieldnames = ("relax", "converged", "seconds", "overloads", "y0_machine_ft",
                  "y0_printed_ft", "y_max_err_pct", "anchor_tension_lb", "anchor_theta_deg")

    def __init__(self, out_dir, relax_mode=DEFAULT_RELAX):
        self.out_dir = str(out_dir)
        self.relax_mode = relax_mode

    def __call__(self, p):
        pg = load_page(int(p["page"]))
        run = run_case(page_case(pg, int(p["segments"])), relax_mode=self.relax_mode)
        write_outputs(run, Path(self.out_dir) / f"page_{int(p['page'])}", page=pg)
        t = run.table
        printed = np.array([r["y"] for r in pg["rows"]], float)
        ymax = np.nanmax(np.abs(printed)) if np.any(np.isfinite(printed)) else float("nan")
        got = np.interp([r["x"] for r in pg["rows"]], t.x, t.y)
        err = np.nanmax(np.abs(got - printed)) / ymax * 100.0 if ymax else float("nan")
        return {"relax": run.design.relax, "converged": run.converged,
                "seconds": round(run.seconds, 2), "overloads": len(run.overloads),
                "y0_machine_ft": round(float(t.y[0]), 1), "y0_printed_ft": printed[0],
                "y_max_err_pct": round(float(err), 3),
                "anchor_tension_lb": round(float(t.t_anchor), 1),
                "anchor_theta_deg": round(float(t.theta_anchor_deg), 2)}


def run_static_study(out_dir, jobs=1, segments=10, relax_mode=DEFAULT_RELAX, progress=True,
                     pages=None):
    """Every transcribed page on the machine: ``OUT/results.csv`` (resumable) and a folder per
    page."""
    from ..sweep import run_cases
    cases = [{"page": pg, "segments": segments} for pg in (pages or transcribed_pages())]
    return run_cases(cases, StaticStudyCase(out_dir, relax_mode), out_dir, jobs=jobs,
                     progress=progress, label="mooring study --phase static",
                     fingerprint=f"phase1 segments={segments} relax={relax_mode}")
