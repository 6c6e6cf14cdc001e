"""``gaitcore.jit``: a cached kernel loads without numba's registries, and everything still compiles after it.

Each case runs fresh interpreters on a kernel module of its own and a cache directory of its own, so the
first process compiles (a cache miss) and the second loads from the cache, whatever else the test run did.
"""

from __future__ import annotations

import importlib
import json
import os
import subprocess
import sys
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from gaitcore.jit import Kernel, bind_compiled, numba_type_key, type_key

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


# ------------------------------------------------------------------ kernels, type keys and compiled tables


_VALUES = {
    "float64 1-D": np.arange(5.0),
    "float64 2-D C": np.zeros((3, 4)),
    "float64 2-D F": np.zeros((3, 4), order="F"),
    "strided view": np.arange(10.0)[::2],
    "column of a C array": np.zeros((4, 3))[:, 1],
    "read-only bytes": np.frombuffer(b"abcdef", dtype=np.uint8),
    "bool": np.zeros(3, dtype=bool),
    "int16": np.zeros(3, dtype=np.int16),
    "int64 3-D": np.zeros((2, 2, 2), dtype=np.int64),
    "python float": 1.5,
    "python int": 7,
    "negative python int": -(2**40),
    "python bool": True,
    "numpy float64": np.float64(2.0),
    "numpy int32": np.int32(3),
    "numpy bool": np.bool_(False),
    "tuple of ints": (1, 2, 3),
    "mixed tuple": (1, 2.5, np.zeros(2)),
}


@pytest.mark.parametrize("label", list(_VALUES))
def test_type_key_spells_the_type_numba_infers(label: str) -> None:
    import numba

    value = _VALUES[label]
    key = type_key((value,))[0]
    assert key is not None
    assert key == numba_type_key(numba.typeof(value))  # the independent reference: numba's own typeof


def test_values_no_compiled_signature_can_take_have_no_key() -> None:
    assert type_key(([1.0, 2.0], None, 2**64, np.ma.masked_array([1.0]))) == (None, None, None, None)
    different = {type_key((v,)) for v in (np.zeros(3), np.zeros(3, np.float32), np.zeros(3)[::2], 3, 3.0)}
    assert len(different) == 5


SOURCE = """
import numpy as np
from gaitcore.jit import njit

SCALE = {scale}
{padding}

@njit(cache=False, nogil=True)
def helper(x):
    return x * {factor}


@njit(cache=False, nogil=True)
def total(x):
    s = 0.0
    for i in range(x.size):
        s += helper(x[i])
    return s * SCALE
"""


def _fresh_import(folder: Path, files: dict[str, str], name: str) -> Any:
    """Write ``files`` (module name → source) into ``folder`` and import ``name`` from there, afresh."""
    folder.mkdir(exist_ok=True)
    for module, source in files.items():
        (folder / f"{module}.py").write_text(source)
        sys.modules.pop(module, None)
    sys.path.insert(0, str(folder))
    try:
        return importlib.import_module(name)
    finally:
        sys.path.remove(str(folder))


def _module(tmp_path: Path, name: str, scale: float = 1.0, factor: float = 2.0, padding: str = "") -> Any:
    return _fresh_import(tmp_path, {name: SOURCE.format(scale=scale, factor=factor, padding=padding)}, name)


def test_a_kernel_that_calls_another_runs_on_the_jit(tmp_path: Path) -> None:
    mod = _module(tmp_path, "kern_nested", scale=0.5, factor=3.0)
    assert isinstance(mod.total, Kernel)
    assert mod.total(np.arange(4.0)) == pytest.approx(0.5 * 3.0 * 6.0)
    assert mod.total.py_func(np.arange(4.0)) == pytest.approx(9.0)  # the Python function is kept


def _digest(folder: Path, **kw: Any) -> str:
    """The digest of ``total`` in a module of one fixed name (the name is part of a kernel's digest)."""
    return str(_module(folder, "kern_same", **kw).total.digest)


def test_the_digest_follows_the_code_its_constants_and_its_callees_not_its_position(tmp_path: Path) -> None:
    base = _digest(tmp_path / "base")
    assert _digest(tmp_path / "moved", padding="\n\n\n# lines above it\n") == base
    assert _digest(tmp_path / "again") == base
    assert _digest(tmp_path / "constant", scale=2.0) != base  # a global constant numba freezes into the code
    assert _digest(tmp_path / "callee", factor=5.0) != base  # the kernel it calls changed


def _fake_compiled(calls: list[str], label: str) -> Any:
    """Stands in for an extension module's function (gaitlab's tests run the real ones)."""

    def run(x: Any) -> float:
        calls.append(label)
        return -1.0

    return run


def test_a_bound_kernel_takes_its_table_only_for_exactly_its_types_and_its_digest(tmp_path: Path) -> None:
    mod = _module(tmp_path, "kern_bound")
    x = np.arange(4.0)
    exact = type_key((x,))
    calls: list[str] = []
    try:
        assert (
            bind_compiled({mod.total.name: (mod.total.digest, {exact: _fake_compiled(calls, "compiled")})})
            >= 1
        )
        assert mod.total.compiled_signatures == 1
        assert mod.total(x) == -1.0
        assert calls == ["compiled"]
        # other types: the JIT, with the right result (an extension's wrapper would misread them)
        assert mod.total(x.astype(np.float32)) == pytest.approx(12.0)
        assert mod.total(np.arange(8.0)[::2]) == pytest.approx(2.0 * (0 + 2 + 4 + 6))
        assert mod.total(x=x) == pytest.approx(12.0)  # keywords: the JIT
        assert calls == ["compiled"]
        # a table built from other code is not used
        bind_compiled({mod.total.name: ("another digest", {exact: _fake_compiled(calls, "stale")})})
        assert mod.total.compiled_signatures == 0
        assert mod.total(x) == pytest.approx(12.0)
        assert calls == ["compiled"]
    finally:
        bind_compiled({})
    assert mod.total(x) == pytest.approx(12.0)


CONSTANTS = """
import enum
import numpy as np

G = {g}
TABLE = (1.0, np.full(2000, {fill}))


class Mode(enum.IntEnum):
    FAST = {mode}
"""

READER = """
import numpy as np
from gaitcore.jit import njit
import kern_consts
from kern_consts import TABLE, Mode


@njit(cache=False)
def weighted(x):
    return x * kern_consts.G + TABLE[1][0] + np.float64(Mode.FAST.value)
"""


def _reader_digest(folder: Path, g: float = 9.81, fill: float = 0.0, mode: int = 1) -> str:
    files = {"kern_consts": CONSTANTS.format(g=g, fill=fill, mode=mode), "kern_reader": READER}
    mod = _fresh_import(folder, files, "kern_reader")
    assert mod.weighted(1.0) == pytest.approx(g + fill + mode)  # the JIT sees each value
    return str(mod.weighted.digest)


def test_the_digest_follows_constants_read_through_a_module_an_enum_and_an_array_in_a_tuple(
    tmp_path: Path,
) -> None:
    base = _reader_digest(tmp_path / "base")
    assert _reader_digest(tmp_path / "same") == base
    assert _reader_digest(tmp_path / "g", g=9.80665) != base  # kern_consts.G: an attribute of a module
    assert _reader_digest(tmp_path / "fill", fill=1.0) != base  # an array (too long for repr) in a tuple
    assert _reader_digest(tmp_path / "mode", mode=2) != base  # an IntEnum member's value


def test_a_kernel_without_its_state_raises_attribute_error_not_recursion() -> None:
    bare = Kernel.__new__(Kernel)  # no __init__: none of its attributes exist
    with pytest.raises(AttributeError):
        _ = bare.dispatcher
    with pytest.raises(AttributeError):
        _ = bare.stats


def test_record_and_object_arrays_have_no_key() -> None:
    records = np.zeros(3, dtype=[("a", "<f8"), ("b", "<f8")])
    others = np.zeros(3, dtype=[("x", "<i8"), ("y", "<f8")])
    assert type_key((records, others, np.array([None, 1]))) == (None, None, None)
