"""``analogsim check``: what the programmer checks before the first run.

* the inventory: each resource the patch uses against the machine description;
* the algebraic loops patched on purpose (members of each);
* the static check: every amplifier output in RESET (IC) at t = 0, the values programmers
  computed by hand and read back on the DVM to prove the patch; then every other output
  (pots, servo-multiplier and resolver cups, comparators, sources);
* warnings: a component wired to nothing, a ``hold_on`` comparator already at +100 V at
  t = 0, names off the machine's numbering.
"""
from __future__ import annotations

from dataclasses import dataclass, field


@dataclass
class CheckReport:
    inventory: list  # [(resource, used, available)]
    fits: bool
    loops: list  # [str]
    static: dict  # "A01.out" -> volts in RESET, every limited (amplifier) output
    overloaded: list = field(default_factory=list)  # signals beyond the limit in RESET
    other: dict = field(default_factory=dict)  # every other output in RESET: pots, servo
    #                                            cups, resolver outputs, comparators, sources
    warnings: list = field(default_factory=list)  # [str]: not errors, but likely mistakes
    regenerative: list = field(default_factory=list)  # engine.stability.Regeneration

    def lines(self):
        out = ["Inventory (used / machine):"]
        for res, used, avail in self.inventory:
            mark = "" if avail is None or used <= avail else "   <-- does not fit"
            avail_s = "-" if avail is None else str(avail)
            pct = f" ({100.0 * used / avail:5.1f} %)" if avail else ""
            out.append(f"  {res:<20s} {used:5d} / {avail_s:>5s}{pct}{mark}")
        out.append("Algebraic loops: " + (str(len(self.loops)) if self.loops else "none"))
        for i, loop in enumerate(self.loops, 1):
            out.append(f"  loop {i}: {loop}")
        for r in self.regenerative:
            out.append(f"  OVERLOAD (regenerative loop) {r.text()}")
        out.append("Static check (RESET, t = 0), volts:")
        for name, v in self.static.items():
            flag = "   OVERLOAD" if name in self.overloaded else ""
            out.append(f"  {name:<16s} {v:+10.4f}{flag}")
        if self.other:
            out.append("Static check, the other outputs (pots, servo and resolver cups, "
                       "comparators, sources), volts:")
            for name, v in self.other.items():
                out.append(f"  {name:<16s} {v:+10.4f}")
        if self.warnings:
            out.append(f"Warnings: {len(self.warnings)}")
            out += [f"  {w}" for w in self.warnings]
        return out


def check_patch(patch):
    """Run the checks on a loaded patch (does not refuse a patch that does not fit: the
    caller decides; ``fits`` says)."""
    from .engine import compile_patch, describe_loops

    rows = patch.machine.inventory(patch)
    fits = all(avail is None or used <= avail for _, used, avail in rows)
    program = compile_patch(patch)
    values = program.static_check()
    limited = {}
    for b in program.blocks:
        for port, lim in zip(b.comp.outputs, b.limits):
            limited[f"{b.name}.{port}"] = lim
    static = {k: v for k, v in values.items() if k in limited and limited[k] != float("inf")}
    reference = {n for n, c in patch.components.items() if c.type_name == "reference"}
    other = {k: v for k, v in values.items()
             if k not in static and k.split(".")[0] not in reference}
    raw = {n: float(program.raw[i]) for i, n in enumerate(program.slot_names) if i}
    overloaded = [k for k in static if abs(raw[k]) > limited[k]]
    warnings = list(getattr(patch, "warnings", None) or [])
    wired = {w.src for w in patch.wires} | {w.dst for w in patch.wires}
    for name in patch.components:
        if name not in wired and name not in reference:
            warnings.append(f"{name} is wired to nothing (no cord in or out)")
    hold_on = getattr(patch.run, "hold_on", None)
    if hold_on:
        comp = patch.components[hold_on]
        port = "state" if "state" in comp.outputs else comp.default_output
        state = values.get(f"{hold_on}.{port}", 0.0)
        if state > 0.0:
            warnings.append(f"run.hold_on: {hold_on} is already at {state:+.0f} V at t = 0 "
                            f"(RESET); HOLD fires when it turns to +100 V, so it never will "
                            f"unless it first turns back")
    return CheckReport(rows, fits, describe_loops(program), static, overloaded, other,
                       warnings, list(getattr(patch, "regenerative", None) or []))
