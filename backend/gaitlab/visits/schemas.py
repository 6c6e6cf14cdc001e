"""Request and response bodies of the visit endpoints."""

from __future__ import annotations

import uuid
from datetime import UTC, datetime
from typing import Literal

from pydantic import AwareDatetime, BaseModel, ConfigDict, Field, field_validator

VisitTest = Literal["straight_walk", "timed_up_and_go", "free_walk"]


def _in_utc_range(value: datetime | None) -> datetime | None:
    """A visit time that is a date and time in UTC too (years 1 to 9999): ``0001-01-01T00:00+14:00`` is
    year 0 in UTC, which the database stores but cannot give back (it was a DataError naming no field)."""
    if value is None:
        return None
    try:
        value.astimezone(UTC)
    except OverflowError:
        raise ValueError("expected a date and time between 0001-01-01 and 9999-12-31 in UTC") from None
    return value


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

    _visit_at_in_utc_range = field_validator("visit_at")(_in_utc_range)


class VisitPatch(BaseModel):
    model_config = ConfigDict(extra="forbid")

    visit_at: AwareDatetime | None = Field(default=None, examples=["2026-03-14T10:30:00+01:00"])
    condition: str | None = Field(default=None, max_length=200, examples=["medication ON"])
    test: VisitTest | None = Field(default=None, examples=["timed_up_and_go"])
    notes: str | None = Field(default=None, max_length=10000, examples=["repeated twice"])

    _visit_at_in_utc_range = field_validator("visit_at")(_in_utc_range)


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
