#!/usr/bin/env python3
"""Scaling study on the machine as it really was (a realism profile, default pace-231r).

(a) Amplitude scaling. The same problem, a damped spring-mass driven by a force step,

        x'' + c x' + k x = F,   x(0) = x'(0) = 0,   c = 0.8, k = 4, F = 2  (x_ss = 0.5 m)

    (patches/problems/forced_spring_mass.yaml) scaled by analogsim.scaling with amplitude
    factor a (X = 100 a x, V = 100 a x' volts; `analogsim compare` with --scalings a ...):
    only the forcing pot changes (2 a on -REF into a gain-1 input, 0.2 a on gain 10 above 0.5). Small a: the signals are small beside the
    offsets, drift and the four-digit dials (a coefficient of 0.000356 is set as 0.0004); large
    a: the amplifiers overload (peak |V| > 100). Error = largest |x_machine - x_exact| over the
    run, in % of the problem's peak |x| (0.763 m), against the largest amplifier's peak |V|.

(b) Time scaling. A harmonic oscillator x'' = -x, x(0) = 0.8 (X = 100 x, V = 100 x'), a servo
    multiplier forming M = X V / 100 and an integrator Z = 200 z with z' = x x' (so
    z = (x^2 - 0.64) / 2), and an inverse resolver on (X, V) whose r output should read 80 V.
    It runs for one problem period at several beta (machine seconds per problem second): every
    integrator rate is 1/beta (x 2 for Z), set by the time-scale switch (x10 when needed), the
    input gain (1 or 10) and a pot. Fast (small beta): the servos lag and the resolver's rate
    limit is hit; slow (large beta): drift has longer to act. Errors of x, z and r in % of
    their peaks (0.8, 0.32, 0.8).

Outputs in --out: ``amplitude_scaling.csv`` / ``.png``, ``time_scaling.csv`` / ``.png`` and
``summary.txt``. ``--breakdown`` adds one run per effect alone (which effect dominates where).

    python tools/scaling_study.py --out study/
    python tools/scaling_study.py --out study/ --breakdown --seeds 1965,1,2
    python tools/scaling_study.py --out /tmp/s --quick           # a few points, for a smoke test
"""
from __future__ import annotations

import argparse
import csv
import math
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

from analogsim.patch import load_patch_text  # noqa: E402
from analogsim.scaling import load_problem, scale_problem  # noqa: E402
from analogsim.scaling.builder import PatchBuilder  # noqa: E402
from analogsim.scaling.compare import recovered, run_scaled  # noqa: E402
from analogsim.realism import apply, load_profile  # noqa: E402
from analogsim.realism import compile as realism_compile  # noqa: E402

# ---------------------------------------------------------------------------------------------
# (a) amplitude scaling: the problem file patches/problems/forced_spring_mass.yaml, scaled by
# analogsim.scaling (the same code as `analogsim compare ... --scalings A B C`)
# ---------------------------------------------------------------------------------------------
PROBLEM = ROOT / "patches" / "problems" / "forced_spring_mass.yaml"
C, K, F = 0.8, 4.0, 2.0
AMPLITUDE_SCALES = [10 ** (e / 4) for e in range(-11, 3)]  # 0.0018 .. 3.16
QUICK_SCALES = [0.003, 0.03, 0.3, 1.0, 2.0]


def amplitude_scaled(a, duration=15.0):
    """The forced spring-mass at amplitude scale a (X = 100 a x): a Scaled (patch and sheet)."""
    problem = load_problem(PROBLEM)
    problem.t_end = float(duration)
    return scale_problem(problem, "bounds", amplitude=a)


def amplitude_patch(a, duration=15.0):
    """The patch text of the forced spring-mass at amplitude scale a."""
    return amplitude_scaled(a, duration).text()


def forced_exact(t):
    w0 = math.sqrt(K)
    z = C / (2 * w0)
    wd = w0 * math.sqrt(1 - z * z)
    xs = F / K
    return xs * (1 - np.exp(-z * w0 * t) * (np.cos(wd * t) + z / math.sqrt(1 - z * z)
                                            * np.sin(wd * t)))


FORCED_PEAK = (F / K) * (1 + math.exp(-math.pi * (C / (2 * math.sqrt(K)))
                                      / math.sqrt(1 - (C / (2 * math.sqrt(K))) ** 2)))


def run_text(text, profile, seed, step=None):
    patch = load_patch_text(text, file="<study>")
    program = realism_compile(apply(patch, profile, seed=seed))
    return program.run(step=step), program


def amplitude_case(a, profile, seed, duration):
    scaled = amplitude_scaled(a, duration)
    r = run_scaled(scaled, profile, seed)
    t, got = recovered(scaled, r)
    err = np.max(np.abs(got["x"] - forced_exact(t)))
    peak_v = max(r.peaks.values())
    forcing = [c for c in scaled.circuit.coefficients if c["term"].endswith("*1")]
    return {"err_pct": 100 * err / FORCED_PEAK, "peak_v": peak_v,
            "overloads": " ".join(o.signal for o in r.overloads),
            "forcing_dial": forcing[0]["setting"] if forcing else None}


def amplitude_study(profile, seeds, scales, duration, breakdown):
    ideal = load_profile("ideal")
    effects = _relevant(amplitude_patch(1.0), profile) if breakdown else []
    # the peak every amplifier would need: the problem is linear, so a times the peak at a = 1
    # (the machine's own peak stops at the reference once an integrator overloads)
    unit_peak = amplitude_case(1.0, ideal, 0, duration)["peak_v"]
    rows = []
    for a in scales:
        t0 = time.time()
        row = {"scale": a, "peak_needed_v": a * unit_peak}
        base = amplitude_case(a, ideal, 0, duration)
        row.update(peak_v=base["peak_v"], err_ideal_pct=base["err_pct"],
                   overloads_ideal=base["overloads"])
        real = [amplitude_case(a, profile, s, duration) for s in seeds]
        row.update(err_real_pct=float(np.mean([c["err_pct"] for c in real])),
                   err_real_max_pct=float(np.max([c["err_pct"] for c in real])),
                   peak_v_real=float(np.max([c["peak_v"] for c in real])),
                   overloads_real=real[0]["overloads"], forcing_dial=real[0]["forcing_dial"])
        for eff in effects:
            alone = _only(profile, eff)
            row[f"err_{eff}_pct"] = float(np.mean([amplitude_case(a, alone, s, duration)
                                                   ["err_pct"] for s in seeds]))
        rows.append(row)
        print(f"  a = {a:8.4g}: peak {row['peak_needed_v']:8.3f} V, error ideal "
              f"{row['err_ideal_pct']:.2e} %, {profile.name} {row['err_real_pct']:.2e} % "
              f"({time.time() - t0:.1f} s)", flush=True)
    return rows, effects


# ---------------------------------------------------------------------------------------------
# (b) time scaling
# ---------------------------------------------------------------------------------------------
BETAS = [0.02, 0.05, 0.1, 0.2, 0.5, 1.0, 2.0, 5.0, 10.0, 20.0, 50.0]
QUICK_BETAS = [0.05, 1.0, 10.0]
X0 = 0.8


def _rate(rate, k):
    """(gain, pot) with k * gain * pot = rate (gain 1 when it will do)."""
    if rate / k <= 1.0 + 1e-12:
        return 1, rate / k
    if rate / (10 * k) <= 1.0 + 1e-12:
        return 10, rate / (10 * k)
    raise ValueError(f"rate {rate:g}/s is beyond the machine at time scale {k:g}")


def timescale_patch(beta, periods=1.0):
    """The oscillator + servo product + resolver at beta machine seconds per problem second."""
    r_osc, r_z = 1.0 / beta, 2.0 / beta
    k = 10 if max(r_osc, r_z) > 10 else 1
    g1, p1 = _rate(r_osc, k)
    g3, p3 = _rate(r_z, k)
    duration = beta * 2 * math.pi * periods
    interval = duration / 500
    b = PatchBuilder(f"oscillator with servo product and resolver, beta {beta:g}",
                     time_scale=k, beta=beta)
    b.add("integrator", name="I01", gains={"in1": g1}, ic=0, note="V = 100 x'")
    b.add("integrator", name="I02", gains={"in1": g1}, note="X = 100 x")
    b.add("integrator", name="I03", gains={"in1": g3}, ic=0, note="Z = 200 z")
    b.add("inverter", name="A01", note="-V")
    b.add("inverter", name="A02", note="-M")
    b.add("pot", name="P01", setting=p1)
    b.add("pot", name="P02", setting=p1)
    b.add("pot", name="P03", setting=X0, note="X(0) = 80 V")
    b.add("pot", name="P04", setting=p3)
    b.add("servo_multiplier", name="SM1", note="M = X V / 100")
    b.add("resolver", name="SR1", mode="inverse", note="r = hypot(X, V) = 80 V")
    for src, dst in (("I02", "P01"), ("I02", "SM1.shaft"), ("I02", "SR1.x"), ("P01", "I01.in1"),
                     ("I01", "A01"), ("I01", "SM1.in1"), ("I01", "SR1.y"), ("A01", "P02"),
                     ("P02", "I02.in1"), ("-REF", "P03"), ("P03", "I02.ic"), ("SM1.out1", "A02"),
                     ("A02", "P04"), ("P04", "I03.in1")):
        b.wire(src, dst)
    b.run = {"duration": duration, "record_interval": interval}
    text = b.text()
    return text, {"time_scale": k, "gain": g1, "pot": p1, "duration": duration}


STEPS = {"per_period": 3000}


def timescale_step(beta):
    """RK4 step: STEPS["per_period"] per problem period, at most 0.01 s (servo wn h <= 0.94)."""
    return min(0.01, beta * 2 * math.pi / STEPS["per_period"])


def timescale_case(beta, profile, seed):
    text, info = timescale_patch(beta)
    r, _ = run_text(text, profile, seed, step=timescale_step(beta))
    op = np.r_[True, np.diff(r.t) > 0]
    t = r.t_problem[op]
    x_exact = X0 * np.cos(t)
    x = r.signal("I02")[op] / 100
    z = r.signal("I03")[op] / 200
    rr = r.signal("SR1.r")[op] / 100
    return {"err_x_pct": 100 * np.max(np.abs(x - x_exact)) / X0,
            "err_z_pct": 100 * np.max(np.abs(z - (x_exact ** 2 - X0 ** 2) / 2)) / (X0 ** 2 / 2),
            "err_r_pct": 100 * np.max(np.abs(rr - X0)) / X0,
            "peak_v": max(r.peaks.values()),
            "overloads": " ".join(o.signal for o in r.overloads), **info}


def timescale_study(profile, seeds, betas, breakdown):
    ideal = load_profile("ideal")
    effects = _relevant(timescale_patch(1.0)[0], profile) if breakdown else []
    rows = []
    for beta in betas:
        t0 = time.time()
        base = timescale_case(beta, ideal, 0)
        row = {"beta": beta, "time_scale": base["time_scale"], "gain": base["gain"],
               "pot": base["pot"], "machine_duration_s": base["duration"],
               "step_s": timescale_step(beta)}
        for q in ("x", "z", "r"):
            row[f"err_{q}_ideal_pct"] = base[f"err_{q}_pct"]
        real = [timescale_case(beta, profile, s) for s in seeds]
        for q in ("x", "z", "r"):
            row[f"err_{q}_real_pct"] = float(np.mean([c[f"err_{q}_pct"] for c in real]))
        row["overloads_real"] = real[0]["overloads"]
        for eff in effects:
            alone = [timescale_case(beta, _only(profile, eff), s) for s in seeds]
            for q in ("x", "z", "r"):
                row[f"err_{q}_{eff}_pct"] = float(np.mean([c[f"err_{q}_pct"] for c in alone]))
        rows.append(row)
        print(f"  beta = {beta:6g}: error x {row['err_x_real_pct']:.2e} %, z "
              f"{row['err_z_real_pct']:.2e} %, r {row['err_r_real_pct']:.2e} % "
              f"(ideal x {row['err_x_ideal_pct']:.1e} %) ({time.time() - t0:.1f} s)", flush=True)
    return rows, effects


# ---------------------------------------------------------------------------------------------
# output
# ---------------------------------------------------------------------------------------------
def _relevant(text, profile):
    """Breakdown groups: each of the profile's enabled effects that acts on some component of
    the patch, alone, except pot-set, which acts only on a loaded pot: it comes as the real
    procedure, loading + pot-set + dial resolution together (pot_loading alone is the careless
    programmer who sets the dials unloaded)."""
    info = apply(load_patch_text(text, file="<study>"), profile).realism
    used = {e for effects in info.replaced.values() for e in effects}
    groups = []
    for e in profile.active:
        if e not in used:
            continue
        if e == "pot_set":
            if "pot_loading" in used:
                groups.append("+".join(g for g in ("pot_loading", "pot_set", "pot_resolution")
                                       if g in used))
            continue
        groups.append(e)
    return groups


def _only(profile, group):
    return profile.only(*group.split("+"))


FLOOR = 1e-5  # % : smaller errors are drawn at the floor of the plots


def write_csv(rows, path):
    keys = []
    for r in rows:
        keys += [k for k in r if k not in keys]
    with open(path, "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=keys)
        w.writeheader()
        for r in rows:
            w.writerow({k: (f"{v:.6g}" if isinstance(v, float) else v) for k, v in r.items()})


def plot_amplitude(rows, effects, profile, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(10.5, 5.5))
    peak = np.array([r["peak_needed_v"] for r in rows])
    ax.loglog(peak, [r["err_real_pct"] for r in rows], "o-", lw=2, color="k",
              label=f"{profile.name} (all effects)")
    ax.loglog(peak, [max(r["err_ideal_pct"], FLOOR) for r in rows], "s--", color="0.5",
              label=f"ideal machine (below {FLOOR:g} % drawn at {FLOOR:g})")
    for i, eff in enumerate(effects):
        ax.loglog(peak, [max(r[f"err_{eff}_pct"], FLOOR) for r in rows], ".:",
                  color=plt.cm.tab20(i % 20), label=f"{eff} alone")
    ax.set_ylim(FLOOR / 2, None)
    ax.axvline(100.0, color="r", lw=1)
    ax.text(105, ax.get_ylim()[0] * 3, "overload\n(> reference)", color="r", fontsize=8)
    ax.set_xlabel("largest amplifier's peak |V| the problem needs, volts (a x peak at a = 1)")
    ax.set_ylabel("max |x - x_exact|, % of the peak |x|")
    ax.set_title("(a) forced spring-mass at several amplitude scalings")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    fig.tight_layout()
    fig.savefig(path, dpi=130)
    plt.close(fig)


def plot_timescale(rows, effects, profile, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(1, 3, figsize=(17, 5.5), sharex=True)
    beta = np.array([r["beta"] for r in rows])
    for ax, q, title in zip(axes, ("x", "z", "r"), ("x (integrators)", "z = int x x' (servo "
                                                    "multiplier)", "r (inverse resolver)")):
        ax.loglog(beta, [max(r[f"err_{q}_real_pct"], FLOOR) for r in rows], "o-", lw=2,
                  color="k", label=f"{profile.name} (all effects)")
        ax.loglog(beta, [max(r[f"err_{q}_ideal_pct"], FLOOR) for r in rows], "s--",
                  color="0.5", label=f"ideal machine (below {FLOOR:g} % drawn at {FLOOR:g})")
        for i, eff in enumerate(effects):
            ax.loglog(beta, [max(r[f"err_{q}_{eff}_pct"], FLOOR) for r in rows], ".:",
                      color=plt.cm.tab20(i % 20), label=f"{eff} alone")
        ax.set_ylim(FLOOR / 2, None)
        ax.set_title(title)
        ax.set_xlabel("beta, machine seconds per problem second")
        ax.grid(True, which="both", alpha=0.3)
    axes[0].set_ylabel("max error over one period, % of peak")
    axes[-1].legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    fig.suptitle("(b) the same problem at several time scales: servo lag when fast, drift "
                 "when slow")
    fig.tight_layout()
    fig.savefig(path, dpi=130)
    plt.close(fig)


def summarise(amp_rows, ts_rows, profile):
    out = [f"profile {profile.name}", ""]
    if amp_rows:
        ok = [r for r in amp_rows if r["peak_needed_v"] < 100]
        best = min(ok or amp_rows, key=lambda r: r["err_real_pct"])
        out.append("(a) amplitude scaling (forced spring-mass):")
        out.append(f"    smallest error {best['err_real_pct']:.3g} % at a = {best['scale']:.3g} "
                   f"(peak {best['peak_needed_v']:.1f} V)")
        for r in amp_rows:
            out.append(f"    a = {r['scale']:8.4g}  peak {r['peak_needed_v']:9.3f} V  error "
                       f"{r['err_real_pct']:10.3g} % (ideal {r['err_ideal_pct']:.2g} %)"
                       f"  {r['overloads_real']}")
    if ts_rows:
        out.append("(b) time scaling (oscillator, servo product, resolver):")
        for r in ts_rows:
            out.append(f"    beta = {r['beta']:6g}  x {r['err_x_real_pct']:9.3g} %  z "
                       f"{r['err_z_real_pct']:9.3g} %  r {r['err_r_real_pct']:9.3g} %"
                       f"  {r['overloads_real']}")
    return "\n".join(out) + "\n"


def read_csv(path):
    rows = []
    with open(path, newline="") as fh:
        for r in csv.DictReader(fh):
            row = {}
            for k, v in r.items():
                try:
                    row[k] = float(v)
                except ValueError:
                    row[k] = v
            rows.append(row)
    return rows


def _groups_from(rows, prefix, suffix="_pct", skip=("ideal", "real", "real_max")):
    keys = [k for k in rows[0] if k.startswith(prefix) and k.endswith(suffix)]
    names = [k[len(prefix):-len(suffix)] for k in keys]
    return [n for n in names if n not in skip]


def replot(out, profile):
    """Redraw the figures from the CSV files in ``out``."""
    done = 0
    if (out / "amplitude_scaling.csv").is_file():
        rows = read_csv(out / "amplitude_scaling.csv")
        plot_amplitude(rows, _groups_from(rows, "err_"), profile, out / "amplitude_scaling.png")
        done += 1
    if (out / "time_scaling.csv").is_file():
        rows = read_csv(out / "time_scaling.csv")
        groups = [g for g in _groups_from(rows, "err_x_") if g not in ("ideal", "real")]
        plot_timescale(rows, groups, profile, out / "time_scaling.png")
        done += 1
    print(f"redrew {done} figure(s) in {out}")
    return 0 if done else 1


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", required=True, help="output folder (created)")
    ap.add_argument("--profile", default="pace-231r", help="realism profile name or path")
    ap.add_argument("--seeds", default=None,
                    help="comma-separated seeds; errors are averaged (default: the profile's)")
    ap.add_argument("--breakdown", action="store_true", help="also run each effect alone")
    ap.add_argument("--only", choices=("amplitude", "time"), help="run one study")
    ap.add_argument("--quick", action="store_true", help="a few points, short runs")
    ap.add_argument("--scales", default=None, help="comma-separated amplitude scales for (a)")
    ap.add_argument("--betas", default=None, help="comma-separated betas for (b)")
    ap.add_argument("--duration", type=float, default=None,
                    help="(a): problem seconds per run (default 15, --quick 5)")
    ap.add_argument("--plot-only", action="store_true",
                    help="redraw the figures from the CSV files already in --out")
    ap.add_argument("--steps-per-period", type=int, default=STEPS["per_period"],
                    help="(b): RK4 steps per problem period (at most 0.01 s each)")
    args = ap.parse_args(argv)
    STEPS["per_period"] = args.steps_per_period
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    profile = load_profile(args.profile)
    seeds = [int(s) for s in args.seeds.split(",")] if args.seeds else [profile.seed]
    if args.plot_only:
        return replot(out, profile)
    amp_rows, ts_rows = [], []
    if args.only in (None, "amplitude"):
        print(f"(a) amplitude scaling under {profile.name}", flush=True)
        scales = QUICK_SCALES if args.quick else AMPLITUDE_SCALES
        if args.scales:
            scales = [float(v) for v in args.scales.split(",")]
        duration = args.duration or (5.0 if args.quick else 15.0)
        amp_rows, effects = amplitude_study(profile, seeds, scales, duration, args.breakdown)
        write_csv(amp_rows, out / "amplitude_scaling.csv")
        plot_amplitude(amp_rows, effects, profile, out / "amplitude_scaling.png")
    if args.only in (None, "time"):
        print(f"(b) time scaling under {profile.name}", flush=True)
        betas = QUICK_BETAS if args.quick else BETAS
        if args.betas:
            betas = [float(v) for v in args.betas.split(",")]
        ts_rows, effects = timescale_study(profile, seeds, betas, args.breakdown)
        write_csv(ts_rows, out / "time_scaling.csv")
        plot_timescale(ts_rows, effects, profile, out / "time_scaling.png")
    text = summarise(amp_rows, ts_rows, profile)
    (out / "summary.txt").write_text(text)
    print(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
