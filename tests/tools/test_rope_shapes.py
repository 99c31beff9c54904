"""The report's check figure for Figure 16, from the machine: in 18,000 ft of water the 1/2-in
nylon at half breaking strength is carried out 3.7 times as far as the 2-in nylon."""
import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "tools"))
import rope_shapes  # noqa: E402

from analogsim.mooring import phase1 as p1  # noqa: E402


@pytest.mark.slow
def test_half_inch_nylon_carried_out_3_7_times_the_two_inch():
    consts = p1.constants()
    y0 = {}
    for diameter, page in ((0.5, 23), (2.0, 28)):
        case = p1.page_case(p1.load_page(page), 10)
        assert case.t1_lb == pytest.approx(rope_shapes.HALF_STRENGTH[("NYLON", diameter)],
                                           rel=0.02)
        run = p1.run_case(case, consts, relax_mode="cascade")
        assert run.converged and not run.overloads
        y0[diameter] = run.table.y[0]
    # the report reads its ratio off plotted shapes ("3.7"); a 5 % bar covers that reading
    assert y0[0.5] / y0[2.0] == pytest.approx(3.7, rel=0.05)
