"""Class 10 of issue 12: ``--dask local --jobs N`` started N workers whatever the number of
cases, and ``--jobs 10000`` was reported as "10000 processes". Now a local cluster starts no
more workers than there are cases, and ``--jobs`` is capped (four per core, one per chunk of
cases) and reported as what ran."""
import pytest

from .cli import analogsim
from .test_killed_sweeps import _study


def test_dask_local_starts_no_more_workers_than_cases(tmp_path):
    pytest.importorskip("distributed")
    study = _study(tmp_path, n=2, duration=1.0)
    r = analogsim("sweep", study, "--out", tmp_path / "o", "--dask", "local", "--jobs", "6",
                  timeout=300)
    assert r.returncode == 0, r.stderr
    assert "2 workers" in r.stdout


def test_jobs_are_capped_and_reported_as_run(tmp_path):
    study = _study(tmp_path, n=3, duration=1.0)
    r = analogsim("sweep", study, "--out", tmp_path / "o", "--jobs", "10000", timeout=300)
    assert r.returncode == 0, r.stderr
    assert "10000 processes" not in r.stdout
    assert "(--jobs 10000:" in r.stdout
