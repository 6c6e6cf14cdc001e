"""Response body of the JSON report (``/api/v1/patients/{id}/report``)."""

from __future__ import annotations

import uuid
from datetime import datetime
from typing import Any

from pydantic import BaseModel, Field

from gaitlab.patients.schemas import PatientOut
from gaitlab.trends.schemas import TrendsOut
from gaitlab.visits.schemas import VisitOut


class ReportRowOut(BaseModel):
    """One row of a report table: its cells already rounded and labelled as a clinician reads them."""

    analysis_id: uuid.UUID = Field(description="The analysis the row shows")
    cells: list[str] = Field(description="The cells, in the table's column order")
    unreliable: bool | None = Field(
        default=None,
        description="Visits table only: its means rest on fewer steps than the clinic's minimum (absent elsewhere)",
    )
    real_change: bool | None = Field(
        default=None,
        description="Changes table only: the change reaches the MCID and exceeds its margin (absent elsewhere)",
    )


class ReportTableOut(BaseModel):
    columns: list[str] = Field(description="Column headings")
    rows: list[ReportRowOut] = Field(description="Rows, oldest visit first")


class ReportTablesOut(BaseModel):
    """The tables of the report (``gaitlab.reports.tables``), the same rows the printable HTML renders."""

    visits: ReportTableOut = Field(description="One row per visit (its chosen analysis)")
    changes: ReportTableOut = Field(description="Changes between visits of the same condition and test")
    quality: ReportTableOut = Field(description="The sessions' data-quality notes")
    freezing: ReportTableOut = Field(description="Freezing of gait per visit analysed with the detector")
    freezing_notes: list[str] = Field(description="The freezing detector's limits, in words")
    shown: str = Field(description="Which analyses the trends show, in words")
    notes: list[str] = Field(description="How to read the margins and the changes")


class ReportOut(BaseModel):
    """The patient's longitudinal report."""

    generated_at: datetime = Field(description="When the report was built (UTC)")
    generator: str = Field(description="The software and its version", examples=["GaitLab 0.1.0"])
    patient: PatientOut
    visits: list[VisitOut] = Field(description="The patient's visits, oldest first")
    trends: TrendsOut = Field(description="The trends the tables and figures are drawn from")
    tables: ReportTablesOut
    figures: dict[str, dict[str, Any]] = Field(
        description="Plotly figure (data + layout) of each charted metric, by metric name"
    )
