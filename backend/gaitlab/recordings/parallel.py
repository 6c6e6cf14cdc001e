"""Running independent per-stream (or per-chunk) work of an import on threads."""

from __future__ import annotations

import os
from collections.abc import Callable, Sequence
from concurrent.futures import ThreadPoolExecutor
from typing import TypeVar

T = TypeVar("T")
U = TypeVar("U")


def map_threads(fn: Callable[[T], U], items: Sequence[T]) -> list[U]:
    """``[fn(x) for x in items]`` on up to ``os.cpu_count()`` threads, results in order.

    Worth it for work that releases the GIL (nogil numba kernels, numpy on long arrays). The first failure
    in the order of ``items`` is raised, as from a plain loop.
    """
    workers = min(len(items), os.cpu_count() or 1)
    if workers <= 1:
        return [fn(x) for x in items]
    with ThreadPoolExecutor(max_workers=workers, thread_name_prefix="import") as pool:
        return list(pool.map(fn, items))
