"""analogsim.jit: numba's start-up without importing scipy.linalg, BLAS still checked on use."""
import numpy as np
import pytest

from analogsim import jit

pytestmark = pytest.mark.skipif(jit.numba is None, reason="numba is not installed")


def test_blas_kernels_still_compile_and_agree_with_numpy():
    """A kernel calling BLAS (np.dot of matrices) is typed through numba's own BLAS check,
    which the start-up left in place, and gives numpy's product."""
    from numba.np import arraymath, linalg

    assert arraymath.ensure_blas is linalg.ensure_blas     # numba's own check, restored
    assert arraymath._HAVE_BLAS                              # scipy is installed here

    @jit.njit
    def product(a, b):
        return np.dot(a, b)

    rng = np.random.default_rng(7)
    a, b = rng.standard_normal((3, 4)), rng.standard_normal((4, 2))
    np.testing.assert_allclose(product(a, b), a @ b, rtol=1e-14, atol=1e-14)

