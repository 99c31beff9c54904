"""The report's nine-variable multiplicity study (patches/studies/multiplicity.yaml): expansion
and ids, the rope/current/wind/meter levels against the fitted constants, a Table 9 combination
against the printed rest state and the direct model, one-line errors, a small resumable sweep.
Physics checks only (no timings)."""
import csv
import math
from pathlib import Path

import numpy as np
import pytest

from analogsim import sweep
from analogsim.mooring import dynamics as dyn
from analogsim.mooring import multiplicity as mu
from analogsim.mooring import rest_state, statics
from analogsim.sweep import StudyError

STUDY = Path(__file__).resolve().parents[2] / "patches" / "studies" / "multiplicity.yaml"


@pytest.fixture(scope="module")
def study():
    return sweep.load_study(STUDY)


def test_study_expands_to_3_to_the_9(study):
    assert study.mooring == "multiplicity"
    assert study.count == 19683 == 3 ** 9
    assert list(study.vary) == ["diameter_in", "material", "current", "wind_kn", "depth_ft",
                                "t1_fraction", "meters", "period_s", "height_ft"]
    assert all(len(v) == 3 for v in study.vary.values())
    cases = study.cases()
    assert len(cases) == 19683 and len({sweep.case_id(c) for c in cases}) == 19683
    # ids are a hash of the values: stable across versions and independent of the order
    assert sweep.case_id(cases[0]) == "828f92c64634"
    assert sweep.case_id(cases[-1]) == "6e7cff03e7eb"
    assert sweep.case_id(dict(reversed(list(cases[0].items())))) == sweep.case_id(cases[0])
    # the nine waves of one rest state are consecutive and go to a worker as one chunk
    cf = study.case_function()
    assert cf.chunk_size == 9 and cf.heights == (5.0, 15.0, 50.0)
    assert {mu.static_key(mu.case_values(c)) for c in cases[:9]} == \
        {mu.static_key(mu.case_values(cases[0]))}
    # the sample is deterministic
    assert sweep.sample_cases(cases, 40) == sweep.sample_cases(cases, 40)
    assert len(sweep.sample_cases(cases, 40)) == 40


def test_levels_against_the_fitted_constants():
    c = statics.load_constants()
    # rope: d^2 from the fitted 1/2-in weights and the stated strengths
    r1, r2 = mu.rope("nylon", 0.5, c), mu.rope("nylon", 2.0, c)
    assert r2.wet_lb_ft == pytest.approx(16 * r1.wet_lb_ft)
    assert r2.strength_lb == pytest.approx(16 * 7200.0)
    assert mu.rope("glass", 0.5, c).strength_lb == 32300.0
    assert mu.rope("glass", 0.5, c).ea_lb == mu.GLASS_EA_LB          # the estimate
    steel = mu.rope("steel", 0.5, c)
    assert steel.ea_lb == pytest.approx(1.53e6, rel=0.01)             # report: c = 10,350 ft/s
    # wind: strong current at 20/50/100 kn is profile 3/4/5's fitted buoy drag; weak at 20 is 2
    for wind, profile in ((20, 3), (50, 4), (100, 5)):
        v = mu.case_values({"wind_kn": wind})
        coef, _, _ = mu.static_coefficients(v, c)
        ref = statics.buoy_drag(statics.Case("STEEL", 0.5, profile, 18000, 10000), c)
        assert coef.d_b == pytest.approx(ref)
    coef, _, _ = mu.static_coefficients(mu.case_values({"current": "weak"}), c)
    assert coef.d_b == pytest.approx(
        statics.buoy_drag(statics.Case("STEEL", 0.5, 2, 18000, 10000), c))
    # Case A's coefficients are the Phase I coefficients of page 6
    coef, _, _ = mu.static_coefficients(mu.case_values({}), c)
    ref = statics.coefficients(statics.Case("STEEL", 0.5, 3, 18000, 10000), c)
    for k in ("x", "w", "w_obj", "U", "L"):
        np.testing.assert_allclose(getattr(coef, k), getattr(ref, k), rtol=1e-12)
    # meters: none removes their weight and drag, upper keeps nodes 1-5
    bare, _, _ = mu.static_coefficients(mu.case_values({"meters": "none"}), c)
    upper, _, _ = mu.static_coefficients(mu.case_values({"meters": "upper"}), c)
    assert not bare.w_obj.any() and np.all(bare.U <= coef.U) and np.all(bare.L <= coef.L)
    assert list(np.flatnonzero(upper.w_obj)) == [1, 2, 3, 4, 5]


def test_case_A_combination_is_below_tangency():
    """Case A's own values (T1 = 10,000 lb, half the strength) have no equilibrium with the
    fitted constants: page 6 sits at its tangency (10,122 lb; the page prints 10,129 lb)."""
    with pytest.raises(mu.MultiplicityError, match="T1 = 10000 lb: no equilibrium at node 9"):
        mu.case_model(mu.case_values({}))


def test_case_G_combination_matches_the_printed_rest_state():
    """Case G (nylon 1/2 in, 18,000 ft, T1 3,600 lb = half the strength, profile 3, a meter per
    node) from the nine values, against page 23: offsets within 2 % of the largest, tensions
    within 1 % of T1, angles within 1.5 deg; the CaseModel's masses and drags within 1 %."""
    v = mu.case_values({"material": "nylon"})
    cm, sol, _ = mu.case_model(v)
    ref = rest_state.rest_state("G")
    rs = cm.rest
    assert rs.segments == ref.segments == 10
    np.testing.assert_allclose(rs.x, ref.x)
    assert np.max(np.abs(rs.y - ref.y)) < 0.02 * ref.y.max()
    assert np.max(np.abs(rs.T[1:] - ref.T[1:])) < 0.01 * ref.t1_lb
    assert np.max(np.abs(np.degrees(rs.theta[1:] - ref.theta[1:]))) < 1.5
    assert rs.length[0] == pytest.approx(ref.length[0], rel=0.01)
    cg = dyn.build_case_model("G", node1_higher_order=False)
    np.testing.assert_allclose(cm.m, cg.m, rtol=0.01)
    np.testing.assert_allclose(cm.kN, cg.kN, rtol=0.01)
    assert cm.kappa[1] == pytest.approx(cg.kappa[1], rel=0.01)


@pytest.mark.slow
def test_machine_case_near_the_direct_model():
    """Page 38's combination (steel, 6,000 ft, T1 10,000 lb, profile 3) at 15 ft / 8 s on the
    machine: node-1 major axis within 1 % of the direct model of the same CaseModel and within
    3 % of the direct model built from the printed page; top tension amplitude within 10 %."""
    v = mu.case_values({"depth_ft": 6000})
    row = mu.run_case(v, heights=(15,))
    assert row["converged"] and row["overloads"] == 0
    cm, _, _ = mu.case_model(v)
    own = dyn.run_periodic(cm.with_excitation(height=15.0, period=8.0, ramp_periods=0.0))
    own_major = dyn.motions_table(own)[0]["major_axis_ft"]
    assert row["node1_major_ft"] == pytest.approx(own_major, rel=0.01)
    page = dyn.build_case_model(38, segments=10, node1_higher_order=False)
    drun = dyn.run_periodic(page.with_excitation(height=15.0, period=8.0, ramp_periods=0.0))
    assert row["node1_major_ft"] == pytest.approx(dyn.motions_table(drun)[0]["major_axis_ft"],
                                                  rel=0.03)
    top = dyn.tension_table(drun)[0]
    assert row["top_amplitude_lb"] == pytest.approx(top["amplitude_lb"], rel=0.10)
    assert row["t1_lb"] == 10000.0 and row["top_mean_lb"] == pytest.approx(10000, rel=0.02)


@pytest.mark.parametrize("body, where, words", [
    ("vary: {material: [steel, wood]}", "bad.yaml:3: field vary.material[1]",
     "'wood' is not one of steel, nylon, glass"),
    ("vary: {diamter_in: [0.5]}", "bad.yaml:3: field vary.diamter_in",
     "did you mean diameter_in?"),
    ("vary: {depth_ft: [6000, -5]}", "bad.yaml:3: field vary.depth_ft[1]", "outside"),
    ("set: {wind_kn: 30}\nvary: {depth_ft: [6000]}", "bad.yaml:3: field set.wind_kn",
     "not one of 20, 50, 100"),
    ("set: {depth_ft: 6000}\nvary: {depth_ft: [6000]}", "bad.yaml:4: field vary.depth_ft",
     "both varied and fixed"),
    ("patch: x.yaml\nvary: {depth_ft: [6000]}", "bad.yaml:2: field mooring", "not both"),
])
def test_bad_values_give_one_line_errors(tmp_path, body, where, words):
    f = tmp_path / "bad.yaml"
    f.write_text(f"analogsim_study: 1\nmooring: multiplicity\n{body}\n")
    with pytest.raises(StudyError) as err:
        sweep.load_study(f)
    text = err.value.one_line()
    assert "\n" not in text and where in text and words in text


@pytest.mark.slow
def test_small_sweep_resumes(tmp_path):
    """Three cases: two whose rope cannot hold the buoy drag (failed rows, one line each) and
    one on the machine; an interrupted results.csv (last row cut) runs only that case again."""
    f = tmp_path / "small.yaml"
    f.write_text("analogsim_study: 1\nmooring: multiplicity\n"
                 "set: {depth_ft: 6000, period_s: 8, height_ft: 5}\n"
                 "vary:\n  t1_fraction: [0.5, 0.01, 0.02]\n")
    out = tmp_path / "out"
    rep = sweep.run_study(f, out, progress=False)
    assert rep.cases == 3 and rep.ran == 3 and rep.failed == 2
    rows = list(csv.DictReader(open(out / "results.csv")))
    assert [r["error"] for r in rows[1:]] == [
        f"static: T1 = {t} lb: buoy drag exceeds T1: no equilibrium at the buoy"
        for t in (200, 400)]
    assert rows[0]["error"] == "" and rows[0]["converged"] == "true"
    assert float(rows[0]["node1_major_ft"]) == pytest.approx(5.0, rel=0.03)
    again = sweep.run_study(f, out, progress=False)
    assert again.resumed == 3 and again.ran == 0
    lines = (out / "results.csv").read_text().splitlines(keepends=True)
    (out / "results.csv").write_text("".join(lines[:-1]) + lines[-1][:10])   # a crash mid-row
    third = sweep.run_study(f, out, progress=False)
    assert third.resumed == 2 and third.ran == 1
    assert [r["case"] for r in sweep.read_results(out)] == [r["case"] for r in rows]
    assert not math.isnan(float(rows[0]["top_amplitude_lb"]))
