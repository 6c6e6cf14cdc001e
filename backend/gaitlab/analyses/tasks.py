"""The durable analysis job's second half: the task the worker runs.

The procrastinate app and the enqueue are in :mod:`gaitlab.analyses.queue`, which the request-side service
imports; this module imports the queue and the job's steps (:mod:`gaitlab.analyses.job`), and neither of
them imports it. The task is idempotent by analysis id: a retried job (its
worker was killed) starts over and replaces any partial result in one transaction. Progress is written in short transactions of its own, for the page's progress bar.
"""

from __future__ import annotations

import logging
import time
import uuid

import procrastinate

from gaitcore.errors import GaitCoreError
from gaitlab.analyses import job as analysis_job
from gaitlab.analyses.queue import QUEUE, TASK_NAME, app, procrastinate_url
from gaitlab.config import get_settings
from gaitlab.db import UnitOfWork, engine_units, get_engine, normalise_url
from gaitlab.importers import ImportLimits, RecordingImportError
from gaitlab.recordings.storage import RawFileMissingError, RawStore

log = logging.getLogger(__name__)

__all__ = ["QUEUE", "TASK_NAME", "analyze", "app", "run_analysis", "worker_app"]


def worker_app(database_url: str) -> procrastinate.App:
    """The app bound to ``database_url`` (a psycopg connector on the same database as everything else)."""
    return app.with_connector(
        procrastinate.PsycopgConnector(conninfo=procrastinate_url(normalise_url(database_url)))
    )


def run_analysis(
    analysis_id: uuid.UUID,
    units: UnitOfWork,
    store: RawStore,
    step_delay_s: float = 0.0,
    limits: ImportLimits | None = None,
) -> None:
    """Run one analysis end to end (what the job does); safe to run again for the same id.

    ``limits``: the import limits (default: the settings', as at upload)."""
    limits = limits or get_settings().import_limits()
    with units() as session:
        job = analysis_job.start(session, analysis_id)
    if job is None:
        log.info("analysis %s: already done, gone or refused (see its status); nothing to do", analysis_id)
        return

    def progress(value: float) -> None:
        if step_delay_s:
            time.sleep(step_delay_s)
        with units() as session:
            analysis_job.set_progress(session, analysis_id, value)

    try:
        progress(0.1)
        with units() as session:
            raw = store.read(session, job.sha256)
        progress(0.3)
        result = analysis_job.compute(job, raw, limits)
        progress(0.8)
        with units() as session:
            analysis_job.store_result(session, job, result)
    except (RecordingImportError, GaitCoreError, RawFileMissingError) as exc:
        log.info("analysis %s failed: %s", analysis_id, exc)
        with units() as session:
            analysis_job.mark_failed(session, analysis_id, str(exc))
    except Exception as exc:
        log.exception("analysis %s: unexpected error", analysis_id)
        with units() as session:
            analysis_job.mark_failed(session, analysis_id, f"internal error ({type(exc).__name__}): {exc}")
        raise


@app.task(name=TASK_NAME, queue=QUEUE)
def analyze(analysis_id: str) -> None:
    """The procrastinate task: run analysis ``analysis_id`` with the worker's settings."""
    settings = get_settings()
    run_analysis(
        uuid.UUID(analysis_id), engine_units(get_engine()), RawStore(), settings.analysis_step_delay_s
    )
