"""TR65-79 Phase I, the model and its relaxation: the static cases and their pot-level
coefficients, the design (the digital estimate and relaxation transient, scale factors, the
time scale: node masses and rate damping) and the pot settings. ``phase1`` re-exports it."""
from __future__ import annotations

import dataclasses
import math
import os
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from . import statics as st
from ..errors import AnalogsimError
from ..scaling import factors
from .yamltext import clean

#: Where the generated example patches live.
PATCH_DIR = Path(__file__).resolve().parents[2] / "patches" / "mooring"

#: the series of analogsim.scaling.factors: for scales whose ratios must be exact on a 4-digit
#: pot, for full scales with no exactness constraint, and (the preferred series) for ratios of
#: load scale to tension scale (the stage pot is then 1/r, exact).
SERIES_125 = factors.SERIES_EXACT
SERIES_FINE = factors.SERIES_FINE
SERIES_RATIO = factors.SERIES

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
    ``slack`` (and ``diverged``). One run of :func:`relax_many`.
    """
    return relax_many([dict(coef=coef, t1=t1, m=m, gamma=gamma, h=h, t_max=t_max, mode=mode,
                            ref=ref, tol_volts=tol_volts, scales=scales, record=record,
                            sqrt_rate=sqrt_rate, stop_rel=stop_rel)])[0]


_PEAK_KEYS = ("dy", "s", "T", "V", "H", "c", "p", "G", "H0", "V0", "HA", "VA", "v")
_RELAX_DEFAULTS = dict(mode="cascade", ref=None, tol_volts=None, scales=None, record=True,
                       sqrt_rate=None, stop_rel=None)


def relax_many(requests):
    """:func:`relax` for many runs at once (each a dict of its arguments): the runs of one
    segment count and coupling step together as rows of one array (the cases of a study,
    each case's own rope, masses, damping, step and stops), so that numpy's per-call cost is
    paid once a step for all of them. Every row is the arithmetic of its own run, element by
    element, and gives the result its own :func:`relax` would. -> one dict per request."""
    reqs = [dict(_RELAX_DEFAULTS, **r) for r in requests]
    groups = {}
    for i, r in enumerate(reqs):
        groups.setdefault((len(r["m"]), r["mode"]), []).append(i)
    out = [None] * len(reqs)
    for (n, mode), idx in groups.items():
        for i, res in zip(idx, _relax_rows([reqs[i] for i in idx], n, mode)):
            out[i] = res
    return out


def _stack_coef(coefs):
    """The rows' coefficients as one :class:`statics.Coefficients` with a leading axis."""
    def rows(name):
        return np.stack([np.asarray(getattr(c, name), float) for c in coefs])
    sign = np.array([float(c.qx_lower_sign) for c in coefs])
    return st.Coefficients(x=rows("x"), dh=rows("dh"), w=rows("w"), w_obj=rows("w_obj"),
                           U=rows("U"), L=rows("L"), d_b=np.array([float(c.d_b) for c in coefs]),
                           qx_lower_sign=float(sign[0]) if np.all(sign == sign[0])
                           else sign[:, None])


def _relax_rows(reqs, n, mode):
    B = len(reqs)
    P = coupling(n, mode)
    coef = _stack_coef([r["coef"] for r in reqs])
    t1 = np.array([float(r["t1"]) for r in reqs])
    m = np.stack([np.broadcast_to(np.asarray(r["m"], float), (n,)) for r in reqs])
    gamma = np.stack([np.broadcast_to(np.asarray(r["gamma"], float), (n,)) for r in reqs])
    h = np.array([float(r["h"]) for r in reqs])
    hc = h[:, None]
    t_max = np.array([float(r["t_max"]) for r in reqs])
    record = np.array([bool(r["record"]) for r in reqs])
    dh = coef.dh
    q = np.stack([np.zeros(n) if r["sqrt_rate"] is None else
                  np.broadcast_to(np.asarray(r["sqrt_rate"], float), (n,)) for r in reqs])
    lagged = q > 0
    has_ref = np.array([r["ref"] is not None for r in reqs])
    ref = np.stack([np.zeros(n + 1) if r["ref"] is None else np.asarray(r["ref"], float)
                    for r in reqs])
    dref = ref[:, :-1] - ref[:, 1:]
    s_ref = np.hypot(dh, dref)
    stop_rel = np.array([np.nan if r["stop_rel"] is None else float(r["stop_rel"])
                         for r in reqs])
    use_stop = has_ref & ~np.isnan(stop_rel)
    use_settle = has_ref & np.array([r["scales"] is not None for r in reqs])
    scl = [r["scales"] if r["scales"] is not None else (0.0, 0.0, 0.0) for r in reqs]
    ady, av, as_ = (np.stack([np.broadcast_to(np.asarray(sc[k], float), (n,)) for sc in scl])
                    for k in range(3))
    tol = np.array([np.nan if r["tol_volts"] is None else float(r["tol_volts"]) for r in reqs])
    from . import phase1_native  # numba's start-up only where a design runs
    if phase1_native.available():
        sign = np.broadcast_to(np.asarray(coef.qx_lower_sign, float).reshape(-1), (B,))
        return _relax_results(*phase1_native.relax_rows(dict(
            node=mode == "node", dh=dh, w=coef.w, w_obj=coef.w_obj, U=coef.U, L=coef.L,
            d_b=coef.d_b, sign=sign, t1=t1, m=m, gamma=gamma, h=h, t_max=t_max, record=record,
            q=q, dref=dref, s_ref=s_ref, stop_rel=stop_rel, use_stop=use_stop,
            use_settle=use_settle, ady=ady, av=av, as_=as_, tol=tol)), n)
    dy = np.zeros((B, n))
    u = np.zeros((B, n))
    sl = dh.copy()
    zero = np.zeros((B, 1))
    # the peaks of every quantity, side by side in one array (one update a stage)
    peak = [None]

    def free_y(D):
        return np.cumsum(D[..., ::-1], -1)[..., ::-1]

    def upd(f, uu, rows):
        a = np.abs(np.concatenate(
            [f["dy"], f["s"], f["T"], f["V"], f["H"], f["cos"] ** 2, f["sin"] * f["cos"],
             f["W"] + f["Qx"], f["H0"][:, None], f["V0"][:, None], f["HA"][:, None],
             f["VA"][:, None], uu], -1))
        pk = peak[0]
        peak[0] = a if pk is None else np.where(rows[:, None], np.maximum(pk, a), pk)

    def rhs(D, uu, ss, rows):
        f, F = forces_lagged_s(coef, t1, np.concatenate([free_y(D), zero], -1), ss, lagged)
        upd(f, uu, rows & record & np.all(np.isfinite(F), -1))  # every RK stage: the lamps see them
        ds = np.where(lagged, q * (dh ** 2 + D ** 2 - ss ** 2), 0.0)
        return uu @ P.T, F / m - gamma * uu, ds

    t = np.zeros(B)
    steps = np.zeros(B, dtype=int)
    settle = np.full(B, np.nan)
    diverged = np.zeros(B, dtype=bool)
    slack = np.zeros(B, dtype=bool)
    f0, _ = forces_lagged_s(coef, t1, np.zeros((B, n + 1)), sl, lagged)
    upd(f0, u, np.ones(B, dtype=bool))
    live = np.ones(B, dtype=bool)
    with np.errstate(all="ignore"):
        while True:
            live &= t < t_max - 1e-12
            if not live.any():
                break
            a1 = rhs(dy, u, sl, live)
            a2 = rhs(dy + hc / 2 * a1[0], u + hc / 2 * a1[1], sl + hc / 2 * a1[2], live)
            a3 = rhs(dy + hc / 2 * a2[0], u + hc / 2 * a2[1], sl + hc / 2 * a2[2], live)
            a4 = rhs(dy + hc * a3[0], u + hc * a3[1], sl + hc * a3[2], live)
            L = live[:, None]
            dy = np.where(L, dy + hc / 6 * (a1[0] + 2 * a2[0] + 2 * a3[0] + a4[0]), dy)
            u = np.where(L, u + hc / 6 * (a1[1] + 2 * a2[1] + 2 * a3[1] + a4[1]), u)
            sl = np.where(L, sl + hc / 6 * (a1[2] + 2 * a2[2] + 2 * a3[2] + a4[2]), sl)
            t = np.where(live, t + h, t)
            steps += live
            bad = live & ~(np.isfinite(dy).all(-1) & np.isfinite(u).all(-1)
                           & np.isfinite(sl).all(-1))
            diverged |= bad
            settle[bad] = np.nan
            live &= ~bad
            f, _ = forces_lagged_s(coef, t1, np.concatenate([free_y(dy), zero], -1), sl, lagged)
            V = f["V"]
            gone = live & ((np.min(V, -1) <= 0.0) | ~np.isfinite(V).all(-1))
            diverged |= gone
            slack |= gone
            settle[gone] = np.nan
            live &= ~gone
            upd(f, u, live & record)
            err = np.abs(dy - dref)
            live &= ~(use_stop & (np.max(err, -1) < stop_rel * np.max(np.abs(dref), -1)))
            check = live & use_settle
            if check.any():
                worst = np.maximum(np.maximum((err * ady).max(-1), (np.abs(u) * av).max(-1)),
                                   np.where(lagged, np.abs(sl - s_ref) * as_, 0.0).max(-1))
                inside = check & (worst < tol)
                settle = np.where(inside & np.isnan(settle), t, settle)
                settle = np.where(check & ~inside, np.nan, settle)
                live &= ~(inside & (~record | (t > 1.3 * settle + 10 * h)))
    return _relax_results(t, settle, steps, diverged, slack, free_y(dy), peak[0], n)


def _relax_results(t, settle, steps, diverged, slack, y_out, peak, n):
    """One result dict per run from the rows' arrays (peak: the quantities side by side)."""
    cuts = np.cumsum([n] * 7 + [n + 1] + [1] * 4 + [n])[:-1]
    peaks = dict(zip(_PEAK_KEYS, np.split(peak, cuts, axis=-1)))
    return [dict(t=float(t[b]), peaks={k: v[b] for k, v in peaks.items()},
                 settle=None if np.isnan(settle[b]) else float(settle[b]), y=y_out[b],
                 diverged=bool(diverged[b]), slack=bool(slack[b]), steps=int(steps[b]))
            for b in range(len(t))]


def forces_lagged_s(coef, t1, y, s_state, lagged):
    """:func:`statics.forces` with the segment lengths of the ``lagged`` segments taken from
    ``s_state`` (the machine's square-root integrators) instead of the geometry; everything
    else (angles, drag, the tension chain) as in the statics. Returns (forces, residual).
    Vectorised over leading axes as :func:`statics.forces` (a segment not lagged gets the
    very values of the statics)."""
    f = st.forces(y, coef, t1)
    if s_state is None or not np.any(lagged):
        return f, f["residual"]
    s = np.where(lagged, s_state, f["s"])
    zero = np.zeros(s.shape[:-1] + (1,))
    ws = np.asarray(coef.w, float) * s
    W = 0.5 * (np.concatenate([zero, ws], -1) + np.concatenate([ws, zero], -1)) + coef.w_obj
    V1 = np.asarray(t1, float)[..., None] * f["cos"][..., :1]
    drop = np.cumsum((W + f["Qx"])[..., 1:-1], -1)
    V = np.concatenate([V1, V1 - drop], -1)
    H = V * f["tan"]
    Qy = f["Qy"]
    inner = H[..., :-1] - H[..., 1:] + Qy[..., 1:-1]
    top = -H[..., :1] + Qy[..., :1] + np.asarray(coef.d_b, float)[..., None]
    res = np.concatenate([top, inner], -1)
    g = dict(f)
    g.update(s=s, W=W, V=V, H=H, T=np.hypot(H, V), residual=res,
             H0=H[..., 0] - Qy[..., 0], V0=V[..., 0] + f["Qx"][..., 0] + W[..., 0],
             HA=H[..., -1] + Qy[..., -1], VA=V[..., -1] - W[..., -1] - f["Qx"][..., -1])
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
    return _drive(design_steps(case, consts, relax_mode=relax_mode, **kw))


def design_many(cases, consts, **kw):
    """:func:`design` of many cases at once: their digital runs go together through
    :func:`relax_many` (each case's own runs, in its own order, the same designs as one by
    one). -> a Design, or the exception its design raised, per case."""
    return _drive(_together([design_steps(c, consts, **kw) for c in cases]))


def _drive(steps):
    """Run a generator of digital runs (see :func:`design_steps`) -> what it returns."""
    try:
        request = next(steps)
        while True:
            request = steps.send(relax_many(request) if isinstance(request, list)
                                 else relax(**request))
    except StopIteration as stop:
        return stop.value


def _together(gens):
    """Generators of digital runs side by side, as one: yields the list of their pending runs
    and sends each its own results. -> what each returned, or the exception it raised."""
    out = [None] * len(gens)
    pending = {}

    def advance(i, value):
        try:
            pending[i] = gens[i].send(value)
        except StopIteration as stop:
            out[i] = stop.value
        except Exception as exc:  # noqa: BLE001 - that generator's own error, as its result
            out[i] = exc

    for i in range(len(gens)):
        advance(i, None)
    while pending:
        ids = sorted(pending)
        asked = [pending.pop(i) for i in ids]
        runs = iter((yield [r for a in asked for r in (a if isinstance(a, list) else [a])]))
        for i, a in zip(ids, asked):
            advance(i, [next(runs) for _ in a] if isinstance(a, list) else next(runs))
    return out


def design_steps(case, consts, *, relax_mode=DEFAULT_RELAX, **kw):
    """:func:`design` as a generator: it yields each digital run it needs (the arguments of
    :func:`relax`; or a list of them, runs that may go together) and is sent the run's result
    (a list of results), and returns the Design."""
    if relax_mode != "node":
        return (yield from _design(case, consts, relax_mode=relax_mode, **kw))
    try:
        dsg = yield from _design(case, consts, relax_mode="node", **kw)
        if not dsg.notes:
            return dsg
        why = "; ".join(dsg.notes)
    except Phase1Error as exc:
        if "no static equilibrium" in str(exc):
            raise
        why, dsg = str(exc), None
    try:
        alt = yield from _design(case, consts, relax_mode="cascade", **kw)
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
    """Scale and time-scale the circuit for one case; returns a :class:`Design` (a generator
    of its digital runs, see :func:`design_steps`).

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

    def candidate(basis, zeta, hf):
        """One time scaling (a generator of its digital runs) -> (Design or None, why)."""
        d = deq if basis == "eq" else np.maximum(deq, np.where(d0 > 0, d0, deq))
        try:
            lmin, lmax = _spectrum(Jeq, d)
        except Phase1Error as exc:
            return None, str(exc)
        # digital run of the transient at omega0 = 1 (m = d): peaks of every variable
        h1 = hf / math.sqrt(lmax)
        sim = yield dict(coef=coef, t1=t1, m=d, gamma=_gamma(relax_mode, zeta, lmin, lmax),
                         h=h1, t_max=min(200.0 / math.sqrt(lmin), MAX_STEPS * h1),
                         mode=relax_mode, record=True, ref=est.y, stop_rel=1e-3)
        if sim["diverged"]:
            return None, f"{basis}/{zeta}/{hf}: " + ("slack" if sim["slack"] else "diverged")
        peaks = {k: np.maximum(sim["peaks"][k], eq[k]) for k in eq}
        vhat = np.asarray(sim["peaks"]["v"], float)
        dsg = None
        try:
            for _ in range(passes):
                dsg = yield from _design_pass(case, coef, t1, est, Jeq, d, zeta, hf,
                                              relax_mode, peaks, vhat, pot_digits, omega_max,
                                              basis)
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
            return None, f"{basis}/{zeta}/{hf}: {exc}"
        return dsg, ""

    # the candidates are independent: the first runs alone (it is taken when clean, as it
    # mostly is), the others, where it is not, together; then taken in order, as one by one
    cands = CANDIDATES[relax_mode]
    results = yield from _together([candidate(*cands[0])])
    first = results[0]
    if isinstance(first, BaseException) or first[0] is None or first[0].notes:
        results += yield from _together([candidate(*c) for c in cands[1:]])
    best, why = None, []
    for res in results:
        if isinstance(res, BaseException):
            raise res
        dsg, whynot = res
        if dsg is None:
            why.append(whynot)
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
    ``sim_peaks`` of its own digital run (a generator of its digital runs, as :func:`_design`)."""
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
    # the digital run with the machine's own masses, damping and step; where it does not settle
    # (unstable far from the estimate) the step is cut by 0.7, at most three times: the three
    # shorter steps run together (their runs are independent; the first that settles or goes
    # slack is taken, as one after the other)
    tries = []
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
        tries.append((step, sqrt_rate, dict(
            coef=coef, t1=t1, m=m, gamma=gamma, h=step,
            t_max=min(300.0 / math.sqrt(lmin), MAX_STEPS * step), mode=mode, ref=est.y,
            tol_volts=SETTLE_TOL * V_REF, scales=(ady, av, as_arr), record=True, sqrt_rate=q)))
        step = nice_floor(0.7 * step, SERIES_FINE)
    sims = [(yield tries[0][2])]
    if not (not sims[0]["diverged"] and sims[0]["settle"] is not None or sims[0]["slack"]):
        sims += (yield [req for _, _, req in tries[1:]])
    for (step, sqrt_rate, _), sim2 in zip(tries, sims):
        if not sim2["diverged"] and sim2["settle"] is not None:
            break
        if sim2["slack"]:
            break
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
