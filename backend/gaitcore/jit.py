"""numba, as the core's compiled kernels use it: :func:`njit`, with a faster start when the kernels are cached.

Every kernel is declared ``@njit(cache=True, ...)``: a process compiles it once per machine and signature,
and later processes load its machine code from numba's cache. Importing :func:`njit` from here instead of
from ``numba`` installs :func:`fast_cache_loads` first.

Why (measured on the 2-core machine, a fresh process):

- Before its first cache load numba "refreshes" its CPU target: it imports and installs every lowering
  registry it has (Python builtins, NumPy, random, typed containers, jitclass …), ≈ 0.2–0.25 s, the
  largest single cost of a one-shot ``gaitlab analyze`` after the imports. The registries are what a
  *compilation* lowers calls with; loading machine code from the cache uses none of them, only numba's
  runtime (NRT), whose symbols the loaded code links against. Numba's compiler refreshes the target itself
  before every compilation (``numba.core.compiler.compile_extra``), so a cache miss compiles as before.
- One of those registries, ``numba.np.arraymath``, probes for BLAS when imported by importing
  ``scipy.linalg.cython_blas`` (≈ 0.2 s of ``scipy.linalg`` and ``numpy.f2py``) although no kernel here
  calls BLAS. When a cached kernel must be compiled after all, arraymath is imported first with that probe
  answered by whether SciPy is installed (the same answer whenever SciPy is importable); numba's real check
  still runs, unchanged, whenever a kernel compiles a BLAS/LAPACK call.
"""

from __future__ import annotations

import importlib.util
import sys
import threading
from typing import Any

from numba import njit

__all__ = ["fast_cache_loads", "njit"]

_installed = False
_lock = threading.Lock()


def _import_arraymath_without_blas_probe() -> None:
    """Import ``numba.np.arraymath`` with its import-time BLAS probe not importing ``scipy.linalg``.

    Nothing is done when ``scipy.linalg`` or arraymath is already loaded, or for a numba without this layout.
    """
    if "numba.np.arraymath" in sys.modules or "scipy.linalg" in sys.modules:
        return
    try:
        import numba.np.linalg as numba_linalg
    except ImportError:
        return
    original = getattr(numba_linalg, "ensure_blas", None)
    if original is None:
        return

    def probe() -> None:
        if importlib.util.find_spec("scipy") is None:
            raise ImportError("scipy 0.16+ is required for linear algebra")

    numba_linalg.ensure_blas = probe
    try:
        import numba.np.arraymath  # noqa: F401
    finally:
        numba_linalg.ensure_blas = original


def fast_cache_loads() -> bool:
    """Load cached kernels with numba's runtime initialised, without refreshing the whole target first.

    Replaces ``numba.core.caching.Cache.load_overload`` (idempotent; once per process). Until numba's own
    method has run once, a load initialises only the runtime and reads the cache. If that finds nothing (the
    dispatcher is about to compile) or raises, arraymath is imported without its BLAS probe and numba's own
    method runs, refreshing the target as it always does; from then on numba's method is used unchanged.

    Returns
    -------
    bool
        Whether the loader is installed: False for a numba whose cache class lacks the methods relied on,
        which then runs unchanged.
    """
    global _installed
    with _lock:
        if _installed:
            return True
        try:
            from numba.core.caching import Cache
            from numba.core.runtime.nrt import rtsys
        except ImportError:
            return False
        original = getattr(Cache, "load_overload", None)
        if original is None or not all(
            hasattr(Cache, name) for name in ("_load_overload", "_guard_against_spurious_io_errors")
        ):
            return False
        refreshed = False

        def load_overload(self: Any, sig: Any, target_context: Any) -> Any:
            nonlocal refreshed
            if not refreshed:
                try:
                    rtsys.initialize(target_context)
                    with self._guard_against_spurious_io_errors():
                        loaded = self._load_overload(sig, target_context)
                except Exception:  # anything unexpected: numba's own method decides
                    loaded = None
                if loaded is not None:
                    return loaded
                _import_arraymath_without_blas_probe()
                refreshed = True
            return original(self, sig, target_context)

        setattr(Cache, "load_overload", load_overload)  # noqa: B010 (a method replaced on purpose)
        _installed = True
        return True


fast_cache_loads()
