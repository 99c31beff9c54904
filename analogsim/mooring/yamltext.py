"""Numbers as the mooring patch generators choose them (1-2-5 scale factors) and write them
into patch files."""
from __future__ import annotations

import math

import numpy as np


def num(v):
    """A number for the patch file: short, exact for dial settings."""
    if isinstance(v, (int, np.integer)):
        return str(int(v))
    v = float(v)
    if v == int(v) and abs(v) < 1e15:
        return str(int(v))
    return f"{v:.10g}"


def flow(values):
    """A YAML flow list of numbers."""
    return "[" + ", ".join(num(v) for v in values) + "]"


def clean(v):
    """A float rounded to 12 significant digits (no binary tails in patch files)."""
    return float(f"{v:.12g}")


def nice_ceil(x, series, error):
    """Smallest value of ``series`` x 10^k that is >= x (x > 0): a programmer's scale factor.
    ``error`` is the exception class raised for a magnitude that cannot be scaled."""
    x = float(x)
    if not (x > 0 and math.isfinite(x)):
        raise error(f"cannot scale a magnitude of {x!r}")
    e = math.floor(math.log10(x))
    for k in (e - 1, e, e + 1):
        for m in series:
            v = m * 10.0 ** k
            if v >= x * (1 - 1e-12):
                return clean(v)
    return clean(series[0] * 10.0 ** (e + 2))


def nice_floor(x, series, error):
    """Largest value of ``series`` x 10^k that is <= x (x > 0)."""
    x = float(x)
    if not (x > 0 and math.isfinite(x)):
        raise error(f"cannot scale a magnitude of {x!r}")
    e = math.floor(math.log10(x))
    best = None
    for k in (e - 1, e, e + 1):
        for m in series:
            v = m * 10.0 ** k
            if v <= x * (1 + 1e-12):
                best = v
    return clean(best)
