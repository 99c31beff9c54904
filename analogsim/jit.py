"""numba's start-up, once per process, for every compiled loop of analogsim.

The engine's native intervals (:mod:`analogsim.engine.native`) and the mooring pre-run
(:mod:`analogsim.mooring.native`) import numba from here, so a process pays numba's start-up
once and at its cheapest. numba is the field's standard JIT for numeric Python; where it is not
installed, ``numba`` and ``njit`` are None and each caller keeps its numpy path.

The one thing done beyond ``import numba``: numba's first compile or cache load in a process
imports ``numba.np.arraymath``, which asks at import time whether BLAS is there by importing
``scipy.linalg`` (about 0.3 s of CPU, most of the start-up of a run that loads its machine code
from the disk cache, and none of analogsim's kernels calls BLAS). :func:`_defer_blas_check`
makes that import-time question "is scipy installed" (``importlib.util.find_spec``, the same
answer without importing it); numba's own check, which imports scipy's BLAS and checks its
integer width, runs unchanged whenever a kernel that uses BLAS is compiled
(``numba.np.linalg`` calls it for every BLAS and LAPACK function it types). Where numba's
internals are not as expected (another numba version), nothing is changed.
"""
from __future__ import annotations

import importlib.util
import sys

try:
    import numba
except ImportError:  # pragma: no cover - where numba is missing
    numba = None
    njit = None
else:
    njit = numba.njit


def _defer_blas_check():
    """Answer numba.np.arraymath's import-time BLAS probe without importing scipy.linalg."""
    if numba is None or "numba.np.arraymath" in sys.modules:
        return
    try:
        from numba.np import linalg
    except ImportError:  # pragma: no cover - another numba layout: leave it be
        return
    ensure_blas = getattr(linalg, "ensure_blas", None)
    if ensure_blas is None:  # pragma: no cover
        return

    def scipy_installed():
        if importlib.util.find_spec("scipy") is None:
            raise ImportError("scipy 0.16+ is required for linear algebra")

    linalg.ensure_blas = scipy_installed
    try:
        import numba.np.arraymath as arraymath
    finally:
        linalg.ensure_blas = ensure_blas
    if getattr(arraymath, "ensure_blas", None) is scipy_installed:
        arraymath.ensure_blas = ensure_blas


_defer_blas_check()
