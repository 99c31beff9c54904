"""The fast subset: ``python -m pytest -m "not slow"`` leaves out the tests marked slow (the
marker is registered in pyproject.toml, so a misspelt marker fails under --strict-markers)."""
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


def collect(*args):
    r = subprocess.run([sys.executable, "-m", "pytest", "--collect-only", "-q",
                        "--strict-markers", "-p", "no:cacheprovider", *args, "tests"],
                       cwd=ROOT, capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stdout[-2000:] + r.stderr[-2000:]
    return [ln for ln in r.stdout.splitlines() if "::" in ln]


@pytest.mark.slow
def test_slow_marker_registered_and_the_whole_mooring_runs_left_out():
    fast = collect("-m", "not slow")
    slow = collect("-m", "slow")
    assert fast and slow and not set(fast) & set(slow)
    for heavy in ("tests/realism/test_flagship.py", "tests/mooring/test_phase1_batch.py",
                  "tests/mooring/test_static_study.py", "tests/test_notebook.py::test_example"):
        assert not [t for t in fast if t.startswith(heavy)], heavy
        assert [t for t in slow if t.startswith(heavy)], heavy
