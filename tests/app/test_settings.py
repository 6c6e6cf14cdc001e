"""Clinic settings: the sensor registry (MAC / serial → location), column templates, and their use in uploads."""

from __future__ import annotations

import io
import uuid
import zipfile
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pytest
from apihelpers import Member, add_user, make_visit, signed_in, upload
from fastapi import FastAPI
from fastapi.testclient import TestClient
from sqlalchemy.exc import IntegrityError
from sqlalchemy.orm import Session

from gaitcore.simulate import simulate, small_suite
from gaitlab.models import ColumnTemplate, Recording, SensorAssignment
from gaitlab.settings.service import normalise_device_id

LEFT_MAC, RIGHT_MAC = "EB942CED9472", "C81F3D2E1A07"
# The headers of a MetaBase export, verbatim (shared/data/README.md).
ACC_HEADER = "epoch (ms),time (-13:00),elapsed (s),x-axis (g),y-axis (g),z-axis (g)"
GYR_HEADER = "epoch (ms),time (-13:00),elapsed (s),x-axis (deg/s),y-axis (deg/s),z-axis (deg/s)"


def _metabase_zip(tmp_path: Path, session: str, started: str, epoch0_ms: int, seconds: float = 6.0) -> bytes:
    """A MetaBase export of two devices (accelerometer + gyroscope CSV each, 100 Hz), zipped as the browser does."""
    folder = tmp_path / f"session-{session}"
    folder.mkdir()
    fs, n = 100.0, int(seconds * 100)
    t = np.arange(n) / fs
    for k, mac in enumerate((LEFT_MAC, RIGHT_MAC)):
        phase = k * np.pi
        acc_g = np.column_stack(
            [0.2 * np.sin(2 * np.pi * t + phase), 0.98 + 0.1 * np.cos(2 * np.pi * t), 0.05 * np.sin(4 * t)]
        )
        gyr_dps = np.column_stack([5 * np.sin(3 * t), 8 * np.cos(2 * t), 120 * np.sin(2 * np.pi * t + phase)])
        for kind, header, values, offset_ms, rows in (
            ("Accelerometer", ACC_HEADER, acc_g, 0, n),
            ("Gyroscope", GYR_HEADER, gyr_dps, 7, n - 5),
        ):
            lines = [header]
            for i in range(rows):
                epoch = epoch0_ms + offset_ms + 10 * i
                x, y, z = values[i]
                lines.append(f"{epoch},2021-10-29T10:18:40.000,{i / fs:.3f},{x:.4f},{y:.4f},{z:.4f}")
            name = f"{session}_MetaWear_{started}_{mac}_{kind}_100.000Hz_1.5.1.csv"
            (folder / name).write_text("\n".join(lines) + "\n")
    buffer = io.BytesIO()
    with zipfile.ZipFile(buffer, "w", zipfile.ZIP_DEFLATED) as zf:
        for f in sorted(folder.iterdir()):
            zf.write(f, f"{folder.name}/{f.name}")
    return buffer.getvalue()


def _sensors(body: dict) -> dict[str, dict]:  # type: ignore[type-arg]
    return {s["name"]: s for s in body["recording"]["sensors"]}


# The user's mapping of the two devices to the shanks, and what the clinic then remembers (normalised ids).
SHANK_MAPPING = {f"device_{LEFT_MAC}": "left_shank", f"device_{RIGHT_MAC}": "right_shank"}
REMEMBERED_SHANKS = {"EB:94:2C:ED:94:72": "left_shank", "C8:1F:3D:2E:1A:07": "right_shank"}


def _uploaded_session(api: TestClient, tmp_path: Path) -> dict:  # type: ignore[type-arg]
    """Session 1 of the two devices uploaded to a new visit (not yet confirmed): the upload's response."""
    response = upload(
        api,
        make_visit(api).visit_id,
        _metabase_zip(tmp_path, "1", "2021-10-29T10.18.39.911", 1635517120000),
        name="s.zip",
    )
    assert response.status_code == 201, response.text
    body: dict = response.json()  # type: ignore[type-arg]
    return body


def _registry(api: TestClient) -> dict[str, str]:
    """The clinic's remembered device → location."""
    return {s["device_id"]: s["location"] for s in api.get("/api/v1/settings/sensors").json()["items"]}


# ---------------------------------------------------------------- device ids


@pytest.mark.parametrize(
    ("raw", "expected"),
    [
        ("eb:94:2c:ed:94:72", "EB:94:2C:ED:94:72"),
        ("EB942CED9472", "EB:94:2C:ED:94:72"),
        (" eb-94-2c-ed-94-72 ", "EB:94:2C:ED:94:72"),
        ("si-000123", "SI-000123"),
        ("1234", "1234"),
        ("", None),
        ("bad id!", None),
        ("x" * 65, None),
    ],
)
def test_device_ids_are_normalised(raw: str, expected: str | None) -> None:
    assert normalise_device_id(raw) == expected


# ---------------------------------------------------------------- sensors API


def test_sensor_assignments_put_get_list_delete(
    admin_api: TestClient, api: TestClient, other_admin_api: TestClient
) -> None:
    put = admin_api.put("/api/v1/settings/sensors/eb942ced9472", json={"location": "left_shank"})
    assert put.status_code == 200, put.text
    assert put.json()["device_id"] == "EB:94:2C:ED:94:72"
    assert put.json()["location"] == "left_shank"
    # any spelling finds the same device; PUT again updates it
    again = admin_api.put("/api/v1/settings/sensors/EB:94:2C:ED:94:72", json={"location": "right_shank"})
    assert again.json()["location"] == "right_shank"
    assert admin_api.put("/api/v1/settings/sensors/SI-000123", json={"location": "lumbar"}).status_code == 200
    items = api.get("/api/v1/settings/sensors").json()["items"]
    assert [(s["device_id"], s["location"]) for s in items] == [
        ("EB:94:2C:ED:94:72", "right_shank"),
        ("SI-000123", "lumbar"),
    ]
    assert api.get("/api/v1/settings/sensors/eb-94-2c-ed-94-72").json()["location"] == "right_shank"
    # another clinic sees none of it
    assert other_admin_api.get("/api/v1/settings/sensors").json()["items"] == []
    assert other_admin_api.delete("/api/v1/settings/sensors/EB942CED9472").status_code == 404
    assert admin_api.delete("/api/v1/settings/sensors/EB942CED9472").status_code == 204
    assert api.get("/api/v1/settings/sensors/EB942CED9472").status_code == 404
    assert admin_api.delete("/api/v1/settings/sensors/EB942CED9472").status_code == 404


def test_sensor_assignment_validation(admin_api: TestClient, client: TestClient) -> None:
    bad_location = admin_api.put("/api/v1/settings/sensors/EB942CED9472", json={"location": "Left Shank"})
    assert bad_location.status_code == 422
    assert "not a location" in bad_location.json()["detail"]
    bad_id = admin_api.put("/api/v1/settings/sensors/bad%20id!", json={"location": "left_shank"})
    assert bad_id.status_code == 422
    assert "not a device id" in bad_id.json()["detail"]
    assert client.get("/api/v1/settings/sensors").status_code == 401
    assert (
        client.put("/api/v1/settings/sensors/EB942CED9472", json={"location": "left_shank"}).status_code
        == 401
    )


def _rejected(db_session: Session, row: SensorAssignment | ColumnTemplate) -> bool:
    try:
        with db_session.begin_nested():
            db_session.add(row)
            db_session.flush()
    except IntegrityError:
        return True
    return False


def test_the_database_enforces_the_registry_rules(db_session: Session, member: Member) -> None:
    clinic_id = member.clinic_id
    assert _rejected(
        db_session, SensorAssignment(clinic_id=clinic_id, device_id="eb:94", location="left_shank")
    )
    assert _rejected(
        db_session, SensorAssignment(clinic_id=clinic_id, device_id="EB:94", location="Left Shank")
    )
    assert not _rejected(
        db_session, SensorAssignment(clinic_id=clinic_id, device_id="EB:94", location="lumbar")
    )
    assert _rejected(
        db_session, SensorAssignment(clinic_id=clinic_id, device_id="EB:94", location="left_shank")
    )
    assert _rejected(db_session, ColumnTemplate(clinic_id=clinic_id, name="  ", mapping={}))
    assert _rejected(db_session, ColumnTemplate(clinic_id=clinic_id, name="x", mapping=[]))  # type: ignore[arg-type]


# ---------------------------------------------------------------- MetaBase uploads remember the devices


def test_metabase_devices_are_mapped_once_and_proposed_next_time(
    api: TestClient, other_api: TestClient, tmp_path: Path
) -> None:
    visit = make_visit(api)
    first = upload(
        api,
        visit.visit_id,
        _metabase_zip(tmp_path, "1", "2021-10-29T10.18.39.911", 1635517120000),
        name="session-1.zip",
    )
    assert first.status_code == 201, first.text
    found = _sensors(first.json())
    assert set(found) == {f"device_{LEFT_MAC}", f"device_{RIGHT_MAC}"}
    assert {s["device_id"] for s in found.values()} == {"EB:94:2C:ED:94:72", "C8:1F:3D:2E:1A:07"}
    assert all(s["proposed_location"] is None and s["proposed_from"] is None for s in found.values())

    # the user maps MAC → location and confirms: the clinic remembers the devices
    rec_id = first.json()["recording"]["id"]
    confirmed = api.post(
        f"/api/v1/recordings/{rec_id}/analyses", json={"sensors": 2, "mapping": SHANK_MAPPING}
    )
    assert confirmed.status_code == 202, confirmed.text
    assert _registry(api) == REMEMBERED_SHANKS
    assert other_api.get("/api/v1/settings/sensors").json()["items"] == []

    # another session from the same devices: the locations are proposed without asking
    second_visit = make_visit(api, when="2026-04-01T10:00:00+00:00")
    second = upload(
        api,
        second_visit.visit_id,
        _metabase_zip(tmp_path, "5", "2021-10-29T10.28.04.966", 1635517684966),
        name="session-5.zip",
    )
    assert second.status_code == 201, second.text
    found = _sensors(second.json())
    assert {n: (s["proposed_location"], s["proposed_from"]) for n, s in found.items()} == {
        f"device_{LEFT_MAC}": ("left_shank", "remembered"),
        f"device_{RIGHT_MAC}": ("right_shank", "remembered"),
    }
    # no mapping needed: the proposals are the default
    queued = api.post(f"/api/v1/recordings/{second.json()['recording']['id']}/analyses", json={"sensors": 2})
    assert queued.status_code == 202, queued.text
    assert queued.json()["parameters"]["mapping"] == SHANK_MAPPING

    # the same devices in another clinic are not known there
    third = upload(
        other_api,
        make_visit(other_api).visit_id,
        _metabase_zip(tmp_path, "9", "2021-10-29T11.00.00.000", 1635519600000),
        name="session-9.zip",
    )
    assert all(s["proposed_location"] is None for s in _sensors(third.json()).values())


def test_a_corrected_mapping_updates_the_registry(
    api: TestClient, admin_api: TestClient, tmp_path: Path
) -> None:
    admin_api.put(f"/api/v1/settings/sensors/{LEFT_MAC}", json={"location": "right_shank"})
    admin_api.put(f"/api/v1/settings/sensors/{RIGHT_MAC}", json={"location": "right_shank"})
    body = _uploaded_session(api, tmp_path)
    proposals = [s["proposed_location"] for s in _sensors(body).values()]
    # two devices remembered at one location: only the first gets it proposed
    assert proposals == ["right_shank", None]
    confirmed = api.post(
        f"/api/v1/recordings/{body['recording']['id']}/analyses", json={"mapping": SHANK_MAPPING}
    )
    assert confirmed.status_code == 202, confirmed.text
    assert _registry(api) == REMEMBERED_SHANKS


def test_a_remembered_location_neither_leg_nor_pelvis_proposes_nothing(
    api: TestClient, admin_api: TestClient, tmp_path: Path
) -> None:
    admin_api.put(f"/api/v1/settings/sensors/{LEFT_MAC}", json={"location": "chest"})
    body = _uploaded_session(api, tmp_path)
    left = _sensors(body)[f"device_{LEFT_MAC}"]
    assert (left["proposed_location"], left["proposed_from"], left["remembered_location"]) == (
        None,
        "remembered",
        "chest",
    )


def test_a_remembered_pelvis_location_is_proposed(
    api: TestClient, admin_api: TestClient, tmp_path: Path
) -> None:
    """A device confirmed on the pelvis before (lumbar) gets it proposed: the analysis uses a pelvis sensor."""
    admin_api.put(f"/api/v1/settings/sensors/{LEFT_MAC}", json={"location": "lumbar"})
    body = _uploaded_session(api, tmp_path)
    left = _sensors(body)[f"device_{LEFT_MAC}"]
    assert (left["proposed_location"], left["proposed_from"]) == ("lumbar", "remembered")


# ---------------------------------------------------------------- column templates


LOCATIONS = {"left_shank": "LS", "right_shank": "RS", "left_thigh": "LT", "right_thigh": "RT"}


def _mapping() -> dict:  # type: ignore[type-arg]
    columns = [
        {"column": f"{short}_{q}{axis}", "location": loc, "quantity": quantity, "axis": axis, "unit": unit}
        for loc, short in LOCATIONS.items()
        for q, quantity, unit in (("a", "acc", "g"), ("g", "gyr", "dps"))
        for axis in ("x", "y", "z")
    ]
    return {"time_column": "t_ms", "time_unit": "ms", "delimiter": ";", "columns": columns}


@pytest.fixture(scope="module")
def wide_csv() -> bytes:
    """A simulated 4-sensor walk as a lab's own wide CSV (';', ms, g and deg/s, its own column names)."""
    rec = simulate(small_suite()[0], seed=11)
    header = ["t_ms", "note"] + [
        f"{short}_{q}{axis}" for short in LOCATIONS.values() for q in ("a", "g") for axis in ("x", "y", "z")
    ]
    blocks = [np.round(rec.time_s * 1000.0, 3)[:, None], np.zeros((rec.time_s.shape[0], 1))]
    for loc in LOCATIONS:
        s = rec.sensors[loc]
        blocks += [s.acc_mps2 / 9.80665, np.degrees(s.gyr_radps)]
    table = np.hstack(blocks)
    lines = [";".join(header)] + [";".join(f"{v:.6g}" for v in row) for row in table]
    return ("\n".join(lines) + "\n").encode()


def test_column_templates_crud_and_validation(
    admin_api: TestClient, api: TestClient, other_admin_api: TestClient
) -> None:
    created = admin_api.post(
        "/api/v1/settings/column-templates", json={"name": "Lab wide", "mapping": _mapping()}
    )
    assert created.status_code == 201, created.text
    template = created.json()
    assert template["name"] == "Lab wide"
    assert template["mapping"]["name"] == "Lab wide"
    assert template["mapping"]["time_unit"] == "ms"
    assert len(template["mapping"]["columns"]) == 24

    duplicate = admin_api.post(
        "/api/v1/settings/column-templates", json={"name": "Lab wide", "mapping": _mapping()}
    )
    assert duplicate.status_code == 409
    # another clinic may use the same name, and cannot see this one
    assert (
        other_admin_api.post(
            "/api/v1/settings/column-templates", json={"name": "Lab wide", "mapping": _mapping()}
        ).status_code
        == 201
    )
    assert other_admin_api.get(f"/api/v1/settings/column-templates/{template['id']}").status_code == 404

    incomplete = _mapping()
    incomplete["columns"] = [c for c in incomplete["columns"] if c["column"] != "LS_gz"]
    bad = admin_api.post("/api/v1/settings/column-templates", json={"name": "Broken", "mapping": incomplete})
    assert bad.status_code == 422
    assert bad.json()["detail"] == "body.mapping: mapping 'Broken': location left_shank lacks gyr_z"
    wrong_unit = _mapping()
    wrong_unit["columns"][0]["unit"] = "furlongs"
    detail = admin_api.post(
        "/api/v1/settings/column-templates", json={"name": "B", "mapping": wrong_unit}
    ).json()
    assert detail["detail"] == "body.mapping: column 'LS_ax': unit 'furlongs' not one of mps2, g for acc"
    missing = admin_api.post(
        "/api/v1/settings/column-templates", json={"name": "B", "mapping": {"columns": []}}
    )
    assert missing.status_code == 422
    assert "missing or malformed entry" in missing.json()["detail"]
    assert (
        admin_api.post(
            "/api/v1/settings/column-templates", json={"name": "   ", "mapping": _mapping()}
        ).status_code
        == 422
    )

    renamed = admin_api.put(
        f"/api/v1/settings/column-templates/{template['id']}", json={"name": "Lab v2", "mapping": _mapping()}
    )
    assert renamed.status_code == 200
    assert renamed.json()["mapping"]["name"] == "Lab v2"
    admin_api.post("/api/v1/settings/column-templates", json={"name": "Other", "mapping": _mapping()})
    clash = admin_api.put(
        f"/api/v1/settings/column-templates/{template['id']}", json={"name": "Other", "mapping": _mapping()}
    )
    assert clash.status_code == 409
    names = [t["name"] for t in api.get("/api/v1/settings/column-templates").json()["items"]]
    assert names == ["Lab v2", "Other"]
    assert other_admin_api.delete(f"/api/v1/settings/column-templates/{template['id']}").status_code == 404
    assert admin_api.delete(f"/api/v1/settings/column-templates/{template['id']}").status_code == 204
    assert api.get(f"/api/v1/settings/column-templates/{template['id']}").status_code == 404


def test_wide_csv_upload_with_a_saved_template_is_imported_and_analysed(
    api: TestClient,
    admin_api: TestClient,
    other_admin_api: TestClient,
    wide_csv: bytes,
    db_session: Session,
    run_jobs: Callable[[], int],
) -> None:
    visit = make_visit(api)
    # without a mapping the layout is not recognised
    assert upload(api, visit.visit_id, wide_csv, name="lab.csv").status_code == 422
    template = admin_api.post(
        "/api/v1/settings/column-templates", json={"name": "Lab wide", "mapping": _mapping()}
    ).json()
    response = upload(api, visit.visit_id, wide_csv, name="lab.csv", column_template_id=template["id"])
    assert response.status_code == 201, response.text
    body = response.json()
    assert body["recording"]["format"] == "wide_csv"
    assert body["recording"]["sample_rate_hz"] == 100.0
    assert {n: s["proposed_location"] for n, s in _sensors(body).items()} == {loc: loc for loc in LOCATIONS}
    row = db_session.get(Recording, uuid.UUID(body["recording"]["id"]))
    assert row is not None
    assert row.column_mapping is not None
    assert row.column_mapping["time_column"] == "t_ms"

    # editing or deleting the template later does not change how the recording is read
    admin_api.delete(f"/api/v1/settings/column-templates/{template['id']}")
    queued = api.post(f"/api/v1/recordings/{body['recording']['id']}/analyses", json={"sensors": 4})
    assert queued.status_code == 202, queued.text
    assert run_jobs() == 1
    done = api.get(f"/api/v1/analyses/{queued.json()['id']}").json()
    assert done["status"] == "done", done["error"]

    # an unknown template, or another clinic's, is a 404
    other = other_admin_api.post(
        "/api/v1/settings/column-templates", json={"name": "Theirs", "mapping": _mapping()}
    ).json()
    missing = upload(api, visit.visit_id, wide_csv + b"\n", name="lab.csv", column_template_id=other["id"])
    assert missing.status_code == 404
    assert "column template" in missing.json()["detail"]


# ---------------------------------------------------------------- who may change the settings

WRITES = [
    ("PUT", f"/api/v1/settings/sensors/{LEFT_MAC}", {"location": "left_shank"}),
    ("DELETE", f"/api/v1/settings/sensors/{LEFT_MAC}", None),
    ("POST", "/api/v1/settings/column-templates", "template"),
    ("PUT", "/api/v1/settings/column-templates/{template_id}", "template"),
    ("DELETE", "/api/v1/settings/column-templates/{template_id}", None),
]


@pytest.mark.parametrize("role", ["viewer", "clinician"])
def test_only_admins_change_the_settings_every_role_reads_them(
    role: str, app: FastAPI, admin_api: TestClient, db_session: Session, member: Member
) -> None:
    admin_api.put(f"/api/v1/settings/sensors/{LEFT_MAC}", json={"location": "right_shank"})
    template = admin_api.post(
        "/api/v1/settings/column-templates", json={"name": "Lab wide", "mapping": _mapping()}
    ).json()
    with signed_in(app, add_user(db_session, member.clinic_id, role)) as caller:
        # reading: the upload wizard needs the templates, the settings page shows both
        assert caller.get("/api/v1/settings/sensors").json()["items"][0]["location"] == "right_shank"
        assert caller.get(f"/api/v1/settings/sensors/{LEFT_MAC}").status_code == 200
        assert [t["name"] for t in caller.get("/api/v1/settings/column-templates").json()["items"]] == [
            "Lab wide"
        ]
        assert caller.get(f"/api/v1/settings/column-templates/{template['id']}").status_code == 200
        for method, route, body in WRITES:
            path = route.format(template_id=template["id"])
            json = {"name": "Mine", "mapping": _mapping()} if body == "template" else body
            response = caller.request(method, path, json=json)
            assert response.status_code == 403, f"{role} {method} {path}: {response.text}"
            assert response.json()["error"] == "forbidden"
    # nothing changed
    assert admin_api.get(f"/api/v1/settings/sensors/{LEFT_MAC}").json()["location"] == "right_shank"
    assert [t["name"] for t in admin_api.get("/api/v1/settings/column-templates").json()["items"]] == [
        "Lab wide"
    ]


def test_an_admin_makes_every_settings_write(admin_api: TestClient) -> None:
    template = admin_api.post(
        "/api/v1/settings/column-templates", json={"name": "Lab wide", "mapping": _mapping()}
    ).json()
    expected = {"PUT": 200, "POST": 201, "DELETE": 204}
    for method, route, body in WRITES:
        path = route.format(template_id=template["id"])
        json = {"name": f"Lab {method}", "mapping": _mapping()} if body == "template" else body
        response = admin_api.request(method, path, json=json)
        assert response.status_code == expected[method], f"{method} {path}: {response.text}"


def test_a_clinician_confirming_an_upload_still_teaches_the_registry(api: TestClient, tmp_path: Path) -> None:
    """Issue #3: the MAC → location mapping is remembered for the next upload (no admin needed)."""
    body = _uploaded_session(api, tmp_path)
    confirmed = api.post(
        f"/api/v1/recordings/{body['recording']['id']}/analyses", json={"mapping": SHANK_MAPPING}
    )
    assert confirmed.status_code == 202, confirmed.text
    assert _registry(api) == REMEMBERED_SHANKS
    # but the settings endpoints themselves stay closed to the clinician
    assert api.delete(f"/api/v1/settings/sensors/{LEFT_MAC}").status_code == 403
