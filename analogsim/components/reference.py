"""The machine reference supply."""
from __future__ import annotations

from ..component import Component, register


@register
class Reference(Component):
    """The +-reference supply of the PACE 231-R (the machine unit, nominally +-100 V).

    On the real machine the reference is a regulated supply brought out to the patch panel as
    +REF and -REF; every constant in a problem is taken from it through a coefficient pot.
    Equations: ``pos = +v_ref``, ``neg = -v_ref``. It has no inputs and is not an amplifier
    output, so it carries no limits and uses no inventory.
    """

    type_name = "reference"
    affine = True
    PARAMS = {}
    resources = {}
    default_output = "pos"
    default_input = None

    def _setup(self):
        self.inputs = ()
        self.outputs = ("pos", "neg")
        self.feedthrough = frozenset()
        self.limits = {}
        self.state_limits = ()
        self.resources = {}

    def emit(self, ctx):
        v = self.machine.v_ref
        return [ctx.const(v), ctx.const(-v)]

    def static_values(self):
        return f"\u00b1{self.machine.v_ref:g} V"
