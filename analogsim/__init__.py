"""analogsim: an emulated EAI PACE 231-R analog computer.

From Python (notebooks)::

    import analogsim
    patch = analogsim.load("patches/examples/oscillator.yaml", set={"omega": 2})
    report = analogsim.check(patch)          # inventory, loops, static check
    result = analogsim.run(patch)            # traces as numpy arrays
    x = result.signal("I01")                 # volts
"""
from .errors import AnalogsimError, LoopError, MachineError, PatchError, RunError

__version__ = "0.1.0"


def load(path, set=None):  # noqa: A002  (the CLI's --set)
    """Load and validate a patch file; ``set`` overrides named parameters."""
    from .patch import load_patch
    return load_patch(path, overrides=set)


def compile(patch, fast=False):  # noqa: A001
    """Compile a loaded patch to a Program (graph, loops, order, state layout); ``fast``: to
    a FastProgram (one generated array program, the same ``run``)."""
    from .engine import compile_fast, compile_patch
    return compile_fast(patch) if fast else compile_patch(patch)


def check(patch):
    """Inventory against the machine, algebraic loops, and the static check (RESET values)."""
    from .checking import check_patch
    return check_patch(patch)


def run(patch, method=None, step=None, fast=True, budget=None):
    """Compile and run a patch; returns a Result (``result.t``, ``result.signal(name)``).
    ``fast=False`` runs the reference (component-by-component) path. ``budget``: a
    ``analogsim.budget.Budget`` (limits, wall clock); the default limits apply without one,
    checked before anything is allocated."""
    from .budget import Budget
    budget = budget or Budget()
    budget.check_run(patch, method, step)
    from .engine.stability import mark  # a regenerative high-gain loop lamps its amplifier
    return mark(budget.run(compile(patch, fast=fast), method=method, step=step))


def run_batch(patches, method=None, step=None):
    """Run patches of one structure (different settings) together; one Result per patch."""
    from .engine import run_batch as _run_batch
    return _run_batch(patches, method=method, step=step)


__all__ = ["load", "compile", "check", "run", "run_batch", "AnalogsimError", "PatchError", "MachineError",
           "LoopError", "RunError"]
