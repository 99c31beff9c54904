"""Running a realistic patch: the servos settle in RESET.

The engine's RESET (``Program.reset``) drives only mode-controlled states (integrators) from
``reset_state``; states that are not mode-controlled start from ``initial_state()`` (when zero)
and keep running. A real servo shaft runs in every mode, so by the end of a RESET of any length
it has settled on its input. ``settle(program)`` does what such a RESET does: it repeats the IC
passes applying ``reset_state`` to the servo states too, then stores the settled shaft in each
servo's ``preset`` so that the engine's RESET starts it there (``initial_state``). Use
``compile``/``run`` here, or call ``settle`` on a compiled program before ``run``.

If the engine's RESET learns to settle non-mode-controlled states itself, ``settle`` is
harmless (it finds them settled).

``compile``/``run`` give the compiled (fast) program by default: every realistic component has
templates (``emit``...), so nothing falls back to the call path; ``fast=False`` gives the
reference ``Program``. Both settle on the reference evaluation, so both start from the same
shafts.
"""
from __future__ import annotations

import numpy as np

from .. import defaults
from ..errors import RunError
from .apply import apply


def _settles(comp):
    return getattr(comp, "settles_in_reset", False)


def settle(program, t=0.0):
    """Settle every servo state on its input at RESET; returns the settled state vector."""
    blocks = [b for b in program.stateful if _settles(b.comp)]
    for b in blocks:
        b.comp.preset = None
    if not blocks:
        return None
    x = np.zeros(program.nstate)
    for b in program.stateful:
        if not b.comp.mode_controlled:
            x[b.xs] = b.comp.initial_state()
    for _ in range(defaults.IC_MAX_PASSES):
        program._last_key = None
        s = program.evaluate(t, x)
        new = x.copy()
        for b in program.stateful:
            if b.comp.mode_controlled or _settles(b.comp):
                new[b.xs] = b.comp.reset_state(t, s[b.in_slots], x[b.xs])
        if np.allclose(new, x, rtol=0.0, atol=defaults.IC_TOL * program.v_ref):
            break
        x = new
    else:
        raise RunError("RESET: the servos and integrators did not settle (a servo input depends"
                       " on its own shaft through the IC networks)")
    for b in blocks:
        b.comp.preset = x[b.xs].copy()
    program._last_key = None
    return x


def compile(patch, profile=None, seed=None, fast=True):  # noqa: A001  (like analogsim.compile)
    """apply (when a profile is given), compile, settle the servos: a program ready to run
    (``fast``: the generated array program, a FastProgram; else the reference Program)."""
    from ..engine import compile_patch
    if profile is not None:
        patch = apply(patch, profile, seed=seed)
    program = compile_patch(patch)
    settle(program)
    if fast:
        from ..engine import FastProgram
        return FastProgram(patch, program)
    return program


def servo_step(patch, step, hw=None):
    """The largest step ``step / k`` (k a whole number, so a record grid of ``step`` is kept)
    with h * wn <= ``hw`` for every servo shaft of a realistic patch (``step`` itself when none
    has dynamics). ``hw`` defaults to the engine's rule for self-settling states
    (``RK4_STABILITY_RADIUS / RK4_FAST_STATE_MARGIN`` = 1: RK4 follows a servo at h wn <= 1 and
    is unstable past 2.6; ``engine.driver.auto_step``, docs/realism.md)."""
    import math
    if hw is None:
        hw = defaults.RK4_STABILITY_RADIUS / defaults.RK4_FAST_STATE_MARGIN
    wn = max((c.shaft.wn for c in patch.components.values()
              if getattr(c, "shaft", None) is not None), default=0.0)
    if wn <= 0.0 or step * wn <= hw:
        return step
    return step / math.ceil(step * wn / hw)


def fallbacks(program):
    """Names of the components a FastProgram calls through the slow path (no template)."""
    gen = getattr(program, "gen", None)
    if gen is None:
        return []
    return sorted(c.name for c in gen.fallback.values())


def run(patch, profile=None, seed=None, method=None, step=None, fast=True):
    """``analogsim.run`` on the machine as it really was: apply, compile, settle, run."""
    return compile(patch, profile, seed, fast=fast).run(method=method, step=step)
