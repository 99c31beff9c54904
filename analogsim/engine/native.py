"""Compiled execution path, part 4: the native backend (numba), whole RK4 intervals in one call.

The matrix form (``engine/vector.py``) evaluates a patch as ``z = [1, x, nonlinear outputs]``,
the nonlinear components level by level on their own scalar templates, then the rates and the
limited outputs as one product ``M @ z``. Run from Python, every RK stage is a few numpy calls
on small arrays, and their overhead (tens of microseconds) is the whole cost. Here the same
evaluation is written out as one numba function per circuit structure, and the RK4 segment
(stages, steps, the record grid, the lamps of limiting nonlinear outputs, the within-limits
watch that hands over to the scalar program) runs natively around it: one call per segment.
The method is the driver's tableau (``driver.RK4``), passed in as arrays: RK4 exists once.

Interface: ``build(vec)`` takes the evaluation as data - the levels' code
(``VectorPath.level_code``, rendered from the components' nodes, written out by
``vector.level_text``), their slices of ``z`` and the matrices - and returns a
:class:`NativeSegment` whose ``segment(t0, grid, m, x, P, LS, rec, hold)`` runs whole record
intervals (the driver's ``interval_kernel`` protocol), or None (``last_why`` says why: numba
not installed, a template needing a Python helper, a cache that cannot be written).

What is structure and what is data: the generated text holds only the levels' expressions (the
component types and their wiring); every matrix (pot settings, gains of the affine part, the
eliminated loops), the parameters ``P`` (pot settings, source amplitudes, ICs), the thresholds
and the tableau are arrays passed in. The text is kept as ``<cache>/native/circuit_<hash of
the text>.py`` (``ANALOGSIM_CACHE``, default ``~/.cache/analogsim``; rewritten only when it
differs, so that numba's machine code beside it stays valid) and compiled with
``@njit(cache=True)``: a second run of the same circuit structure, in any process, pays no
compile time.
"""
from __future__ import annotations

import hashlib
import importlib.util
import sys
from pathlib import Path

import numpy as np

from .. import defaults, fileio
from ..jit import numba  # numba's start-up, shared with the mooring pre-run (None: not installed)
from .driver import RK4, lamp_step
from .vector import level_text

#: the segment kernel, the same for every circuit: appended to each circuit's generated
#: levels (numba compiles and caches the pair as one module). ``Sc``: the signal rows S as
#: CSR (the levels read their inputs from it, the records are its product); ``LA``: the lamp
#: record, rows peak (in threshold units), first time, time over, previous |raw| (volts) of
#: every limited output (only the nonlinear ones, ``nlk``, change here but the peak).
_KERNEL = '''
@njit(cache=True, nogil=True)
def _rates(t, xx, z, P, Sc, Mc, r, mask, d, a, LA, peak, nlk, nl_mask):
    """The rates into d, |limited outputs| (in threshold units) into a; -> ok (False: a
    linear output near its limit or a NaN: hand over)."""
    ns = xx.shape[0]
    z[1:1 + ns] = xx
    _levels(t, z, P, Sc)
    _csr(Mc, z, r)
    allin = True
    for j in range(ns):
        d[j] = r[j] * mask[j]
    for k in range(a.shape[0]):
        v = abs(r[ns + k])
        a[k] = v
        if peak and (v != v or v > LA[0, k]):
            LA[0, k] = v
        allin = allin and v <= 1.0
    if allin:
        return True
    for k in range(a.shape[0]):
        if not a[k] <= 1.0 and (not nl_mask[k] or a[k] != a[k]):
            return False
    for k in nlk:
        if not a[k] <= 1.0 and LA[1, k] != LA[1, k]:
            LA[1, k] = t
    return True


@njit(cache=True, nogil=True)
def segment(t0, grid, m, x0, P, Sc, Mc, nz, LA, nlk, scale, nl_mask, wx, lo, hi, mask, last,
            TA, TB, TC):
    """The tableau's steps over the record grid, m per interval, while within limits.
    -> (t, x, done, records (done, nslot): t, then every signal from slot 1); the lamps LA
    and the last |raw| in place."""
    ns, nst = x0.shape[0], TB.shape[0]
    z = np.zeros(nz)
    z[0] = 1.0
    r = np.empty(ns + LA.shape[1])
    x, xs, xt = x0.copy(), x0.copy(), np.empty(ns)
    ks = np.empty((nst, ns))
    sv = np.empty_like(LA)
    rec = np.empty((grid.shape[0], Sc[0].shape[0] - 1))
    t = tp = t0
    good = _rates(t, x, z, P, Sc, Mc, r, mask, ks[0], last, LA, False, nlk, nl_mask) and \\
        _inside(x, wx, lo, hi)
    done = 0
    while good and done < grid.shape[0]:
        tg = grid[done]
        hs = (tg - tp) / m
        xs[:] = x
        sv[:, :] = LA
        for _ in range(m):
            for k in range(last.shape[0]):  # the first stage's lamp: the step point's values
                if last[k] != last[k] or last[k] > LA[0, k]:
                    LA[0, k] = last[k]
            for i in range(1, nst + 1):     # the stages, then the new state (i == nst)
                w = TA[i] if i < nst else TB
                xt[:] = x
                for q in range(i):
                    if w[q] != 0.0:
                        c = hs * w[q]
                        for j in range(ns):
                            xt[j] += c * ks[q, j]
                if i < nst:
                    good = _inside(xt, wx, lo, hi) and _rates(
                        t + TC[i] * hs, xt, z, P, Sc, Mc, r, mask, ks[i], last, LA, True, nlk,
                        nl_mask)
                    if not good:
                        break
            if not good:
                break
            t1 = t + hs
            good = _rates(t1, xt, z, P, Sc, Mc, r, mask, ks[0], last, LA, False, nlk,
                          nl_mask) and _inside(xt, wx, lo, hi)
            if not good:
                break
            for k in nlk:
                an = last[k] * scale[k]
                if an > scale[k] or LA[3, k] > scale[k]:
                    LA[2, k], LA[1, k] = _lstep(an, LA[3, k], scale[k], t, t1, LA[2, k],
                                                LA[1, k])
                LA[3, k] = an
            t = t1
            x[:] = xt
        if not good:                        # the interval from its start on the driver's path
            t = tp
            x[:] = xs
            LA[:, :] = sv
            break
        t = tp = tg
        _csr(Sc, z, rec[done])
        rec[done, 0] = tg
        done += 1
    if done < grid.shape[0]:
        _rates(t, x, z, P, Sc, Mc, r, mask, ks[0], last, LA, False, nlk, nl_mask)
    return t, x, done, rec[:done]
'''


def _csr(c, z, out):
    """out[r] = row r of the CSR matrix c = (ptr, idx, dat) applied to z (as many rows as
    out holds)."""
    ptr, idx, dat = c
    for r in range(out.shape[0]):
        acc = 0.0
        for q in range(ptr[r], ptr[r + 1]):
            acc += dat[q] * z[idx[q]]
        out[r] = acc


def _inside(xx, wx, lo, hi):
    """Every watched state strictly within its swing (``VectorPath.rates``' watch)."""
    for q in range(wx.shape[0]):
        v = xx[wx[q]]
        if not (v > lo[q] and v < hi[q]):
            return False
    return True


_TABLEAU = RK4.arrays()
_lstep = lamp_step  # the driver's lamp step, compiled
if numba is not None:
    _csr, _inside, _lstep = (numba.njit(cache=True, nogil=True)(f) for f in (_csr, _inside, _lstep))


def available() -> bool:
    """True where numba is installed."""
    return numba is not None


def cache_dir() -> Path:
    """Where the generated modules (and numba's machine code beside them) are kept."""
    return fileio.cache_dir("native")


def _csr_of(mat):
    """(indptr, indices, data) of the nonzeros of a dense or scipy sparse matrix, row by row."""
    mat = mat.toarray() if hasattr(mat, "toarray") else np.asarray(mat, float)
    rows, cols = np.nonzero(mat)
    ptr = np.concatenate([[0], np.cumsum(np.bincount(rows, minlength=mat.shape[0]))])
    return ptr.astype(np.int64), cols.astype(np.int64), np.ascontiguousarray(mat[rows, cols])


def _read(k, ins):
    """Level k's inputs s<q>: row q of the CSR signal rows Sc = (sp, si, sd) applied to z."""
    return [ln for q in ins for ln in (f"s{q} = 0.0", f"for _q in range(sp[{q}], sp[{q + 1}]):",
                                       f"    s{q} += sd[_q] * z[si[_q]]")]


_MODULES = {}


def _module(text):
    """The generated module for this text, kept under cache_dir() and imported once."""
    key = hashlib.sha256(text.encode()).hexdigest()[:20]
    if key not in _MODULES:
        name = f"circuit_{key}.py"
        if fileio.cache_get("native", name) != text.encode():
            fileio.cache_put("native", name, text.encode(), defaults.MAX_CODE_FILES)
        spec = importlib.util.spec_from_file_location(f"_analogsim_native_{key}",
                                                      cache_dir() / name)
        mod = importlib.util.module_from_spec(spec)
        sys.modules[spec.name] = mod
        spec.loader.exec_module(mod)  # OSError: the cache could not be written
        _MODULES[key] = mod
    return _MODULES[key]


HEADER = ("import math as _m\nimport numpy as np\nfrom numba import njit\n"
          "from analogsim.engine.native import _csr, _inside, _lstep\n"
          "_INF = _m.inf\n_NAN = _m.nan\n\n\n")


class NativeSegment:
    """Whole record intervals of the matrix form in one native call (see the module notes)."""

    def __init__(self, vec, mod):
        self.vec = vec
        self.kernel = mod.segment
        self.path = Path(mod.__file__)          # the generated module (numba's cache beside it)
        self.broken = ""                        # why numba could not compile it, once tried
        self.args = [_csr_of(vec.S), _csr_of(vec.M), vec.nz]
        self.limits = [np.ascontiguousarray(vec.nlk, np.int64), np.asarray(vec.scale, float),
                       np.ascontiguousarray(vec.nl_mask, np.bool_),
                       np.ascontiguousarray(vec.watch_x, np.int64), np.asarray(vec.x_lo, float),
                       np.asarray(vec.x_hi, float)]
        self.masks = (np.ones(vec.ns), np.ascontiguousarray(vec.hold_mask, float))

    def segment(self, t0, grid, m, x, P, LS, rec, hold):
        scale = self.vec.scale
        LA = np.array(LS[:4], dtype=float).reshape(4, len(scale))
        LA[0] /= scale
        last = np.zeros(len(scale))
        try:
            t, xo, done, recs = self.kernel(
                float(t0), np.asarray(grid, dtype=float), int(m), np.array(x, dtype=float),
                np.asarray(P, dtype=float), *self.args, LA, *self.limits,
                self.masks[bool(hold)], last, *_TABLEAU)
        except numba.core.errors.NumbaError as exc:  # a template numba cannot compile:
            self.broken = str(exc).strip().splitlines()[0]  # the driver's own path runs
            return float(t0), list(x), 0
        rec.extend(map(tuple, recs.tolist()))
        LS[0][:] = np.maximum(LA[0] * scale, np.asarray(LS[0], dtype=float)).tolist()
        LS[1][:], LS[2][:] = LA[1].tolist(), LA[2].tolist()
        LS[3][:] = (last * scale).tolist()
        return float(t), xo.tolist(), int(done)


#: why the last ``build`` gave None
last_why = ""


def build(vec):
    """The native segment of a matrix form (``VectorPath``), or None (``last_why`` says why)."""
    global last_why
    if numba is None:
        last_why = "numba is not installed"
        return None
    if vec.level_helpers:
        last_why = f"a template uses {', '.join(sorted(vec.level_helpers))}, a Python helper"
        return None
    text = HEADER + "@njit(cache=True, nogil=True)\n" + level_text(
        vec.level_code, [sl for _, _, sl in vec.levels],
        "def _levels(_t, z, P, Sc):\n    sp, si, sd = Sc", _read) + _KERNEL
    try:
        mod = _module(text)
    except OSError as exc:
        last_why = f"cannot write the native code cache {cache_dir()}: {exc}"
        return None
    last_why = ""
    return NativeSegment(vec, mod)
