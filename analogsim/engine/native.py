"""Compiled execution path, part 4: the native backend (numba), whole RK4 intervals in one call.

The matrix form (``engine/vector.py``) evaluates a patch as ``z = [1, x, nonlinear outputs]``,
the nonlinear components level by level on their own scalar templates, then the rates and the
limited outputs as one product ``M @ z``. Run from Python, every RK stage is a few numpy calls
on small arrays, and their overhead (tens of microseconds) is the whole cost. Here the same
evaluation is written out as one numba function per circuit structure, and the RK4 segment
(stages, steps, the record grid, the lamps of limiting nonlinear outputs, the within-limits
watch that hands over to the scalar program) runs natively around it: one call per segment.

Interface (so the backend can be re-pointed at another program representation): ``build(vec)``
takes the evaluation as data - the levels' input slots, parameter indices, statement lines and
output expressions (``VectorPath.level_code``, rendered from the components' nodes), the
level slices of ``z`` and the matrices - and returns a :class:`NativeSegment` whose
``segment(t0, grid, m, x, P, LS, rec, hold)`` is ``VectorPath.segment``'s, or None (``why``
says why: numba not installed, a template needing a Python helper).

What is structure and what is data: the generated text holds only the levels' expressions (the
component types and their wiring, gains written into the templates); every matrix (pot
settings, gains of the affine part, the eliminated loops), the parameters ``P`` (pot settings,
source amplitudes, ICs) and the thresholds are arrays passed in. The text is written once to
``<cache>/native/<hash of the text>.py`` (``ANALOGSIM_CACHE``, default ``~/.cache/analogsim``)
and compiled with ``@njit(cache=True)``, so numba keeps the machine code beside it: a second
run of the same circuit structure, in any process, pays no compile time.
"""
from __future__ import annotations

import hashlib
import importlib.util
import os
import sys
import tempfile
from pathlib import Path

import numpy as np

from .. import fileio
from ..jit import numba  # numba's start-up, shared with the mooring pre-run (None: not installed)

#: the segment kernel, the same for every circuit: appended to each circuit's generated
#: levels (numba compiles and caches the pair as one module)
_KERNEL = '''
@njit(cache=True, nogil=True)
def _rates(tt, xx, z, P, lp, li, ld, lv, Mp, Mi, Md, r, mask, use_mask, ns, d, a, PK, peak,
           nlk, nl_mask, FI):
    """The rates into d, |limited outputs| (in threshold units) into a; -> ok (False: a
    linear output near its limit or a NaN: hand over)."""
    for j in range(ns):
        z[1 + j] = xx[j]
    _levels(tt, z, P, lp, li, ld, lv)
    _csr(Mp, Mi, Md, z, r, 0)
    for j in range(ns):
        d[j] = r[j] * mask[j] if use_mask else r[j]
    allin = True
    for k in range(a.shape[0]):
        v = abs(r[ns + k])
        a[k] = v
        if peak and (v != v or v > PK[k]):
            PK[k] = v
        if not v <= 1.0:
            allin = False
    if allin:
        return True
    for k in range(a.shape[0]):
        if not a[k] <= 1.0 and not nl_mask[k]:
            return False
    for i in range(nlk.shape[0]):
        if a[nlk[i]] != a[nlk[i]]:
            return False
    for i in range(nlk.shape[0]):
        if not a[nlk[i]] <= 1.0 and FI[i] != FI[i]:
            FI[i] = tt
    return True


@njit(cache=True, nogil=True)
def segment(t0, grid, m, x0, P, lp, li, ld, lv, Mp, Mi, Md, Sp, Si, Sd, nz, nrec, PK, FI, OV,
            PV, nlk, nl_thr, nl_mask, wx, lo, hi, mask, use_mask, last):
    """RK4 over the record grid, m steps per interval, while within limits (VectorPath.segment).
    -> (t, x, done, records (done, nslot - 1)); the lamps PK, FI, OV, PV and the last |raw|
    in place."""
    ns = x0.shape[0]
    nlim = PK.shape[0]
    z = np.zeros(nz)
    z[0] = 1.0
    r = np.empty(ns + nlim)
    x = x0.copy()
    ks = np.empty((4, ns))
    xt = np.empty(ns)
    xn = np.empty(ns)
    xs = np.empty(ns)
    rec = np.empty((grid.shape[0], nrec))
    sv = np.empty((4, max(nlim, 1)))
    nn = nlk.shape[0]
    lamps = nn > 0
    t = t0
    ok = _rates(t, x, z, P, lp, li, ld, lv, Mp, Mi, Md, r, mask, use_mask, ns, ks[0], last, PK,
                False, nlk, nl_mask, FI)
    done = 0
    if ok and _inside(x, wx, lo, hi):
        tp = t0
        for g in range(grid.shape[0]):
            tg = grid[g]
            hs = (tg - tp) / m
            hh = hs / 2
            h6 = hs / 6
            ts = t
            for j in range(ns):
                xs[j] = x[j]
            for k in range(nlim):
                sv[0, k] = PK[k]
            for i in range(nn):
                sv[1, i] = FI[i]
                sv[2, i] = OV[i]
                sv[3, i] = PV[i]
            good = True
            for _ in range(m):
                for k in range(nlim):
                    if last[k] != last[k] or last[k] > PK[k]:
                        PK[k] = last[k]
                for st in range(1, 4):          # RK4 stages 2-4: x + a h k, at t + c h
                    f = hh if st < 3 else hs
                    for j in range(ns):
                        xt[j] = x[j] + f * ks[st - 1, j]
                    if not (ok and _inside(xt, wx, lo, hi)):
                        break
                    ok = _rates(t + f, xt, z, P, lp, li, ld, lv, Mp, Mi, Md, r, mask,
                                use_mask, ns, ks[st], last, PK, True, nlk, nl_mask, FI)
                else:
                    st = 4
                if st < 4 or not ok:
                    good = False
                    break
                for j in range(ns):
                    xn[j] = x[j] + h6 * (ks[0, j] + 2 * ks[1, j] + 2 * ks[2, j] + ks[3, j])
                t1 = t + hs
                ok = _rates(t1, xn, z, P, lp, li, ld, lv, Mp, Mi, Md, r, mask, use_mask, ns,
                            ks[0], last, PK, False, nlk, nl_mask, FI)
                if lamps:
                    for i in range(nn):
                        an = last[nlk[i]] * nl_thr[i]
                        if an > nl_thr[i] or PV[i] > nl_thr[i]:
                            OV[i], FI[i] = _lstep(an, PV[i], nl_thr[i], t, t1, OV[i], FI[i])
                        PV[i] = an
                t = t1
                for j in range(ns):
                    x[j] = xn[j]
                if not (ok and _inside(x, wx, lo, hi)):
                    good = False
                    break
            if not good:
                t = ts
                for j in range(ns):
                    x[j] = xs[j]
                for k in range(nlim):
                    PK[k] = sv[0, k]
                for i in range(nn):
                    FI[i] = sv[1, i]
                    OV[i] = sv[2, i]
                    PV[i] = sv[3, i]
                break
            t = tg
            _csr(Sp, Si, Sd, z, rec[done], 0)
            tp = tg
            done += 1
    if done < grid.shape[0]:
        _rates(t, x, z, P, lp, li, ld, lv, Mp, Mi, Md, r, mask, use_mask, ns, ks[0], last, PK,
               False, nlk, nl_mask, FI)
    return t, x, done, rec[:done]
'''


def _csr(ptr, idx, dat, z, out, n0):
    """out[n0 + r] = row r of the CSR matrix (ptr, idx, dat) applied to z."""
    for r in range(ptr.shape[0] - 1):
        acc = 0.0
        for q in range(ptr[r], ptr[r + 1]):
            acc += dat[q] * z[idx[q]]
        out[n0 + r] = acc


def _inside(xx, wx, lo, hi):
    """Every watched state strictly within its swing (VectorPath.segment's ``inside``)."""
    for q in range(wx.shape[0]):
        v = xx[wx[q]]
        if not (v > lo[q] and v < hi[q]):
            return False
    return True


if numba is not None:
    from .driver import lamp_step as _lstep  # the driver's lamp step, compiled
    _csr = numba.njit(cache=True, nogil=True)(_csr)
    _inside = numba.njit(cache=True, nogil=True)(_inside)
    _lstep = numba.njit(cache=True, nogil=True)(_lstep)


def available() -> bool:
    """True where numba is installed."""
    return numba is not None


def cache_dir() -> Path:
    """Where the generated modules (and numba's machine code beside them) are kept."""
    return fileio.cache_dir("native")


def _csr_of(mat):
    """(indptr, indices, data) of a dense or scipy sparse matrix, row by row."""
    if hasattr(mat, "tocsr"):
        c = mat.tocsr()
        return (np.ascontiguousarray(c.indptr, np.int64), np.ascontiguousarray(c.indices, np.int64),
                np.ascontiguousarray(c.data, float))
    mat = np.asarray(mat, float)
    rows, cols = np.nonzero(mat)
    ptr = np.zeros(mat.shape[0] + 1, np.int64)
    np.add.at(ptr, rows + 1, 1)
    return np.cumsum(ptr), cols.astype(np.int64), np.ascontiguousarray(mat[rows, cols])


def _level_text(level_code, slices):
    """The circuit's ``_levels(_t, z, P, lp, li, ld, lv)``: each level reads its input slots
    (rows lv[k]..lv[k+1] of the CSR matrix lp/li/ld applied to z), runs its templates' lines
    and stores its outputs (clipped, then raw) into its slice of z."""
    out = ["@njit(cache=True, nogil=True)",
           "def _levels(_t, z, P, lp, li, ld, lv):"]
    params = sorted({i for _, used, _, _ in level_code for i in used})
    out += [f"    p{i} = P[{i}]" for i in params]
    for k, ((ins, _, lines, exprs), sl) in enumerate(zip(level_code, slices)):
        for j, q in enumerate(ins):
            out += [f"    s{q} = 0.0",
                    f"    for _q in range(lp[lv[{k}] + {j}], lp[lv[{k}] + {j + 1}]):",
                    f"        s{q} += ld[_q] * z[li[_q]]"]
        out += ["    " + ln for ln in lines]
        out += [f"    z[{sl.start + i}] = {e}" for i, e in enumerate(exprs)]
    out.append("    return 0")
    return "\n".join(out) + "\n"


_MODULES = {}


def _module(text):
    """The generated module for this text: written once under cache_dir(), imported once."""
    key = hashlib.sha256(text.encode()).hexdigest()[:20]
    mod = _MODULES.get(key)
    if mod is not None:
        return mod
    folder = cache_dir()
    folder.mkdir(parents=True, exist_ok=True)
    path = folder / f"circuit_{key}.py"
    if not path.is_file() or path.read_text() != text:
        fd, tmp = tempfile.mkstemp(dir=folder, suffix=".tmp")
        with os.fdopen(fd, "w") as fh:
            fh.write(text)
        os.replace(tmp, path)  # whole or not at all (several processes may race here)
    name = f"_analogsim_native_{key}"
    spec = importlib.util.spec_from_file_location(name, path)
    mod = importlib.util.module_from_spec(spec)
    sys.modules[name] = mod
    spec.loader.exec_module(mod)
    _MODULES[key] = mod
    return mod


HEADER = ("import math as _m\nimport numpy as np\nfrom numba import njit\n"
          "from analogsim.engine.native import _csr, _inside, _lstep\n"
          "_INF = _m.inf\n_NAN = _m.nan\n\n\n")


class NativeSegment:
    """``VectorPath.segment`` in one native call (see the module notes)."""

    def __init__(self, vec, mod):
        self.vec = vec
        self.kernel = mod.segment
        self.path = Path(mod.__file__)          # the generated module (numba's cache beside it)
        self.broken = ""                        # why numba could not compile it, once tried
        rows = [np.zeros((0, vec.nz)) if r is None else r for _, r, _ in vec.levels]
        counts = np.cumsum([0] + [r.shape[0] for r in rows])
        stacked = np.vstack([r.toarray() if hasattr(r, "toarray") else np.asarray(r)
                             for r in rows]) if rows else np.zeros((0, vec.nz))
        self.lv = counts.astype(np.int64)
        self.L = _csr_of(stacked)
        self.Mc = _csr_of(vec.M)
        self.Sc = _csr_of(vec.Srec)
        self.nrec = vec.Srec.shape[0]
        self.mask = np.ascontiguousarray(vec.hold_mask, float)
        self.nl_mask = np.ascontiguousarray(vec.nl_mask, np.bool_)
        self.nlk = np.ascontiguousarray(vec.nlk, np.int64)
        self.wx = np.ascontiguousarray(vec.watch_x, np.int64)

    def segment(self, t0, grid, m, x, P, LS, rec, hold):
        v = self.vec
        scale = v.scale
        PK = np.array(LS[0], dtype=float) / scale
        FI = np.array(LS[1], dtype=float)[v.nlk]
        OV = np.array(LS[2], dtype=float)[v.nlk]
        PV = np.array(LS[3], dtype=float)[v.nlk]
        last = np.zeros(len(scale))
        g = np.asarray(grid, dtype=float)
        try:
            t, xo, done, recs = self.kernel(
                float(t0), g, int(m), np.array(x, dtype=float), np.asarray(P, dtype=float),
                *self.L, self.lv, *self.Mc, *self.Sc, v.nz, self.nrec, PK, FI, OV, PV,
                self.nlk, np.asarray(v.nl_thr, float), self.nl_mask, self.wx,
                np.asarray(v.x_lo, float), np.asarray(v.x_hi, float), self.mask, bool(hold),
                last)
        except numba.core.errors.NumbaError as exc:  # a template numba cannot compile:
            self.broken = str(exc).strip().splitlines()[0]  # the driver's own path runs
            return float(t0), list(x), 0
        tg = g[:done].tolist()
        rec.extend((a,) + tuple(row) for a, row in zip(tg, recs.tolist()))
        LS[0][:] = np.maximum(PK * scale, np.asarray(LS[0], dtype=float)).tolist()
        for i, k in enumerate(v.nlk):
            LS[1][k], LS[2][k] = float(FI[i]), float(OV[i])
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
    text = HEADER + _level_text(vec.level_code, [sl for _, _, sl in vec.levels]) + _KERNEL
    try:
        mod = _module(text)
    except OSError as exc:
        last_why = f"cannot write the native code cache {cache_dir()}: {exc}"
        return None
    last_why = ""
    return NativeSegment(vec, mod)
