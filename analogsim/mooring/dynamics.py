"""Phase II of TR65-79: perturbation equations of a lumped buoy-mooring rope (report Appendix).

This is a direct, vectorised numpy statement of the Appendix "Perturbation analysis of the
motion of a buoy mooring rope", equations (21)-(74), about a rest state of Phase I
(:mod:`analogsim.mooring.rest_state`).  It is the reference the Figure 29 analog patch (the
n-th node circuit) is checked against, and it exposes, as plain arrays, every coefficient the
patch needs (mass matrix I_n, J_n, K_n; tension coefficients a_n, b_n, c_n; spring constants;
drag coefficients k_Nn, k_Tn and currents V_cn; the buoy excitation).

Notation (report Figs. 26-28)
-----------------------------
x vertical (depth, positive down), y horizontal (positive downstream); node n = 0 (buoy) ..
N (anchor); segment n (s_n) joins nodes n-1 and n; theta_n its angle from the vertical;
T_n its tension.  A bar (rest state) is dropped in code; a prime is the perturbation.
Moving nodes are n = 1..N-1 (nine for 10 segments, three for 4 segments); node 0 is driven
(the buoy ellipse), node N is the anchor (x' = y' = 0).

Equations as implemented
------------------------
Mass matrix, eqs. (33)-(34) with (61) (I', J', K' << I, J, K: constant coefficients)::

    [ J_n  K_n ] [ y''_n ]   [ Fy'_n ]        I_n = m_n + A_n sin^2 th_n + B_n sin^2 th_{n+1}
    [ K_n  I_n ] [ x''_n ] = [ Fx'_n ]        J_n = m_n + A_n cos^2 th_n + B_n cos^2 th_{n+1}
                                              K_n = A_n sin th_n cos th_n + B_n sin th_{n+1} cos th_{n+1}

  with A_n = 1/2 m^v_{n-1/2}, B_n = 1/2 m^v_{n+1/2} the halves of the virtual (entrained-water)
  mass of the adjacent segments (eqs. 22, 25-28), m^v_{n-1/2} = rho pi d^2/4 s_n; m_n (eq. 34
  text) is the average mass of the two adjacent segments plus the current meter(s) and the
  meters' longitudinal virtual mass; the meters' excess lateral virtual mass (lateral minus
  longitudinal) is "included in the term m^v" (report, below eq. 34), half on each side.

Right-hand side, eq. (40) (linearised; the rest-state terms cancel, eq. 39)::

    Fy'_n = T_n th'_n cos th_n + T'_n sin th_n - T_{n+1} th'_{n+1} cos th_{n+1} - T'_{n+1} sin th_{n+1} + Qy'_n
    Fx'_n = T_n th'_n sin th_n - T'_n cos th_n - T_{n+1} th'_{n+1} sin th_{n+1} + T'_{n+1} cos th_{n+1} + Qx'_n

Stretch and rotation of segment n, eqs. (48) and (50)::

    s'_n  = (y'_{n-1} - y'_n) sin th_n + (x'_n - x'_{n-1}) cos th_n
    th'_n = [(y'_{n-1} - y'_n) cos th_n - (x'_n - x'_{n-1}) sin th_n] / s_n

Tension, eqs. (44)/(45)/(49): T'_n = kappa_n s'_n / s_n, kappa_n = E A (steel, Hooke's law,
eq. 44) or the nylon dynamic spring constant mu (eq. 45, lb per unit strain).

Tension coefficients, eq. (72), and the tension forces, eqs. (73)-(74)::

    a_n = (T_n cos^2 th_n + kappa_n sin^2 th_n) / s_n
    b_n = (kappa_n - T_n) sin th_n cos th_n / s_n
    c_n = (T_n sin^2 th_n + kappa_n cos^2 th_n) / s_n

    Ty_n = a_n (y'_{n-1} - y'_n) - a_{n+1} (y'_n - y'_{n+1}) + b_n (x'_n - x'_{n-1}) - b_{n+1} (x'_{n+1} - x'_n)
    Tx_n = -b_n (y'_{n-1} - y'_n) + b_{n+1} (y'_n - y'_{n+1}) - c_n (x'_n - x'_{n-1}) + c_{n+1} (x'_{n+1} - x'_n)

  (eq. 74 as printed; in eq. 73 the OCR shows the b terms with the opposite sign, which would
  make the stiffness matrix unsymmetric (non-conservative).  Substituting (49)-(50) into
  (68)-(69) gives the signs above, which are used here; ``tension_forces`` is checked against
  the direct (68)-(69) form in the tests.)

Node 1 (report, after eq. 40 and after eq. 48): the higher-order terms T'_1 th'_1 cos th_1 (in
the y equation) and (y'_0 - y'_1)^2 / (2 s_1) (in s'_1) are retained (``node1_higher_order``).

Drag, eqs. (51)-(60) with the full |V|V nonlinearity::

    phi_n = (th_n + th_{n+1}) / 2                                   (51)
    V_Tn = (y._n - V_cn) sin phi_n - x._n cos phi_n                 (60)
    V_Nn = (y._n - V_cn) cos phi_n + x._n sin phi_n
    D_Nn = k_Nn |V_Nn| V_Nn,   D_Tn = k_Tn |V_Tn| V_Tn              (53), (54)
    Qx_n = -D_Nn sin phi_n + D_Tn cos phi_n                         (52)
    Qy_n = -D_Nn cos phi_n - D_Tn sin phi_n
    Qx'_n = Qx_n(x._n, y._n) - Qx_n(0, 0),  Qy'_n likewise          (58)-(59)

  k_Nn = 1/2 rho C_D d (s_n + s_{n+1})/2 (the rope half-segments on each side, eq. 53) plus the
  current meters' lateral drag 1/2 rho C_D,lat A_lat; k_Tn = nu * (rope part) + the meters'
  longitudinal drag 1/2 rho C_D,long A_end (eq. 54 has only nu k_Nn; the meter's own
  longitudinal drag is the report's stated constant and is added here; ``meter_axial_drag``).
  V_cn, the current at the depth of node n, is not printed in the report: it is recovered from
  the rest state's horizontal force balance (eq. 39: Qy_n = T_{n+1} sin th_{n+1} - T_n sin th_n)
  inverted through the same drag law, smoothed to be non-increasing with depth.

Buoy excitation (report Sect. II "Wave excitation"): node 0 moves on an ellipse whose vertical
axis (the wave height H, peak to trough) is four times its horizontal axis::

    x'_0 = -(H/2) cos(w t) r(t),   y'_0 = sense (H/8) sin(w t) r(t)

with r(t) a smooth start-up ramp (0 -> 1 over ``ramp_periods``), w = 2 pi / period; at t = 0 the
buoy is on the crest (top of the ellipse, the report's 0-degree phase mark); ``sense = +1``
moves it downstream at the crest (the orbit of a wave travelling with the wind and current).

Mapping to integrators (what Figure 29 implements)
-------------------------------------------------
Per moving node n the machine integrates, in two integrator pairs::

    y''_n -> y._n -> y'_n        x''_n -> x._n -> x'_n

The accelerations come out of the mass matrix.  Because J_n, K_n, I_n are constants, the
coupling can be solved explicitly (no algebraic loop):
``y''_n = (I_n Fy'_n - K_n Fx'_n)/D_n``, ``x''_n = (J_n Fx'_n - K_n Fy'_n)/D_n``,
D_n = I_n J_n - K_n^2 (this is the form used here, see :attr:`CaseModel.minv`), i.e. the inputs
of the velocity integrators are fixed pot-weighted sums of Fy'_n and Fx'_n.  Fy'_n, Fx'_n are
summer outputs: the tension forces (73)-(74) are pot-weighted sums of the *differences*
y'_{n-1} - y'_n, x'_n - x'_{n-1} (one summer per difference, shared by neighbouring nodes),
plus the drag Q'_n, which needs the velocity resolution (60) (summers with sin/cos pots, phi_n
constant), two |V|V function generators (diode squarers) and the resolution back (52).
See ``docs/phase2-model.md`` for the amplifier count.

Units: ft, s, lb (force), slug (mass).
"""
from __future__ import annotations

import copy
import math
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np

from .rest_state import RestState, rest_state

__all__ = ["CONSTANTS", "Excitation", "CaseModel", "build_case_model", "rhs", "rhs_fast", "excitation",
           "tension_perturbation", "tension_forces", "drag_perturbation", "linear_operator",
           "stiffness_matrix", "mass_matrix", "natural_frequencies", "energy", "nylon_spring_constant",
           "load_fitted", "current_profile", "stable_step", "rk4", "run_periodic", "harmonic_balance",
           "run_hb", "PeriodicRun", "ellipse", "motions_table", "tension_table", "load_node_motions",
           "simulate_runs", "compare_case"]

# --------------------------------------------------------------------------------------------
# Constants (ft, s, lb, slug).  Every value carries its provenance; the report is TR65-79.
# --------------------------------------------------------------------------------------------
G = 32.174                     # ft/s^2
RHO_SW = 64.0 / G              # slug/ft^3; sea water 64 lb/ft^3

CONSTANTS = {
    "g_ft_s2": {"value": G, "source": "standard gravity"},
    "rho_slug_ft3": {"value": RHO_SW, "source": "sea water 64 lb/ft^3"},
    "rope_diameter_ft": {"value": 0.5 / 12, "source": "report: all dynamic cases 1/2-in rope (Sect. III)"},
    "rope_CD": {"value": 1.8, "source": "report lines 609-611: normal drag coefficient 1.8 (flutter)"},
    "nu": {"value": 0.02, "source": "report eq. 54 text: ratio tangential/normal drag coefficient 0.02"},
    "rope_Cm": {"value": 1.0, "source": "assumed: added-mass coefficient of a circular cylinder (potential flow); "
                                        "the report gives no value for the rope's virtual mass"},
    # rope masses: weight in air per unit length
    "steel_wet_lb_ft": {"value": 0.400, "source": "fitted here: vertical force balance of the printed static pages 3, 4, "
                                                  "33, 36 (weak current), lumped segment tensions, 30-lb meter per node; "
                                                  "all segments give 0.397-0.405 lb/ft"},
    "steel_air_lb_ft": {"value": 0.460, "source": "wet weight / (1 - 64/490): 1/2-in 6x19 IWRC wire rope "
                                                  "(US Steel Wire Rope Handbook, report ref. 18, lists 0.46 lb/ft)"},
    "nylon_wet_lb_ft": {"value": 0.0065, "source": "fitted here: pages 18, 21 vertical balance (0.005-0.008 lb/ft)"},
    "nylon_air_lb_ft": {"value": 0.066, "source": "1/2-in 3-strand nylon, 6.6 lb/100 ft (cordage tables); consistent "
                                                  "with the wet weight and nylon density 1.14"},
    "steel_wave_speed_ft_s": {"value": 10350.0, "source": "report lines 1931-1937: undamped longitudinal wave speed "
                                                          "in 1/2-in steel rope; E A = (m/L) c^2"},
    # current meter (report lines 763-793)
    "meter_mass_lb": {"value": 105.0, "source": "report line 775, OCR '1iG5', most likely 105 lb"},
    "meter_wet_lb": {"value": 30.0, "source": "report line 777"},
    "meter_vm_lateral_lb": {"value": 75.0, "source": "report line 779"},
    "meter_vm_longitudinal_lb": {"value": 6.0, "source": "report line 781"},
    "meter_CD_lateral": {"value": 0.8, "source": "report line 783"},
    "meter_CD_longitudinal": {"value": 1.0, "source": "report line 785"},
    "meter_length_ft": {"value": 50.0 / 12, "source": "report line 771: effective length 50 in"},
    "meter_diameter_ft": {"value": 7.0 / 12, "source": "report line 773: diameter 7 in"},
    "meters_per_node_10seg": {"value": 1.0, "source": "report: one meter at each node except buoy and anchor"},
    "meters_per_node_4seg": {"value": 2.5, "source": "report line 1305: 2-1/2 current meters at each span node"},
    "nylon_design_strain_ft": {"value": 7.5, "source": "report lines 1181-1185: cyclic strain = 7-1/2 ft / rope length"},
}


def _c(name):
    return CONSTANTS[name]["value"]


# --------------------------------------------------------------------------------------------
# Fitted constants (analogsim/mooring/data/dynamics.yaml)
# --------------------------------------------------------------------------------------------
_FIT_PATH = Path(__file__).resolve().parent / "data" / "dynamics.yaml"

_DEFAULT_FIT = {
    # nylon dynamic spring constant, Figure 7 reconstruction (see nylon_spring_constant);
    # values are overwritten by data/dynamics.yaml (fit.nylon)
    "nylon": {"k_ref_lb": 120000.0, "T_ref_lb": 3600.0, "p": 1.0, "e_ref": 1.0e-3, "q": 0.5},
}


def load_fitted(path: Path | None = None) -> dict:
    """Fitted constants from ``data/dynamics.yaml`` (defaults if the file is absent)."""
    path = Path(path) if path else _FIT_PATH
    out = copy.deepcopy(_DEFAULT_FIT)
    if path.is_file():
        import yaml
        with open(path) as fh:
            doc = yaml.safe_load(fh) or {}
        for k, v in (doc.get("fit") or {}).items():
            if isinstance(v, dict):
                out.setdefault(k, {}).update({kk: vv for kk, vv in v.items()
                                              if isinstance(vv, (int, float)) and not isinstance(vv, bool)})
    return out


def nylon_spring_constant(T_mean, strain_amplitude=None, dT=None, params: dict | None = None):
    """Dynamic spring constant of 1/2-in nylon rope, mu (lb per unit strain) - Figure 7, rebuilt.

    The report (Sect. II, "Elasticity of synthetic fibers"): the spring constant is the slope
    between the extreme points of a stabilised hysteresis loop; it rises with mean tension
    (Fig. 4, cycling +/-180 and +/-400 lb) and falls with cyclic amplitude (Fig. 6, 2,000 lb
    mean); the amplitude curve "could be moved parallel to itself to produce similar plots for
    different mean tensions", and lines of equal strain variation were added (Fig. 7).  The
    figures are lost.  The law kept here has that structure, with the amplitude expressed by the
    strain variation e (the report's choice: e = 7.5 ft / rope length)::

        mu(T, e) = k_ref (T / T_ref)^p (e / e_ref)^(-q)

    log mu is linear in log e at fixed T (the curve of one mean tension), and the family is
    shifted parallel with T.  Equivalently, in the tension variation dT = mu e,
    mu ~ dT^(-q/(1-q)).  k_ref and q are fitted to the node motions of Cases G and I (both
    T = 3,600 lb, e = 3.2e-4 and 9.9e-4); p = 1 (stiffness proportional to mean tension) is
    an assumption the shared data cannot test (``data/dynamics.yaml``).  ``dT`` may be given
    instead of ``e`` (solved for the point on the line of equal strain)."""
    p = load_fitted()["nylon"] if params is None else {**_DEFAULT_FIT["nylon"], **params}
    T = np.maximum(np.asarray(T_mean, float), 1.0)
    base = p["k_ref_lb"] * (T / p["T_ref_lb"]) ** p["p"]
    if dT is not None:
        # on the line of equal strain e = dT / mu:  mu = (base (dT / e_ref)^(-q))^(1/(1-q))
        q = p["q"]
        dT = np.asarray(dT, float)
        return (base * (dT / p["e_ref"]) ** (-q)) ** (1.0 / (1.0 - q))
    if strain_amplitude is None:
        return base
    e = np.asarray(strain_amplitude, float)
    return base * (e / p["e_ref"]) ** (-p["q"])


# --------------------------------------------------------------------------------------------
# Excitation and case model
# --------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class Excitation:
    """Buoy ellipse: vertical axis ``height`` (peak to trough, ft), horizontal ``height/ratio``.

    ``height`` and ``period`` may be numpy arrays (a batch of runs, trailing state axis)."""
    height: float | np.ndarray = 0.0
    period: float | np.ndarray = 16.0
    ratio: float = 4.0
    sense: float = 1.0
    ramp_periods: float = 2.0

    @property
    def omega(self):
        return 2 * np.pi / np.asarray(self.period, float)


@dataclass
class CaseModel:
    """All coefficients of the perturbation equations for one rest state.

    Per-segment arrays have length N+1 (index n = segment n, index 0 unused / buoy row);
    per-moving-node arrays have length M = N-1 (index i <-> node n = i+1).
    """
    rest: RestState
    kappa: np.ndarray          # (N+1,) spring constant of segment n, lb per unit strain (E A or mu)
    a: np.ndarray              # (N+1,) tension coefficients, eq. 72 (lb/ft)
    b: np.ndarray
    c: np.ndarray
    m: np.ndarray              # (M,) node mass m_n (slug)
    A: np.ndarray              # (M,) 1/2 m^v_{n-1/2} (+ meter share) (slug)
    B: np.ndarray              # (M,) 1/2 m^v_{n+1/2} (+ meter share) (slug)
    I: np.ndarray              # (M,) mass-matrix coefficients, eqs. 34/61 (slug)
    J: np.ndarray
    K: np.ndarray
    minv: np.ndarray           # (M, 2, 2) inverse of [[J, K], [K, I]]  (rows: y'', x'')
    phi: np.ndarray            # (M,) drag axis angle, eq. 51 (rad)
    kN: np.ndarray             # (M,) normal drag coefficient k_Nn (slug/ft)
    kT: np.ndarray             # (M,) tangential drag coefficient (slug/ft)
    Vc: np.ndarray             # (M,) current at the node depth (ft/s, +y)
    meters_per_node: float
    excitation: Excitation = field(default_factory=Excitation)
    node1_higher_order: bool = True
    drag: bool = True
    mu_rope: float = 0.0       # rope mass per length (slug/ft)
    notes: dict = field(default_factory=dict)
    _fast: dict = field(init=False, repr=False, compare=False, default=None)

    def fast(self) -> dict:
        """Precomputed column vectors for the right-hand side (rebuilt after ``replace``)."""
        if self._fast is None:
            th = self.rest.theta
            sp, cp = np.sin(self.phi)[:, None], np.cos(self.phi)[:, None]
            kN, kT, Vc = self.kN[:, None], self.kT[:, None], self.Vc[:, None]
            VT0, VN0 = -Vc * sp, -Vc * cp
            DN0, DT0 = kN * np.abs(VN0) * VN0, kT * np.abs(VT0) * VT0
            self._fast = dict(
                a=self.a[1:, None], b=self.b[1:, None], c=self.c[1:, None],
                th1=float(th[1]), s1=float(self.rest.s[1]), kap1=float(self.kappa[1]),
                sin1=float(np.sin(th[1])), cos1=float(np.cos(th[1])),
                sp=sp, cp=cp, kN=kN, kT=kT, Vc=Vc,
                qx0=-DN0 * sp + DT0 * cp, qy0=-DN0 * cp - DT0 * sp,
                m00=self.minv[:, 0, 0, None], m01=self.minv[:, 0, 1, None],
                m11=self.minv[:, 1, 1, None])
        return self._fast

    @property
    def N(self) -> int:
        return self.rest.segments

    @property
    def M(self) -> int:
        return self.rest.segments - 1

    @property
    def nstate(self) -> int:
        return 4 * self.M

    def with_excitation(self, height=None, period=None, **kw) -> "CaseModel":
        ex = self.excitation
        ex = replace(ex, **({"height": height} if height is not None else {}),
                     **({"period": period} if period is not None else {}), **kw)
        return replace(self, excitation=ex)

    def coefficients(self) -> dict:
        """The building blocks of the analog patch, per node and per segment (plain floats)."""
        n = np.arange(1, self.N)
        return {
            "nodes": [dict(n=int(k), m=float(self.m[i]), I=float(self.I[i]), J=float(self.J[i]),
                           K=float(self.K[i]), phi_deg=float(np.degrees(self.phi[i])),
                           kN=float(self.kN[i]), kT=float(self.kT[i]), Vc=float(self.Vc[i]))
                      for i, k in enumerate(n)],
            "segments": [dict(n=int(k), s=float(self.rest.s[k]), theta_deg=float(np.degrees(self.rest.theta[k])),
                              T=float(self.rest.T[k]), kappa=float(self.kappa[k]), a=float(self.a[k]),
                              b=float(self.b[k]), c=float(self.c[k])) for k in range(1, self.N + 1)],
        }


def current_profile(rs10: RestState, kN: np.ndarray, kT: np.ndarray, phi: np.ndarray) -> np.ndarray:
    """Current V_c (ft/s) at nodes 1..N-1 of a printed (10-segment) page, from eq. 39.

    At rest Qy_n = T_{n+1} sin th_{n+1} - T_n sin th_n, and by (52)-(54) with x. = y. = 0,
    Qy_n = V_c^2 (k_N cos^3 phi + k_T sin^3 phi).  The raw V_c^2 is made non-increasing with
    depth (pool-adjacent-violators, weights k_N), which removes the print-out noise (a few tens
    of lb in Qy) and negative values."""
    T, th = rs10.T, rs10.theta
    Qy = T[2:] * np.sin(th[2:]) - T[1:-1] * np.sin(th[1:-1])
    den = kN * np.cos(phi) ** 3 + kT * np.abs(np.sin(phi)) ** 3
    v2 = Qy / den
    v2 = _pav_decreasing(v2, kN)
    return np.sqrt(np.maximum(v2, 0.0))


def _pav_decreasing(v, w):
    """Weighted isotonic (non-increasing) regression by pool-adjacent-violators."""
    blocks = []   # [value, weight, count]
    for vi, wi in zip(v, w):
        blocks.append([vi, wi, 1])
        while len(blocks) > 1 and blocks[-2][0] < blocks[-1][0]:
            v2, w2, c2 = blocks.pop()
            v1, w1, c1 = blocks.pop()
            blocks.append([(v1 * w1 + v2 * w2) / (w1 + w2), w1 + w2, c1 + c2])
    out = []
    for vb, _, cb in blocks:
        out += [vb] * cb
    return np.array(out)


def _drag_coeffs(s, meters, meter_axial_drag=True, diameter_ft=None):
    """k_N, k_T for the moving nodes of a rope with segment lengths s[1..N] (``meters``: a
    number, or one per moving node; ``diameter_ft``: default the 1/2-in rope)."""
    rho, CD, nu = RHO_SW, _c("rope_CD"), _c("nu")
    d = _c("rope_diameter_ft") if diameter_ft is None else float(diameter_ft)
    trib = 0.5 * (s[1:-1] + s[2:])                           # (s_n + s_{n+1}) / 2
    kN_rope = 0.5 * rho * CD * d * trib                      # eq. 53
    A_lat = _c("meter_length_ft") * _c("meter_diameter_ft")
    A_end = np.pi * _c("meter_diameter_ft") ** 2 / 4
    kN = kN_rope + meters * 0.5 * rho * _c("meter_CD_lateral") * A_lat
    kT = nu * kN_rope + (meters * 0.5 * rho * _c("meter_CD_longitudinal") * A_end if meter_axial_drag else
                         nu * meters * 0.5 * rho * _c("meter_CD_lateral") * A_lat)
    return kN, kT


def build_case_model(case, segments=None, height=0.0, period=16.0, *, kappa=None,
                     nylon_params=None, meter_mass_lb=None, meters_per_node=None,
                     node1_higher_order=True, meter_axial_drag=True, drag=True,
                     current_scale=1.0, secant_method="pchip", sense=1.0, ramp_periods=2.0,
                     rest: RestState | None = None, diameter_in=None, rope_air_lb_ft=None,
                     Vc=None) -> CaseModel:
    """Coefficients of the perturbation equations for a Table 9 case ('A'..'L') or a page.

    kappa           override the spring constant (lb per unit strain), scalar or per segment
    nylon_params    parameters of :func:`nylon_spring_constant` (default: dynamics.yaml)
    meter_mass_lb   current-meter mass (default 105 lb)
    meters_per_node a number, or one per moving node (default 1 for 10 segments, 2.5 for 4)
    diameter_in     rope diameter for the drag and the virtual mass (default 1/2 in)
    rope_air_lb_ft  rope weight in air per foot, i.e. its mass (default: the 1/2-in steel or
                    nylon constant; needed for any other material, with ``kappa``)
    Vc              current at the moving nodes (ft/s), instead of recovering it from the rest
                    state's force balance (eq. 39)
    """
    rs = rest if rest is not None else rest_state(case, segments, method=secant_method)
    N = rs.segments
    s, th, T = rs.s, rs.theta, rs.T
    # spring constants (eqs. 44, 45)
    if kappa is not None:
        kap = np.broadcast_to(np.asarray(kappa, float), (N + 1,)).copy()
        kap_note = "given"
    elif rs.material == "STEEL":
        mu = _c("steel_air_lb_ft") / G
        kap = np.full(N + 1, mu * _c("steel_wave_speed_ft_s") ** 2)
        kap_note = "steel: E A = (m/L) c^2, c = 10,350 ft/s (eq. 44)"
    elif rs.material == "NYLON":
        strain = _c("nylon_design_strain_ft") / rs.total_length
        k = float(nylon_spring_constant(rs.t1_lb, strain, params=nylon_params))
        kap = np.full(N + 1, k)
        kap_note = (f"nylon: mu(T_top={rs.t1_lb:.0f} lb, strain=7.5 ft/{rs.total_length:.0f} ft="
                    f"{strain:.2e}) = {k:.0f} lb (eq. 45, Fig. 7 law)")
    else:
        raise ValueError(f"no spring-constant law for {rs.material}")
    kap[0] = np.nan
    if rope_air_lb_ft is not None:
        mu_rope = float(rope_air_lb_ft) / G
    elif rs.material in ("STEEL", "NYLON"):
        mu_rope = (_c("steel_air_lb_ft") if rs.material == "STEEL" else _c("nylon_air_lb_ft")) / G
    else:
        raise ValueError(f"no rope mass for {rs.material}: give rope_air_lb_ft")
    d_ft = _c("rope_diameter_ft") if diameter_in is None else float(diameter_in) / 12.0
    # tension coefficients (eq. 72)
    with np.errstate(invalid="ignore", divide="ignore"):
        a = (T * np.cos(th) ** 2 + kap * np.sin(th) ** 2) / s
        b = (kap - T) * np.sin(th) * np.cos(th) / s
        c = (T * np.sin(th) ** 2 + kap * np.cos(th) ** 2) / s
    a[0] = b[0] = c[0] = np.nan
    # masses (eq. 34 text, eq. 61)
    meters = meters_per_node if meters_per_node is not None else (
        _c("meters_per_node_10seg") if N >= 10 else _c("meters_per_node_4seg"))
    mm = (meter_mass_lb if meter_mass_lb is not None else _c("meter_mass_lb")) / G
    vm_lat, vm_lon = _c("meter_vm_lateral_lb") / G, _c("meter_vm_longitudinal_lb") / G
    mvl = RHO_SW * np.pi * d_ft ** 2 / 4 * _c("rope_Cm")   # virtual mass per ft
    m = mu_rope * 0.5 * (s[1:-1] + s[2:]) + meters * (mm + vm_lon)
    excess = meters * (vm_lat - vm_lon)
    A = 0.5 * mvl * s[1:-1] + 0.5 * excess
    B = 0.5 * mvl * s[2:] + 0.5 * excess
    thn, thp = th[1:-1], th[2:]
    I = m + A * np.sin(thn) ** 2 + B * np.sin(thp) ** 2
    J = m + A * np.cos(thn) ** 2 + B * np.cos(thp) ** 2
    K = A * np.sin(thn) * np.cos(thn) + B * np.sin(thp) * np.cos(thp)
    D = I * J - K ** 2
    minv = np.stack([np.stack([I / D, -K / D], -1), np.stack([-K / D, J / D], -1)], -2)
    # drag (eqs. 51-54)
    phi = 0.5 * (thn + thp)
    kN, kT = _drag_coeffs(s, meters, meter_axial_drag, d_ft)
    if Vc is not None:
        Vc = np.broadcast_to(np.asarray(Vc, float), (N - 1,)) * current_scale
    else:
        # current at the node depths, from the printed 10-segment page
        src = rs.source if rs.source is not None else rs
        kN10, kT10 = _drag_coeffs(src.s, 1.0, meter_axial_drag)
        phi10 = 0.5 * (src.theta[1:-1] + src.theta[2:])
        Vc10 = current_profile(src, kN10, kT10, phi10)
        Vc = np.interp(rs.x[1:-1], src.x[1:-1], Vc10) * current_scale
    ex = Excitation(height=height, period=period, sense=sense, ramp_periods=ramp_periods)
    return CaseModel(rest=rs, kappa=kap, a=a, b=b, c=c, m=m, A=A, B=B, I=I, J=J, K=K, minv=minv,
                     phi=phi, kN=kN, kT=kT, Vc=Vc, meters_per_node=meters, excitation=ex,
                     node1_higher_order=node1_higher_order, drag=drag, mu_rope=mu_rope,
                     notes={"kappa": kap_note})


# --------------------------------------------------------------------------------------------
# The right-hand side
# --------------------------------------------------------------------------------------------
def excitation(t, ex: Excitation):
    """Buoy displacement (x'_0, y'_0) at time t (broadcast over a batch of heights/periods)."""
    w = 2 * np.pi / ex.period if np.isscalar(ex.period) else ex.omega
    H = ex.height
    r = 1.0
    if ex.ramp_periods and ex.ramp_periods > 0:
        u = t * w / (2 * np.pi * ex.ramp_periods)
        if np.ndim(u) or u < 1.0:
            u = np.clip(u, 0.0, 1.0)
            r = u * u * (3 - 2 * u)                            # smoothstep start-up
    wt = w * t
    x0 = -0.5 * H * np.cos(wt) * r
    y0 = ex.sense * 0.5 * H / ex.ratio * np.sin(wt) * r
    return x0, y0


def tension_perturbation(cm: CaseModel, X, Y):
    """T'_n (n = 1..N) and th'_n from node displacements X, Y (N+1, B): eqs. 44/45, 48-50."""
    rs = cm.rest
    th = rs.theta[1:, None]
    s = rs.s[1:, None]
    dy = Y[:-1] - Y[1:]            # y'_{n-1} - y'_n
    dx = X[1:] - X[:-1]            # x'_n - x'_{n-1}
    sp = dy * np.sin(th) + dx * np.cos(th)                     # eq. 48
    if cm.node1_higher_order:
        sp = sp.copy()
        sp[0] = sp[0] + dy[0] ** 2 / (2 * s[0])                # higher-order term kept for n = 1
    Tp = cm.kappa[1:, None] * sp / s                           # eqs. 44, 45
    thp = (dy * np.cos(th) - dx * np.sin(th)) / s              # eq. 50
    return Tp, thp


def tension_forces(cm: CaseModel, X, Y):
    """Tension forces (Fy, Fx) on the moving nodes, eqs. 73-74 (+ node-1 higher-order terms)."""
    f = cm.fast()
    a, b, c = f["a"], f["b"], f["c"]
    dy = Y[:-1] - Y[1:]            # y'_{n-1} - y'_n
    dx = X[1:] - X[:-1]            # x'_n - x'_{n-1}
    gy = a * dy + b * dx           # y force of segment n on its lower node n   (eq. 74 terms)
    gx = -(b * dy + c * dx)        # x force of segment n on its lower node n   (eq. 73 terms)
    Fy = gy[:-1] - gy[1:]
    Fx = gx[:-1] - gx[1:]
    if cm.node1_higher_order:
        s1, k1, sn1, cs1 = f["s1"], f["kap1"], f["sin1"], f["cos1"]
        dy0, dx0 = dy[0], dx[0]
        extra = k1 * dy0 * dy0 / (2 * s1 * s1)                 # T'_1 part from (y'_0-y'_1)^2/(2 s_1)
        Tp1 = k1 * (dy0 * sn1 + dx0 * cs1) / s1 + extra       # eqs. 48/49 with the retained term
        thp1 = (dy0 * cs1 - dx0 * sn1) / s1                    # eq. 50
        Fy[0] += extra * sn1 + Tp1 * thp1 * cs1                # + T'_1 th'_1 cos th_1 (node-1 y eq.)
        Fx[0] -= extra * cs1
    return Fy, Fx


def drag_perturbation(cm: CaseModel, xd, yd):
    """Q'_x, Q'_y at the moving nodes for node velocities xd, yd (M, B): eqs. 52-60."""
    f = cm.fast()
    sp, cp, Vc = f["sp"], f["cp"], f["Vc"]
    yr = yd - Vc
    VT = yr * sp - xd * cp                                     # eq. 60
    VN = yr * cp + xd * sp
    DN = f["kN"] * np.abs(VN) * VN                             # eq. 53
    DT = f["kT"] * np.abs(VT) * VT                             # eq. 54
    qx = -DN * sp + DT * cp                                    # eq. 52
    qy = -DN * cp - DT * sp
    return qx - f["qx0"], qy - f["qy0"]                        # eqs. 58-59: minus the rest-state drag


def rhs(t, state, cm: CaseModel):
    """Time derivative of the state [x'_1..x'_M, y'_1..y'_M, x._1..x._M, y._1..y._M].

    ``state`` has shape (4M,) or (4M, B) (a batch; the excitation height/period may then be
    arrays of shape (B,)).  Returns an array of the same shape."""
    st = np.asarray(state, float)
    one = st.ndim == 1
    if one:
        st = st[:, None]
    M = cm.M
    xp, yp, xd, yd = st[:M], st[M:2 * M], st[2 * M:3 * M], st[3 * M:]
    x0, y0 = excitation(t, cm.excitation)
    Bn = st.shape[1]
    X = np.empty((M + 2, Bn))
    Y = np.empty((M + 2, Bn))
    X[0], Y[0] = x0, y0                                        # node 0: the buoy ellipse
    X[1:-1], Y[1:-1] = xp, yp
    X[-1], Y[-1] = 0.0, 0.0                                    # node N: the anchor
    Fy, Fx = tension_forces(cm, X, Y)                          # eqs. 68-74
    if cm.drag:
        qx, qy = drag_perturbation(cm, xd, yd)                 # eqs. 52-60
        Fy += qy
        Fx += qx
    f = cm.fast()                                              # eq. 40 with (61), solved for y'', x''
    out = np.empty_like(st)
    out[:M] = xd
    out[M:2 * M] = yd
    out[2 * M:3 * M] = f["m01"] * Fy + f["m11"] * Fx           # x''
    out[3 * M:] = f["m00"] * Fy + f["m01"] * Fx                # y''
    return out[:, 0] if one else out


def linear_operator(cm: CaseModel):
    """The linear tension part of eq. 40 assembled as matrices (for fast integration).

    Returns (L, Minv): with u = [y'_0, y'_1..y'_M, x'_0, x'_1..x'_M] (node 0 = buoy),
    [y''; x''] = L @ u + Minv @ ([Qy'; Qx'] + node-1 higher-order forces).  L = Minv @ Kfull,
    Kfull the tension-force matrix of eqs. 73-74 obtained by probing :func:`tension_forces`."""
    M = cm.M
    lin = replace(cm, node1_higher_order=False)
    n = 2 * M + 2
    U = np.eye(n)
    X = np.concatenate([U[M + 1:M + 2], U[M + 2:], np.zeros((1, n))])
    Y = np.concatenate([U[0:1], U[1:M + 1], np.zeros((1, n))])
    Fy, Fx = tension_forces(lin, X, Y)
    Kfull = np.concatenate([Fy, Fx])                    # (2M, 2M+2)
    Minv = np.linalg.inv(mass_matrix(cm))               # order [y..., x...]
    return Minv @ Kfull, Minv


def _fast_ops(cm: CaseModel) -> dict:
    f = cm.fast()
    if "L" not in f:
        M = cm.M
        f["L"], f["Minv"] = linear_operator(cm)
        f["Minv_c1"] = f["Minv"][:, [0, M]].copy()     # columns of node 1 (y, x)
        sp, cp = np.sin(cm.phi), np.cos(cm.phi)
        Z = np.zeros((M, M))
        # [V_N; V_T] = R @ [x.; y.] - V0                               (eq. 60)
        f["R"] = np.block([[np.diag(sp), np.diag(cp)], [np.diag(-cp), np.diag(sp)]])
        f["V0"] = np.concatenate([cm.Vc * cp, cm.Vc * sp])[:, None]
        f["kNT"] = np.concatenate([cm.kN, cm.kT])[:, None]
        # [Qy; Qx] = Rq @ [D_N; D_T]                                   (eq. 52)
        Rq = np.block([[np.diag(-cp), np.diag(-sp)], [np.diag(-sp), np.diag(cp)]])
        Vs = -f["V0"]
        Q0 = Rq @ (f["kNT"] * np.abs(Vs) * Vs)                          # rest-state drag (eq. 58)
        f["MRq"] = f["Minv"] @ Rq
        f["MQ0"] = f["Minv"] @ Q0
    return f


def rhs_fast(t, state, cm: CaseModel):
    """Same as :func:`rhs`, with the linear part and the drag resolutions pre-assembled as
    matrices (:func:`linear_operator`); about 4x faster for the small arrays involved."""
    f = _fast_ops(cm)
    st = np.asarray(state, float)
    one = st.ndim == 1
    if one:
        st = st[:, None]
    M = cm.M
    ex = cm.excitation
    if np.isscalar(t) and np.ndim(ex.period) == 0:
        # one period (heights may be a batch): the ellipse's phase is one scalar
        w = 2 * math.pi / float(ex.period)
        r = 1.0
        if ex.ramp_periods:
            uu = t / (ex.period * ex.ramp_periods)
            if uu < 1.0:
                uu = max(uu, 0.0)
                r = uu * uu * (3 - 2 * uu)
        x0 = -0.5 * ex.height * math.cos(w * t) * r
        y0 = ex.sense * 0.5 * ex.height / ex.ratio * math.sin(w * t) * r
    else:
        x0, y0 = excitation(t, ex)
    u = np.empty((2 * M + 2, st.shape[1]))
    u[0] = y0
    u[1:M + 1] = st[M:2 * M]
    u[M + 1] = x0
    u[M + 2:] = st[:M]
    acc = f["L"] @ u
    if cm.drag:
        V = f["R"] @ st[2 * M:] - f["V0"]
        acc += f["MRq"] @ (f["kNT"] * np.abs(V) * V) - f["MQ0"]
    if cm.node1_higher_order:
        s1, k1, sn1, cs1 = f["s1"], f["kap1"], f["sin1"], f["cos1"]
        dy0 = u[0] - u[1]
        dx0 = u[M + 2] - u[M + 1]
        extra = k1 * dy0 * dy0 / (2 * s1 * s1)
        Tp1 = k1 * (dy0 * sn1 + dx0 * cs1) / s1 + extra
        thp1 = (dy0 * cs1 - dx0 * sn1) / s1
        acc += f["Minv_c1"] @ np.stack([extra * sn1 + Tp1 * thp1 * cs1, -extra * cs1])
    out = np.empty_like(st)
    out[:M] = st[2 * M:3 * M]
    out[M:2 * M] = st[3 * M:]
    out[2 * M:3 * M] = acc[M:]
    out[3 * M:] = acc[:M]
    return out[:, 0] if one else out


# --------------------------------------------------------------------------------------------
# Diagnostics
# --------------------------------------------------------------------------------------------
def stiffness_matrix(cm: CaseModel) -> np.ndarray:
    """Linear stiffness K (2M x 2M, order [y'_1..y'_M, x'_1..x'_M]) of eqs. 73-74 (F = -K u)."""
    M = cm.M
    Kmat = np.zeros((2 * M, 2 * M))
    for j in range(2 * M):
        u = np.zeros((2 * M, 1))
        u[j] = 1.0
        X = np.concatenate([[[0.0]], u[M:], [[0.0]]])
        Y = np.concatenate([[[0.0]], u[:M], [[0.0]]])
        cm1 = replace(cm, node1_higher_order=False)
        Fy, Fx = tension_forces(cm1, X, Y)
        Kmat[:, j] = -np.concatenate([Fy[:, 0], Fx[:, 0]])
    return Kmat


def mass_matrix(cm: CaseModel) -> np.ndarray:
    """Mass matrix (2M x 2M, order [y..., x...]) of eq. 40."""
    M = cm.M
    Mm = np.zeros((2 * M, 2 * M))
    i = np.arange(M)
    Mm[i, i] = cm.J
    Mm[M + i, M + i] = cm.I
    Mm[i, M + i] = cm.K
    Mm[M + i, i] = cm.K
    return Mm


def natural_frequencies(cm: CaseModel) -> np.ndarray:
    """Undamped natural angular frequencies (rad/s) of the linear model, ascending: the
    generalised symmetric problem K v = w^2 M v through M = L L^T (numpy alone, so a run
    needs no scipy import)."""
    L = np.linalg.cholesky(mass_matrix(cm))
    Li = np.linalg.inv(L)
    A = Li @ stiffness_matrix(cm) @ Li.T
    w2 = np.linalg.eigvalsh(0.5 * (A + A.T))
    return np.sqrt(np.maximum(w2, 0.0))


def energy(cm: CaseModel, state) -> np.ndarray:
    """Kinetic + linear elastic energy (ft lb) of the perturbation (node 0 at rest)."""
    st = np.asarray(state, float)
    if st.ndim == 1:
        st = st[:, None]
    M = cm.M
    u = np.concatenate([st[M:2 * M], st[:M]])
    v = np.concatenate([st[3 * M:], st[2 * M:3 * M]])
    Km, Mm = stiffness_matrix(cm), mass_matrix(cm)
    return 0.5 * np.einsum("ib,ij,jb->b", v, Mm, v) + 0.5 * np.einsum("ib,ij,jb->b", u, Km, u)


# --------------------------------------------------------------------------------------------
# Direct integration to a steady periodic state, and the report's reductions
# --------------------------------------------------------------------------------------------
def stable_step(cm: CaseModel, safety: float = 1.0) -> float:
    """A fixed RK4 step: omega_max dt <= safety and (drag damping rate) dt <= 2 safety.

    The damping rate of node n is estimated as 2 k_n (|V_cn| + buoy speed) / m_n."""
    wmax = float(natural_frequencies(cm)[-1])
    ex = cm.excitation
    vmax = np.max(np.asarray(ex.height, float)) * np.max(ex.omega) / 2
    mn = np.minimum(cm.I, cm.J) - np.abs(cm.K)
    rate = 2 * np.maximum(cm.kN, cm.kT) * (np.abs(cm.Vc) + vmax) / mn if cm.drag else np.zeros(1)
    return safety / max(wmax, 0.5 * float(np.max(rate)), 1e-6)


def rk4(cm: CaseModel, t0, y0, dt, nsteps, record_every=1, f=None):
    """Fixed-step classical RK4; returns (t, Y) with Y of shape (nrec, 4M, B).

    With no ``f``, the loop compiled by numba (:mod:`.native`) where numba is installed and
    the period is one number, else ``rhs_fast`` stage by stage (the reference)."""
    if f is None and np.ndim(cm.excitation.period) == 0:
        from . import native
        if native.available():
            return native.rk4(cm, t0, y0, dt, nsteps, record_every)
    f = f or rhs_fast
    y = np.array(y0, float)
    t = float(t0)
    ts, ys = [t], [y.copy()]
    for k in range(1, nsteps + 1):
        k1 = f(t, y, cm)
        k2 = f(t + dt / 2, y + dt / 2 * k1, cm)
        k3 = f(t + dt / 2, y + dt / 2 * k2, cm)
        k4 = f(t + dt, y + dt * k3, cm)
        y = y + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
        t = t0 + k * dt
        if k % record_every == 0:
            ts.append(t)
            ys.append(y.copy())
    return np.array(ts), np.array(ys)


@dataclass
class PeriodicRun:
    """The last period of a run to a steady periodic state (arrays (nt, M, B) or (nt, N, B))."""
    cm: CaseModel
    t: np.ndarray
    x: np.ndarray      # x'_n, nodes 0..N (nt, N+1, B)
    y: np.ndarray
    xd: np.ndarray     # velocities of nodes 1..N-1
    yd: np.ndarray
    Tp: np.ndarray     # T'_n, segments 1..N (nt, N, B)
    periods: int
    converged: np.ndarray
    change: np.ndarray


def _period_steps(cm: CaseModel, safety=1.0, steps_per_period=None):
    P = float(np.atleast_1d(np.asarray(cm.excitation.period, float))[0])
    dt = stable_step(cm, safety)
    n = max(int(np.ceil(P / dt)), int(steps_per_period or 0), 64)
    return P, n


def run_periodic(cm: CaseModel, method="shooting", max_periods=40, min_periods=None, tol=1e-4,
                 steps_per_period=None, safety=1.0, state0=None, newton_max=8, nrec=256) -> PeriodicRun:
    """Integrate (fixed-step RK4) to the steady periodic state and record its last period.

    method='hb': harmonic balance (:func:`harmonic_balance`, ``steps_per_period`` collocation
    points, default 64) - no time stepping, used for the fits.
    method='shooting' (default): ramp the excitation up (``ramp_periods``), run one more period,
    then solve Phi(z) = z for the state z at the start of a period by Newton's method, the
    Jacobian of the period map Phi by finite differences integrated as one batch (only when
    the base states have not converged); converged when |Phi(z) - z| < tol * (largest node
    displacement).  method='transient': integrate
    period after period until two successive periods agree within ``tol`` (relative).
    A batch of heights (``excitation.height`` an array of shape (B,)) is supported."""
    ex = cm.excitation
    periods = np.atleast_1d(np.asarray(ex.period, float))
    if np.ptp(periods) > 0:
        raise ValueError("a batch must share one period (heights may differ)")
    P, n = _period_steps(cm, safety, steps_per_period)
    dt = P / n
    H = np.atleast_1d(np.asarray(ex.height, float))
    Bn = H.size
    ns = cm.nstate
    M = cm.M
    rec = max(1, n // nrec)
    while n % rec:
        rec -= 1
    y = np.zeros((ns, Bn)) if state0 is None else np.array(state0, float).reshape(ns, -1)
    nramp = int(np.ceil(ex.ramp_periods)) if ex.ramp_periods else 0
    t = 0.0
    k = 0
    conv = np.zeros(Bn, bool)
    change = np.full(Bn, np.inf)
    if method == "transient":
        if min_periods is None:
            min_periods = nramp + 3
        prev = None
        while True:
            ts, ys = rk4(cm, t, y, dt, n, record_every=rec)
            t, y = ts[-1], ys[-1]
            k += 1
            cur = ys[:, :2 * M]
            if prev is not None:
                scale = np.maximum(np.max(np.abs(cur), axis=(0, 1)), 1e-12)
                change = np.max(np.abs(cur - prev), axis=(0, 1)) / scale
                conv = change < tol
                if k >= min_periods and np.all(conv):
                    break
            if k >= max_periods:
                break
            prev = cur
    elif method == "hb":
        return run_hb(cm, nt=steps_per_period)
    elif method == "shooting":
        k0 = nramp + 1
        for _ in range(k0):
            _, ys = rk4(cm, t, y, dt, n, record_every=n)
            t, y = t + P, ys[-1]
        k = k0
        t0 = t                                                    # excitation periodic from here
        cmb = cm.with_excitation(height=np.repeat(H, ns))
        for it in range(newton_max):
            scale = np.maximum(np.max(np.abs(y[:2 * M]), axis=0), 1e-9)        # (B,)
            h = 1e-4 * scale
            # the period map of the base states first: where they have converged, the ns
            # perturbed runs per member (the Jacobian) are not needed (each column of a batch
            # is integrated alone: the base's numbers do not depend on the batch)
            _, ys = rk4(cm, t0, y, dt, n, record_every=n)
            Pb = ys[-1]                                                         # (ns, B)
            F = Pb - y
            k += 1
            change = np.max(np.abs(F[:2 * M]), axis=0) / scale
            conv = change < tol
            if np.all(conv):
                y = Pb
                break
            Z = np.repeat(y[:, :, None], ns, axis=2)                            # (ns, B, ns)
            for j in range(ns):
                Z[j, :, j] += h
            _, ys = rk4(cmb, t0, Z.reshape(ns, Bn * ns), dt, n, record_every=n)
            Pz = ys[-1].reshape(ns, Bn, ns)
            for bb in range(Bn):
                Jm = (Pz[:, bb, :] - Pb[:, bb, None]) / h[bb]                    # dPhi/dz
                y[:, bb] = y[:, bb] - np.linalg.solve(Jm - np.eye(ns), F[:, bb])
        t = t0
        ts, ys = rk4(cm, t, y, dt, n, record_every=rec)
        k += 1
        change = np.max(np.abs(ys[-1][:2 * M] - ys[0][:2 * M]), axis=0) / np.maximum(
            np.max(np.abs(ys[:, :2 * M]), axis=(0, 1)), 1e-12)
        conv = change < max(tol * 10, 1e-3)
    else:
        raise ValueError(method)
    return _record(cm, ts, ys, k, conv, change)


def _fourier_diff(n: int) -> np.ndarray:
    """Spectral differentiation matrix d/dtheta on n equispaced points of [0, 2 pi) (n even)."""
    h = 2 * np.pi / n
    j = np.arange(n)
    dj = j[:, None] - j[None, :]
    with np.errstate(divide="ignore"):
        D = 0.5 * (-1.0) ** dj / np.tan(dj * h / 2)
    D[dj == 0] = 0.0
    return D


def harmonic_balance(cm: CaseModel, nt: int = 64, tol: float = 1e-9, maxiter: int = 40, z0=None):
    """Steady periodic state by time-spectral collocation (harmonic balance), Newton's method.

    The same equations as :func:`rhs` (force form ``Mm u'' = Kint u + Kex e(t) + Q'(u') + E``,
    E the node-1 higher-order forces) are enforced at ``nt`` equispaced instants of one period,
    with u' = D u, u'' = D^2 u from the Fourier differentiation matrix: no time step, no
    transient.  Returns (t, U) with U of shape (nt, 2M) in the order [y'_1..y'_M, x'_1..x'_M].
    Cross-checked against the RK4 shooting solution in the tests."""
    f = _fast_ops(cm)
    M = cm.M
    m2 = 2 * M
    ex = cm.excitation
    P = float(ex.period)
    w = 2 * np.pi / P
    t = np.arange(nt) * P / nt
    x0, y0 = excitation(t, replace(ex, ramp_periods=0.0))
    # tension forces F = Kfull @ [y0, y_1..y_M, x0, x_1..x_M] (probe of tension_forces, linear)
    Kfull = np.linalg.solve(f["Minv"], f["L"])
    iy = np.r_[1:M + 1, M + 2:2 * M + 2]
    Kint = Kfull[:, iy]
    Fex = np.outer(y0, Kfull[:, 0]) + np.outer(x0, Kfull[:, M + 1])   # (nt, 2M)
    Mm = mass_matrix(cm)
    D = w * _fourier_diff(nt)
    D2 = D @ D
    Lin = np.kron(D2, Mm) - np.kron(np.eye(nt), Kint)
    sp, cp = np.sin(cm.phi), np.cos(cm.phi)
    # drag in the [y, x] ordering: V = R2 @ [y.; x.] - V0
    R2 = np.block([[np.diag(cp), np.diag(sp)], [np.diag(sp), np.diag(-cp)]])
    V0 = f["V0"][:, 0]
    kNT = f["kNT"][:, 0]
    Rq = np.block([[np.diag(-cp), np.diag(-sp)], [np.diag(-sp), np.diag(cp)]])
    Q0 = Rq @ (kNT * np.abs(-V0) * -V0)
    k1, s1, sn1, cs1 = f["kap1"], f["s1"], f["sin1"], f["cos1"]

    def resid(z, jac=True):
        U = z.reshape(nt, m2)
        Ud = (D @ U)
        r = (Lin @ z).reshape(nt, m2) - Fex
        Jm = Lin.copy() if jac else None
        if cm.drag:
            V = Ud @ R2.T - V0                                     # (nt, 2M)
            Dg = kNT * np.abs(V) * V
            Q = Dg @ Rq.T - Q0
            r -= Q
            if jac:
                G = 2 * kNT * np.abs(V)                            # dD/dV
                blocks = np.einsum("ik,tk,kj->tij", Rq, G, R2)     # dQ/dv at each instant
                # d(Q_j)/d(U_k) = blocks_j * D_jk
                Jm -= (D[:, None, :, None] * blocks[:, :, None, :]).reshape(nt * m2, nt * m2)
        if cm.node1_higher_order:
            dy = y0 - U[:, 0]
            dx = U[:, M] - x0
            extra = k1 * dy * dy / (2 * s1 * s1)
            Tp1 = k1 * (dy * sn1 + dx * cs1) / s1 + extra
            thp1 = (dy * cs1 - dx * sn1) / s1
            r[:, 0] -= extra * sn1 + Tp1 * thp1 * cs1
            r[:, M] -= -extra * cs1
            if jac:
                dTdy = k1 * sn1 / s1 + k1 * dy / s1 ** 2
                dTdx = k1 * cs1 / s1
                dFy_ddy = k1 * dy / s1 ** 2 * sn1 + cs1 * (dTdy * thp1 + Tp1 * cs1 / s1)
                dFy_ddx = cs1 * (dTdx * thp1 - Tp1 * sn1 / s1)
                dFx_ddy = -k1 * dy / s1 ** 2 * cs1
                idx = np.arange(nt) * m2
                # d/dy1 = -d/ddy, d/dx1 = +d/ddx
                Jm[idx, idx] -= -dFy_ddy
                Jm[idx, idx + M] -= dFy_ddx
                Jm[idx + M, idx] -= -dFx_ddy
        return r.ravel(), Jm

    z = np.zeros(nt * m2) if z0 is None else np.array(z0, float).ravel()
    scale = max(float(np.max(np.abs(Fex))), 1e-9)
    r, Jm = resid(z)
    nr = np.max(np.abs(r))
    it = 0
    for it in range(maxiter):
        if nr <= tol * scale:
            break
        dz = np.linalg.solve(Jm, -r)
        lam = 1.0
        while True:                                                # backtracking line search
            zn = z + lam * dz
            rn, Jn = resid(zn)
            nrn = np.max(np.abs(rn))
            if nrn < nr or lam < 1e-3:
                break
            lam *= 0.5
        z, r, Jm, nr = zn, rn, Jn, nrn
    return t, z.reshape(nt, m2), {"iterations": it, "residual": nr / scale}


def hb_points(period: float) -> int:
    """Default collocation points: a power of two with sampling <= 0.125 s, 32..128."""
    return int(min(128, max(32, 2 ** int(np.ceil(np.log2(period / 0.125))))))


def run_hb(cm: CaseModel, nt: int | None = None, **kw) -> PeriodicRun:
    """:func:`harmonic_balance` for each height of the batch, packed as a PeriodicRun."""
    ex = cm.excitation
    H = np.atleast_1d(np.asarray(ex.height, float))
    M = cm.M
    P = float(np.atleast_1d(np.asarray(ex.period, float))[0])
    nt = int(nt) if nt else hb_points(P)
    w = 2 * np.pi / P
    Dm = w * _fourier_diff(nt)
    ys = np.zeros((nt + 1, cm.nstate, H.size))
    conv = np.zeros(H.size, bool)
    change = np.zeros(H.size)
    z0 = None
    for b, h in enumerate(H):
        t, U, info = harmonic_balance(cm.with_excitation(height=float(h), period=P), nt=nt, **kw)
        Ud = Dm @ U
        st = np.concatenate([U[:, M:], U[:, :M], Ud[:, M:], Ud[:, :M]], axis=1)   # [x, y, x., y.]
        ys[:nt, :, b] = st
        ys[nt, :, b] = st[0]
        conv[b] = info["residual"] < 1e-6
        change[b] = info["residual"]
    ts = np.arange(nt + 1) * P / nt
    return _record(cm, ts, ys, 0, conv, change, steady=True)


def _record(cm, ts, ys, k, conv, change, steady=None):
    M = cm.M
    ex = cm.excitation
    if steady is None:
        steady = ts[0] >= ex.ramp_periods * float(np.atleast_1d(ex.period)[0])
    X0, Y0 = excitation(ts[:, None], replace(ex, ramp_periods=0.0) if steady else ex)
    nt, _, Bn = ys.shape
    X = np.zeros((nt, cm.N + 1, Bn))
    Y = np.zeros_like(X)
    X[:, 0] = np.broadcast_to(X0, (nt, Bn))
    Y[:, 0] = np.broadcast_to(Y0, (nt, Bn))
    X[:, 1:-1] = ys[:, :M]
    Y[:, 1:-1] = ys[:, M:2 * M]
    # every record time at once: nodes first, (time, member) as the columns
    cols = lambda a: a.transpose(1, 0, 2).reshape(cm.N + 1, nt * Bn)  # noqa: E731
    Tp = np.ascontiguousarray(tension_perturbation(cm, cols(X), cols(Y))[0].reshape(
        cm.N, nt, Bn).transpose(1, 0, 2))
    return PeriodicRun(cm=cm, t=ts, x=X, y=Y, xd=ys[:, 2 * M:3 * M], yd=ys[:, 3 * M:], Tp=Tp,
                       periods=k, converged=conv, change=change)


def ellipse(xp, yp):
    """Reduce one closed loop x'(t), y'(t) (one period, uniform samples) to the report's numbers.

    Conventions (checked on Case A, node 1: major axis 50 ft = wave height, angle 0):

    * the principal directions are those of the second moments (covariance) over the period;
    * ``major_axis_ft``/``minor_axis_ft`` are full lengths (peak to peak) of the loop's extent
      along / across the major direction; for a true ellipse these are its axes 2a, 2b;
    * ``angle_deg`` is the major axis measured from the vertical, positive in the sense of the
      rope angle theta (an axis along the rope has angle theta): the axis direction is
      (up, y) = (cos angle, sin angle), folded into (-90, 90];
    * ``ccw`` is True when the loop runs counterclockwise in a picture with y (downstream) to
      the right and up (-x) upward; ``area_ft2`` is the signed area in that picture.
    Also returned: the equivalent-ellipse axes from the second moments (2 sqrt(2 lambda))."""
    up = -np.asarray(xp, float)
    yy = np.asarray(yp, float)
    if up.size > 2 and np.allclose([up[0], yy[0]], [up[-1], yy[-1]], atol=1e-9 * (np.ptp(up) + np.ptp(yy) + 1)):
        up, yy = up[:-1], yy[:-1]
    pu = up - up.mean()
    py = yy - yy.mean()
    C = np.cov(np.stack([pu, py]), bias=True)
    w, V = np.linalg.eigh(C)
    v = V[:, 1]
    ang = np.degrees(np.arctan2(v[1], v[0]))
    if ang > 90:
        ang -= 180
    elif ang <= -90:
        ang += 180
    a = np.radians(ang)
    along = pu * np.cos(a) + py * np.sin(a)
    across = -pu * np.sin(a) + py * np.cos(a)
    ycl = np.append(yy, yy[0])
    ucl = np.append(up, up[0])
    area = 0.5 * np.sum(ycl[:-1] * ucl[1:] - ycl[1:] * ucl[:-1])
    return {"angle_deg": float(ang), "major_axis_ft": float(np.ptp(along)), "minor_axis_ft": float(np.ptp(across)),
            "major_moment_ft": float(2 * np.sqrt(2 * max(w[1], 0))),
            "minor_moment_ft": float(2 * np.sqrt(2 * max(w[0], 0))),
            "ccw": bool(area > 0), "area_ft2": float(area)}


def motions_table(run: PeriodicRun, b: int = 0) -> list[dict]:
    """The report's "Motions of nodes" rows for nodes 1..N-1 of batch member ``b``.

    ``cw`` is True when the loop runs clockwise in the picture with y (downstream) to the right
    and up upward (the report: "Rotation of nodes counterclockwise except when X is shown").
    ``cw_vs_buoy`` is True when a node's sense is opposite to the buoy ellipse's.  (The nodes'
    sense is set by the rope dynamics, not by the buoy's small horizontal motion: with either
    buoy sense, node 1 of Case A runs counterclockwise, as in the report's table.)"""
    rs = run.cm.rest
    ang = rs.node_rope_angle_deg()
    buoy = ellipse(run.x[:, 0, b], run.y[:, 0, b])
    rows = []
    for n in range(1, rs.segments):
        e = ellipse(run.x[:, n, b], run.y[:, n, b])
        rows.append({"node": n, "rope_angle_deg": float(ang[n - 1]), "major_axis_angle_deg": e["angle_deg"],
                     "major_axis_ft": e["major_axis_ft"], "minor_axis_ft": e["minor_axis_ft"],
                     "cw": not e["ccw"], "cw_vs_buoy": e["ccw"] != buoy["ccw"],
                     "major_moment_ft": e["major_moment_ft"], "minor_moment_ft": e["minor_moment_ft"]})
    return rows


def tension_table(run: PeriodicRun, b: int = 0, which=None) -> list[dict]:
    """Top / middle / bottom tension rows (lb): mean, min, max, amplitude = (max - min)/2.

    top = segment 1 (the report's T_1), bottom = segment N (at the anchor), middle = segment
    ceil(N/2) (segment 5 of 10, 2 of 4); the total tension is T_n (rest) + T'_n."""
    rs = run.cm.rest
    N = rs.segments
    which = which or {"top": 1, "middle": (N + 1) // 2, "bottom": N}
    rows = []
    for name, n in which.items():
        Tt = rs.T[n] + run.Tp[:, n - 1, b]
        rows.append({"position": name, "segment": n, "rest_lb": float(rs.T[n]), "mean_lb": float(Tt.mean()),
                     "min_lb": float(Tt.min()), "max_lb": float(Tt.max()),
                     "amplitude_lb": float((Tt.max() - Tt.min()) / 2), "slack": bool(Tt.min() <= 0.0)})
    return rows


# --------------------------------------------------------------------------------------------
# Slack rope: the perturbation equations hold only while every segment stays in tension
# --------------------------------------------------------------------------------------------
def slack_segments(run: PeriodicRun, b: int = 0) -> list[dict]:
    """Segments whose total tension ``T_n + T'_n`` goes through zero during the recorded period.

    A rope cannot push: where the total tension would fall below zero the rope goes slack, and
    the perturbation equations (a linear tension law about the rest state, docs/phase2-model.md)
    no longer describe it; the motions computed there are not valid. Returns
    ``[{"segment": n, "min_lb": least total tension, "nodes": (n - 1, n)}]``, top to bottom."""
    rs = run.cm.rest
    out = []
    for n in range(1, rs.segments + 1):
        tmin = float(rs.T[n] + np.min(run.Tp[:, n - 1, b]))
        if tmin <= 0.0:
            out.append({"segment": n, "min_lb": tmin, "nodes": (n - 1, n)})
    return out


def mark_slack(run: PeriodicRun, motions: list, tensions: list, b: int = 0) -> list[dict]:
    """Set ``slack`` on the motion rows of the nodes at either end of a slack segment and on
    the tension rows of a slack segment; return :func:`slack_segments`."""
    slack = slack_segments(run, b)
    nodes = {n for s in slack for n in s["nodes"]}
    segs = {s["segment"] for s in slack}
    for r in motions:
        r["slack"] = r["node"] in nodes
    for r in tensions:
        r["slack"] = r["segment"] in segs
    return slack


def slack_text(slack: list[dict]) -> str:
    """One sentence for a summary: which segments go slack and that the result is not valid."""
    if not slack:
        return ""
    segs = ", ".join(str(s["segment"]) for s in slack)
    nodes = sorted({n for s in slack for n in s["nodes"]})
    low = min(slack, key=lambda s: s["min_lb"])
    return (f"SLACK ROPE: the total tension goes through zero in segment(s) {segs} (least "
            f"{low['min_lb']:.0f} lb, segment {low['segment']}); the perturbation result is not "
            f"valid there (nodes {', '.join(str(n) for n in nodes)})")


# --------------------------------------------------------------------------------------------
# Comparison with the report's "Motions of nodes" (node_motions.csv)
# --------------------------------------------------------------------------------------------
def load_node_motions(case=None, path=None) -> list[dict]:
    """Rows of ``node_motions.csv`` (numbers as floats, NaN where empty)."""
    import csv
    from .rest_state import data_dir
    path = Path(path) if path else data_dir() / "node_motions.csv"
    out = []
    with open(path, newline="") as fh:
        for r in csv.DictReader(fh):
            if case and r["case"] != case:
                continue
            row = {"case": r["case"], "node": int(r["node"]), "cw": r["cw"].strip().upper() == "X",
                   "flag": r["flag"]}
            for k in ("wave_height_ft", "wave_period_s", "rope_angle_deg", "major_axis_angle_deg",
                      "major_axis_ft", "minor_axis_ft"):
                try:
                    row[k] = float(r[k])
                except ValueError:
                    row[k] = float("nan")
            out.append(row)
    return out


def simulate_runs(cm: CaseModel, combos, **kw) -> dict:
    """Motion and tension tables for (height, period) combos; heights of one period are batched."""
    by_p = {}
    for H, P in combos:
        by_p.setdefault(float(P), []).append(float(H))
    out = {}
    for P, Hs in sorted(by_p.items()):
        run = run_periodic(cm.with_excitation(height=np.array(Hs), period=P), **kw)
        for b, H in enumerate(Hs):
            out[(H, P)] = {"motions": motions_table(run, b), "tensions": tension_table(run, b),
                           "converged": bool(run.converged[b])}
    return out


def compare_case(case, cm: CaseModel | None = None, runs=None, periods=None, **kw) -> dict:
    """Model vs. node_motions.csv for one case.

    Returns per-row comparisons and the summary the acceptance uses: the median relative
    error of the major axes (rows with a legible, non-zero, unflagged-suspect major axis), the
    median absolute error of the minor axes (ft), sense agreement."""
    ref = load_node_motions(case)
    if not ref:
        raise KeyError(f"no node motions for case {case}")
    if periods is not None:
        ref = [r for r in ref if r["wave_period_s"] in set(float(p) for p in periods)]
    cm = cm or build_case_model(case)
    combos = sorted({(r["wave_height_ft"], r["wave_period_s"]) for r in ref})
    runs = runs or simulate_runs(cm, combos, **kw)
    rows = []
    for r in ref:
        sim = runs[(r["wave_height_ft"], r["wave_period_s"])]["motions"][r["node"] - 1]
        rows.append({**r, "sim_major_ft": sim["major_axis_ft"], "sim_minor_ft": sim["minor_axis_ft"],
                     "sim_angle_deg": sim["major_axis_angle_deg"], "sim_cw": sim["cw"]})
    use = [x for x in rows if np.isfinite(x["major_axis_ft"]) and x["major_axis_ft"] > 0
           and "suspect:major" not in x["flag"]]
    rel = np.array([x["sim_major_ft"] / x["major_axis_ft"] - 1 for x in use])
    mins = [x for x in rows if np.isfinite(x["minor_axis_ft"])]
    dmin = np.array([x["sim_minor_ft"] - x["minor_axis_ft"] for x in mins])
    rmin = np.array([(x["sim_minor_ft"] - x["minor_axis_ft"]) /
                     max(x["minor_axis_ft"], 0.1 * np.nan_to_num(x["major_axis_ft"]), 0.05) for x in mins])
    sense = [x["sim_cw"] == x["cw"] for x in rows]
    return {"case": case, "rows": rows, "runs": runs,
            "major_median_rel_err": float(np.median(np.abs(rel))),
            "major_median_bias": float(np.median(rel)),
            "major_rms_log": float(np.sqrt(np.mean(np.log1p(rel) ** 2))),
            "minor_median_abs_err_ft": float(np.median(np.abs(dmin))),
            "minor_median_rel_err": float(np.median(np.abs(rmin))),
            "minor_median_bias_ft": float(np.median(dmin)),
            "sense_agreement": float(np.mean(sense)), "n_major": len(use), "n_minor": len(mins)}
