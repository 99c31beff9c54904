"""Why TR65-79 needed two phases: Phase II in absolute coordinates beside the perturbation patch.

For one case and a few waves, on the machine as it really was (a realism profile):

(a) the perturbation patch (``analogsim.mooring.phase2``, the report's Figure 29 circuit),
(b) the same rope in absolute coordinates, rest state plus motion on the same amplifiers
    (``analogsim.mooring.absolute``),
(c) the direct model's periodic solution of the same CaseModel (``dynamics.run_periodic``),

and, per node, the major and minor axes of the loop, per segment the tension amplitude (as the
record gives it, and "read" through the noise), with the errors of (a) and (b) against (c).
Also the rest check of (b): no wave, how far the machine's equilibrium lies from the rest state.

    python tools/absolute_vs_perturbation.py --out docs/figures          # C, 15 ft / 8 s and 5 ft / 8 s
    python tools/absolute_vs_perturbation.py --waves 15:8 --seeds 1965,1,2 --out /tmp/avp

writes ``absolute_vs_perturbation.png``, ``.csv`` and ``.md`` into ``--out``.
"""
from __future__ import annotations

import argparse
import csv
import io
import sys
import time
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from analogsim.errors import AnalogsimError  # noqa: E402
from analogsim.mooring import absolute as ab  # noqa: E402
from analogsim.recorders import atomic_write, save_figure  # noqa: E402

NAME = "absolute_vs_perturbation"
COLUMNS = ("height_ft", "period_s", "seed", "what", "unit", "reference", "perturbation",
           "absolute", "perturbation_err", "absolute_err", "perturbation_err_pct",
           "absolute_err_pct")


def run_all(case, waves, profile, seeds, periods, segments=4, progress=True, trim=False):
    """{(H, T): [Comparison per seed]} and the rest checks (ideal and profile)."""
    out = {}
    for H, T in waves:
        out[(H, T)] = []
        for seed in seeds:
            t0 = time.perf_counter()
            c = ab.compare(case, H, T, segments, profile=profile, seed=seed, periods=periods,
                           trim=trim)
            out[(H, T)].append(c)
            if progress:
                print(f"  {case} {H:g} ft / {T:g} s, seed {seed}: {time.perf_counter() - t0:.0f} s "
                      f"(lamps: perturbation {sorted(set(c.overloads['perturbation'])) or 'none'}, "
                      f"absolute {sorted(set(c.overloads['absolute'])) or 'none'})", flush=True)
    T0 = waves[0][1]
    rest = {"ideal": ab.rest_check(case, T0, segments, periods=periods),
            profile: ab.rest_check(case, T0, segments, periods=periods, profile=profile,
                                   seed=seeds[0])}
    return out, rest


def table_rows(results):
    rows = []
    for (H, T), comps in results.items():
        for c in comps:
            for r in ab.rows(c):
                rows.append({"height_ft": H, "period_s": T, "seed": c.seed, **r})
    return rows


def write_csv(rows, path):
    buf = io.StringIO()
    wr = csv.writer(buf, lineterminator="\n")
    wr.writerow(COLUMNS)
    for r in rows:
        wr.writerow([r[k] if not isinstance(r[k], float) else f"{r[k]:.6g}" for k in COLUMNS])
    with atomic_write(path) as fh:
        fh.write(buf.getvalue())


def _fmt(v, unit):
    return f"{v:,.0f}" if unit == "lb" else f"{v:.3f}"


def markdown(results, rest, profile, case):
    out = io.StringIO()
    w = out.write
    first = next(iter(results.values()))[0]
    d2, da = first.designs
    s2, sa = d2.scales, da.scales
    w(f"# Case {case}: perturbation patch vs absolute coordinates, on `{profile}`\n\n")
    w("Scales: perturbation patch (a) s_d = "
      f"{s2.s_d:g} V/ft on the node displacements; absolute patch (b) s_X = {sa.s_X:g} V/ft "
      f"(depth), s_Y = {sa.s_Y:g} V/ft (offset), s_D = {sa.s_D:g} V/ft (segment lengths), "
      f"s_T = {sa.s_T:g} V/lb (tensions). A 1-ft motion is {s2.s_d:g} V in (a), "
      f"{1000 * sa.s_X:g} mV (depth) and {1000 * sa.s_Y:g} mV (offset) in (b).\n\n")
    for (H, T), comps in results.items():
        seeds = [c.seed for c in comps]
        per = {}
        for c in comps:
            for r in ab.rows(c):
                per.setdefault(r["what"], []).append(r)
        w(f"## {H:g} ft / {T:g} s (seeds {', '.join(map(str, seeds))}; "
          f"{comps[0].absolute.periods} periods from the pre-run orbit)\n\n")
        multi = len(comps) > 1
        w("| quantity | reference (c) | perturbation (a) | error (a) | absolute (b) | error (b) |\n")
        w("|---|---|---|---|---|---|\n")
        for what, rs in per.items():
            u = rs[0]["unit"]
            ref = rs[0]["reference"]
            va = np.array([r["perturbation"] for r in rs])
            vb = np.array([r["absolute"] for r in rs])
            ea = np.array([r["perturbation_err_pct"] for r in rs])
            eb = np.array([r["absolute_err_pct"] for r in rs])

            def err(e):
                s = f"{e.mean():+.2f} %"
                return s + (f" ({e.min():+.1f} .. {e.max():+.1f})" if multi else "")
            w(f"| {what} ({u}) | {_fmt(ref, u)} | {_fmt(va.mean(), u)} | {err(ea)} | "
              f"{_fmt(vb.mean(), u)} | {err(eb)} |\n")
        lamps_a = sorted({x for c in comps for x in c.overloads["perturbation"]})
        lamps_b = sorted({x for c in comps for x in c.overloads["absolute"]})
        w(f"\nOverload lamps: (a) {', '.join(lamps_a) or 'none'}; (b) {', '.join(lamps_b) or 'none'}. "
          f"Engine time per run: (a) {np.mean([c.seconds['perturbation'] for c in comps]):.0f} s, "
          f"(b) {np.mean([c.seconds['absolute'] for c in comps]):.0f} s.\n\n")
    w("## Rest check of the absolute patch (no wave, integrators at the rest state)\n\n")
    w("| machine | largest node displacement, depth (ft) | offset (ft) | largest tension change (lb) | lamps |\n")
    w("|---|---|---|---|---|\n")
    for k, r in rest.items():
        w(f"| {k} | {r['max_dx_ft']:.4f} | {r['max_dy_ft']:.4f} | {r['max_dT_lb']:.1f} | "
          f"{', '.join(r['overloads']) or 'none'} |\n")
    w(f"\n({rest['ideal']['periods']} wave periods of OPERATE.)\n")
    return out.getvalue()




def figure(results, path, profile):
    waves = list(results)
    M = next(iter(results.values()))[0].reference.cm.M
    fig, axes = plt.subplots(len(waves), M + 1, figsize=(4.0 * (M + 1), 3.8 * len(waves)),
                             squeeze=False)
    styles = {"reference": dict(color="k", lw=2.0, label="(c) direct model"),
              "perturbation": dict(color="tab:blue", lw=1.2, ls="--", label="(a) perturbation patch"),
              "absolute": dict(color="tab:red", lw=0.8, label="(b) absolute patch")}
    for i, (H, T) in enumerate(waves):
        c = results[(H, T)][0]
        for n in range(1, M + 1):
            ax = axes[i, n - 1]
            for k, st in styles.items():
                run = getattr(c, k)
                ax.plot(run.y[:, n, 0], -run.x[:, n, 0], **st)
            ax.set_aspect("equal", adjustable="datalim")
            ax.set_title(f"{H:g} ft / {T:g} s, node {n}", fontsize=9)
            ax.set_xlabel("y' downstream (ft)", fontsize=8)
            ax.set_ylabel("-x' up (ft)", fontsize=8)
            ax.tick_params(labelsize=7)
            ax.grid(alpha=0.3)
            if i == 0 and n == 1:
                ax.legend(fontsize=7, loc="best")
        ax = axes[i, M]
        labels, ea, eb = [], [], []
        for c in results[(H, T)]:
            rs = ab.rows(c)
            sel = [r for r in rs if ("axis" in r["what"]) or ("amplitude, read" in r["what"])]
            labels = [r["what"].replace("node ", "n").replace("segment ", "T").replace(" tension amplitude, read", "")
                      .replace(" major axis", " maj").replace(" minor axis", " min") for r in sel]
            ea.append([abs(r["perturbation_err_pct"]) for r in sel])
            eb.append([abs(r["absolute_err_pct"]) for r in sel])
        ea, eb = np.array(ea), np.array(eb)
        x = np.arange(len(labels))
        for arr, dx, col, lab in ((ea, -0.2, "tab:blue", "(a) perturbation"), (eb, 0.2, "tab:red", "(b) absolute")):
            m = np.maximum(arr.mean(0), 1e-3)
            yerr = None
            if arr.shape[0] > 1:
                yerr = np.array([m - np.maximum(arr.min(0), 1e-3), arr.max(0) - m])
            ax.bar(x + dx, m, width=0.4, color=col, label=lab, yerr=yerr, capsize=2)
        ax.set_yscale("log")
        ax.set_xticks(x)
        ax.set_xticklabels(labels, rotation=60, fontsize=7)
        ax.set_ylabel("|error| against (c), %", fontsize=8)
        ax.set_title(f"{H:g} ft / {T:g} s: errors on {profile}", fontsize=9)
        ax.grid(alpha=0.3, axis="y")
        ax.legend(fontsize=7)
    fig.suptitle("TR65-79 Case C: node loops and errors, perturbation vs absolute coordinates", fontsize=11)
    fig.tight_layout()
    save_figure(fig, path)
    plt.close(fig)
    return path


BREAKDOWN = ("pot_loading", "pot_resolution", "pot_set", "resolver_wiper_noise",
             "resolver_static_error", "amplifier_offset", "integrator_drift", "squarer_segments",
             "servo_dynamics", "resolver_dynamics", "multiplier_static_error", "overload_recovery")


def breakdown(case, H, T, profile, seed, periods, effects=BREAKDOWN):
    """Each effect of the profile on its own (``Profile.only``; pot_set with pot_loading, as it
    acts only with it): the largest |error| of each quantity for (a) and (b)."""
    from analogsim.realism import load_profile
    prof = load_profile(profile)
    out = []
    for eff in ("all",) + tuple(effects):
        if eff != "all" and eff not in prof.active:
            continue
        if eff == "all":
            pr = prof
        elif eff == "pot_set":
            pr = prof.only("pot_loading", "pot_set")
        else:
            pr = prof.only(eff)
        c = ab.compare(case, H, T, 4, profile=pr, seed=seed, periods=periods)
        rs = ab.rows(c)
        row = {"effect": eff if eff != "pot_set" else "pot_loading + pot_set"}
        for k in ("perturbation", "absolute"):
            for q, sel in (("major_pct", " major axis"), ("minor_pct", " minor axis"),
                           ("Tamp_pct", "tension amplitude"), ("Tread_pct", "amplitude, read")):
                vals = [abs(r[f"{k}_err_pct"]) for r in rs if r["what"].endswith(sel)]
                row[f"{k}_{q}"] = max(vals)
            vals = [abs(r[f"{k}_err"]) for r in rs if r["what"].endswith("mean tension")]
            row[f"{k}_Tmean_lb"] = max(vals)
            row[f"{k}_lamps"] = " ".join(sorted(set(c.overloads[k])))
        out.append(row)
        print(f"  breakdown {eff}: (a) major {row['perturbation_major_pct']:.2f} % (b) major "
              f"{row['absolute_major_pct']:.2f} %", flush=True)
    return out


def breakdown_markdown(rows, H, T, seed, periods):
    out = io.StringIO()
    w = out.write
    w(f"## Each effect alone, {H:g} ft / {T:g} s, seed {seed}, {periods} periods: largest |error| "
      f"over nodes / segments\n\n")
    w("| effect | (a) major | (b) major | (a) minor | (b) minor | (a) T amplitude | (b) T amplitude "
      "| (a) T read | (b) T read | (a) mean T (lb) | (b) mean T (lb) | lamps (a) / (b) |\n")
    w("|---|---|---|---|---|---|---|---|---|---|---|---|\n")
    for r in rows:
        cells = []
        for q in ("major_pct", "minor_pct", "Tamp_pct", "Tread_pct"):
            cells += [f"{r['perturbation_' + q]:.2f} %", f"{r['absolute_' + q]:.2f} %"]
        cells += [f"{r['perturbation_Tmean_lb']:.0f}", f"{r['absolute_Tmean_lb']:.0f}"]
        lamps = f"{r['perturbation_lamps'] or '-'} / {r['absolute_lamps'] or '-'}"
        w(f"| {r['effect']} | " + " | ".join(cells) + f" | {lamps} |\n")
    return out.getvalue()


def parse_waves(text):
    out = []
    for item in text.split(","):
        h, p = item.split(":")
        out.append((float(h), float(p)))
    return out


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--case", default="C", help="a 4-segment case (C, D, E, F, K, L)")
    ap.add_argument("--waves", default="15:8,5:8", help="H:T pairs, ft:s")
    ap.add_argument("--profile", default="pace-231r")
    ap.add_argument("--seeds", default="1965,1,2", help="comma-separated realism seeds")
    ap.add_argument("--periods", type=int, default=8, help="wave periods of OPERATE per run")
    ap.add_argument("--out", default="docs/figures")
    ap.add_argument("--breakdown", action="store_true",
                    help="also each effect alone, at the first wave and seed (slow: ~14 runs)")
    ap.add_argument("--only-breakdown", action="store_true", help="the breakdown alone")
    ap.add_argument("--trim", action="store_true",
                    help="balance each machine patch with the wave off first (ab.trim_constants); "
                         "outputs named absolute_vs_perturbation_trimmed.*")
    args = ap.parse_args(argv)
    try:
        waves = parse_waves(args.waves)
        seeds = [int(s) for s in args.seeds.split(",")]
    except ValueError:
        print("absolute_vs_perturbation: error: --waves H:T[,H:T] and --seeds N[,N] expect numbers",
              file=sys.stderr)
        return 2
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    if args.breakdown or args.only_breakdown:
        H, T = waves[0]
        try:
            bd = breakdown(args.case.upper(), H, T, args.profile, seeds[0], args.periods)
        except AnalogsimError as err:
            print(f"absolute_vs_perturbation: error: {err.one_line()}", file=sys.stderr)
            return 2
        text = breakdown_markdown(bd, H, T, seeds[0], args.periods)
        with atomic_write(out / f"{NAME}_breakdown.md") as fh:
            fh.write(text)
        print(text)
        if args.only_breakdown:
            return 0
    try:
        results, rest = run_all(args.case.upper(), waves, args.profile, seeds, args.periods,
                                trim=args.trim)
    except AnalogsimError as err:
        print(f"absolute_vs_perturbation: error: {err.one_line()}", file=sys.stderr)
        return 2
    name = NAME + ("_trimmed" if args.trim else "")
    write_csv(table_rows(results), out / f"{name}.csv")
    md = markdown(results, rest, args.profile, args.case.upper())
    if args.trim:
        md = md.replace("\n\n", "\n\nBoth machine patches balanced with the wave off before each run "
                        "(`absolute.trim_constants`: the constant pots into the acceleration summers "
                        "trimmed until these read zero at rest). The rest check below is untrimmed.\n\n", 1)
    with atomic_write(out / f"{name}.md") as fh:
        fh.write(md)
    figure(results, out / f"{name}.png", args.profile)
    print(md)
    print(f"wrote {out / name}.png, .csv, .md")
    return 0


if __name__ == "__main__":
    sys.exit(main())
