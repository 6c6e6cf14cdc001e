"""Response bodies of the EHR endpoints (the FHIR Bundles themselves are documented in :mod:`gaitlab.fhir`)."""

from __future__ import annotations

from pydantic import BaseModel, Field


class PushOut(BaseModel):
    fhir_base_url: str = Field(description="Where the transaction was sent")
    status_code: int = Field(description="HTTP status of the EHR's answer", examples=[200])
    entries: int = Field(description="Entries in the transaction", examples=[12])
    created: int = Field(description="Entries the EHR created (0 on a resubmission)", examples=[12])
