"""Scaling as a tool: equations in problem units -> a scaled patch for the PACE 231-R, and
scalings compared on the machine (docs/scaling.md).

* ``factors``: the one scaling (series, scale factors, pot x gain, time scale, recovery);
* ``builder``: the patch builder (dicts and lists dumped with yaml.safe_dump);
* ``problem``: problem files (equations parsed safely into polynomial form; the digital answer);
* ``circuit``: a scaled problem realised as components and cords;
* ``scale``: the methods (bounds, prerun, optimise) and the scaling sheet;
* ``compare``: the same problem under several scalings, run and compared.
"""
from .factors import (SERIES, Coefficient, Recovery, ScalingError, TimeScale, choose_time_scale,
                      coefficient, gain_and_setting, nice_ceil, nice_floor, scale_factor)
from .problem import Problem, ProblemError, load_problem, load_problem_text
from .scale import METHODS, Scaled, scale_problem

__all__ = ["SERIES", "Coefficient", "Recovery", "ScalingError", "TimeScale",
           "choose_time_scale", "coefficient", "gain_and_setting", "nice_ceil", "nice_floor",
           "scale_factor", "Problem", "ProblemError", "load_problem", "load_problem_text",
           "METHODS", "Scaled", "scale_problem"]
