"""Request and response bodies of the clinic settings endpoints."""

from __future__ import annotations

import uuid
from datetime import datetime
from typing import Any

from pydantic import BaseModel, ConfigDict, Field

_MAPPING_EXAMPLE: dict[str, Any] = {
    "time_column": "t",
    "time_unit": "s",
    "delimiter": ",",
    "columns": [
        {"column": f"ls_{q}{a}", "location": "left_shank", "quantity": qn, "axis": a, "unit": u}
        for q, qn, u in (("a", "acc", "mps2"), ("g", "gyr", "radps"))
        for a in ("x", "y", "z")
    ],
}


class SensorAssignmentIn(BaseModel):
    model_config = ConfigDict(extra="forbid")

    location: str = Field(
        min_length=1,
        max_length=40,
        description="Body location (lower case and underscores): left_shank, right_shank, left_thigh, "
        "right_thigh, or another such as lumbar",
        examples=["left_shank"],
    )


class SensorAssignmentOut(BaseModel):
    model_config = ConfigDict(from_attributes=True)

    device_id: str = Field(
        description="Normalised device id: a MAC as EB:94:2C:ED:94:72, a serial in upper case",
        examples=["EB:94:2C:ED:94:72"],
    )
    location: str = Field(description="Where the clinic wears the device", examples=["left_shank"])
    updated_by: uuid.UUID | None = Field(description="Who last set it")
    updated_at: datetime = Field(description="When it was last set")


class SensorAssignmentList(BaseModel):
    items: list[SensorAssignmentOut] = Field(description="The clinic's devices, by device id")


class ColumnTemplateIn(BaseModel):
    model_config = ConfigDict(extra="forbid")

    name: str = Field(
        min_length=1, max_length=100, description="Unique within the clinic", examples=["lab wide CSV"]
    )
    mapping: dict[str, Any] = Field(
        description="A column mapping: time_column, time_unit (s, ms, us; default s), delimiter (default ','), "
        "columns: [{column, location, quantity (acc|gyr), axis (x|y|z), unit (acc: g, mps2; gyr: dps, "
        "radps)}]; every mapped location needs all six columns; optional_locations (default none) lists "
        "locations a file may lack as a whole. Its own 'name', if any, is replaced by the template's.",
        examples=[_MAPPING_EXAMPLE],
    )


class ColumnTemplateOut(BaseModel):
    model_config = ConfigDict(from_attributes=True)

    id: uuid.UUID = Field(description="Template id")
    name: str = Field(description="Unique within the clinic", examples=["lab wide CSV"])
    mapping: dict[str, Any] = Field(description="The validated mapping (ColumnMapping.to_dict())")
    created_by: uuid.UUID | None = Field(description="Who created it")
    created_at: datetime = Field(description="When it was created")
    updated_at: datetime = Field(description="When it was last changed")


class ColumnTemplateList(BaseModel):
    items: list[ColumnTemplateOut] = Field(description="The clinic's templates, by name")


class TrendSettings(BaseModel):
    """What a clinic's trends, reports and FHIR exports show (``docs/metrics.md``, "Trends and reports")."""

    model_config = ConfigDict(extra="forbid", from_attributes=True)

    trend_sensors: int | None = Field(
        default=None,
        ge=2,
        le=4,
        description="Sensor configuration shown (2, 3 or 4); null: the most sensors each visit was analysed "
        "with. Other analyses stay on the session's comparison panel.",
        examples=[None],
    )
    trend_method: str = Field(
        default="best",
        min_length=1,
        max_length=40,
        description="Estimator shown: best (the default method) or another of the analysis methods (paper: "
        "the published reference method)",
        examples=["best"],
    )
    min_steps_for_mean: int = Field(
        default=10,
        ge=1,
        le=10_000,
        description="A visit whose means rest on fewer steps than this is marked unreliable and drawn apart",
        examples=[10],
    )
