"""Request and response bodies of the patient endpoints."""

from __future__ import annotations

import uuid
from datetime import date, datetime
from typing import Literal

from pydantic import BaseModel, ConfigDict, Field

Sex = Literal["female", "male", "other", "unknown"]


class _Body(BaseModel):
    model_config = ConfigDict(extra="forbid")


class PatientFields(_Body):
    name: str = Field(min_length=1, max_length=200, description="Full name", examples=["Ada Example"])
    birth_date: date | None = Field(default=None, description="Date of birth", examples=["1951-04-02"])
    sex: Sex = Field(default="unknown", description="Sex", examples=["female"])
    height_m: float | None = Field(
        default=None, gt=0.5, lt=2.5, description="Body height, m", examples=[1.68]
    )
    shank_left_m: float | None = Field(
        default=None, gt=0.1, lt=1.0, description="Left shank length (knee to ankle), m", examples=[0.42]
    )
    shank_right_m: float | None = Field(
        default=None, gt=0.1, lt=1.0, description="Right shank length, m", examples=[0.42]
    )
    thigh_left_m: float | None = Field(
        default=None, gt=0.1, lt=1.0, description="Left thigh length (hip to knee), m", examples=[0.44]
    )
    thigh_right_m: float | None = Field(
        default=None, gt=0.1, lt=1.0, description="Right thigh length, m", examples=[0.44]
    )
    diagnosis: str | None = Field(
        default=None,
        max_length=300,
        description="Diagnosis",
        examples=["idiopathic Parkinson's disease, H&Y 2"],
    )
    notes: str | None = Field(
        default=None, max_length=10000, description="Free-text notes", examples=["uses a cane"]
    )


class PatientIn(PatientFields):
    mrn: str = Field(
        min_length=1,
        max_length=64,
        pattern=r"\S",
        description="Medical record number, unique within the clinic",
        examples=["MRN-000123"],
    )


class PatientPatch(_Body):
    """Only the fields given are changed; ``null`` clears an optional field."""

    mrn: str | None = Field(default=None, min_length=1, max_length=64, pattern=r"\S", examples=["MRN-000123"])
    name: str | None = Field(default=None, min_length=1, max_length=200, examples=["Ada Example"])
    birth_date: date | None = Field(default=None, examples=["1951-04-02"])
    sex: Sex | None = Field(default=None, examples=["female"])
    height_m: float | None = Field(default=None, gt=0.5, lt=2.5, examples=[1.68])
    shank_left_m: float | None = Field(default=None, gt=0.1, lt=1.0, examples=[0.42])
    shank_right_m: float | None = Field(default=None, gt=0.1, lt=1.0, examples=[0.42])
    thigh_left_m: float | None = Field(default=None, gt=0.1, lt=1.0, examples=[0.44])
    thigh_right_m: float | None = Field(default=None, gt=0.1, lt=1.0, examples=[0.44])
    diagnosis: str | None = Field(default=None, max_length=300, examples=["PD"])
    notes: str | None = Field(default=None, max_length=10000, examples=["uses a cane"])


class PatientOut(PatientIn):
    model_config = ConfigDict(from_attributes=True)

    id: uuid.UUID = Field(description="Patient id", examples=["3c2b0f4e-6a5d-4e1f-9b8a-7c6d5e4f3a21"])
    created_at: datetime = Field(description="When the record was created")
    updated_at: datetime = Field(description="When the record was last changed")


StepLengthTrend = Literal["up", "down", "stable"]


class PatientListItem(PatientOut):
    """A patient of the list, with the summary the list shows (no extra request per row)."""

    last_visit_at: datetime | None = Field(
        default=None, description="When the patient's most recent visit took place (null: no visit yet)"
    )
    step_length_trend: StepLengthTrend | None = Field(
        default=None,
        description="Step length at the last visit against the visit before, in the patient's default "
        "configuration (the one with the most visits with a step length; ties: the richest): 'stable' when "
        "the change is below the MCID (3.6 cm). Null with fewer than two such visits.",
        examples=["stable"],
    )


class PatientPage(BaseModel):
    items: list[PatientListItem] = Field(description="This page of patients, by name")
    total: int = Field(description="Patients matching the search", examples=[42])
    limit: int = Field(description="Page size", examples=[50])
    offset: int = Field(description="Index of the first item", examples=[0])


class PatientSearch(_Body):
    """A search of the patient list; sent as a POST body so names and MRNs stay out of URLs and logs."""

    q: str | None = Field(
        default=None,
        max_length=200,
        description="Part of the name or MRN (case-insensitive); null or empty: every patient",
        examples=["example"],
    )
    page: int = Field(default=1, ge=1, description="Page number, from 1", examples=[1])
    page_size: int = Field(default=50, ge=1, le=200, description="Page size", examples=[50])
