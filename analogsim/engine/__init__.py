"""The engine: ``compile_patch`` (validate wiring, graph, loops, order, state) and
``Program.run`` (integrate, record). It reads only the component contract."""
from .compiler import compile_patch, describe_loops
from .result import Overload, Printout, Result
from .runner import Program

__all__ = ["compile_patch", "describe_loops", "Program", "Result", "Overload", "Printout"]
