"""The console's machine: the engine stepped in record intervals gives the numbers of a run."""
from pathlib import Path

import numpy as np
import pytest

import analogsim
from analogsim.console.machine import Machine
from analogsim.errors import PatchError

ROOT = Path(__file__).resolve().parents[2]
EXAMPLES = ROOT / "patches" / "examples"


def operate_to(machine, t_end, chunks=(1, 7, 50, 3)):
    """OPERATE to t_end in uneven chunks (as the console's real-time pacing does)."""
    k = 0
    while machine.steps_to(t_end):
        machine.operate(min(chunks[k % len(chunks)], machine.steps_to(t_end)))
        k += 1


def run_with(path, settings, duration=None):
    patch = analogsim.load(path)
    for name, value in settings.items():
        patch.components[name].set_param("setting", value)
    if duration is not None:
        patch.run.duration = duration
    return analogsim.run(patch)


@pytest.mark.parametrize("name,settings", [("vanderpol.yaml", {"P01": 0.8, "P05": 0.3}),
                                           ("spring_mass.yaml", {"P01": 0.25}),
                                           ("division.yaml", {}), ("oscillator.yaml", {})])
def test_operate_in_chunks_equals_a_run(name, settings):
    """Every signal at the end of an OPERATE of the patch's duration, stepped in uneven
    chunks, equals `analogsim run` with the same settings (same RESET, step and grid; only
    the grid times are summed in another order, so rounding: not for the chaotic Lorenz
    patch, which amplifies any rounding)."""
    m = Machine(EXAMPLES / name)
    for pot, value in settings.items():
        m.set_pot(pot, value)
    operate_to(m, m.duration)
    r = run_with(EXAMPLES / name, settings)
    assert m.t == pytest.approx(r.t[-1], abs=1e-9)
    for sig in m.signals:
        assert m.value(sig) == pytest.approx(r.signals[sig][-1], abs=1e-6), sig


def test_pot_turned_mid_run_is_applied_without_recompiling():
    """A pot turned in HOLD acts from then on: the first half of the run with the old setting,
    the second with the new one, as the engine's own two-part run gives; the compiled
    namespace is the same object (no recompile)."""
    path = EXAMPLES / "spring_mass.yaml"
    m = Machine(path)
    ns = m.fast.ns
    operate_to(m, 5.0)
    m.set_pot("P01", 0.25)
    assert m.fast.ns is ns
    operate_to(m, 10.0)
    patch = analogsim.load(path)
    fast = analogsim.compile(patch, fast=True)
    h = fast.auto_step()
    x, LS, rec = fast.start()
    t, x = fast.advance(0.0, x, 5.0, LS, rec, h)
    patch.components["P01"].set_param("setting", 0.25)
    fast._build()
    t, x = fast.advance(t, x, 5.0, LS, rec, h)
    want = fast.finish(LS, rec)
    assert m.value("I02") == pytest.approx(want.signals["I02.out"][-1], abs=1e-9)
    # and it differs from the untouched run: the pot did act
    assert abs(m.value("I02") - run_with(path, {}, 10.0).signals["I02.out"][-1]) > 1e-3


def test_pot_in_reset_changes_the_ic():
    """A pot on an IC network turned in RESET: the integrator's RESET output follows
    (vanderpol P05 on -REF into I02.ic: X(0) = 100 * setting)."""
    m = Machine(EXAMPLES / "vanderpol.yaml")
    m.set_pot("P05", 0.3)
    assert m.value("I02") == pytest.approx(30.0, abs=1e-9)


@pytest.mark.parametrize("value,words", [(1.2, "above the greatest allowed value 1.0"),
                                         (-0.1, "below the least allowed value 0.0"),
                                         ("abc", "expected a number"),
                                         ("nan", "expected a number")])
def test_bad_dial_entry_is_refused_as_the_loader_refuses_it(value, words):
    m = Machine(EXAMPLES / "vanderpol.yaml")
    with pytest.raises(PatchError) as err:
        m.set_pot("P03", value)
    line = err.value.one_line()
    assert words in line and "component P03" in line and "field setting" in line
    assert "\n" not in line
    assert m.settings()["P03"] == 0.625  # unchanged


def test_misscaled_lamp_lights_at_the_predicted_time():
    """patches/examples/misscaled.yaml: V would need 240 V, so I01 overloads at
    asin(100/240)/3 = 0.1433 s (the patch's own comment); the lamp is lit after the chunk
    that crosses it, not before."""
    m = Machine(EXAMPLES / "misscaled.yaml")
    operate_to(m, 0.14)
    assert m.lamps() == {}
    operate_to(m, 0.15)
    lamps = m.lamps()
    assert set(lamps) == {"I01.out"} and lamps["I01.out"][1]
    r = m.fast.finish(m.LS, [m.last])
    assert r.overloads[0].first_time == pytest.approx(np.arcsin(100 / 240) / 3, abs=2e-3)


def test_time_scale_switch_keeps_the_dials():
    """x10 on lag.yaml with the dials kept: the lag runs ten times faster (lag_fast.yaml)."""
    m = Machine(EXAMPLES / "lag.yaml")
    pots = m.settings()
    m.set_time_scale(10)
    assert m.time_scale == 10.0 and m.settings() == pots
    with pytest.raises(PatchError, match="not one the machine has"):
        m.set_time_scale(3)


def test_realism_profile_steps_as_its_run():
    """Under --realism pace-231r the console steps the realistic program as realism.run does."""
    from analogsim import realism
    m = Machine(EXAMPLES / "vanderpol.yaml", realism="pace-231r", seed=3)
    operate_to(m, 5.0)
    patch = analogsim.load(EXAMPLES / "vanderpol.yaml")
    patch.run.duration = 5.0
    r = realism.run(patch, realism.load_profile("pace-231r"), seed=3)
    assert m.value("I02") == pytest.approx(r.signals["I02.out"][-1], abs=1e-6)
