"""The methods: bounds, prerun, optimise; the time scale from the rates; the sheet."""
from pathlib import Path

import pytest

from analogsim.scaling import load_problem, scale_problem

PROBLEMS = Path(__file__).resolve().parents[2] / "patches" / "problems"


def test_bounds_take_the_estimates_prerun_the_digital_peaks():
    p = load_problem(PROBLEMS / "spring_mass.yaml")
    b = scale_problem(p, "bounds")
    assert b.scales.var == {"x": 100, "v": 100} and b.maxima == {"x": 1.0, "v": 1.0}
    r = scale_problem(p, "prerun")
    assert r.maxima["x"] == pytest.approx(0.5) and r.maxima["v"] == pytest.approx(0.7561, abs=1e-4)
    # 100/(1.1*0.5) = 182 -> 100 and 100/(1.1*0.756) = 120 -> 100 on the 1-2-5 series
    assert r.scales.var == {"x": 100, "v": 100}


def test_optimise_raises_the_smallest_share_of_the_reference():
    p = load_problem(PROBLEMS / "predator_prey.yaml")
    series = scale_problem(p, "prerun")
    opt = scale_problem(p, "optimise")
    share = {s: min(x.expected[x.circuit.var_signal[n].source] for n in p.variables)
             for s, x in (("prerun", series), ("optimise", opt))}
    assert share["optimise"] > share["prerun"]
    assert 80.0 < share["optimise"] <= 100.0 / 1.1 + 1e-6
    for c in opt.circuit.coefficients:          # every weight set as pot x gain
        assert c["gain"] in (1, 10) and (c["setting"] is None or 1e-4 <= c["setting"] <= 1)


def test_amplitude_factor_and_time_scale():
    p = load_problem(PROBLEMS / "lag.yaml")
    half = scale_problem(p, amplitude=0.5)
    assert half.scales.var["y"] == 50
    assert scale_problem(p).time_scale.beta == 1.0
    # Lorenz: weight 28 S_y/S_x and servo products: slower than real time
    lz = scale_problem(load_problem(PROBLEMS / "lorenz.yaml"))
    assert lz.time_scale.beta > 1
    assert max(c["weight"] for c in lz.circuit.coefficients) <= 10


def test_the_sheet_lists_scales_coefficients_and_expected_peaks():
    s = scale_problem(load_problem(PROBLEMS / "vanderpol.yaml"))
    sheet = s.sheet
    assert sheet["beta"] == 5.0 and sheet["variables"]["x"]["scale_v_per_unit"] == 20
    terms = {c["term"]: c for c in sheet["coefficients"]}
    assert terms["v': -1*v*x**2"]["gain"] == 10 and terms["v': -1*v*x**2"]["setting"] == 0.5
    assert sheet["expected_peaks_v"]["Q01"] == pytest.approx(16.14, abs=0.01)


TABULATED = """problem: 1
parameters: {c: 0.8, k: 4.0}
variables:
  x: {initial: 0, max: 1.0, unit: m}
  v: {initial: 0, max: 1.0, unit: m/s}
functions:
  F: {x: [0, 1, 2, 4, 10], y: [0, 2, 2, -1, 0]}
  G: {x: [-1, 0, 1], y: [-0.5, 0, 0.5]}
equations:
  - x' = v
  - v' = -c*v - k*x + F(t) - G(x)
time: {end: 10, unit: s}
"""


def test_tabulated_functions_of_time_and_of_a_variable():
    from analogsim.scaling import load_problem_text
    from analogsim.scaling.compare import assess, run_scaled
    s = scale_problem(load_problem_text(TABULATED, file="tab.yaml"))
    kinds = [c["type"] for c in s.document()["components"].values()]
    assert kinds.count("function_generator") == 2 and "ramp" in kinds
    a = assess(s, run_scaled(s))
    assert a["overloads"] == []
    assert max(e["pct_full_scale"] for e in a["errors"].values()) < 1e-5
