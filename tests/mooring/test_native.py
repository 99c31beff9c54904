"""The pre-run's compiled RK4 (analogsim.mooring.native) against the numpy reference
(dynamics.rk4 with rhs_fast): the same equations, so the same numbers within rounding."""
from __future__ import annotations

import numpy as np
import pytest

from analogsim.mooring import dynamics as dyn
from analogsim.mooring import native, phase2 as p2

pytestmark = pytest.mark.skipif(not native.available(), reason="numba is not installed")

#: relative to the largest value of the quantity compared (the periodic solutions are stable
#: and damped: rounding differences of 1e-16 stay near 1e-13; the shooting's Jacobian by
#: finite differences with a step of 1e-4 of the motion amplifies them at most 1e4-fold).
REL = 1e-9


def _rel(a, b):
    return float(np.max(np.abs(np.asarray(a) - np.asarray(b))) / np.max(np.abs(b)))


@pytest.mark.parametrize("case,seg,higher", [("A", 10, True), ("A", 10, False), ("C", 4, True)])
def test_rk4_equals_the_numpy_stages(case, seg, higher):
    """A batch of random states at three heights, mid-ramp: every record equal."""
    cm = dyn.build_case_model(case, seg, height=15.0, period=8.0, node1_higher_order=higher)
    cmb = cm.with_excitation(height=np.array([5.0, 15.0, 50.0]))
    y0 = np.random.default_rng(7).normal(scale=2.0, size=(cm.nstate, 3))
    ts, ys = dyn.rk4(cmb, 3.0, y0, 0.01, 700, record_every=7)
    tr, yr = dyn.rk4(cmb, 3.0, y0, 0.01, 700, record_every=7, f=dyn.rhs_fast)
    assert ys.shape == yr.shape == (101, cm.nstate, 3)
    assert np.array_equal(ts, tr)
    assert _rel(ys, yr) < REL
    t1, y1 = dyn.rk4(cm, 0.0, y0[:, 0], 0.01, 70)          # one run: (nrec, 4M)
    assert y1.shape == (71, cm.nstate)


@pytest.mark.parametrize("case,seg,H,P", [("A", 10, 50.0, 16.0), ("D", 4, 15.0, 8.0)])
def test_prerun_equals_the_numpy_prerun(monkeypatch, case, seg, H, P):
    """The whole pre-run (shooting to the periodic state) and the peaks that scale the case."""
    cm = p2.case_model(case, seg, H, P)
    got = p2.prerun_peaks(cm)
    monkeypatch.setattr(native, "available", lambda: False)
    ref = p2.prerun_peaks(cm)
    for k in ("x", "y", "xd", "yd", "Tp"):
        assert _rel(getattr(got["run"], k), getattr(ref["run"], k)) < REL, k
    for k in ("vel", "VN", "VT", "acc", "DN", "DT", "Qx", "Qy", "dY", "dX", "Tp"):
        assert _rel(got[k], ref[k]) < REL, k
    assert abs(got["disp"] - ref["disp"]) < REL * ref["disp"]
    assert got["run"].periods == ref["run"].periods


@pytest.mark.parametrize("case,seg,higher", [("A", 10, False), ("C", 4, True)])
def test_rates_equal_rhs_fast_time_by_time(case, seg, higher):
    """The pre-run's accelerations at its record times (``native.rates``, the peaks' "acc"):
    random states at 300 times over a ramped period, equal to ``rhs_fast`` within rounding."""
    cm = dyn.build_case_model(case, seg, height=15.0, period=8.0, node1_higher_order=higher,
                              ramp_periods=2.0)
    rng = np.random.default_rng(3)
    ts = np.linspace(0.0, 24.0, 300)
    S = rng.normal(scale=2.0, size=(300, cm.nstate))
    got = native.rates(cm, ts, S)
    ref = np.array([dyn.rhs_fast(t, s, cm) for t, s in zip(ts, S)])
    assert got.shape == ref.shape == (300, cm.nstate)
    assert _rel(got, ref) < 1e-12
