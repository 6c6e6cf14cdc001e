"""The core's kernels compiled ahead of time for this install: ``gaitlab build-kernels``, and loading them.

Why: a one-shot ``gaitlab analyze`` otherwise imports numba and loads every kernel from numba's cache before
it analyses anything (a worker pays that once). Machine code compiled at install time into one extension
module imports in a small fraction of that time, and numba is then not imported at all (the timings:
``docs/operations.md``, "Measurements behind the code's constants").

How (:func:`build_compiled_kernels`):

1. A representative run on the JIT — the worker's warm-up (a simulated walk imported from canonical CSV,
   analysed with 4, 3 and 2 sensors) and the paper's method — makes numba compile every kernel for the
   argument types the product calls it with.
2. ``numba.pycc`` compiles those signatures, from the same Python source, with each kernel's own options
   (``nogil``, ``fastmath``, ``error_model``) for :data:`TARGET_CPU`, into ``gaitlab/_kernels_<id>.so``;
   ``gaitlab/_kernels_manifest.py`` names it and lists, per kernel, its digest and its signatures.
   numba's pycc is deprecated (pending removal); a numba without it leaves the kernels on the JIT.
3. :func:`load_compiled_kernels`, called where a process starts analysing (the CLI, the worker, the bench),
   binds the table to :mod:`gaitcore.jit` when the manifest matches this NumPy and the CPU supports
   :data:`TARGET_CPU`. A call whose argument types match a compiled signature exactly runs it; any other call,
   and any kernel whose digest changed since the build, runs on numba's JIT as before.

Equality: on the 2-core machine (AMD EPYC, znver3) the hour's result document is byte-identical with the
compiled kernels and with the JIT; ``tests/app/test_kernels.py`` holds the two to each other.
The Docker image has no C compiler, so it runs the JIT (its worker warms up before its first job).
``GAITLAB_KERNELS=jit`` in the environment makes a process ignore the compiled kernels.
"""

from __future__ import annotations

import contextlib
import hashlib
import importlib
import logging
import os
import platform
import shutil
import sys
import tempfile
import time
import warnings
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from gaitcore.jit import Kernel, bind_compiled, kernels, numba_type_key

TARGET_CPU = "x86-64-v3"
"""LLVM's CPU for the compiled kernels: x86-64 with AVX2 and FMA (2013 on), the same instructions numba's JIT
picks on the machines measured here, so the same results."""

_X86_64_V3_FLAGS = frozenset(
    [
        "cx16",
        "lahf_lm",
        "popcnt",
        "sse4_1",
        "sse4_2",
        "ssse3",
        "avx",
        "avx2",
        "bmi1",
        "bmi2",
        "f16c",
        "fma",
        "abm",
        "movbe",
        "xsave",
    ]
)
"""/proc/cpuinfo's names for the features x86-64-v3 requires (``abm``: LZCNT)."""

log = logging.getLogger("gaitlab.kernels")

MANIFEST_MODULE = "gaitlab._kernels_manifest"
ENV_VAR = "GAITLAB_KERNELS"


class KernelBuildError(RuntimeError):
    """The kernels cannot be compiled ahead of time here (the message says why); they stay on the JIT."""


def cpu_supports_target(cpuinfo: str | None = None) -> bool:
    """Whether this machine runs :data:`TARGET_CPU` code: Linux on x86-64 with every flag it needs."""
    if cpuinfo is None:
        if not sys.platform.startswith("linux") or platform.machine().lower() not in ("x86_64", "amd64"):
            return False
        try:
            with open("/proc/cpuinfo", encoding="ascii", errors="replace") as f:
                cpuinfo = f.read(200_000)
        except OSError:
            return False
    for line in cpuinfo.splitlines():
        if line.startswith("flags"):
            return set(line.partition(":")[2].split()) >= _X86_64_V3_FLAGS
    return False


def missing_build_prerequisite() -> str | None:
    """Why the kernels cannot be compiled here (None: they can)."""
    if not cpu_supports_target():
        return f"this machine does not run {TARGET_CPU} code (Linux on x86-64 with AVX2/FMA)"
    if shutil.which(os.environ.get("CC", "cc")) is None and shutil.which("gcc") is None:
        return "no C compiler (cc/gcc) on PATH: numba.pycc links the kernels with one"
    return None


def load_compiled_kernels() -> int:
    """Bind this install's compiled kernels (if built and runnable here); returns how many the table holds.

    Idempotent; call it where a process starts analysing (before or after importing the core). A kernel uses
    its entry only while its digest matches (:func:`gaitcore.jit.compiled_kernels` tells which do). 0 means
    every kernel runs on numba's JIT: none built (``gaitlab build-kernels``), built for another NumPy, a CPU
    without :data:`TARGET_CPU`'s instructions, or ``GAITLAB_KERNELS=jit``.
    """
    if os.environ.get(ENV_VAR, "").strip().lower() == "jit":
        return 0
    try:
        manifest = importlib.import_module(MANIFEST_MODULE)
        if np.__version__ != manifest.NUMPY or manifest.TARGET_CPU != TARGET_CPU:
            return 0
        if not cpu_supports_target():
            return 0
        extension = importlib.import_module(manifest.EXTENSION)
        table = {
            name: (digest, {key: getattr(extension, symbol) for key, symbol in signatures})
            for name, (digest, signatures) in manifest.KERNELS.items()
        }
    except ImportError:  # not built (or removed)
        return 0
    except Exception:  # a damaged manifest, or one from another version of this module: never fatal
        log.warning(
            "the compiled kernels' manifest is unusable; the kernels run on numba's JIT", exc_info=True
        )
        return 0
    bind_compiled(table)
    return len(table)


def exercise_kernels() -> None:
    """Call every kernel of the product's analysis path with the argument types an upload calls it with.

    A 20 m simulated walk with a turn, imported from canonical CSV bytes, analysed with 4 sensors (``best``
    and ``paper``), 3 and 2 sensors, and the result documents. The build's representative run (on the JIT)
    and the worker's warm-up (:func:`gaitlab.analyses.worker.warm_up`).
    """
    from gaitcore.pipeline import AnalysisConfig
    from gaitcore.simulate import GaitScenario, simulate
    from gaitlab.analyses.document import analysis_document
    from gaitlab.analyses.runner import BodySize, analyze_recording
    from gaitlab.importers import load_bytes
    from gaitlab.importers.canonical import simulated_canonical_csv

    walk = simulate(GaitScenario(name="kernels", walk_distance_m=20.0, turns_deg=(180.0,)), seed=0)
    recording = load_bytes("kernels.csv", simulated_canonical_csv(walk))
    for config in (
        AnalysisConfig(),
        AnalysisConfig(method="paper"),
        AnalysisConfig(sensors=3, thigh="left"),
        AnalysisConfig(sensors=2),
    ):
        analysis_document(analyze_recording(recording, BodySize(height_m=1.75), config))


@dataclass(frozen=True)
class BuildReport:
    """What :func:`build_compiled_kernels` compiled."""

    path: Path
    kernels: tuple[str, ...]
    signatures: int
    not_exercised: tuple[str, ...]
    seconds: float


@contextlib.contextmanager
def _pycc_with_each_kernels_options(options: dict[Any, tuple[Any, dict[str, Any]]]) -> Iterator[Any]:
    """numba.pycc's CC, compiling each function with its own numba options instead of pycc's defaults.

    pycc compiles every exported function with one default set of flags (no ``nogil``: the GIL held through
    the call; no ``fastmath``; Python's error model). Its call to ``compile_extra`` is given the flags numba's
    JIT derives from the kernel's options instead (``parse_as_flags``, as the dispatcher does).
    """
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # pycc's pending-deprecation warning, on import
        try:
            pycc: Any = importlib.import_module("numba.pycc")
            pycc_compiler: Any = importlib.import_module("numba.pycc.compiler")
            flags_class: Any = importlib.import_module("numba.core.compiler").Flags
        except ImportError as e:
            raise KernelBuildError(f"numba.pycc is not available ({e})") from None
    original = pycc_compiler.compile_extra
    hooked: list[Any] = []  # the functions compiled through the hook

    def compile_extra(typingctx: Any, targetctx: Any, func: Any, args: Any, return_type: Any, flags: Any,
                      locals: Any, library: Any = None, **kwargs: Any) -> Any:  # fmt: skip
        descriptor, target_options = options[func]
        hooked.append(func)
        own = flags_class()
        descriptor.options.parse_as_flags(own, target_options)
        own.no_compile = flags.no_compile
        own.no_cpython_wrapper = flags.no_cpython_wrapper
        own.no_cfunc_wrapper = True
        own.nrt = flags.nrt
        return original(typingctx, targetctx, func, args, return_type, own, locals, library=library, **kwargs)

    pycc_compiler.compile_extra = compile_extra
    try:
        yield pycc.CC, hooked
    finally:
        pycc_compiler.compile_extra = original


def build_compiled_kernels(out_dir: Path | None = None) -> BuildReport:
    """Compile the core's kernels ahead of time into ``out_dir`` (default: the installed ``gaitlab`` package).

    Raises
    ------
    KernelBuildError
        On a platform or CPU without :data:`TARGET_CPU`, without numba.pycc or without a C compiler.
    """
    t0 = time.perf_counter()
    missing = missing_build_prerequisite()
    if missing is not None:
        raise KernelBuildError(missing)
    target = Path(out_dir) if out_dir is not None else Path(__file__).resolve().parent
    bind_compiled({})  # the representative run must compile on the JIT
    exercise_kernels()
    everything = kernels()
    called_by_kernels = {callee.name for kernel in everything.values() for callee in kernel.callees()}
    not_exercised = tuple(
        name
        for name, kernel in sorted(everything.items())
        if not kernel.jit_overloads and name not in called_by_kernels
    )
    path, exported, signatures = compile_kernels(list(everything.values()), target)
    return BuildReport(
        path=path,
        kernels=tuple(exported),
        signatures=signatures,
        not_exercised=not_exercised,
        seconds=time.perf_counter() - t0,
    )


def compile_kernels(
    chosen: list[Kernel], target: Path, package: str = "gaitlab"
) -> tuple[Path, dict[str, tuple[str, list[tuple[Any, str]]]], int]:
    """Compile the signatures the JIT compiled for ``chosen`` into one extension module in ``target``.

    Writes ``_kernels_<id>.so`` (named by its content) and ``_kernels_manifest.py``, which names it as a
    module of ``package``; removes other builds there. Returns the module's path, the manifest's table and
    the number of signatures.
    """
    exported: dict[str, tuple[str, list[tuple[Any, str]]]] = {}
    options: dict[Any, tuple[Any, dict[str, Any]]] = {}
    entries: list[tuple[str, Kernel, Any]] = []
    for kernel in sorted(chosen, key=lambda k: k.name):
        signatures = []
        for overload in kernel.jit_overloads.values():
            key = tuple(numba_type_key(t) for t in overload.signature.args)
            if any(k is None for k in key):
                continue
            symbol = f"k{len(entries)}"
            entries.append((symbol, kernel, overload.signature))
            signatures.append((key, symbol))
        if signatures:
            exported[kernel.name] = (kernel.digest, signatures)
            options[kernel.py_func] = (kernel.dispatcher.targetdescr, kernel.dispatcher.targetoptions)
    if not entries:
        raise KernelBuildError("the representative run compiled no kernel")

    numba_version = importlib.import_module("numba").__version__
    header = {"TARGET_CPU": TARGET_CPU, "NUMPY": np.__version__, "NUMBA": numba_version}
    build_id = hashlib.sha256(repr((header, sorted(exported.items()))).encode()).hexdigest()[:12]
    module = f"_kernels_{build_id}"  # named by its content: a manifest never names another build's module
    target.mkdir(parents=True, exist_ok=True)
    with _pycc_with_each_kernels_options(options) as (CC, hooked), tempfile.TemporaryDirectory() as tmp:
        cc = CC(module, source_module="gaitlab.kernels")
        cc.output_dir = tmp
        cc.target_cpu = TARGET_CPU
        for symbol, kernel, signature in entries:
            cc.export(symbol, signature)(kernel.py_func)
        try:
            cc.compile()
        except Exception as e:  # the compiler's or linker's own message
            raise KernelBuildError(f"numba.pycc failed: {type(e).__name__}: {e}") from e
        if len(hooked) != len(entries):  # a numba whose pycc no longer compiles through the hook
            raise KernelBuildError(
                f"numba.pycc compiled {len(hooked)} of {len(entries)} signatures with the kernels' own options"
            )
        built = target / cc.output_file
        partial = built.with_name(built.name + ".tmp")
        shutil.copyfile(Path(tmp) / cc.output_file, partial)
        partial.replace(built)  # atomic in the target folder
    manifest = target / "_kernels_manifest.py"
    lines = [
        '"""Generated by `gaitlab build-kernels` (gaitlab.kernels): the compiled kernels of this install."""',
        f"EXTENSION = {(package + '.' + module)!r}",
        *(f"{key} = {value!r}" for key, value in header.items()),
        f"KERNELS = {exported!r}",
        "",
    ]
    partial = manifest.with_suffix(".tmp")
    partial.write_text("\n".join(lines), encoding="utf-8")
    partial.replace(manifest)  # from here on, processes load the new module
    for old in target.glob("_kernels_*.so"):
        if old != built:
            old.unlink()  # a process that has it loaded keeps its mapping
    importlib.invalidate_caches()
    return built, exported, len(entries)
