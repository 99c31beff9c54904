"""Class 1 of issue 12: output paths that are not regular files.

The atomic write renamed a temporary file over the target, so a device node, a FIFO or a
symlink given as an output became a regular file. Now: a character device and a FIFO with a
reader are written to (and stay what they were), a block device and a FIFO without a reader are
refused in one line, a symlink is followed (the link stays, its target is written), a folder
where a file is wanted is refused. The devices are made with os.mknod in the test's own folder
(numbers of /dev/null and /dev/full, and an unused loop device that is never opened)."""
import os
import stat
import threading

import pytest

from .cli import EX, analogsim, leftovers, small_patch

ROOT_ONLY = pytest.mark.skipif(os.geteuid() != 0, reason="os.mknod of a device needs root")
PATCH = EX / "oscillator.yaml"


def _mknod(path, kind, major, minor):
    try:
        os.mknod(path, kind | 0o666, os.makedev(major, minor))
    except PermissionError:
        pytest.skip("this container may not make device nodes")
    return path


def _kind(path):
    return stat.S_IFMT(os.lstat(path).st_mode)


@ROOT_ONLY
def test_a_null_device_is_written_to_not_replaced(tmp_path):
    dev = _mknod(tmp_path / "null.svg", stat.S_IFCHR, 1, 3)
    r = analogsim("draw", PATCH, "-o", dev)
    assert r.returncode == 0, r.stderr
    assert _kind(dev) == stat.S_IFCHR and os.stat(dev).st_rdev == os.makedev(1, 3)
    assert leftovers(tmp_path) == []


@ROOT_ONLY
def test_a_full_device_gives_one_line_and_stays_a_device(tmp_path):
    dev = _mknod(tmp_path / "full.svg", stat.S_IFCHR, 1, 7)
    r = analogsim("draw", PATCH, "-o", dev)
    r.one_line_error(2, "full.svg", "no space left")
    assert _kind(dev) == stat.S_IFCHR and os.stat(dev).st_rdev == os.makedev(1, 7)


@ROOT_ONLY
def test_a_block_device_is_refused_without_being_opened(tmp_path):
    # a disk given as an output: refused by its kind, never opened, still a device
    dev = _mknod(tmp_path / "disk.png", stat.S_IFBLK, 7, 250)
    r = analogsim("draw", PATCH, "-o", dev)
    r.one_line_error(2, "block device")
    assert _kind(dev) == stat.S_IFBLK and os.stat(dev).st_rdev == os.makedev(7, 250)


def test_a_fifo_with_a_reader_gets_the_file_and_stays_a_fifo(tmp_path):
    fifo = tmp_path / "pipe.svg"
    os.mkfifo(fifo)
    got = []
    reader = threading.Thread(target=lambda: got.append(open(fifo, "rb").read()), daemon=True)
    reader.start()
    r = analogsim("draw", PATCH, "-o", fifo)
    reader.join(30)
    assert r.returncode == 0, r.stderr
    assert got and got[0].lstrip().startswith(b"<?xml")  # the whole drawing came through
    assert _kind(fifo) == stat.S_IFIFO


def test_a_fifo_without_a_reader_is_refused_in_one_line(tmp_path):
    fifo = tmp_path / "pipe.svg"
    os.mkfifo(fifo)
    r = analogsim("draw", PATCH, "-o", fifo, timeout=60)
    r.one_line_error(2, "no reader")
    assert _kind(fifo) == stat.S_IFIFO


def test_a_fifo_inside_out_is_not_replaced(tmp_path):
    out = tmp_path / "o"
    out.mkdir()
    fifo = out / "traces.csv"
    os.mkfifo(fifo)
    got = []
    reader = threading.Thread(target=lambda: got.append(open(fifo, "rb").read()), daemon=True)
    reader.start()
    r = analogsim("run", small_patch(tmp_path), "--out", out)
    reader.join(30)
    assert r.returncode == 0, r.stderr
    assert _kind(fifo) == stat.S_IFIFO
    assert got and got[0].startswith(b"t")  # the traces table, header first
    assert (out / "stripchart.png").is_file() and leftovers(tmp_path) == []


def test_a_symlink_is_followed_never_replaced(tmp_path):
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    target = elsewhere / "drawing.svg"
    target.write_text("old")
    link = tmp_path / "link.svg"
    link.symlink_to(target)
    r = analogsim("draw", PATCH, "-o", link)
    assert r.returncode == 0, r.stderr
    assert link.is_symlink() and os.readlink(link) == str(target)
    assert target.read_bytes().lstrip().startswith(b"<?xml")
    # inside --out: the link in the results folder stays a link, its target gets the table
    out = tmp_path / "o"
    out.mkdir()
    (out / "traces.csv").symlink_to(elsewhere / "traces.csv")
    r = analogsim("run", small_patch(tmp_path), "--out", out)
    assert r.returncode == 0, r.stderr
    assert (out / "traces.csv").is_symlink()
    assert (elsewhere / "traces.csv").read_text().startswith("t")
    assert leftovers(tmp_path) == []


def test_folder_and_file_mistakes_are_one_line(tmp_path):
    (tmp_path / "dir.svg").mkdir()
    r = analogsim("draw", PATCH, "-o", tmp_path / "dir.svg")
    r.one_line_error(2, "is a folder")
    f = tmp_path / "file"
    f.write_text("keep")
    r = analogsim("run", small_patch(tmp_path), "--out", f)
    r.one_line_error(2, "not a folder")
    assert f.read_text() == "keep"
    r = analogsim("run", small_patch(tmp_path), "--out", f / "sub")
    r.one_line_error(2, "is a file, not a folder")
    r = analogsim("draw", PATCH, "-o", f / "x.svg")
    r.one_line_error(2, "is a file, not a folder")
    assert f.read_text() == "keep" and leftovers(tmp_path) == []


@pytest.mark.skipif(os.geteuid() == 0, reason="root writes into any folder")
def test_an_unwritable_folder_is_one_line(tmp_path):
    ro = tmp_path / "ro"
    ro.mkdir()
    ro.chmod(0o555)
    r = analogsim("run", small_patch(tmp_path), "--out", ro / "o")
    r.one_line_error(2, "permission")
    r = analogsim("draw", PATCH, "-o", ro / "x.svg")
    r.one_line_error(2, "permission")


def test_a_full_disk_leaves_no_partial_file_and_no_temporary(tmp_path):
    # RLIMIT_FSIZE: every file the program writes stops at 2 kB, as on a full disk
    out = tmp_path / "o"
    out.mkdir()
    (out / "traces.csv").write_text("the previous run's table\n")
    r = analogsim("run", small_patch(tmp_path), "--out", out, fsize=2048)
    r.one_line_error(2)
    assert (out / "traces.csv").read_text() == "the previous run's table\n"
    assert sorted(p.name for p in out.iterdir()) == ["traces.csv"]
    assert leftovers(tmp_path) == []
    r = analogsim("draw", PATCH, "-o", tmp_path / "d.svg", fsize=2048)
    r.one_line_error(2, "d.svg")
    assert not (tmp_path / "d.svg").exists() and leftovers(tmp_path) == []


def test_stdout_on_a_full_disk_is_one_line(tmp_path):
    if not os.path.exists("/dev/full"):
        pytest.skip("no /dev/full")
    with open("/dev/full", "w") as full:
        r = analogsim("check", PATCH, stdout=full)
    r.one_line_error(2, "no space left")
