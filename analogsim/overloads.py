"""What an overloaded output asked for.

An amplifier's lamp records the largest |V| its unlimited output reached (``Overload.peak``).
An integrator's capacitor cannot charge past the amplifier's swing, so its state is held at
the limit while the input pushes on, and the lamp's peak is the limit itself. What the input
asked for is the value the capacitor would have reached unclamped: the limit plus the
integral of the rate while it was held and pushing,

    asked = limit + max over each episode at the limit of  integral |dx/dt| dt,

taken here from the run's record (the component's own ``deriv`` evaluated on the recorded
inputs and outputs, trapezoids between record points). The rate uses the clamped run's inputs,
so a loop that would have carried the overload on (x'' = -w^2 x with x' held) asks for what
its input then asked, not what an unlimited machine would have reached.
"""
from __future__ import annotations

import numpy as np


def _operate_mask(patch, result):
    """True at the record points inside OPERATE (the HOLD points dropped)."""
    t = np.asarray(result.t, dtype=float)
    from .engine.driver import mode_segments
    segments = mode_segments(patch.run)
    cycles = np.asarray(result.cycle) if result.cycle is not None else np.zeros(len(t), int)
    mask = np.zeros(len(t), dtype=bool)
    for c in np.unique(cycles):
        idx = np.flatnonzero(cycles == c)
        t0 = t[idx[0]]
        for hold, dur in segments:
            inside = (t[idx] >= t0 - 1e-12) & (t[idx] <= t0 + dur + 1e-12)
            if not hold:
                mask[idx[inside]] = True
            t0 += dur
    return mask


def asked_for(patch, result, overload):
    """The |V| the input asked of an overloaded output (``overload.peak`` for an amplifier
    output; for a held integrator state, from the record as the module says)."""
    comp = patch.components.get(overload.component)
    outs = tuple(getattr(comp, "state_outputs", ()) or ())
    limits = tuple(getattr(comp, "state_limits", ()) or ())
    if comp is None or overload.port not in outs or len(outs) != comp.nstates or \
            len(limits) != comp.nstates:
        return overload.peak
    j = outs.index(overload.port)
    lo, hi = limits[j]
    t = np.asarray(result.t, dtype=float)
    drivers = patch.drivers
    u = []
    for port in comp.inputs:
        src = drivers.get((comp.name, port))
        u.append(result.signals[f"{src[0]}.{src[1]}"] if src else np.zeros(len(t)))
    x = [np.asarray(result.signals[f"{comp.name}.{p}"], dtype=float) for p in outs]
    try:
        rate = np.asarray(comp.deriv(t, u, x), dtype=float)[j]
    except Exception:  # a component whose deriv does not take a record: the lamp's value
        return overload.peak
    xj = x[j]
    tol = 1e-9 * max(abs(lo), abs(hi), 1.0)
    push = (((xj >= hi - tol) & (rate > 0)) | ((xj <= lo + tol) & (rate < 0))) & \
        _operate_mask(patch, result)
    best, run = 0.0, 0.0
    for k in range(1, len(t)):
        if push[k] and push[k - 1]:
            run += 0.5 * (abs(rate[k]) + abs(rate[k - 1])) * (t[k] - t[k - 1])
            best = max(best, run)
        else:
            run = 0.0
    return max(overload.peak, max(abs(lo), abs(hi)) + best)
