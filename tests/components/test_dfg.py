import numpy as np
import pytest

from analogsim.component import MachineContext
from analogsim.components.dfg import FunctionGenerator, Limiter, Squarer
from analogsim.errors import PatchError


def test_squarer():
    sq = Squarer("Q01", {}, MachineContext())
    assert sq.inputs == ("in",) and sq.outputs == ("out",)
    assert sq.feedthrough == frozenset({"in"})
    assert sq.limits == {"out": 100.0}
    assert sq.resources == {"squarer": 1}
    assert sq.output(0.0, [50.0], [])[0] == pytest.approx(25.0)
    assert sq.output(0.0, [-50.0], [])[0] == pytest.approx(25.0)
    ab = Squarer("Q02", {"function": "abs_square"}, MachineContext())
    assert ab.output(0.0, [-50.0], [])[0] == pytest.approx(-25.0)
    assert ab.output(0.0, [100.0], [])[0] == pytest.approx(100.0)
    np.testing.assert_allclose(ab.output(0.0, [np.array([-20.0, 0.0, 30.0])], [])[0],
                               [-4.0, 0.0, 9.0])
    with pytest.raises(PatchError) as err:
        Squarer("Q03", {"function": "cube"}, MachineContext())
    assert "field function" in err.value.one_line()


def fg(x, y):
    return FunctionGenerator("F01", {"x": x, "y": y}, MachineContext())


def test_function_generator_segments_and_clamping():
    f = fg([-50.0, 0.0, 50.0], [-100.0, 0.0, 20.0])
    assert f.inputs == ("in",) and f.outputs == ("out",)
    assert f.feedthrough == frozenset({"in"})
    assert f.limits == {"out": 100.0}
    assert f.resources == {"function_generator": 1}
    cases = {-100.0: -100.0, -50.0: -100.0, -25.0: -50.0, 0.0: 0.0, 25.0: 10.0, 50.0: 20.0,
             90.0: 20.0}
    for vin, vout in cases.items():
        assert f.output(0.0, [vin], [])[0] == pytest.approx(vout)


def test_function_generator_batch():
    f = fg([-50.0, 0.0, 50.0], [-100.0, 0.0, 20.0])
    out = f.output(0.0, [np.array([-80.0, -25.0, 75.0])], [])[0]
    assert out.shape == (3,)
    np.testing.assert_allclose(out, [-100.0, -50.0, 20.0])
    out2 = f.output(0.0, np.array([[[-25.0, 25.0], [0.0, 60.0]]]), [])[0]
    np.testing.assert_allclose(out2, [[-50.0, 10.0], [0.0, 20.0]])


@pytest.mark.parametrize("x", [[0.0, 0.0, 10.0], [0.0, 10.0, 5.0]])
def test_function_generator_non_increasing_rejected(x):
    with pytest.raises(PatchError) as err:
        fg(x, [0.0, 1.0, 2.0])
    line = err.value.one_line()
    assert "component F01" in line and "field x" in line


def test_function_generator_validation():
    with pytest.raises(PatchError) as err:
        fg([0.0, 10.0], [0.0])
    assert "field y" in err.value.one_line()
    with pytest.raises(PatchError) as err:
        fg([0.0], [0.0])
    assert "field x" in err.value.one_line()
    with pytest.raises(PatchError) as err:
        fg([0.0, 10.0], [0.0, 120.0])
    assert "field y" in err.value.one_line()
    with pytest.raises(PatchError) as err:
        fg([0.0, 200.0], [0.0, 10.0])
    assert "field x" in err.value.one_line()


def test_limiter():
    lim = Limiter("L01", {"lo": -20.0, "hi": 50.0}, MachineContext())
    assert lim.inputs == ("in",) and lim.outputs == ("out",)
    assert lim.feedthrough == frozenset({"in"})
    assert lim.limits == {"out": 100.0}
    assert lim.resources == {"limiter": 1}
    assert lim.output(0.0, [-30.0], [])[0] == -20.0
    assert lim.output(0.0, [10.0], [])[0] == 10.0
    assert lim.output(0.0, [70.0], [])[0] == 50.0
    np.testing.assert_allclose(lim.output(0.0, [np.array([-30.0, 10.0, 70.0])], [])[0],
                               [-20.0, 10.0, 50.0])


def test_limiter_validation():
    with pytest.raises(PatchError) as err:
        Limiter("L01", {"lo": 50.0, "hi": -20.0}, MachineContext())
    assert "component L01" in err.value.one_line() and "field lo" in err.value.one_line()
    with pytest.raises(PatchError) as err:
        Limiter("L01", {"lo": -20.0, "hi": 150.0}, MachineContext())
    assert "field hi" in err.value.one_line()
    with pytest.raises(PatchError):
        Limiter("L01", {"lo": -20.0}, MachineContext())
