"""The run step against analytic solutions, overload lamps, loops, NaN, HOLD-on-comparator."""
import numpy as np
import pytest

from analogsim.engine import compile_patch
from analogsim.errors import LoopError, RunError

from .fakepatch import make_patch


def oscillator(**kw):
    # x'' = -x : I1 -> I2 -> inverter -> I1, x(0) = 80 V (I1 out = -ic)
    return make_patch(
        {"I1": ("integrator", {"ic": 0.0}), "I2": ("integrator", {"ic": -80.0}),
         "A1": ("inverter", {})},
        ["I2.out -> I1.in1", "I1.out -> A1.in", "A1.out -> I2.in1"], **kw)


@pytest.mark.slow
def test_harmonic_oscillator_rk4_matches_cosine_and_keeps_amplitude():
    # I2 = x = 80 cos t ; I1 = -int x = -80 sin t; RK4 at h = 0.01: global error ~ t h^4/120
    r = compile_patch(oscillator(duration=20 * np.pi, record_interval=0.05)).run()
    x = r.signal("I2")
    assert np.max(np.abs(x - 80 * np.cos(r.t))) < 1e-4
    amp = np.hypot(r.signal("I1"), r.signal("I2"))
    assert np.max(np.abs(amp - 80.0)) / 80.0 < 1e-6
    assert r.overloads == []
    # RK stages (seen by the lamps) stray ~h^2/8 * 80 V past the true peak at most
    assert r.peaks["I2.out"] == pytest.approx(80.0, rel=2e-5)


@pytest.mark.slow
def test_adaptive_matches_rk4():
    a = compile_patch(oscillator(duration=10.0, method="adaptive")).run()
    assert np.max(np.abs(a.signal("I2") - 80 * np.cos(a.t))) < 1e-3


def test_reset_sets_minus_ic_and_hold_freezes():
    p = make_patch({"I1": ("integrator", {"ic": 20.0})}, ["REF.pos -> I1.in1"],
                   duration=0.1, modes=["IC", "OPERATE", {"HOLD": 0.5}])
    r = compile_patch(p).run()
    out = r.signal("I1")
    assert out[0] == pytest.approx(-20.0)
    # dI/dt = -100 V/s for 0.1 s -> -30 V, then frozen
    i_end = np.searchsorted(r.t, 0.1 + 1e-9)
    assert out[i_end - 1] == pytest.approx(-30.0, abs=1e-9)
    assert out[-1] == pytest.approx(-30.0, abs=1e-9)


def test_integrator_limits_and_overload_lamp_times():
    # ramp at -100 V/s from 0 reaches -100 V at t = 1 s; run 1.5 s -> over for 0.5 s
    p = make_patch({"I1": ("integrator", {"ic": 0.0})}, ["REF.pos -> I1.in1"], duration=1.5,
                   record_interval=0.01)
    r = compile_patch(p).run()
    assert np.min(r.signal("I1")) == pytest.approx(-100.0)
    (ov,) = r.overloads
    assert ov.component == "I1"
    assert ov.first_time == pytest.approx(1.0, abs=0.011)
    assert ov.time_over == pytest.approx(0.5, abs=0.02)


def test_summer_overload_seen_between_step_points():
    # a 50 Hz sine of 60 V times gain 10 into a summer: peaks of 600 V asked, clipped at 100.
    # Steps of half a period put every step point on a zero: only the RK midpoints see it.
    p = make_patch({"S1": ("sine_cosine", {"frequency": 50.0, "amplitude": 60.0}),
                    "A1": ("summer", {"gains": {"in1": 10}})},
                   ["S1.sin -> A1.in1"], duration=0.1, record_interval=0.01, step=0.01)
    r = compile_patch(p).run()
    assert np.max(np.abs(r.signal("A1"))) <= 100.0
    names = [o.component for o in r.overloads]
    assert "A1" in names


def test_division_by_high_gain_loop():
    # A1 (high gain) forces  z*y/100 + x = 0 via the servo multiplier: z = -100 x / y
    p = make_patch({"Px": ("pot", {"setting": 0.3}), "Py": ("pot", {"setting": 0.6}),
                    "HG": ("highgain", {}), "SM": ("servo_multiplier", {})},
                   ["REF.pos -> Px.in", "REF.pos -> Py.in", "Py.out -> SM.shaft",
                    "HG.out -> SM.in1", "SM.out1 -> HG.in1", "Px.out -> HG.in2"],
                   duration=0.01)
    prog = compile_patch(p)
    assert [g.names for g in prog.groups if g.loop] == [["HG", "SM"]]
    r = prog.run()
    assert r.final("HG") == pytest.approx(-100 * 30.0 / 60.0, rel=1e-6)


def test_loop_that_cannot_converge_names_members():
    # a relay in its own loop: A1 = -C1.out, C1.out = +100 if A1 >= 0 else -100: no value of
    # A1 satisfies both (the real circuit chatters), so the solver must give up and say who
    p = make_patch({"A1": ("inverter", {}), "C1": ("comparator", {})},
                   ["A1.out -> C1.in1", "C1.out -> A1.in", "REF.pos -> C1.a", "REF.neg -> C1.b"],
                   duration=0.01)
    with pytest.raises(LoopError) as err:
        compile_patch(p).run()
    assert "members: A1, C1" in str(err.value)


def test_nan_names_first_component():
    # a function generator fed from a squarer of a ramp is fine; an inverse resolver of (0, 0)
    # is fine too; force NaN with a pot setting changed to NaN after validation
    p = make_patch({"P1": ("pot", {"setting": 0.5}), "A1": ("inverter", {})},
                   ["REF.pos -> P1.in", "P1.out -> A1.in"], duration=0.05)
    prog = compile_patch(p)
    comp = p.components["P1"]
    comp.output = lambda t, u, x: [np.nan]
    with pytest.raises(RunError) as err:
        prog.run()
    assert "P1" in str(err.value)


def test_hold_on_comparator_stops_at_crossing():
    # ramp integrator output rises at 100 V/s from -50; comparator trips when out + 0 >= 0
    p = make_patch({"I1": ("integrator", {"ic": 50.0}), "C1": ("comparator", {})},
                   ["REF.neg -> I1.in1", "I1.out -> C1.in1"], duration=2.0, hold_on="C1")
    r = compile_patch(p).run()
    assert r.stopped_by == "C1"
    assert r.t[-1] == pytest.approx(0.5, abs=1e-6)


def test_repop_cycles_vary_a_pot():
    p = make_patch({"P1": ("pot", {"setting": 0.1}), "I1": ("integrator", {"ic": 0.0})},
                   ["REF.pos -> P1.in", "P1.out -> I1.in1"], duration=1.0, repop_cycles=3,
                   repop_vary={"P1.setting": [0.1, 0.2, 0.3]})
    r = compile_patch(p).run()
    ends = [r.signal("I1")[r.cycle == c][-1] for c in range(3)]
    assert ends == pytest.approx([-10.0, -20.0, -30.0], abs=1e-9)


def test_static_check_values():
    p = make_patch({"P1": ("pot", {"setting": 0.25}), "I1": ("integrator", {}),
                    "A1": ("summer", {"gains": {"in1": 10}})},
                   ["REF.pos -> P1.in", "P1.out -> I1.ic", "I1.out -> A1.in1"])
    vals = compile_patch(p).static_check()
    assert vals["I1.out"] == pytest.approx(-25.0)
    assert vals["A1.out"] == pytest.approx(100.0)  # asked 250, limited


def test_budget_is_checked_once_per_record_and_may_end_the_run():
    from analogsim.engine import compile_fast
    from analogsim.errors import RunError

    class Budget:
        def __init__(self, limit):
            self.seen, self.limit = [], limit

        def check(self, t):
            self.seen.append(t)
            if t > self.limit:
                raise RunError(f"wall-clock budget spent at t={t:g} s")

    for make in (compile_patch, compile_fast):
        p = make_patch({"I1": ("integrator", {"ic": 0.0})}, ["REF.pos -> I1.in1"],
                       duration=0.1, record_interval=0.01)
        b = Budget(1.0)
        r = make(p).run(budget=b)
        assert np.allclose(b.seen, r.t)  # one check per record
        with pytest.raises(RunError, match="budget"):
            make(make_patch({"I1": ("integrator", {"ic": 0.0})}, ["REF.pos -> I1.in1"],
                            duration=0.1, record_interval=0.01)).run(budget=Budget(0.05))
