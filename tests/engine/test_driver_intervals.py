"""The generated whole-interval loop (stepgen ``kint``, engine/driver.py ``Driver.segment``)
takes the same steps as the driver's step-by-step path: the same records, lamps and peaks to
the last bit, in OPERATE and HOLD segments, with and without realism."""
from pathlib import Path

import numpy as np
import pytest

import analogsim
from analogsim import realism as rl
from analogsim.engine import compile_fast, compiled
from analogsim.errors import RunError

EXAMPLES = Path(__file__).resolve().parents[2] / "patches" / "examples"
NAMES = ["oscillator", "vanderpol", "lorenz", "misscaled", "division", "lag_fast"]


def results(name, realistic, per_step, monkeypatch):
    if per_step:  # the driver's own loop: one fused step per call
        monkeypatch.setattr(compiled._Kernel, "intervals", lambda self, tab, hold: None)
    else:
        monkeypatch.undo()
    p = analogsim.load(EXAMPLES / f"{name}.yaml")
    # OPERATE, a HOLD segment (frozen integrators, servos running), OPERATE again
    p.run.modes = ["IC", {"OPERATE": 2.0}, {"HOLD": 0.5}, {"OPERATE": 1.0}]
    prog = rl.compile(p, "pace-231r", seed=3) if realistic else compile_fast(p)
    return prog.run()


@pytest.mark.parametrize("realistic", [False, True])
@pytest.mark.parametrize("name", NAMES)
def test_whole_intervals_equal_the_step_by_step_path(name, realistic, monkeypatch):
    a = results(name, realistic, False, monkeypatch)
    b = results(name, realistic, True, monkeypatch)
    assert "generated scalar code" in a.path
    np.testing.assert_array_equal(a.t, b.t)
    for k in b.signals:
        np.testing.assert_array_equal(a.signals[k], b.signals[k], err_msg=k)
    assert a.peaks == b.peaks
    assert [(o.component, o.port, o.first_time, o.time_over) for o in a.overloads] == \
        [(o.component, o.port, o.first_time, o.time_over) for o in b.overloads]


def test_a_state_gone_nan_is_named_by_the_step_by_step_path():
    # the interval loop stops at the start of the interval; the driver retakes it and names
    # the first component that is not finite
    prog = compile_fast(analogsim.load(EXAMPLES / "lag.yaml"))
    _, lamps, rec = prog.start()
    with pytest.raises(RunError, match="NaN or infinite") as err:
        prog.advance(0.0, np.full(prog.nstate, np.nan), 0.1, lamps, rec, prog.auto_step())
    assert err.value.component
