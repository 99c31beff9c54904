"""The report's nine-variable multiplicity (TR65-79, Sect. I, "Variables studied") as one study.

The report: "Desirably, the problem should have been solved for several of each of the
following: rope diameter, rope type, current velocity structure, wind drag, water depth, scope
(or tension) of mooring line, wave height, wave frequency, current meter distribution ... If
each tabulated variable had a multiplicity of, perhaps, 3, there would be 3^9, or 19,683 cases,
each requiring roughly 10 minutes of computer time."  This module makes one such case from the
nine values and runs it the way the report's two phases did:

1. **Static rest state** (Phase I equations, :mod:`analogsim.mooring.statics`): the Figure 24
   coefficients built from the nine values (:func:`static_coefficients`) and the direct solve
   (``statics.solve``: the exact march from the buoy down, polished by Newton).  A rope that
   cannot reach the anchor depth (it would lie on the bottom), or a buoy drag larger than T1,
   is a failed case with one line saying so.  Not the Phase I machine: the direct solve is the
   same equations, and the machine agrees with it to its dials (docs/phase1.md).
2. **Rest state -> perturbation model**: the static solution as a ``rest_state.RestState``
   (10 segments; :func:`rest_from_solution`) and a ``dynamics.CaseModel``
   (``dynamics.build_case_model(rest=...)``, :func:`case_model`).
3. **Phase II on the machine**: ``phase2.design`` (scaling from the digital pre-run) and
   ``phase2.run_design`` (the compiled path; integrator ICs from the pre-run's orbit), reduced to
   a few summary columns (:data:`COLUMNS`; ``static_s``, ``prerun_s``, ``machine_s`` are the
   wall seconds of each part in this case, 0 where a cached part was reused; ``cpu_s`` the
   process's CPU seconds for the case, which a loaded machine does not inflate).

What is shared: a worker process keeps the rest state and the CaseModel of the last few
static combinations (the seven values other than wave height and period), and the digital
pre-run of one static combination and wave period is run once for all the study's wave
heights, as one batch (``dynamics.run_periodic`` over an array of heights).  The study file
lists wave height and period last, so consecutive cases share them.  Every case of a worker
runs on one loaded, compiled Figure 29 program with the case's values set on it
(``phase2_shared.SharedPrograms``; ``shared=False``: a patch loaded and compiled per case, the
same rows).

Variables, levels and where each number comes from: ``docs/multiplicity.md``.  Estimates (not
in the report) are marked ESTIMATE below.
"""
from __future__ import annotations

import math
import time
from collections import OrderedDict
from dataclasses import dataclass

import numpy as np

from ..errors import AnalogsimError
from . import dynamics as dyn
from . import statics
from .phase2_shared import SharedPrograms
from .rest_state import RestState

__all__ = ["VARIABLES", "DEFAULTS", "COLUMNS", "MultiplicityError", "Rope", "rope", "check_name",
           "check_value", "case_values", "static_coefficients", "solve_static",
           "rest_from_solution", "case_model", "linear_start", "run_case", "MultiplicityCase",
           "static_key", "study_case_function"]


class MultiplicityError(AnalogsimError):
    """A multiplicity case that has no answer (no static equilibrium, a circuit that cannot be
    scaled) or a value the case cannot take."""


#: The nine variables, in the report's order, with their allowed values: a tuple of words, or
#: ``(kind, lo, hi)`` for numbers (lo exclusive when ``kind == "gt"``).
VARIABLES = {
    "diameter_in": ("gt", 0.0, 4.0),                 # rope diameter, in
    "material": ("steel", "nylon", "glass"),         # rope type
    "current": ("weak", "moderate", "strong"),       # current velocity structure
    "wind_kn": (20, 50, 100),                        # wind drag on the buoy (Table 1's winds)
    "depth_ft": ("gt", 0.0, 30000.0),                # water depth
    "t1_fraction": ("gt", 0.0, 1.0),                 # tension T1 / breaking strength
    "height_ft": ("gt", 0.0, 100.0),                 # wave height (peak to trough)
    "period_s": ("gt", 0.0, 64.0),                   # wave period
    "meters": ("all", "upper", "none"),              # current-meter distribution
}

#: Values of a variable a study neither varies nor sets: Table 9's Case A at 15 ft / 8 s.
DEFAULTS = {"diameter_in": 0.5, "material": "steel", "current": "strong", "wind_kn": 20,
            "depth_ft": 18000, "t1_fraction": 0.5, "height_ft": 15, "period_s": 8,
            "meters": "all"}

#: The seven variables that fix the rest state (shared across wave heights and periods).
STATIC_VARIABLES = ("diameter_in", "material", "current", "wind_kn", "depth_ft", "t1_fraction",
                    "meters")

#: Result columns of a case (``analogsim sweep`` results.csv).
COLUMNS = ("t1_lb", "rope_length_ft", "buoy_offset_ft", "anchor_angle_deg", "buoy_drag_lb",
           "periods", "converged", "overloads", "node1_major_ft", "node1_minor_ft",
           "top_mean_lb", "top_amplitude_lb", "bottom_amplitude_lb", "top_max_fraction",
           "static_s", "prerun_s", "machine_s", "cpu_s")

#: The basic current of each level, and the Table 1 profile whose fitted buoy-drag ratio it
#: takes at a 20-kn wind (profile 2: basic B; profile 3: basic A).
CURRENTS = {"weak": ("B", 1.0, 2), "moderate": ("A", 0.5, 3), "strong": ("A", 1.0, 3)}
#: Table 1: the winds of profiles 3, 4, 5 (all basic current A): the buoy-drag ratio of the
#: profile with that wind, over profile 3's, is the wind factor on the fitted buoy drag.
WIND_PROFILE = {20: 3, 50: 4, 100: 5}

#: Meter nodes (of 0..10) per level: the report's one meter at every node but buoy and anchor;
#: the upper half of the rope only (nodes 1-5); a bare rope.
METER_NODES = {"all": range(1, 10), "upper": range(1, 6), "none": range(0)}

#: ESTIMATE: glass rope has no dynamic spring law in the report (Table 5 and the glass sample's
#: test record are lost).  E A of 1/2-in laid glass rope taken as 1.0e6 lb: E-glass fibre,
#: E = 10.5e6 psi, over the glass area implied by the fitted wet weight (0.065 lb/ft at a
#: specific gravity 2.54: 0.099 in^2) gives 1.04e6 lb; a 3.5 % breaking strain of the stated
#: 32,300-lb strength gives 0.92e6 lb.  Scaled with d^2, as the report scaled the sample.
GLASS_EA_LB = 1.0e6
#: ESTIMATE: glass rope weight in air per foot (its mass): the fitted wet weight times
#: SG / (SG - 1.025) with SG = 2.54 (glass fibre).
GLASS_SG = 2.54
SEA_SG = 64.0 / 62.4

#: Segments of every case (the static study's 10-segment grid; the 10-segment Figure 29 patch).
SEGMENTS = 10


# ----------------------------------------------------------------------------------------------
# Values
# ----------------------------------------------------------------------------------------------
def check_name(name):
    """ValueError with a one-line reason when ``name`` is not one of :data:`VARIABLES`."""
    if name not in VARIABLES:
        import difflib
        hint = difflib.get_close_matches(str(name), list(VARIABLES), n=1)
        raise ValueError(f"not a variable of the multiplicity study"
                         f"{f' (did you mean {hint[0]}?)' if hint else ''}; variables: "
                         f"{', '.join(VARIABLES)}")


def check_value(name, value):
    """``value`` as the case uses it, or ValueError with a one-line reason."""
    check_name(name)
    spec = VARIABLES[name]
    if spec[0] == "gt":
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise ValueError(f"{value!r} is not a number")
        v = float(value)
        if not (math.isfinite(v) and spec[1] < v <= spec[2]):
            raise ValueError(f"{value!r} is outside ({spec[1]:g}, {spec[2]:g}]")
        return v
    words = tuple(str(w) for w in spec)
    text = str(value).strip().lower() if isinstance(value, str) else value
    if isinstance(value, (int, float)) and not isinstance(value, bool):
        if value in spec:
            return int(value)
        raise ValueError(f"{value!r} is not one of {', '.join(words)}")
    if text not in words:
        raise ValueError(f"{value!r} is not one of {', '.join(words)}")
    return text


def case_values(params, fixed=None):
    """All nine values of a case: the case's, then the study's ``set:``, then :data:`DEFAULTS`."""
    out = dict(DEFAULTS)
    for src in (fixed or {}), params:
        for k, v in src.items():
            out[k] = check_value(k, v)
    return out


def static_key(values):
    return tuple((k, values[k]) for k in STATIC_VARIABLES)


# ----------------------------------------------------------------------------------------------
# Rope
# ----------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class Rope:
    material: str
    diameter_in: float
    wet_lb_ft: float        # weight in water per foot (statics w)
    air_lb_ft: float        # weight in air per foot (dynamics mass)
    strength_lb: float      # breaking strength
    buoy_strength_lb: float  # the strength the fitted buoy-drag model multiplies
    ea_lb: float | None     # E A (steel, glass); None for nylon (the Fig. 7 law, per case)
    notes: str = ""


def rope(material, diameter_in, consts: statics.Constants) -> Rope:
    """Rope constants scaled from the fitted 1/2-in ropes by (d / 0.5)^2 (weights, strength,
    the buoy drag's strength, stiffness); the drag (``rope_drag_per_v2``) is linear in d."""
    mat = str(material).upper()
    base = consts.rope(mat, 0.5)
    k = (float(diameter_in) / 0.5) ** 2
    bd = consts.buoy_drag.get("model", {}).get("strength_lb", {})
    s_buoy = float(bd.get(statics.rope_key(mat, 0.5), base["strength_lb"]))
    if mat == "STEEL":
        air = dyn.CONSTANTS["steel_air_lb_ft"]["value"]
        ea = air / dyn.G * dyn.CONSTANTS["steel_wave_speed_ft_s"]["value"] ** 2
        note = "steel: E A = (m/L) c^2 (eq. 44), x d^2"
    elif mat == "NYLON":
        air, ea = dyn.CONSTANTS["nylon_air_lb_ft"]["value"], None
        note = "nylon: the Fig. 7 law mu(T, e) (eq. 45), at the stress of the 1/2-in rope"
    elif mat == "GLASS":
        air = base["weight_lb_ft"] * GLASS_SG / (GLASS_SG - SEA_SG)
        ea = GLASS_EA_LB
        note = "glass: E A = 1.0e6 lb x d^2 (ESTIMATE, no law in the report)"
    else:
        raise MultiplicityError(f"no rope constants for {material!r}", field="material")
    return Rope(mat, float(diameter_in), base["weight_lb_ft"] * k, air * k,
                base["strength_lb"] * k, s_buoy * k, None if ea is None else ea * k, note)


def spring_constant(rp: Rope, t1_lb, rope_length_ft):
    """kappa (lb per unit strain) of a rope at rest tension ``t1_lb``: E A for steel and glass;
    nylon: ``dynamics.nylon_spring_constant`` at the mean tension at the top and a strain of
    7.5 ft / rope length (report), for a d-in rope as the 1/2-in law at the same stress x d^2."""
    if rp.ea_lb is not None:
        return float(rp.ea_lb)
    k = (rp.diameter_in / 0.5) ** 2
    strain = dyn.CONSTANTS["nylon_design_strain_ft"]["value"] / rope_length_ft
    return float(dyn.nylon_spring_constant(t1_lb / k, strain)) * k


# ----------------------------------------------------------------------------------------------
# Statics
# ----------------------------------------------------------------------------------------------
def current_profile(level, consts: statics.Constants) -> statics.CurrentProfile:
    basic, scale, _ = CURRENTS[level]
    cp = consts.currents[basic]
    if scale == 1.0:
        return cp
    return statics.CurrentProfile(cp.depth_ft, tuple(scale * v for v in cp.speed_kn))


def buoy_drag(values, rp: Rope, consts: statics.Constants):
    """D_B = ratio[profile] x strength (the report: "buoy drag was assumed to be proportional to
    rope strength at each current-wind condition"), the profile of the current level at a 20-kn
    wind, times the wind factor ratio[profile of the wind] / ratio[3] (Table 1: profiles 3, 4, 5
    differ only in wind and buoy drag)."""
    ratio = consts.buoy_drag["model"]["ratio"]
    r = lambda p: float(ratio[p] if p in ratio else ratio[str(p)])  # noqa: E731
    base = CURRENTS[values["current"]][2]
    return r(base) * r(WIND_PROFILE[values["wind_kn"]]) / r(3) * rp.buoy_strength_lb


def meter_mask(level, n=SEGMENTS):
    mask = np.zeros(n + 1, bool)
    mask[list(METER_NODES[level])] = True
    return mask


def static_coefficients(values, consts: statics.Constants | None = None):
    """(Coefficients, Rope, T1) of a case: the Phase I pot quantities (eqs 6, 11, 15, buoy
    drag) for the rope, current, wind, depth and meters of ``values``."""
    consts = consts or _constants()
    rp = rope(values["material"], values["diameter_in"], consts)
    x = statics.grid(values["depth_ft"], consts)
    mask = meter_mask(values["meters"])
    U, L = statics.drag_halves(x, current_profile(values["current"], consts),
                               statics.rope_drag_per_v2(consts, rp.diameter_in),
                               statics.meter_drag_per_v2(consts), mask)
    w_obj = np.where(mask, consts.meter["wet_weight_lb"], 0.0)
    w_obj[0] = w_obj[-1] = 0.0
    coef = statics.Coefficients(x=x, dh=np.diff(x), w=np.full(SEGMENTS, rp.wet_lb_ft),
                                w_obj=w_obj, U=U, L=L, d_b=buoy_drag(values, rp, consts),
                                meta=dict(values=dict(values)))
    return coef, rp, values["t1_fraction"] * rp.strength_lb


def solve_static(values, consts=None):
    """(Solution, Rope): the direct solve; MultiplicityError (one line) without an equilibrium."""
    coef, rp, t1 = static_coefficients(values, consts)
    try:
        return statics.solve(coef, t1), rp
    except statics.StaticsError as exc:
        raise MultiplicityError(f"static: T1 = {t1:.0f} lb: {exc}") from None


def rest_from_solution(sol: statics.Solution, values, label="MULT") -> RestState:
    """The static solution as a 10-segment RestState, as ``rest_state.load_page`` makes one from a
    printed page: node x, y, rope length from the anchor, per-segment tension and chord angle
    (index 0: the buoy row by eq 18), segment length s = chord."""
    tab = statics.reduce_table(sol)
    f = sol.forces
    x = np.asarray(sol.coef.x, float)
    chord = np.concatenate([[0.0], np.asarray(f["s"], float)])
    th = np.arctan2(np.asarray(f["dy"], float), np.asarray(sol.coef.dh, float))
    theta = np.concatenate([[th[0]], th])
    T = np.concatenate([[float(tab.tension[0])], np.asarray(f["T"], float)])
    return RestState(page=0, material=str(values["material"]).upper(),
                     diameter_in=float(values["diameter_in"]),
                     profile=CURRENTS[values["current"]][2], depth_ft=float(values["depth_ft"]),
                     t1_lb=float(sol.t1), segments=SEGMENTS, x=x, y=np.asarray(sol.y, float),
                     length=np.asarray(tab.length, float), T=T, theta=theta,
                     theta_printed=theta.copy(), s=chord.copy(), chord=chord,
                     T_anchor=float(tab.t_anchor), theta_anchor=math.radians(tab.theta_anchor_deg),
                     case=label, notes=("direct static solve (multiplicity)",))


def case_model(values, consts=None):
    """(CaseModel, Solution, Rope) of a case's static combination: the machine's model
    (node-1 higher-order terms off, the start-up ramp of ``phase2``)."""
    from . import phase2
    sol, rp = solve_static(values, consts)
    rs = rest_from_solution(sol, values)
    consts = consts or _constants()
    mask = meter_mask(values["meters"])
    vc = current_profile(values["current"], consts).speed(rs.x[1:-1]) * statics.KNOT_FT_S
    kap = spring_constant(rp, rs.t1_lb, rs.total_length)
    cm = dyn.build_case_model(None, rest=rs, kappa=kap, meters_per_node=mask[1:-1].astype(float),
                              diameter_in=rp.diameter_in, rope_air_lb_ft=rp.air_lb_ft, Vc=vc,
                              node1_higher_order=False, ramp_periods=float(phase2.RAMP_PERIODS))
    cm.notes["kappa"] = rp.notes
    return cm, sol, rp


_CONSTS = None


def _constants():
    global _CONSTS
    if _CONSTS is None:
        _CONSTS = statics.load_constants()
    return _CONSTS


# ----------------------------------------------------------------------------------------------
# One case on the machine, with the per-process caches
# ----------------------------------------------------------------------------------------------
class _LRU(OrderedDict):
    def __init__(self, size):
        super().__init__()
        self.size = size

    def get_or(self, key, make):
        if key in self:
            self.move_to_end(key)
            return self[key], False
        val = make()
        self[key] = val
        while len(self) > self.size:
            self.popitem(last=False)
        return val, True


_STATIC = _LRU(16)
_PRERUN = _LRU(16)
_SHARED = SharedPrograms()


def _static_entry(values):
    try:
        return case_model(values), None
    except (MultiplicityError, ValueError) as exc:
        msg = exc.one_line() if isinstance(exc, AnalogsimError) else f"static: {exc}"
        return None, msg


def linear_start(cm, height, period, iters=4):
    """A start for the pre-run's shooting: the steady harmonic response of the linearised model
    at t = 0 (state order of ``dynamics.rhs``). The tension forces are linear (eqs 72-74); the
    drag D = k |V| V is replaced by the gain g = 2 sqrt(V0^2 + (4 b / 3 pi)^2) about the rest
    velocity V0 (2 |V0| for small motions, the describing function 8 b / 3 pi without current),
    iterated on the amplitudes b. No mean drift: only a start (Newton then converges as from
    rest), typically one shooting period fewer."""
    f = dyn._fast_ops(cm)
    M = cm.M
    w = 2 * math.pi / float(period)
    L = f["L"]
    lint = L[:, np.r_[1:M + 1, M + 2:2 * M + 2]]
    ex = cm.excitation
    # the buoy: y'_0 = sense (H/8) sin wt = Re(-i sense H/8 e^{iwt}), x'_0 = Re(-(H/2) e^{iwt})
    rhs = L[:, 0] * (-1j * ex.sense * height / (2 * ex.ratio)) + L[:, M + 1] * (-height / 2)
    perm = np.zeros((2 * M, 2 * M))
    perm[np.arange(M), M + np.arange(M)] = 1.0          # [y; x] velocities -> [x.; y.]
    perm[M + np.arange(M), np.arange(M)] = 1.0
    rp = f["R"] @ perm
    v0 = -f["V0"][:, 0]
    knt = f["kNT"][:, 0]
    b = np.zeros(2 * M)
    for _ in range(iters):
        g = 2.0 * np.sqrt(v0 ** 2 + (4.0 * b / (3.0 * math.pi)) ** 2)
        damp = (f["MRq"] * (knt * g)[None, :]) @ rp       # Minv Rq diag(k g) R: drag gain
        q = np.linalg.solve(-w * w * np.eye(2 * M) - lint - 1j * w * damp, rhs)
        b = np.abs(rp @ (1j * w * q))
    qd = 1j * w * q
    return np.concatenate([q[M:].real, q[:M].real, qd[M:].real, qd[:M].real])


def _prerun_entry(cm, period, heights):
    """Peaks (``phase2.prerun_peaks``) at every height of the study, one batch run, started
    from the linearised response (:func:`linear_start`)."""
    from . import phase2
    hs = np.array(sorted({float(h) for h in heights}))
    cmb = cm.with_excitation(height=hs, period=float(period), ramp_periods=0.0)
    try:
        z0 = np.stack([linear_start(cm.with_excitation(height=float(h), period=float(period)),
                                    float(h), float(period)) for h in hs], 1)
        if not np.all(np.isfinite(z0)):
            z0 = None
    except np.linalg.LinAlgError:
        z0 = None
    run = dyn.run_periodic(cmb, state0=z0)
    return {float(h): phase2.prerun_peaks(cm.with_excitation(height=float(h), period=float(period)),
                                          run=run, b=i)
            for i, h in enumerate(hs)}


def run_case(values, heights=None, shared=True):
    """One case (all nine values, :func:`case_values`) -> the :data:`COLUMNS` row.
    ``heights``: the wave heights whose pre-runs are made together (default: this case's).
    ``shared``: run on this process's one compiled program of the circuit family with the
    case's values set on it (``phase2_shared``), else load and compile the case's own patch
    (the same rows)."""
    from . import phase2
    t0 = time.perf_counter()
    c0 = time.process_time()
    (entry, err), _ = _STATIC.get_or(static_key(values), lambda: _static_entry(values))
    if err:
        raise MultiplicityError(err)
    cm, sol, rp = entry
    t1 = time.perf_counter()
    H, P = float(values["height_ft"]), float(values["period_s"])
    hs = sorted({float(h) for h in (heights or ())} | {H})
    key = (static_key(values), P, tuple(hs))
    try:
        peaks, _ = _PRERUN.get_or(key, lambda: _prerun_entry(cm, P, hs))
    except (AnalogsimError, ValueError, np.linalg.LinAlgError) as exc:
        raise MultiplicityError(f"pre-run: {exc}") from None
    t2 = time.perf_counter()
    cmh = cm.with_excitation(height=H, period=P)
    try:
        dsg = phase2.design("MULT", H, P, SEGMENTS, cm=cmh, peaks=peaks[H], ic="prerun")
    except AnalogsimError as exc:
        raise MultiplicityError(f"scaling: {exc.one_line()}") from None
    program = _SHARED.program(dsg, phase2.patch_document(dsg)) if shared else None
    mr = phase2.run_design(dsg, program=program)
    t3 = time.perf_counter()
    tens = {r["where"]: r for r in mr.tensions}
    tab = statics.reduce_table(sol)
    return {"t1_lb": round(float(sol.t1), 1), "rope_length_ft": round(float(tab.length[0]), 1),
            "buoy_offset_ft": round(float(sol.y[0]), 1),
            "anchor_angle_deg": round(float(tab.theta_anchor_deg), 2),
            "buoy_drag_lb": round(float(sol.coef.d_b), 1),
            "periods": mr.periods, "converged": mr.converged, "overloads": len(mr.overloads),
            "node1_major_ft": round(mr.motions[0]["major_axis_ft"], 3),
            "node1_minor_ft": round(mr.motions[0]["minor_axis_ft"], 3),
            "top_mean_lb": round(tens["top"]["mean_lb"], 1),
            "top_amplitude_lb": round(tens["top"]["amplitude_lb"], 1),
            "bottom_amplitude_lb": round(tens["bottom"]["amplitude_lb"], 1),
            "top_max_fraction": round(tens["top"]["max_lb"] / rp.strength_lb, 4),
            "static_s": round(t1 - t0, 3), "prerun_s": round(t2 - t1, 3),
            "machine_s": round(t3 - t2, 3), "cpu_s": round(time.process_time() - c0, 3)}


_BLAS_LIMITED = False


def _one_blas_thread():
    """One BLAS thread in this process (once): a case's matrices are small (a few hundred
    rows), where a threaded BLAS spends more CPU waking its threads than multiplying, and the
    study's processes (``--jobs``) already fill the cores. Uses ``threadpoolctl`` (the
    standard tool for it) where installed; else BLAS keeps its threads."""
    global _BLAS_LIMITED
    if _BLAS_LIMITED:
        return
    _BLAS_LIMITED = True
    try:
        from threadpoolctl import threadpool_limits
    except ImportError:
        return
    import scipy.linalg  # noqa: F401  (its BLAS too: numba's linear algebra loads it)
    threadpool_limits(1, user_api="blas")


class MultiplicityCase:
    """``sweep.run_cases`` case function of a multiplicity study: the case's values, completed
    by the study's ``set:`` values and :data:`DEFAULTS`; picklable (module-level class)."""

    fieldnames = COLUMNS

    def __init__(self, fixed=None, heights=None, waves=0, shared=True):
        self.fixed = dict(fixed or {})
        self.heights = tuple(float(h) for h in (heights or ()))
        self.waves = int(waves)
        self.shared = bool(shared)

    def __call__(self, params):
        _one_blas_thread()
        return run_case(case_values(params, self.fixed), self.heights, self.shared)

    @property
    def chunk_size(self):
        """Cases per chunk handed to a worker: the waves of one static combination (with wave
        period and height varied last, a chunk then shares its rest state and pre-runs)."""
        return self.waves or None


#: Changes when the model behind the rows changes (a results folder of another is refused).
MODEL_VERSION = "multiplicity 1"


def study_case_function(vary, fixed):
    """The case function of a ``mooring: multiplicity`` study (``analogsim.sweep``)."""
    heights = vary.get("height_ft") or [fixed.get("height_ft", DEFAULTS["height_ft"])]
    waves = 1
    # the wave values vary fastest only when they are the last names of the design
    for name in reversed(list(vary)):
        if name not in ("height_ft", "period_s"):
            break
        waves *= len(vary[name])
    return MultiplicityCase(fixed, heights, waves if waves > 1 else 0)
