"""FHIR R4 Bundles of a patient's gait results: pure builders over plain frozen dataclasses.

No database and no web framework here: the endpoints load their rows, fill :class:`FhirPatient`,
:class:`FhirRecording` and :class:`FhirVisitResult`, and call :func:`visit_bundle`, :func:`patient_bundle` or
:func:`transaction_bundle`. The output is a JSON-ready ``dict``.

Every ``fullUrl`` is a ``urn:uuid:`` whose UUID is a UUID-5 of our own ids (in a namespace derived from the
deployment's base URL), and no clock is read: the same inputs always give the same, byte-identical bundle.

What goes in (see ``docs/ehr.md``):

* ``Patient``: the clinic's MRN (identifier type ``MR``) and GaitLab's patient id.
* ``Device``: one per sensor (identifier: its MAC / serial) and one for the software (GaitLab + algorithm
  version).
* ``DocumentReference``: the raw recording (attachment url, size, content type). R4's ``Attachment.hash`` is
  the *base64 SHA-1* of the data; we only keep the SHA-256, so it is carried as an identifier
  (system ``…/sid/recording-sha256``, value: lowercase hex) and ``Attachment.hash`` is left out rather than
  filled with the wrong algorithm.
* ``Observation``: one panel per visit (``hasMember`` → one Observation per metric present, with UCUM units),
  each ``derivedFrom`` the DocumentReference.
* ``Provenance``: targets the visit's Observations; agent the software Device, entity the DocumentReference.
"""

from __future__ import annotations

import copy
import json
import re
import uuid
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from datetime import date, datetime
from typing import Any, Final, Literal
from urllib.parse import quote

from gaitcore.metrics import means_coverage
from gaitlab.analyses.result_schemas import no_common_clock, sides_swapped
from gaitlab.fhir.codes import (
    CONDITION_COMPONENT_CODE,
    DEFAULT_BASE_URL,
    LOINC,
    METRICS,
    METRICS_BY_KEY,
    OBSERVATION_CATEGORY,
    PANEL_CODE,
    PANEL_DISPLAY,
    PROVENANCE_PARTICIPANT_TYPE,
    TEST_COMPONENT_CODE,
    UCUM,
    V2_IDENTIFIER_TYPE,
    V3_DATA_OPERATION,
    MetricCode,
    Systems,
    export_value,
    flatten_session_metrics,
)

FHIR_JSON: Final = "application/fhir+json"
"""Media type of FHIR JSON (responses of the EHR endpoints, pushes)."""

Sex = Literal["female", "male", "other", "unknown"]
ProvenanceMode = Literal["put", "omit"]

_SEXES: Final = frozenset({"female", "male", "other", "unknown"})
_SHA256 = re.compile(r"^[0-9a-f]{64}$")
_URI = re.compile(r"^[A-Za-z][A-Za-z0-9+.-]*:\S+$")
_MAX_UNSIGNED_INT: Final = 2**31 - 1


def _aware(name: str, value: datetime) -> None:
    if value.tzinfo is None or value.utcoffset() is None:
        raise ValueError(f"{name} must be a timezone-aware datetime, got {value!r}")


@dataclass(frozen=True)
class FhirPatient:
    """The patient as the export sees it. ``mrn_system`` is the clinic's MRN namespace (a URI)."""

    id: str
    mrn: str
    mrn_system: str
    family: str
    given: str
    birth_date: date | None
    sex: Sex

    def __post_init__(self) -> None:
        if not self.mrn.strip():
            raise ValueError("mrn must not be empty")
        if not _URI.match(self.mrn_system):
            raise ValueError(
                f"mrn_system must be a URI (e.g. urn:oid:… or https://…), got {self.mrn_system!r}"
            )
        if self.sex not in _SEXES:
            raise ValueError(f"sex must be one of {sorted(_SEXES)}, got {self.sex!r}")


@dataclass(frozen=True)
class FhirRecording:
    """A stored raw recording. ``download_url`` may be relative (``/api/v1/recordings/{id}/raw``);
    ``sensors`` are its locations and ``device_ids`` maps a location to the sensor's MAC / serial."""

    id: str
    sha256_hex: str
    format: str
    content_type: str
    size_bytes: int
    uploaded_at: datetime
    download_url: str
    sensors: Sequence[str]
    device_ids: Mapping[str, str] = field(default_factory=dict)

    def __post_init__(self) -> None:
        sha = self.sha256_hex.lower()
        if not _SHA256.match(sha):
            raise ValueError(f"sha256_hex must be 64 hex digits, got {self.sha256_hex!r}")
        object.__setattr__(self, "sha256_hex", sha)
        object.__setattr__(self, "sensors", tuple(self.sensors))
        object.__setattr__(self, "device_ids", dict(self.device_ids))
        if self.size_bytes < 0:
            raise ValueError("size_bytes must be >= 0")
        _aware("uploaded_at", self.uploaded_at)


@dataclass(frozen=True)
class FhirVisitResult:
    """The analysed result of one visit. ``metrics`` uses the flat keys of :data:`gaitlab.fhir.codes.METRICS`
    (``None`` / NaN: not measured, left out); ``analysed_at`` (optional) is when the analysis ran — it dates
    the Provenance and ``Observation.issued`` (without it the recording's upload time is used)."""

    visit_id: str
    patient_id: str
    performed_at: datetime
    condition: str | None
    test: str
    analysis_id: str
    algorithm_version: str
    method: str
    sensors: int
    metrics: Mapping[str, float | None]
    analysed_at: datetime | None = None
    notes: Sequence[str] = ()
    """What the values rest on, in words (:func:`session_quality_notes`): the panel's ``note``."""

    def __post_init__(self) -> None:
        object.__setattr__(self, "notes", tuple(self.notes))
        _aware("performed_at", self.performed_at)
        if self.analysed_at is not None:
            _aware("analysed_at", self.analysed_at)
        unknown = sorted(set(self.metrics) - set(METRICS_BY_KEY))
        if unknown:
            raise ValueError(f"unknown metric keys {unknown}; known: {sorted(METRICS_BY_KEY)}")
        object.__setattr__(self, "metrics", dict(self.metrics))


Visit = tuple[FhirRecording, FhirVisitResult]

SWAP_HIDDEN_METRICS: Final = (
    "step_length_left_mean_m",
    "step_length_right_mean_m",
    "step_length_asymmetry_pct",
)
"""Metrics left out of the export when the left and right step lengths swap inside the recording."""

NO_CLOCK_HIDDEN_METRICS: Final = (
    *SWAP_HIDDEN_METRICS,
    "step_time_asymmetry_pct",
    "double_support_mean_pct",
)
"""Metrics left out of the export when the shank sensors have no common clock: each foot's share of its stride
and both feet's events on one time line are unknown. Today's analyses leave them out already; one stored
before the clock change (docs/metrics.md) still carries them, from single steps spanning the two clocks."""


def exported_metrics(metrics: Mapping[str, Any]) -> dict[str, float | None]:
    """The flat metric values a stored result exports (:func:`flatten_session_metrics`), the sided ones None
    after a left/right swap (:data:`SWAP_HIDDEN_METRICS`) or without a common clock
    (:data:`NO_CLOCK_HIDDEN_METRICS`)."""
    flat = flatten_session_metrics(metrics)
    hidden: tuple[str, ...] = ()
    if no_common_clock(metrics):
        hidden = NO_CLOCK_HIDDEN_METRICS
    elif sides_swapped(metrics):
        hidden = SWAP_HIDDEN_METRICS
    for key in hidden:
        flat[key] = None
    return flat


def session_quality_notes(
    metrics: Mapping[str, Any], warnings: Sequence[str], min_steps: int, flag_labels: Mapping[str, str]
) -> tuple[str, ...]:
    """The session result's caveats for the panel's ``note``: how many steps the means rest on and why the
    others were left out, whether that is below the clinic's minimum, a left/right swap, and the session's
    data-quality warnings (assumed sample rate, identical columns, clipping, a duplicated-looking sensor …).

    ``metrics``: ``SessionMetrics.as_dict()`` with ``side_consistency``; ``flag_labels``: flag → words.
    """
    notes: list[str] = []
    used, found = metrics.get("n_steps_included"), metrics.get("n_steps")
    if isinstance(used, int) and isinstance(found, int):
        excluded = set(metrics.get("excluded_flags") or [])
        by_flag = {f: n for f, n in (metrics.get("n_steps_by_flag") or {}).items() if f in excluded and n}
        reasons = ", ".join(
            f"{n} {flag_labels.get(f, f)}" for f, n in sorted(by_flag.items(), key=lambda fn: (-fn[1], fn[0]))
        )
        notes.append(
            f"{used} of {found} steps used in the means" + (f"; left out: {reasons}" if reasons else "")
        )
        if used < min_steps:
            notes.append(f"unreliable: fewer than {min_steps} steps in the means (the clinic's minimum)")
        coverage = means_coverage(used, found, min_steps)
        if coverage.partial:
            notes.append(
                f"partial: the means rest on {round(100 * coverage.share)} % of the steps (fewer than half); "
                "they describe "
                "the steps left in, not the whole session"
            )
    if sides_swapped(metrics):
        notes.append(
            "left and right exchange their step lengths inside the recording: the left/right values and the "
            "asymmetry are not exported"
        )
    if no_common_clock(metrics):
        notes.append(
            "no common clock: the shank sensors kept separate clocks, so there is no left/right split (no "
            "left/right step length, asymmetry or double support)"
        )
    if metrics.get("freezing"):
        notes.append(
            "freezing of gait: detected from the shank sensors by a model not yet validated on patients it was "
            "not trained on (docs/metrics.md); review against video or the clinical test before acting on it"
        )
    notes.extend(f"data quality: {w}" for w in warnings)
    return tuple(notes)


# -- helpers ------------------------------------------------------------------------------------------------


def _dt(value: datetime) -> str:
    return value.isoformat()


def _token_escape(value: str) -> str:
    # FHIR search escaping of token parts (\ , $ |), then percent-encoding for the query string.
    for ch in ("\\", ",", "$", "|"):
        value = value.replace(ch, "\\" + ch)
    return quote(value, safe=":/@-._~")


def identifier_query(system: str, value: str) -> str:
    """The ``ifNoneExist`` query ``identifier=system|value`` (escaped for a FHIR token search)."""
    return f"identifier={_token_escape(system)}|{_token_escape(value)}"


def _concept(system: str, code: str, display: str | None = None, text: str | None = None) -> dict[str, Any]:
    coding: dict[str, Any] = {"system": system, "code": code}
    if display is not None:
        coding["display"] = display
    out: dict[str, Any] = {"coding": [coding]}
    if text is not None:
        out["text"] = text
    return out


def _ref(full_url: str, display: str | None = None) -> dict[str, Any]:
    out: dict[str, Any] = {"reference": full_url}
    if display is not None:
        out["display"] = display
    return out


@dataclass
class _Entry:
    full_url: str
    resource: dict[str, Any]
    if_none_exist: str | None  # conditional-create key; None: PUT by id


class _Builder:
    """Accumulates entries by fullUrl (first one wins, so shared Devices appear once)."""

    def __init__(self, base_url: str) -> None:
        self.sys = Systems.for_base(base_url)
        self.ns = uuid.uuid5(uuid.NAMESPACE_URL, self.sys.fhir)
        self.entries: dict[str, _Entry] = {}

    def uuid(self, *parts: str) -> str:
        return str(uuid.uuid5(self.ns, "|".join(parts)))

    def add(self, rtype: str, key: Iterable[str], body: dict[str, Any], if_none_exist: str | None) -> str:
        rid = self.uuid(rtype, *key)
        full_url = f"urn:uuid:{rid}"
        if full_url not in self.entries:
            resource = {"resourceType": rtype, "id": rid, **body}
            self.entries[full_url] = _Entry(full_url, resource, if_none_exist)
        return full_url

    # -- resources ------------------------------------------------------------------------------------------

    def patient(self, p: FhirPatient) -> str:
        mrn = {
            "use": "usual",
            "type": _concept(V2_IDENTIFIER_TYPE, "MR", "Medical record number"),
            "system": p.mrn_system,
            "value": p.mrn,
        }
        body: dict[str, Any] = {
            "identifier": [mrn, {"use": "secondary", "system": self.sys.patient_id, "value": p.id}],
            "name": [{"use": "official", "family": p.family, "given": [p.given]}],
            "gender": p.sex,
        }
        if p.birth_date is not None:
            body["birthDate"] = p.birth_date.isoformat()
        return self.add("Patient", [p.id], body, identifier_query(p.mrn_system, p.mrn))

    def sensor_devices(self, rec: FhirRecording) -> list[str]:
        urls = []
        for loc in rec.sensors:
            hw = rec.device_ids.get(loc)
            if hw:
                system, value = self.sys.sensor_id, hw
            else:  # no MAC / serial in the file: identify the sensor by its recording and placement
                system, value = self.sys.recording_sensor, f"{rec.id}:{loc}"
            body = {
                "identifier": [{"system": system, "value": value}],
                "deviceName": [{"name": f"IMU sensor ({loc})", "type": "user-friendly-name"}],
                "type": {"text": "Inertial measurement unit (IMU) sensor"},
                "property": [
                    {
                        "type": _concept(self.sys.device_property, "placement", "Sensor placement"),
                        "valueCode": [_concept(self.sys.sensor_location, loc, text=loc)],
                    }
                ],
            }
            urls.append(self.add("Device", ["sensor", system, value], body, identifier_query(system, value)))
        return urls

    def software_device(self, result: FhirVisitResult) -> str:
        value = f"gaitlab-{result.algorithm_version}"
        body = {
            "identifier": [{"system": self.sys.software, "value": value}],
            "manufacturer": "GaitLab",
            "deviceName": [{"name": "GaitLab gait analysis", "type": "model-name"}],
            "type": {"text": "Gait analysis software"},
            "version": [{"value": result.algorithm_version}],
        }
        return self.add(
            "Device", ["software", result.algorithm_version], body, identifier_query(self.sys.software, value)
        )

    def document_reference(self, patient_url: str, rec: FhirRecording, sensor_urls: list[str]) -> str:
        url = rec.download_url
        if url.startswith("/"):
            url = self.sys.base_url + url
        attachment: dict[str, Any] = {
            "contentType": rec.content_type,
            "url": url,
            "title": f"IMU gait recording ({rec.format})",
        }
        if rec.size_bytes <= _MAX_UNSIGNED_INT:  # R4 size is an unsignedInt
            attachment["size"] = rec.size_bytes
        body: dict[str, Any] = {
            "identifier": [
                {"system": self.sys.recording_sha256, "value": rec.sha256_hex},
                {"system": self.sys.recording_id, "value": rec.id},
            ],
            "status": "current",
            "type": {"text": "IMU gait recording"},
            "subject": _ref(patient_url),
            "date": _dt(rec.uploaded_at),
            "content": [
                {
                    "attachment": attachment,
                    "format": {"system": self.sys.recording_format, "code": rec.format},
                }
            ],
        }
        if sensor_urls:
            body["author"] = [_ref(u) for u in sensor_urls]
        return self.add(
            "DocumentReference",
            [rec.sha256_hex],
            body,
            identifier_query(self.sys.recording_sha256, rec.sha256_hex),
        )

    def _observation_common(
        self, result: FhirVisitResult, rec: FhirRecording, patient_url: str, doc_url: str, software_url: str
    ) -> dict[str, Any]:
        return {
            "status": "final",
            "category": [_concept(OBSERVATION_CATEGORY, "exam", "Exam")],
            "subject": _ref(patient_url),
            "effectiveDateTime": _dt(result.performed_at),
            "issued": _dt(result.analysed_at or rec.uploaded_at),
            "method": _concept(
                self.sys.analysis_method,
                result.method,
                text=f"GaitLab {result.algorithm_version}, method {result.method}, {result.sensors} IMUs",
            ),
            "device": _ref(software_url),
            "derivedFrom": [_ref(doc_url)],
        }

    def _obs_identifier(self, result: FhirVisitResult, suffix: str) -> tuple[dict[str, Any], str]:
        value = f"{result.analysis_id}:{suffix}"
        return (
            {"system": self.sys.observation_id, "value": value},
            identifier_query(self.sys.observation_id, value),
        )

    def member(
        self, result: FhirVisitResult, m: MetricCode, value: int | float, common: dict[str, Any]
    ) -> str:
        ident, cond = self._obs_identifier(result, m.key)
        ours = {"system": self.sys.gait_metrics, "code": m.code, "display": m.display}
        coding = (
            [ours]
            if m.loinc is None
            else [{"system": LOINC, "code": m.loinc[0], "display": m.loinc[1]}, ours]
        )
        body = {
            "identifier": [ident],
            **common,
            "code": {"coding": coding, "text": m.display},
            "valueQuantity": {"value": value, "unit": m.unit, "system": UCUM, "code": m.ucum},
        }
        # reorder: FHIR does not care about key order, but keep identifier/status/category/code first for humans
        order = ["identifier", "status", "category", "code"]
        body = {k: body[k] for k in order} | {k: v for k, v in body.items() if k not in order}
        return self.add("Observation", [result.analysis_id, m.key], body, cond)

    def observations(
        self, result: FhirVisitResult, rec: FhirRecording, patient_url: str, doc_url: str, software_url: str
    ) -> list[str]:
        common = self._observation_common(result, rec, patient_url, doc_url, software_url)
        members = []
        for m in METRICS:
            v = export_value(m, result.metrics.get(m.key))
            if v is not None:
                members.append(self.member(result, m, v, common))
        ident, cond = self._obs_identifier(result, "panel")
        components = [
            {
                "code": _concept(self.sys.gait_metrics, TEST_COMPONENT_CODE, "Walking test"),
                "valueString": result.test,
            }
        ]
        if result.condition:
            components.append(
                {
                    "code": _concept(self.sys.gait_metrics, CONDITION_COMPONENT_CODE, "Test condition"),
                    "valueString": result.condition,
                }
            )
        body: dict[str, Any] = {
            "identifier": [ident],
            "status": common["status"],
            "category": common["category"],
            "code": _concept(self.sys.gait_metrics, PANEL_CODE, PANEL_DISPLAY, text=PANEL_DISPLAY),
            **{k: v for k, v in common.items() if k not in ("status", "category")},
        }
        if members:
            body["hasMember"] = [_ref(u) for u in members]
        body["component"] = components
        if result.notes:
            body["note"] = [{"text": n} for n in result.notes]
        # The panel goes before its members in the bundle: rebuild the insertion order.
        panel_url = self.add("Observation", [result.analysis_id, "panel"], body, cond)
        panel_entry = self.entries.pop(panel_url)
        member_entries = [self.entries.pop(u) for u in members]
        for e in [panel_entry, *member_entries]:
            self.entries[e.full_url] = e
        return [panel_url, *members]

    def provenance(
        self,
        result: FhirVisitResult,
        rec: FhirRecording,
        obs_urls: list[str],
        doc_url: str,
        software_url: str,
    ) -> str:
        body = {
            "target": [_ref(u) for u in obs_urls],
            "recorded": _dt(result.analysed_at or rec.uploaded_at),
            "activity": _concept(V3_DATA_OPERATION, "CREATE", "create"),
            "agent": [
                {
                    "type": _concept(PROVENANCE_PARTICIPANT_TYPE, "performer", "Performer"),
                    "who": _ref(software_url, f"GaitLab {result.algorithm_version}"),
                }
            ],
            "entity": [{"role": "source", "what": _ref(doc_url)}],
        }
        return self.add("Provenance", [result.analysis_id], body, None)

    def visit(self, patient_url: str, rec: FhirRecording, result: FhirVisitResult) -> None:
        sensors = self.sensor_devices(rec)
        software = self.software_device(result)
        doc = self.document_reference(patient_url, rec, sensors)
        obs = self.observations(result, rec, patient_url, doc, software)
        self.provenance(result, rec, obs, doc, software)


def _check_visits(patient: FhirPatient, visits: Sequence[Visit]) -> list[Visit]:
    for _, result in visits:
        if result.patient_id != patient.id:
            raise ValueError(
                f"visit {result.visit_id} belongs to patient {result.patient_id}, not {patient.id}"
            )
    return sorted(visits, key=lambda v: (v[1].performed_at, v[1].visit_id, v[1].analysis_id))


def _build(patient: FhirPatient, visits: Sequence[Visit], base_url: str) -> _Builder:
    b = _Builder(base_url)
    patient_url = b.patient(patient)
    for rec, result in _check_visits(patient, visits):
        b.visit(patient_url, rec, result)
    return b


def _collection(b: _Builder, key: Sequence[str]) -> dict[str, Any]:
    bundle = {
        "resourceType": "Bundle",
        "id": b.uuid("Bundle", *key),
        "type": "collection",
        "entry": [{"fullUrl": e.full_url, "resource": e.resource} for e in b.entries.values()],
    }
    return copy.deepcopy(bundle)  # resources share sub-dicts while being built; hand out independent ones


# -- public API ---------------------------------------------------------------------------------------------


def visit_bundle(
    patient: FhirPatient,
    recording: FhirRecording,
    result: FhirVisitResult,
    *,
    base_url: str = DEFAULT_BASE_URL,
) -> dict[str, Any]:
    """The ``collection`` Bundle of one visit (Patient, Devices, DocumentReference, Observations, Provenance).

    ``base_url`` is the deployment's public base URL (``https://host``): it roots our code and identifier
    systems and makes the recording's download URL absolute.
    """
    b = _build(patient, [(recording, result)], base_url)
    return _collection(b, ["visit", result.visit_id, result.analysis_id])


def patient_bundle(
    patient: FhirPatient, visits: Sequence[Visit], *, base_url: str = DEFAULT_BASE_URL
) -> dict[str, Any]:
    """The ``collection`` Bundle of all of a patient's visits (shared Devices appear once; visits by date)."""
    b = _build(patient, visits, base_url)
    return _collection(b, ["patient", patient.id])


def transaction_bundle(
    patient: FhirPatient,
    visits: Sequence[Visit],
    *,
    base_url: str = DEFAULT_BASE_URL,
    provenance: ProvenanceMode = "put",
) -> dict[str, Any]:
    """A ``transaction`` Bundle that pushes ``visits`` to an EHR's FHIR server, idempotently.

    Every resource but Provenance is a conditional create (``POST`` with ``ifNoneExist`` on a business
    identifier): Patient by MRN, Device by MAC / serial (software: by version), DocumentReference by SHA-256,
    Observation by ``…/sid/observation-id|{analysis_id}:{metric}``. A resubmission therefore matches the
    resources already there and creates nothing. References between entries are their ``urn:uuid:`` fullUrls,
    which the server rewrites to the ids it assigned (or matched).

    Provenance has no identifier in R4 (and ``Provenance?target=…`` is no reliable match key), so with
    ``provenance="put"`` it is an update-as-create at a deterministic id, ``PUT Provenance/{uuid}``: the
    second push rewrites the same resource instead of adding one. That needs a server that accepts
    client-assigned ids; for one that does not, ``provenance="omit"`` leaves it out.
    """
    b = _build(patient, visits, base_url)
    entries = []
    for e in b.entries.values():
        rtype = e.resource["resourceType"]
        if rtype == "Provenance":
            if provenance == "omit":
                continue
            entries.append(
                {
                    "fullUrl": e.full_url,
                    "resource": e.resource,
                    "request": {"method": "PUT", "url": f"Provenance/{e.resource['id']}"},
                }
            )
            continue
        if e.if_none_exist is None:  # pragma: no cover - every non-Provenance resource has a key
            raise AssertionError(f"{rtype} entry without a conditional-create key")
        resource = {k: v for k, v in e.resource.items() if k != "id"}  # the server assigns ids on create
        entries.append(
            {
                "fullUrl": e.full_url,
                "resource": resource,
                "request": {"method": "POST", "url": rtype, "ifNoneExist": e.if_none_exist},
            }
        )
    key = sorted(r.analysis_id for _, r in visits)
    bundle = {
        "resourceType": "Bundle",
        "id": b.uuid("Bundle", "transaction", patient.id, *key),
        "type": "transaction",
        "entry": entries,
    }
    return copy.deepcopy(bundle)


def dumps(bundle: Mapping[str, Any]) -> bytes:
    """Compact UTF-8 FHIR JSON of ``bundle`` (deterministic: same dict, same bytes)."""
    return json.dumps(bundle, ensure_ascii=False, separators=(",", ":"), allow_nan=False).encode()


# -- OpenAPI examples ---------------------------------------------------------------------------------------

EXAMPLE_PATIENT: Final = FhirPatient(
    id="0b5b8f0e-6a8e-4c59-9a43-2f6f4d9f5a01",
    mrn="123456",
    mrn_system="urn:oid:1.2.3.4.5.6.7",
    family="Example",
    given="Pat",
    birth_date=date(1950, 4, 1),
    sex="female",
)
EXAMPLE_RECORDING: Final = FhirRecording(
    id="5a3c2f9e-1d77-4a3b-8d51-0f3e4c2b1a02",
    sha256_hex="9f86d081884c7d659a2feaa0c55ad015a3bf4f1b2b0b822cd15d6c15b0f00a08",
    format="apdm_h5",
    content_type="application/x-hdf5",
    size_bytes=18_432_112,
    uploaded_at=datetime.fromisoformat("2025-03-04T10:42:00+01:00"),
    download_url="/api/v1/recordings/5a3c2f9e-1d77-4a3b-8d51-0f3e4c2b1a02/raw",
    sensors=["left_shank", "right_shank"],
    device_ids={"left_shank": "XI-010284", "right_shank": "XI-010291"},
)
EXAMPLE_RESULT: Final = FhirVisitResult(
    visit_id="c1e9d7a4-33b0-4f5e-9b6a-7d2c8e1f0a03",
    patient_id=EXAMPLE_PATIENT.id,
    performed_at=datetime.fromisoformat("2025-03-04T10:15:00+01:00"),
    condition="medication ON",
    test="10 m walk",
    analysis_id="e4f1a2b3-5c6d-4e7f-8a9b-0c1d2e3f4a04",
    algorithm_version="1.4.0",
    method="best",
    sensors=2,
    metrics={
        "n_steps": 42,
        "step_length_mean_m": 0.612,
        "step_length_left_mean_m": 0.633,
        "step_length_right_mean_m": 0.591,
        "stride_length_mean_m": 1.224,
        "cadence_spm": 104.2,
        "gait_speed_mps": 1.063,
        "step_length_asymmetry_pct": 6.9,
    },
    analysed_at=datetime.fromisoformat("2025-03-04T10:43:10+01:00"),
)


def example_visit_bundle(*, base_url: str = DEFAULT_BASE_URL) -> dict[str, Any]:
    """The visit Bundle of the example patient (for the OpenAPI examples and the docs)."""
    return visit_bundle(EXAMPLE_PATIENT, EXAMPLE_RECORDING, EXAMPLE_RESULT, base_url=base_url)


def openapi_fhir_response(description: str, example: Mapping[str, Any]) -> dict[str, Any]:
    """One OpenAPI ``responses`` entry for a FHIR JSON body with ``example``, for FastAPI's
    ``responses={200: openapi_fhir_response(...)}`` (plain dicts: no web framework imported here)."""
    return {
        "description": description,
        "content": {
            FHIR_JSON: {
                "schema": {
                    "type": "object",
                    "description": "A FHIR R4 Bundle (https://hl7.org/fhir/R4/bundle.html)",
                },
                "example": dict(example),
            }
        },
    }
