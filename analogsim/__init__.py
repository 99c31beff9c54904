"""analogsim: an emulated EAI PACE 231-R analog computer.

From Python (notebooks)::

    import analogsim
    patch = analogsim.load(analogsim.example_path("oscillator"), set={"omega": 2})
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


def loads(source, set=None):  # noqa: A002
    """Load a patch from YAML text or from a mapping with the keys of a patch file."""
    from .notebook import loads as _loads
    return _loads(source, set=set)


def compile_fast(patch):
    """Compile a loaded patch to a FastProgram: one generated array program (the path
    ``analogsim run`` and the mooring commands use); ``run()`` gives the same Result as the
    reference ``compile(patch).run()``."""
    from .engine import compile_fast as _compile_fast
    return _compile_fast(patch)


def example_path(name):
    """The installed file of an example patch (``"spring_mass"``, ``"mooring/static_10seg"``)."""
    from .examples import example_path as _example_path
    return _example_path(name)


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


__all__ = ["load", "loads", "compile", "compile_fast", "example_path", "check", "run", "run_batch", "AnalogsimError", "PatchError", "MachineError",
           "LoopError", "RunError"]
