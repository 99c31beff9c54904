from analogsim.component import MachineContext
from analogsim.components.reference import Reference


def test_outputs_are_plus_minus_reference():
    ref = Reference("REF", {}, MachineContext())
    assert ref.inputs == ()
    assert ref.outputs == ("pos", "neg")
    assert ref.default_output == "pos"
    assert ref.output(0.0, [], []) == [100.0, -100.0]
    assert ref.limits == {} and ref.feedthrough == frozenset() and ref.nstates == 0


def test_follows_machine_reference():
    ref = Reference("REF", {}, MachineContext(v_ref=10.0))
    assert ref.output(0.0, [], []) == [10.0, -10.0]
