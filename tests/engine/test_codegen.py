"""The compiled path (codegen + FastProgram + run_batch) against the reference path.

Equality is "to rounding": every recorded signal within 1e-9 of full scale (the +-100 V
reference). Most patches come out bit-identical (the generated code does the reference's
arithmetic in the reference's order); the exception is an open-loop (high-gain) amplifier,
whose output is its gain (1e7) times the last bits of the loop's other member, so both paths
sit on the same ~1e-7 V rounding floor of the exact answer.
"""
from pathlib import Path

import numpy as np
import pytest

import analogsim
from analogsim.component import component_class
from analogsim.engine import compile_fast, compile_patch, load_batch, run_batch
from analogsim.engine.compiled import FastProgram
from analogsim.errors import LoopError, PatchError, RunError
from analogsim.patch import load_patch_text

from .fakepatch import make_patch

ROOT = Path(__file__).resolve().parents[2]
EXAMPLES = sorted((ROOT / "patches" / "examples").glob("*.yaml"))
MOORING = sorted((ROOT / "patches" / "mooring").glob("*.yaml")) + \
    sorted((ROOT / "patches" / "mooring").glob("*/*.yaml"))
V_REF = 100.0
TOL = 1e-9 * V_REF


def short(path, duration=3.0, **overrides):
    p = analogsim.load(path, set=overrides or None)
    p.run.duration = min(p.run.duration, duration)
    return p


def assert_same(ref, got, tol=TOL, lamp_dt=None):
    """Same grid, same signals to ``tol`` volts, same lamps, peaks and print-outs."""
    assert got.t.shape == ref.t.shape
    assert np.max(np.abs(got.t - ref.t), initial=0.0) <= 1e-12 * max(1.0, float(ref.t[-1]))
    assert np.array_equal(got.cycle, ref.cycle)
    assert got.signals.keys() == ref.signals.keys()
    for k in ref.signals:
        d = np.max(np.abs(got.signals[k] - ref.signals[k]), initial=0.0)
        assert d <= tol, f"{k}: differs by {d:.3g} V"
    assert got.stopped_by == ref.stopped_by
    assert [(o.component, o.port) for o in got.overloads] == \
        [(o.component, o.port) for o in ref.overloads]
    dt = lamp_dt if lamp_dt is not None else 1e-9
    for a, b in zip(ref.overloads, got.overloads):
        assert b.first_time == pytest.approx(a.first_time, abs=dt)
        assert b.time_over == pytest.approx(a.time_over, abs=dt)
        assert b.peak == pytest.approx(a.peak, abs=tol)
    assert got.peaks.keys() == ref.peaks.keys()
    for k in ref.peaks:
        assert got.peaks[k] == pytest.approx(ref.peaks[k], abs=tol), k
    assert len(got.printouts) == len(ref.printouts)
    for a, b in zip(ref.printouts, got.printouts):
        assert b.time == pytest.approx(a.time, abs=1e-12)
        for (na, va), (nb, vb) in zip(a.values, b.values):
            assert na == nb and vb == pytest.approx(va, abs=tol)


def both(make, method=None, step=None):
    """Run two fresh copies of a patch (a run mutates rep-op settings): reference, compiled."""
    ref = compile_patch(make()).run(method=method, step=step)
    got = compile_fast(make()).run(method=method, step=step)
    return ref, got


# -- every example patch -------------------------------------------------------------------------
@pytest.mark.parametrize("path", EXAMPLES, ids=lambda p: p.stem)
@pytest.mark.slow
def test_every_example_equals_reference(path):
    ref, got = both(lambda: short(path))
    # lamps: the same first time; time over within a step (here: to rounding)
    assert_same(ref, got, lamp_dt=1e-9)


@pytest.mark.parametrize("name", ["oscillator", "misscaled", "division", "vanderpol"])
def test_adaptive_method_equals_reference(name):
    ref, got = both(lambda: short(ROOT / "patches/examples" / f"{name}.yaml", 2.0),
                    method="adaptive")
    assert_same(ref, got)


def test_misscaled_lamp_same_first_time_and_time_over():
    ref, got = both(lambda: short(ROOT / "patches/examples/misscaled.yaml", 4.0))
    (a,) = [o for o in ref.overloads if o.component == "I01"]
    (b,) = [o for o in got.overloads if o.component == "I01"]
    assert b.first_time == a.first_time
    step = compile_patch(short(ROOT / "patches/examples/misscaled.yaml")).auto_step()
    assert abs(b.time_over - a.time_over) <= step


def test_division_loop_on_the_rounding_floor_of_the_exact_answer():
    p = short(ROOT / "patches/examples/division.yaml", 10.0)
    r = compile_fast(p).run()
    x, y, z = r.signal("A03"), r.signal("A02"), r.signal("A01")  # x on A03 (generated)
    assert np.max(np.abs(z - (-100 * x / (y + 100.0 / p.machine.high_gain)))) < 1e-7


@pytest.mark.slow
@pytest.mark.parametrize("path", MOORING, ids=lambda p: p.stem)
def test_mooring_patches_equal_reference(path):
    # both paths stop their loop Newton at LOOP_TOL * (1 + |z|) (~1e-7 V at full scale); the
    # mooring circuits chain such loops, so the two may differ by a few loop tolerances
    from analogsim import defaults
    tol = 10 * defaults.LOOP_TOL * (1 + V_REF)
    ref, got = both(lambda: short(path, 2.0))
    assert_same(ref, got, tol=tol, lamp_dt=1e-9)


def test_mooring_glob_is_optional():
    if not MOORING:
        pytest.skip("no patches/mooring/*.yaml yet")


# -- modes, rep-op, hold_on, static check ----------------------------------------------------------
REPOP = """
analogsim: 1
title: rep-op
machine: pace-231r
components:
  P01: {type: pot, setting: 0.2}
  P02: {type: pot, setting: 0.5}
  I01: {type: integrator, ic: 10}
  A01: {type: summer, gains: {in2: 10}}
wires:
  - +REF -> P01
  - P01 -> I01.in1
  - I01 -> A01.in1
  - -REF -> P02
  - P02 -> A01.in2
run:
  duration: 1.0
  record_interval: 0.05
  modes: [IC, OPERATE, HOLD]
  repop: {cycles: 3, vary: {P01.setting: [0.1, 0.5, 0.9], P02.setting: [0.5, 0.3, 0.1]}}
"""

HOLD_ON = """
analogsim: 1
title: hold on a comparator
machine: pace-231r
components:
  P01: {type: pot, setting: 0.3}
  I01: {type: integrator, ic: 40}
  C01: {type: comparator}
  P02: {type: pot, setting: 0.25}
wires:
  - -REF -> P01
  - P01 -> I01.in1
  - I01 -> C01.in1
  - -REF -> P02
  - P02 -> C01.in2
run: {duration: 5.0, record_interval: 0.01, hold_on: C01}
"""


def repop():
    p = load_patch_text(REPOP)
    p.run.modes = ["IC", "OPERATE", {"HOLD": 0.2}]  # a timed HOLD (engine-level mode item)
    return p


def test_repop_with_vary_and_hold_segments():
    ref, got = both(repop)
    assert_same(ref, got)
    assert set(got.cycle.tolist()) == {0, 1, 2}
    assert any(o.component == "A01" for o in got.overloads)


def test_repop_adaptive():
    ref, got = both(repop, method="adaptive")
    assert_same(ref, got)


@pytest.mark.parametrize("method", [None, "adaptive"])
def test_hold_on_comparator(method):
    ref, got = both(lambda: load_patch_text(HOLD_ON), method=method)
    assert got.stopped_by == "C01"
    assert_same(ref, got)
    # I01 = -40 + 30 t crosses 25 V at t = 65/30
    assert got.t[-1] == pytest.approx(65 / 30, abs=1e-6)


def test_static_check_and_reset_equal_reference():
    p = short(ROOT / "patches/examples/vanderpol.yaml")
    assert compile_fast(p).static_check() == compile_patch(p).static_check()


def test_generated_source_and_api():
    p = short(ROOT / "patches/examples/oscillator.yaml", 1.0)
    fp = analogsim.compile(p, fast=True)
    assert isinstance(fp, FastProgram)
    # the generated program evaluates only: the run loop is the driver's (engine/driver.py)
    assert "def evald" in fp.source and "for " not in fp.source and "while " not in fp.source
    a = analogsim.run(short(ROOT / "patches/examples/oscillator.yaml", 1.0))
    b = analogsim.run(short(ROOT / "patches/examples/oscillator.yaml", 1.0), fast=False)
    assert_same(b, a)


def test_cli_reference_flag(tmp_path, capsys):
    from analogsim.cli import main
    path = str(ROOT / "patches/examples/lag_fast.yaml")
    assert main(["run", path]) == 0
    fast = capsys.readouterr().out
    assert main(["run", "--reference", path]) == 0
    assert capsys.readouterr().out == fast


# -- errors ---------------------------------------------------------------------------------------
def test_loop_error_names_members():
    p = make_patch({"A1": ("inverter", {}), "C1": ("comparator", {})},
                   ["A1.out -> C1.in1", "C1.out -> A1.in", "REF.pos -> C1.a", "REF.neg -> C1.b"],
                   duration=0.01)
    with pytest.raises(LoopError) as err:
        compile_fast(p).run()
    assert "members: A1, C1" in str(err.value)


def test_nan_names_first_component_through_the_fallback():
    # an output patched on the instance has no template: the compiled path calls it
    p = make_patch({"P1": ("pot", {"setting": 0.5}), "A1": ("inverter", {})},
                   ["REF.pos -> P1.in", "P1.out -> A1.in"], duration=0.05)
    prog = compile_fast(p)
    p.components["P1"].output = lambda t, u, x: [np.nan]
    prog = compile_fast(p)
    assert "_fbo(_C" in prog.source
    with pytest.raises(RunError) as err:
        prog.run()
    assert "P1" in str(err.value)


def test_unknown_method():
    with pytest.raises(RunError):
        compile_fast(short(ROOT / "patches/examples/lag.yaml", 0.1)).run(method="euler")


# -- components without templates -------------------------------------------------------------------
class PlainSquarer(component_class("squarer")):
    """A subclass that overrides output and has no template of its own: must fall back."""

    def output(self, t, u, x):
        v = u[0]
        return [v * v / self.machine.v_ref]


class PlainIntegrator(component_class("integrator")):
    def deriv(self, t, u, x):
        return super().deriv(t, u, x)

    def reset_state(self, t, u, x):
        return super().reset_state(t, u, x)


def _vdp_with_plain_parts(setting=0.625):
    p = short(ROOT / "patches/examples/vanderpol.yaml", 2.0)
    q = p.components["Q01"]
    p.components["Q01"] = PlainSquarer("Q01", {"function": "square"}, q.machine)
    i = p.components["I02"]
    plain = PlainIntegrator("I02", {k: v for k, v in i.params.items() if v is not None},
                            i.machine)
    plain.bind_wiring(i.connected)
    p.components["I02"] = plain
    p.components["P03"].set_param("setting", setting)
    return p


def test_fallback_components_give_the_same_answer():
    ref, got = both(_vdp_with_plain_parts)
    prog = compile_fast(_vdp_with_plain_parts())
    assert "_fbo(" in prog.source and "_fbd(" in prog.source and "_fbr(" in prog.source
    assert_same(ref, got)


def test_fallback_components_in_a_batch():
    settings = [0.5, 0.625, 0.7]
    got = run_batch([_vdp_with_plain_parts(s) for s in settings])
    for s, g in zip(settings, got):
        assert_same(compile_patch(_vdp_with_plain_parts(s)).run(), g)


# -- batches ---------------------------------------------------------------------------------------
def batch_vs_single(path, sets, duration=2.0, method=None, tol=TOL):
    patches = load_batch(path, sets)
    for p in patches:
        p.run.duration = min(p.run.duration, duration)
    results = run_batch(patches, method=method)
    assert len(results) == len(sets)
    for o, r in zip(sets, results):
        ref = compile_patch(short(path, duration, **o)).run(method=method)
        assert_same(ref, r, tol=tol)
        assert r.patch.parameters == short(path, duration, **o).parameters
    return results


@pytest.mark.slow
def test_batch_of_pot_settings_equals_single_runs():
    # different omega: different pots and different automatic RK4 steps per case
    sets = [{"omega": w} for w in (0.5, 1.0, 1.7, 2.0, 3.3)]
    batch_vs_single(ROOT / "patches/examples/oscillator.yaml", sets)


@pytest.mark.slow
def test_batch_lamps_per_case():
    sets = [{"omega": w} for w in (1.0, 2.0, 3.0)]
    rs = batch_vs_single(ROOT / "patches/examples/misscaled.yaml", sets)
    assert not rs[0].overloads and rs[2].overloads


@pytest.mark.slow
def test_batch_loops_per_case():
    batch_vs_single(ROOT / "patches/examples/division.yaml", [{"f": f} for f in (0.05, 0.1, 0.3)])


def test_batch_nonlinear_and_ics():
    batch_vs_single(ROOT / "patches/examples/vanderpol.yaml",
                    [{"mu": m, "x0": x} for m, x in ((1.0, 0.5), (0.4, 0.9), (0.8, 0.1))])


@pytest.mark.slow
@pytest.mark.parametrize("name,sets", [("oscillator", [{"omega": 1.0}, {"omega": 2.5}]),
                                       ("misscaled", [{"omega": 3.0}, {"omega": 1.0}]),
                                       ("division", [{"f": 0.1}, {"f": 0.25}])])
def test_batch_adaptive(name, sets):
    batch_vs_single(ROOT / "patches/examples" / f"{name}.yaml", sets, method="adaptive")


def test_batch_repop_vary_per_case():
    def make(a):
        p = repop()
        p.run.repop_vary = {"P01.setting": [a, 0.5, 0.9], "P02.setting": [0.5, a, 0.1]}
        return p
    vals = [0.1, 0.3, 0.7]
    got = run_batch([make(a) for a in vals])
    for a, g in zip(vals, got):
        assert_same(compile_patch(make(a)).run(), g)


def test_batch_with_hold_on_runs_each_case():
    def make(s):
        p = load_patch_text(HOLD_ON)
        p.components["P02"].set_param("setting", s)
        return p
    got = run_batch([make(0.25), make(0.1)])
    for s, g in zip((0.25, 0.1), got):
        assert_same(compile_patch(make(s)).run(), g)


def test_batch_of_one_and_static_parts():
    batch_vs_single(ROOT / "patches/examples/lag.yaml", [{"tau": 3.0}])


def test_batch_gains_are_settings():
    """Input gains are settings (issue 11): patches that differ only in gains share one
    structure key, run as one batch, and each case equals its own single run."""
    from analogsim.engine.codegen import CodeGen
    path = ROOT / "patches/examples/oscillator.yaml"
    a, b = load_batch(path, [{"omega": 0.5}, {"omega": 0.5}])
    b.components["I01"].set_param("gains", {"in1": 1})
    b.components["P01"].set_param("setting", 0.5)
    keys = [CodeGen(compile_patch(p), scalar=False, nbatch=2).structure_key() for p in (a, b)]
    assert keys[0] == keys[1]
    got = run_batch([a, b])
    for p, g in zip((a, b), got):
        assert_same(compile_patch(p).run(), g)
    # the same rotation rate (gain 10 x 0.05 against gain 1 x 0.5): the same oscillator
    assert np.max(np.abs(got[0].signal("I02") - got[1].signal("I02"))) < 1e-9 * 100


def test_batch_refuses_different_structure():
    path = ROOT / "patches/examples/oscillator.yaml"
    a, b = load_batch(path, [{}, {}])
    b.wires = b.wires[:-1]
    with pytest.raises(PatchError, match="wiring differs"):
        run_batch([a, b])
    a, b = load_batch(path, [{}, {}])
    b.components["I01"].set_param("time_scale", 10.0)  # gains are settings (gain:<port>)
    with pytest.raises(PatchError, match="structure"):
        run_batch([a, b])
    a, b = load_batch(path, [{}, {}])
    b.run.record_interval = 0.05
    with pytest.raises(PatchError, match="record_interval"):
        run_batch([a, b])
    other = analogsim.load(ROOT / "patches/examples/lag.yaml")
    with pytest.raises(PatchError, match="components differ"):
        run_batch([a, other])
    with pytest.raises(PatchError):
        run_batch([])
