"""Phase I of TR65-79: the static equilibrium curve of a buoy mooring rope.

This module implements the lumped-parameter static equations of the report's Appendix
("Solution of the equilibrium curve of a buoy mooring rope", eqs 1-20) exactly as the Phase I
analog patch (Figure 24) computes them, with numpy, and solves them directly (no analog
computer) so that the patch and the printed pages can be checked against it.

Geometry and notation (Figures 20-22)
-------------------------------------
* Nodes ``n = 0..N`` (N = 10 segments in the static study). Node 0 is the buoy at the surface,
  node N is at the anchor depth. ``x`` is depth, positive downward; ``y`` is the horizontal
  offset from the point above the anchor, positive in the direction of the current (the rope
  leans downstream, ``y_0 > y_1 > ... > y_N = 0``).
* The depths are held fixed (the report's grids, :data:`GRIDS`); the segments lengthen freely.
  Segment ``n`` (``n = 1..N``) joins nodes ``n-1`` and ``n``: ``dh_n = x_n - x_{n-1}``,
  ``dy_n = y_{n-1} - y_n``, length ``s_n = sqrt(dh_n^2 + dy_n^2)`` (eq 7), angle from the vertical
  ``tan th_n = dy_n / dh_n`` (eq 5). ``T_n`` is the tension of the (massless) segment ``n``.

Forces (static: accelerations and velocities vanish)
----------------------------------------------------
* Weight at node n (eq 6): ``W_n = 1/2 (s_n w_n + s_{n+1} w_{n+1}) + W_obj,n`` (``s_0 = s_{N+1} = 0``),
  ``w`` the rope weight in water per foot, ``W_obj`` a current meter's wet weight (30 lb at
  nodes 1..N-1, none at the buoy and anchor).
* Normal drag only (tangential drag neglected). The drag of segment n standing vertical is
  ``D'_n = int 1/2 rho V_c(x)^2 d C_D dx`` over its depth interval (eq 11); inclined it is
  ``D_n = D'_n cos th_n`` (eqs 10-12: ``(V cos th)^2`` per foot of rope over ``dx / cos th`` feet).
  It acts normal to the segment, towards +y and +x (downstream and down): horizontal
  ``D_n cos th_n = D'_n cos^2 th_n``, vertical ``D_n sin th_n = D'_n sin th_n cos th_n`` (eq 13-14).
  The Appendix's eq 9 prints a minus sign before the first term of ``Q_xn``; the geometry (and
  eq 16, where ``Q_x0`` adds to the weight) says both terms push down, and that is what is
  implemented (``Q_xn`` positive = downward).
* The drag is split at the segment midpoint (eq 8): ``a_n D'_n`` acts at node n-1 and
  ``(1 - a_n) D'_n`` at node n. A current meter at node k (eq 15) adds half its drag to each
  adjacent segment end, with ``cos^2 th ~ 0.866 cos th`` (constant 30-degree tilt) so that it has
  the same form as rope drag: ``D'_kCM = 1/2 rho (0.866) V_c(x_k)^2 C_D,CM d_CM l_CM``, with half in
  the lower end of segment k and half in the upper end of segment k+1 (the ``a_n`` of the
  Appendix, eq following 15). This module carries the two halves directly:
  ``U_n = a_n D'_n,total`` (upper end of segment n) and ``L_n = (1 - a_n) D'_n,total``.
  Then (eq 13 with meter drag)::

      Q_yn = L_n cos^2 th_n + U_{n+1} cos^2 th_{n+1}
      Q_xn = L_n sin th_n cos th_n + U_{n+1} sin th_{n+1} cos th_{n+1}    (L_0 = U_{N+1} = 0)

Equilibrium
-----------
* Tension chain (eqs 3-4), with ``T_1`` (the tension at the midpoint of segment 1, the chosen
  input) given: ``T_1 cos th_1`` and ``T_1 sin th_1`` from the resolver on ``(y_0 - y_1, dh_1)``;
  ``T_{n+1} cos th_{n+1} = T_n cos th_n - W_n - Q_xn`` (n = 1..N-1) and
  ``T_{n+1} sin th_{n+1} = [T_n cos th_n - W_n - Q_xn] tan th_{n+1}``.
* Horizontal balance, eq 1 with zero acceleration, one equation per free node:
  node 0 (buoy plus the upper half of segment 1, eq 16): ``F_0 = -T_1 sin th_1 + Q_y0 + D_B``;
  nodes 1..N-1: ``F_n = T_n sin th_n - T_{n+1} sin th_{n+1} + Q_yn``. ``y_N = 0``.
  (The vertical balances, eqs 2-3, are satisfied by construction: the depths are held and the
  buoyancy adjusts, ``B = T_1 cos th_1 + Q_x0 + W_0``.)
* Buoy (eqs 17-18): ``T_0 sin th_0 = D_B = T_1 sin th_1 - Q_y0``,
  ``T_0 cos th_0 = B = T_1 cos th_1 + Q_x0 + W_0``.
* Anchor (eqs 19-20): ``T_A sin th_A = T_N sin th_N + Q_yN`` (holding power H),
  ``T_A cos th_A = T_N cos th_N - (Q_xN + W_N)`` (negative buoyancy U).

Because the node depths are fixed and only ``y_N`` is constrained, the equations can be marched
from the buoy down: eq 16 gives ``th_1`` from ``T_1``, then each node's balance gives
``th_{n+1}`` in closed form up to one scalar root (:func:`march`). :func:`solve` is the direct
equilibrium solver the brief asks for: Newton on ``F(y_0..y_{N-1}) = 0`` with a finite-difference
Jacobian, started from the march (or any guess); both agree to round-off.

The "pot settings" (everything the analog patch holds on coefficient potentiometers) are kept
in :class:`Coefficients`, built from a :class:`Case` and the fitted constants by
:func:`coefficients`. A pot left from the set-up of another depth is represented by building the
coefficients with ``carryover`` (see :func:`coefficients` and ``docs/phase1-constants.md``).

Public API (what a patch generator uses)::

    consts = load_constants()                          # analogsim/mooring/data/constants.yaml
    case = Case("STEEL", 0.5, 3, 18000, 10000)
    coef = coefficients(case, consts)                  # pot-level quantities per segment/node
    sol = solve(coef, case.t1_lb)                      # Newton on eq 1; sol.y, sol.forces
    tab = reduce_table(sol)                            # the printed page's columns
    sol = solve_case(case, consts)                     # the three steps above in one call
    t_min = tangency_tension(coef, case.t1_lb)         # lowest T1 with an equilibrium

Units: feet, pounds, seconds, knots for current speeds (converted with :data:`KNOT_FT_S`).
"""
from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Mapping

import numpy as np

#: Feet per second in one knot (international knot, 1852 m/h).
KNOT_FT_S = 1852.0 / 0.3048 / 3600.0

#: Node depth grids of the printed static solutions (constants.md): feet.
GRIDS = {
    18000: (0, 300, 1500, 3000, 6000, 9000, 12000, 15000, 16500, 17700, 18000),
    6000: (0, 100, 500, 1000, 2000, 3000, 4000, 5000, 5500, 5900, 6000),
    1800: (0, 30, 150, 300, 600, 900, 1200, 1500, 1650, 1770, 1800),
}

#: Default location of the fitted constants.
CONSTANTS_PATH = Path(__file__).with_name("data") / "constants.yaml"


class StaticsError(ValueError):
    """No static equilibrium for the given settings (e.g. the rope would lie on the bottom)."""


# ----------------------------------------------------------------------------------------------
# Current profiles
# ----------------------------------------------------------------------------------------------

@dataclass(frozen=True)
class CurrentProfile:
    """Piecewise-linear current speed ``V_c(x)`` in knots against depth in feet.

    ``depth_ft`` must be non-decreasing; a repeated depth makes a step. Beyond the last knot the
    last speed holds. :meth:`integral_v2` integrates ``V^2`` exactly (ft^3/s^2).
    """

    depth_ft: tuple
    speed_kn: tuple

    def __post_init__(self):
        d = np.asarray(self.depth_ft, float)
        v = np.asarray(self.speed_kn, float)
        if d.ndim != 1 or d.shape != v.shape or d.size < 1:
            raise ValueError("current profile: depth_ft and speed_kn must be equal-length lists")
        if np.any(np.diff(d) < 0):
            raise ValueError("current profile: depths must be non-decreasing")

    def speed(self, x):
        """Speed in knots at depth(s) ``x`` (ft); right-continuous at a step."""
        d = np.asarray(self.depth_ft, float)
        v = np.asarray(self.speed_kn, float)
        x = np.asarray(x, float)
        # right-continuous interpolation: at a repeated depth take the deeper knot's value
        idx = np.clip(np.searchsorted(d, x, side="right") - 1, 0, d.size - 1)
        nxt = np.clip(idx + 1, 0, d.size - 1)
        span = d[nxt] - d[idx]
        t = np.where(span > 0, (x - d[idx]) / np.where(span > 0, span, 1.0), 0.0)
        t = np.clip(t, 0.0, 1.0)
        out = v[idx] + t * (v[nxt] - v[idx])
        out = np.where(x < d[0], v[0], out)
        return out

    def _cumulative(self, x):
        """``F(x) = int_{d_0}^{x} V^2 dx`` in kn^2 ft (exact for piecewise-linear V)."""
        d = np.asarray(self.depth_ft, float)
        v = np.asarray(self.speed_kn, float)
        x = np.asarray(x, float)
        L = np.diff(d)
        dv = np.diff(v)
        piece = L * (v[:-1] ** 2 + v[:-1] * dv + dv ** 2 / 3.0)       # full pieces
        cum = np.concatenate([[0.0], np.cumsum(piece)])
        idx = np.clip(np.searchsorted(d, x, side="right") - 1, 0, d.size - 1)
        out = cum[idx]
        inside = idx < d.size - 1
        j = np.where(inside, idx, 0)
        Lj = np.where(inside, L[j] if L.size else 0.0, 1.0)
        Lj = np.where(Lj > 0, Lj, 1.0)
        t = np.clip((x - d[idx]) / Lj, 0.0, 1.0)
        v0 = v[idx]
        dvj = np.where(inside, dv[j] if dv.size else 0.0, 0.0)
        part = Lj * (v0 ** 2 * t + v0 * dvj * t ** 2 + dvj ** 2 * t ** 3 / 3.0)
        part = np.where(inside, part, (x - d[-1]) * v[-1] ** 2)
        out = out + part
        out = np.where(x < d[0], -(d[0] - x) * v[0] ** 2, out)
        return out

    def integral_v2(self, a, b):
        """``int_a^b V_c(x)^2 dx`` in ft^3/s^2 (speeds converted from knots)."""
        return (self._cumulative(b) - self._cumulative(a)) * KNOT_FT_S ** 2


# ----------------------------------------------------------------------------------------------
# Constants
# ----------------------------------------------------------------------------------------------

@dataclass
class Constants:
    """Model constants: stated ones (report) and fitted ones (``constants.yaml``).

    ``ropes`` maps a rope key (``"STEEL_0.5"``) to ``{"diameter_in", "strength_lb",
    "weight_lb_ft"}``; ``currents`` maps a basic profile (``"A"``, ``"B"``) to a
    :class:`CurrentProfile`; ``profiles`` maps a current profile number (2-5) to
    ``{"basic", "skin_kn", "wind_kn"}``; ``buoy_drag`` is the fitted buoy-drag model (see
    :func:`buoy_drag`); ``carryover`` lists pot settings left from another depth's set-up.
    """

    rho: float = 1.99
    cd_rope: float = 1.8
    meter: dict = field(default_factory=lambda: dict(
        length_in=50.0, diameter_in=7.0, wet_weight_lb=30.0, cd_lateral=0.8, cos_factor=0.866))
    ropes: dict = field(default_factory=dict)
    currents: dict = field(default_factory=dict)
    profiles: dict = field(default_factory=dict)
    buoy_drag: dict = field(default_factory=dict)
    carryover: dict = field(default_factory=dict)
    grids: dict = field(default_factory=lambda: {k: tuple(v) for k, v in GRIDS.items()})
    print_length_factors: dict = field(default_factory=dict)
    raw: dict = field(default_factory=dict)

    def rope(self, material, diameter_in):
        key = rope_key(material, diameter_in)
        try:
            return self.ropes[key]
        except KeyError:
            raise KeyError(f"no rope constants for {key}; known: {sorted(self.ropes)}") from None

    def current(self, profile):
        basic = self.profiles[int(profile)]["basic"]
        return self.currents[basic]


def rope_key(material, diameter_in):
    """``("steel", 0.5) -> "STEEL_0.5"``."""
    return f"{str(material).upper()}_{float(diameter_in):g}"


def constants_from_dict(data: Mapping[str, Any]) -> Constants:
    """Build :class:`Constants` from the parsed ``constants.yaml`` mapping."""
    c = Constants()
    c.raw = dict(data)
    water = data.get("water", {})
    c.rho = float(water.get("rho_slug_ft3", c.rho))
    c.cd_rope = float(data.get("rope_drag", {}).get("cd_normal", c.cd_rope))
    if "meter" in data:
        c.meter = {**c.meter, **{k: float(v) for k, v in data["meter"].items()
                                 if isinstance(v, (int, float))}}
    for key, r in data.get("ropes", {}).items():
        c.ropes[key] = {k: float(v) for k, v in r.items() if isinstance(v, (int, float))}
    for key, prof in data.get("currents", {}).items():
        c.currents[key] = CurrentProfile(tuple(float(v) for v in prof["depth_ft"]),
                                         tuple(float(v) for v in prof["speed_kn"]))
    for key, p in data.get("profiles", {}).items():
        c.profiles[int(key)] = dict(p)
    c.buoy_drag = dict(data.get("buoy_drag", {}))
    c.carryover = dict(data.get("carryover", {}))
    if "grids" in data:
        c.grids = {int(k): tuple(float(x) for x in v) for k, v in data["grids"].items()}
    c.print_length_factors = {int(k): float(v) for k, v in
                              data.get("print_length_factors", {}).items()}
    return c


def load_constants(path=None) -> Constants:
    """Read ``constants.yaml`` (default: the package's fitted constants)."""
    import yaml
    path = Path(path) if path else CONSTANTS_PATH
    with open(path) as fh:
        return constants_from_dict(yaml.safe_load(fh))


# ----------------------------------------------------------------------------------------------
# Case and pot-level coefficients
# ----------------------------------------------------------------------------------------------

@dataclass(frozen=True)
class Case:
    """One static case: rope, current profile (2-5), water depth, T1 (lb), segments."""

    material: str
    diameter_in: float
    profile: int
    depth_ft: float
    t1_lb: float
    segments: int = 10

    @property
    def rope(self):
        return rope_key(self.material, self.diameter_in)


@dataclass
class Coefficients:
    """Everything the Phase I patch holds on pots, in engineering units.

    Arrays may carry leading batch axes (``(..., N)`` per segment, ``(..., N+1)`` per node).

    * ``x``: node depths (N+1); ``dh``: segment depth spans (N).
    * ``w``: rope weight in water per foot, per segment (N) - a per-segment array so that a
      weight pot left from another set-up can be represented.
    * ``w_obj``: lumped object (current meter) wet weight at each node (N+1).
    * ``U``, ``L``: normal-drag integrals of the upper and lower half of each vertical segment,
      meter halves included (N); ``U_n = a_n D'_n,total``, ``L_n = (1 - a_n) D'_n,total`` (lb).
    * ``d_b``: buoy drag D_B (lb), horizontal, at node 0.
    * ``meta``: provenance (case, carry-over applied, ...).
    """

    x: np.ndarray
    dh: np.ndarray
    w: np.ndarray
    w_obj: np.ndarray
    U: np.ndarray
    L: np.ndarray
    d_b: Any
    meta: dict = field(default_factory=dict)
    #: sign of the lower-half term of Q_xn. +1 is the geometry (both halves push down); -1 is
    #: eq 9 as printed in the Appendix, kept only to test that reading against the pages.
    qx_lower_sign: float = 1.0

    @property
    def nseg(self):
        return self.dh.shape[-1]

    def replace(self, **kw):
        return dataclasses.replace(self, **kw)


def rope_drag_per_v2(constants: Constants, diameter_in):
    """``1/2 rho d C_D``: rope normal drag per foot per (ft/s)^2 (lb s^2/ft^3)."""
    return 0.5 * constants.rho * (diameter_in / 12.0) * constants.cd_rope


def meter_drag_per_v2(constants: Constants):
    """``1/2 rho (0.866) C_D,CM d_CM l_CM`` (eq 15, 30-degree-tilt approximation), lb/(ft/s)^2."""
    m = constants.meter
    area = (m["diameter_in"] / 12.0) * (m["length_in"] / 12.0)
    return 0.5 * constants.rho * m.get("cos_factor", 0.866) * m["cd_lateral"] * area


def drag_halves(x, current: CurrentProfile, rope_k, meter_k, meter_nodes):
    """Upper/lower half drag integrals ``U_n``, ``L_n`` of each vertical segment (eqs 11, 15).

    ``rope_k`` = 1/2 rho d C_D; ``meter_k`` = meter drag per (ft/s)^2; ``meter_nodes`` a boolean
    (N+1) mask of the nodes carrying a meter (weight of the meter is separate).
    """
    x = np.asarray(x, float)
    top, bot = x[:-1], x[1:]
    mid = 0.5 * (top + bot)
    U = rope_k * current.integral_v2(top, mid)
    L = rope_k * current.integral_v2(mid, bot)
    vm = current.speed(x) * KNOT_FT_S
    dcm = np.where(np.asarray(meter_nodes, bool), meter_k * vm ** 2, 0.0)
    U = U + 0.5 * dcm[:-1]      # meter at node n-1: half on the upper end of segment n
    L = L + 0.5 * dcm[1:]       # meter at node n: half on the lower end of segment n
    return U, L


def grid(depth_ft, constants: Constants | None = None):
    """The fixed node depths for a water depth (ft), 11 nodes."""
    grids = constants.grids if constants is not None else GRIDS
    key = int(round(float(depth_ft)))
    if key in grids:
        return np.asarray(grids[key], float)
    # any other depth: the 18,000-ft grid scaled (the 6,000 and 1,800 grids are exactly so)
    return np.asarray(GRIDS[18000], float) * (float(depth_ft) / 18000.0)


def buoy_drag(case: Case, constants: Constants):
    """Buoy drag D_B (lb) for a case, from the fitted ``buoy_drag`` model in the constants.

    Look-up order: an explicit ``groups`` entry keyed ``"<profile>/<rope>/<depth>"`` (fitted on
    the printed pages of that group); otherwise the model
    ``D_B = ratio[profile] * S_eff(rope) * depth_factor[profile][depth]`` documented in
    ``docs/phase1-constants.md`` (``S_eff`` the effective rope strength the buoy-drag pot was
    computed from).
    """
    bd = constants.buoy_drag
    depth = int(round(case.depth_ft))
    gkey = f"{int(case.profile)}/{case.rope}/{depth}"
    groups = bd.get("groups", {})
    if gkey in groups:
        g = groups[gkey]
        return float(g["d_b_lb"] if isinstance(g, Mapping) else g)
    model = bd.get("model", {})
    if not model:
        raise KeyError(f"no buoy drag for {gkey} and no buoy-drag model in the constants")
    ratio = float(model["ratio"][int(case.profile)] if isinstance(model["ratio"], Mapping)
                  else model["ratio"])
    s_eff = model.get("strength_lb", {}).get(case.rope)
    if s_eff is None:
        s_eff = constants.rope(case.material, case.diameter_in)["strength_lb"]
    fac = model.get("depth_factor", {})
    f = fac.get(int(case.profile), fac.get(str(case.profile), {})) if fac else {}
    if isinstance(f, Mapping):
        f = f.get(depth, f.get(str(depth), 1.0))
    return ratio * float(s_eff) * float(f)


def coefficients(case: Case, constants: Constants, *, d_b=None, carryover=None,
                 segments=None) -> Coefficients:
    """Pot-level coefficients of a case (eqs 6, 11, 15 and the buoy drag).

    ``d_b`` overrides the buoy drag. ``carryover`` (default: the constants' ``carryover`` list
    entries matching this case) applies pot settings left from the set-up of another depth:
    each entry ``{"quantity": "weight", "applies": {...}, "factor": f}`` scales the named pot
    quantity (``weight``, ``drag``, ``buoy_drag``) by ``f`` (for a per-foot pot set for depth
    ``D_s`` and used at depth ``D`` with lengths scaled by depth, ``f = D_s / D``).
    ``segments`` must be 10 (the static study); the 4-segment rest state is derived from the
    10-segment shape by :func:`four_segment_state`.
    """
    nseg = int(segments or case.segments or 10)
    if nseg != 10:
        raise ValueError("static solutions use 10 segments; use four_segment_state() for 4")
    x = grid(case.depth_ft, constants)
    dh = np.diff(x)
    rope = constants.rope(case.material, case.diameter_in)
    w = np.full(nseg, float(rope["weight_lb_ft"]))
    w_obj = np.zeros(nseg + 1)
    w_obj[1:-1] = constants.meter["wet_weight_lb"]
    meter_nodes = np.zeros(nseg + 1, bool)
    meter_nodes[1:-1] = True
    U, L = drag_halves(x, constants.current(case.profile), rope_drag_per_v2(constants,
                       case.diameter_in), meter_drag_per_v2(constants), meter_nodes)
    db = buoy_drag(case, constants) if d_b is None else float(d_b)
    applied = []
    entries = carryover if carryover is not None else constants.carryover.get("entries", [])
    for e in entries:
        if not _applies(e.get("applies", {}), case):
            continue
        q, f = e["quantity"], float(e["factor"])
        if q == "weight":
            w = w * f
        elif q == "drag":
            U, L = U * f, L * f
        elif q == "buoy_drag":
            db = db * f
        else:
            raise ValueError(f"unknown carry-over quantity {q!r}")
        applied.append(dict(e))
    return Coefficients(x=x, dh=dh, w=w, w_obj=w_obj, U=U, L=L, d_b=db,
                        meta=dict(case=case, carryover=applied))


def _applies(cond: Mapping, case: Case):
    for k, v in cond.items():
        val = {"depth_ft": int(round(case.depth_ft)), "material": case.material.upper(),
               "profile": int(case.profile), "rope": case.rope,
               "diameter_in": float(case.diameter_in)}[k]
        vs = v if isinstance(v, (list, tuple)) else [v]
        vs = [str(s).upper() if isinstance(s, str) else s for s in vs]
        if val not in vs:
            return False
    return True


# ----------------------------------------------------------------------------------------------
# The equations
# ----------------------------------------------------------------------------------------------

def forces(y, coef: Coefficients, t1):
    """All Phase I quantities for node offsets ``y`` (..., N+1) and tension ``t1``.

    Vectorised over leading axes of ``y`` (and of the coefficients / ``t1`` by broadcasting).
    Returns a dict of arrays: per segment (index n-1 for segment n) ``dy, s, cos, sin, tan,
    H, V, T`` (``H = T sin th``, ``V = T cos th``); per node (index n) ``Qy, Qx, W``;
    ``residual`` (N, eq 1 at nodes 0..N-1); buoy ``H0, V0`` (eq 18) and anchor ``HA, VA``
    (eqs 19-20).
    """
    y = np.asarray(y, float)
    dh = coef.dh
    dy = y[..., :-1] - y[..., 1:]                                  # eq 5 numerator
    s = np.sqrt(dh ** 2 + dy ** 2)                                 # eq 7
    c, sn = dh / s, dy / s
    # drag components at the segment ends (eqs 12-14 with meter drag)
    yu, yl = coef.U * c ** 2, coef.L * c ** 2
    xu, xl = coef.U * sn * c, coef.qx_lower_sign * coef.L * sn * c
    zero = np.zeros_like(yl[..., :1])
    Qy = np.concatenate([zero, yl], -1) + np.concatenate([yu, zero], -1)
    Qx = np.concatenate([zero, xl], -1) + np.concatenate([xu, zero], -1)
    ws = coef.w * s
    W = 0.5 * (np.concatenate([zero, ws], -1) + np.concatenate([ws, zero], -1)) + coef.w_obj
    # tension chain (eqs 3-4): V_1 = T1 cos th_1, V_{n+1} = V_n - W_n - Q_xn
    t1 = np.asarray(t1, float)[..., None]
    V1 = t1 * c[..., :1]
    drop = np.cumsum((W + Qx)[..., 1:-1], -1)                      # nodes 1..N-1
    V = np.concatenate([V1, V1 - drop], -1)
    H = V * (dy / dh)
    T = np.hypot(H, V)
    inner = H[..., :-1] - H[..., 1:] + Qy[..., 1:-1]
    top = -H[..., :1] + Qy[..., :1] + np.asarray(coef.d_b, float)[..., None]
    res = np.concatenate([np.broadcast_to(top, inner.shape[:-1] + (1,)), inner], -1)
    return dict(dy=dy, s=s, cos=c, sin=sn, tan=dy / dh, H=H, V=V, T=T, Qy=Qy, Qx=Qx, W=W,
                residual=res,
                H0=H[..., 0] - Qy[..., 0], V0=V[..., 0] + Qx[..., 0] + W[..., 0],
                HA=H[..., -1] + Qy[..., -1], VA=V[..., -1] - W[..., -1] - Qx[..., -1])


def residual(y_free, coef: Coefficients, t1):
    """Eq 1 (zero acceleration) at nodes 0..N-1 for free offsets ``y_0..y_{N-1}`` (y_N = 0)."""
    y_free = np.asarray(y_free, float)
    y = np.concatenate([y_free, np.zeros(y_free.shape[:-1] + (1,))], -1)
    return forces(y, coef, t1)["residual"]


def _top_angle(t1, d_b, U1, strict=True):
    """Eq 16 horizontal: ``T1 sin th1 = D_B + U_1 cos^2 th1`` -> ``tan th1``."""
    t1 = np.asarray(t1, float)
    U1 = np.asarray(U1, float)
    rhs = np.asarray(d_b, float)
    # U s^2 + T s - (D_B + U) = 0, s = sin th1 (stable form of the positive root)
    disc = np.sqrt(t1 ** 2 + 4.0 * U1 * (rhs + U1))
    sn = 2.0 * (rhs + U1) / (t1 + disc)
    if strict and np.any(sn >= 1.0):
        raise StaticsError("buoy drag exceeds T1: no equilibrium at the buoy")
    sn = np.where(sn < 1.0, sn, np.nan)
    return sn / np.sqrt(1.0 - sn ** 2)


def _node_angle(R, B, k, slack="nan"):
    """Smallest ``u >= 0`` with ``u (B - k sqrt(1+u^2)) = R`` (node balance, see :func:`march`).

    The left side is concave in ``u``; Newton from u = 0 climbs monotonically to the physical
    root. Where there is none (the rope cannot carry its weight and drag at that node: it would
    lie down towards the bottom) the result is NaN, or with ``slack="clip"`` the ``u`` at which
    the left side peaks (the steepest angle the node can hold; used only to keep a fit's
    residuals continuous).
    """
    R, B, k = np.broadcast_arrays(np.asarray(R, float), np.asarray(B, float),
                                  np.asarray(k, float))
    ok = B > k
    # start at the weightless-segment root R/(B-k): f(u) <= u (B-k), so it lies below the root
    u = np.where(ok, np.maximum(R, 0.0) / np.where(ok, B - k, 1.0), 0.0)
    for _ in range(60):
        q = np.sqrt(1.0 + u * u)
        f = u * (B - k * q) - R
        fp = B - k * q - k * u * u / q
        bad = fp <= 0
        step = np.where(bad, 0.0, -f / np.where(bad, 1.0, fp))
        u = u + step
        ok &= ~(bad & (f < 0))
        if np.all(np.abs(step) <= 1e-13 * (1.0 + u)):
            break
    q = np.sqrt(1.0 + u * u)
    ok &= np.abs(u * (B - k * q) - R) <= 1e-8 * (1.0 + np.abs(R))
    if slack == "clip" and not np.all(ok):
        # peak of u (B - k q): B q = k (1 + 2u^2) -> 4k^2 z^2 + (4k^2 - B^2) z + k^2 - B^2 = 0
        k2, B2 = k * k, B * B
        bq = 4.0 * k2 - B2
        disc = np.sqrt(np.maximum(bq * bq - 16.0 * k2 * (k2 - B2), 0.0))
        z = np.where(k2 > 0, (-bq + disc) / np.where(k2 > 0, 8.0 * k2, 1.0), 0.0)
        peak = np.where(B > k, np.sqrt(np.maximum(z, 0.0)), 0.0)
        return np.where(ok, u, peak)
    return np.where(ok, u, np.nan)


def march(coef: Coefficients, t1, *, slack="raise", info=None):
    """Exact equilibrium by marching the node balances from the buoy down; returns ``y`` (N+1).

    Node 0 (eq 16): ``T1 sin th1 = D_B + U_1 cos^2 th1``. Node n (n = 1..N-1): with ``H_n, V_n``
    and ``th_n`` known, put ``u = tan th_{n+1}``, ``A = H_n + L_n cos^2 th_n`` and
    ``B = V_n - w_n s_n / 2 - W_obj,n - L_n sin th_n cos th_n``. Eq 1 and eqs 3-4 give
    ``H_{n+1} = A + U_{n+1}/(1+u^2)``, ``V_{n+1} = B - w_{n+1} dh_{n+1} sqrt(1+u^2)/2 - U_{n+1}
    u/(1+u^2)`` and ``H_{n+1} = u V_{n+1}``, i.e. ``u (B - k sqrt(1+u^2)) = A + U_{n+1}`` with
    ``k = w_{n+1} dh_{n+1}/2``. Vectorised over leading axes of the coefficients and ``t1``.
    ``slack``: what to do if some node has no root (a slack rope that would reach the bottom):
    ``"raise"`` :class:`StaticsError`, ``"nan"`` return NaN offsets for that case, ``"clip"``
    take the steepest angle the node can hold and go on (continuous residuals for fitting only).
    ``info`` (a dict) receives ``deficit``: per case, the summed horizontal force (lb) by which
    the nodes without a root exceed what they can hold (0 for a proper equilibrium).
    """
    dh = np.asarray(coef.dh, float)
    U, L, w = np.asarray(coef.U, float), np.asarray(coef.L, float), np.asarray(coef.w, float)
    shape = np.broadcast_shapes(dh.shape, U.shape, np.shape(t1) + (1,), np.shape(coef.d_b) + (1,))
    dh, U, L, w = (np.broadcast_to(a, shape) for a in (dh, U, L, w))
    w_obj = np.broadcast_to(coef.w_obj, shape[:-1] + (shape[-1] + 1,))
    t1b = np.broadcast_to(np.asarray(t1, float), shape[:-1])
    n = shape[-1]
    u = np.empty(shape)
    deficit = np.zeros(shape[:-1])
    u[..., 0] = _top_angle(t1b, np.broadcast_to(coef.d_b, shape[:-1]), U[..., 0],
                           slack == "raise")
    c = 1.0 / np.sqrt(1.0 + u[..., 0] ** 2)
    V = t1b * c
    H = V * u[..., 0]
    for j in range(n - 1):              # node j+1 between segments j+1 and j+2 (0-based j)
        cj = 1.0 / np.sqrt(1.0 + u[..., j] ** 2)
        sj = u[..., j] * cj
        A = H + L[..., j] * cj ** 2
        B = (V - 0.5 * w[..., j] * dh[..., j] / cj - w_obj[..., j + 1]
             - coef.qx_lower_sign * L[..., j] * sj * cj)
        k = 0.5 * w[..., j + 1] * dh[..., j + 1]
        uj = _node_angle(A + U[..., j + 1], B, k, slack)
        if info is not None:
            qj = np.sqrt(1.0 + uj * uj)
            short = np.maximum(A + U[..., j + 1] - uj * (B - k * qj), 0.0)
            deficit = deficit + np.where(np.isfinite(short), short, 0.0)
        if slack == "raise" and np.any(~np.isfinite(uj)):
            raise StaticsError(f"no equilibrium at node {j + 1}: the rope cannot reach the "
                               "anchor depth (tension too low: it would lie on the bottom)")
        u[..., j + 1] = uj
        q = 1.0 + uj ** 2
        V = B - k * np.sqrt(q) - U[..., j + 1] * uj / q
        H = uj * V
    dy = dh * u
    y = np.concatenate([np.cumsum(dy[..., ::-1], -1)[..., ::-1], np.zeros(shape[:-1] + (1,))], -1)
    if info is not None:
        info["deficit"] = deficit
    return y


@dataclass
class Solution:
    """A static equilibrium: node offsets ``y`` (N+1), the coefficients and all forces."""

    y: np.ndarray
    coef: Coefficients
    t1: float
    forces: dict
    iterations: int = 0
    residual_norm: float = 0.0

    @property
    def x(self):
        return self.coef.x


def solve(coef: Coefficients, t1, y0=None, *, tol=1e-9, maxiter=50, fd_step=1e-6) -> Solution:
    """Direct equilibrium solver: Newton on eq 1 at nodes 0..N-1 for ``y_0..y_{N-1}``.

    The Jacobian is by central finite differences (all N perturbations evaluated in one
    vectorised call). ``y0`` (N+1 or N values) is the starting guess; default: the exact march
    (:func:`march`), so Newton only polishes and certifies it. A guess far from the solution is
    damped by halving the step until the residual norm falls. Single case only (no batch).
    Converges when ``max|F| <= tol * max(T1, 1)``.
    """
    n = coef.nseg
    if y0 is None:
        yf = march(coef, t1)[:-1]
    else:
        yf = np.asarray(y0, float)[:n].copy()
    scale = max(float(t1), 1.0)
    F = residual(yf, coef, t1)
    it = 0
    for it in range(1, maxiter + 1):
        norm = np.max(np.abs(F))
        if norm <= tol * scale:
            it -= 1
            break
        h = fd_step * np.maximum(np.abs(yf), 1.0)
        E = np.eye(n) * h
        Fp = residual(yf[None, :] + E, coef, t1)
        Fm = residual(yf[None, :] - E, coef, t1)
        J = ((Fp - Fm) / (2.0 * h[:, None])).T                   # J[i, j] = dF_i / dy_j
        step = np.linalg.solve(J, -F)
        lam = 1.0
        for _ in range(30):
            trial = yf + lam * step
            ft = forces(np.concatenate([trial, [0.0]]), coef, t1)
            Ft = ft["residual"]
            # accept only a smaller residual with every segment in tension (V_n > 0)
            if (np.all(np.isfinite(Ft)) and np.all(ft["V"] > 0)
                    and np.max(np.abs(Ft)) < norm):
                break
            lam *= 0.5
        yf, F = trial, Ft
    else:
        if np.max(np.abs(F)) > tol * scale:
            raise StaticsError(f"Newton did not converge: max|F| = {np.max(np.abs(F)):.3g} lb")
    y = np.concatenate([yf, [0.0]])
    frc = forces(y, coef, t1)
    return Solution(y=y, coef=coef, t1=float(t1), forces=frc, iterations=it,
                    residual_norm=float(np.max(np.abs(frc["residual"]))))


def tangency_tension(coef: Coefficients, t_hi, *, rtol=1e-7):
    """The lowest T1 (lb) for which an equilibrium exists (the rope just reaches the anchor
    depth; below it, it would lie on the bottom). ``t_hi`` must be a tension that has one.

    The report's lowest tension of each rope was chosen by trial just above this ("approach the
    horizontal within 10 degrees"); pages there are hypersensitive to T1 and to the weight.
    """
    def ok(t):
        return bool(np.all(np.isfinite(march(coef, t, slack="nan"))))
    hi = float(t_hi)
    if not ok(hi):
        raise StaticsError(f"no equilibrium at T1 = {hi:g} lb; give a higher t_hi")
    lo = 0.0
    while hi - lo > rtol * hi:
        mid = 0.5 * (lo + hi)
        if ok(mid):
            hi = mid
        else:
            lo = mid
    return hi


def solve_case(case: Case, constants: Constants | None = None, **kw) -> Solution:
    """``solve(coefficients(case, constants), case.t1_lb)``; ``kw`` go to :func:`coefficients`."""
    constants = constants or load_constants()
    return solve(coefficients(case, constants, **kw), case.t1_lb)


# ----------------------------------------------------------------------------------------------
# Reduction to the printed table
# ----------------------------------------------------------------------------------------------

@dataclass
class PageColumns:
    """The columns of a "Cable configurations and tensions" page, however they were found
    (the direct solve's :class:`Table`, the machine's reduced print-out ``phase1_printout.Table``).

    Per node n = 0..N: ``x``, ``y``, ``length`` (rope length from the anchor), ``tension`` (just
    above node n: ``T_0`` from eq 18 at the buoy, ``T_n`` of segment n below), ``theta_deg``
    (angle from the vertical just above node n; ``th_0`` from eq 18). The anchor row: ``t_anchor``,
    ``theta_anchor_deg`` (eqs 19-20).
    """

    node: np.ndarray
    x: np.ndarray
    y: np.ndarray
    length: np.ndarray
    tension: np.ndarray
    theta_deg: np.ndarray
    t_anchor: float
    theta_anchor_deg: float

    def rows(self):
        out = [dict(node=int(n), x=float(a), y=float(b), length=float(c), tension=float(d),
                    theta_deg=float(e))
               for n, a, b, c, d, e in zip(self.node, self.x, self.y, self.length, self.tension,
                                           self.theta_deg)]
        out.append(dict(node="anchor", tension=float(self.t_anchor),
                        theta_deg=float(self.theta_anchor_deg)))
        return out


@dataclass
class Table(PageColumns):
    """A page's columns from the direct solve of eqs 1-20, with ``buoyancy`` = B and
    ``d_b`` = D_B."""

    buoyancy: float
    d_b: float


def reduce_table(sol: Solution, length_factors: Mapping[int, float] | None = None,
                 buoy_row: str = "report") -> Table:
    """The IBM 7040 reduction: node, x, y, length from the anchor, tension and angle above node.

    ``length_factors`` optionally multiplies segment n's length before accumulating (to mimic a
    print-out scale error, e.g. the original's segment 8 about 0.8 % short); default none.
    ``buoy_row``: ``"report"`` computes T0, th0 by eq 18 (``T0 sin th0 = D_B = T1 sin th1 -
    Q_y0``); ``"printed"`` reproduces what the printed pages show, ``T0 sin th0 = T1 sin th1``
    with the vertical of eq 18 unchanged (the pages' buoy rows omit ``Q_y0``; see
    ``docs/phase1-constants.md``).
    """
    f = sol.forces
    s = np.array(f["s"], float)
    if length_factors:
        for k, v in length_factors.items():
            s[int(k) - 1] *= float(v)
    length = np.concatenate([np.cumsum(s[::-1])[::-1], [0.0]])
    H0, V0 = float(f["H0"]), float(f["V0"])
    if buoy_row == "printed":
        H0 = float(f["H"][0])
    elif buoy_row != "report":
        raise ValueError(f"buoy_row must be 'report' or 'printed', not {buoy_row!r}")
    tension = np.concatenate([[math.hypot(H0, V0)], f["T"]])
    theta = np.degrees(np.concatenate([[math.atan2(H0, V0)], np.arctan2(f["H"], f["V"])]))
    HA, VA = float(f["HA"]), float(f["VA"])
    n = sol.coef.nseg
    return Table(node=np.arange(n + 1), x=np.asarray(sol.coef.x, float), y=sol.y.copy(),
                 length=length, tension=tension, theta_deg=theta,
                 t_anchor=math.hypot(HA, VA), theta_anchor_deg=math.degrees(math.atan2(HA, VA)),
                 buoyancy=V0, d_b=float(sol.coef.d_b))


def four_segment_state(sol: Solution, meters_per_node=2.5):
    """The 4-segment rest state of the dynamic study from a 10-segment static shape.

    The report (lines 1299-1309): the 10-segment shape is divided into four equal rope lengths,
    the secant length being 1/4 of the total rope length. Returns node positions (x, y) of the
    five nodes (buoy, three span nodes, anchor) on the 10-segment polyline at equal arc length,
    the secant lengths, the tensions interpolated along the rope, and the lumped meter weight
    (2-1/2 current meters at each span node).
    """
    f = sol.forces
    s = f["s"]
    arc = np.concatenate([[0.0], np.cumsum(s)])          # from the buoy
    total = arc[-1]
    targets = np.linspace(0.0, total, 5)
    xs = np.interp(targets, arc, sol.coef.x)
    ys = np.interp(targets, arc, sol.y)
    mids = 0.5 * (arc[:-1] + arc[1:])
    tens = np.interp(targets, mids, f["T"])
    secant = np.hypot(np.diff(xs), np.diff(ys))
    return dict(x=xs, y=ys, arc_from_buoy=targets, secant=secant, tension=tens,
                meter_weight_lb=meters_per_node * 30.0)


# ----------------------------------------------------------------------------------------------
# Printed pages (the transcription in data/static_pages.csv) and comparison
# ----------------------------------------------------------------------------------------------

#: Where the transcription of the printed static pages is looked for, in order.
PAGES_PATHS = (Path(__file__).with_name("data") / "static_pages.csv",
               Path("/work/shared/data/static_pages.csv"))

_FIELDS = {"y_ft": "y", "length_ft": "length", "tension_lb": "tension", "theta_deg": "theta",
           "x_ft": "x", "diameter_in": "diameter"}


@dataclass
class Page:
    """One printed page: header and the 11 node rows plus the anchor row (NaN = not read).

    ``flags[(row, field)]`` is the set of flag words of that value (``row`` 0..10 or
    ``"anchor"``; ``field`` one of ``y length tension theta``), per the data README.
    """

    page: int
    material: str
    diameter_in: float
    profile: int
    depth_ft: float
    t1_lb: float
    x: np.ndarray
    y: np.ndarray
    length: np.ndarray
    tension: np.ndarray
    theta_deg: np.ndarray
    t_anchor: float
    theta_anchor_deg: float
    flags: dict

    @property
    def rope(self):
        return rope_key(self.material, self.diameter_in)

    @property
    def max_offset(self):
        return float(np.nanmax(self.y))

    def case(self, t1="header"):
        """The :class:`Case`; ``t1="printed"`` uses the printed node-1 tension if legible."""
        t = self.t1_lb
        if t1 == "printed" and np.isfinite(self.tension[1]):
            t = float(self.tension[1])
        return Case(self.material, self.diameter_in, self.profile, self.depth_ft, t)

    def flag_words(self, row, fld):
        return self.flags.get((row, fld), set())


def load_pages(path=None) -> dict:
    """Read ``static_pages.csv`` -> ``{page: Page}``."""
    import csv
    if path is None:
        for cand in PAGES_PATHS:
            if cand.exists():
                path = cand
                break
        else:
            raise FileNotFoundError("static_pages.csv not found in " + ", ".join(map(str,
                                                                                  PAGES_PATHS)))
    raw = {}
    with open(path, newline="") as fh:
        for r in csv.DictReader(fh):
            raw.setdefault(int(r["page"]), []).append(r)
    out = {}
    for pg, rows in sorted(raw.items()):
        h = rows[0]

        def num(v):
            return float(v) if v not in ("", None) else np.nan
        arr = {k: np.full(11, np.nan) for k in ("x", "y", "length", "tension", "theta")}
        flags = {}
        ta = tha = np.nan
        for r in rows:
            row = r["node"] if r["node"] == "anchor" else int(r["node"])
            for tok in filter(None, (r.get("flag") or "").split(";")):
                word, _, fld = tok.partition(":")
                flags.setdefault((row, _FIELDS.get(fld, fld)), set()).add(word)
            if row == "anchor":
                ta, tha = num(r["tension_lb"]), num(r["theta_deg"])
                continue
            arr["x"][row] = num(r["x_ft"])
            arr["y"][row] = num(r["y_ft"])
            arr["length"][row] = num(r["length_ft"])
            arr["tension"][row] = num(r["tension_lb"])
            arr["theta"][row] = num(r["theta_deg"])
        out[pg] = Page(page=pg, material=h["material"].upper(), diameter_in=float(h["diameter_in"]),
                       profile=int(h["profile"]), depth_ft=float(h["depth_ft"]),
                       t1_lb=float(h["t1_lb"]), x=arr["x"], y=arr["y"], length=arr["length"],
                       tension=arr["tension"], theta_deg=arr["theta"], t_anchor=ta,
                       theta_anchor_deg=tha, flags=flags)
    return out


def compare(table: Table, page: Page) -> dict:
    """Errors of a computed table against a printed page (NaN where the page is illegible).

    ``y_err_pct``: (computed - printed) y as percent of the page's maximum offset (nodes 0..9);
    ``length_err_pct``: of the printed total length; ``tension_err_pct``: of T1;
    ``theta_err_deg``; anchor ``t_anchor_err_pct`` (of T1) and ``theta_anchor_err_deg``; with
    ``max``/``rms`` summaries over legible values.
    """
    ymax = page.max_offset
    ey = (table.y - page.y)[:-1] / ymax * 100.0
    total = page.length[0] if np.isfinite(page.length[0]) else np.nanmax(page.length)
    el = (table.length - page.length)[:-1] / total * 100.0
    et = (table.tension - page.tension) / page.t1_lb * 100.0
    eth = table.theta_deg - page.theta_deg
    out = dict(page=page.page, y_err_pct=ey, length_err_pct=el, tension_err_pct=et,
               theta_err_deg=eth,
               t_anchor_err_pct=(table.t_anchor - page.t_anchor) / page.t1_lb * 100.0,
               theta_anchor_err_deg=table.theta_anchor_deg - page.theta_anchor_deg)
    for k in ("y_err_pct", "length_err_pct", "tension_err_pct", "theta_err_deg"):
        v = out[k][np.isfinite(out[k])]
        out[k.replace("_err", "_max").replace("_pct", "_pct")] = (float(np.max(np.abs(v)))
                                                                  if v.size else np.nan)
        out[k.replace("_err", "_rms")] = float(np.sqrt(np.mean(v ** 2))) if v.size else np.nan
    return out
