"""The kernels compiled ahead of time (``gaitlab build-kernels``, run by ``make install``).

A fresh process with them bound analyses without importing numba, gives the JIT's results, and hands any
call with other argument types to the JIT. The build itself runs once per install (≈ 25 s), not here:
these tests check the install's build, and fail when it is missing or stale on a machine that can build it.
"""

from __future__ import annotations

import importlib
import importlib.util
import json
import logging
import math
import os
import subprocess
import sys
import threading
import time
import types
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from scipy.ndimage import uniform_filter1d

from gaitlab.kernels import cpu_supports_target, missing_build_prerequisite

MISSING = missing_build_prerequisite()
needs_build = pytest.mark.skipif(MISSING is not None, reason=f"{MISSING}: the kernels stay on the JIT")

ANALYSE = """
import json, sys
import orjson
from gaitcore.jit import compiled_kernels
from gaitcore.pipeline import AnalysisConfig
from gaitcore.simulate import GaitScenario, simulate
from gaitlab.analyses.document import analysis_document
from gaitlab.analyses.runner import BodySize, analyze_recording
from gaitlab.kernels import load_compiled_kernels
from gaitlab.importers import load_bytes
from gaitlab.importers.canonical import simulated_canonical_csv

table = load_compiled_kernels()
walk = simulate(GaitScenario(name="compare", walk_distance_m=40.0, turns_deg=(90.0,)), seed=11)
recording = load_bytes("compare.csv", simulated_canonical_csv(walk))
docs = {}
for label, config in {"4": AnalysisConfig(), "paper": AnalysisConfig(method="paper"),
                      "3": AnalysisConfig(sensors=3, thigh="right"), "2": AnalysisConfig(sensors=2)}.items():
    docs[label] = analysis_document(analyze_recording(recording, BodySize(height_m=1.75), config))
bound = compiled_kernels()
sys.stdout.buffer.write(orjson.dumps({
    "table": table, "numba": "numba" in sys.modules, "docs": docs,
    "unbound": sorted(name for name, n in bound.items() if n == 0),
}, option=orjson.OPT_SERIALIZE_NUMPY))
"""


def _analyse(env: dict[str, str]) -> dict[str, Any]:
    proc = subprocess.run(
        [sys.executable, "-c", ANALYSE], capture_output=True, env={**os.environ, **env}, timeout=600
    )
    assert proc.returncode == 0, proc.stderr.decode()
    result: dict[str, Any] = json.loads(proc.stdout)
    return result


# Tolerances in the units a clinician reads, by the key's unit suffix: a derived quantity (a small difference
# of two means, an index) rounds differently on another CPU, but never by a millionth of its unit.
UNIT_ABS_TOL = {
    "_m": 1e-6,
    "_pct": 1e-6,
    "_deg": 1e-6,
    "_dps": 1e-6,
    "_s": 1e-6,
    "_hz": 1e-6,
    "_mps": 1e-6,
    "_mps2": 1e-6,
}
UNIT_REL_TOL = 1e-9
UNITLESS_REL_TOL = 1e-7  # a ratio or a count's mean: seven significant digits


def _tolerance(path: str) -> tuple[float, float]:
    """(relative, absolute) tolerance for the number at ``path``: the nearest key along it that names a unit
    (``step_length_m.left.sd`` is in metres)."""
    for part in reversed(path.split(".")):
        key = part.split("[", 1)[0]
        for suffix, atol in UNIT_ABS_TOL.items():
            if key.endswith(suffix):
                return UNIT_REL_TOL, atol
    return UNITLESS_REL_TOL, 1e-12


def _assert_same(a: Any, b: Any, path: str = "") -> None:
    """Equal documents: the same keys, strings and flags; numbers equal in the units a user reads."""
    if isinstance(a, dict):
        assert isinstance(b, dict), path
        assert sorted(a) == sorted(b), path
        for k in a:
            _assert_same(a[k], b[k], f"{path}.{k}")
    elif isinstance(a, list):
        assert isinstance(b, list), path
        assert len(a) == len(b), path
        if a and all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in a + b):
            rtol, atol = _tolerance(path)
            np.testing.assert_allclose(
                np.asarray(a, float), np.asarray(b, float), rtol=rtol, atol=atol, err_msg=path
            )
        else:
            for i, (x, y) in enumerate(zip(a, b, strict=True)):
                _assert_same(x, y, f"{path}[{i}]")
    elif isinstance(a, float) and isinstance(b, float):
        rtol, atol = _tolerance(path)
        assert b == pytest.approx(a, rel=rtol, abs=atol), path
    else:
        assert a == b, path


def test_the_comparison_takes_its_tolerance_from_the_unit_and_still_fails_on_a_real_divergence() -> None:
    # the rounding reported on an AVX-512 CPU: a symmetry index 1.3e-9 percentage points apart is the same
    _assert_same(
        {"step_length_symmetry_index_pct": -0.2013585346}, {"step_length_symmetry_index_pct": -0.2013585333}
    )
    with pytest.raises(AssertionError):
        _assert_same({"step_length_m": 0.6512}, {"step_length_m": 0.6513})  # 0.1 mm is a real change
    with pytest.raises(AssertionError):
        _assert_same({"lengths_m": [0.60, 0.61]}, {"lengths_m": [0.60, 0.6101]})
    with pytest.raises(AssertionError):
        _assert_same({"ratio": 1.0}, {"ratio": 1.00001})
    assert _tolerance("3.steps[4].length_m") == (UNIT_REL_TOL, 1e-6)
    assert _tolerance("2.metrics.step_length_m.left.sd") == (UNIT_REL_TOL, 1e-6)
    _assert_same(
        {"stride_length_m": {"left": {"sd": 0.0301}}}, {"stride_length_m": {"left": {"sd": 0.0301 + 1e-9}}}
    )
    assert _tolerance("4.metrics.steps_used") == (UNITLESS_REL_TOL, 1e-12)


@pytest.fixture(scope="module")
def compiled_and_jit() -> tuple[dict[str, Any], dict[str, Any]]:
    """The same analyses in two fresh processes: the compiled kernels bound, then numba's JIT."""
    return _analyse({}), _analyse({"GAITLAB_KERNELS": "jit"})


@needs_build
def test_compiled_kernels_analyse_without_numba(
    compiled_and_jit: tuple[dict[str, Any], dict[str, Any]],
) -> None:
    compiled, jit = compiled_and_jit
    assert compiled["table"] > 0, "no compiled kernels in this install: run `make kernels`"
    # every kernel the analysis called ran compiled: numba was never imported
    assert compiled["numba"] is False, (
        f"stale or missing compiled kernels {compiled['unbound']}: run `make kernels`"
    )
    assert jit["table"] == 0
    assert jit["numba"] is True


@needs_build
@pytest.mark.parametrize("label", ["4", "paper", "3", "2"])
def test_compiled_kernels_match_the_jit_in_each_configuration(
    compiled_and_jit: tuple[dict[str, Any], dict[str, Any]], label: str
) -> None:
    compiled, jit = compiled_and_jit
    steps = compiled["docs"][label]["steps"]
    assert len(steps) > 30, label  # a real analysis: the 40 m walk's steps in this configuration
    _assert_same(jit["docs"][label], compiled["docs"][label], label)


FALLBACK = """
import json, sys
import numpy as np
from gaitlab.kernels import load_compiled_kernels
from gaitcore.calibration import _uniform_filter_kernel as kernel

assert load_compiled_kernels() > 0
x = np.random.default_rng(1).normal(size=50)
out = np.empty(50)
kernel(x, 5, True, out)   # the compiled signature
compiled = out.copy()
numba_after_compiled = "numba" in sys.modules
results = {}
for label, arg in {"float32": x.astype(np.float32), "strided": np.repeat(x, 2)[::2], "list": list(x)}.items():
    o = np.empty(50)
    try:
        kernel(arg, 5, True, o)
        results[label] = o.tolist()
    except Exception as e:  # numba's own type error for a list
        results[label] = type(e).__name__
print(json.dumps({"compiled": compiled.tolist(), "numba_after_compiled": numba_after_compiled,
                  "results": results, "numba_at_end": "numba" in sys.modules}))
"""


@needs_build
def test_a_call_with_other_argument_types_runs_on_the_jit_with_the_right_result() -> None:
    proc = subprocess.run([sys.executable, "-c", FALLBACK], capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr  # the extension's own wrapper would misread or crash on these
    out = json.loads(proc.stdout.strip().splitlines()[-1])
    assert out["numba_after_compiled"] is False
    assert out["numba_at_end"] is True
    x = np.random.default_rng(1).normal(size=50)
    # the kernel's contract, from an independent implementation
    expected = uniform_filter1d(x, 5, mode="reflect")
    np.testing.assert_allclose(out["compiled"], expected, rtol=1e-12)
    np.testing.assert_allclose(out["results"]["float32"], expected, rtol=1e-6, atol=1e-6)
    np.testing.assert_allclose(out["results"]["strided"], expected, rtol=1e-12)
    assert out["results"]["list"] == "TypingError"


def test_build_kernels_without_a_compiler_says_so_and_changes_nothing(tmp_path: Path) -> None:
    env = {**os.environ, "PATH": str(tmp_path), "CC": "no-such-compiler"}
    gaitlab = Path(sys.executable).with_name("gaitlab")
    proc = subprocess.run(
        [str(gaitlab), "build-kernels", "--out", str(tmp_path)],
        capture_output=True,
        text=True,
        env=env,
        timeout=120,
    )
    assert proc.returncode == 1
    assert "no C compiler" in proc.stderr or "x86-64-v3" in proc.stderr
    assert "stay on numba's JIT" in proc.stderr
    assert list(tmp_path.iterdir()) == []


V3_FLAGS = "fpu vme cx16 lahf_lm popcnt sse4_1 sse4_2 ssse3 avx avx2 bmi1 bmi2 f16c fma abm movbe xsave"


def test_the_cpu_check_needs_every_x86_64_v3_feature() -> None:
    assert cpu_supports_target(f"processor\t: 0\nflags\t\t: {V3_FLAGS}\n") is True
    assert cpu_supports_target(f"flags\t\t: {V3_FLAGS.replace(' avx2', '')}\n") is False
    assert cpu_supports_target(f"flags\t\t: {V3_FLAGS.replace(' fma', '')}\n") is False
    assert cpu_supports_target("processor\t: 0\n") is False


@needs_build
def test_a_damaged_manifest_leaves_the_kernels_on_the_jit(
    monkeypatch: pytest.MonkeyPatch, caplog: pytest.LogCaptureFixture
) -> None:
    from gaitlab import kernels

    damaged = types.SimpleNamespace(
        NUMPY=np.__version__, TARGET_CPU=kernels.TARGET_CPU, EXTENSION="gaitlab.kernels", KERNELS={"x": None}
    )
    monkeypatch.setitem(sys.modules, kernels.MANIFEST_MODULE, damaged)
    with caplog.at_level(logging.WARNING, logger="gaitlab.kernels"):
        assert kernels.load_compiled_kernels() == 0  # not an exception: the CLI and the worker go on
    assert "unusable" in caplog.text


TINY = """
import math
from gaitcore.jit import njit


@njit(cache=False, error_model="numpy")
def floor_divide(a, b):
    return a // b


@njit(cache=False, nogil=True)
def spin(n):
    s = 0.0
    for i in range(n):
        s += math.sin(i * 1e-3)
    return s
"""


@needs_build
def test_each_kernel_is_compiled_with_its_own_options(tmp_path: Path) -> None:
    """pycc's defaults would hold the GIL and raise ZeroDivisionError (Python's error model)."""
    from gaitlab.kernels import compile_kernels

    (tmp_path / "tiny_kernels.py").write_text(TINY)
    sys.path.insert(0, str(tmp_path))
    try:
        tiny: Any = importlib.import_module("tiny_kernels")
    finally:
        sys.path.remove(str(tmp_path))
    assert tiny.floor_divide(7, 2) == 3
    assert tiny.spin(10) == pytest.approx(sum(math.sin(i * 1e-3) for i in range(10)))
    out = tmp_path / "built"
    path, table, signatures = compile_kernels([tiny.floor_divide, tiny.spin], out, package="tiny")
    assert signatures == 2
    assert sorted(table) == ["tiny_kernels:floor_divide", "tiny_kernels:spin"]
    spec = importlib.util.spec_from_file_location(path.name.split(".")[0], path)
    assert spec is not None
    assert spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    symbols = {name: dict(sigs) for name, (_, sigs) in table.items()}
    floor_divide = getattr(module, symbols["tiny_kernels:floor_divide"][("<i8", "<i8")])
    spin = getattr(module, symbols["tiny_kernels:spin"][("<i8",)])
    assert floor_divide(7, 2) == 3
    assert floor_divide(1, 0) == 0  # error_model="numpy"
    # nogil: while the compiled loop runs on a thread, this thread keeps running Python. With the GIL held,
    # this thread would stop for the whole call: its longest pause would be the call's duration.
    n = 30_000_000
    t0 = time.perf_counter()
    alone = spin(n)
    call_s = time.perf_counter() - t0
    done = threading.Event()
    result: list[float] = []
    worker = threading.Thread(target=lambda: (result.append(spin(n)), done.set()))
    longest_pause_s, last = 0.0, time.perf_counter()
    worker.start()
    while not done.is_set():
        now = time.perf_counter()
        longest_pause_s, last = max(longest_pause_s, now - last), now
    worker.join()
    assert result[0] == alone
    assert alone == pytest.approx(tiny.spin(n), rel=1e-12)
    assert call_s > 0.05  # long enough to tell
    assert longest_pause_s < 0.5 * call_s, (longest_pause_s, call_s)
    assert (out / "_kernels_manifest.py").read_text().count("tiny._kernels_") == 1
