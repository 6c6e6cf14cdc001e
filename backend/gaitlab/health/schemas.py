"""Response models of the health endpoint."""

from typing import Literal

from pydantic import BaseModel, Field


class DatabaseHealth(BaseModel):
    reachable: bool = Field(description="True when `SELECT 1` succeeded")
    migration_head: str | None = Field(description="Newest migration shipped with this version")
    migration_current: str | None = Field(description="Migration the database is at")


class HealthOut(BaseModel):
    status: Literal["ok", "degraded"] = Field(
        description="`ok` when the database is reachable and fully migrated; `degraded` otherwise"
    )
    version: str = Field(examples=["0.1.0"])
    database: DatabaseHealth
