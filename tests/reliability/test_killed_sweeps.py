"""Class 2 of issue 12: a killed parallel sweep left its workers alive.

The workers held ``.sweep.lock`` (an inherited flock) and ``results.csv``, and went on running
cases; the resume was refused. Now every worker dies with its parent (prctl PR_SET_PDEATHSIG
and a watch of the parent), the lock is a POSIX record lock that the workers never hold and
the kernel drops with its owner, and the resume finishes the study."""
import csv
import os
import signal
import time

import pytest

from .cli import EX, analogsim, start


def _study(tmp_path, n=16, duration=300.0):
    study = tmp_path / "slow.yaml"
    values = ", ".join(f"{0.5 + 0.05 * i:.2f}" for i in range(n))
    study.write_text(f"analogsim_study: 1\npatch: {EX / 'oscillator.yaml'}\n"
                     f"vary:\n  omega: [{values}]\noutputs: [I02]\nduration: {duration}\n")
    return study


def _group(pgid):
    """Live processes (not zombies) of a process group."""
    alive = []
    for pid in os.listdir("/proc"):
        if not pid.isdigit():
            continue
        try:
            with open(f"/proc/{pid}/stat") as fh:
                fields = fh.read().rsplit(")", 1)[1].split()
        except OSError:
            continue
        if int(fields[2]) == pgid and fields[0] != "Z":
            alive.append(int(pid))
    return alive


def _rows(path):
    with open(path, newline="") as fh:
        return list(csv.DictReader(fh))


def _kill_mid_sweep(tmp_path, *extra):
    study = _study(tmp_path)
    out = tmp_path / "out"
    proc = start("sweep", study, "--out", out, *extra)
    pgid = proc.pid  # the sweep leads its own process group (setsid)
    deadline = time.monotonic() + 240
    while time.monotonic() < deadline:
        if (out / "results.csv").exists() and len(_rows(out / "results.csv")) >= 1 \
                and len(_group(pgid)) >= 3:
            break
        time.sleep(0.2)
    else:
        proc.kill()
        pytest.fail("the sweep did not start its workers")
    assert len(_group(pgid)) >= 3  # the sweep and at least two workers
    os.kill(proc.pid, signal.SIGKILL)  # the sweep only, not its group
    proc.wait(30)
    t0 = time.monotonic()
    while _group(pgid) and time.monotonic() - t0 < 10:
        time.sleep(0.1)
    assert _group(pgid) == [], "workers outlived the killed sweep"
    return study, out


def test_process_pool_workers_die_with_a_killed_sweep_and_it_resumes(tmp_path):
    study, out = _kill_mid_sweep(tmp_path, "--jobs", "2")
    done = len(_rows(out / "results.csv"))
    assert 1 <= done < 16
    r = analogsim("sweep", study, "--out", out, "--jobs", "2", timeout=400)
    assert r.returncode == 0, r.stderr
    rows = _rows(out / "results.csv")
    assert len(rows) == 16 and len({row["case"] for row in rows}) == 16
    assert f"{done} from an earlier run" in r.stdout


def test_dask_workers_die_with_a_killed_sweep(tmp_path):
    pytest.importorskip("distributed")
    study, out = _kill_mid_sweep(tmp_path, "--dask", "local", "--jobs", "2")
    r = analogsim("sweep", study, "--out", out, "--jobs", "2", timeout=400)
    assert r.returncode == 0, r.stderr
    assert len(_rows(out / "results.csv")) == 16


def test_the_lock_of_a_live_sweep_refuses_a_second_one_and_names_its_owner(tmp_path):
    study = _study(tmp_path, n=4, duration=800.0)
    out = tmp_path / "out"
    proc = start("sweep", study, "--out", out)
    try:
        t0 = time.monotonic()
        while not (out / ".sweep.lock").exists() or not (out / ".sweep.lock").read_text():
            assert time.monotonic() - t0 < 60
            time.sleep(0.1)
        r = analogsim("sweep", study, "--out", out)
        r.one_line_error(2, "another sweep", f"pid {proc.pid}")
    finally:
        proc.kill()
        proc.wait(30)
    # its owner is dead: the lock file left behind is stale and taken over
    assert (out / ".sweep.lock").exists()
    r = analogsim("sweep", _study(tmp_path, n=4, duration=800.0), "--out", out, timeout=400)
    assert r.returncode == 0, r.stderr
