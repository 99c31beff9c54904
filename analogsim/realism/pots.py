"""Realistic coefficient potentiometers: loading, dial resolution, pot-set mode.

A wire-wound pot of winding resistance R, dial setting a, feeding a load R_L into a virtual
ground (an amplifier input) is a Thevenin source of ``a * in`` behind ``a (1 - a) R``; the load
divides it (research notes 3.1; Pease, "What's All This Analog Computing Stuff, Part 4")::

    out / in = a / (1 + a (1 - a) R / R_L),   1 / R_L = sum of the input conductances driven

With R = R_L and a = 0.63 this is 0.5069 ("to get 50 % ... you'd set 63 %"). The load comes from
the wiring: ``self.loads["out"]`` (filled by the compile step) counts the driven inputs in units
of a gain-1 input; a gain-1 input is ``gain1_input_ohm`` (1 Mohm, EAI-style, estimate), a gain-10
input a tenth of that. Inputs that are themselves windings (another pot's top, a servo or
resolver cup) load as a winding of R instead (``windings_load``).

The dial is read to four digits (``pot_resolution``). In pot-set mode (``pot_set``) the dial is
set with the real load connected until the loaded ratio equals the wanted coefficient c, as
the real procedure did: the dial setting solves ``a / (1 + a (1 - a) r) = c`` with r = R/R_L,
i.e. ``c r a^2 + (1 - c r) a - c = 0``, then is rounded to the dial's digits.

An ungrounded pot (bottom on ``low``) is the same Thevenin source ``low + a (in - low)`` behind
``a (1 - a) R`` (``low`` driven from a low impedance): the load divides the whole output. Pot-set
uses the grounded reading (the pot bus measures the ratio with the bottom grounded), so it
compensates an ungrounded pot's a-term but not its low-term.

``RealPot.emit`` writes the arithmetic once (expression nodes); the loaded ratio (and,
ungrounded, the dial and the load factor) are parameters of the generated program.
"""
from __future__ import annotations

import math

from ..components.potentiometer import Potentiometer


def loaded_ratio(a, r):
    """out/in of a pot at dial a, with R/R_L = r."""
    return a / (1.0 + a * (1.0 - a) * r)


def pot_set_dial(c, r):
    """The dial a whose loaded ratio is c (0 <= c <= 1) at R/R_L = r (the root in [0, 1])."""
    if r <= 0.0 or c <= 0.0 or c >= 1.0:
        return c
    cr = c * r
    b = 1.0 - cr
    # a = (-b + sqrt(b^2 + 4 c^2 r)) / (2 c r), written to avoid cancellation when cr is small
    return 2.0 * c / (b + math.sqrt(b * b + 4.0 * c * cr))


class RealPot(Potentiometer):
    """A coefficient pot with the realism effects ``pot_loading``, ``pot_resolution``,
    ``pot_set`` (each None when off). ``setting`` is the wanted coefficient; ``dial`` is what
    the dial is set to; ``ratio()`` is the loaded out/in."""

    affine = True  # out = k (low + a (in - low)): the engine may fold it into its matrices

    def __init__(self, name, params=None, machine=None, file=None, *, loading=None,
                 resolution=None, pot_set=False, extra_load=0.0):
        self.fx_loading = loading  # {"resistance_ohm", "gain1_input_ohm", ...} or None
        self.fx_digits = resolution  # int digits or None
        self.fx_pot_set = bool(pot_set)
        #: loads beyond the compile step's count (winding inputs), in gain-1-input units
        self.extra_load = float(extra_load)
        self._cache_key = None
        self._cache = None
        super().__init__(name, params, machine, file)

    def bind_wiring(self, connected):
        # The compile step adds to ``loads`` after binding: start each compile from empty so a
        # patch compiled twice (check, then run) is not loaded twice.
        self.loads = {}
        super().bind_wiring(connected)

    def load_r(self):
        """R / R_L from the wiring (0 when loading is off or the output drives nothing)."""
        if self.fx_loading is None:
            return 0.0
        units = self.loads.get("out", 0.0) + self.extra_load
        return float(self.fx_loading["resistance_ohm"]) / float(
            self.fx_loading["gain1_input_ohm"]) * units

    def _state(self):
        r = self.load_r()
        key = (self.setting, r)
        if key != self._cache_key:
            c = float(self.setting)
            a = pot_set_dial(c, r) if self.fx_pot_set else c
            if self.fx_digits is not None:
                a = round(a, int(self.fx_digits))
                a = min(max(a, 0.0), 1.0)
            self._cache = (a, 1.0 / (1.0 + a * (1.0 - a) * r))
            self._cache_key = key
        return self._cache

    @property
    def dial(self):
        """The dial setting (after pot-set and rounding)."""
        return self._state()[0]

    def ratio(self):
        a, k = self._state()
        return a * k

    def emit(self, ctx):
        a, k = self._state()
        top = ctx.u("in")
        if self.grounded:
            return [ctx.param("setting", a * k) * top]
        low = ctx.u("low")
        return [ctx.param("load", k) * (low + ctx.param("setting", a) * (top - low))]

    def static_values(self):
        label = f"{self.dial:.{self.machine.pot_digits}f}"
        return label if self.grounded else label + " ungnd"
