"""Loop stability: a high-gain loop patched with the wrong sign.

A high-gain amplifier (an amplifier used open loop, ``out = -A * sum(g_i in_i)``, A ~ 1e7)
inside an implicit loop forces the loop's error to zero only when the loop feeds back
negatively. The emulator solves the loop's algebraic equations, which have a finite solution
whatever the sign; on the machine the amplifier is a fast dynamic element (its output follows
its algebraic value with a short lag), and with a loop of the wrong sign that lag is unstable:
the output runs away to the reference and the overload lamp lights (regeneration).

The test is the sign of the loop's return difference at the RESET operating point. Linearise
the loop's members at the operating point: ``J = d f / d y``, ``f`` the outputs the members ask
for given the loop's signals ``y`` (unlimited, as the amplifiers ask them). Break the loop at
the high-gain member's output ``h``; the other members respond at once, so a change ``dy_h``
returns as ``dF/dy_h = J_hh + J_ho (I - J_oo)^-1 J_oh``. The amplifier's lag is stable when the
return difference ``1 - dF/dy_h`` is positive (``dF/dy_h`` large and negative for a proper
high-gain loop, about ``-A`` times the feedback gain); negative means regenerative.

``analyse(program)`` returns the regenerative loops (``Regeneration``), and is called once where
the program is compiled; the findings are kept on the patch (``patch.regenerative``).
``check_patch`` lists them and ``mark(result)`` adds an overload lamp for each such amplifier to
a run's result (first at t = 0, over for the whole run, asking for more than the reference), as
the machine would have shown it. A high-gain member is any component with an
``open_loop_gain`` (the engine knows nothing of component kinds).
"""
from __future__ import annotations

import contextlib
from dataclasses import dataclass

import numpy as np

#: Relative finite-difference step of the loop's linearisation (volts, at least this).
FD_STEP = 1.0e-6


@dataclass(frozen=True)
class Regeneration:
    """A loop through high-gain amplifier ``component`` whose feedback is positive."""

    component: str  # the high-gain amplifier
    port: str  # its output port
    return_difference: float  # 1 - dF/dy_h at the RESET operating point (< 0)
    loop: tuple  # the loop's members

    def text(self):
        return (f"{self.component}: the loop through high-gain amplifier {self.component} "
                f"({', '.join(self.loop)}) is regenerative at RESET (return difference "
                f"{self.return_difference:.3g}, its feedback has the wrong sign): on the machine "
                f"{self.component} runs to its limit")


def _high_gain(block):
    return getattr(block.comp, "open_loop_gain", None) is not None


def analyse(program, t=0.0):
    """The regenerative high-gain loops of a compiled ``program`` at its RESET operating point
    (an empty list when there are none, or when the operating point cannot be formed: the run
    reports that failure itself)."""
    groups = [g for g in getattr(program, "groups", ()) if g.loop and any(map(_high_gain,
                                                                               g.blocks))]
    if not groups:
        return []
    try:
        x = program.reset(t)
        s = np.array(program.evaluate(t, x), dtype=float)
    except Exception:  # noqa: BLE001 - a loop that cannot be solved fails, named, in the run
        return []
    found = []
    for g in groups:
        try:
            found.extend(_loop_findings(g, t, x, s))
        except (ArithmeticError, ValueError, np.linalg.LinAlgError):
            continue
    return found


def _loop_findings(group, t, x, s):
    blocks = group.blocks
    slots = np.concatenate([np.asarray(b.out_slots, dtype=np.intp) for b in blocks])
    owner = [(b, port) for b in blocks for port in b.comp.outputs]

    def f(z):
        sig = s.copy()
        sig[slots] = z
        out = []
        for b in blocks:
            vals = b.comp.output(t, sig[b.in_slots], x[b.xs])
            out.extend(float(v) for v in np.asarray(vals, dtype=float).reshape(-1))
        return np.array(out)

    z0 = s[slots].copy()
    f0, steps = f(z0), FD_STEP * np.maximum(1.0, np.abs(z0))
    jac = np.column_stack([(f(z0 + d * e) - f0) / d for d, e in zip(steps, np.eye(len(z0)))])
    out = []
    for h, (b, port) in enumerate(owner):
        if not _high_gain(b):
            continue
        o = [i for i in range(len(z0)) if i != h]  # the others: dF/dy_h as the module notes
        dF = jac[h, h] + (float(jac[h, o] @ np.linalg.solve(np.eye(len(o)) - jac[np.ix_(o, o)],
                                                             jac[o, h])) if o else 0.0)
        rd = 1.0 - dF
        if np.isfinite(rd) and rd < 0:
            out.append(Regeneration(b.name, port, float(rd), tuple(group.names)))
    return out


def attach(program):
    """The compile hook: analyse ``program`` and keep the findings on its patch
    (``patch.regenerative``); returns the program."""
    findings = analyse(program)
    with contextlib.suppress(AttributeError):  # a patch that keeps no findings
        program.patch.regenerative = findings
    return program


def mark(result):
    """Add the overload lamp of every regenerative high-gain amplifier of ``result.patch`` to
    ``result.overloads`` (unless it already lit): on the machine it ran to its limit from the
    start. Returns the result."""
    from .result import Overload
    found = getattr(getattr(result, "patch", None), "regenerative", None) or []
    if not found:
        return result
    lit = {o.signal for o in result.overloads}
    t = np.asarray(result.t, dtype=float)
    duration = float(t[-1] - t[0]) if len(t) else 0.0
    v_ref = float(getattr(result, "v_ref", None) or 100.0)
    peaks = getattr(result, "peaks", None)
    for r in found:
        key = f"{r.component}.{r.port}"
        if key not in lit:
            result.overloads.append(Overload(r.component, r.port, 0.0, duration, float("inf")))
            if isinstance(peaks, dict):
                peaks[key] = max(peaks.get(key, 0.0), v_ref)
    return result
