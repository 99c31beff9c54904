#!/usr/bin/env python3
"""Fit the lost Phase I constants of TR65-79 on the printed static pages.

The report's Table 5 (rope properties), Tables 2-3 (buoy drag) and Figure 2 (current profiles)
are illegible; this tool reconstructs them from the transcribed "Cable configurations and
tensions" pages (``static_pages.csv``) with the model of :mod:`analogsim.mooring.statics`:

* rope weight in water per foot, one per rope (``STEEL_0.5``, ``NYLON_0.5``, ``GLASS_0.5``,
  ``NYLON_2``);
* the two basic current profiles, piecewise linear in depth (knots ``--knots-a``/``--knots-b``);
  profiles 3, 4, 5 share basic profile A (the report: their storm surface increase is lumped
  into buoy drag), profile 2 uses B;
* buoy drag D_B, parametrised by ``--buoy-drag``:
  ``group``   one value per (profile, rope, depth) group on the pages;
  ``rope``    one value per (profile, rope), the same at every depth;
  ``strength`` ``D_B = r_profile * S_eff(rope)``: one ratio per profile and an effective rope
  strength per rope (steel 20,000 lb and nylon 7,200 lb fixed, the others fitted) - the report's
  "proportional to rope strength" with the strength the pot was actually computed from;
* pot settings carried over from another depth's set-up (``--carry``, default
  :data:`DEFAULT_CARRY`): the rope-weight pot of the 1,800-ft steel runs left at the 6,000-ft
  set-up (factor 6000/1800 on w) and that of the 6,000-ft profile-2 nylon runs left at the
  18,000-ft set-up (factor 3); see ``docs/phase1-constants.md``.

T1 of a page is the printed node-1 tension (the tension the machine ran with; the header is the
nominal setting), ``--t1 header`` for the header.

Residuals (weighted least squares): y as percent of the page's maximum offset, tensions as
percent of T1, angles in degrees, lengths as percent of the rope length; values flagged
``guess``/``checkfail``/``table4`` are down-weighted (x0.3), ``physics`` x0.7, illegible ones
are ignored; a page with no equilibrium adds its force shortfall; a second-difference penalty
(``--smooth``) keeps the current profiles smooth. Stage 1 leaves out the slack pages (printed
anchor angle over 60 degrees), stage 2 starts from it with all pages, each page weighted by
``1/sqrt(1 + (dy/sigma_y)^2)`` where ``dy`` is how far a 0.3 % change of T1 moves its offsets
(``--t1-sigma``, ``--y-sigma``): near tangency a page's offsets are not determined to better
than that by any constant. The fitted constants are
written to ``analogsim/mooring/data/constants.yaml`` with provenance comments, and a per-page residual table is printed (computed with the direct solver
``statics.solve`` on each page, not with the fitting shortcut).

The fit is regularised towards physical values (:data:`PRIORS`: the weights in water of the
era's wire and fibre ropes, the 2-in nylon's strength; ``--prior-weight``); the glass rope's
buoy drag follows the steel's (``--glass-buoy steel``: one law, no free constant); profile B has
three free knots (``KNOTS_B``, ``--b-top 0``). ``--cv`` adds leave-one-page-out
cross-validation: every page predicted by the whole fit on the other pages
(:func:`cross_validate`), beside its fitted error.

Usage::

    python tools/fit_constants.py                      # fit, print the table, write the yaml
    python tools/fit_constants.py --no-write --cv --jobs 2   # and the cross-validated errors
    python tools/fit_constants.py --no-write --buoy-drag group --t1 header
    python tools/fit_constants.py --no-write --carry "weight@depth_ft=1800,material=STEEL:3*"
    python tools/fit_constants.py --report-only        # evaluate the current constants.yaml
"""
from __future__ import annotations

import argparse
import datetime
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from analogsim.mooring import statics as st  # noqa: E402

ROPES = ("STEEL_0.5", "NYLON_0.5", "GLASS_0.5", "NYLON_2")
STATED_STRENGTH = {"STEEL_0.5": 20000.0, "NYLON_0.5": 7200.0, "GLASS_0.5": 32300.0,
                   "NYLON_2": 7200.0 * 16.0}
KNOTS_A = (0, 50, 150, 300, 600, 900, 1500, 2250, 3000, 4500, 6000, 9000, 18000)
#: profile B: nothing above 500 ft (the report's "weak current of 0.5 knot lumped, for
#: convenience, in the upper 500 feet" is indistinguishable from buoy drag on every grid:
#: ``--b-top 0`` holds it at 0 and the profile-2 buoy-drag ratio carries it), a weak flow below
#: it (three constants: 500, 6,000 and 18,000 ft); a repeated knot allows a step
KNOTS_B = (0, 500, 500, 6000, 18000)
#: Pot settings carried over from another depth's set-up (docs/phase1-constants.md): the
#: rope-weight pot of the 1,800-ft steel runs was left at the 6,000-ft steel set-up (lengths
#: scaled by depth: factor 6000/1800), that of the 6,000-ft profile-2 nylon runs at the
#: 18,000-ft nylon set-up (factor 18000/6000).
DEFAULT_CARRY = ("weight@depth_ft=1800,material=STEEL:3.33333",
                 "weight@depth_ft=6000,material=NYLON,profile=2:3.0")
FLAG_WEIGHT = {"guess": 0.3, "checkfail": 0.3, "table4": 0.3, "physics": 0.7}
PROFILES = {2: dict(basic="B", skin_kn=0.5, wind_kn=20),
            3: dict(basic="A", skin_kn=3.0, wind_kn=20),
            4: dict(basic="A", skin_kn=6.0, wind_kn=50),
            5: dict(basic="A", skin_kn=10.0, wind_kn=100)}

#: Effective strength of the glass rope's buoy-drag pot (``--glass-buoy``): ``steel`` the
#: steel rope's 20,000 lb (the glass runs followed the steel runs with the buoy-drag pot
#: unchanged: one glass drag law for every depth and profile), ``stated`` its own 32,300 lb.
FIXED_S = {"steel": 20000.0, "stated": 32300.0}

#: Physical values the fit is regularised towards (``--prior-weight``): parameter name ->
#: (value, relative standard deviation, source). A prior adds the residual
#: ``log(p / value) / log(1 + sigma)`` times the prior weight: one standard deviation costs as
#: much as a 1 %-of-offset miss of one node. Weights in water are weight in air times
#: ``1 - rho_sea / rho_material`` (sea water 64 lb/ft^3).
PRIORS = {
    # 6x19 IWRC (steel core, as the report says), 1/2 in: 0.46 lb/ft in air (US Steel Wire Rope
    # Handbook / Roebling tables of the era); steel 490 lb/ft^3: x 0.869 -> 0.40 lb/ft
    "w:STEEL_0.5": (0.400, 0.03, "6x19 IWRC 1/2 in, 0.46 lb/ft in air (wire rope handbooks) "
                                 "x (1 - 64/490)"),
    # 3-strand nylon 1/2 in: 6.6 lb/100 ft (Plymouth / Cordage Institute tables), specific
    # gravity 1.14: x (1 - 1.025/1.14) = 0.10 -> 0.0067 lb/ft; water uptake and finish: wide
    "w:NYLON_0.5": (0.0067, 0.30, "3-strand nylon 1/2 in, 6.6 lb/100 ft in air (cordage "
                                  "tables), SG 1.14"),
    # 2-in (6-1/4 in circumference) 3-strand nylon: about 1.04 lb/ft in air (cordage tables)
    "w:NYLON_2": (0.105, 0.25, "3-strand nylon 2 in, about 1.04 lb/ft in air (cordage tables), "
                               "SG 1.14"),
    # laid glass-reinforced plastic rope: strands of SG about 2.0 (E-glass 2.54 in resin),
    # about 80 % of the circle filled: 0.136 lb/ft in air, x (1 - 1.025/2.0) -> 0.066 lb/ft.
    # An estimate: the report's Table 5 is illegible and the GM DRL rope was measured only.
    "w:GLASS_0.5": (0.066, 0.30, "estimate: laid GRP rope, SG 2.0, 80 % fill"),
    # buoy drag of the 2-in nylon: "proportional to rope strength", strength scaled as d^2
    "S:NYLON_2": (115200.0, 0.15, "report: strength ~ d^2 (7,200 lb x 16)"),
}


def flag_weight(page, row, fld):
    w = 1.0
    for word in page.flag_words(row, fld):
        w = min(w, FLAG_WEIGHT.get(word, 1.0))
    return w


class Model:
    """Parameter vector <-> constants, and the batched residuals over the pages."""

    def __init__(self, pages, args):
        self.pages = pages
        self.args = args
        self.knots_a = np.asarray(args.knots_a, float)
        self.knots_b = np.asarray(args.knots_b, float)
        self.groups = sorted({self.gkey(p) for p in pages})
        self.prof_ropes = sorted({(p.profile, p.rope) for p in pages})
        self.carry = parse_carry(args.carry)
        names = [f"w:{r}" for r in ROPES]
        names += [f"A{i}:{k:g}" for i, k in enumerate(self.knots_a)]
        if args.b_step is not None:
            # two-level profile B: v_top above the step depth, v_deep below (4 knots, 2 values)
            self.knots_b = np.array([0.0, args.b_step, args.b_step, 18000.0])
            names += ["Btop:0", "Bdeep:18000"]
        elif not args.fix_b:
            names += [f"B{i}:{k:g}" for i, k in enumerate(self.knots_b) if not self.b_fixed(i)]
        if args.buoy_drag == "group":
            names += ["DB:%d/%s/%d" % g for g in self.groups]
        elif args.buoy_drag == "rope":
            names += ["DB:%d/%s" % g for g in self.prof_ropes]
        else:
            names += [f"r:{p}" for p in sorted({p.profile for p in pages})]
            names += ["S:NYLON_2"] + (["S:GLASS_0.5"] if args.glass_buoy == "fit" else [])
        for i, c in enumerate(self.carry):
            if c.get("fit"):
                names.append(f"carry:{i}")
        if args.fit_meter_weight:
            names.append("mw:meter")
        self.names = names

    def b_fixed(self, i):
        """Is knot ``i`` of profile B held by ``--b-top`` (above the first repeated knot)?"""
        if self.args.b_top is None or self.args.b_step is not None:
            return False
        kb = self.knots_b
        step = [j for j in range(1, len(kb)) if kb[j] == kb[j - 1]]
        return i < (step[0] if step else 0)

    def b_top(self, vB):
        """Profile B's knots above its step held at ``--b-top`` knots (the report's "weak
        current of 0.5 knot lumped, for convenience, in the upper 500 feet"): (M, K)."""
        if self.args.b_top is None or self.args.fix_b or self.args.b_step is not None:
            return vB
        kb = self.knots_b
        step = [i for i in range(1, len(kb)) if kb[i] == kb[i - 1]]
        top = np.arange(len(kb)) < (step[0] if step else 0)
        return np.where(top[None, :], self.args.b_top, vB)

    def gkey(self, p):
        return (p.profile, p.rope, int(round(p.depth_ft)))

    # ---- parameters -------------------------------------------------------------------------
    def initial(self):
        v = []
        for n in self.names:
            kind, _, key = n.partition(":")
            if kind == "w":
                v.append(np.log({"STEEL_0.5": 0.4, "NYLON_0.5": 0.01, "GLASS_0.5": 0.08,
                                 "NYLON_2": 0.15}[key]))
            elif kind.startswith("A"):
                x = float(key)
                v.append(np.sqrt(np.interp(x, [0, 300, 900, 2250, 4500, 18000],
                                           [3.0, 2.9, 1.8, 0.8, 0.05, 0.0])))
            elif kind.startswith("B"):
                v.append(np.sqrt(0.5 if float(key) <= 500 else 0.05))
            elif kind == "DB":
                parts = key.split("/")
                sel = [p for p in self.pages if str(p.profile) == parts[0] and p.rope == parts[1]
                       and (len(parts) < 3 or int(round(p.depth_ft)) == int(parts[2]))]
                hs = [p.t1_lb * np.sin(np.radians(p.theta_deg[1])) for p in sel
                      if np.isfinite(p.theta_deg[1])]
                v.append(np.log(max(np.mean(hs) if hs else 300.0, 1.0)))
            elif kind == "r":
                v.append(np.log({2: 0.005, 3: 0.022, 4: 0.11, 5: 0.43}[int(key)]))
            elif kind == "S":
                v.append(np.log(20000.0 if key == "GLASS_0.5" else 108000.0))
            elif kind == "carry":
                v.append(np.log(self.carry[int(key)]["factor"]))
            elif kind == "mw":
                v.append(np.log(30.0))
        return np.array(v)

    def unpack(self, p):
        d = dict(zip(self.names, p))
        w = {r: float(np.exp(d[f"w:{r}"])) for r in ROPES}
        va = np.array([d[f"A{i}:{k:g}"] ** 2 for i, k in enumerate(self.knots_a)])
        if self.args.b_step is not None:
            kb, vb = self.knots_b, np.array([d["Btop:0"], d["Btop:0"], d["Bdeep:18000"],
                                              d["Bdeep:18000"]]) ** 2
        elif self.args.fix_b:
            kb, vb = fixed_b(self.args.fix_b)
        else:
            kb, vb = self.knots_b, np.array([d.get(f"B{i}:{k:g}", 0.0) ** 2
                                             for i, k in enumerate(self.knots_b)])
        vb = self.b_top(np.asarray(vb, float)[None, :])[0]
        carry = [dict(c) for c in self.carry]
        for i, c in enumerate(carry):
            if c.get("fit"):
                c["factor"] = float(np.exp(d[f"carry:{i}"]))
        out = dict(w=w, A=(self.knots_a, va), B=(np.asarray(kb, float), np.asarray(vb, float)),
                   carry=carry, meter_lb=float(np.exp(d["mw:meter"])) if "mw:meter" in d else 30.0)
        if self.args.buoy_drag == "group":
            out["db"] = {g: float(np.exp(d["DB:%d/%s/%d" % g])) for g in self.groups}
        elif self.args.buoy_drag == "rope":
            out["db"] = {g: float(np.exp(d["DB:%d/%s" % g])) for g in self.prof_ropes}
        else:
            out["ratio"] = {int(n[2:]): float(np.exp(v)) for n, v in d.items()
                            if n.startswith("r:")}
            out["s_eff"] = {"STEEL_0.5": 20000.0, "NYLON_0.5": 7200.0,
                            "GLASS_0.5": (float(np.exp(d["S:GLASS_0.5"])) if "S:GLASS_0.5" in d
                                          else FIXED_S[self.args.glass_buoy]),
                            "NYLON_2": float(np.exp(d["S:NYLON_2"]))}
        return out

    def constants(self, p):
        """A :class:`statics.Constants` for parameter vector ``p``."""
        u = self.unpack(p)
        c = st.Constants()
        for r in ROPES:
            mat, dia = r.split("_")
            c.ropes[r] = dict(diameter_in=float(dia), strength_lb=STATED_STRENGTH[r],
                              weight_lb_ft=u["w"][r])
        c.currents["A"] = st.CurrentProfile(tuple(u["A"][0]), tuple(u["A"][1]))
        c.currents["B"] = st.CurrentProfile(tuple(u["B"][0]), tuple(u["B"][1]))
        c.profiles = {k: dict(v) for k, v in PROFILES.items()}
        if "db" in u:
            if self.args.buoy_drag == "group":
                c.buoy_drag = dict(groups={"%d/%s/%d" % g: v for g, v in u["db"].items()})
            else:
                c.buoy_drag = dict(groups={}, model=dict(ratio=1.0, strength_lb={},
                                                         by_rope={"%d/%s" % g: v for g, v in
                                                                  u["db"].items()}))
        else:
            c.buoy_drag = dict(model=dict(ratio=u["ratio"], strength_lb=u["s_eff"]))
        c.carryover = dict(entries=u["carry"])
        c.meter = {**c.meter, "wet_weight_lb": u["meter_lb"]}
        return c

    def d_b(self, c, p):
        """Buoy drag of page ``p`` under constants ``c`` (handles the fit-only 'rope' mode)."""
        by_rope = c.buoy_drag.get("model", {}).get("by_rope")
        if by_rope is not None:
            return by_rope["%d/%s" % (p.profile, p.rope)]
        return None

    # ---- evaluation (batched: many parameter vectors at once) ------------------------------
    def _prepare(self):
        """Per-page constant arrays; drag integrals become quadratic forms in the knot speeds.

        With ``V(x) = sum_k v_k phi_k(x)`` (hat basis of the knots), ``int V^2 dx`` over an
        interval is ``v^T M v`` with ``M`` a Gram matrix: exact for piecewise-linear currents.
        The speed vector is ``[v_A, v_B]`` so that every page uses one (P, 10, K, K) array.
        """
        if hasattr(self, "_prep"):
            return self._prep
        a = self.args
        base = st.Constants()
        kn2 = st.KNOT_FT_S ** 2
        kb = np.asarray(fixed_b(a.fix_b)[0], float) if a.fix_b else self.knots_b
        self.kb_eff = kb
        KA, KB = len(self.knots_a), len(kb)
        P = len(self.pages)
        MU = np.zeros((P, 10, KA + KB, KA + KB))
        ML = np.zeros_like(MU)
        PHI = np.zeros((P, 11, KA + KB))
        x_all, rk, t1 = np.zeros((P, 11)), np.zeros(P), np.zeros(P)
        for i, pg in enumerate(self.pages):
            basic = PROFILES[pg.profile]["basic"]
            knots, sl = (self.knots_a, slice(0, KA)) if basic == "A" else (kb, slice(KA, KA + KB))
            x = st.grid(pg.depth_ft)
            top, bot = x[:-1], x[1:]
            mid = 0.5 * (top + bot)
            for j in range(10):
                MU[i, j, sl, sl] = hat_gram(knots, top[j], mid[j])
                ML[i, j, sl, sl] = hat_gram(knots, mid[j], bot[j])
            PHI[i, :, sl] = hat_values(knots, x)
            x_all[i] = x
            rk[i] = st.rope_drag_per_v2(base, pg.diameter_in) * kn2
            t1[i] = pg.case(a.t1).t1_lb
        mask = np.zeros(11)
        mask[1:-1] = 1.0
        idx = {n: i for i, n in enumerate(self.names)}
        page_w = np.array([idx[f"w:{pg.rope}"] for pg in self.pages])
        carry_fac = np.ones((P, 3))          # fixed factors: weight, drag, buoy_drag
        carry_idx = [[], [], []]             # (page, param index) for fitted factors
        for ci, e in enumerate(self.carry):
            col = ("weight", "drag", "buoy_drag").index(e["quantity"])
            for i, pg in enumerate(self.pages):
                if _carry_applies(e, pg):
                    if e.get("fit"):
                        carry_idx[col].append((i, idx[f"carry:{ci}"]))
                    else:
                        carry_fac[i, col] *= e["factor"]
        if a.buoy_drag == "group":
            db_idx = np.array([idx["DB:%d/%s/%d" % self.gkey(pg)] for pg in self.pages])
            db_s, db_sfix = None, None
        elif a.buoy_drag == "rope":
            db_idx = np.array([idx["DB:%d/%s" % (pg.profile, pg.rope)] for pg in self.pages])
            db_s, db_sfix = None, None
        else:
            db_idx = np.array([idx[f"r:{pg.profile}"] for pg in self.pages])
            db_s = np.array([idx.get(f"S:{pg.rope}", -1) for pg in self.pages])
            fixed = {"STEEL_0.5": 20000.0, "NYLON_0.5": 7200.0,
                     "GLASS_0.5": FIXED_S.get(a.glass_buoy, 1.0)}
            db_sfix = np.array([fixed.get(pg.rope, 1.0) for pg in self.pages])
        a_idx = np.array([idx[f"A{i}:{k:g}"] for i, k in enumerate(self.knots_a)])
        if a.b_step is not None:
            b_idx = np.array([idx["Btop:0"], idx["Btop:0"], idx["Bdeep:18000"],
                              idx["Bdeep:18000"]])
        else:
            b_idx = None if a.fix_b else np.array([idx.get(f"B{i}:{k:g}", 0)
                                                   for i, k in enumerate(self.knots_b)])
        b_fix = None if not a.fix_b else np.asarray(fixed_b(a.fix_b)[1], float)
        # observations, scales and weights, (pages, 11) arrays
        obs = {k: np.full((P, 11), np.nan) for k in ("y", "tension", "theta", "length")}
        wts = {k: np.zeros((P, 11)) for k in obs}
        anc = {k: np.full(P, np.nan) for k in ("ta", "tha")}
        awt = {k: np.zeros(P) for k in anc}
        scale = np.zeros((P, 4))
        for i, pg in enumerate(self.pages):
            pw = a.page_weight.get(pg.page, 1.0)
            total = pg.length[0] if np.isfinite(pg.length[0]) else np.nanmax(pg.length)
            scale[i] = (pg.max_offset / 100.0, pg.t1_lb / 100.0, 1.0, total / 100.0)
            for n in range(11):
                for k, arr, fw, use in (
                        ("y", pg.y, 1.0, n < 10),
                        ("tension", pg.tension, a.w_tension, n > 0 or a.fit_buoy_row),
                        ("theta", pg.theta_deg, a.w_theta, n > 0 or a.fit_buoy_row),
                        ("length", pg.length, a.w_length, n < 10)):
                    if use and np.isfinite(arr[n]):
                        obs[k][i, n] = arr[n]
                        wts[k][i, n] = pw * fw * flag_weight(pg, n, k)
            if np.isfinite(pg.t_anchor):
                anc["ta"][i] = pg.t_anchor
                awt["ta"][i] = pw * a.w_tension * flag_weight(pg, "anchor", "tension")
            if np.isfinite(pg.theta_anchor_deg):
                anc["tha"][i] = pg.theta_anchor_deg
                awt["tha"][i] = pw * a.w_theta * flag_weight(pg, "anchor", "theta")
        self._prep = dict(MU=MU, ML=ML, PHI=PHI, x=x_all, rk=rk, t1=t1, mask=mask,
                          mk=st.meter_drag_per_v2(base) * kn2, page_w=page_w,
                          carry_fac=carry_fac, carry_idx=carry_idx, db_idx=db_idx, db_s=db_s,
                          db_sfix=db_sfix, a_idx=a_idx, b_idx=b_idx, b_fix=b_fix,
                          obs=obs, wts=wts, anc=anc, awt=awt, scale=scale)
        return self._prep

    def batch(self, p):
        """Stacked coefficients for parameter vectors ``p`` (M, nparam) -> arrays (M, P, ...)."""
        q = self._prepare()
        p = np.atleast_2d(p)
        M, P = p.shape[0], len(self.pages)
        vA = p[:, q["a_idx"]] ** 2
        vB = (p[:, q["b_idx"]] ** 2 if q["b_idx"] is not None
              else np.broadcast_to(q["b_fix"], (M, len(q["b_fix"]))))
        vB = self.b_top(vB)
        v = np.concatenate([vA, vB], 1)                                   # (M, K)
        U = q["rk"][None, :, None] * np.einsum("psij,mi,mj->mps", q["MU"], v, v)
        L = q["rk"][None, :, None] * np.einsum("psij,mi,mj->mps", q["ML"], v, v)
        dcm = q["mk"] * np.einsum("pnk,mk->mpn", q["PHI"], v) ** 2 * q["mask"]
        U = U + 0.5 * dcm[..., :-1]
        L = L + 0.5 * dcm[..., 1:]
        fac = np.broadcast_to(q["carry_fac"], (M, P, 3)).copy()
        for col, pairs in enumerate(q["carry_idx"]):
            for i, j in pairs:
                fac[:, i, col] *= np.exp(p[:, j])
        w = np.exp(p[:, q["page_w"]]) * fac[..., 0]                        # (M, P)
        U, L = U * fac[..., 1:2], L * fac[..., 1:2]
        db = np.exp(p[:, q["db_idx"]])
        if q["db_s"] is not None:
            s_fit = np.where(q["db_s"] >= 0, np.exp(p[:, np.maximum(q["db_s"], 0)]), 1.0)
            db = db * np.where(q["db_s"] >= 0, s_fit, q["db_sfix"])
        db = db * fac[..., 2]
        x = q["x"]
        mw = (np.exp(p[:, self.names.index("mw:meter")]) if "mw:meter" in self.names
              else np.full(M, 30.0))
        w_obj = np.zeros((M,) + x.shape)
        w_obj[..., 1:-1] = mw[:, None, None]
        coef = st.Coefficients(x=x, dh=np.diff(x, axis=1), w=np.repeat(w[..., None], 10, -1),
                               w_obj=w_obj, U=U, L=L, d_b=db,
                               qx_lower_sign=float(self.args.qx_lower_sign))
        return coef, q["t1"]

    def page_d_b(self, u, pg):
        if self.args.buoy_drag == "group":
            return u["db"][self.gkey(pg)]
        if self.args.buoy_drag == "rope":
            return u["db"][(pg.profile, pg.rope)]
        return u["ratio"][pg.profile] * u["s_eff"][pg.rope]

    def d_b(self, c, p):
        """Buoy drag of page ``p`` under constants ``c`` (handles the fit-only 'rope' mode)."""
        by_rope = c.buoy_drag.get("model", {}).get("by_rope")
        if by_rope is not None:
            return by_rope["%d/%s" % (p.profile, p.rope)]
        return None

    def tables(self, p):
        coef, t1 = self.batch(p)
        info = {}
        y = st.march(coef, t1, slack="clip", info=info)
        f = st.forces(y, coef, t1)
        s = f["s"]
        length = np.concatenate([np.cumsum(s[..., ::-1], -1)[..., ::-1],
                                 np.zeros(s.shape[:-1] + (1,))], -1)
        H0 = f["H"][..., 0] if self.args.buoy_row == "printed" else f["H0"]
        tension = np.concatenate([np.hypot(H0, f["V0"])[..., None], f["T"]], -1)
        theta = np.degrees(np.concatenate([np.arctan2(H0, f["V0"])[..., None],
                                           np.arctan2(f["H"], f["V"])], -1))
        return dict(y=y, length=length, tension=tension, theta=theta, deficit=info["deficit"],
                    ta=np.hypot(f["HA"], f["VA"]), tha=np.degrees(np.arctan2(f["HA"], f["VA"])))

    def residuals_batch(self, p):
        """Residual vectors for parameter vectors ``p`` (M, nparam) -> (M, nres)."""
        t = self.tables(p)
        q = self._prepare()
        obs, wts, sc = q["obs"], q["wts"], q["scale"]
        r = []
        for j, k in enumerate(("y", "tension", "theta", "length")):
            m = wts[k] > 0
            r.append((wts[k] * (t[k] - np.nan_to_num(obs[k])) / sc[:, j:j + 1])[:, m])
        for k, j in (("ta", 1), ("tha", 2)):
            m = q["awt"][k] > 0
            r.append((q["awt"][k] * (t[k] - np.nan_to_num(q["anc"][k])) / sc[:, j])[:, m])
        # a page the model cannot hold in equilibrium at its T1: penalise the force shortfall
        # (percent of T1) so that the fit moves back to where the rope can reach the anchor
        r.append(self.args.w_deficit * t["deficit"] / q["t1"] * 100.0)
        r = np.concatenate(r + [self.regularisation(p)], 1)
        return np.where(np.isfinite(r), r, 1e3)

    def residuals(self, p):
        return self.residuals_batch(np.asarray(p, float)[None, :])[0]

    def regularisation(self, p):
        """Second differences of the knot speeds (kn), times ``--smooth``: (M, n)."""
        q = self._prepare()
        p = np.atleast_2d(p)
        parts = [np.zeros((p.shape[0], 0))]
        for idx, knots in ((q["a_idx"], self.knots_a), (q["b_idx"], self.knots_b)):
            if idx is None or (knots is self.knots_b and self.args.b_step is not None):
                continue
            # a repeated knot is a deliberate step: smooth each side separately
            cuts = [0] + [i + 1 for i in range(len(knots) - 1) if knots[i + 1] == knots[i]]
            cuts.append(len(knots))
            for lo, hi in zip(cuts[:-1], cuts[1:]):
                if hi - lo >= 3:
                    parts.append(np.diff(p[:, idx[lo:hi]] ** 2, 2, axis=1))
        out = [self.args.smooth * np.concatenate(parts, 1)]
        if self.args.prior_weight > 0:
            pri = [(self.names.index(n), v, sg) for n, (v, sg, _) in PRIORS.items()
                   if n in self.names]
            if pri:
                j = np.array([i for i, _, _ in pri])
                v = np.log([v for _, v, _ in pri])
                sg = np.log1p([sg for _, _, sg in pri])
                out.append(self.args.prior_weight * (p[:, j] - v) / sg)
        return np.concatenate(out, 1)

    def jacobian(self, p):
        """Forward-difference Jacobian, all perturbations in one batched evaluation."""
        p = np.asarray(p, float)
        h = 1e-6 * np.maximum(np.abs(p), 1e-2)
        Pm = np.vstack([p, p + np.diag(h)])
        R = self.residuals_batch(Pm)
        return ((R[1:] - R[0]) / h[:, None]).T


def fit(pages, args, x0=None, quiet=False):
    """The two-stage fit: (model, parameters, weighted cost); sets ``args.page_weight``.

    Stage 1 leaves out the slack pages (hypersensitive to T1 and w), stage 2 takes all pages,
    each weighted by how well its offsets are determined at all (the T1 sensitivity).
    """
    slack = [pg.page for pg in pages
             if np.nanmax([pg.theta_anchor_deg, pg.theta_deg[10], 0.0]) >= args.slack_deg
             and pg.page not in args.page_weight]
    pw = dict(args.page_weight)
    args.page_weight = {**pw, **{k: 0.0 for k in slack}}
    model = Model(pages, args)
    x, cost = least_squares(model.residuals, model.initial() if x0 is None else x0,
                            args.max_nfev, model.jacobian)
    if not quiet:
        print(f"stage 1 (without slack pages {slack}): weighted cost {cost:.4g}")
    args.page_weight = pw
    if args.t1_sigma > 0:
        # weight each page by how well its offsets are determined at all: near tangency a
        # 0.3 % change of T1 moves the offsets by many percent, which no constant can fix
        sens = t1_sensitivity(Model(pages, args), x, args.t1_sigma)
        for pg, sv in zip(pages, sens):
            if pg.page not in pw:
                args.page_weight[pg.page] = float(1.0 / np.sqrt(1.0 + (sv / args.y_sigma) ** 2))
        if not quiet:
            print("page weights from the T1 sensitivity:",
                  {k: round(v, 2) for k, v in args.page_weight.items() if v < 0.95})
    model = Model(pages, args)
    x, cost = least_squares(model.residuals, x, args.stage2_nfev, model.jacobian)
    return model, x, cost


def cross_validate(pages, args, user_weights, jobs=1):
    """Leave-one-page-out: the whole two-stage fit (:func:`fit`, from the initial values) on
    the other pages, then the held-out page predicted with the direct solver.

    Returns ``{page: row}`` as :func:`page_report` gives them. A refit started from the fit on
    all pages is no shortcut: the weighted cost has kinks there (the slack pages' shortfall
    penalty moves with the steel weight), the difference Jacobian is not reliable, and the
    trust-region steps stop where they start. ``jobs`` folds run in parallel processes."""
    folds = [(pg.page, pages, args, user_weights) for pg in pages]
    out = {}
    if jobs > 1:
        from concurrent.futures import ProcessPoolExecutor
        with ProcessPoolExecutor(jobs) as ex:
            for page, row in ex.map(_fold, folds):
                out[page] = row
                print(f"  cv page {page:3d}: y max {row['y_max_pct']:.2f} %", flush=True)
    else:
        for f in folds:
            page, row = _fold(f)
            out[page] = row
            print(f"  cv page {page:3d}: y max {row['y_max_pct']:.2f} %", flush=True)
    return out


def _fold(spec):
    page, pages, args, user_weights = spec
    args.page_weight = dict(user_weights)
    m, xi, _ = fit([p for p in pages if p.page != page], args, quiet=True)
    held = [p for p in pages if p.page == page]
    return page, page_report(held, m.constants(xi), args, out=_Null())[0]


class _Null:
    def write(self, *_):
        pass


def cv_report(rows, cv, out=sys.stdout):
    """Fitted beside cross-validated error per page, and the goals of the Phase I refit."""
    print("page prof | fitted y max% | cross-validated y max%", file=out)
    for r in rows:
        if r["page"] in cv:
            print(f"{r['page']:4d} {r['profile']:4d} | {r['y_max_pct']:8.2f} | "
                  f"{cv[r['page']]['y_max_pct']:8.2f}", file=out)
    rows = [r for r in rows if r["page"] in cv]
    for label, sel in (("profile 2", lambda p: p == 2), ("profiles 3-5", lambda p: p != 2)):
        f = np.array([r["y_max_pct"] for r in rows if sel(r["profile"])])
        c = np.array([cv[r["page"]]["y_max_pct"] for r in rows if sel(r["profile"])])
        print(f"{label}: fitted median {np.median(f):.2f} %, within 2 % {np.mean(f <= 2):.0%}, "
              f"within 10 % {np.mean(f <= 10):.0%}; cross-validated median {np.median(c):.2f} %,"
              f" within 2 % {np.mean(c <= 2):.0%}, within 10 % {np.mean(c <= 10):.0%}",
              file=out)


def t1_sensitivity(model, p, rel):
    """Per page: max |change of y| (% of the max offset) for T1 changed by ``rel``."""
    coef, t1 = model.batch(p)
    y0 = st.march(coef, t1, slack="clip")[0]
    out = np.zeros(len(model.pages))
    for sgn in (1.0, -1.0):
        y1 = st.march(coef, t1 * (1.0 + sgn * rel), slack="clip")[0]
        for i, pg in enumerate(model.pages):
            out[i] = max(out[i], float(np.max(np.abs(y1[i] - y0[i]))) / pg.max_offset * 100.0)
    return np.where(np.isfinite(out), out, 100.0)


def hat_values(knots, x):
    """Values of the piecewise-linear hat basis of ``knots`` at ``x``: (len(x), K)."""
    K = len(knots)
    return np.array([st.CurrentProfile(tuple(knots), tuple(np.eye(K)[k])).speed(x)
                     for k in range(K)]).T


def hat_gram(knots, a, b):
    """``M_kl = int_a^b phi_k phi_l dx`` for the hat basis (3-point Gauss per knot interval)."""
    knots = np.asarray(knots, float)
    cuts = np.unique(np.clip(np.concatenate([[a, b], knots]), a, b))
    g, gw = np.polynomial.legendre.leggauss(3)
    M = np.zeros((len(knots), len(knots)))
    for lo, hi in zip(cuts[:-1], cuts[1:]):
        if hi <= lo:
            continue
        xs = 0.5 * (lo + hi) + 0.5 * (hi - lo) * g
        # evaluate just inside the interval (steps are right-continuous)
        phi = hat_values(knots, np.clip(xs, lo + 1e-9 * (hi - lo), hi - 1e-9 * (hi - lo)))
        M += (phi * (0.5 * (hi - lo) * gw)[:, None]).T @ phi
    return M


def fixed_b(spec):
    """``--fix-b 0.5:500`` -> the report's profile B: 0.5 kn over the upper 500 ft, none below."""
    v, d = (float(s) for s in spec.split(":"))
    return (0.0, d, d, 18000.0), (v, v, 0.0, 0.0)


def parse_carry(specs):
    """``quantity@cond,cond:factor`` (``*`` after the factor: fit it).

    Conditions are ``key=value`` with keys ``depth_ft``, ``material``, ``profile``, ``rope``;
    e.g. ``weight@depth_ft=1800,material=STEEL:3.3333`` or ``weight@depth_ft=6000,
    material=NYLON,profile=2:3*``.
    """
    out = []
    for spec in specs or []:
        lhs, _, fac = spec.rpartition(":")
        q, _, conds = lhs.partition("@")
        fit = fac.endswith("*")
        applies = {}
        for cond in filter(None, conds.split(",")):
            k, _, v = cond.partition("=")
            applies[k] = int(v) if k in ("depth_ft", "profile") else v.upper()
        out.append(dict(quantity=q, applies=applies, factor=float(fac.rstrip("*")), fit=fit))
    return out


def _carry_applies(e, pg):
    return st._applies(e["applies"], pg.case())


def least_squares(fun, x0, max_nfev=300, jac=None):
    """scipy's least_squares if available, else a small Levenberg-Marquardt in numpy."""
    try:
        from scipy.optimize import least_squares as ls
        r = ls(fun, x0, jac=jac if jac is not None else "2-point", x_scale="jac",
               max_nfev=max_nfev, method="trf")
        return r.x, float(2 * r.cost)
    except ImportError:
        pass
    x, lam = np.array(x0, float), 1e-3
    f = fun(x)
    for _ in range(max_nfev):
        J = jac(x)
        A, g = J.T @ J, J.T @ f
        while True:
            step = np.linalg.solve(A + lam * np.diag(np.diag(A) + 1e-12), -g)
            fn = fun(x + step)
            if fn @ fn < f @ f:
                x, f, lam = x + step, fn, lam / 3
                break
            lam *= 4
            if lam > 1e12:
                return x, float(f @ f)
    return x, float(f @ f)


# ---- report -------------------------------------------------------------------------------

def page_report(pages, consts, args, out=sys.stdout):
    """Per-page errors computed with the direct solver (statics.solve) for each page."""
    rows = []
    hdr = ("page mat   dia prof depth     T1   ymax | y max%  rms% | L max% | T max% | "
           "thA err | TA err%  ok")
    print(hdr, file=out)
    for pg in pages:
        case = pg.case(args.t1)
        by_rope = consts.buoy_drag.get("model", {}).get("by_rope")
        d_b = by_rope["%d/%s" % (pg.profile, pg.rope)] if by_rope else None
        try:
            sol = st.solve(st.coefficients(case, consts, d_b=d_b), case.t1_lb)
        except st.StaticsError as e:
            print(f"{pg.page:4d} {pg.material:5s} no solution: {e}", file=out)
            rows.append(dict(page=pg.page, profile=pg.profile, y_max_pct=np.inf, ok=False))
            continue
        tab = st.reduce_table(sol, buoy_row=args.buoy_row)
        cmp_ = st.compare(tab, pg)
        bar = 10.0 if pg.profile == 2 else 2.0
        ok = cmp_["y_max_pct"] <= bar
        rows.append(dict(cmp_, profile=pg.profile, ok=ok, d_b=sol.coef.d_b))
        print(f"{pg.page:4d} {pg.material:5s} {pg.diameter_in:3g} {pg.profile:4d} "
              f"{pg.depth_ft:5.0f} {case.t1_lb:6.0f} {pg.max_offset:6.0f} | "
              f"{cmp_['y_max_pct']:6.2f} {cmp_['y_rms_pct']:5.2f} | "
              f"{cmp_['length_max_pct']:6.2f} | {cmp_['tension_max_pct']:6.2f} | "
              f"{cmp_['theta_anchor_err_deg']:7.2f} | {cmp_['t_anchor_err_pct']:7.2f} "
              f"{'yes' if ok else 'NO'}", file=out)
    for label, sel in (("profile 2 (bar 10 %)", [r for r in rows if r["profile"] == 2]),
                       ("profiles 3-5 (bar 2 %)", [r for r in rows if r["profile"] != 2])):
        n_ok = sum(r["ok"] for r in sel)
        print(f"{label}: {n_ok}/{len(sel)} pages meet the bar", file=out)
    return rows


# ---- yaml -----------------------------------------------------------------------------------

def write_yaml(path, model, p, rows, cost, args, cv=None):
    u = model.unpack(p)
    c = model.constants(p)
    now = datetime.date.today().isoformat()
    L = []
    a = L.append
    a("# Phase I constants of TR65-79, reconstructed by tools/fit_constants.py")
    a(f"# Fitted {now} on {len(model.pages)} printed pages of static_pages.csv: "
      + ", ".join(str(pg.page) for pg in model.pages))
    a(f"# Options: buoy_drag={args.buoy_drag} t1={args.t1} buoy_row={args.buoy_row} "
      f"carry={args.carry} fix_b={args.fix_b} knots_b={list(model.knots_b)} b_top={args.b_top} "
      f"glass_buoy={args.glass_buoy} prior_weight={args.prior_weight}; weighted cost {cost:.4g}")
    a("# Per-page residuals (direct solver; y as % of the page's max offset):")
    for r in rows:
        if "y_max_pct" in r and np.isfinite(r.get("y_max_pct", np.nan)):
            a(f"#   page {r['page']:3d} (profile {r['profile']}): y max {r['y_max_pct']:.2f} %,"
              f" rms {r['y_rms_pct']:.2f} %; tension max {r['tension_max_pct']:.2f} % of T1;"
              f" anchor angle {r['theta_anchor_err_deg']:+.2f} deg"
              + (f"; cross-validated y max {cv[r['page']]['y_max_pct']:.2f} %"
                 if cv and r["page"] in cv else ""))
        else:
            a(f"#   page {r['page']:3d}: no solution")
    a("# Equations and findings: docs/phase1-constants.md")
    a("units: {length: ft, force: lb, speed: kn}")
    a("water: {rho_slug_ft3: 1.99}   # stated ~64 lb/ft^3 sea water")
    a("rope_drag: {cd_normal: 1.8, tangential_ratio: 0.02}   # tangential drag not used in statics")
    a("meter:   # Geodyne/Woods Hole current meter at nodes 1..9 (stated)")
    a("  length_in: 50.0")
    a("  diameter_in: 7.0")
    a(f"  wet_weight_lb: {u['meter_lb']:.1f}" + ("   # fitted (--fit-meter-weight)"
                                                   if args.fit_meter_weight else ""))
    a("  cd_lateral: 0.8")
    a("  cd_longitudinal: 1.0   # not used in statics (normal drag only)")
    a("  cos_factor: 0.866      # cos^2 th ~ 0.866 cos th, constant 30-deg tilt (eq 15)")
    a("ropes:   # weight_lb_ft fitted (Table 5 lost); strength_lb stated (2-in nylon: d^2 scaled)")
    for r in ROPES:
        mat, dia = r.split("_")
        a(f"  {r}: {{diameter_in: {float(dia):g}, strength_lb: {STATED_STRENGTH[r]:.0f}, "
          f"weight_lb_ft: {u['w'][r]:.5f}}}")
    a("currents:   # basic profiles, piecewise linear speed (kn) against depth (ft), fitted")
    for k in ("A", "B"):
        d, v = u[k]
        a(f"  {k}:")
        a("    depth_ft: [" + ", ".join(f"{x:g}" for x in d) + "]")
        a("    speed_kn: [" + ", ".join(f"{x:.4f}" for x in v) + "]")
    a("profiles:   # Table 1; profiles 3-5 share basic A and differ only in buoy drag")
    for k, v in PROFILES.items():
        a(f"  {k}: {{basic: {v['basic']}, skin_kn: {v['skin_kn']}, wind_kn: {v['wind_kn']}}}")
    a("buoy_drag:   # D_B (lb), horizontal at node 0; see buoy_drag() in statics.py")
    bd = c.buoy_drag
    if "groups" in bd and bd["groups"]:
        a("  groups:")
        for g, v in sorted(bd["groups"].items()):
            a(f"    {g}: {{d_b_lb: {v:.1f}}}")
    if "model" in bd and "ratio" in bd["model"] and isinstance(bd["model"]["ratio"], dict):
        m = bd["model"]
        a("  model:   # D_B = ratio[profile] * strength_lb[rope]")
        a("    ratio: {" + ", ".join(f"{k}: {v:.5f}" for k, v in sorted(m["ratio"].items()))
          + "}")
        a("    strength_lb: {" + ", ".join(f"{k}: {v:.0f}" for k, v in m["strength_lb"].items())
          + "}")
    if "model" in bd and "by_rope" in bd["model"]:
        a("  groups:")
        for g, v in sorted(bd["model"]["by_rope"].items()):
            for dep in (1800, 6000, 18000):
                a(f"    {g}/{dep}: {{d_b_lb: {v:.1f}}}")
    a("carryover:   # pot settings left from another depth's set-up")
    a("  entries:")
    for e in u["carry"]:
        cond = ", ".join(f"{k}: {v}" for k, v in e["applies"].items())
        a(f"    - {{quantity: {e['quantity']}, applies: {{{cond}}}, factor: {e['factor']:.4f}}}"
          + (f"   # {e['note']}" if e.get("note") else ""))
    if not u["carry"]:
        a("    []")
    a("print_length_factors: {}")
    a("grids:")
    for k, v in st.GRIDS.items():
        a(f"  {k}: [" + ", ".join(str(x) for x in v) + "]")
    Path(path).write_text("\n".join(L) + "\n")


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--pages-csv", default=None)
    ap.add_argument("--out", default=str(st.CONSTANTS_PATH))
    ap.add_argument("--no-write", action="store_true")
    ap.add_argument("--report-only", action="store_true",
                    help="evaluate the existing constants.yaml, no fit")
    ap.add_argument("--buoy-drag", choices=("group", "rope", "strength"), default="strength")
    ap.add_argument("--t1", choices=("header", "printed"), default="printed",
                    help="T1 of a page: the header or the printed node-1 tension (default)")
    ap.add_argument("--buoy-row", choices=("report", "printed"), default="printed")
    ap.add_argument("--fit-buoy-row", action="store_true", help="fit the node-0 row too")
    ap.add_argument("--carry", action="append", default=None,
                    help="quantity@depth=factor[*], e.g. weight@1800=3.3333 (* = fit it)")
    ap.add_argument("--knots-a", type=lambda s: [float(v) for v in s.split(",")],
                    default=list(KNOTS_A))
    ap.add_argument("--knots-b", type=lambda s: [float(v) for v in s.split(",")],
                    default=list(KNOTS_B))
    ap.add_argument("--fix-b", default=None, help="e.g. 0.5:500 (report's profile B)")
    ap.add_argument("--b-step", type=lambda v: None if v.lower() == "none" else float(v),
                    default=None,
                    help="profile B as two levels, above and below this depth (ft), instead "
                         "of the free knots of --knots-b (default none: free knots)")
    ap.add_argument("--exclude", type=lambda s: [int(v) for v in s.split(",")], default=[])
    ap.add_argument("--only", type=lambda s: [int(v) for v in s.split(",")], default=None)
    ap.add_argument("--page-weight", type=lambda s: {int(k): float(v) for k, v in
                                                     (kv.split("=") for kv in s.split(","))},
                    default={})
    ap.add_argument("--w-tension", type=float, default=3.0)
    ap.add_argument("--w-theta", type=float, default=0.5)
    ap.add_argument("--w-length", type=float, default=0.3)
    ap.add_argument("--qx-lower-sign", type=int, default=1, choices=(1, -1))
    ap.add_argument("--fit-meter-weight", action="store_true",
                    help="fit the current meter's wet weight (stated 30 lb) as a check")
    ap.add_argument("--max-nfev", type=int, default=300)
    ap.add_argument("--t1-sigma", type=float, default=0.003,
                    help="relative T1 uncertainty for sensitivity page weights (0: off)")
    ap.add_argument("--y-sigma", type=float, default=1.0,
                    help="y reading/model uncertainty (%% of max offset) for those weights")
    ap.add_argument("--w-deficit", type=float, default=20.0,
                    help="weight of the equilibrium shortfall of pages with no solution")
    ap.add_argument("--stage2-nfev", type=int, default=60)
    ap.add_argument("--smooth", type=float, default=2.0,
                    help="weight of the current profiles' second-difference penalty")
    ap.add_argument("--prior-weight", type=float, default=1.0,
                    help="weight of the physical priors (PRIORS) on rope weights and the 2-in "
                         "nylon's strength (0: off)")
    ap.add_argument("--glass-buoy", choices=("steel", "stated", "fit"), default="steel",
                    help="buoy-drag strength of the glass rope: the steel's 20,000 lb "
                         "(default), the stated 32,300 lb, or fitted")
    ap.add_argument("--b-top", type=lambda v: None if v.lower() == "none" else float(v),
                    default=0.0,
                    help="hold profile B's knots above its step at this speed (kn; default 0, "
                         "'none': free; 0.5 is the report's text)")
    ap.add_argument("--cv", action="store_true",
                    help="leave-one-page-out cross-validation after the fit")
    ap.add_argument("--jobs", type=int, default=1, help="parallel processes for --cv")
    ap.add_argument("--slack-deg", type=float, default=60.0,
                    help="stage 1 leaves out pages whose printed anchor angle exceeds this")
    args = ap.parse_args([a for a in (argv if argv is not None else sys.argv[1:])])
    if args.fix_b:
        args.b_step = None
    if args.carry is None:
        args.carry = list(DEFAULT_CARRY)

    allpages = st.load_pages(args.pages_csv)
    pages = [pg for k, pg in sorted(allpages.items())
             if k not in args.exclude and (args.only is None or k in args.only)]
    if args.report_only:
        page_report(pages, st.load_constants(args.out), args)
        return 0
    user_weights = dict(args.page_weight)
    model, x, cost = fit(pages, args)
    consts = model.constants(x)
    u = model.unpack(x)
    print("rope weight in water (lb/ft):", {k: round(v, 5) for k, v in u["w"].items()})
    for k in ("A", "B"):
        print(f"current {k}:", ", ".join(f"{d:g} ft {v:.3f} kn" for d, v in zip(*u[k])))
    if "db" in u:
        for g, v in sorted(u["db"].items()):
            print("  D_B", g, round(v, 1))
    else:
        print("buoy-drag ratios:", {k: round(v, 5) for k, v in u["ratio"].items()},
              "effective strengths:", {k: round(v) for k, v in u["s_eff"].items()})
    for e in u["carry"]:
        print("carry-over:", e)
    print(f"current-meter wet weight: {u['meter_lb']:.2f} lb")
    print(f"weighted cost {cost:.4g}")
    rows = page_report([pg for k, pg in sorted(allpages.items())], consts, args)
    cv = None
    if args.cv:
        fitted_weights = dict(args.page_weight)
        cv = cross_validate(pages, args, user_weights, jobs=args.jobs)
        args.page_weight = fitted_weights
        cv_report(rows, cv)
    if not args.no_write:
        write_yaml(args.out, model, x, rows, cost, args, cv)
        print("wrote", args.out)
    return 0


if __name__ == "__main__":
    sys.exit(main())
