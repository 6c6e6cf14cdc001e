"""Request and response bodies of the visit endpoints."""

from __future__ import annotations

import uuid
from datetime import datetime
from typing import Literal

from pydantic import AwareDatetime, BaseModel, ConfigDict, Field

VisitTest = Literal["straight_walk", "timed_up_and_go", "free_walk"]


class VisitIn(BaseModel):
    model_config = ConfigDict(extra="forbid")

    visit_at: AwareDatetime = Field(
        description="Date and time of the session, with its UTC offset",
        examples=["2026-03-14T10:30:00+01:00"],
    )
    condition: str | None = Field(
        default=None,
        max_length=200,
        description="Condition of the test: medication state, DBS settings…",
        examples=["medication OFF, DBS on 130 Hz"],
    )
    test: VisitTest = Field(
        default="straight_walk", description="Walking test performed", examples=["straight_walk"]
    )
    notes: str | None = Field(
        default=None, max_length=10000, description="Free-text notes", examples=["tired"]
    )


class VisitPatch(BaseModel):
    model_config = ConfigDict(extra="forbid")

    visit_at: AwareDatetime | None = Field(default=None, examples=["2026-03-14T10:30:00+01:00"])
    condition: str | None = Field(default=None, max_length=200, examples=["medication ON"])
    test: VisitTest | None = Field(default=None, examples=["timed_up_and_go"])
    notes: str | None = Field(default=None, max_length=10000, examples=["repeated twice"])


class VisitOut(BaseModel):
    model_config = ConfigDict(from_attributes=True)

    id: uuid.UUID = Field(description="Visit id", examples=["9d8c7b6a-5f4e-4d3c-8b2a-1f0e9d8c7b6a"])
    patient_id: uuid.UUID = Field(
        description="The patient", examples=["3c2b0f4e-6a5d-4e1f-9b8a-7c6d5e4f3a21"]
    )
    visit_at: datetime = Field(description="Date and time of the session")
    condition: str | None = Field(description="Condition of the test", examples=["medication ON"])
    test: VisitTest = Field(description="Walking test", examples=["straight_walk"])
    notes: str | None = Field(description="Notes", examples=[None])
    created_at: datetime = Field(description="When the visit was recorded")


class VisitList(BaseModel):
    items: list[VisitOut] = Field(description="The patient's visits, newest first")
