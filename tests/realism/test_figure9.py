"""tools/figure9.py: TR65-79 Figure 9, the noisy strip chart, qualitatively.

"Even here the true signal may be extracted from the noise by reading the middle of the
densest portion of the trace" (TR65-79 p. 33). On Case C (4 segments, 15 ft / 8 s, the cheap
flagship case), seeded:

* visible: the noisiest record's top-tension noise is at least 2 % rms of the signal amplitude
  (0.4 mm rms on a 20-mm channel whose gain makes the signal fill it; measured 4.3 %), while at
  the profile's own estimate it stays below 0.5 % (measured 0.2 %: too small to see);
* readable: the amplitude read from the midline (a running median over 1/32 of a period) is
  within 2 % of the clean record's amplitude on every channel, and its mean within 1 % of the
  amplitude (measured: within 1 % and 10 lb).
"""
import importlib.util
import sys
from pathlib import Path

import pytest

pytestmark = pytest.mark.slow  # module fixtures run whole mooring cases

TOOL = Path(__file__).resolve().parents[2] / "tools" / "figure9.py"
spec = importlib.util.spec_from_file_location("figure9", TOOL)
fig9 = importlib.util.module_from_spec(spec)
sys.modules["figure9"] = fig9  # its dataclass looks its module up
spec.loader.exec_module(fig9)


@pytest.fixture(scope="module")
def case_c():
    return fig9.figure9("C", 15.0, 8.0, 4, seed=1965, settle=2, show=2, samples=256)


def rows(case_c, record):
    return {r["channel"]: r for r in case_c[2] if r["record"] == record}


@pytest.mark.slow
def test_noise_visible_on_the_noisiest_record_not_at_the_profile_estimate(case_c):
    noisy, prof = rows(case_c, "noisiest"), rows(case_c, "profile")
    assert noisy["top"]["noise_rms_pct_of_amplitude"] >= 2.0
    assert prof["top"]["noise_rms_pct_of_amplitude"] < 0.5
    for pos in noisy:
        assert noisy[pos]["noise_rms_lb"] > prof[pos]["noise_rms_lb"] > 0


def test_signal_readable_through_the_midline(case_c):
    for r in rows(case_c, "noisiest").values():
        assert abs(r["read_vs_clean_amplitude_pct"]) < 2.0, r
        assert abs(r["read_vs_clean_mean_lb"]) < 0.01 * r["signal_amplitude_lb"], r


def test_strip_chart_written(case_c, tmp_path):
    dsg, recs, _ = case_c
    path = tmp_path / "figure9_noisy_stripchart.png"
    fig9.plot(dsg, recs, 256, 1 / 32, path, note="test")
    assert path.stat().st_size > 10000
