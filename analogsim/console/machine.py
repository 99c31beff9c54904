"""The console's one adapter onto the engine: the patch as a machine that runs in steps.

Everything the console does to the emulated machine goes through :class:`Machine`, and this
module is the only place that touches the engine: load, compile, RESET, OPERATE by a whole
number of record intervals, read every signal and lamp, set a pot on the running program.

What it relies on of the engine (``analogsim.engine.compiled.FastProgram``):

* ``compile_fast(patch)`` (or ``realism.compile`` under a profile), ``auto_step()``;
* ``start() -> (x, LS, rec)``: RESET at t = 0; ``advance(t, x, duration, LS, rec, h)``:
  OPERATE, appending ``(t, signal...)`` rows (slot order, ``slot_names[1:]``) to ``rec`` on the
  record grid; ``finish(LS, rec) -> Result`` (read here for the lamps only); ``evaluate(t, x)``
  (every signal after a pot is turned in HOLD);
* a pot turned with ``component.set_param("setting", v)`` (the loader's ``Param`` check) and
  then ``FastProgram._build()``: the engine's own rep-op path, which regenerates the settings
  table ``P`` from the components and compiles nothing when the structure (text, gains) is
  unchanged. A pot setting is a ``ctx.param`` of the generated code, never a constant, so it
  never changes the structure; :meth:`Machine.set_pot` checks that the compiled namespace is
  the same object afterwards (no recompile). The matrix form (``engine/vector.py``) is rebuilt
  by the engine on its next segment, since it bakes the settings into its matrices.

An OPERATE of the console for a machine time T equals ``analogsim run`` of a patch of duration
T with the same settings: the same RESET (``start``), the same RK4 step (``auto_step``), the
same steps per record interval, the record grid spaced as the run spaces it
(``duration / round(duration / record_interval)``).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

from ..errors import PatchError

#: The amplifier-like kinds whose overload lamp the console shows (any limited output lamps).
POT = "pot"


@dataclass
class Frame:
    """What one step of the machine leaves for the page."""

    t: float
    rows: list  # [(t, v1, v2, ...)] new record rows, slot order
    last: tuple  # the latest row: every signal now


class Machine:
    """A loaded, compiled patch, RESET, and stepped by the console."""

    def __init__(self, path, realism="ideal", seed=None, time_scale=None, overrides=None):
        self.path = str(path)
        self.realism = realism or "ideal"
        self.seed = seed
        self.overrides = overrides
        self._load(time_scale)

    # -- loading -------------------------------------------------------------------------------
    def _load(self, time_scale, settings=None):
        from ..engine import compile_fast
        from ..patch import load_patch
        patch = load_patch(self.path, overrides=self.overrides, time_scale=time_scale)
        patch.machine.check_fits(patch)
        for name, value in (settings or {}).items():
            patch.components[name].set_param("setting", value)
        if self.realism != "ideal":
            from .. import realism as real
            self.profile = real.load_profile(self.realism)
            fast = real.compile(patch, self.profile, seed=self.seed)
            patch = fast.patch
        else:
            fast = compile_fast(patch)
        self.patch, self.fast = patch, fast
        self.time_scale = float(patch.time_scale)
        self.signals = list(fast.slot_names[1:])  # the order of a record row after t
        self.index = {name: i + 1 for i, name in enumerate(self.signals)}
        self.pots = [n for n, c in patch.components.items() if c.type_name == POT]
        self.h = fast.auto_step()
        run = patch.run
        self.duration = float(run.duration)
        n = max(1, int(round(self.duration / float(run.record_interval))))
        self.interval = self.duration / n  # the run's record spacing
        self.reset()

    def set_time_scale(self, value):
        """The time-scale switch (x1 / x10): the integrators' rate is structure, so the patch
        is loaded and compiled again with the dialled settings kept; the machine is RESET."""
        allowed = tuple(float(s) for s in self.patch.machine.time_scales)
        try:
            value = float(value)
        except (TypeError, ValueError):
            raise PatchError(f"time scale {value!r} is not a number", field="time_scale") from None
        if value not in allowed:
            raise PatchError(f"time scale {value:g} is not one the machine has "
                             f"({' or '.join(f'{s:g}' for s in allowed)})", field="time_scale")
        self._load(value, self.settings())

    # -- modes ---------------------------------------------------------------------------------
    def reset(self):
        """RESET: the integrators charged to their ICs, machine time 0, lamps out."""
        if self.realism != "ideal":
            from .. import realism as real
            real.settle(self.fast.program)  # the servos settle on the (new) settings
        self.x, self.LS, rec = self.fast.start()
        self.t = 0.0
        self.last = rec[-1]
        self._over = {}
        return Frame(self.t, list(rec), self.last)

    def operate(self, n):
        """OPERATE for ``n`` record intervals (RK4 at the run's step) -> Frame of new rows."""
        rec = []
        self.t, self.x = self.fast.advance(self.t, self.x, n * self.interval, self.LS, rec, self.h)
        if rec:
            self.last = rec[-1]
        return Frame(self.t, rec, self.last)

    def steps_to(self, t_end):
        """Whole record intervals from now to machine time ``t_end`` (>= 0)."""
        return max(0, int(round((t_end - self.t) / self.interval)))

    # -- reading -------------------------------------------------------------------------------
    def value(self, signal):
        """Volts on a signal now ("A01", "A01.out", "SM1.out2")."""
        name = self.ref(signal)
        return float(self.last[self.index[name]])

    def ref(self, signal):
        try:
            comp, port = self.patch.resolve_signal(signal)
        except PatchError:
            raise PatchError(f"no signal {signal!r} in the patch", field="dvm") from None
        return f"{comp}.{port}"

    def lamps(self):
        """Overload lamps: signal -> (time over the limit so far, lit during the last step)."""
        result = self.fast.finish(self.LS, [self.last])
        out = {}
        for o in result.overloads:
            before = self._over.get(o.signal)
            out[o.signal] = (o.time_over, before is None or o.time_over > before)
        self._over = {k: v[0] for k, v in out.items()}
        return out

    def settings(self):
        return {n: float(self.patch.components[n].setting) for n in self.pots}

    # -- the pots ------------------------------------------------------------------------------
    def set_pot(self, name, value):
        """Turn a pot's dial to ``value`` (checked as the patch loader checks a setting) on the
        running program, without compiling it again. Returns the setting now."""
        comp = self.patch.components.get(name)
        if comp is None or comp.type_name != POT:
            raise PatchError(f"no pot {name!r} in the patch", file=self.path, component=name)
        value = _number(value)
        old = comp.params["setting"]
        try:
            comp.set_param("setting", value)
        except PatchError as err:
            err.file = err.file or self.path
            raise
        ns = self.fast.ns
        self.fast._build()
        if self.fast.ns is not ns:  # the structure changed: never for a pot (see module notes)
            comp.set_param("setting", old)
            self.fast._build()
            raise PatchError("turning this pot would recompile the program", component=name,
                             field="setting")
        if self.t == 0.0:  # still at RESET: the ICs may depend on it
            self.reset()
        else:
            self.last = (self.t,) + tuple(float(v) for v in self.fast.evaluate(self.t, self.x)[1:])
        return float(comp.setting)


def _number(text):
    """A dial entry: a number, or the text itself (the Param check then names what is wrong)."""
    if isinstance(text, (int, float)) and not isinstance(text, bool):
        return text
    try:
        value = float(str(text).strip())
    except ValueError:
        return text
    return value if math.isfinite(value) else text
