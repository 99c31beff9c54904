"""tools/scaling_study.py: the generated patches are right, and the tool writes its outputs."""
import csv
import importlib.util
import math
from pathlib import Path

import numpy as np
import pytest

from analogsim.realism import load_profile

TOOL = Path(__file__).resolve().parents[2] / "tools" / "scaling_study.py"
spec = importlib.util.spec_from_file_location("scaling_study", TOOL)
study = importlib.util.module_from_spec(spec)
spec.loader.exec_module(study)


def test_amplitude_patch_on_the_ideal_machine_is_the_analytic_answer():
    ideal = load_profile("ideal")
    case = study.amplitude_case(0.5, ideal, 0, 5.0)
    assert case["err_pct"] < 1e-5
    assert case["overloads"] == ""
    assert study.FORCED_PEAK == pytest.approx(0.5 * (1 + math.exp(-0.2 * math.pi / math.sqrt(0.96))))
    over = study.amplitude_case(2.0, ideal, 0, 5.0)
    assert over["overloads"] and over["err_pct"] > 1.0


@pytest.mark.parametrize("beta, k, gain, pot", [(0.02, 10, 10, 0.5), (0.1, 10, 1, 1.0),
                                                (1.0, 1, 1, 1.0), (0.5, 1, 10, 0.2),
                                                (50.0, 1, 1, 0.02)])
def test_time_scaled_patch_settings(beta, k, gain, pot):
    text, info = study.timescale_patch(beta)
    assert (info["time_scale"], info["gain"]) == (k, gain)
    assert info["pot"] == pytest.approx(pot)
    assert info["duration"] == pytest.approx(2 * math.pi * beta)


@pytest.fixture
def coarse_steps():
    saved = dict(study.STEPS)
    study.STEPS["per_period"] = 1000
    yield
    study.STEPS.update(saved)


def test_time_scaled_patch_on_the_ideal_machine(coarse_steps):
    case = study.timescale_case(0.2, load_profile("ideal"), 0)
    assert case["err_x_pct"] < 1e-6 and case["err_z_pct"] < 1e-5 and case["err_r_pct"] < 1e-6


@pytest.mark.slow
def test_tool_writes_tables_figures_and_summary(tmp_path, coarse_steps):
    rc = study.main(["--out", str(tmp_path), "--scales", "0.01,0.5", "--duration", "2",
                     "--betas", "0.1", "--steps-per-period", "600"])
    assert rc == 0
    for name in ("amplitude_scaling.csv", "amplitude_scaling.png", "time_scaling.csv",
                 "time_scaling.png", "summary.txt"):
        assert (tmp_path / name).stat().st_size > 0
    rows = list(csv.DictReader(open(tmp_path / "amplitude_scaling.csv")))
    assert [float(r["scale"]) for r in rows] == [0.01, 0.5]
    # small signals lose precision to offsets, drift and dials
    assert float(rows[0]["err_real_pct"]) > 10 * float(rows[1]["err_real_pct"])
    ts = list(csv.DictReader(open(tmp_path / "time_scaling.csv")))
    assert float(ts[0]["err_z_real_pct"]) > 10.0  # servo lag at beta = 0.1
    assert np.isfinite(float(ts[0]["err_r_real_pct"]))
