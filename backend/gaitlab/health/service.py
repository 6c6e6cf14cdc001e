"""Work out the service's health."""

from __future__ import annotations

import logging
from functools import cache

from sqlalchemy import Engine
from sqlalchemy.exc import SQLAlchemyError

from gaitlab import __version__
from gaitlab.health import repository
from gaitlab.health.schemas import DatabaseHealth, HealthOut
from gaitlab.platform.migrations import current_revision, head_revision

log = logging.getLogger(__name__)


@cache
def _shipped_head() -> str | None:
    """The migration head this process ships, read once: parsing every migration file is too much CPU for each
    health probe to pay (and, during a flood, to wait for a core to pay)."""
    return head_revision()


def check_health(engine: Engine) -> HealthOut:
    """Probe the database and compare its migration with the shipped head."""
    head = _shipped_head()
    reachable = False
    current: str | None = None
    try:
        repository.ping(engine)
        reachable = True
        current = current_revision(engine)
    except SQLAlchemyError as exc:
        log.warning("health: database unreachable: %s", type(exc).__name__)
    ok = reachable and current == head
    return HealthOut(
        status="ok" if ok else "degraded",
        version=__version__,
        database=DatabaseHealth(reachable=reachable, migration_head=head, migration_current=current),
    )
