"""The realistic components on the compiled path: templates, no fallback, same answer.

Every realistic class (RealPot, RealSummer, RealInverter, RealHighGain, RealIntegrator,
RealServoMultiplier, RealResolver, RealSineCosine, RealSquarer) has ``emit``/``emit_deriv``/
``emit_reset`` templates that do the arithmetic of ``output``/``deriv``/``reset_state`` in the
same order. The wiper noise is a keyed hash of the sample index done with +, *, % on integers
held exactly in doubles (``signals.BandNoise``), so it is the same number on both paths.

Tolerances are those of ``tests/engine/test_codegen.py`` for the same patches: 1e-9 of full
scale (1e-7 V) on the example patches, which mostly come out bit-identical (the remaining
differences are the last bits of np.sin against math.sin, and the high-gain amplifier of the
division loop multiplying its loop's last bits by 1e7); ten loop-solver tolerances
(10 * LOOP_TOL * (1 + V_REF), 1e-6 V) on the mooring patches, whose chained loops both paths stop
at LOOP_TOL.
"""
from pathlib import Path

import numpy as np
import pytest

import analogsim
from analogsim import defaults, realism
from analogsim.engine.batch import BatchProgram
from analogsim.engine.codegen import has_template
from analogsim.patch import load_patch_text

ROOT = Path(__file__).resolve().parents[2]
EXAMPLES = sorted((ROOT / "patches" / "examples").glob("*.yaml"))
MOORING = sorted((ROOT / "patches" / "mooring").glob("*.yaml"))
V_REF = 100.0
TOL = 1e-9 * V_REF
TOL_MOORING = 10 * defaults.LOOP_TOL * (1 + V_REF)
SEED = 7


def real(path, duration, seed=SEED, profile="pace-231r"):
    p = analogsim.load(path)
    p.run.duration = min(p.run.duration, duration)
    return realism.apply(p, profile, seed=seed)


def assert_close(ref, got, tol):
    assert got.t.shape == ref.t.shape
    assert np.array_equal(got.t, ref.t)
    assert got.signals.keys() == ref.signals.keys()
    for k in ref.signals:
        d = np.max(np.abs(got.signals[k] - ref.signals[k]), initial=0.0)
        assert d <= tol, f"{k}: differs by {d:.3g} V"
    assert [(o.component, o.port) for o in got.overloads] == \
        [(o.component, o.port) for o in ref.overloads]
    # a high-gain amplifier's unlimited peak can be 1e9 V (its gain times a loop residual)
    for k in ref.peaks:
        assert got.peaks[k] == pytest.approx(ref.peaks[k], abs=tol, rel=1e-12), k


def both(make):
    ref = realism.compile(make(), fast=False).run()
    prog = realism.compile(make())
    got = prog.run()
    return ref, got, prog


def assert_no_fallback(prog):
    replaced = set(prog.patch.realism.replaced)
    assert replaced, "the profile replaced nothing"
    assert not set(realism.fallbacks(prog)) & replaced
    assert realism.fallbacks(prog) == []


# the servos' wn = 94 rad/s sets a 1e-4 s step: short runs keep the reference path affordable
@pytest.mark.parametrize("path", EXAMPLES, ids=lambda p: p.stem)
@pytest.mark.slow
def test_every_example_compiled_equals_reference_under_pace_231r(path):
    ref, got, prog = both(lambda: real(path, 0.15))
    assert_no_fallback(prog)
    assert_close(ref, got, TOL)


@pytest.mark.slow
@pytest.mark.parametrize("path", MOORING, ids=lambda p: p.stem)
def test_mooring_patches_compiled_equal_reference_under_pace_231r(path):
    ref, got, prog = both(lambda: real(path, 1.0))
    assert_no_fallback(prog)
    assert_close(ref, got, TOL_MOORING)


def test_every_realistic_class_has_its_templates():
    from analogsim.realism import amplifiers, dfg, pots, servos
    classes = [pots.RealPot, amplifiers.RealSummer, amplifiers.RealInverter,
               amplifiers.RealHighGain, amplifiers.RealIntegrator, servos.RealServoMultiplier,
               servos.RealResolver, servos.RealSineCosine, dfg.RealSquarer]
    for cls in classes:
        for template, method in (("emit", "output"), ("emit_deriv", "deriv"),
                                 ("emit_reset", "reset_state")):
            if method in vars(cls) or any(method in vars(b) for b in cls.__mro__[1:]
                                          if b.__module__.startswith("analogsim.realism")):
                comp = object.__new__(cls)  # has_template reads the class tree only
                assert has_template(comp, template, method), (cls.__name__, template)


# -- a patch with every realistic kind and every effect on ----------------------------------
KITCHEN = """
analogsim: 1
title: every realistic component
machine: pace-231r
time_scale: 1
components:
  SC1: {type: sine_cosine, frequency: 2.0, amplitude: 80}
  SR1: {type: resolver, mode: inverse}
  SR2: {type: resolver, mode: forward}
  SR3: {type: resolver, mode: inverse}
  SM1: {type: servo_multiplier}
  SQ1: {type: squarer, function: abs_square}
  SQ2: {type: squarer}
  A01: {type: summer, gains: {in2: 10}}
  A02: {type: inverter}
  A03: {type: highgain}
  I01: {type: integrator, gains: {in1: 10}, ic: 10}
  P01: {type: pot, setting: 0.3}
  P02: {type: pot, setting: 0.55, grounded: false}
  P03: {type: pot, setting: 0.02}
  P04: {type: pot, setting: 0.7}
wires:
  - SC1.sin -> SR1.y, SM1.shaft, SQ1, P01
  - SC1.cos -> SR1.x, SR1.c1, SQ2, P02
  - SR1.theta -> SR2.theta
  - +REF -> SR2.r, P02.low, SM1.in1
  - SR2.cos -> SR3.x
  - SR2.sin -> SR3.y
  - P01 -> A01.in1
  - SQ1 -> A01.in2
  - P02 -> A02
  - A02 -> P03
  - P03 -> I01.in1
  - SM1.out1 -> P04
  - P04 -> A03.in1
  - A03 -> SM1.in2
  - SC1.sin -> A03.in2
run: {duration: 0.25, record_interval: 0.005, step: 0.0005}
"""
# A01 overloads (0.3 * 80 + 10 * 64 V): the recovery state winds up. The step is given (h wn
# = 0.05): the auto-step would take 1e-4 s for the servos


def kitchen(seed=SEED, profile="pace-231r", duration=None):
    p = load_patch_text(KITCHEN)
    if duration:
        p.run.duration = duration
    return realism.apply(p, profile, seed=seed)


@pytest.mark.slow
def test_every_effect_on_every_kind_same_trace_on_both_paths():
    ref, got, prog = both(kitchen)
    assert_no_fallback(prog)
    assert set(prog.patch.realism.replaced) >= {"SC1", "SR1", "SR2", "SR3", "SM1", "SQ1", "SQ2",
                                                 "A01", "A02", "A03", "I01", "P01", "P02"}
    assert_close(ref, got, TOL)
    assert any(o.component == "A01" for o in got.overloads)


@pytest.mark.slow
def test_noise_same_seed_same_trace_other_seed_other_trace_on_the_compiled_path():
    prof = realism.load_profile("pace-231r").only("resolver_wiper_noise")
    a = realism.compile(kitchen(11, prof)).run()
    b = realism.compile(kitchen(11, prof)).run()
    c = realism.compile(kitchen(12, prof)).run()
    ideal = realism.compile(kitchen(11, "ideal")).run()
    for name in ("SC1.sin", "SR1.r", "SR2.sin"):
        assert np.array_equal(a.signal(name), b.signal(name))
        assert not np.array_equal(a.signal(name), c.signal(name))
        noise = a.signal(name) - ideal.signal(name)
        assert 0.0 < np.sqrt(np.mean(noise ** 2)) < 0.2
    ref = realism.compile(kitchen(11, prof), fast=False).run()
    # the noise itself is bit-identical; the resolved angles differ in np.sin's last bits
    assert np.array_equal(ref.signal("SC1.sin"), a.signal("SC1.sin"))
    assert_close(ref, a, TOL)


@pytest.mark.slow
def test_batch_of_seeds_equals_single_compiled_runs():
    # one batch text for every seed: the drawn numbers are parameters of the program
    seeds = (3, 4)
    bp = BatchProgram([kitchen(s, duration=0.05) for s in seeds])
    for prog in bp.programs:
        realism.settle(prog)
    results = bp.run()
    for s, r in zip(seeds, results):
        one = realism.compile(kitchen(s, duration=0.05)).run()
        assert_close(one, r, TOL)


def test_ideal_profile_compiles_to_the_plain_program():
    path = ROOT / "patches" / "examples" / "vanderpol.yaml"
    from analogsim.engine import compile_fast
    p = analogsim.load(path)
    p.run.duration = 2.0
    plain = compile_fast(p)
    prog = realism.compile(real(path, 2.0, profile="ideal"))
    assert prog.source == plain.source
    a, b = plain.run(), prog.run()
    for k in a.signals:
        assert np.array_equal(a.signals[k], b.signals[k])


def test_servo_shaft_starts_settled_on_the_compiled_path():
    prog = realism.compile(real(ROOT / "patches" / "examples" / "division.yaml", 0.05))
    r = prog.run()
    # y = 60 - 30 cos(0) = 30 V: the shaft starts there, so z = -100 x / y from the first sample
    assert r.signal("SM1.out1")[0] == pytest.approx(r.signal("A02")[0] * r.signal("A01")[0]
                                                    / V_REF, rel=1e-2, abs=1e-3)
    assert prog.final_state is not None


@pytest.mark.slow
@pytest.mark.parametrize("path", MOORING[:2], ids=lambda p: p.stem)
def test_static_effects_keep_the_matrix_form(path):
    # pots, offsets and drift are affine: the engine's matrix form (engine/vector.py) still takes
    # the patch; servo dynamics and overload recovery are not, and hand it to the scalar program
    prof = realism.load_profile("pace-231r").only("pot_loading", "pot_set", "pot_resolution",
                                                  "amplifier_offset", "integrator_drift")
    ref, got, prog = both(lambda: real(path, 1.0, profile=prof))
    if not hasattr(prog, "vector"):
        pytest.skip("engine without the matrix form")
    assert prog.vector() is not None, prog.vector_why
    assert_no_fallback(prog)
    assert_close(ref, got, TOL_MOORING)
    full = realism.compile(real(path, 0.1))
    assert full.vector() is None
