"""Case D on the machine: the buoy becomes a standing-wave node of the longitudinal wave near
(4)(6580)/10,350 = 2.54 s, "with a consequent maximum decrease in tension" at node 1 (report,
Section VI), at a somewhat longer period because of damping."""
import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "tools"))
import resonance_scan  # noqa: E402


@pytest.mark.slow
def test_node1_tension_dips_near_the_quarter_wave_period():
    rows = resonance_scan.scan([2.0, 2.5, 2.75, 4.0], height=5.0)
    amp = {p: a for p, a, *_ in rows}
    assert all(steady for *_, steady in rows)
    dip = min(amp, key=amp.get)
    assert 2.5 <= dip <= 3.0, amp           # at or just beyond 2.54 s
    assert amp[dip] < 0.6 * amp[2.0] and amp[dip] < 0.8 * amp[4.0], amp
