"""Studies: case expansion, results.csv (one row per case, equal to single runs), resume after
an interruption, --jobs and Dask giving the same rows, one-line errors for bad study files."""
import csv
import dataclasses
import os
import subprocess
import sys
from pathlib import Path

import pytest

import analogsim
from analogsim import sweep
from analogsim.sweep import StudyError

ROOT = Path(__file__).resolve().parents[1]
OSC = ROOT / "patches" / "examples" / "oscillator.yaml"


# -- a cheap case function that logs its calls (module level: picklable) -----------------------
class Logged:
    fieldnames = ["product", "total"]

    def __init__(self, log, fail_on=None):
        self.log = str(log)
        self.fail_on = fail_on

    def __call__(self, params):
        with open(self.log, "a", encoding="utf-8") as fh:
            fh.write(sweep.case_id(params) + "\n")
        if self.fail_on is not None and params["a"] == self.fail_on:
            raise ValueError(f"a = {params['a']} is refused")
        return {"product": params["a"] * params["b"], "total": params["a"] + params["b"]}


def calls(log):
    return Path(log).read_text().split() if Path(log).exists() else []


def csv_rows(out):
    with open(Path(out) / "results.csv", newline="", encoding="utf-8") as fh:
        return list(csv.DictReader(fh))


def write_study(tmp_path, body, name="study.yaml"):
    f = tmp_path / name
    f.write_text(f"analogsim_study: 1\npatch: {OSC}\n" + body)
    return f


# -- expansion ---------------------------------------------------------------------------------
def test_factorial_and_zip_expansion():
    vary = {"a": [1, 2], "b": [10, 20, 30]}
    fact = sweep.expand(vary, "factorial")
    assert fact == [{"a": 1, "b": 10}, {"a": 1, "b": 20}, {"a": 1, "b": 30},
                    {"a": 2, "b": 10}, {"a": 2, "b": 20}, {"a": 2, "b": 30}]
    assert sweep.expand({"a": [1, 2], "b": [10, 20]}, "zip") == [{"a": 1, "b": 10},
                                                                 {"a": 2, "b": 20}]
    with pytest.raises(StudyError, match="one length"):
        sweep.expand(vary, "zip")


def test_case_ids_are_stable_and_order_free():
    assert sweep.case_id({"a": 1, "b": 2}) == sweep.case_id({"b": 2.0, "a": 1.0})
    assert sweep.case_id({"a": 1, "b": 2}) != sweep.case_id({"a": 2, "b": 1})
    assert len({sweep.case_id(c) for c in sweep.expand({"a": range(30), "b": range(30)})}) \
        == 900


def test_load_study_values(tmp_path):
    f = write_study(tmp_path, "vary:\n  omega: {range: [0.2, 1.0, 5]}\n"
                              "  P03.setting: {logspace: [-2, 0, 3]}\n  x0: [0.5]\n"
                              "outputs: [I02]\nduration: 1.5\n")
    st = sweep.load_study(f)
    assert st.vary["omega"] == [0.2, 0.4, 0.6, 0.8, 1.0]
    assert st.vary["P03.setting"] == pytest.approx([0.01, 0.1, 1.0])
    assert st.count == 15 and len(st.cases()) == 15
    second = st.cases()[1]  # factorial: the last name varies fastest
    assert second["omega"] == 0.2 and second["P03.setting"] == pytest.approx(0.1)
    assert st.duration == 1.5 and st.outputs == ["I02"]
    # default outputs: the patch's printout signals
    st = sweep.load_study(write_study(tmp_path, "vary: {omega: [1, 2]}\n", "d.yaml"))
    assert st.outputs == ["I01", "I02"] and st.design == "factorial"


# -- results equal single runs -----------------------------------------------------------------
def single_run(omega, setting, duration):
    patch = analogsim.load(OSC, set={"omega": omega})
    patch.components["P03"].set_param("setting", setting)
    patch.run = dataclasses.replace(patch.run, duration=duration)
    return analogsim.run(patch)


def test_rows_match_single_runs(tmp_path):
    f = write_study(tmp_path, "vary:\n  omega: [1.0, 2.0]\n  P03.setting: [0.3, 0.6]\n"
                              "design: zip\noutputs: [I02, I01.out]\nduration: 1.0\n")
    report = sweep.run_study(f, tmp_path / "out", progress=False)
    rows = csv_rows(tmp_path / "out")
    assert len(rows) == 2 and report.cases == 2 and report.failed == 0
    assert [r["index"] for r in rows] == ["0", "1"]
    for row, (omega, setting) in zip(rows, [(1.0, 0.3), (2.0, 0.6)]):
        res = single_run(omega, setting, 1.0)
        assert float(row["omega"]) == omega and float(row["P03.setting"]) == setting
        assert row["case"] == sweep.case_id({"omega": omega, "P03.setting": setting})
        assert float(row["I02.final"]) == pytest.approx(res.final("I02"), rel=1e-9, abs=1e-9)
        assert float(row["I02.peak"]) == pytest.approx(res.peaks["I02.out"], rel=1e-9)
        assert float(row["I01.out.final"]) == pytest.approx(res.final("I01"), rel=1e-9,
                                                            abs=1e-9)
        assert float(row["I02.peak"]) == pytest.approx(100 * setting, rel=1e-4)
        assert row["overloads"] == "0" and row["I02.overloads"] == "0" and row["error"] == ""
    assert (tmp_path / "out" / "study.yaml").read_bytes() == f.read_bytes()
    import json
    manifest = json.loads((tmp_path / "out" / "manifest.json").read_text())
    assert manifest["complete"] and manifest["cases"] == 2 and manifest["done"] == 2


# -- resume ------------------------------------------------------------------------------------
def test_resume_after_interruption_skips_finished_cases(tmp_path):
    cases = sweep.expand({"a": [1, 2, 3, 4], "b": [5, 6, 7]})
    out, log = tmp_path / "out", tmp_path / "calls.log"
    sweep.run_cases(cases, Logged(log), out, progress=False)
    assert len(calls(log)) == 12
    res = out / "results.csv"
    data = res.read_bytes()
    cut = len(data) * 3 // 5
    if data[cut - 1:cut] == b"\n":
        cut += 3  # keep a half-written last line
    res.write_bytes(data[:cut])
    kept = {r["case"] for r in csv_rows(out)[:-1]}  # the partial last line is not a case
    assert 0 < len(kept) < 12
    os.remove(log)
    report = sweep.run_cases(cases, Logged(log), out, progress=False)
    again = calls(log)
    assert len(again) == 12 - len(kept) and not set(again) & kept
    assert report.resumed == len(kept) and report.ran == 12 - len(kept)
    rows = csv_rows(out)
    assert sorted(r["case"] for r in rows) == sorted(sweep.case_id(c) for c in cases)
    assert [int(r["index"]) for r in rows] == list(range(12))
    for r, c in zip(rows, cases):
        assert int(r["product"]) == c["a"] * c["b"] and int(r["total"]) == c["a"] + c["b"]
    # a third run has nothing to do
    os.remove(log)
    report = sweep.run_cases(cases, Logged(log), out, progress=False)
    assert calls(log) == [] and report.resumed == 12


def test_failed_cases_are_rows_and_retry(tmp_path):
    cases = sweep.expand({"a": [1, 2, 3], "b": [1]})
    out, log = tmp_path / "out", tmp_path / "calls.log"
    report = sweep.run_cases(cases, Logged(log, fail_on=2), out, progress=False)
    assert report.failed == 1
    bad = [r for r in csv_rows(out) if r["error"]]
    assert len(bad) == 1 and "ValueError: a = 2 is refused" in bad[0]["error"]
    assert bad[0]["product"] == ""
    os.remove(log)
    sweep.run_cases(cases, Logged(log), out, progress=False)
    assert calls(log) == []  # failures are results too
    report = sweep.run_cases(cases, Logged(log), out, progress=False, retry_failed=True)
    assert calls(log) == [sweep.case_id(cases[1])] and report.failed == 0
    assert len(csv_rows(out)) == 3


def test_folder_of_another_study_is_refused(tmp_path):
    out, log = tmp_path / "out", tmp_path / "calls.log"
    sweep.run_cases(sweep.expand({"a": [1, 2], "b": [1]}), Logged(log), out, progress=False)
    with pytest.raises(StudyError, match="another study"):
        sweep.run_cases(sweep.expand({"a": [1, 3], "b": [1]}), Logged(log), out,
                        progress=False)


def test_fieldnames_found_from_the_first_case(tmp_path):
    report = sweep.run_cases([{"a": 1, "b": 2}, {"a": 3, "b": 4}], square, tmp_path / "o",
                             progress=False)
    assert report.columns == ["case", "index", "a", "b", "sq", "error"]
    assert [r["sq"] for r in sweep.read_results(tmp_path / "o")] == [1, 9]


def square(params):
    return {"sq": params["a"] ** 2}


# -- processes and Dask give the same rows -----------------------------------------------------
@pytest.fixture(scope="module")
def small_study(tmp_path_factory):
    d = tmp_path_factory.mktemp("study")
    f = write_study(d, "vary:\n  omega: [0.5, 2.0]\n  x0: [0.25, 0.75]\noutputs: [I02]\n"
                       "duration: 0.5\n")
    study = sweep.load_study(f)
    ref = sweep.run_study(study, d / "jobs1", progress=False)
    return study, ref.rows


def same_rows(rows, ref):
    assert len(rows) == len(ref)
    for r, q in zip(rows, ref):
        assert set(r) == set(q)
        for k in q:
            if isinstance(q[k], float):
                assert r[k] == pytest.approx(q[k], rel=1e-9, abs=1e-9), k
            else:
                assert r[k] == q[k], k


def test_jobs_2_gives_the_same_rows(small_study, tmp_path):
    study, ref = small_study
    report = sweep.run_study(study, tmp_path / "jobs2", jobs=2, progress=False)
    assert report.backend == "2 processes" and report.ran == 4
    same_rows(sweep.read_results(tmp_path / "jobs2"), ref)


@pytest.mark.slow
def test_dask_local_cluster_gives_the_same_rows(small_study, tmp_path):
    distributed = pytest.importorskip("distributed")
    study, ref = small_study
    with distributed.LocalCluster(processes=False, n_workers=1, threads_per_worker=2,
                                  dashboard_address=None) as cluster, \
            distributed.Client(cluster) as client:
        report = sweep.run_study(study, tmp_path / "dask", dask=client, progress=False)
    assert report.ran == 4 and report.backend.startswith("dask")
    same_rows(sweep.read_results(tmp_path / "dask"), ref)


# -- the command line --------------------------------------------------------------------------
def analogsim_cli(*args, cwd=None):
    return subprocess.run([sys.executable, "-m", "analogsim.cli", *map(str, args)],
                          capture_output=True, text=True, cwd=cwd, timeout=300)


@pytest.mark.slow
def test_cli_sweep_runs_and_resumes(tmp_path):
    f = write_study(tmp_path, "vary: {omega: [1.0, 2.0]}\nduration: 0.3\n")
    out = tmp_path / "out"
    r = analogsim_cli("sweep", f, "--out", out)
    assert r.returncode == 0, r.stderr
    assert "2 cases: 0 from an earlier run, 2 run now" in r.stdout
    assert len(csv_rows(out)) == 2
    r = analogsim_cli("sweep", f, "--out", out, "--jobs", "2")
    assert r.returncode == 0, r.stderr
    assert "2 from an earlier run, 0 run now" in r.stdout


BAD = {
    "not yaml": ("analogsim_study: 1\nvary: [\n", None, "bad YAML"),
    "format": ("analogsim_study: 2\npatch: {osc}\nvary: {{omega: [1]}}\n", "analogsim_study",
               "analogsim_study: 1"),
    "unknown key": ("analogsim_study: 1\npatch: {osc}\nvary: {{omega: [1]}}\nvaryy: 3\n",
                    "varyy", "unknown key"),
    "no parameter": ("analogsim_study: 1\npatch: {osc}\nvary: {{omegaa: [1]}}\n",
                     "vary.omegaa", "did you mean omega"),
    "bad values": ("analogsim_study: 1\npatch: {osc}\nvary:\n  omega: {{range: [1, 2]}}\n",
                   "vary.omega", "range"),
    "zip lengths": ("analogsim_study: 1\npatch: {osc}\ndesign: zip\nvary:\n  omega: [1, 2]\n"
                    "  x0: [0.1]\n", "vary.x0", "zip"),
    "missing patch": ("analogsim_study: 1\npatch: nosuch.yaml\nvary: {{omega: [1]}}\n",
                      "patch", "nosuch.yaml"),
    "bad output": ("analogsim_study: 1\npatch: {osc}\nvary: {{omega: [1]}}\noutputs: [I9]\n",
                   "outputs[0]", "I9"),
    "no setting": ("analogsim_study: 1\npatch: {osc}\nvary: {{P03.gain: [1]}}\n",
                   "vary.P03.gain", "setting"),
    "a patch": ((OSC.read_text().replace("{", "{{").replace("}", "}}")), None,
                "not a study"),
}


@pytest.mark.slow
@pytest.mark.parametrize("case", sorted(BAD))
def test_bad_study_is_one_line_exit_2(tmp_path, case):
    text, fld, words = BAD[case]
    f = tmp_path / "bad.yaml"
    f.write_text(text.format(osc=OSC))
    r = analogsim_cli("sweep", f, "--out", tmp_path / "out")
    assert r.returncode == 2, (r.stdout, r.stderr)
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in r.stderr, r.stderr
    assert lines[0].startswith("analogsim: error: ") and "bad.yaml" in lines[0]
    if fld:
        assert f"field {fld}:" in lines[0], lines[0]
    assert words in lines[0], lines[0]
    assert not (tmp_path / "out").exists()


def test_chunks_go_to_the_engine_batch_runner_when_it_has_one(small_study, tmp_path,
                                                               monkeypatch):
    study, ref = small_study
    batches = []

    def run_batch(patches):  # stands in for the engine's compiled batch path
        batches.append(len(patches))
        return [analogsim.run(p) for p in patches]

    monkeypatch.setattr(sweep, "find_batch_runner", lambda: run_batch)
    report = sweep.run_study(study, tmp_path / "batch", progress=False)
    assert batches == [4] and report.ran == 4
    same_rows(report.rows, ref)


def test_without_dask_the_error_is_one_line(tmp_path, monkeypatch):
    monkeypatch.setitem(sys.modules, "dask", None)  # import dask -> ImportError
    monkeypatch.setitem(sys.modules, "dask.distributed", None)
    with pytest.raises(StudyError) as exc:
        sweep.run_cases([{"a": 1, "b": 2}], Logged(tmp_path / "log"), tmp_path / "o",
                        dask="local", progress=False)
    assert "pip install 'analogsim[dask]'" in exc.value.one_line()
