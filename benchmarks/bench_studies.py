"""Time the report's whole studies on the machine, from samples, and extrapolate.

    python benchmarks/bench_studies.py                      # all three, default samples
    python benchmarks/bench_studies.py --quick --jobs 2     # small samples
    python benchmarks/bench_studies.py --only multiplicity --sample 12 --jobs 2

* **static**: the static study (Phase I, the Figure 24 circuit relaxed to equilibrium, node
  relaxation as ``mooring study --phase static``): the transcribed pages (30 of the report's
  65; ``--sample N`` for N of them) through ``phase1.run_static_study``, page folders and
  plots included; then, in the same process, the same pages **the old way**: one page at a
  time (``StaticStudyCase.__call__``: each design's digital runs alone) with the compiled code
  cache emptied before each page (as when a page's gains made it a structure of its own).
  Wall and CPU seconds (this process and its workers), their ratios, and the extrapolation
  to 65 pages.
* **dynamic**: the Table 9 cases at the report's waves (``phase2.study_cases``: 12 cases x 11
  waves = 132 runs; the report counts 120); a sample spread over the cases runs through
  ``sweep.run_cases`` with ``phase2.StudyCase``, plots included (``--no-plots``: without),
  extrapolated the same way; then the same runs the old way: each plot's figure built anew
  (``StudyCase.reuse_sheets = False``), each case's patch loaded and compiled
  (``StudyCase.share_programs = False``) with the compiled code cache emptied before each run
  (the native modules stay cached on disk, so the old way's native compile of a structure per
  wave is not counted: the ratio understates the gain), each PNG written by Pillow (matplotlib's
  own writer, not ``recorders.agg.png_bytes``) and each patch text by PyYAML's own emitter
  (not libyaml's). Both ways write the PNGs at ``defaults.PLOT_PNG_LEVEL`` and stamp a slack
  run's plots as they are drawn.
* **multiplicity**: ``patches/studies/multiplicity.yaml`` (3^9 = 19,683 cases). The sample is
  whole static combinations (all nine waves of each, drawn by a seeded generator from the
  2,187), so that it shares rest states and pre-runs as the full study does; cases per second
  and the extrapolated hours for the whole study; the per-case time split from the rows'
  ``static_s``, ``prerun_s``, ``machine_s`` columns; and, from the rows' ``cpu_s``, what the
  study would take on ``--jobs`` free cores (a loaded machine stretches the wall clock, not
  the CPU seconds).

Everything of one study is measured in one run, on this machine's load; the ratios and rates
mean more than the seconds. No study writes outside a temporary folder.
"""
from __future__ import annotations

import argparse
import contextlib
import os
import random
import resource
import statistics
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from analogsim import sweep  # noqa: E402
from analogsim.mooring import multiplicity as mu  # noqa: E402
from analogsim.mooring import phase1, phase2  # noqa: E402

STATIC_TOTAL = 65        # the report's static cases ("The 67 static cases studied"; 65 pages)
MULTIPLICITY = ROOT / "patches" / "studies" / "multiplicity.yaml"


def spread(items, n):
    """n items evenly spread over the list (deterministic)."""
    if n >= len(items):
        return list(items)
    return [items[round(i * (len(items) - 1) / max(n - 1, 1))] for i in range(n)]


def _cpu():
    """CPU seconds of this process and of its reaped workers."""
    me, kids = resource.getrusage(resource.RUSAGE_SELF), resource.getrusage(resource.RUSAGE_CHILDREN)
    return me.ru_utime + me.ru_stime + kids.ru_utime + kids.ru_stime


def _timed(fn):
    c0, t0 = _cpu(), time.perf_counter()
    out = fn()
    return out, time.perf_counter() - t0, _cpu() - c0


def _forget_compiled():
    from analogsim.engine import compiled
    compiled._compiled.cache_clear()


class _Afresh:
    """Mixin of a study's case function: its cases one at a time, the compiled code cache
    emptied before each, the plots' figures built anew, each case's own patch loaded and
    compiled (the studies before issue 11)."""
    batch = None
    reuse_sheets = False
    share_programs = False

    def __call__(self, p):
        _forget_compiled()
        return super().__call__(p)


class OldStaticCase(_Afresh, phase1.StaticStudyCase):
    pass


class OldStudyCase(_Afresh, phase2.StudyCase):
    pass


@contextlib.contextmanager
def _old_writers():
    """The PNG and YAML writers before issue 11's second round: Pillow's PNG encoder (through
    matplotlib's ``print_png``) and PyYAML's pure-Python emitter; the same pixels and text."""
    import yaml
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    from analogsim.recorders import agg
    from analogsim.scaling import builder
    saved = agg.PngCanvas.print_png, builder._DUMPER
    agg.PngCanvas.print_png, builder._DUMPER = FigureCanvasAgg.print_png, yaml.SafeDumper
    try:
        yield
    finally:
        agg.PngCanvas.print_png, builder._DUMPER = saved


def bench_static(n, jobs, relax, old=True):
    p1 = phase1
    pages = spread(p1.transcribed_pages(), n)
    with tempfile.TemporaryDirectory() as tmp:
        rep, wall, cpu = _timed(lambda: p1.run_static_study(
            tmp, pages=pages, jobs=jobs, relax_mode=relax, progress=False))
    out = {"study": f"static ({relax} relaxation)", "sample": len(pages), "failed": rep.failed,
           "wall_s": wall, "cpu_s": cpu, "rate": len(pages) / wall, "total": STATIC_TOTAL,
           "extrapolated_s": wall / len(pages) * STATIC_TOTAL,
           "note": f"pages {', '.join(map(str, pages))} of the 30 transcribed; x {STATIC_TOTAL}"}
    if old:
        cases = [{"page": pg, "segments": 10} for pg in pages]
        with tempfile.TemporaryDirectory() as tmp:
            orep, owall, ocpu = _timed(lambda: sweep.run_cases(
                cases, OldStaticCase(tmp, relax), tmp, jobs=jobs, progress=False))
        out["old"] = {"wall_s": owall, "cpu_s": ocpu, "failed": orep.failed,
                      "same_rows": _same_rows(rep.rows, orep.rows)}
    return out


def _same_rows(a, b, skip=("seconds", "cpu_s")):
    """Do two studies' rows agree in every column but the timings?"""
    return len(a) == len(b) and all(
        {k: v for k, v in x.items() if k not in skip} == {k: v for k, v in y.items()
                                                           if k not in skip}
        for x, y in zip(a, b))


def bench_dynamic(n, jobs, plots=True, old=True):
    allc = phase2.study_cases()
    # one wave per case in turn, rotating through the waves: spread over cases and waves
    by_case = {}
    for c in allc:
        by_case.setdefault(c["tr_case"], []).append(c)
    letters = sorted(by_case)
    if n >= len(allc):
        pick = list(allc)
    else:
        pick = []
        for i in range(n):
            lst = by_case[letters[i % len(letters)]]
            pick.append(lst[(i * 5 + i // len(letters)) % len(lst)])
    with tempfile.TemporaryDirectory() as tmp:
        rep, wall, cpu = _timed(lambda: sweep.run_cases(
            pick, phase2.StudyCase(tmp, plots=plots), tmp, jobs=jobs, progress=False))
    out = {"study": f"dynamic (Table 9 x waves{', plots' if plots else ''})",
           "sample": len(pick), "failed": rep.failed, "wall_s": wall, "cpu_s": cpu,
           "rate": len(pick) / wall, "total": len(allc),
           "extrapolated_s": wall / len(pick) * len(allc),
           "note": ", ".join(f"{c['tr_case']} {c['height_ft']}/{c['period_s']}" for c in pick)
           if len(pick) < len(allc) else "the whole study"}
    if old:
        with tempfile.TemporaryDirectory() as tmp:
            with _old_writers():
                orep, owall, ocpu = _timed(lambda: sweep.run_cases(
                    pick, OldStudyCase(tmp, plots=plots), tmp, jobs=jobs, progress=False))
        out["old"] = {"wall_s": owall, "cpu_s": ocpu, "failed": orep.failed,
                      "same_rows": _same_rows(rep.rows, orep.rows)}
    return out


def multiplicity_sample(combos, seed=0):
    """(cases, case function, combinations kept, of how many): whole static combinations (all
    their waves) drawn by ``random.Random(seed)``."""
    study = sweep.load_study(MULTIPLICITY)
    cases = study.cases()
    cf = study.case_function()
    block = cf.chunk_size or 1
    nblocks = len(cases) // block
    keep = sorted(random.Random(seed).sample(range(nblocks), min(combos, nblocks)))
    return [c for b in keep for c in cases[b * block:(b + 1) * block]], cf, len(keep), nblocks


#: result columns that time a multiplicity case rather than give its result
TIMING_COLUMNS = ("static_s", "prerun_s", "machine_s", "cpu_s")


def rows_differing(csv_a, csv_b, skip=TIMING_COLUMNS + ("index",)):
    """Rows of two multiplicity results.csv files that differ in a column other than the
    timings and the position in the sample (``index``), as (case id, {column: (a, b)}); a case
    in only one file counts as differing."""
    import csv

    def read(path):
        with open(path, newline="", encoding="utf-8") as fh:
            return {r["case"]: r for r in csv.DictReader(fh)}
    a, b = read(csv_a), read(csv_b)
    out = []
    for cid in sorted(set(a) | set(b)):
        ra, rb = a.get(cid), b.get(cid)
        if ra is None or rb is None:
            out.append((cid, {"row": (ra is not None, rb is not None)}))
            continue
        diff = {k: (ra[k], rb.get(k)) for k in ra if k not in skip and ra[k] != rb.get(k)}
        if diff:
            out.append((cid, diff))
    return out


def bench_multiplicity(combos, jobs, seed=0, out=None):
    """The seeded sample on ``jobs`` processes; ``out``: keep its results folder there (else
    a temporary one)."""
    study = sweep.load_study(MULTIPLICITY)
    pick, cf, kept, nblocks = multiplicity_sample(combos, seed)
    block = cf.chunk_size or 1
    with tempfile.TemporaryDirectory() as tmp:
        t0 = time.perf_counter()
        rep = sweep.run_cases(pick, cf, out or tmp, jobs=jobs, progress=False)
        wall = time.perf_counter() - t0
    rows = rep.rows
    ok = [r for r in rows if not r.get("error")]
    split = {k: sum(float(r.get(k) or 0.0) for r in ok) for k in ("static_s", "prerun_s",
                                                                    "machine_s")}
    failed_static = sum(1 for r in rows if (r.get("error") or "").startswith("static:"))
    rate = len(pick) / wall
    cpu = sum(float(r.get("cpu_s") or 0.0) for r in ok)
    return {"study": "multiplicity (3^9)", "sample": len(pick), "failed": rep.failed,
            "wall_s": wall, "rate": rate, "total": study.count,
            "extrapolated_s": study.count / rate, "split": split, "ok": len(ok),
            "cpu_per_case": cpu / len(pick),
            "cpu_extrapolated_s": cpu / len(pick) * study.count / jobs,
            "failed_static": failed_static,
            "machine_med": statistics.median([float(r["machine_s"]) for r in ok]) if ok else 0,
            "note": f"{kept} of {nblocks} static combinations x {block} waves"}


def report(r, jobs):
    ex = r["extrapolated_s"]
    print(f"{r['study']:<32} sample {r['sample']:>4} ({r['failed']} failed)  "
          f"{r['wall_s']:8.1f} s wall  {r['rate']:7.3f} cases/s  -> {r['total']} cases: "
          f"{ex:9.0f} s = {ex / 3600:6.2f} h  (--jobs {jobs})")
    print(f"    {r['note']}")
    if "cpu_s" in r:
        line = f"    CPU {r['cpu_s']:.1f} s (this process and its workers)"
        if "old" in r:
            o = r["old"]
            line += (f"; the old way in this process: {o['wall_s']:.1f} s wall, {o['cpu_s']:.1f} s "
                     f"CPU ({o['failed']} failed): new / old = {r['wall_s'] / o['wall_s']:.2f} "
                     f"wall, {r['cpu_s'] / o['cpu_s']:.2f} CPU; rows "
                     f"{'the same' if o['same_rows'] else 'DIFFER'}")
        print(line)
        per = r["cpu_s"] / r["sample"] * r["total"] / jobs
        print(f"    on {jobs} free cores: {r['total']} cases ~ {per:.0f} s (CPU / cores)")
    if "split" in r:
        tot = sum(r["split"].values()) or 1.0
        print(f"    {r['ok']} ran, {r['failed_static']} without a static equilibrium; "
              f"case-function seconds (all processes): "
              + ", ".join(f"{k[:-2]} {v:.1f} s ({100 * v / tot:.0f} %)"
                          for k, v in r["split"].items())
              + f"; median machine {r['machine_med']:.2f} s per case")
        cx = r["cpu_extrapolated_s"]
        print(f"    CPU {r['cpu_per_case']:.2f} s per case of the sample (failed ones included): "
              f"{r['total']} cases on {jobs} free cores ~ {cx:.0f} s = {cx / 3600:.2f} h "
              + (f"({r['total'] / cx:.2f} cases/s)" if cx else "(no case ran)"))


def report_against(out, against):
    """Print how many of the sample's rows differ from ``against`` (and the first few)."""
    if not out:
        print("    --against needs --out (the sample's results are compared from its folder)")
        return
    diff = rows_differing(Path(out) / sweep.RESULTS, against)
    print(f"    rows differing from {against} (timings aside): {len(diff)}")
    for cid, d in diff[:5]:
        print(f"      {cid}: {d}")


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--only", choices=("static", "dynamic", "multiplicity"), action="append",
                    help="run only this study (repeatable)")
    ap.add_argument("--sample", type=int, default=None,
                    help="sample size: pages (static), runs (dynamic), static combinations x 9 "
                         "(multiplicity); default 30 (every transcribed page), 12, 6")
    ap.add_argument("--jobs", type=int, default=2, help="processes (default 2)")
    ap.add_argument("--relax", default="node", help="Phase I relaxation: node (default, "
                    "the report's eq 1, as the study command) or cascade (the fast one)")
    ap.add_argument("--quick", action="store_true", help="small samples (2, 4, 2)")
    ap.add_argument("--out", metavar="DIR", help="multiplicity: keep the sample's results "
                    "folder (results.csv) in DIR")
    ap.add_argument("--against", metavar="CSV", help="multiplicity: compare the sample's rows "
                    "with another run's results.csv (every column but the timings)")
    ap.add_argument("--no-old", action="store_true",
                    help="skip the old way (static, dynamic) in the same process")
    ap.add_argument("--no-plots", action="store_true", help="dynamic: without the plots")
    args = ap.parse_args(argv)
    which = args.only or ["static", "dynamic", "multiplicity"]
    sizes = {"static": 2, "dynamic": 4, "multiplicity": 2} if args.quick else \
        {"static": 30, "dynamic": 12, "multiplicity": 6}
    if args.sample:
        sizes = {k: args.sample for k in sizes}
    samples = ", ".join(f"{k} {sizes[k]}" for k in which)
    print(f"bench_studies: --jobs {args.jobs}; samples {samples}; load "
          f"{', '.join(f'{v:.1f}' for v in os.getloadavg())}")
    for name in which:
        if name == "static":
            r = bench_static(sizes["static"], args.jobs, args.relax, old=not args.no_old)
        elif name == "dynamic":
            r = bench_dynamic(sizes["dynamic"], args.jobs, plots=not args.no_plots,
                              old=not args.no_old)
        else:
            r = bench_multiplicity(sizes["multiplicity"], args.jobs, out=args.out)
        report(r, args.jobs)
        if name == "multiplicity" and args.against:
            report_against(args.out, args.against)
        sys.stdout.flush()
    return 0


if __name__ == "__main__":
    sys.exit(main())
