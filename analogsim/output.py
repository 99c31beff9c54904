"""Writing results safely: every file analogsim writes goes through here.

* ``atomic_write(path)`` writes a regular (or absent) file whole or not at all: a temporary file
  beside the target, fsynced, then ``os.replace``-d over it. A symlink is followed, never
  replaced: its target is written (atomically, beside the target). A FIFO or a character device
  (``/dev/null``, a terminal) is written to directly, as a stream; a FIFO with no reader, a
  block device (a disk) or a socket is refused. A folder where a file is wanted is refused.
* ``OutputDir(folder)`` gathers a run's files in a temporary folder inside ``folder`` and moves
  them into place together at the end (each as ``atomic_write`` would); on failure nothing of
  the run is left, the temporary folder included.
* Temporary files and folders are named ``.analogsim-PID-...``; ones whose process is dead (a
  killed run) are removed the next time a result is written into that folder
  (``clean_stale``).

Every failure (no space left, no permission, a read-only disk, a file where a folder is wanted
and the reverse) is one ``OutputError`` line naming the path.
"""
from __future__ import annotations

import contextlib
import errno
import os
import re
import shutil
import stat
import tempfile
import time
from pathlib import Path

from .errors import AnalogsimError

__all__ = ["OutputError", "atomic_write", "write_bytes", "OutputDir", "check_output_file",
           "check_output_dir", "clean_stale", "output_kind", "TEMP_PREFIX"]

#: Prefix of every temporary file and folder analogsim makes beside its results.
TEMP_PREFIX = ".analogsim-"
#: A temporary entry without a process id (an older analogsim) is stale after this long (s).
STALE_UNOWNED_AGE = 3600.0
_OWNED = re.compile(r"^\.analogsim-(\d+)-")


class OutputError(AnalogsimError, OSError):
    """A result that cannot be written where it was asked for (an OSError too: the callers
    that handled the disk's own errors still do)."""


def _oserror(exc, path, doing="write"):
    reason = exc.strerror or str(exc)
    if exc.errno in (errno.ENOSPC, errno.EDQUOT):
        reason = "no space left on the device"
    return OutputError(f"cannot {doing} {path}: {reason}", file=None)


_KINDS = ((stat.S_ISREG, "regular"), (stat.S_ISDIR, "folder"), (stat.S_ISCHR, "char"),
          (stat.S_ISFIFO, "fifo"), (stat.S_ISBLK, "block"), (stat.S_ISSOCK, "socket"))


def output_kind(path):
    """(kind, real path) of an output path, symlinks followed: kind is "absent", "regular",
    "folder", "char", "fifo", "block" or "socket"."""
    real = os.path.realpath(path)
    try:
        mode = os.stat(real).st_mode
    except FileNotFoundError:
        return "absent", real
    except NotADirectoryError:
        raise OutputError(f"cannot write {path}: a part of the path is a file, not a folder") \
            from None
    except OSError as exc:
        raise _oserror(exc, path) from None
    for test, kind in _KINDS:
        if test(mode):
            return kind, real
    return "other", real


def _refuse_kind(path, kind, want="file"):
    if want == "file":
        if kind == "folder":
            return OutputError(f"{path} is a folder; give a file name")
        if kind in ("block", "socket", "other"):
            what = {"block": "a block device (a disk)", "socket": "a socket"}.get(kind, kind)
            return OutputError(f"{path} is {what}; results are written only to regular files, "
                               f"FIFOs and character devices")
        return None
    if kind not in ("folder", "absent"):
        what = {"regular": "a file", "char": "a device", "block": "a device", "fifo": "a FIFO",
                "socket": "a socket"}.get(kind, "not a folder")
        return OutputError(f"{path} is {what}, not a folder; give a folder for the results")
    return None


def check_output_file(path):
    """Refuse now (before a long run) an output file that cannot be written; nothing is made."""
    kind, real = output_kind(path)
    err = _refuse_kind(path, kind)
    if err is not None:
        raise err
    if kind == "absent":
        _writable_ancestor(Path(real).parent, f"write {path}")
    elif not os.access(real, os.W_OK):
        raise OutputError(f"cannot write {path}: no permission")
    return kind


def check_output_dir(path):
    """Refuse now (before a long run) an output folder that cannot be written into."""
    kind, real = output_kind(path)
    err = _refuse_kind(path, kind, want="folder")
    if err is not None:
        raise err
    _writable_ancestor(Path(real), f"make the folder {path}")
    return kind


def _writable_ancestor(folder, doing):
    """The nearest existing folder at or above ``folder`` must be a folder we may write into
    (everything below it is made); else OutputError "cannot DOING: ..."."""
    probe = folder
    while not probe.exists() and probe != probe.parent:
        probe = probe.parent
    if not probe.is_dir():
        raise OutputError(f"cannot {doing}: {probe} is a file, not a folder")
    if not os.access(probe, os.W_OK | os.X_OK):
        raise OutputError(f"cannot {doing}: no permission to write into {probe}")


def _alive(pid):
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


def clean_stale(folder):
    """Remove the temporary files and folders a killed analogsim left in ``folder``: those of
    a process that is no longer alive, or (no process id in the name) older than an hour."""
    try:
        entries = list(os.scandir(folder))
    except OSError:
        return
    now = time.time()
    me = os.getpid()
    for e in entries:
        if not e.name.startswith(TEMP_PREFIX):
            continue
        m = _OWNED.match(e.name)
        try:
            if m:
                pid = int(m.group(1))
                if pid == me or _alive(pid):
                    continue
            elif now - e.stat(follow_symlinks=False).st_mtime < STALE_UNOWNED_AGE:
                continue
            if e.is_dir(follow_symlinks=False):
                shutil.rmtree(e.path, ignore_errors=True)
            else:
                os.unlink(e.path)
        except OSError:
            continue


def _make_parent(folder, path):
    try:
        Path(folder).mkdir(parents=True, exist_ok=True)
    except FileExistsError:
        raise OutputError(f"cannot write {path}: {folder} is a file, not a folder") from None
    except NotADirectoryError:
        raise OutputError(f"cannot write {path}: a part of the path is a file, not a "
                          f"folder") from None
    except OSError as exc:
        raise _oserror(exc, path) from None


def _open_special(real, kind, path, binary):
    flags = os.O_WRONLY | getattr(os, "O_CLOEXEC", 0)
    if kind == "fifo":
        flags |= os.O_NONBLOCK  # no reader: ENXIO now, instead of waiting for ever
    try:
        fd = os.open(real, flags)
    except OSError as exc:
        if exc.errno == errno.ENXIO:
            raise OutputError(f"cannot write {path}: the FIFO has no reader") from None
        raise _oserror(exc, path) from None
    if kind == "fifo":
        import fcntl
        fcntl.fcntl(fd, fcntl.F_SETFL, fcntl.fcntl(fd, fcntl.F_GETFL) & ~os.O_NONBLOCK)
    mode = "wb" if binary else "w"
    kwargs = {} if binary else {"encoding": "utf-8", "newline": ""}
    return os.fdopen(fd, mode, **kwargs)


@contextlib.contextmanager
def atomic_write(path, binary=False):
    """Open ``path`` for writing a result (see the module notes); yields the file object.

    If the body raises, ``path`` is left as it was (absent, or the previous complete file) and
    the temporary file is removed; an OSError (a full disk) becomes one OutputError line."""
    kind, real = output_kind(path)
    err = _refuse_kind(path, kind)
    if err is not None:
        raise err
    if kind in ("char", "fifo"):
        fh = _open_special(real, kind, path, binary)
        try:
            with fh:
                yield fh
                fh.flush()
        except OSError as exc:
            raise _oserror(exc, path) from None
        return
    folder = os.path.dirname(real) or "."
    _make_parent(folder, path)
    clean_stale(folder)
    try:
        fd, tmp = tempfile.mkstemp(prefix=f"{TEMP_PREFIX}{os.getpid()}-{Path(real).name}.",
                                   dir=folder)
    except OSError as exc:
        raise _oserror(exc, path) from None
    try:
        mode = "wb" if binary else "w"
        kwargs = {} if binary else {"encoding": "utf-8", "newline": ""}
        with os.fdopen(fd, mode, **kwargs) as fh:
            yield fh
            fh.flush()
            os.fsync(fh.fileno())
        if kind == "regular":  # keep the replaced file's permissions
            os.chmod(tmp, stat.S_IMODE(os.stat(real).st_mode))
        else:
            umask = os.umask(0)
            os.umask(umask)
            os.chmod(tmp, 0o666 & ~umask)
        os.replace(tmp, real)
    except BaseException as exc:
        with contextlib.suppress(OSError):
            os.unlink(tmp)
        if isinstance(exc, OSError):
            raise _oserror(exc, path) from None
        raise


def write_bytes(path, data: bytes):
    """Write ``data`` to ``path`` whole or not at all (``atomic_write``)."""
    with atomic_write(path, binary=True) as fh:
        fh.write(data)


def _place(src, dest):
    """Move the finished file ``src`` to ``dest`` as ``atomic_write`` writes: a rename when
    ``dest`` is a regular (or absent) file on the same device, else a copy through
    ``atomic_write`` (a symlink's target elsewhere, a FIFO, a device)."""
    kind, real = output_kind(dest)
    if kind in ("regular", "absent"):
        try:
            if os.stat(os.path.dirname(real) or ".").st_dev == os.stat(src).st_dev:
                os.replace(src, real)
                return
        except FileNotFoundError:
            pass
        except OSError as exc:
            raise _oserror(exc, dest) from None
    with open(src, "rb") as fin, atomic_write(dest, binary=True) as fout:
        shutil.copyfileobj(fin, fout)


class OutputDir:
    """``with OutputDir(folder) as tmp:`` write every result file into ``tmp``; on success they
    are moved into ``folder`` together, on failure none is (see the module notes)."""

    def __init__(self, target):
        self.target = Path(target)
        self.tmp = None

    def __enter__(self):
        check_output_dir(self.target)
        _, real = output_kind(self.target)
        try:
            Path(real).mkdir(parents=True, exist_ok=True)
        except FileExistsError:
            raise OutputError(f"{self.target} is a file, not a folder; give a folder for the "
                              f"results") from None
        except OSError as exc:
            raise _oserror(exc, self.target, "make the folder") from None
        self.real = Path(real)
        clean_stale(self.real)
        try:
            self.tmp = Path(tempfile.mkdtemp(prefix=f"{TEMP_PREFIX}{os.getpid()}-",
                                             dir=self.real))
        except OSError as exc:
            raise _oserror(exc, self.target, "write into") from None
        return self.tmp

    def __exit__(self, exc_type, exc, tb):
        try:
            if exc_type is None:
                files = sorted(self.tmp.iterdir())
                for f in files:  # every destination checked before any is touched
                    err = _refuse_kind(self.target / f.name,
                                       output_kind(self.target / f.name)[0])
                    if err is not None:
                        raise err
                for f in files:
                    _place(f, self.target / f.name)
        except OSError as err:
            raise _oserror(err, self.target, "write into") from None
        finally:
            shutil.rmtree(self.tmp, ignore_errors=True)
        return False
