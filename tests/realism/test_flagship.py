"""A flagship case on the machine as it really was (docs/realism.md, "The flagship cases").

Case C (steel, 4 segments), 15 ft / 8 s, from rest, under pace-231r with seed 1965, against the
ideal machine, the direct model and the report's node motions (TR65-79 Table 10). Measured
(docs/realism.md): 22 periods to the steady state (ideal: 13); median major-axis error against
the report 1.2 % (ideal 1.35 %; the bar, tests/mooring/test_phase2_machine.py: 10 %); worst
node against the direct model 0.7 %; tension amplitudes within 0.1 % of the ideal machine's,
the mean tensions 2.8-5 % higher (the squarer segments' rectified drag); lamps lit on the node
integrators I06 and I10 (the same offset) and on SC1 (the 100-V ellipse plus its static error and
wiper noise). The tolerances cover seeds 1 and 2 as well (median 0.6, 1.2 %; worst node 2.1,
3.2 %; amplitudes within 1.4 %; means 2.7-5.2 % high; the same lamps): 3 % for the median, 4 %
for the worst node, 2 % for the amplitudes, 1-8 % for the mean shift.
"""
import sys
from pathlib import Path

import numpy as np
import pytest

from analogsim.mooring import dynamics as dyn
from analogsim.mooring import phase2 as p2

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "mooring"))
from test_phase2_machine import _rel_major, _vs_report  # noqa: E402

pytestmark = pytest.mark.slow  # module fixtures run whole mooring cases


@pytest.fixture(scope="module")
def runs():
    real = p2.run_case("C", 15, 8, 4, ic="rest", realism="pace-231r", seed=1965)
    ideal = p2.run_case("C", 15, 8, 4, ic="rest")
    return real, ideal


@pytest.mark.slow
def test_case_c_under_pace_231r_within_the_bar(runs):
    real, ideal = runs
    assert real.converged and real.periods > ideal.periods
    med, dmin = _vs_report(real, "C", 15.0, 8.0)
    assert med < 0.03                     # the bar is 10 %
    rel = _rel_major(real, p2.direct_run(real.design))
    assert rel.max() < 0.04


def test_case_c_under_pace_231r_tensions_offset_and_lamps(runs):
    real, ideal = runs
    ti = {r["where"]: r for r in ideal.tensions}
    for r in real.tensions:
        i = ti[r["where"]]
        assert abs(r["amplitude_lb"] / i["amplitude_lb"] - 1) < 0.02
        assert 0.01 < r["mean_lb"] / i["mean_lb"] - 1 < 0.08
    lamps = {o.component for o in real.overloads}
    assert {"I06", "I10"} <= lamps
    assert not ideal.overloads
