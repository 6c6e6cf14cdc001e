"""The core's compiled kernels: :func:`njit`, numba's JIT loaded lazily, or machine code compiled ahead of time.

Every kernel is declared ``@njit(cache=True, ...)`` from this module. The decorator returns a
:class:`Kernel`, which runs one of two implementations of the same Python source:

- **Ahead of time.** The application may bind a table of kernels compiled for this install
  (:func:`bind_compiled`; ``gaitlab build-kernels`` builds them with ``numba.pycc`` and
  ``gaitlab.kernels.load_compiled_kernels`` binds them). A call whose argument types match a compiled
  signature exactly (:func:`type_key`) runs that machine code, and numba is never imported. A kernel is bound
  only when its :attr:`Kernel.digest` equals the digest it was built from, so an edited kernel (or a constant
  or helper kernel it uses) runs the JIT until the table is rebuilt.
- **Just in time.** Any other call goes to numba's dispatcher, created on the first such call. Processes
  after the first load its machine code from numba's cache.

Why ahead of time: a fresh process then neither imports numba nor loads its cache, which dominate the
start-up of a short analysis.

Why the cache loader (:func:`fast_cache_loads`, installed when numba is first imported here): before its
first cache load numba imports and installs every lowering registry it has (one of them probing for BLAS
through SciPy), which only a *compilation* needs; loading cached machine code needs only numba's runtime. A
cache miss still compiles as before. The timings and the numba internals relied on: ``docs/observer.md``,
"Measurements behind the code's constants", ``gaitcore.jit``.
"""

from __future__ import annotations

import enum
import hashlib
import importlib.util
import sys
import threading
import types as pytypes
from collections.abc import Callable, Iterable, Mapping
from typing import Any, cast, overload

import numpy as np

__all__ = [
    "Kernel",
    "bind_compiled",
    "compiled_kernels",
    "fast_cache_loads",
    "kernels",
    "njit",
    "numba_type_key",
    "type_key",
]

TypeKey = tuple[Any, ...]
"""Argument types of one call, as :func:`type_key` spells them."""

CompiledTable = Mapping[str, tuple[str, Mapping[TypeKey, Callable[..., Any]]]]
"""Kernel name → (digest it was built from, {argument type key: compiled function})."""

_registry: dict[str, Kernel] = {}
_compiled: dict[str, tuple[str, Mapping[TypeKey, Callable[..., Any]]]] = {}
_lock = threading.RLock()
_installed = False

_INT64_MIN, _INT64_MAX = -(1 << 63), (1 << 63) - 1


def _arg_key(value: Any) -> Any:
    """One argument's type as numba's ``typeof`` would give it (None: a type no compiled code accepts)."""
    t = type(value)
    if t is np.ndarray:
        dtype = value.dtype
        if dtype.fields is not None or dtype.kind in "VO":  # records, raw bytes, objects: never compiled here
            return None
        flags = value.flags
        layout = "C" if flags.c_contiguous else "F" if flags.f_contiguous else "A"
        return (dtype.str, value.ndim, layout, flags.writeable, flags.aligned)
    if t is float:
        return "<f8"
    if t is bool:
        return "|b1"
    if t is int:
        return "<i8" if _INT64_MIN <= value <= _INT64_MAX else None
    if t is tuple:
        return tuple(_arg_key(v) for v in value)
    if isinstance(value, np.generic):
        return value.dtype.str
    return None


def type_key(args: Iterable[Any]) -> TypeKey:
    """The argument types of a call, in the spelling :func:`numba_type_key` gives numba's types.

    Arrays: (dtype string, ndim, layout "C"/"F"/"A", writeable, aligned) — numba's layout rule (C-contiguous
    first); Python floats, ints (within int64) and bools: "<f8", "<i8", "|b1"; NumPy scalars: their dtype
    string; tuples: a tuple of their items' keys. Anything else (lists, array subclasses, record and object
    arrays, None …) is None, which matches no compiled signature.

    Parameters
    ----------
    args : iterable
        The call's positional arguments.

    Returns
    -------
    tuple
        One key per argument.
    """
    return tuple(_arg_key(a) for a in args)


def numba_type_key(nbtype: Any) -> Any:
    """:func:`type_key`'s spelling of one numba type.

    Used when a table is built (numba imported); the tests hold it to ``numba.typeof`` of real values.

    Parameters
    ----------
    nbtype : numba type

    Returns
    -------
    str, tuple or None
        The key; None for a type the compiled tables do not carry.
    """
    from numba.core import types
    from numba.np.numpy_support import as_dtype

    try:
        if isinstance(nbtype, types.Array):
            dtype = as_dtype(nbtype.dtype)
            if dtype.fields is not None or dtype.kind in "VO":
                return None
            return (dtype.str, nbtype.ndim, nbtype.layout, nbtype.mutable, nbtype.aligned)
        if isinstance(nbtype, types.Literal):
            return None
        if isinstance(nbtype, (types.Integer, types.Float, types.Boolean)):
            return as_dtype(nbtype).str
        if isinstance(nbtype, types.BaseTuple):
            parts = tuple(numba_type_key(t) for t in cast(Any, nbtype).types)
            return None if any(p is None for p in parts) else parts
    except NotImplementedError:  # a numba type without a NumPy dtype
        return None
    return None


def _code_digest(code: pytypes.CodeType, h: Any) -> None:
    """Feed what a code object computes into ``h`` (no file names or line numbers: moving a kernel is not editing it)."""
    h.update(code.co_code)
    h.update(repr((code.co_names, code.co_varnames, code.co_freevars, code.co_cellvars)).encode())
    h.update(
        repr((code.co_argcount, code.co_posonlyargcount, code.co_kwonlyargcount, code.co_flags)).encode()
    )
    for const in code.co_consts:
        if isinstance(const, pytypes.CodeType):
            _code_digest(const, h)
        else:
            h.update(repr((type(const).__name__, const)).encode())


def _names(code: pytypes.CodeType) -> set[str]:
    names = set(code.co_names)
    for const in code.co_consts:
        if isinstance(const, pytypes.CodeType):
            names |= _names(const)
    return names


def _global_digest(value: Any, seen: set[str], names: frozenset[str], depth: int = 0) -> str:
    """What a kernel sees of one global it names: numba freezes such values into the machine code.

    ``names`` are all the names the kernel's code uses, so that a module's attributes it reads
    (``consts.G``) are hashed by value too.
    """
    if isinstance(value, Kernel):
        return "kernel:" + value._digest_of(seen)
    if isinstance(value, pytypes.ModuleType):
        if depth >= 2:
            return "module:" + value.__name__
        attributes = [
            f"{n}={_global_digest(getattr(value, n), seen, names, depth + 1)}"
            for n in sorted(names)
            if n in vars(value)
        ]
        return f"module:{value.__name__}({';'.join(attributes)})"
    if isinstance(value, np.ndarray):
        data = np.ascontiguousarray(value)
        return f"array:{data.dtype.str}:{data.shape}:{hashlib.sha256(data.tobytes()).hexdigest()}"
    if isinstance(value, enum.Enum):
        return f"enum:{type(value).__qualname__}.{value.name}={value.value!r}"
    if isinstance(value, type) and issubclass(value, enum.Enum):
        return f"enum:{value.__qualname__}{[(m.name, m.value) for m in value]!r}"
    if isinstance(value, tuple):
        return "tuple(" + ",".join(_global_digest(v, seen, names, depth) for v in value) + ")"
    if value is None or isinstance(value, (bool, int, float, complex, str, bytes, np.generic)):
        return f"{type(value).__name__}:{value!r}"
    py_func = getattr(value, "py_func", None)  # a numba dispatcher not made here
    code = getattr(py_func if py_func is not None else value, "__code__", None)
    if isinstance(code, pytypes.CodeType):
        h = hashlib.sha256()
        _code_digest(code, h)
        return f"function:{getattr(value, '__qualname__', '')}:{h.hexdigest()}"
    kind = type(value)
    return f"{kind.__module__}.{kind.__qualname__}:{getattr(value, '__qualname__', getattr(value, '__name__', ''))}"


class Kernel:
    """A compiled kernel: machine code bound ahead of time when one fits the call, numba's JIT otherwise.

    Calls like the function (positional arguments for the compiled table; keyword arguments always take
    the JIT). Attributes the dispatcher has (``stats``, ``signatures`` …) are the dispatcher's.

    Attributes
    ----------
    py_func : callable
        The Python function.
    options : dict
        numba's options (``cache``, ``nogil``, ``fastmath``, ``error_model`` …).
    name : str
        ``"module:qualname"``, the kernel's name in a compiled table.
    """

    def __init__(self, py_func: Callable[..., Any], options: Mapping[str, Any]) -> None:
        self.py_func = py_func
        self.options = dict(options)
        self.name = f"{py_func.__module__}:{py_func.__qualname__}"
        self.__name__ = py_func.__name__
        self.__qualname__ = py_func.__qualname__
        self.__module__ = py_func.__module__
        self.__doc__ = py_func.__doc__
        self.__wrapped__ = py_func
        self._dispatcher: Any = None
        self._table: Mapping[TypeKey, Callable[..., Any]] | None = None  # None: not resolved yet
        self._digest: str | None = None
        with _lock:
            _registry[self.name] = self

    def __call__(self, *args: Any, **kwargs: Any) -> Any:
        """Run the compiled machine code when the argument types match a compiled signature, else numba's JIT."""
        table = self._table
        if table is None:
            table = self._resolve()
        if table and not kwargs:
            compiled = table.get(type_key(args))
            if compiled is not None:
                return compiled(*args)
        return self.dispatcher(*args, **kwargs)

    def __getattr__(self, name: str) -> Any:  # only for names the kernel itself lacks
        """Numba's dispatcher's attributes (those the kernel itself lacks)."""
        # Never for the kernel's own names: an AttributeError raised inside a property (or before __init__
        # has set an attribute) would otherwise come back here and recurse.
        if name.startswith("__") or name in _OWN_NAMES:
            raise AttributeError(f"{type(self).__name__!s} has no attribute {name!r}")
        return getattr(self.dispatcher, name)

    def __repr__(self) -> str:
        """The kernel's name."""
        return f"<Kernel {self.name}>"

    @property
    def _numba_type_(self) -> Any:
        """Numba's type for this kernel when another kernel calls it: its dispatcher's."""
        return self.dispatcher._numba_type_

    @property
    def dispatcher(self) -> Any:
        """Numba's dispatcher for the kernel (numba is imported on first use)."""
        d = self._dispatcher
        if d is None:
            with _lock:
                if self._dispatcher is None:
                    self._dispatcher = _numba_njit()(**self.options)(self.py_func)
                d = self._dispatcher
        return d

    @property
    def digest(self) -> str:
        """A hash of what the machine code is made from.

        The code without line numbers; the globals it names (constants, arrays, enums, module attributes, the
        digests of the kernels it calls); its defaults, closure and numba options. Computed once, on first use
        (after its module and callees are defined).
        """
        return self._digest_of(set())

    def _digest_of(self, seen: set[str]) -> str:
        if self._digest is not None:
            return self._digest
        if self.name in seen:  # a recursive kernel: its own name stands for itself
            return "recursive:" + self.name
        seen = seen | {self.name}
        h = hashlib.sha256()
        h.update(self.name.encode())
        h.update(repr(sorted(self.options.items())).encode())
        code = self.py_func.__code__
        _code_digest(code, h)
        names = frozenset(_names(code))
        for default in (self.py_func.__defaults__ or ()) + tuple((self.py_func.__kwdefaults__ or {}).items()):
            h.update(f"default={_global_digest(default, seen, names)};".encode())
        for cell in self.py_func.__closure__ or ():
            h.update(f"cell={_global_digest(cell.cell_contents, seen, names)};".encode())
        namespace = self.py_func.__globals__
        for name in sorted(names):
            if name in namespace:
                h.update(f"{name}={_global_digest(namespace[name], seen, names)};".encode())
        digest = h.hexdigest()
        self._digest = digest
        return digest

    def callees(self) -> list[Kernel]:
        """The kernels this kernel's code names (it calls them; their code is compiled into its own)."""
        namespace = self.py_func.__globals__
        return [
            namespace[n]
            for n in sorted(_names(self.py_func.__code__))
            if isinstance(namespace.get(n), Kernel)
        ]

    @property
    def jit_overloads(self) -> Mapping[Any, Any]:
        """Numba's compiled overloads so far, by signature (empty before the JIT ran it; numba not imported)."""
        return {} if self._dispatcher is None else self._dispatcher.overloads

    @property
    def compiled_signatures(self) -> int:
        """How many compiled signatures are bound (0: every call takes the JIT)."""
        table = self._table if self._table is not None else self._resolve()
        return len(table)

    def _resolve(self) -> Mapping[TypeKey, Callable[..., Any]]:
        with _lock:
            entry = _compiled.get(self.name)
            table: Mapping[TypeKey, Callable[..., Any]] = {}
            if entry is not None and entry[0] == self.digest:
                table = dict(entry[1])
            self._table = table
            return table


_OWN_NAMES = frozenset(vars(Kernel)) | {"py_func", "options", "name", "_dispatcher", "_table", "_digest"}
"""The kernel's own attributes, which :meth:`Kernel.__getattr__` never looks up on the dispatcher."""


@overload
def njit(func: Callable[..., Any], /) -> Kernel: ...


@overload
def njit(**options: Any) -> Callable[[Callable[..., Any]], Kernel]: ...


def njit(*args: Any, **options: Any) -> Kernel | Callable[[Callable[..., Any]], Kernel]:
    """``numba.njit`` for the core: ``@njit`` or ``@njit(cache=True, nogil=True, ...)`` returns a :class:`Kernel`.

    Signatures are not declared (numba compiles for the types a call brings; a compiled table is built
    from the signatures a representative run compiled).
    """
    if args:
        if len(args) == 1 and callable(args[0]) and not options:
            return Kernel(args[0], {})
        raise TypeError("gaitcore.jit.njit: give numba's options as keywords; signatures are not declared")

    def decorate(func: Callable[..., Any]) -> Kernel:
        return Kernel(func, options)

    return decorate


def kernels() -> dict[str, Kernel]:
    """Every kernel defined so far (in imported modules), by name."""
    with _lock:
        return dict(_registry)


def bind_compiled(table: CompiledTable) -> int:
    """Use compiled machine code for the kernels in ``table`` whose digest still matches.

    May be called before or after the kernels' modules are imported; a kernel resolves its entry on its
    first call.

    Parameters
    ----------
    table : CompiledTable
        Kernel name → (the digest it was built from, {argument type key: compiled function}).

    Returns
    -------
    int
        How many of the kernels defined so far are bound.
    """
    with _lock:
        _compiled.clear()
        _compiled.update(table)
        for kernel in _registry.values():
            kernel._table = None
        return sum(1 for kernel in _registry.values() if kernel._resolve())


def compiled_kernels() -> dict[str, int]:
    """Per kernel defined so far: how many compiled signatures are bound (0: it runs on the JIT)."""
    return {name: kernel.compiled_signatures for name, kernel in kernels().items()}


def _numba_njit() -> Any:
    """``numba.njit``, with :func:`fast_cache_loads` installed first."""
    import numba

    fast_cache_loads()
    return numba.njit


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
