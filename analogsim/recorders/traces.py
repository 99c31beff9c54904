"""``traces.csv``: every recorded channel, in volts and in problem units.

Columns, in order:

* ``t_machine_s``: machine seconds;
* ``t_problem_<unit>``: problem time (``t_problem_s``, ``t_problem_min``...);
* for every recorded channel (strip-chart channels, then X-Y pens, then print-out signals,
  each signal once; with no recorders, every limited amplifier output in name order):
  ``<signal>_V`` with ``<signal>`` the recorded signal ``COMP.port`` (``I01.out_V``), followed,
  when the channel has a scale, by ``<label>_<unit>`` in problem units (``x_m``; the label
  defaults to the signal as written, the unit to ``problem``);
* ``cycle``: the rep-op cycle of each sample, last, and only when the run had more than one.

Numbers are written with nine significant digits. Header names have spaces replaced by ``_``;
a name used twice gets ``_2``, ``_3``... appended.
"""
from __future__ import annotations

import csv
import re
from pathlib import Path

import numpy as np

from . import atomic_write, n_cycles, recorded_channels, time_unit


def _clean(name):
    return re.sub(r"\s+", "_", str(name).strip())


def traces_table(result):
    """``(header, columns)``: the column names and one numpy array per column."""
    unit = _clean(time_unit(result))
    header = ["t_machine_s", f"t_problem_{unit}"]
    cols = [np.asarray(result.t, dtype=float), np.asarray(result.t_problem, dtype=float)]
    used = set(header)

    def add(name, values):
        name = _clean(name)
        base, k = name, 2
        while name in used:
            name = f"{base}_{k}"
            k += 1
        used.add(name)
        header.append(name)
        cols.append(np.asarray(values, dtype=float))

    for ch in recorded_channels(result):
        volts = np.asarray(result.signals[ch.ref], dtype=float)
        add(f"{ch.ref}_V", volts)
        if ch.scale is not None:
            add(f"{ch.name}_{ch.unit or 'problem'}", volts * ch.scale)
    cyc = getattr(result, "cycle", None)
    if cyc is not None and len(cyc) == len(result.t) and n_cycles(result) > 1:
        header.append("cycle" if "cycle" not in used else "cycle_2")
        cols.append(np.asarray(cyc))
    return header, cols


def _fmt(v):
    return format(float(v) + 0.0, ".9g")  # + 0.0: no "-0"


def write_traces_csv(result, path):
    """Write ``traces.csv`` (whole or not at all). Returns the path."""
    header, cols = traces_table(result)
    n = len(cols[0])
    with atomic_write(path) as fh:
        w = csv.writer(fh, lineterminator="\n")
        w.writerow(header)
        for i in range(n):
            w.writerow([_fmt(c[i]) if c.dtype.kind == "f" else str(int(c[i])) for c in cols])
    return Path(path)
