"""Independent per-sensor (or per-chunk) work on threads.

The heavy parts are numpy and nogil numba kernels, which release the GIL.
"""

from __future__ import annotations

import os
from collections.abc import Callable, Sequence
from concurrent.futures import ThreadPoolExecutor
from typing import TypeVar

T = TypeVar("T")
U = TypeVar("U")


def map_concurrently(fn: Callable[[T], U], items: Sequence[T]) -> list[U]:
    """``[fn(x) for x in items]`` on up to ``os.cpu_count()`` threads, results in order.

    The first failure in the order of ``items`` is raised, as from a plain loop.

    Parameters
    ----------
    fn : callable
        Applied to each item; must be safe to run on several threads at once.
    items : sequence

    Returns
    -------
    list
        ``fn(x)`` for each item, in the order of ``items``.
    """
    workers = min(len(items), os.cpu_count() or 1)
    if workers <= 1:
        return [fn(x) for x in items]
    with ThreadPoolExecutor(max_workers=workers, thread_name_prefix="gaitcore") as pool:
        futures = [pool.submit(fn, x) for x in items]
        return [f.result() for f in futures]
