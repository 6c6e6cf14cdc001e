"""Clinic settings logic: the sensor registry and column-mapping templates (scoped by clinic, never commits).

Device ids are normalised so that every spelling of a device finds the same row: a MAC (12 hex digits, with
or without ``:``/``-``/``.``, any case) becomes ``EB:94:2C:ED:94:72``; any other id (an APDM serial) is
trimmed and upper-cased.
"""

from __future__ import annotations

import re
import uuid
from collections.abc import Iterable, Mapping
from typing import Any

from sqlalchemy.orm import Session

from gaitlab.auth.service import CurrentUser
from gaitlab.errors import ApiError
from gaitlab.importers import ColumnMapping, RecordingImportError
from gaitlab.models import ColumnTemplate, SensorAssignment
from gaitlab.models.sensor_assignment import DEVICE_ID_PATTERN, LOCATION_PATTERN
from gaitlab.settings import repository
from gaitlab.settings.schemas import ColumnTemplateIn, TrendSettings

_MAC = re.compile(r"^[0-9A-F]{12}$")
_MAC_SEPARATORS = re.compile(r"[:\-.]")
_DEVICE_ID = re.compile(DEVICE_ID_PATTERN)
_LOCATION = re.compile(LOCATION_PATTERN)
MAX_DEVICE_ID = 64
MAX_LOCATION = 40


def normalise_device_id(raw: str) -> str | None:
    """The registry's spelling of a device id, or None when it cannot be one (empty, odd characters)."""
    text = raw.strip().upper()
    bare = _MAC_SEPARATORS.sub("", text)
    if _MAC.match(bare):
        return ":".join(bare[i : i + 2] for i in range(0, 12, 2))
    if not text or len(text) > MAX_DEVICE_ID or not _DEVICE_ID.match(text):
        return None
    return text


def _device_id(raw: str) -> str:
    device_id = normalise_device_id(raw)
    if device_id is None:
        raise ApiError(
            422,
            "validation_error",
            f"path.device_id: {raw!r} is not a device id; expected a MAC (EB:94:2C:ED:94:72) or a serial "
            f"of letters, digits and . _ : - (at most {MAX_DEVICE_ID} characters)",
        )
    return device_id


def check_location(location: str, where: str = "body.location") -> str:
    if len(location) > MAX_LOCATION or not _LOCATION.match(location):
        raise ApiError(
            422,
            "validation_error",
            f"{where}: {location!r} is not a location; expected lower-case letters and underscores "
            "(left_shank, right_thigh, lumbar …)",
        )
    return location


# ---------------------------------------------------------------- sensors


def list_sensors(session: Session, user: CurrentUser) -> list[SensorAssignment]:
    return repository.sensors(session, user.clinic_id)


def get_sensor(session: Session, user: CurrentUser, raw_device_id: str) -> SensorAssignment:
    device_id = _device_id(raw_device_id)
    row = repository.sensor(session, user.clinic_id, device_id)
    if row is None:
        raise ApiError(404, "not_found", f"device {device_id} has no remembered location")
    return row


def put_sensor(session: Session, user: CurrentUser, raw_device_id: str, location: str) -> SensorAssignment:
    device_id = _device_id(raw_device_id)
    repository.upsert_sensors(session, user.clinic_id, user.id, {device_id: check_location(location)})
    return get_sensor(session, user, device_id)


def delete_sensor(session: Session, user: CurrentUser, raw_device_id: str) -> None:
    repository.delete(session, get_sensor(session, user, raw_device_id))


def remembered_locations(session: Session, clinic_id: uuid.UUID, device_ids: Iterable[str]) -> dict[str, str]:
    """Raw device id (as the recording spells it) → the clinic's remembered location, where there is one."""
    normalised = {raw: normalise_device_id(raw) for raw in device_ids}
    found = repository.locations_of(session, clinic_id, [d for d in normalised.values() if d is not None])
    return {raw: found[d] for raw, d in normalised.items() if d is not None and d in found}


def remember_locations(session: Session, user: CurrentUser, locations: Mapping[str, str]) -> None:
    """Remember ``raw device id → location`` for the clinic (ids that cannot be normalised are skipped)."""
    clean: dict[str, str] = {}
    for raw, location in locations.items():
        device_id = normalise_device_id(raw)
        if device_id is not None and len(location) <= MAX_LOCATION and _LOCATION.match(location):
            clean[device_id] = location
    known = repository.locations_of(session, user.clinic_id, clean)
    changed = {d: loc for d, loc in clean.items() if known.get(d) != loc}
    repository.upsert_sensors(session, user.clinic_id, user.id, changed)


# ---------------------------------------------------------------- column templates


def validate_mapping(name: str, mapping: Mapping[str, Any]) -> ColumnMapping:
    """The mapping as a :class:`ColumnMapping` named ``name``; 422 with the mapping's own message if invalid."""
    try:
        parsed = ColumnMapping.from_dict({**mapping, "name": name})
    except RecordingImportError as exc:
        raise ApiError(422, "validation_error", f"body.mapping: {exc}") from None
    if not parsed.columns:
        raise ApiError(
            422,
            "validation_error",
            "body.mapping: no columns; map at least one sensor (acc x, y, z and gyr x, y, z columns)",
        )
    for location in parsed.locations:
        check_location(location, "body.mapping.columns.location")
    return parsed


def list_templates(session: Session, user: CurrentUser) -> list[ColumnTemplate]:
    return repository.templates(session, user.clinic_id)


def get_template(session: Session, user: CurrentUser, template_id: uuid.UUID) -> ColumnTemplate:
    row = repository.template(session, user.clinic_id, template_id)
    if row is None:
        raise ApiError(404, "not_found", f"column template {template_id} does not exist")
    return row


def template_mapping(session: Session, user: CurrentUser, template_id: uuid.UUID) -> ColumnMapping:
    """The saved mapping of a template of the clinic (404 when it has none of that id)."""
    row = get_template(session, user, template_id)
    try:
        return ColumnMapping.from_dict({**row.mapping, "name": row.name})
    except RecordingImportError as exc:  # saved before a rule changed: say so rather than fail obscurely
        raise ApiError(422, "validation_error", f"column template {row.name!r}: {exc}") from None


def _check_name_free(session: Session, user: CurrentUser, name: str, own_id: uuid.UUID | None) -> None:
    other = repository.template_by_name(session, user.clinic_id, name)
    if other is not None and other.id != own_id:
        raise ApiError(409, "conflict", f"a column template named {name!r} already exists ({other.id})")


def _name(body: ColumnTemplateIn) -> str:
    name = body.name.strip()
    if not name:
        raise ApiError(422, "validation_error", "body.name: must not be blank")
    return name


def create_template(session: Session, user: CurrentUser, body: ColumnTemplateIn) -> ColumnTemplate:
    name = _name(body)
    mapping = validate_mapping(name, body.mapping)
    _check_name_free(session, user, name, None)
    return repository.add(
        session,
        ColumnTemplate(clinic_id=user.clinic_id, name=name, mapping=mapping.to_dict(), created_by=user.id),
    )


def update_template(
    session: Session, user: CurrentUser, template_id: uuid.UUID, body: ColumnTemplateIn
) -> ColumnTemplate:
    row = get_template(session, user, template_id)
    name = _name(body)
    mapping = validate_mapping(name, body.mapping)
    _check_name_free(session, user, name, row.id)
    row.name = name
    row.mapping = mapping.to_dict()
    return repository.save(session, row)


def delete_template(session: Session, user: CurrentUser, template_id: uuid.UUID) -> None:
    repository.delete(session, get_template(session, user, template_id))


# ---------------------------------------------------------------- trends and reports


def trend_settings(session: Session, clinic_id: uuid.UUID) -> TrendSettings:
    """The clinic's chosen configuration and method, and its minimum of steps behind a reliable mean."""
    clinic = repository.clinic(session, clinic_id)
    if clinic is None:
        return TrendSettings()
    return TrendSettings.model_validate(clinic)


def put_trend_settings(session: Session, user: CurrentUser, body: TrendSettings) -> TrendSettings:
    from gaitcore.estimators.base import available_methods

    if body.trend_method not in available_methods():
        raise ApiError(
            422,
            "validation_error",
            f"body.trend_method: unknown method {body.trend_method!r}; expected one of {list(available_methods())}",
        )
    clinic = repository.clinic(session, user.clinic_id)
    if clinic is None:
        raise ApiError(404, "not_found", "your clinic does not exist")
    clinic.trend_sensors = body.trend_sensors
    clinic.trend_method = body.trend_method
    clinic.min_steps_for_mean = body.min_steps_for_mean
    session.flush()
    return TrendSettings.model_validate(clinic)
