"""Class 5 of issue 12: hangs. A step of 1e-300 and ``mooring dynamic --height 1e6`` or
``--period 1e9`` ran without end. Now the smallest step is bounded, the mooring inputs are
range-checked, and a run has a wall-clock budget (``--time-limit``)."""
import pytest

from .cli import EX, analogsim, small_patch


def test_a_step_of_1e_300_is_refused_at_once(tmp_path):
    r = analogsim("run", small_patch(tmp_path, run="run: {duration: 1, step: 1.0e-300}"),
                  timeout=60)
    r.one_line_error(2, "field run.step", "smallest step")
    assert r.seconds < 30


@pytest.mark.parametrize("height, period, option", [("1e6", "16", "--height"),
                                                    ("15", "1e9", "--period")])
def test_mooring_dynamic_out_of_range_wave_is_refused_at_once(height, period, option):
    r = analogsim("mooring", "dynamic", "--case", "A", "--height", height, "--period", period,
                  timeout=60)
    r.one_line_error(2, f"field {option}", "outside what the model holds", "the report covered")
    assert r.seconds < 30


def test_a_long_run_stops_at_its_wall_clock_budget(tmp_path):
    p = tmp_path / "long.yaml"
    p.write_text((EX / "oscillator.yaml").read_text()
                 .replace("duration: 62.832", "duration: 200000")
                 .replace("record_interval: 0.02", "record_interval: 0.5"))
    r = analogsim("run", p, "--time-limit", "3", "--out", tmp_path / "o", timeout=120)
    r.one_line_error(2, "wall-clock budget of 3 s")
    assert r.seconds < 60
    assert not (tmp_path / "o" / "traces.csv").exists()


def test_a_study_stops_at_its_wall_clock_budget_and_resumes(tmp_path):
    study = tmp_path / "s.yaml"
    values = ", ".join(f"{0.5 + 0.05 * i:.2f}" for i in range(12))
    study.write_text(f"analogsim_study: 1\npatch: {EX / 'oscillator.yaml'}\n"
                     f"vary:\n  omega: [{values}]\noutputs: [I02]\nduration: 300\n")
    out = tmp_path / "o"
    r = analogsim("sweep", study, "--out", out, "--time-limit", "2", timeout=300)
    # the progress lines (every 10 %, off a terminal) are not the failure: drop them
    r.stderr = "\n".join(ln for ln in r.stderr.splitlines() if not ln.startswith("s ["))
    r.one_line_error(2, "wall-clock budget of 2 s is spent after", "resume")
    assert r.seconds < 30
    rows = (out / "results.csv").read_text().splitlines()
    assert 1 <= len(rows) < 13  # the header and the cases finished in time
    r = analogsim("sweep", study, "--out", out, timeout=600)
    assert r.returncode == 0, r.stderr
    assert len((out / "results.csv").read_text().splitlines()) == 13
