"""The problem files of patches/problems/, scaled by `analogsim scale` into patches/scaled/:
each runs within 0.1 % of full scale of its analytic or directly integrated (scipy) answer,
with every variable's amplifier peaking at 20-100 % of the reference and no overload."""
import importlib.util
from pathlib import Path

import numpy as np
import pytest

import analogsim
from analogsim.scaling import load_problem
from analogsim.scaling.compare import assess

ROOT = Path(__file__).resolve().parents[2]
TOOL = ROOT / "tools" / "make_scaled_patches.py"
spec = importlib.util.spec_from_file_location("make_scaled_patches", TOOL)
tool = importlib.util.module_from_spec(spec)
spec.loader.exec_module(tool)
SCALED = ROOT / "patches" / "scaled"

#: problem seconds compared: a chaotic problem only before rounding differences grow
HORIZON = {"lorenz": 3.0}


class Run:
    """A committed scaled patch run on the ideal machine, read back in problem units."""

    def __init__(self, name):
        problem_file, extra = tool.CASES[name]
        self.problem = load_problem(tool.PROBLEMS / problem_file)
        self.patch = analogsim.load(SCALED / f"{name}.yaml")
        self.result = analogsim.run(self.patch)
        sheet = analogsim.patch.read_yaml((SCALED / f"{name}.scaling.yaml").read_bytes())
        self.sheet = sheet
        r = self.result
        op = np.r_[True, np.diff(r.t) > 0]
        self.t = r.t_problem[op]
        keep = self.t <= HORIZON.get(name, np.inf) + 1e-9
        self.t = self.t[keep]
        self.got, self.fs = {}, {}
        for n, row in sheet["variables"].items():
            S = row["scale_v_per_unit"]
            self.got[n] = r.signal(row["amplifier"])[op][keep] / S
            self.fs[n] = 100.0 / S       # full scale in problem units
        self.ideal = self.problem.solve(self.t)

    def worst_pct_full_scale(self):
        return max(100 * np.max(np.abs(self.got[n] - self.ideal[n])) / self.fs[n]
                   for n in self.got)


@pytest.fixture(scope="module", params=list(tool.CASES))
def run(request):
    return request.param, Run(request.param)


def test_runs_within_a_tenth_of_a_percent_of_full_scale(run):
    name, r = run
    assert r.worst_pct_full_scale() < 0.1, name


def test_peaks_twenty_to_hundred_percent_and_no_overload(run):
    name, r = run
    assert r.result.overloads == []
    peaks = r.result.peak_percent()
    for n, row in r.sheet["variables"].items():
        pct = peaks[f"{row['amplifier']}.out"]
        assert 20.0 <= pct <= 100.0 + 1e-9, (name, n, pct)
        # the sheet's expected peak is the run's
        assert row["expected_peak_v"] == pytest.approx(pct, abs=0.05)


def test_patches_fit_the_machine_and_record_in_problem_units(run):
    name, r = run
    analogsim.patch.check_machine(r.patch)
    for n, row in r.sheet["variables"].items():
        assert row["recovery"] == f"{n} = {row['amplifier']} / {row['scale_v_per_unit']:g}"


def test_spring_mass_is_the_analytic_answer():
    r = Run("spring_mass")
    c, k, x0 = 0.8, 4.0, 0.5
    w0 = np.sqrt(k)
    z = c / (2 * w0)
    wd = w0 * np.sqrt(1 - z * z)
    t = r.t
    x = x0 * np.exp(-z * w0 * t) * (np.cos(wd * t) + z / np.sqrt(1 - z * z) * np.sin(wd * t))
    assert np.max(np.abs(r.got["x"] - x)) < 1e-7


def test_lag_the_same_at_two_time_scales():
    slow, fast = Run("lag"), Run("lag_fast")
    assert fast.patch.beta == 0.1   # weights 5: gain 10 x pot 0.5 at switch x1
    for r in (slow, fast):
        assert np.max(np.abs(r.got["y"] - (1 - np.exp(-r.t / 2.0)))) < 1e-6
    assert fast.result.t[-1] == pytest.approx(slow.result.t[-1] / 10)


def test_committed_scaled_patches_are_what_analogsim_scale_writes(tmp_path):
    for name in tool.CASES:
        fresh = tool.generate(name, tmp_path).read_text()
        assert (SCALED / f"{name}.yaml").read_text() == fresh, name
