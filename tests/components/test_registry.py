"""Every family registers its types and honours the common contract."""
import numpy as np
import pytest

from analogsim.component import REGISTRY, Component, MachineContext, component_class

TYPES = ["reference", "pot", "summer", "inverter", "highgain", "integrator", "servo_multiplier",
         "resolver", "squarer", "function_generator", "limiter", "comparator", "step", "ramp",
         "sine_cosine"]

#: Minimal valid parameters per type.
MINIMAL = {
    "pot": {"setting": 0.5},
    "integrator": {"ic": 0.0},
    "resolver": {"mode": "forward"},
    "function_generator": {"x": [-100, 100], "y": [-100, 100]},
    "limiter": {"lo": -50, "hi": 50},
    "ramp": {"slope": 1.0},
    "sine_cosine": {"frequency": 1.0},
}


@pytest.mark.parametrize("type_name", TYPES)
def test_registered(type_name):
    cls = component_class(type_name)
    assert cls is not None and issubclass(cls, Component)
    assert REGISTRY[type_name] is cls
    assert cls.__doc__ and "PACE 231-R" in cls.__doc__


@pytest.mark.parametrize("type_name", TYPES)
def test_contract_attributes(type_name):
    comp = component_class(type_name)("C1", MINIMAL.get(type_name, {}), MachineContext())
    assert isinstance(comp.inputs, tuple) and isinstance(comp.outputs, tuple)
    assert set(comp.feedthrough) <= set(comp.inputs)
    assert set(comp.limits) <= set(comp.outputs)
    assert len(comp.state_limits) in (0, comp.nstates)
    assert comp.default_output in comp.outputs
    assert comp.default_input is None or comp.default_input in comp.inputs
    assert isinstance(comp.resources, dict)
    assert isinstance(comp.static_values(), str)
    u = np.zeros(len(comp.inputs))
    x = comp.initial_state()
    out = comp.output(0.0, u, x)
    assert len(out) == len(comp.outputs)
    assert all(np.isfinite(v).all() for v in out)
