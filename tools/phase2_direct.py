#!/usr/bin/env python3
"""Direct integration of the TR65-79 Phase II perturbation equations (no analog machine).

Runs a case (Table 9, 'A'..'L') for a wave height and period to its steady periodic state
(fixed-step RK4 with a shooting/Newton solve for the periodic orbit, see
``analogsim.mooring.dynamics.run_periodic``) and prints the report's two tables:

* "Motions of nodes": rope angle (mean of the static angles above and below, deg), major-axis
  angle (deg from the vertical, positive in the sense of the rope angle), major and minor axis
  (ft, full lengths peak to peak), CW (X when the loop runs clockwise with y downstream to the
  right and up upward);
* tensions at the top / middle / bottom segment: mean, min, max, amplitude (= (max-min)/2), lb.

Examples::

    python tools/phase2_direct.py A --height 50 --period 32
    python tools/phase2_direct.py D --segments 10 --height 50 --period 32
    python tools/phase2_direct.py D --scan 2:6:0.25 --height 5        # node-1 tension vs period
    python tools/phase2_direct.py G --compare                          # all combos vs node_motions.csv
    python tools/phase2_direct.py A --height 50 --period 32 --json out.json
"""
from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from analogsim.mooring import dynamics as dyn  # noqa: E402


def _fmt_motions(rows, H, P):
    out = [f"{'H ft':>5} {'T s':>5} {'n':>2} {'rope':>6} {'maj ang':>8} {'major':>7} {'minor':>6}  CW"]
    for r in rows:
        out.append(f"{H:5.0f} {P:5.1f} {r['node']:2d} {r['rope_angle_deg']:6.1f} {r['major_axis_angle_deg']:8.1f} "
                   f"{r['major_axis_ft']:7.2f} {r['minor_axis_ft']:6.2f}  {'X' if r['cw'] else ''}")
    return "\n".join(out)


def _fmt_tensions(rows):
    out = [f"{'where':>7} {'seg':>3} {'rest':>8} {'mean':>8} {'min':>8} {'max':>8} {'ampl':>8}  (lb)"]
    for r in rows:
        out.append(f"{r['position']:>7} {r['segment']:3d} {r['rest_lb']:8.0f} {r['mean_lb']:8.0f} {r['min_lb']:8.0f} "
                   f"{r['max_lb']:8.0f} {r['amplitude_lb']:8.0f}")
    return "\n".join(out)


def _parse_scan(s):
    a, b, c = (float(v) for v in s.split(":"))
    return np.arange(a, b + 1e-9, c)


def fit_objective(res, min_ft=0.5):
    """Mean |log(sim/report)| of the major axes >= ``min_ft`` (legible, not suspect)."""
    v = [np.log(r["sim_major_ft"] / r["major_axis_ft"]) for r in res["rows"]
         if np.isfinite(r["major_axis_ft"]) and r["major_axis_ft"] >= min_ft and "suspect:major" not in r["flag"]]
    return float(np.mean(np.abs(v)))


def fit_kappa(case, lo=2e4, hi=1e6, iters=9, method="hb", log=print):
    """Best single spring constant (lb per unit strain) for a case: golden search in log(kappa)."""
    g = (np.sqrt(5) - 1) / 2
    a, b = np.log(lo), np.log(hi)
    cache = {}

    def f(lk):
        if lk not in cache:
            res = dyn.compare_case(case, cm=dyn.build_case_model(case, kappa=float(np.exp(lk))), method=method)
            cache[lk] = (fit_objective(res), res["major_median_rel_err"])
            log(f"  {case} kappa={np.exp(lk):9.0f}  mean|log| {cache[lk][0]:.4f}  median|rel| {cache[lk][1]:.4f}")
        return cache[lk][0]

    c, d = b - g * (b - a), a + g * (b - a)
    for _ in range(iters):
        if f(c) < f(d):
            b = d
        else:
            a = c
        c, d = b - g * (b - a), a + g * (b - a)
    best = min(cache, key=lambda k: cache[k][0])
    return {"case": case, "kappa_lb": float(np.exp(best)), "objective": cache[best][0],
            "median_rel_err": cache[best][1],
            "evaluations": [{"kappa_lb": float(np.exp(k)), "objective": v[0], "median_rel_err": v[1]}
                            for k, v in sorted(cache.items())]}


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("case", help="Table 9 case A-L (or a page number)")
    ap.add_argument("--height", type=float, default=15.0, help="wave height, peak to trough (ft)")
    ap.add_argument("--period", type=float, default=16.0, help="wave period (s)")
    ap.add_argument("--segments", type=int, default=None, help="override Table 9 (e.g. D with 10)")
    ap.add_argument("--kappa", type=float, default=None, help="spring constant override (lb per unit strain)")
    ap.add_argument("--meter-mass", type=float, default=None, help="current-meter mass (lb), default 105")
    ap.add_argument("--method", choices=["shooting", "transient", "hb"], default="shooting",
                    help="RK4 + Newton shooting (default), plain RK4 transient, or harmonic balance")
    ap.add_argument("--no-node1-terms", action="store_true", help="drop the node-1 higher-order terms")
    ap.add_argument("--scan", default=None, metavar="A:B:STEP", help="period scan; prints node-1 tension")
    ap.add_argument("--compare", action="store_true", help="all (H, T) of node_motions.csv for the case")
    ap.add_argument("--coefficients", action="store_true", help="print I, J, K, a, b, c, k_N, V_c per node")
    ap.add_argument("--json", default=None, help="write the results as JSON")
    ap.add_argument("--fit-kappa", action="store_true",
                    help="fit the single spring constant that best reproduces node_motions.csv for the case")
    a = ap.parse_args(argv)
    if a.fit_kappa:
        out = fit_kappa(a.case)
        print(json.dumps(out))
        if a.json:
            with open(a.json, "w") as fh:
                json.dump(out, fh, indent=1)
        return 0

    cm = dyn.build_case_model(a.case, a.segments, a.height, a.period, kappa=a.kappa,
                              meter_mass_lb=a.meter_mass, node1_higher_order=not a.no_node1_terms)
    rs = cm.rest
    print(f"case {a.case}: page {rs.page}, {rs.material}, depth {rs.depth_ft:.0f} ft, {rs.segments} segments, "
          f"T1 {rs.t1_lb:.0f} lb, rope {rs.total_length:.0f} ft; {cm.notes['kappa']}")
    w = dyn.natural_frequencies(cm)
    print("lowest natural periods (s): " + ", ".join(f"{2 * np.pi / x:.2f}" for x in w[:6]))
    result = {"case": a.case, "page": rs.page, "segments": rs.segments, "kappa_note": cm.notes["kappa"]}
    if a.coefficients:
        co = cm.coefficients()
        print(f"{'n':>2} {'m':>8} {'I':>8} {'J':>8} {'K':>8} {'phi':>6} {'kN':>8} {'kT':>7} {'Vc':>6}   (slug, deg, slug/ft, ft/s)")
        for r in co["nodes"]:
            print(f"{r['n']:2d} {r['m']:8.2f} {r['I']:8.2f} {r['J']:8.2f} {r['K']:8.3f} {r['phi_deg']:6.1f} "
                  f"{r['kN']:8.2f} {r['kT']:7.3f} {r['Vc']:6.2f}")
        print(f"{'n':>2} {'s':>7} {'theta':>6} {'T':>7} {'kappa':>9} {'a':>9} {'b':>9} {'c':>9}   (ft, deg, lb, lb/ft)")
        for r in co["segments"]:
            print(f"{r['n']:2d} {r['s']:7.0f} {r['theta_deg']:6.1f} {r['T']:7.0f} {r['kappa']:9.0f} {r['a']:9.3f} "
                  f"{r['b']:9.3f} {r['c']:9.2f}")
        result["coefficients"] = co
    t0 = time.time()
    if a.scan:
        periods = _parse_scan(a.scan)
        rows = []
        print(f"{'T s':>6} {'T1 mean':>8} {'min':>8} {'max':>8} {'ampl':>8}  {'anchor ampl':>11}")
        for P in periods:
            run = dyn.run_periodic(cm.with_excitation(height=a.height, period=float(P)), method=a.method)
            tt = dyn.tension_table(run)
            top, bot = tt[0], tt[-1]
            print(f"{P:6.2f} {top['mean_lb']:8.0f} {top['min_lb']:8.0f} {top['max_lb']:8.0f} {top['amplitude_lb']:8.0f}"
                  f"  {bot['amplitude_lb']:11.0f}")
            rows.append({"period_s": float(P), "top": top, "bottom": bot})
        result["scan"] = rows
    elif a.compare:
        res = dyn.compare_case(a.case, cm=cm, method=a.method)
        for (H, P), rr in sorted(res["runs"].items()):
            print(_fmt_motions(rr["motions"], H, P))
        print(f"major axes: median |rel err| {res['major_median_rel_err']:.3f} (bias {res['major_median_bias']:+.3f}, "
              f"n={res['n_major']}); minor axes: median |err| {res['minor_median_abs_err_ft']:.2f} ft "
              f"(bias {res['minor_median_bias_ft']:+.2f} ft); sense agreement {res['sense_agreement']:.2f}")
        result["compare"] = {k: v for k, v in res.items() if k not in ("runs", "rows")}
        result["rows"] = res["rows"]
    else:
        run = dyn.run_periodic(cm, method=a.method)
        mt, tt = dyn.motions_table(run), dyn.tension_table(run)
        print(f"converged: {bool(run.converged[0])} after {run.periods} period integrations")
        print("MOTIONS OF NODES")
        print(_fmt_motions(mt, a.height, a.period))
        print("TENSIONS")
        print(_fmt_tensions(tt))
        result.update(height_ft=a.height, period_s=a.period, motions=mt, tensions=tt)
    print(f"({time.time() - t0:.1f} s)")
    if a.json:
        with open(a.json, "w") as fh:
            json.dump(result, fh, indent=1, default=lambda o: o.item() if hasattr(o, "item") else str(o))
    return 0


if __name__ == "__main__":
    sys.exit(main())
