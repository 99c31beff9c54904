"""Numbers as the mooring patch generators write them into patch files (the scale factors
themselves come from analogsim.scaling.factors)."""
from __future__ import annotations

import numpy as np

from ..scaling.factors import clean  # noqa: F401  (the one rounding of patch numbers)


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
