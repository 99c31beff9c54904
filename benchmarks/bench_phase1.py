"""Phase I (the Figure 24 static circuit): seconds per static case, direct solve against the
machine on the compiled path, one case at a time and batched (65 cases as one array program).

    python benchmarks/bench_phase1.py                    # everything (several minutes)
    python benchmarks/bench_phase1.py --quick            # fewer pages, a batch of 8
    python benchmarks/bench_phase1.py --pages 38 62 --relax cascade --batch 65
    python benchmarks/bench_phase1.py --relax none --batch-relax cascade --groups
    python benchmarks/bench_phase1.py --reference --scaling 1,16,65,130   # and more

1. **direct**: ``statics.coefficients`` + ``statics.solve`` + ``statics.reduce_table`` (what
   ``tools/static_direct.py`` runs) on every transcribed page (``phase1.transcribed_pages``),
   best of ``--repeat``; seconds per case.
2. **compiled**: per page and relaxation mode, the machine one case at a time on the compiled
   path: ``phase1.design`` (estimates, digital runs, scaling), ``patch_text`` + load,
   ``engine.compile_fast``, the run (the engine time), and the equilibrium check, typewriter
   page and reduction (``phase1.machine_run``), each timed apart.
3. **batched**: one page's circuit (``--batch-page``, designed at the page's T1) with its T1
   dial set to ``--batch`` values across ``--t1-span`` around the design's T1 (the pot a 1965
   programmer would turn, the scaling kept: every setting stays in [0, 1]), as one
   ``engine.BatchProgram``; the same cases one by one through ``compile_fast``. Prints seconds
   per case of each, the worst difference between a batched and a single run (volts, over every
   signal and record), the cases whose print-outs reduce to different tables, the cases not at
   rest or with an overload lamp, and the worst difference of the reduced tables from the
   direct solve at the dial's T1 (four-digit dials: docs/phase1.md, "Agreement"). A batch
   needs one patch structure (wiring, gains) and one run section (only the step may differ):
   the transcribed pages do not give one (``--groups``: 29 structures among the 30 pages, each
   page's gains and run length follow its own scaling), the T1 dial of one page's design does.
   Default span +/-10 %: page 38's T1 pot then runs 0.75-0.92 and no lamp lights; at +/-15 %
   some cases overload and do not settle (the design's 15 % headroom), at +20 % the pot passes 1.

``--reference`` also times each single case on the reference path (``compile_patch``, what
``phase1.run_design`` uses on the ideal machine); ``--scaling`` the batch engine at several
batch sizes.

Everything is measured in one process, one after the other, on this machine's load: the ratios
mean more than the seconds. Nothing is asserted about the times.
"""
from __future__ import annotations

import argparse
import copy
import dataclasses
import math
import os
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "tools"))

from analogsim.engine import BatchProgram, compile_fast  # noqa: E402
from analogsim.mooring import phase1 as p1  # noqa: E402
from analogsim.mooring import statics as st  # noqa: E402
import static_direct  # noqa: E402  (tools/static_direct.py)


def now():
    return time.perf_counter()


def best(fn, repeat):
    out = None
    times = []
    for _ in range(repeat):
        t0 = now()
        out = fn()
        times.append(now() - t0)
    return min(times), out


# -- 1. the direct solve ------------------------------------------------------------------------

def bench_direct(pages, consts, repeat):
    book = st.load_pages()
    cases = [(k, book[k].case("printed")) for k in pages if k in book]

    def all_pages():
        ok, failed = 0, []
        for k, case in cases:
            try:
                static_direct.run_case(case, consts, "printed")
                ok += 1
            except st.StaticsError:
                failed.append(k)
        return ok, failed

    secs, (ok, failed) = best(all_pages, repeat)
    return dict(cases=len(cases), solved=ok, failed=failed, seconds=secs,
                per_case=secs / max(len(cases), 1))


# -- 2. one case at a time on the compiled path -------------------------------------------------

def run_single(case, consts, relax, reference=False):
    """One case, the compiled path, every stage timed: -> (times dict, MachineRun). With
    ``reference``, the same patch also on the reference path (``compile_patch``, what
    ``phase1.run_design`` runs on the ideal machine): ``tm["reference"]``."""
    tm = {}
    t0 = now()
    dsg = p1.design(case, consts, relax_mode=relax)
    tm["design"] = now() - t0
    t0 = now()
    text = p1.patch_text(dsg)
    patch = p1.design_patches(dsg, [{}])[0]
    patch.machine.check_fits(patch)
    tm["patch"] = now() - t0
    t0 = now()
    prog = compile_fast(patch)
    tm["compile"] = now() - t0
    t0 = now()
    result = prog.run()
    tm["engine"] = now() - t0
    t0 = now()
    run = p1.machine_run(dsg, result, seconds=tm["engine"], text=text)
    tm["reduce"] = now() - t0
    tm["total"] = sum(tm.values())
    if reference:
        from analogsim.engine import compile_patch
        t0 = now()
        compile_patch(p1.design_patches(dsg, [{}])[0]).run()
        tm["reference"] = now() - t0
    tm["steps"] = dsg.duration / dsg.step
    tm["relax"] = dsg.relax
    return tm, run


def bench_compiled(pages, consts, modes, reference=False):
    rows = []
    for relax in modes:
        for k in pages:
            case = p1.page_case(p1.load_page(k))
            try:
                tm, run = run_single(case, consts, relax, reference)
            except p1.Phase1Error as exc:
                rows.append(dict(page=k, mode=relax, error=str(exc)))
                print(f"  page {k:2d} {relax:7s}: no machine run ({exc})", flush=True)
                continue
            tm.update(page=k, mode=relax, converged=run.converged,
                      overloads=len(run.overloads))
            rows.append(tm)
            print(f"  page {k:2d} {relax:7s} ({tm['relax']}, {tm['steps']:4.0f} RK4 steps): "
                  f"design {tm['design']:6.2f}  patch {tm['patch']:5.2f}  compile "
                  f"{tm['compile']:5.2f}  engine {tm['engine']:6.2f}  reduce "
                  f"{tm['reduce']:5.2f}  total {tm['total']:6.2f} s"
                  + (f"  (reference path: load + compile + run {tm['reference']:6.2f} s)"
                     if reference else "") +
                  f"{'' if run.converged else '  NOT AT REST'}"
                  f"{'  OVERLOAD' if run.overloads else ''}", flush=True)
    return rows


# -- 3. the batch -------------------------------------------------------------------------------

def dial_t1(patch):
    """The T1 the machine sees: the T1 pot's four-digit setting times the tension scale."""
    return float(patch.components["P0121"].params["setting"]) * float(patch.parameters["FS_T"])


def dial_patches(dsg, t1s, file):
    """The batch as a 1965 programmer would run it: the design's patch loaded once, then per
    case a copy with only the T1 pot turned (``P0121 = round(T1 / FS_T, 4)``, as the patch's
    own expression; ``T1`` set beside it)."""
    base = p1.design_patches(dsg, [{}], file=file)[0]
    fs = float(base.parameters["FS_T"])
    out = []
    for t in t1s:
        p = copy.deepcopy(base)
        k = float(t) / fs
        p.components["P0121"].set_param(
            "setting", round(k, dsg.pot_digits) if dsg.pot_digits else k)
        p.parameters["T1"] = float(t)
        out.append(p)
    return out


def table_error(table, sol):
    """Worst difference of a reduced table from a direct solution, as a fraction of each
    column's largest value (angles: of 90 deg)."""
    ref = st.reduce_table(sol)
    worst = 0.0
    for key in ("y", "length", "tension"):
        a, b = np.asarray(getattr(table, key), float), np.asarray(getattr(ref, key), float)
        # node 0's tension: the machine's buoy row is eq 18 (reduce_table's "report")
        worst = max(worst, float(np.max(np.abs(a - b)) / max(np.max(np.abs(b)), 1e-30)))
    worst = max(worst, float(np.max(np.abs(np.asarray(table.theta_deg) - ref.theta_deg))) / 90.0)
    worst = max(worst, abs(table.t_anchor - ref.t_anchor) / max(abs(ref.t_anchor), 1e-30))
    return worst


def readings_differ(a, b):
    """Do two print-outs' readings differ by more than one voltmeter digit?"""
    if a.keys() != b.keys():
        return True
    return any(abs(a[k] - b[k]) > 1.5e-4 * max(abs(a[k]), abs(b[k]), 1e-30) + 1e-12
               for k in a)


def bench_batch(page, consts, relax, n, span, singles):
    case = p1.page_case(p1.load_page(page))
    t0 = now()
    dsg = p1.design(case, consts, relax_mode=relax)
    t_design = now() - t0
    t1s = dsg.t1 * np.linspace(1.0 - span, 1.0 + span, n) if n > 1 else np.array([dsg.t1])
    t0 = now()
    patches = dial_patches(dsg, t1s, file=f"<page {page}>")
    t_patch = now() - t0
    settings = [float(p.components["P0121"].params["setting"]) for p in patches]
    t0 = now()
    bprog = BatchProgram(patches)
    t_build = now() - t0
    t0 = now()
    results = bprog.run()
    t_run = now() - t0
    t0 = now()
    text = p1.patch_text(dsg)
    bruns = [p1.machine_run(dataclasses.replace(dsg, t1=dial_t1(p)), r, text=text)
             for p, r in zip(patches, results)]
    t_reduce = now() - t0
    out = dict(page=page, mode=relax, relax=dsg.relax, n=n, steps=dsg.duration / dsg.step,
               t1_lo=float(t1s[0]), t1_hi=float(t1s[-1]), settings=(min(settings), max(settings)),
               design=t_design, patch=t_patch, build=t_build, run=t_run, reduce=t_reduce,
               not_at_rest=sum(not r.converged for r in bruns),
               overloads=sum(bool(r.overloads) for r in bruns))
    # the direct solve at each dial T1: the batch's cases are equilibria of the statics
    errs = []
    for p, r in zip(patches, bruns):
        try:
            errs.append(table_error(r.table, st.solve(dsg.coef, dial_t1(p))))
        except st.StaticsError:
            errs.append(math.nan)
    out["direct_err"] = float(np.nanmax(errs)) if errs else math.nan
    # the same cases one by one on the compiled path (a spread sample of `singles` cases)
    idx = sorted({round(i * (n - 1) / max(singles - 1, 1)) for i in range(min(singles, n))})
    # (loaded from the text with the T1 override, like a single case: the same settings?)
    t0 = now()
    fresh = p1.design_patches(dsg, [{"T1": float(t1s[i])} for i in idx])
    t_load = (now() - t0) / len(idx)
    dial_same = all(p.components["P0121"].params["setting"] ==
                    patches[i].components["P0121"].params["setting"] for i, p in zip(idx, fresh))
    worst_v, tables_differ, t_single_engine, t_single_compile = 0.0, 0, 0.0, 0.0
    worst_sig = "t"
    for i, p in zip(idx, fresh):
        t0 = now()
        prog = compile_fast(p)
        t_single_compile += now() - t0
        t0 = now()
        r = prog.run()
        t_single_engine += now() - t0
        rb = results[i]
        if len(r.t) != len(rb.t) or r.signals.keys() != rb.signals.keys():
            worst_v = math.inf
            continue
        worst_v = max(worst_v, float(np.max(np.abs(r.t - rb.t))))
        for k in r.signals:
            dv = float(np.max(np.abs(r.signals[k] - rb.signals[k])))
            if dv > worst_v:
                worst_v, worst_sig = dv, k
        run = p1.machine_run(dataclasses.replace(dsg, t1=dial_t1(p)), r, text=text)
        tables_differ += readings_differ(run.table.readings, bruns[i].table.readings)
    out.update(singles=len(idx), single_engine=t_single_engine / len(idx),
               single_compile=t_single_compile / len(idx), worst_volts=worst_v,
               single_load=t_load, dial_same=dial_same, worst_signal=worst_sig,
               tables_differ=tables_differ)
    return out


def batch_scaling(page, consts, relax, sizes, span):
    """Batch engine seconds (compile and run apart) at several batch sizes, one design."""
    dsg = p1.design(p1.page_case(p1.load_page(page)), consts, relax_mode=relax)
    out = []
    for n in sizes:
        t1s = dsg.t1 * np.linspace(1.0 - span, 1.0 + span, n) if n > 1 else np.array([dsg.t1])
        patches = dial_patches(dsg, t1s, file=f"<page {page}>")
        t0 = now()
        bprog = BatchProgram(patches)
        t_build = now() - t0
        t0 = now()
        results = bprog.run()
        t_run = now() - t0
        bad = sum(bool(r.overloads) for r in results)
        out.append((n, t_build, t_run, bad))
        print(f"  batch of {n:4d}: compile {t_build:6.2f} s, run {t_run:7.2f} s, "
              f"{t_run / n:.4f} s per case{f', {bad} with lamps' if bad else ''}", flush=True)
    return out


def page_groups(pages, consts, relax):
    """The transcribed pages grouped by what a batch needs identical: the generated program's
    structure (``CodeGen.structure_key``: wiring, gains, loops) and the run section
    (duration, record interval; only the step may differ)."""
    from analogsim.engine import compile_patch
    from analogsim.engine.codegen import CodeGen
    by_structure, failed = {}, []
    for k in pages:
        try:
            dsg = p1.design(p1.page_case(p1.load_page(k)), consts, relax_mode=relax)
        except p1.Phase1Error:
            failed.append(k)
            continue
        patch = p1.design_patches(dsg, [{}])[0]
        key = (CodeGen(compile_patch(patch), scalar=False, nbatch=1).structure_key(),
               tuple(sorted((w.src, w.src_port, w.dst, w.dst_port) for w in patch.wires)))
        run = (patch.run.duration, patch.run.record_interval)
        by_structure.setdefault(key, []).append((k, run))
    groups = sorted(by_structure.values(), key=len, reverse=True)
    with_run = {}
    for g in groups:
        for k, run in g:
            with_run.setdefault((id(g), run), []).append(k)
    return groups, sorted(with_run.values(), key=len, reverse=True), failed


def load_text():
    try:
        la = os.getloadavg()
        return f"load average {la[0]:.2f} {la[1]:.2f} {la[2]:.2f}"
    except OSError:
        return "load average unknown"


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true",
                    help="one page per mode, a batch of 8, 4 single runs to compare")
    ap.add_argument("--pages", type=int, nargs="+", default=None,
                    help="pages run one at a time on the compiled path (default 38 62 3)")
    ap.add_argument("--relax", default="cascade,node",
                    help="relaxation modes of the single runs, comma-separated (none: skip)")
    ap.add_argument("--batch", type=int, default=None, help="cases in the batch (default 65)")
    ap.add_argument("--batch-page", type=int, default=38, help="page whose circuit is batched")
    ap.add_argument("--batch-relax", default=None,
                    help="relaxation mode(s) of the batched circuit, comma-separated (none: "
                         "skip; default cascade,node; --quick cascade)")
    ap.add_argument("--t1-span", type=float, default=0.10,
                    help="the batch's T1 dial values: design T1 x (1 -/+ span) (default 0.10; "
                         "page 38 lights lamps at 0.15, its T1 pot passes 1 at 0.20)")
    ap.add_argument("--reference", action="store_true",
                    help="also time each single case on the reference path (compile_patch)")
    ap.add_argument("--scaling", default=None,
                    help="also time the batch engine at these sizes, e.g. 1,8,32,65,130 "
                         "(first batch relaxation mode; no single runs)")
    ap.add_argument("--groups", action="store_true",
                    help="also group the transcribed pages by patch structure (each page "
                         "designed and compiled; about a second a page): which could batch")
    ap.add_argument("--singles", type=int, default=None,
                    help="batch cases also run one by one to compare, spread over the batch "
                         "(default: all for the cascade, 13 for the node relaxation; --quick 4)")
    ap.add_argument("--repeat", type=int, default=3, help="best of this many (direct solve)")
    args = ap.parse_args(argv)
    pages = args.pages or ([38] if args.quick else [38, 62, 3])
    n = args.batch or (8 if args.quick else 65)
    modes = [m.strip() for m in args.relax.split(",") if m.strip() not in ("", "none")]
    brelax = args.batch_relax or ("cascade" if args.quick else "cascade,node")
    bmodes = [m.strip() for m in brelax.split(",") if m.strip() not in ("", "none")]
    for m in modes + bmodes:
        if m not in p1.RELAX_MODES:
            ap.error(f"relaxation mode {m!r} is not one of {', '.join(p1.RELAX_MODES)}")
    consts = p1.constants()
    print(f"Phase I benchmark: {os.cpu_count()} cores, {load_text()} at the start; wall seconds, "
          f"one process")

    d = bench_direct(p1.transcribed_pages(), consts, args.repeat)
    failed = (" (no equilibrium: pages " + ", ".join(map(str, d["failed"])) + ")"
              if d["failed"] else "")
    print(f"\n1. direct solve (statics.coefficients + solve + reduce_table, tools/static_direct.py)"
          f"\n  {d['cases']} transcribed pages, {d['solved']} solved{failed}: "
          f"{d['seconds']:.3f} s, {d['per_case'] * 1e3:.2f} ms per case (best of {args.repeat})")

    print("\n2. the machine, one case at a time, compiled path (engine.compile_fast)")
    rows = [r for r in bench_compiled(pages, consts, modes, args.reference) if "error" not in r]

    print(f"\n3. the machine batched: page {args.batch_page}'s circuit, {n} T1 dial settings "
          f"within +/-{args.t1_span * 100:g} % of the design's T1, one array program "
          f"(engine.BatchProgram)", flush=True)
    batches = []
    for m in bmodes:
        singles = args.singles or (min(4, n) if args.quick else n if m == "cascade"
                                   else min(13, n))
        b = bench_batch(args.batch_page, consts, m, n, args.t1_span, singles)
        batches.append(b)
        print(f"  {m} ({b['relax']}, {b['steps']:.0f} RK4 steps): T1 {b['t1_lo']:.0f}.."
              f"{b['t1_hi']:.0f} lb (T1 pot {b['settings'][0]:.4f}..{b['settings'][1]:.4f}); "
              f"design {b['design']:.2f} s, patches (one load, T1 pot set per copy) "
              f"{b['patch']:.2f} s, batch compile "
              f"{b['build']:.2f} s, batch run {b['run']:.2f} s, reduce {b['reduce']:.2f} s\n"
              f"  batch engine {b['run'] / n:.3f} s per case; the same cases one by one "
              f"({b['singles']} of {n}): patch load with the T1 override "
              f"{b['single_load']:.3f} s (same T1 pot: {'yes' if b['dial_same'] else 'NO'}) + "
              f"compile {b['single_compile']:.3f} s + engine {b['single_engine']:.3f} s "
              f"per case\n"
              f"  batched against single runs: worst difference {b['worst_volts']:.3g} V "
              f"({b['worst_signal']}), "
              f"{b['tables_differ']} of {b['singles']} print-outs reduce differently (> one "
              f"digit); not at rest {b['not_at_rest']}, overload lamps {b['overloads']} of {n}; "
              f"worst reduced-table difference from the direct solve at the dial T1 "
              f"{b['direct_err'] * 100:.3f} % of the column", flush=True)

    if args.scaling:
        sizes = [int(v) for v in args.scaling.split(",") if v.strip()]
        m = (bmodes or ["cascade"])[0]
        print(f"\n  batch size against seconds per case ({m}, page {args.batch_page}):")
        batch_scaling(args.batch_page, consts, m, sizes, args.t1_span)

    if args.groups:
        for m in bmodes or ["cascade"]:
            t0 = now()
            groups, exact, failed = page_groups(p1.transcribed_pages(), consts, m)
            print(f"\n  pages by structure ({m}, {now() - t0:.0f} s): {len(groups)} structures "
                  f"among {sum(map(len, groups))} designed pages"
                  f"{' (no design: ' + ', '.join(map(str, failed)) + ')' if failed else ''}; "
                  f"largest {len(groups[0]) if groups else 0} "
                  f"({', '.join(str(k) for k, _ in groups[0]) if groups else ''}); with the "
                  f"same run section too: largest {len(exact[0]) if exact else 0}", flush=True)

    print(f"\nsummary: seconds per static case ({load_text()} at the end)")
    print(f"  direct solve {d['per_case']:.5f} s")
    for m in modes:
        rr = [r for r in rows if r["mode"] == m]
        if not rr:
            continue
        eng = float(np.mean([r["engine"] for r in rr]))
        tot = float(np.mean([r["total"] for r in rr]))
        ref = (f"; reference path (load + compile + run) "
               f"{float(np.mean([r['reference'] for r in rr])):.3f} s"
               if args.reference else "")
        print(f"  compiled single, {m:7s} (pages {', '.join(str(r['page']) for r in rr)}): "
              f"engine {eng:.3f} s, whole case (design + patch + compile + engine + reduce) "
              f"{tot:.3f} s; engine / direct {eng / d['per_case']:.0f}x{ref}")
    for b in batches:
        per = b["run"] / b["n"]
        whole = (b["design"] + b["patch"] + b["build"] + b["run"] + b["reduce"]) / b["n"]
        single = b["single_engine"]
        print(f"  batched {b['n']}, {b['mode']:7s} (page {b['page']}): engine {per:.3f} s, "
              f"with design, patches, batch compile and reduction {whole:.3f} s; single "
              f"compiled engine on the same cases {single:.3f} s: single / batched "
              f"{single / per:.1f}x, batched / direct {per / d['per_case']:.0f}x")
    return 0


if __name__ == "__main__":
    sys.exit(main())
