"""``analogsim compare``: one problem under several scalings, each run on the machine and read
back in problem units (the recovery transform) against the ideal (directly integrated) answer.

A scaling is written ``METHOD``, ``amp=A``, ``beta=B`` or a combination
(``method=prerun,amp=0.5,beta=10``); a bare number is an amplitude factor on the automatic
scaling (every variable's scale factor times A: A < 1 puts the signals lower, A > 1 over the
reference). For each: the largest error of every variable in % of its full scale (the value at
100 V) and of its peak, the peak |V| of every amplifier, the overloads, and the pot precision
lost (the largest relative error of a weight set on a four-digit dial).
"""
from __future__ import annotations

import dataclasses

import csv
import io
import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .factors import V_REF, ScalingError
from .problem import load_problem, load_problem_text
from .scale import METHODS, scale_problem
from .builder import dump


@dataclass
class Spec:
    text: str
    method: str = "bounds"
    amplitude: float = 1.0
    beta: float | None = None


def parse_spec(text, default_method="bounds"):
    spec = Spec(text, default_method)
    items = [s.strip() for s in str(text).split(",") if s.strip()]
    if not items:
        raise ScalingError("an empty scaling", field="--scalings")
    for item in items:
        if "=" not in item:
            if item in METHODS:
                spec.method = item
                continue
            try:
                spec.amplitude = float(item)
                continue
            except ValueError:
                raise ScalingError(f"{item!r} is not a method ({', '.join(METHODS)}), a number "
                                   f"or KEY=VALUE (method, amp, beta)",
                                   field="--scalings") from None
        key, value = (s.strip() for s in item.split("=", 1))
        if key == "method":
            if value not in METHODS:
                raise ScalingError(f"unknown method {value!r} ({', '.join(METHODS)})",
                                   field="--scalings")
            spec.method = value
        elif key in ("amp", "beta"):
            try:
                v = float(value)
            except ValueError:
                raise ScalingError(f"{key}={value!r} is not a number", field="--scalings") \
                    from None
            if not (v > 0 and math.isfinite(v)):
                raise ScalingError(f"{key} must be positive, got {value}", field="--scalings")
            setattr(spec, "amplitude" if key == "amp" else "beta", v)
        else:
            raise ScalingError(f"unknown key {key!r} in a scaling (method, amp, beta)",
                               field="--scalings")
    return spec


def sheet_path(patch_path):
    p = Path(patch_path)
    return p.with_name(p.stem + ".scaling.yaml")


def problem_of(path):
    """The problem of a problem file, or of a patch written by ``analogsim scale`` (its scaling
    sheet beside it carries the problem)."""
    from ..patch import plain, read_yaml
    p = Path(path)
    try:
        head = read_yaml(p.read_bytes(), file=str(p), error=ScalingError)
    except OSError as exc:
        raise ScalingError(f"cannot read: {exc.strerror or exc}", file=str(p)) from None
    if isinstance(head, dict) and "problem" in head:
        return load_problem(p)
    sheet = sheet_path(p)
    if not sheet.is_file():
        raise ScalingError(f"a patch without a scaling sheet ({sheet.name}): compare needs the "
                           f"problem; give the problem file, or a patch written by "
                           f"analogsim scale", file=str(p))
    doc = read_yaml(sheet.read_bytes(), file=str(sheet), error=ScalingError)
    if not isinstance(doc, dict) or "problem_document" not in doc:
        raise ScalingError("not a scaling sheet (no problem_document)", file=str(sheet))
    return load_problem_text(dump(plain(doc["problem_document"])), file=str(doc.get("problem", sheet)))


def run_scaled(scaled, profile=None, seed=None, step=None):
    """Load the scaled patch as any patch and run it (on the realism profile when given)."""
    from ..patch import load_patch_text
    patch = load_patch_text(scaled.text(), file=f"<{scaled.problem.file} scaled>")
    patch.machine.check_fits(patch)
    if profile is None:
        from ..engine import compile_fast
        return compile_fast(patch).run(step=step)
    from .. import realism
    return realism.compile(realism.apply(patch, profile, seed=seed)).run(step=step)


def recovered(scaled, result):
    """The run in problem units: (t, {variable: values}) on the OPERATE samples."""
    t = result.t
    op = np.r_[True, np.diff(t) > 0]
    out = {}
    for v in scaled.problem.variables.values():
        sig = scaled.circuit.var_signal[v.name]
        out[v.name] = result.signal(scaled.rename(sig.source))[op] / (sig.sign * sig.scale)
    return result.t_problem[op], out


def assess(scaled, result):
    """Errors against the digital answer, peaks, overloads, pot precision lost."""
    t, got = recovered(scaled, result)
    ideal = scaled.problem.solve(t)
    errors = {}
    for n, x in got.items():
        S = scaled.scales.var[n]
        err = float(np.max(np.abs(x - ideal[n])))
        peak = float(np.max(np.abs(ideal[n]))) or 1.0
        errors[n] = {"max_error": err, "pct_full_scale": 100.0 * err * S / V_REF,
                     "pct_peak": 100.0 * err / peak}
    coefs = scaled.circuit.coefficients
    lost = max((c["relative_error"] for c in coefs), default=0.0)
    return {"errors": errors, "peaks_v": dict(result.peaks),
            "peak_v": max(result.peaks.values(), default=0.0),
            "overloads": [o.signal for o in result.overloads], "pot_precision_lost": lost,
            "t": t, "recovered": got, "ideal": ideal}


@dataclass
class Row:
    spec: Spec
    beta: float
    switch: int
    scales: dict
    assessment: dict
    seeds: list = field(default_factory=list)

    def worst(self, key="pct_full_scale"):
        return max(e[key] for e in self.assessment["errors"].values())


def compare(problem, specs, profile=None, seeds=(None,), machine=None, progress=None):
    """Run every scaling; one Row each (errors averaged over the seeds, peaks the largest)."""
    rows = []
    # the dials a patch sheet pins hold for its own scaling only: compared scalings go without
    # (its pinned scale factors stay, times each amplitude factor)
    problem = dataclasses.replace(problem, sheet={})
    for spec in specs:
        scaled = scale_problem(problem, spec.method, amplitude=spec.amplitude, beta=spec.beta,
                               machine=machine)
        runs = [assess(scaled, run_scaled(scaled, profile, seed)) for seed in seeds]
        first = runs[0]
        errors = {n: {k: float(np.mean([r["errors"][n][k] for r in runs]))
                      for k in first["errors"][n]} for n in first["errors"]}
        a = dict(first)
        a["errors"] = errors
        a["peak_v"] = max(r["peak_v"] for r in runs)
        a["expected_peak_v"] = max(scaled.expected.values(), default=float("nan"))
        row = Row(spec, scaled.time_scale.beta, scaled.time_scale.switch, dict(scaled.scales.var),
                  a, list(seeds))
        rows.append(row)
        if progress:
            progress(row)
    return rows


def row_line(row):
    a = row.assessment
    ov = " ".join(a["overloads"]) or "-"
    return (f"  {row.spec.text:<24s} beta {row.beta:<6g} x{row.switch:<3d} peak {a['peak_v']:8.3f} V"
            f"  error {row.worst():10.4g} % FS ({row.worst('pct_peak'):.4g} % of peak)"
            f"  pots lost {100 * a['pot_precision_lost']:.3g} %  overloads {ov}")


def peaks_line(row):
    """Every amplifier's peak |V| on the run, in % of the reference."""
    peaks = row.assessment["peaks_v"]
    return "    peaks (% of reference): " + ", ".join(
        f"{k.removesuffix('.out')} {100 * v / V_REF:.1f}" for k, v in sorted(peaks.items()))


def rows_csv(rows, problem):
    names = list(problem.variables)
    buf = io.StringIO()
    w = csv.writer(buf)
    w.writerow(["scaling", "method", "amplitude", "beta", "time_scale", "peak_v", "overloads",
                "pot_precision_lost_pct"] + [f"err_{n}_pct_fs" for n in names]
               + [f"err_{n}_pct_peak" for n in names] + [f"scale_{n}" for n in names])
    for r in rows:
        a = r.assessment
        w.writerow([r.spec.text, r.spec.method, f"{r.spec.amplitude:.6g}", f"{r.beta:.6g}",
                    r.switch, f"{a['peak_v']:.6g}", " ".join(a["overloads"]),
                    f"{100 * a['pot_precision_lost']:.6g}"]
                   + [f"{a['errors'][n]['pct_full_scale']:.6g}" for n in names]
                   + [f"{a['errors'][n]['pct_peak']:.6g}" for n in names]
                   + [f"{r.scales[n]:.6g}" for n in names])
    return buf.getvalue()


FLOOR = 1e-6  # %: smaller errors are drawn at the floor of the plot


def plot(rows, problem, path, title=None):
    """Error (% of peak, per variable) against the largest amplifier peak, and against beta
    when the betas differ."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    betas = sorted({r.beta for r in rows})
    axes_kinds = ["peak"] + (["beta"] if len(betas) > 1 else [])
    fig, axes = plt.subplots(1, len(axes_kinds), figsize=(6.5 * len(axes_kinds), 4.8),
                             squeeze=False)
    for ax, kind in zip(axes[0], axes_kinds):
        xs = np.array([r.assessment["expected_peak_v"] if kind == "peak" else r.beta
                       for r in rows])
        order = np.argsort(xs)
        for n in problem.variables:
            ys = np.array([max(r.assessment["errors"][n]["pct_peak"], FLOOR) for r in rows])
            ax.loglog(xs[order], ys[order], "o-", label=n)
        if kind == "peak":
            ax.axvline(V_REF, color="r", lw=1)
            ax.set_xlabel("largest amplifier peak |V| the scaling asks for, volts")
        else:
            ax.set_xlabel("beta, machine seconds per problem second")
        ax.set_ylabel("max |error|, % of the variable's peak")
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=8)
    import textwrap
    fig.suptitle("\n".join(textwrap.wrap(title or f"{problem.title}: error against scaling",
                                         70 * len(axes_kinds))), fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
