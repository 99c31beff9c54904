"""The engine: ``compile_patch`` (validate wiring, graph, loops, order, state) and
``Program.run`` (integrate, record). It reads only the component contract.

``compile_fast`` turns the same compiled Program into one generated array program
(``FastProgram``, same ``run``); ``run_batch`` runs patches of one structure together."""
from .batch import BatchProgram, load_batch, run_batch
from .compiled import FastProgram, compile_fast
from .compiler import compile_patch, describe_loops
from .result import Overload, Printout, Result
from .runner import Program

__all__ = ["compile_patch", "compile_fast", "describe_loops", "Program", "FastProgram",
           "BatchProgram", "run_batch", "load_batch", "Result", "Overload", "Printout"]
