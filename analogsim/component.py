"""The contract between the engine and every machine component.

The engine knows nothing of component kinds. A component declares

* ``inputs`` and ``outputs``: tuples of port names (pathsim-style labels);
* ``feedthrough``: the input ports that reach an output within the same instant (no state in
  between). The compile step builds its algebraic-loop graph from these alone;
* ``nstates``: how many state variables it owns (0 for memoryless parts);
* ``limits``: output port -> limit in volts, for every output that is an amplifier output and
  therefore saturates at the reference (the engine clips and lamps the overload);
* ``state_limits``: per-state (lo, hi) bounds for states that are amplifier outputs (an
  integrator's capacitor cannot charge past the amplifier's swing);
* ``mode_controlled``: True when its states obey the machine's mode switches (RESET sets them
  from ``reset_state``, HOLD freezes them); servo and other states run in every mode;
* ``resources``: what it uses of the machine (``{"amplifier": 1, "integrator": 1}``), for the
  inventory check against the machine description.

Its arithmetic is written once, as expression nodes (``analogsim/engine/expr.py``):

* ``emit(ctx)``: one node per output port, before limiting (the engine applies ``limits``, so
  that every overload is seen), built from what ``ctx`` hands out: ``ctx.u(port)`` (an input;
  the constant 0 when no cord reaches it), ``ctx.wired(port)``, ``ctx.x(j)`` (a state),
  ``ctx.t`` (machine time), ``ctx.param(key, value)`` (a setting that may differ between the
  cases of a batch: pot settings, ICs, source amplitudes, input gains under ``"gain:<port>"``;
  its bounds are the declared ones of ``PARAMS[key]``), ``ctx.const(value)`` (a structural
  number: the reference, time scales), ``ctx.array(values)``, python operators
  (``+ - * / %``, comparisons, ``& | ~``) and ``ctx.fn(name, *args)``, ``ctx.where``,
  ``ctx.clip``, ``ctx.interp``. Nodes have no truth value: never ``if`` on one;
* ``emit_deriv(ctx)``: one node per state, the state derivative (machine seconds);
* ``emit_reset(ctx)``: one node per state, the value RESET (IC) drives it to.

From these nodes the base class derives ``output(t, u, x)``, ``deriv(t, u, x)`` and
``reset_state(t, u, x)`` (bdsim's contract; ``u`` indexable by input-port position, ``x`` by
state position, both may carry a trailing batch axis), the compiled path its generated code,
the matrix form its rows and the bounds analysis its intervals. The nodes are built once and
kept (``expressions``); ``set_param``, ``bind_wiring`` and ``invalidate`` rebuild them.

A component without templates (a template returning ``None``) writes ``output``/``deriv``/
``reset_state`` itself; the compiled path then calls them with the batch axis. Also:

* ``affine``: output (and rates) affine in inputs and states with fixed coefficients, so the
  compiled path may take the component as rows of a matrix;
* ``linear_inputs``: the input ports in which all its outputs are jointly affine when the other
  inputs are held (a summer's inputs, a pot's, a multiplier's cups but not its shaft). An
  algebraic loop that enters each member only through such ports is solved exactly (linear).

Events (``engine/driver.py``), optional:

* ``relay_states`` and ``switching(t, u, x)``: states that are relay positions (+1/-1, no
  rate) and one switching function per relay; the driver throws a relay at the located instant
  its switching function changes sign against the relay's position (a comparator);
* ``kinks(t, u, x)``: corner functions, zero where the output has a corner (a limiter's
  limits, a function generator's breakpoints): the driver takes each step only up to the
  instant one changes sign, so no step straddles a corner;
* ``rate_gate``: (input port, factor high, factor low): the (affine) rates are multiplied by
  the first factor when that input reads > 0, else by the second (electronic mode control);
  ``reset_levels``: the levels (True high, False low) whose throw re-sets the state from
  ``reset_state`` at the instant of the throw.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from . import defaults
from .errors import PatchError


@dataclass(frozen=True)
class Param:
    """One settable parameter of a component, as it appears in a patch file."""

    kind: str  # "float", "int", "str", "bool", "floats" (list of numbers), "gains" (port->gain),
    #            "modes" (logic level high/low -> one of ``choices``)
    default: Any = None
    required: bool = False
    lo: float | None = None
    hi: float | None = None
    choices: tuple | None = None
    doc: str = ""

    def check(self, value, *, component, field_name):
        """Return ``value`` converted to the parameter's kind, or raise a one-line PatchError."""
        def bad(msg):
            raise PatchError(msg, component=component, field=field_name)

        if self.kind == "float" or self.kind == "int":
            if isinstance(value, bool) or not isinstance(value, (int, float)):
                bad(f"expected a number, got {value!r}")
            if not math.isfinite(value):
                bad(f"expected a finite number, got {value!r}")
            if self.kind == "int":
                if float(value) != int(value):
                    bad(f"expected a whole number, got {value!r}")
                value = int(value)
            else:
                value = float(value)
            if self.lo is not None and value < self.lo:
                bad(f"{value!r} is below the least allowed value {self.lo!r}")
            if self.hi is not None and value > self.hi:
                bad(f"{value!r} is above the greatest allowed value {self.hi!r}")
        elif self.kind == "str":
            if not isinstance(value, str):
                bad(f"expected text, got {value!r}")
        elif self.kind == "bool":
            if not isinstance(value, bool):
                bad(f"expected true or false, got {value!r}")
        elif self.kind == "floats":
            if not isinstance(value, (list, tuple)) or not value:
                bad(f"expected a list of numbers, got {value!r}")
            out = []
            for v in value:
                if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
                    bad(f"expected a list of finite numbers, got {value!r}")
                out.append(float(v))
            value = out
        elif self.kind == "gains":
            if not isinstance(value, dict):
                bad(f"expected a mapping of input port to gain, got {value!r}")
        elif self.kind == "modes":  # logic level -> mode (electronic mode control)
            if not isinstance(value, dict) or not value or \
                    not set(value) <= {"high", "low"}:
                bad(f"expected a mapping of high and/or low to a mode, got {value!r}")
            out = {}
            for level, mode in value.items():
                mode = str(mode).upper()
                if mode not in self.choices:
                    bad(f"{level}: {value[level]!r} is not one of {', '.join(self.choices)}")
                out[level] = mode
            return out
        if self.choices is not None and value not in self.choices:
            bad(f"{value!r} is not one of {', '.join(map(str, self.choices))}")
        return value


@dataclass
class MachineContext:
    """What a component may know of the machine it is patched on (from the description)."""

    v_ref: float = defaults.V_REF
    gains: tuple = defaults.AMPLIFIER_GAINS
    amplifier_inputs: int = defaults.AMPLIFIER_INPUTS
    high_gain: float = defaults.HIGH_GAIN
    pot_digits: int = defaults.POT_DIGITS
    servo_cups: int = defaults.SERVO_MULTIPLIER_CUPS
    resolver_cups: int = defaults.RESOLVER_SPARE_CUPS
    time_scales: tuple = (1.0, 10.0)
    time_scale: float = 1.0  # the machine's time-scale switch for this run
    extra: dict = field(default_factory=dict)


class Component:
    """Base of all machine components. Subclasses set the class attributes and ``_setup``."""

    #: Name of the component type in a patch file (``type: summer``).
    type_name: str = ""
    #: Parameters a patch may set: name -> Param.
    PARAMS: dict[str, Param] = {}
    #: Machine resources used (inventory): resource name -> count.
    resources: dict[str, int] = {}
    #: Which output port a bare ``A12`` in a wire means, and which input a bare destination means.
    default_output: str = "out"
    default_input: str = "in"

    nstates: int = 0
    mode_controlled: bool = False
    #: True when ``output`` (and ``deriv``, for a stateful component) is affine in the inputs
    #: and states at all times, with coefficients fixed by the settings: summers, inverters,
    #: high-gain amplifiers, pots, the reference, integrators. The compiled path then folds the
    #: component into the patch's matrices (``engine/vector.py``). A subclass that overrides
    #: ``output`` or ``deriv`` must declare it again to stay affine.
    affine: bool = False

    def __init__(self, name: str, params: dict | None = None, machine: MachineContext | None = None,
                 file: str | None = None):
        self.name = name
        self.machine = machine or MachineContext()
        params = dict(params or {})
        self.params = {}
        for key, value in params.items():
            if key not in self.PARAMS:
                known = ", ".join(sorted(self.PARAMS)) or "none"
                raise PatchError(f"unknown parameter {key!r} for a {self.type_name} (known: {known})",
                                 file=file, component=name, field=key)
        for key, spec in self.PARAMS.items():
            if key in params:
                try:
                    self.params[key] = spec.check(params[key], component=name, field_name=key)
                except PatchError as err:
                    err.file = file
                    raise PatchError(err.message, file=file, component=name, field=key) from None
            elif spec.required:
                raise PatchError(f"a {self.type_name} needs {key!r}", file=file, component=name,
                                 field=key)
            else:
                self.params[key] = spec.default
        self.file = file
        self.inputs: tuple[str, ...] = ()
        self.outputs: tuple[str, ...] = ()
        self.feedthrough: frozenset[str] = frozenset()
        self.limits: dict[str, float] = {}
        self.state_limits: tuple[tuple[float, float], ...] = ()
        #: The output port each limited state drives (its overload lamp), one per state.
        self.state_outputs: tuple[str, ...] = ()
        #: Input conductances (1/ohm, relative to a 1-megohm gain-1 input) loading each output:
        #: filled by the compile step from the wiring, for the loading models of later issues.
        self.loads: dict[str, float] = {}
        self.connected: frozenset[str] = frozenset()
        #: Inputs in which every output is jointly affine (see the module notes; compiled path).
        self.linear_inputs: frozenset[str] = frozenset()
        self.wired = False  # bind_wiring called: an input without a cord reads ground
        self._exprs, self._evals = {}, {}
        self._setup()
        self.index = {p: i for i, p in enumerate(self.inputs)}

    # -- to be provided by subclasses ---------------------------------------------------------
    def _setup(self):
        """Set ``inputs``, ``outputs``, ``feedthrough``, ``limits`` from ``self.params``."""
        raise NotImplementedError

    def output(self, t, u, x):
        """Output values (one per output port, before limiting) at time t (from ``emit``)."""
        ev = self._evals.get("o") or self._evaluator("o")
        if ev is None:
            raise NotImplementedError(f"{type(self).__name__} has neither emit nor output")
        return ev(t, u, x)

    def deriv(self, t, u, x):
        """State derivative (machine seconds) when ``nstates`` > 0 (from ``emit_deriv``)."""
        ev = self._evals.get("d") or self._evaluator("d")
        return np.zeros(self.nstates) if ev is None else ev(t, u, x)

    def reset_state(self, t, u, x):
        """The state the RESET (IC) mode drives this component to, given its inputs (from
        ``emit_reset``)."""
        ev = self._evals.get("r") or self._evaluator("r")
        return x if ev is None else ev(t, u, x)

    def initial_state(self):
        """State before any mode has been applied."""
        return np.zeros(self.nstates)

    # -- templates: the arithmetic as expression nodes (see the module notes) ----------------
    def emit(self, ctx):
        """One node per output port, before limiting; None: ``output`` is written instead."""
        return None

    def emit_deriv(self, ctx):
        """One node per state: the state derivative."""
        return None

    def emit_reset(self, ctx):
        """One node per state: the RESET (IC) value."""
        return None

    def expressions(self, kind):
        """The nodes of ``emit`` ("o"), ``emit_deriv`` ("d") or ``emit_reset`` ("r"), built
        once (None: no template)."""
        got = self._exprs.get(kind, False)
        if got is False:
            from .engine.expr import Context, node
            built = {"o": self.emit, "d": self.emit_deriv, "r": self.emit_reset}[kind](
                Context(self))
            got = self._exprs[kind] = None if built is None else tuple(map(node, built))
        return got

    def _evaluator(self, kind):
        ev = self._evals.get(kind, False)
        if ev is False:
            from .engine.expr import Evaluator
            nodes = self.expressions(kind)
            ev = self._evals[kind] = None if nodes is None else Evaluator(nodes, kind != "o")
        return ev

    def invalidate(self):
        """Settings changed: the nodes are built again on next use."""
        self._exprs, self._evals = {}, {}

    def bind_wiring(self, connected):
        """Called once the wiring is known with the set of input ports that have a cord.

        Stores ``self.connected`` and calls ``check_wiring``, where a component refuses wiring
        it cannot work with (an integrator with no IC, a resolver missing a component input)
        through ``self.fail``. Unconnected inputs read ground (0 V).
        """
        self.connected = frozenset(connected)
        self.wired = True
        self.invalidate()
        self.check_wiring()

    def check_wiring(self):
        """Raise (``self.fail``) if the cords present cannot work; default accepts anything."""

    def rate_hint(self):
        """Fastest rate (1/machine-second) its states can move at; the engine sizes RK4 steps
        from the largest of these. Integrators return their time scale times the sum of their
        connected input gains; memoryless parts return 0."""
        return 0.0

    def set_param(self, key, value):
        """Change one setting between runs (rep-op, sweeps): checked like the patch value."""
        if key not in self.PARAMS:
            self.fail(f"unknown parameter {key!r} for a {self.type_name}", field=key)
        self.params[key] = self.PARAMS[key].check(value, component=self.name, field_name=key)
        self._setup()
        self.index = {p: i for i, p in enumerate(self.inputs)}
        self.invalidate()
        self.check_wiring()

    # -- helpers ------------------------------------------------------------------------------
    def fail(self, message, field=None):
        """Raise the one-line error for a bad setting of this component."""
        raise PatchError(message, file=self.file, component=self.name, field=field)

    def check_gain(self, port, gain):
        if not any(abs(gain - g) < 1e-12 for g in self.machine.gains):
            allowed = " or ".join(f"{g:g}" for g in self.machine.gains)
            self.fail(f"gain {gain:g} on input {port} is not one the machine has ({allowed})",
                      field="gains")
        return float(gain)

    def amplifier_limits(self, *ports):
        """Every named output is an amplifier output limiting at the machine reference."""
        return {p: self.machine.v_ref for p in ports}

    def static_values(self):
        """Describe the component for check/draw: a short label of its settings."""
        return ""

    def __repr__(self):
        return f"<{self.type_name} {self.name}>"


#: type name -> class; filled by ``register``.
REGISTRY: dict[str, type[Component]] = {}


def register(cls):
    """Class decorator: make a component type available to patch files."""
    if not cls.type_name:
        raise TypeError(f"{cls.__name__} has no type_name")
    REGISTRY[cls.type_name] = cls
    return cls


def component_class(type_name):
    """The class for a patch-file type name, importing the component families on first use."""
    from . import components  # noqa: F401  (registers every family)
    return REGISTRY.get(type_name)
