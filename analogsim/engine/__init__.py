"""The engine: ``compile_patch`` (validate wiring, graph, loops, order, state) gives the
reference backend ``Program``; ``compile_fast`` the generated one (``FastProgram``, with the
matrix form of ``vector.py``); ``run_batch`` runs patches of one structure together. Every
backend only evaluates; ``driver.Driver`` runs them all (modes, steps, events, lamps, records).
It reads only the component contract."""
from .batch import BatchProgram, load_batch, run_batch
from .compiled import FastProgram, compile_fast
from .compiler import compile_patch, describe_loops
from .result import Overload, Printout, Result
from .runner import Program

__all__ = ["compile_patch", "compile_fast", "describe_loops", "Program", "FastProgram",
           "BatchProgram", "run_batch", "load_batch", "Result", "Overload", "Printout"]
