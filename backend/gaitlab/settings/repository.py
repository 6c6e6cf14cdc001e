"""Queries of the clinic settings (always scoped by clinic)."""

from __future__ import annotations

import uuid
from collections.abc import Iterable, Mapping

from sqlalchemy import func, select
from sqlalchemy.dialects.postgresql import insert
from sqlalchemy.orm import Session

from gaitlab.models import Clinic, ColumnTemplate, SensorAssignment


def sensors(session: Session, clinic_id: uuid.UUID) -> list[SensorAssignment]:
    return list(
        session.scalars(
            select(SensorAssignment)
            .where(SensorAssignment.clinic_id == clinic_id)
            .order_by(SensorAssignment.device_id)
        ).all()
    )


def sensor(session: Session, clinic_id: uuid.UUID, device_id: str) -> SensorAssignment | None:
    return session.scalars(
        select(SensorAssignment)
        .where(SensorAssignment.clinic_id == clinic_id, SensorAssignment.device_id == device_id)
        .execution_options(populate_existing=True)
    ).first()


def locations_of(session: Session, clinic_id: uuid.UUID, device_ids: Iterable[str]) -> dict[str, str]:
    """Device id → remembered location, for those of ``device_ids`` the clinic has."""
    wanted = sorted(set(device_ids))
    if not wanted:
        return {}
    rows = session.execute(
        select(SensorAssignment.device_id, SensorAssignment.location).where(
            SensorAssignment.clinic_id == clinic_id, SensorAssignment.device_id.in_(wanted)
        )
    ).all()
    return {d: loc for d, loc in rows}


def upsert_sensors(
    session: Session, clinic_id: uuid.UUID, user_id: uuid.UUID | None, locations: Mapping[str, str]
) -> None:
    """Insert or update ``device id → location`` in one statement (concurrent uploads cannot collide)."""
    if not locations:
        return
    stmt = insert(SensorAssignment).values(
        [
            {
                "id": uuid.uuid4(),
                "clinic_id": clinic_id,
                "device_id": d,
                "location": loc,
                "updated_by": user_id,
            }
            for d, loc in sorted(locations.items())
        ]
    )
    stmt = stmt.on_conflict_do_update(
        index_elements=[SensorAssignment.clinic_id, SensorAssignment.device_id],
        set_={
            "location": stmt.excluded.location,
            "updated_by": stmt.excluded.updated_by,
            "updated_at": func.now(),
        },
    )
    session.execute(stmt)


def delete(session: Session, row: SensorAssignment | ColumnTemplate) -> None:
    session.delete(row)
    session.flush()


def templates(session: Session, clinic_id: uuid.UUID) -> list[ColumnTemplate]:
    return list(
        session.scalars(
            select(ColumnTemplate)
            .where(ColumnTemplate.clinic_id == clinic_id)
            .order_by(ColumnTemplate.name, ColumnTemplate.id)
        ).all()
    )


def template(session: Session, clinic_id: uuid.UUID, template_id: uuid.UUID) -> ColumnTemplate | None:
    return session.scalars(
        select(ColumnTemplate).where(ColumnTemplate.id == template_id, ColumnTemplate.clinic_id == clinic_id)
    ).first()


def template_by_name(session: Session, clinic_id: uuid.UUID, name: str) -> ColumnTemplate | None:
    return session.scalars(
        select(ColumnTemplate).where(ColumnTemplate.clinic_id == clinic_id, ColumnTemplate.name == name)
    ).first()


def add(session: Session, row: ColumnTemplate) -> ColumnTemplate:
    session.add(row)
    session.flush()
    session.refresh(row)
    return row


def save(session: Session, row: ColumnTemplate) -> ColumnTemplate:
    session.flush()
    session.refresh(row)
    return row


def clinic(session: Session, clinic_id: uuid.UUID) -> Clinic | None:
    return session.get(Clinic, clinic_id)
