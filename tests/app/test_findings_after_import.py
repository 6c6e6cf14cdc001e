"""Import findings after the import (newuser2 items 8, 9, 17): the upload wizard asks for the action, the
session page's result, the trends/report and the FHIR notes say what was kept or left out, in the same wording
(``gaitlab.importers.findings.clinician_findings``); the no-clock finding in plain words.

The file: the synthetic Physilog export of ``test_no_clock_steps`` plus a third file whose name says no
location (``LH.csv``, the left thigh's signals), left unmapped."""

from __future__ import annotations

import io
import zipfile
from collections.abc import Callable

from apihelpers import make_visit, upload
from fastapi.testclient import TestClient
from test_pelvis_upload import _physilog_csv

from gaitcore.simulate import simulate, small_suite


def _zip() -> bytes:
    rec = simulate(small_suite()[0], seed=11)
    buf = io.BytesIO()
    with zipfile.ZipFile(buf, "w", compression=zipfile.ZIP_DEFLATED) as z:
        for loc, code in {"left_shank": "LS", "right_shank": "RS", "left_thigh": "LH"}.items():
            s = rec.sensors[loc]
            z.writestr(
                f"IMU/{code}.csv", _physilog_csv(rec.time_s, s.acc_mps2, s.gyr_radps, rec.sample_rate_hz)
            )
    return buf.getvalue()


def test_the_session_and_the_trends_say_facts_where_the_wizard_asks(
    api: TestClient, run_jobs: Callable[[], int]
) -> None:
    visit = make_visit(api)
    uploaded = upload(api, visit.visit_id, _zip(), name="walk_physilog.zip")
    assert uploaded.status_code == 201, uploaded.text
    recording = uploaded.json()["recording"]
    wizard = [w for w in recording["warnings"] if w.startswith("LH.csv")]
    assert len(wizard) == 1
    assert wizard[0].endswith("choose its location")  # the wizard can act on it
    started = api.post(
        f"/api/v1/recordings/{recording['id']}/analyses", json={"method": "best", "sensors": 2}
    )
    assert started.status_code == 202, started.text
    assert run_jobs() == 1
    result = api.get(f"/api/v1/analyses/{started.json()['id']}/result").json()
    trends = api.get(f"/api/v1/patients/{visit.patient_id}/trends").json()
    (reported,) = [a for a in trends["analyses"] if a["analysis_id"] == started.json()["id"]]
    for shown in (result["warnings"], reported["warnings"]):
        assert not any("choose its location" in w for w in shown)
        unnamed = [w for w in shown if w.startswith("LH.csv")]
        assert unnamed == [
            "LH.csv: the file name did not say where the sensor was worn; it was imported as physilog_lh and "
            "analysed only if a location was chosen for it at the upload"
        ]
        clock = [w for w in shown if "without a common clock" in w]
        assert len(clock) == 1
        assert "ms after" not in clock[0]
        assert "-" not in clock[0].split("(")[1].split(")")[0]  # no negative double support
    # the FHIR notes (the EHR's copy) say the same fact
    fhir = api.get(f"/api/v1/visits/{visit.visit_id}/fhir")
    assert fhir.status_code == 200, fhir.text
    assert "choose its location" not in fhir.text
    assert "analysed only if a location was chosen for it at the upload" in fhir.text
