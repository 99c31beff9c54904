"""engine/compiled.py: the generated program's code kept on disk gives the same run as a fresh
compile, and a damaged cache entry is compiled again."""
import marshal

import numpy as np

import analogsim
from analogsim.engine import compiled, compile_fast


def _run():
    compiled._compiled.cache_clear()                 # this process's copies: from disk or fresh
    patch = analogsim.load(analogsim.example_path("oscillator"))
    return compile_fast(patch).run()


def test_code_from_the_disk_cache_runs_as_a_fresh_compile(tmp_path, monkeypatch):
    monkeypatch.setenv("ANALOGSIM_CACHE", str(tmp_path))
    fresh = _run()
    kept = sorted((tmp_path / "code").iterdir())
    assert kept                                         # the program's functions were kept
    warm = _run()
    for i, entry in enumerate(kept):                    # damaged entries: compiled again
        entry.write_bytes(marshal.dumps(42) if i % 2 else b"not marshalled code")
    damaged = _run()
    for other in (warm, damaged):
        assert other.signals.keys() == fresh.signals.keys() and other.peaks == fresh.peaks
        np.testing.assert_array_equal(other.t, fresh.t)
        for name, trace in fresh.signals.items():
            np.testing.assert_array_equal(other.signals[name], trace)
