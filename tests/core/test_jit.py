"""``gaitcore.jit``: a cached kernel loads without numba's registries, and everything still compiles after it.

Each case runs fresh interpreters on a kernel module of its own and a cache directory of its own, so the
first process compiles (a cache miss) and the second loads from the cache, whatever else the test run did.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

KERNELS = """
import numpy as np
from gaitcore.jit import njit


@njit(cache=True, nogil=True)
def running_sum(x, out):
    acc = 0.0
    for i in range(x.size):
        acc += x[i]
        out[i] = acc
    return acc


@njit(cache=True)
def sorted_copy(x):
    return np.sort(x)
"""

CHILD = """
import json, sys
import numpy as np
sys.path.insert(0, sys.argv[1])
import kernels

x = np.arange(1.0, 6.0)
out = np.empty(5)
total = kernels.running_sum(x, out)
after_cached_call = {
    "registries": "numba.np.npyimpl" in sys.modules,
    "scipy_linalg": "scipy.linalg" in sys.modules,
}

from numba import njit, typed, types

@njit(cache=False)
def histogram(values):
    counts = typed.Dict.empty(types.int64, types.int64)
    for v in values:
        counts[v] = counts.get(v, 0) + 1
    return counts[2]

print(json.dumps({
    "total": total, "out": out.tolist(), "sorted": kernels.sorted_copy(x[::-1].copy()).tolist(),
    "after_cached_call": after_cached_call, "compiled_later": histogram(np.array([1, 2, 2, 3, 2])),
    "cached": [len(kernels.running_sum.stats.cache_hits), len(kernels.running_sum.stats.cache_misses)],
}))
"""


def _run(folder: Path, cache: Path) -> dict[str, object]:
    env = {**os.environ, "NUMBA_CACHE_DIR": str(cache)}
    proc = subprocess.run(
        [sys.executable, "-c", CHILD, str(folder)], capture_output=True, text=True, env=env, timeout=300
    )
    assert proc.returncode == 0, proc.stderr
    result: dict[str, object] = json.loads(proc.stdout.strip().splitlines()[-1])
    return result


def test_a_cached_kernel_loads_without_the_registries_and_later_compilations_work(tmp_path: Path) -> None:
    (tmp_path / "kernels.py").write_text(KERNELS)
    cache = tmp_path / "cache"
    first = _run(tmp_path, cache)  # compiles: numba's own path, with its refresh
    second = _run(tmp_path, cache)  # loads both kernels from the cache
    for result in (first, second):
        assert result["total"] == 15.0
        assert result["out"] == [1.0, 3.0, 6.0, 10.0, 15.0]
        assert result["sorted"] == [1.0, 2.0, 3.0, 4.0, 5.0]
        assert result["compiled_later"] == 3  # a typed dict: needs the registries the loads skipped
    assert first["cached"] == [0, 1]
    assert second["cached"] == [1, 0]
    # the compile path imported the registries, but arraymath without its scipy.linalg probe
    assert first["after_cached_call"] == {"registries": True, "scipy_linalg": False}
    # the cached load needed neither
    assert second["after_cached_call"] == {"registries": False, "scipy_linalg": False}


def test_the_loader_is_installed_on_this_numba() -> None:
    from gaitcore.jit import fast_cache_loads

    # True: installed (and idempotent). False would mean numba's cache class changed and the loader
    # fell back to numba's own method, silently giving back ≈ 0.2 s of every fresh process.
    assert fast_cache_loads() is True
    assert fast_cache_loads() is True
