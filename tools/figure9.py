"""TR65-79 Figure 9 reproduced qualitatively: a noisy strip-chart record of the tensions.

The report (p. 33, "Analog Computer Outputs"): "The portions of two separate records shown in
Figure 9 include one of the noisiest, purposely chosen to give a feeling for the worst
conditions encountered. ... even here the true signal may be extracted from the noise by
reading the middle of the densest portion of the trace." (p. 41): "Noise in the system most
likely arose from the wiper contacts of the resolvers. These small noise sources probably were
exciting the individual vibrating systems formed by current meter masses and the connecting
rope segments."

The Phase II circuit (``analogsim.mooring.phase2``) is run on the machine as it really was
(``--profile``, default pace-231r, seeded): its one resolver, the constant-speed resolver SC1
that makes the buoy ellipse, carries wiper noise, which shakes the buoy and, through the rope
segments, the nodes. Four runs of the same design, the same seed:

* ``ideal``: the ideal machine;
* ``clean``: the profile without ``resolver_wiper_noise`` (the record the noise spoils);
* ``profile``: the profile as it is (wiper noise ``rms_fraction`` 5e-4, the profile's estimate);
* ``noisiest``: the wiper noise ``--worst`` times stronger (default 20, rms 1 % of the
  excitation: the report's "one of the noisiest" records; at the profile's own estimate the
  noise is too small to see on a tension channel, docs/realism.md).

Each is run ``--settle`` wave periods (20) from the pre-run ICs, then ``--show`` periods are recorded
at ``--samples`` per period. The strip chart (``figure9_noisy_stripchart.png``) shows the
tensions at the top, middle and bottom segment (the report's T1 ... T10 channels, 20 mm wide)
of the noisiest record, with the midline a reader would draw: the middle of the densest portion
of the trace, here a running median over ``--window`` of a period (1/32). The table
(``figure9_table.csv``, and printed) gives per channel and record: the signal amplitude
(half the peak-to-peak of the clean record), the noise rms (the record less the clean record),
the amplitude and mean read from the midline, and the errors of that reading against the
clean and the ideal records.

    python tools/figure9.py --out docs/figures                  # Case C, 15 ft / 8 s
    python tools/figure9.py --case A --height 15 --period 16 --segments 10 --out /tmp/f9A
"""
from __future__ import annotations

import argparse
import csv
import sys
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from analogsim import realism as rl
from analogsim.mooring import phase2 as p2

ROOT = Path(__file__).resolve().parents[1]


@dataclass
class Record:
    """The recorded window of one run: problem time (s) and tension (lb) per channel."""

    name: str
    t: np.ndarray
    tension: dict          # position -> lb (rest tension + perturbation)
    overloads: list


def _tension_signal(dsg, n):
    amp = getattr(p2, "tension_amp", None)
    return f"A{amp(dsg.N, n) if amp else 130 + n:03d}"


def run_record(dsg, profile, seed, settle=6, show=3, samples=512, name=""):
    """Run ``settle + show`` periods of ``dsg`` under ``profile`` (None: the ideal machine) and
    return the last ``show`` periods, recorded at ``samples`` per period."""
    periods = settle + show
    patch = p2.load_design_patch(dsg, p2.patch_text(dsg, periods=periods))
    Pm = dsg.machine_period
    patch.run.record_interval = Pm / samples
    patch.run.duration = periods * Pm
    step = dsg.step
    if profile is not None:
        patch = rl.apply(patch, profile, seed=seed)
        step = rl.servo_step(patch, dsg.step)
    result = rl.compile(patch).run(step=step)
    keep = result.t >= settle * Pm - 1e-9 * Pm
    t = result.t[keep] / dsg.scales.beta
    al = dsg.alpha
    tension = {}
    for pos, n in p2.tension_channels(dsg).items():
        v = result.signal(_tension_signal(dsg, n))[keep]
        tension[pos] = dsg.cm.rest.T[n] + v * al[n] / dsg.scales.s_T[n]
    ov = [o.component for o in result.overloads if o.component != "R1"]
    return Record(name, t - t[0], tension, ov)


def midline(y, width):
    """The middle of the densest portion of the trace: a centred running median over ``width``
    samples (odd), the ends read over the part of the window inside the record."""
    h = max(1, int(width) // 2)
    n = len(y)
    pad = np.concatenate([np.full(h, np.nan), y, np.full(h, np.nan)])
    win = np.lib.stride_tricks.sliding_window_view(pad, 2 * h + 1)
    return np.nanmedian(win, axis=1)[:n]


def read(y, period_samples, window):
    """(amplitude, mean) of a trace read through its midline over its last whole period."""
    m = midline(y, max(3, int(round(window * period_samples)) | 1))
    last = m[-period_samples:]
    return 0.5 * (last.max() - last.min()), float(last.mean()), m


def table(records, samples, window):
    """Rows per (record, channel): signal amplitude, noise rms, midline reading, errors."""
    ideal, clean = records["ideal"], records["clean"]
    rows = []
    for rec in records.values():
        for pos, y in rec.tension.items():
            yc = clean.tension[pos][-samples:]
            yi = ideal.tension[pos][-samples:]
            amp_c = 0.5 * (yc.max() - yc.min())
            amp_i = 0.5 * (yi.max() - yi.min())
            amp_r, mean_r, _ = read(y, samples, window)
            noise = (y - clean.tension[pos])[-samples:]
            nrms = float(np.sqrt(np.mean(noise ** 2))) if rec.name not in ("ideal", "clean") \
                else float("nan")
            rows.append({
                "record": rec.name, "channel": pos,
                "signal_amplitude_lb": round(float(amp_c), 1),
                "noise_rms_lb": round(nrms, 2),
                "noise_rms_pct_of_amplitude": round(100 * nrms / float(amp_c), 3),
                "read_amplitude_lb": round(float(amp_r), 1),
                "read_mean_lb": round(mean_r, 1),
                "read_vs_clean_amplitude_pct": round(float(100 * (amp_r / amp_c - 1)), 3),
                "read_vs_clean_mean_lb": round(float(mean_r - yc.mean()), 1),
                "ideal_amplitude_lb": round(float(amp_i), 1),
                "ideal_mean_lb": round(float(yi.mean()), 1),
                "read_vs_ideal_amplitude_pct": round(float(100 * (amp_r / amp_i - 1)), 3),
                "read_vs_ideal_mean_lb": round(float(mean_r - yi.mean()), 1),
                "overloads": " ".join(sorted(set(rec.overloads))),
            })
    return rows


def figure9(case="C", height=15.0, period=8.0, segments=4, profile="pace-231r", seed=1965,
            worst=20.0, settle=20, show=3, samples=512, window=1 / 32, records=None):
    """The four records (``records``: a subset of ideal, clean, profile, noisiest) and the
    table; -> (design, {name: Record}, rows)."""
    prof = rl.load_profile(profile)
    nz = prof.effect("resolver_wiper_noise")
    if nz is None:
        raise SystemExit("figure9: the profile has no resolver_wiper_noise")
    dsg = p2.design(case, height, period, segments, ic="prerun")
    want = {"ideal": None, "clean": prof.without("resolver_wiper_noise"), "profile": prof,
            "noisiest": prof.tuned("resolver_wiper_noise",
                                   rms_fraction=worst * float(nz["rms_fraction"]))}
    names = records or list(want)
    recs = {k: run_record(dsg, want[k], seed, settle, show, samples, name=k)
            for k in ("ideal", "clean") + tuple(k for k in names if k not in ("ideal", "clean"))}
    dsg.case_name = str(case).upper()
    return dsg, recs, table(recs, samples, window)


def plot(dsg, recs, samples, window, path, name="noisiest", note=""):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    rec = recs[name]
    chans = list(rec.tension)
    mm = 1 / 25.4
    fig, axes = plt.subplots(len(chans), 1, figsize=(190 * mm, (26 * len(chans) + 22) * mm),
                             sharex=True)
    fig.patch.set_facecolor("#f4f1e6")
    seg = p2.tension_channels(dsg)
    for ax, pos in zip(np.atleast_1d(axes), chans):
        y = rec.tension[pos]
        _, _, m = read(y, samples, window)
        yc = recs["clean"].tension[pos]
        lo, hi = yc.min(), yc.max()
        half = 0.5 * (hi - lo) * 1.25 + 1e-9
        mid = 0.5 * (hi + lo)
        ax.set_facecolor("#f4f1e6")
        ax.set_ylim(mid - half, mid + half)          # the channel: 20 mm, the gain set to fill it
        ax.set_yticks(np.linspace(mid - half, mid + half, 11), minor=True)
        ax.grid(True, which="both", color="#b9d3b0", lw=0.4)
        ax.plot(rec.t, y, color="#1b1b3a", lw=0.45, label=f"{name} record")
        ax.plot(rec.t, m, color="#c0392b", lw=0.8, ls="--",
                label=f"midline read (running median over 1/{1 / window:.0f} period)")
        ax.set_ylabel(f"T{seg[pos]} (lb)\n{pos}", fontsize=8)
        ax.tick_params(labelsize=7)
    axes = np.atleast_1d(axes)
    axes[0].legend(loc="lower left", bbox_to_anchor=(0.0, 1.0), ncol=2, fontsize=7,
                   frameon=False)
    axes[-1].set_xlabel("problem time (s)", fontsize=8)
    fig.suptitle(f"TR65-79 Figure 9 (qualitative): tensions on the strip chart, Case "
                 f"{getattr(dsg, 'case_name', '')} {dsg.height:g} ft / {dsg.period:g} s, "
                 f"{dsg.N} segments\n{name} record: {note}", fontsize=8)
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=150, facecolor=fig.get_facecolor())
    plt.close(fig)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--case", default="C")
    ap.add_argument("--height", type=float, default=15.0)
    ap.add_argument("--period", type=float, default=8.0)
    ap.add_argument("--segments", type=int, default=4)
    ap.add_argument("--profile", default="pace-231r")
    ap.add_argument("--seed", type=int, default=1965)
    ap.add_argument("--worst", type=float, default=20.0,
                    help="the noisiest record's wiper noise, in multiples of the profile's")
    ap.add_argument("--settle", type=int, default=20,
                    help="wave periods run before the record (Case C under pace-231r: ~20 to "
                         "the steady state)")
    ap.add_argument("--show", type=int, default=3, help="wave periods recorded")
    ap.add_argument("--samples", type=int, default=512, help="record samples per wave period")
    ap.add_argument("--window", type=float, default=1 / 32,
                    help="midline: running median over this fraction of a period")
    ap.add_argument("--out", default=str(ROOT / "docs" / "figures"))
    args = ap.parse_args(argv)
    dsg, recs, rows = figure9(args.case, args.height, args.period, args.segments, args.profile,
                              args.seed, args.worst, args.settle, args.show, args.samples,
                              args.window)
    out = Path(args.out)
    nz = rl.load_profile(args.profile).effect("resolver_wiper_noise")
    note = (f"{args.profile}, seed {args.seed}, resolver wiper noise rms "
            f"{100 * args.worst * float(nz['rms_fraction']):g} % of excitation")
    plot(dsg, recs, args.samples, args.window, out / "figure9_noisy_stripchart.png",
         note=note)
    out.mkdir(parents=True, exist_ok=True)
    with open(out / "figure9_table.csv", "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)
    cols = ("record", "channel", "signal_amplitude_lb", "noise_rms_lb",
            "noise_rms_pct_of_amplitude", "read_amplitude_lb", "read_vs_clean_amplitude_pct",
            "read_vs_clean_mean_lb", "ideal_amplitude_lb", "read_vs_ideal_amplitude_pct",
            "read_vs_ideal_mean_lb", "overloads")
    print(" | ".join(cols))
    for r in rows:
        print(" | ".join(str(r[c]) for c in cols))
    print(f"wrote {out / 'figure9_noisy_stripchart.png'} and {out / 'figure9_table.csv'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
