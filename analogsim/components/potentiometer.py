"""Coefficient potentiometers (attenuators)."""
from __future__ import annotations

from ..component import Component, Param, register


@register
class Potentiometer(Component):
    """A coefficient potentiometer (attenuator) of the PACE 231-R.

    On the real machine this is a ten-turn wire-wound potentiometer with a turns-counting dial
    read to four decimal digits (0.0000 .. 1.0000), set by hand or by the servo-set
    attenuator system. Its top is driven from ``in``; the bottom of the winding is either tied to
    ground (``grounded: true``, the usual case) or brought out to ``low`` (an ungrounded pot).
    Equations, with *a* the setting::

        grounded:    out = a * in
        ungrounded:  out = low + a * (in - low)

    A pot is a passive divider, not an amplifier: its output has no limits.

    Loading hook: the divider ratio is taken from ``ratio()``, which is ideal here (the dial
    setting). A loaded pot with winding resistance R feeding a load R_L into a virtual ground
    gives ``a / (1 + a (1 - a) R / R_L)``; a later issue overrides ``ratio()`` using
    ``self.loads`` (load conductances of the output, filled by the compile step).
    """

    type_name = "pot"
    affine = True
    PARAMS = {
        "setting": Param("float", required=True, lo=0.0, hi=1.0,
                         doc="dial setting a, 0.0000 .. 1.0000"),
        "grounded": Param("bool", default=True,
                          doc="true: bottom of the winding grounded; false: bottom on input low"),
    }
    resources = {}
    default_output = "out"
    default_input = "in"

    def _setup(self):
        self.setting = self.params["setting"]
        self.grounded = self.params["grounded"]
        self.inputs = ("in", "low")
        self.outputs = ("out",)
        self.feedthrough = frozenset({"in", "low"})
        self.linear_inputs = frozenset({"in", "low"})
        self.limits = {}
        self.state_limits = ()
        self.resources = {}

    @property
    def setting(self):
        """The dial setting a (set directly by a trim: the nodes are built again)."""
        return self._setting

    @setting.setter
    def setting(self, value):
        self._setting = value
        self.invalidate()

    def check_wiring(self):
        if self.grounded and "low" in self.connected:
            self.fail("a cord goes to .low of a grounded pot; set grounded: false to use the "
                      "low end", field="low")

    def ratio(self):
        """Effective divider ratio out/in (ideal: the dial setting; loading hooks in here)."""
        return self.setting

    def emit(self, ctx):
        a = ctx.param("setting", self.ratio())
        top = ctx.u("in")
        if self.grounded:
            return [a * top]
        low = ctx.u("low")
        return [low + a * (top - low)]

    def static_values(self):
        label = f"{self.setting:.{self.machine.pot_digits}f}"
        return label if self.grounded else label + " ungnd"
