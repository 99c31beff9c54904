"""What a run leaves behind: recorded traces, overload lamps, peaks, typewriter print-outs."""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..errors import RunError


@dataclass
class Overload:
    """One overload lamp: an amplifier output that reached its limit during the run."""

    component: str
    port: str
    first_time: float  # machine seconds (interpolated to the crossing)
    time_over: float  # machine seconds spent at or beyond the limit
    peak: float  # largest |V| the unlimited output asked for

    @property
    def signal(self):
        return f"{self.component}.{self.port}"


@dataclass
class Printout:
    """One typewriter read-out of the digital voltmeter: time and (signal, volts) pairs."""

    time: float
    values: list  # [(signal_ref, volts)]


@dataclass
class Result:
    """The record of one run (or of all rep-op cycles of one run, concatenated)."""

    t: np.ndarray  # machine seconds at each recorded sample
    t_problem: np.ndarray  # problem time at each sample (t / beta)
    signals: dict  # "A01.out" -> volts (after limiting), one array per output port
    overloads: list = field(default_factory=list)  # [Overload]
    peaks: dict = field(default_factory=dict)  # "A01.out" -> peak |V| of every limited output
    printouts: list = field(default_factory=list)  # [Printout]
    patch: object = None  # the analogsim.patch.Patch that ran
    cycle: np.ndarray | None = None  # rep-op cycle number of each sample
    stopped_by: str | None = None  # comparator that put the machine in HOLD, if any
    v_ref: float = 100.0
    #: which execution path ran, and why a slower one when it did (for the run summary)
    path: str = "reference (component by component)"

    def ref(self, name):
        """Normalise "A01" to "A01.out" (the component's default output)."""
        if name in self.signals:
            return name
        comp = None
        if self.patch is not None:
            comp = self.patch.components.get(name)
        if comp is not None:
            full = f"{name}.{comp.default_output}"
            if full in self.signals:
                return full
        for suffix in ("out", "pos"):
            if f"{name}.{suffix}" in self.signals:
                return f"{name}.{suffix}"
        raise RunError(f"no recorded signal {name!r}")

    def signal(self, name):
        """The recorded trace of a signal in volts."""
        return self.signals[self.ref(name)]

    def peak_percent(self):
        """Scaling check: each amplifier's peak |V| as a percent of reference."""
        return {k: 100.0 * v / self.v_ref for k, v in self.peaks.items()}

    def final(self, name):
        return float(self.signal(name)[-1])
