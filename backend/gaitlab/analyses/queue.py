"""The analysis queue: the procrastinate app and the enqueue of a job (the first half of the job's life).

The job is deferred on the *request's own* database connection (``configure(connection=…)``), so the job
row and the analysis row commit — or roll back — together. It is deferred by task name, so this module
needs nothing of the task itself: :mod:`gaitlab.analyses.service` imports it, :mod:`gaitlab.analyses.tasks`
(the second half: the task the worker runs) imports it and :mod:`gaitlab.analyses.job`, and nothing imports
back.
"""

from __future__ import annotations

import uuid

import procrastinate
from sqlalchemy.orm import Session

QUEUE = "analyses"
TASK_NAME = "gaitlab.analyze"


def procrastinate_url(url: str) -> str:
    """The libpq URL procrastinate's psycopg connector wants (``postgresql+psycopg://`` → ``postgresql://``)."""
    for prefix in ("postgresql+psycopg://", "postgres://"):
        if url.startswith(prefix):
            return "postgresql://" + url[len(prefix) :]
    return url


app = procrastinate.App(connector=procrastinate.PsycopgConnector(), import_paths=[])
"""The procrastinate app; the worker swaps in a connector bound to DATABASE_URL (``with_connector``)."""


def defer_analysis(session: Session, analysis_id: uuid.UUID) -> int:
    """Enqueue the job of ``analysis_id`` inside ``session``'s transaction; returns the job id."""
    dbapi = session.connection().connection.dbapi_connection
    job_id: int = app.configure_task(
        TASK_NAME, queue=QUEUE, connection=dbapi, lock=f"analysis:{analysis_id}"
    ).defer(analysis_id=str(analysis_id))
    return job_id
