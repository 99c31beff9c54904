"""analogsim compare: the same problem under several scalings, on the machine as it really was;
the amplitude curve of tools/scaling_study.py (error floor at 24-76 V peaks, growing below,
limiting above)."""
from pathlib import Path

import numpy as np
import pytest

from analogsim.realism import load_profile
from analogsim.scaling import ScalingError, load_problem
from analogsim.scaling.compare import compare, parse_spec, plot, rows_csv

ROOT = Path(__file__).resolve().parents[2]
FORCED = ROOT / "patches" / "problems" / "forced_spring_mass.yaml"


def test_scaling_specs():
    s = parse_spec("0.5")
    assert (s.method, s.amplitude, s.beta) == ("bounds", 0.5, None)
    s = parse_spec("method=prerun,amp=2,beta=10")
    assert (s.method, s.amplitude, s.beta) == ("prerun", 2.0, 10.0)
    assert parse_spec("optimise").method == "optimise"
    for bad in ("amp=-1", "speed=2", "fast", "beta=x"):
        with pytest.raises(ScalingError):
            parse_spec(bad)


@pytest.fixture(scope="module")
def amplitude_rows():
    problem = load_problem(FORCED)
    specs = [parse_spec(a) for a in ("0.01", "0.316", "1", "2")]
    return problem, compare(problem, specs, load_profile("pace-231r"), seeds=[1965])


def test_amplitude_curve_floor_growing_below_limiting_above(amplitude_rows):
    _, rows = amplitude_rows
    err = {r.spec.text: r.assessment["errors"]["x"]["pct_peak"] for r in rows}
    peak = {r.spec.text: r.assessment["expected_peak_v"] for r in rows}
    assert 23 < peak["0.316"] < 25 and 75 < peak["1"] < 77
    # the floor near 0.02 % of the peak at 24-76 V
    assert err["0.316"] < 0.06 and err["1"] < 0.06
    # small signals lose precision to offsets, drift and the dials
    assert err["0.01"] > 10 * max(err["0.316"], err["1"])
    # above the reference the amplifiers limit
    over = [r for r in rows if r.spec.text == "2"][0]
    assert over.assessment["overloads"] and err["2"] > 10.0
    assert all(not r.assessment["overloads"] for r in rows if r.spec.text != "2")


def test_ideal_machine_time_scalings_agree(tmp_path):
    problem = load_problem(ROOT / "patches" / "problems" / "vanderpol.yaml")
    problem.t_end = 10.0
    rows = compare(problem, [parse_spec(s) for s in ("1", "beta=2", "beta=20")])
    assert [r.beta for r in rows] == [5.0, 2.0, 20.0]
    assert rows[1].switch == 10                     # weights above 10 at beta 2
    for r in rows:
        assert r.worst() < 1e-3
    text = rows_csv(rows, problem)
    assert text.splitlines()[0].startswith("scaling,method,amplitude,beta")
    plot(rows, problem, tmp_path / "c.png")
    assert (tmp_path / "c.png").stat().st_size > 0
