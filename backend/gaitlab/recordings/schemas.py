"""Request and response bodies of the recording endpoints."""

from __future__ import annotations

import uuid
from datetime import datetime
from typing import Literal

from pydantic import AliasChoices, BaseModel, ConfigDict, Field, model_validator

from gaitlab.analyses.schemas import AnalysisOut
from gaitlab.importers.findings import clinician_findings


class SensorFound(BaseModel):
    name: str = Field(
        description="Sensor name in the file (location or device_<MAC>)", examples=["left_shank"]
    )
    proposed_location: str | None = Field(
        description="Leg or pelvis location proposed for it ('pelvis', 'sacrum' or 'lumbar': a pelvis-worn "
        "sensor, used for the pelvis' rotation; null: neither, or unknown — confirm a mapping)",
        examples=["left_shank"],
    )
    proposed_from: Literal["remembered", "file"] | None = Field(
        default=None,
        description="Why: 'remembered' (the clinic confirmed this device's location before), 'file' (the "
        "sensor is named by its location), null (nothing proposed)",
        examples=["remembered"],
    )
    remembered_location: str | None = Field(
        default=None,
        description="The clinic's remembered location of this device, also when it is not a leg location",
        examples=["left_shank"],
    )
    device_id: str | None = Field(description="MAC / serial when the format carries one", examples=[None])
    n_samples: int = Field(description="Samples on the common grid", examples=[60000])


class RecordingOut(BaseModel):
    model_config = ConfigDict(from_attributes=True)

    id: uuid.UUID = Field(description="Recording id", examples=["1f2e3d4c-5b6a-4978-8695-a4b3c2d1e0f9"])
    visit_id: uuid.UUID = Field(description="The visit it was uploaded to")
    sha256: str = Field(description="SHA-256 of the raw bytes", examples=["9f86d081884c7d65…"])
    size_bytes: int = Field(description="Size of the raw file", examples=[12345678])
    filename: str = Field(description="Name it was uploaded under", examples=["walk.csv"])
    format: str = Field(description="Detected format", examples=["canonical"])
    sample_rate_hz: float = Field(description="Common sample rate", examples=[100.0])
    duration_s: float = Field(description="Duration", examples=[600.0])
    sensors: list[SensorFound] = Field(description="Sensors found, with proposed locations")
    device_ids: dict[str, str] = Field(description="Location → device id")
    warnings: list[str] = Field(
        description="Import findings for the clinician (gaps, clipping, unmapped devices…): a sensor's saturated "
        "channels said once, the findings of sensors no analysis uses (feet) in one line "
        "(gaitlab.importers.findings); every finding as found is in `import_details`",
    )
    import_details: list[str] = Field(
        validation_alias=AliasChoices("import_details", "warnings"),
        description="Every import finding as the importer wrote it, one per sensor and channel (for IT and "
        "support)",
    )
    uploaded_by: uuid.UUID | None = Field(description="Who uploaded it")
    uploaded_at: datetime = Field(description="When")

    @model_validator(mode="after")
    def _condense(self) -> RecordingOut:
        self.warnings = clinician_findings(self.import_details)
        return self


class FiledWith(BaseModel):
    """Whose recording a duplicate upload found: the patient and visit the bytes were filed with first."""

    patient_id: uuid.UUID = Field(description="The patient the recording belongs to")
    patient_name: str = Field(description="Their name", examples=["Ada Example"])
    patient_mrn: str = Field(description="Their medical record number", examples=["MRN-000123"])
    visit_id: uuid.UUID = Field(description="The visit it is filed with")
    visit_at: datetime = Field(description="When that visit took place")
    condition: str | None = Field(description="That visit's condition", examples=["medication ON"])


class RecordingUploadOut(BaseModel):
    recording: RecordingOut
    duplicate: bool = Field(
        description="True when these bytes were already uploaded: the existing recording is returned",
        examples=[False],
    )
    other_patient: FiledWith | None = Field(
        default=None,
        description="Set when the duplicate is filed with another patient than the visit uploaded to: whose "
        "it is. Starting its analysis from this visit then needs `confirm_other_patient: true`",
    )
    analysis: AnalysisOut | None = Field(description="The analysis queued with the upload (analyze=true)")


class RecordingList(BaseModel):
    items: list[RecordingOut] = Field(description="Recordings of the visit, newest first")
