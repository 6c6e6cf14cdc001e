"""The analysis worker: ``python -m gaitlab.analyses.worker`` (any number, on any machine, same DATABASE_URL).

Runs procrastinate's worker on the ``analyses`` queue and, next to it, the stalled-job sweeper: jobs whose
worker stopped sending heartbeats (killed, machine lost) for ``WORKER_STALLED_AFTER_S`` go back to the queue
and are run again (the task is idempotent by analysis id). SIGTERM / Ctrl-C stop it gracefully. Before it
takes jobs it analyses a short simulated walk once (:func:`warm_up`).
"""

from __future__ import annotations

import asyncio
import contextlib
import logging
import socket
import sys
import time

import procrastinate

from gaitcore.jit import compiled_kernels
from gaitlab.analyses.runner import tune_allocator
from gaitlab.analyses.tasks import QUEUE, worker_app
from gaitlab.config import Settings, get_settings
from gaitlab.kernels import exercise_kernels, load_compiled_kernels

log = logging.getLogger("gaitlab.worker")


def warm_up() -> float:
    """Run the analysis path once, as an upload runs it; returns the seconds it took.

    A fresh process pays numba's start and the loading of each cached kernel on its first analysis, unless
    the install's compiled kernels are bound; run here, before the first job, so the first clinic's upload
    after a restart does not wait for them. The run is
    :func:`gaitlab.kernels.exercise_kernels` (the same one the kernels' build compiles from): a canonical CSV
    imported from bytes, the analysis with 4, 3 and 2 sensors and the paper's method, and the result
    documents (nothing is stored).
    """
    t0 = time.perf_counter()
    exercise_kernels()
    return time.perf_counter() - t0


async def retry_stalled_jobs(app: procrastinate.App, stalled_after_s: float, every_s: float) -> None:
    """Forever: put the running jobs of workers silent for ``stalled_after_s`` back in the queue."""
    while True:
        try:
            stalled = await app.job_manager.get_stalled_jobs(
                queue=QUEUE, seconds_since_heartbeat=stalled_after_s
            )
            for job in stalled:
                log.warning("job %s (%s) stalled: its worker stopped; retrying it", job.id, job.task_kwargs)
                await app.job_manager.retry_job(job)
        except Exception:  # a hiccup of the database must not stop the worker
            log.exception("stalled-job sweep failed; trying again")
        await asyncio.sleep(every_s)


async def serve(settings: Settings) -> None:
    """Open the connector and run the worker and the sweeper until stopped."""
    assert settings.database_url
    app = worker_app(settings.database_url)
    async with app.open_async():
        sweeper = asyncio.create_task(
            retry_stalled_jobs(app, settings.worker_stalled_after_s, max(0.5, settings.worker_heartbeat_s))
        )
        try:
            await app.run_worker_async(
                queues=[QUEUE],
                name=f"gaitlab-{socket.gethostname()}",
                concurrency=settings.worker_concurrency,
                update_heartbeat_interval=settings.worker_heartbeat_s,
                stalled_worker_timeout=settings.worker_stalled_after_s,
                install_signal_handlers=True,
            )
        finally:
            sweeper.cancel()
            with contextlib.suppress(asyncio.CancelledError):
                await sweeper


def main() -> int:
    try:
        settings = get_settings()
    except ValueError as exc:  # a setting refused (pydantic's message names it): one message, no traceback
        print(f"gaitlab worker: invalid configuration: {exc}", file=sys.stderr)
        return 2
    level = "DEBUG" if settings.log_level == "trace" else settings.log_level.upper()  # no TRACE in logging
    logging.basicConfig(level=level, format="%(asctime)s %(levelname)s [%(name)s] %(message)s")
    if not settings.database_url:
        print("gaitlab worker: DATABASE_URL is not set", file=sys.stderr)
        return 2
    log.info("analysis worker starting (concurrency %d)", settings.worker_concurrency)
    tune_allocator()  # before any analysis's import (also when the warm-up fails)
    available = load_compiled_kernels()  # this install's compiled kernels, if built (gaitlab.kernels)
    log.info("warming up: analysing a simulated walk (after an install it compiles the kernels: 15–60 s)")
    try:
        log.info("warmed up in %.1f s", warm_up())
        used = sum(1 for n in compiled_kernels().values() if n)
        log.info("compiled kernels in use: %d (this install built %d; 0: numba's JIT)", used, available)
    except Exception:  # the jobs report their own errors; a failed warm-up only costs the first job time
        log.exception("warm-up failed; the first analysis will take longer")
    asyncio.run(serve(settings))
    log.info("analysis worker stopped")
    return 0


if __name__ == "__main__":
    sys.exit(main())
