"""Response bodies of the audit endpoints."""

from __future__ import annotations

import uuid
from datetime import datetime

from pydantic import BaseModel, ConfigDict, Field


class AuditEventOut(BaseModel):
    model_config = ConfigDict(from_attributes=True)
    id: int
    occurred_at: datetime = Field(description="When (UTC)")
    actor_type: str = Field(description="user, api_client or anonymous")
    actor_id: str | None
    actor_label: str | None = Field(description="E-mail or client id")
    action: str = Field(
        description="read, create, update, delete, login; throttled: a count of denied anonymous requests that "
        "were not itemised (docs/operations.md)"
    )
    resource: str = Field(description="Method and route")
    resource_id: str | None
    patient_id: uuid.UUID | None
    outcome: str = Field(
        description="success; denied (401, 403, or another clinic's data); failure (any other error)"
    )
    status_code: int
    source_ip: str | None
    hash: str


class AuditPage(BaseModel):
    items: list[AuditEventOut]
    total: int
    limit: int
    offset: int


class AuditVerification(BaseModel):
    ok: bool = Field(description="The chain is intact up to the clinic's last entry")
    checked: int = Field(description="The clinic's entries checked")
    first_bad_id: int | None = Field(description="The clinic's first entry that cannot be trusted")
    reason: str | None
