"""apply(): components replaced, wiring kept, ideal bit-identical (analogsim/realism/apply.py)."""
from pathlib import Path

import numpy as np
import pytest

import analogsim
from analogsim.realism import apply, load_profile
from analogsim.realism import run as realism_run

EXAMPLES = sorted((Path(__file__).resolve().parents[2] / "patches" / "examples").glob("*.yaml"))
PACE = load_profile("pace-231r")


def short(path, duration=0.5):
    p = analogsim.load(path)
    p.run.duration = min(p.run.duration, duration)
    return p


@pytest.mark.parametrize("path", EXAMPLES, ids=lambda p: p.stem)
def test_ideal_profile_leaves_every_example_bit_identical(path):
    plain = analogsim.run(short(path))
    p = short(path)
    real = apply(p, "ideal")
    assert all(real.components[n] is c for n, c in p.components.items())
    r = analogsim.run(real)
    assert r.signals.keys() == plain.signals.keys()
    for k in plain.signals:
        assert np.array_equal(r.signals[k], plain.signals[k]), k
    assert np.array_equal(r.t, plain.t)
    assert r.overloads == plain.overloads
    assert r.peaks == plain.peaks


@pytest.mark.parametrize("path", EXAMPLES, ids=lambda p: p.stem)
def test_pace_profile_keeps_types_ports_and_wiring(path):
    p = short(path)
    real = apply(p, PACE, seed=1)
    assert real.wires is p.wires
    for name, comp in p.components.items():
        new = real.components[name]
        assert type(new).__mro__[1:].count(type(comp)) or new is comp
        assert new.type_name == comp.type_name
        assert new.inputs == comp.inputs and new.outputs == comp.outputs
        assert new.resources == comp.resources
        assert set(new.feedthrough) <= set(comp.feedthrough)
    assert set(real.realism.replaced) <= set(p.components)
    r = realism_run(real, step=1e-3)
    assert np.all(np.isfinite(r.t))
    # the patch passed in is untouched and the run section is a copy
    other = apply(p, PACE, seed=1)
    other.run.duration = 123.0
    assert p.run.duration != 123.0


def test_pot_set_machine_reproduces_ideal_results_to_1e4():
    path = [e for e in EXAMPLES if e.stem == "spring_mass"][0]
    ideal = analogsim.run(short(path, 5.0))
    loaded = analogsim.run(apply(short(path, 5.0), PACE.only("pot_loading", "pot_resolution")))
    potset = analogsim.run(apply(short(path, 5.0),
                                 PACE.only("pot_loading", "pot_resolution", "pot_set")))
    for k in ("I01.out", "I02.out"):
        assert np.max(np.abs(potset.signals[k] - ideal.signals[k])) < 0.01  # 1e-4 of 100 V
        assert np.max(np.abs(loaded.signals[k] - ideal.signals[k])) > 1.0


def test_seed_argument_overrides_the_profile_seed():
    path = [e for e in EXAMPLES if e.stem == "oscillator"][0]
    a = apply(short(path), PACE.only("amplifier_offset"), seed=1).realism.drawn
    b = apply(short(path), PACE.only("amplifier_offset"), seed=1).realism.drawn
    c = apply(short(path), PACE.only("amplifier_offset")).realism.drawn
    assert a == b and a != c
    assert apply(short(path), PACE).realism.seed == 1965
