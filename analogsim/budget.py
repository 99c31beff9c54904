"""Budgets: work is bounded before it is allocated.

Before a run starts, ``Budget.check_run(patch)`` estimates what it will take - integration
steps, recorded samples, rep-op cycles and the memory of the records - from the patch alone
(the run's modes and duration, its record interval, its step or the fastest rate the
components declare), and refuses, as one line saying what the run would need, a run past a
limit. A study is checked the same way before its first case (``check_study``): the number of
cases and the memory of its rows, and one case's run.

The limits (``defaults.BUDGET_LIMITS``: steps, records, cycles, cases, memory) are documented
defaults a user may raise: ``--limit steps=1e9`` on the command line, ``Budget(limits=...)``
from Python. Below them are hard bounds no option lifts: the smallest step and record interval
(``defaults.MIN_STEP``), the longest OPERATE (``defaults.MAX_DURATION``) and the smallest
adaptive tolerances (``defaults.MIN_RTOL``, ``MIN_ATOL``).

A run may also have a wall-clock budget (``--time-limit SECONDS``): ``Budget.check(t)``,
called by the engine once per record interval, raises ``BudgetError`` when it is spent; where
the engine does not call it, ``Budget.guard()`` interrupts the run with a timer signal (main
thread, POSIX), and a study checks it between cases.
"""
from __future__ import annotations

import contextlib
import math
import re
import time
from dataclasses import dataclass

from . import defaults
from .errors import AnalogsimError

__all__ = ["Budget", "BudgetError", "RunEstimate", "parse_limits", "add_budget_options"]

_UNITS = {"": 1, "k": 1e3, "m": 1e6, "g": 1e9, "t": 1e12, "ki": 1024, "mi": 1024 ** 2,
          "gi": 1024 ** 3, "ti": 1024 ** 4}
_NUMBER = re.compile(r"^\s*([0-9]+(?:\.[0-9]*)?(?:[eE][+-]?[0-9]+)?)\s*([kKmMgGtT]i?)?[bB]?\s*$")


class BudgetError(AnalogsimError):
    """Work refused before it starts (past a limit), or a wall-clock budget spent."""


class _Spent(BaseException):
    """The wall-clock timer rang (turned into a BudgetError by ``Budget.guard``)."""


def _count(n):
    return f"{n:,.0f}" if n < 1e15 else f"{n:.3g}"


def _bytes(n):
    for unit, size in (("TB", 1e12), ("GB", 1e9), ("MB", 1e6), ("kB", 1e3)):
        if n >= size:
            return f"{n / size:.3g} {unit}"
    return f"{n:.0f} bytes"


def parse_limits(items):
    """``["steps=1e9", "memory=8G"]`` -> {"steps": 1e9, "memory": 8e9}; BudgetError when an
    item is not NAME=NUMBER with a known NAME."""
    out = {}
    for item in items or []:
        name, eq, value = str(item).partition("=")
        name = name.strip()
        if not eq or name not in defaults.BUDGET_LIMITS:
            raise BudgetError(f"--limit expects NAME=NUMBER with NAME one of "
                              f"{', '.join(defaults.BUDGET_LIMITS)}, got {item!r}",
                              field="--limit")
        m = _NUMBER.match(value) if len(value) < 40 else None
        if not m:
            raise BudgetError(f"--limit {name}: {value!r} is not a positive number (1e9, 8G)",
                              field="--limit")
        number = float(m.group(1)) * _UNITS[(m.group(2) or "").lower()]
        if not math.isfinite(number) or number <= 0:
            raise BudgetError(f"--limit {name}: {value!r} is not a positive number",
                              field="--limit")
        out[name] = number
    return out


def add_budget_options(sp):
    """``--limit NAME=VALUE`` and ``--time-limit SECONDS`` on a command's parser."""
    import argparse

    def seconds(text):
        try:
            value = float(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"expected a number of seconds, got {text!r}") \
                from None
        if not value > 0 or value == float("inf"):
            raise argparse.ArgumentTypeError(f"expected a positive number of seconds, got "
                                             f"{text!r}")
        return value

    sp.add_argument("--limit", action="append", metavar="NAME=VALUE",
                    help="raise (or lower) a budget checked before the work starts: "
                         + ", ".join(f"{k} (default {v:g})"
                                     for k, v in defaults.BUDGET_LIMITS.items())
                         + "; e.g. --limit steps=1e9 --limit memory=8G (repeatable)")
    sp.add_argument("--time-limit", type=seconds, metavar="SECONDS",
                    help="wall-clock budget: stop with one line when it is spent")


@dataclass
class RunEstimate:
    """What a run will take, estimated from the patch before anything is allocated."""

    steps: float  # integration steps, all cycles (adaptive: at least one per record)
    records: float  # samples recorded, all cycles
    cycles: int  # rep-op cycles
    signals: int  # signals recorded per sample
    memory: float  # bytes of the records
    step: float  # the step the estimate assumed (machine seconds)


class Budget:
    """Limits on a run or a study, and an optional wall-clock budget (seconds)."""

    def __init__(self, limits=None, wall_clock=None):
        self.limits = dict(defaults.BUDGET_LIMITS)
        for name, value in (limits or {}).items():
            if name not in self.limits:
                raise BudgetError(f"no budget {name!r} (budgets: "
                                  f"{', '.join(defaults.BUDGET_LIMITS)})", field="--limit")
            self.limits[name] = float(value)
        if wall_clock is not None:
            wall_clock = float(wall_clock)
            if not math.isfinite(wall_clock) or wall_clock <= 0:
                raise BudgetError(f"--time-limit must be a positive number of seconds, got "
                                  f"{wall_clock!r}", field="--time-limit")
        self.wall_clock = wall_clock
        self.t0 = None

    @classmethod
    def from_args(cls, args):
        """The budget of a command line's ``--limit`` and ``--time-limit`` options."""
        return cls(parse_limits(getattr(args, "limit", None)),
                   getattr(args, "time_limit", None))

    # -- wall clock ---------------------------------------------------------------------------
    def start(self):
        """Start (or restart) the wall clock."""
        self.t0 = time.monotonic()
        return self

    def spent(self):
        return self.wall_clock is not None and self.t0 is not None and \
            time.monotonic() - self.t0 > self.wall_clock

    def check(self, t=None):
        """Raise BudgetError when the wall-clock budget is spent (``t``: machine seconds
        reached, for the message). The engine calls it once per record interval."""
        if self.t0 is None:
            self.start()
        if self.spent():
            raise self._spent_error(t)

    @contextlib.contextmanager
    def guard(self, spent=None):
        """Interrupt the body when the wall clock runs out (a timer signal; only on the main
        thread of a POSIX process, elsewhere the body runs unguarded) and raise ``spent()``, a
        BudgetError (by default: the run's). The timer raises a BaseException, so no handler
        of the body that records a case's failure takes it for the case's own."""
        import signal
        import threading
        if self.t0 is None:
            self.start()
        usable = self.wall_clock is not None and hasattr(signal, "setitimer") and \
            threading.current_thread() is threading.main_thread()
        if not usable:
            yield self
            return

        def ring(signum, frame):
            raise _Spent()

        left = max(1e-3, self.wall_clock - (time.monotonic() - self.t0))
        old = signal.signal(signal.SIGALRM, ring)
        signal.setitimer(signal.ITIMER_REAL, left)
        try:
            yield self
        except _Spent:
            raise (spent() if spent else self._spent_error()) from None
        finally:
            signal.setitimer(signal.ITIMER_REAL, 0)
            signal.signal(signal.SIGALRM, old)

    def _spent_error(self, t=None):
        at = f" at machine time {t:.6g} s" if t is not None else ""
        return BudgetError(f"the wall-clock budget of {self.wall_clock:g} s is spent{at}; give "
                           f"a longer --time-limit", field="--time-limit")

    def study_spent(self, done, total):
        """The BudgetError of a study whose wall clock ran out after ``done`` of ``total``."""
        return BudgetError(f"the wall-clock budget of {self.wall_clock:g} s is spent after "
                           f"{done} of {total} cases; the finished rows are kept: run the same "
                           f"command to resume", field="--time-limit")

    def run(self, program, method=None, step=None):
        """``program.run(...)`` within the wall-clock budget: the engine's ``budget=`` argument
        where it has one (``check`` once per record interval), else ``guard``."""
        import inspect
        if self.wall_clock is None:
            return program.run(method=method, step=step)
        try:
            takes = "budget" in inspect.signature(program.run).parameters
        except (TypeError, ValueError):
            takes = False
        if takes:
            self.start()
            return program.run(method=method, step=step, budget=self)
        self.start()
        with self.guard():
            return program.run(method=method, step=step)

    # -- a run ----------------------------------------------------------------------------------
    def estimate_run(self, patch, method=None, step=None) -> RunEstimate:
        """Steps, records, cycles and memory of a run of ``patch`` (see the module notes)."""
        run = patch.run
        method = method or getattr(run, "method", None) or "rk4"
        cycles = int(getattr(run, "repop_cycles", 1) or 1)
        interval = float(getattr(run, "record_interval", None) or defaults.RECORD_INTERVAL)
        h = float(step or getattr(run, "step", None) or 0) or _auto_step(patch)
        records = 1.0
        steps = 0.0
        for hold, dur in _segments(run):
            if dur <= 0:
                records += 1 if hold else 0
                continue
            n_rec = max(1.0, round(dur / interval))
            records += n_rec
            per = dur / n_rec
            steps += n_rec * (1 if method == "adaptive" else max(1.0, math.ceil(per / h - 1e-9)))
        signals = sum(len(getattr(c, "outputs", ()) or ()) for c in patch.components.values())
        records *= cycles
        steps *= cycles
        memory = records * (signals + 1) * defaults.BYTES_PER_RECORDED_VALUE
        return RunEstimate(steps, records, cycles, signals, memory, h)

    def check_run(self, patch, method=None, step=None) -> RunEstimate:
        """Refuse (BudgetError, one line) a run past a hard bound or a limit; -> the estimate."""
        check_bounds(patch, step)
        est = self.estimate_run(patch, method, step)
        lim = self.limits
        where = {"file": getattr(patch, "file", None)}
        if est.cycles > lim["cycles"]:
            raise BudgetError(f"the run would repeat {_count(est.cycles)} rep-op cycles, more "
                              f"than the limit of {_count(lim['cycles'])}; run fewer cycles "
                              f"or raise it with --limit cycles=N", field="run.repop.cycles",
                              **where)
        if est.records > lim["records"]:
            raise BudgetError(f"the run would record {_count(est.records)} samples, more than "
                              f"the limit of {_count(lim['records'])}; record less often "
                              f"(run.record_interval), run shorter, or raise it with --limit "
                              f"records=N", field="run.record_interval", **where)
        if est.memory > lim["memory"]:
            raise BudgetError(f"the run would need {_bytes(est.memory)} for its records "
                              f"({_count(est.records)} samples of {est.signals} signals), more "
                              f"than the limit of {_bytes(lim['memory'])}; record less often, "
                              f"run shorter, or raise it with --limit memory=N",
                              field="run.record_interval", **where)
        if est.steps > lim["steps"]:
            raise BudgetError(f"the run would take {_count(est.steps)} integration steps "
                              f"(step {est.step:.3g} s), more than the limit of "
                              f"{_count(lim['steps'])}; run shorter, take a longer step, or "
                              f"raise it with --limit steps=N", field="run.duration", **where)
        return est

    # -- a study ------------------------------------------------------------------------------
    def check_cases(self, count, columns=0, file=None, field="vary"):
        """Refuse a study of ``count`` cases past the cases limit, or whose rows (``columns``
        values each) would not fit the memory limit."""
        if count > self.limits["cases"]:
            raise BudgetError(f"the study would run {_count(count)} cases, more than the limit "
                              f"of {_count(self.limits['cases'])}; vary fewer values or raise "
                              f"it with --limit cases=N", file=file, field=field)
        memory = count * (columns + 4) * defaults.BYTES_PER_RECORDED_VALUE * 4
        if memory > self.limits["memory"]:
            raise BudgetError(f"the study's rows would need {_bytes(memory)}, more than the "
                              f"limit of {_bytes(self.limits['memory'])}; raise it with "
                              f"--limit memory=N", file=file, field=field)

    def check_study_wall_clock(self, done, total):
        """Between cases: BudgetError when the study's wall-clock budget is spent."""
        if self.t0 is None:
            self.start()
        if self.spent():
            raise self.study_spent(done, total)


def check_bounds(patch, step=None):
    """The hard bounds of a run: step and record interval, duration, adaptive tolerances."""
    run = patch.run
    file = getattr(patch, "file", None)

    def refuse(msg, fld):
        raise BudgetError(msg, file=file, field=fld)

    for fld, value in (("run.step", step or getattr(run, "step", None)),
                       ("run.record_interval", getattr(run, "record_interval", None))):
        if value is not None and float(value) < defaults.MIN_STEP:
            refuse(f"{float(value):.3g} s is shorter than the smallest step analogsim takes "
                   f"({defaults.MIN_STEP:g} s of machine time)", fld)
    for hold, dur in _segments(run):
        if dur > defaults.MAX_DURATION:
            refuse(f"{'HOLD' if hold else 'OPERATE'} of {dur:.3g} machine seconds is longer "
                   f"than the longest run analogsim takes ({defaults.MAX_DURATION:g} s)",
                   "run.duration")
    for fld, least in (("rtol", defaults.MIN_RTOL), ("atol", defaults.MIN_ATOL)):
        value = getattr(run, fld, None)
        if value is not None and float(value) < least:
            refuse(f"{float(value):.3g} is below the smallest tolerance the adaptive method "
                   f"can meet ({least:g}: the rounding of the numbers themselves)", f"run.{fld}")


def _segments(run):
    """(hold, machine seconds) of the run's OPERATE and HOLD segments."""
    from .engine.driver import mode_segments  # the engine's own decoding of the mode list
    return mode_segments(run)


def _auto_step(patch):
    """The engine's automatic RK4 step, estimated from the fastest rate the components declare
    (their ``rate_hint``); the engine's own, from the circuit's Jacobian, is of this order."""
    rate = 0.0
    for comp in patch.components.values():
        try:
            rate = max(rate, float(comp.rate_hint() or 0.0))
        except Exception:  # noqa: BLE001 - a component that cannot tell: no bound from it
            continue
    h = defaults.RK4_MAX_STEP
    if rate > 0 and math.isfinite(rate):
        h = min(h, 1.0 / (defaults.RK4_STEPS_PER_TIME_CONSTANT * rate))
    return h
