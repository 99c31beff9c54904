"""Compiled execution path, part 3: a batch of cases of one patch structure, one array program.

``run_batch(patches)`` runs patches of identical structure (the same components, types and
wiring, the same ``run:`` section apart from ``step``) together: every signal is a numpy
array with one entry per case, every state and lamp a 2-D array (n, case). The cases may
differ in anything that is a parameter of the generated program: pot settings, input gains,
ICs, source frequencies and amplitudes, limiter levels, open-loop gains, repop ``vary``
values (a time scale, a mode or a function generator's breakpoints is structure). Each case
gets the result its own single run would give: its own RK4 step (cases whose steps differ take
zero-length steps at the start of each record interval, which change nothing), its own lamps,
its own active sets in the algebraic loops, and with ``method: adaptive`` its own step sizes.

``BatchProgram`` is the generated program (``compiled.FastProgram``) with the batch axis;
``load_batch(path, overrides_list)`` loads one patch file once per set of ``--set`` overrides.
"""
from __future__ import annotations

from ..errors import PatchError
from .compiled import FastProgram
from .compiler import compile_patch
from .driver import has_events, integration_method


def load_batch(path, overrides_list):
    """One Patch per entry of ``overrides_list`` (parameter name -> value, as ``--set``)."""
    from ..patch import load_patch
    return [load_patch(path, overrides=dict(o or {})) for o in overrides_list]


def run_batch(patches, method=None, step=None):
    """Run patches of identical structure together; -> one Result per patch, in order."""
    return BatchProgram(patches).run(method=method, step=step)


_RUN_FIELDS = ("duration", "modes", "method", "record_interval", "repop_cycles", "hold_on",
               "rtol", "atol")


def _wiring(patch):
    return sorted((w.src, w.src_port, w.dst, w.dst_port) for w in patch.wires)


def _check_same_structure(patches):
    if not patches:
        raise PatchError("run_batch needs at least one patch")
    first = patches[0]
    names = [(n, c.type_name) for n, c in first.components.items()]
    for k, p in enumerate(patches[1:], 2):
        where = f"batch case {k} ({p.file})"
        other = [(n, c.type_name) for n, c in p.components.items()]
        if other != names:
            diff = sorted(set(other) ^ set(names)) or ["order"]
            raise PatchError(f"{where}: its components differ from case 1 ({first.file}): "
                             f"{', '.join(map(str, diff[:4]))}", file=p.file)
        if _wiring(p) != _wiring(first):
            diff = sorted(set(_wiring(p)) ^ set(_wiring(first)))[0]
            raise PatchError(f"{where}: its wiring differs from case 1: "
                             f"{diff[0]}.{diff[1]} -> {diff[2]}.{diff[3]}", file=p.file)
        for fld in _RUN_FIELDS:
            a, b = getattr(first.run, fld, None), getattr(p.run, fld, None)
            if a != b:
                raise PatchError(f"{where}: run.{fld} is {b!r}, case 1 has {a!r}; a batch "
                                 f"shares its run section (only step may differ)", file=p.file,
                                 field=f"run.{fld}")
        va, vb = first.run.repop_vary or {}, p.run.repop_vary or {}
        if sorted(va) != sorted(vb):
            raise PatchError(f"{where}: repop varies {sorted(vb)}, case 1 varies {sorted(va)}",
                             file=p.file, field="run.repop.vary")


class BatchProgram(FastProgram):
    """Patches of one structure compiled to one batch array program; ``run()`` -> [Result]."""

    use_vector = False

    def __init__(self, patches):
        patches = list(patches)
        _check_same_structure(patches)
        self.hold_on = getattr(patches[0].run, "hold_on", None)
        self._setup(patches, [compile_patch(p) for p in patches], len(patches),
                    build=not self.hold_on)

    def describe(self):
        return f"batch of {self.N} cases, one array program"

    def run(self, method=None, step=None):
        """-> one Result per case. Fixed-step RK4 runs every case at once (each with its own
        step); a patch with events (relays, corners: they fall at other instants in each case) or
        the adaptive method runs its cases one after the other, each through the driver."""
        method = integration_method(self.patches[0], method)
        why = ("hold_on" if self.hold_on else f"method {method}" if method != "rk4" else
               "events (relays, corners)" if has_events(self.program) else None)
        if why:
            out = [FastProgram(p).run(method=method, step=step) for p in self.patches]
            for r in out:
                r.path += f"; the batch ran case by case ({why})"
            return out
        return super().run(method, step)


__all__ = ["BatchProgram", "run_batch", "load_batch"]
