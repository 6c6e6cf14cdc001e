"""Numbers a clinic can act on (issue 23 items 5-8, 11): what each visit's means rest on, like with like,
a change judged against the MCID *and* the measurement uncertainty, the clinic's chosen configuration, a
left/right swap — in the trends, both reports and the FHIR export."""

from __future__ import annotations

import re
import uuid
from datetime import UTC, datetime, timedelta
from pathlib import Path
from typing import Any

import pytest
from apihelpers import make_visit
from fastapi.testclient import TestClient
from sqlalchemy import Engine, event, insert
from sqlalchemy.orm import Session

from gaitlab.models import Analysis, Recording, Visit
from gaitlab.trends.service import REAL_ERROR_PCT, SIM_ERROR_PCT

Z = 1.96  # two-sided 95 % quantile of the normal distribution
# Reference figures, measured 2026-12-24 at 5e12b66 (docs/metrics.md, "Trends and reports"), written out here
# so that a wrong constant in gaitlab.trends.service fails:
REAL_4 = 0.084  # best, 4 sensors, real walking: Vicon S03 100 Hz seed 1, left mean step -8.4 % (3 pairs);
# bench/real.py --methods best paper complementary gyro --json -> bench/known_error.py
REAL_3 = 0.114  # best, 3 sensors: Vicon 50 Hz seed 4, right mean step -11.4 % (4 pairs), same commands
SIM_4 = 0.010  # best, 4 sensors, simulator: step-length MAE 1.0 % on the standard suite (bench/accuracy.py)
PAPER_SIM_4, PAPER_REAL_4 = 0.549, 0.784  # paper, 4 sensors: simulator MAE 54.9 %; real walking, Vicon 50 Hz
# seed 5, mean step -78.4 % (5 pairs); same commands


def to_measured(e: float) -> float:
    """A bias e relative to the reference as a fraction of the measured value: a value short by e is
    v/(1 - e) in truth, v·e/(1 - e) above it (docs/metrics.md, "Uncertainty")."""
    return e / (1 - e)


K_4 = to_measured(REAL_4)  # 0.0917

TURN = "turning"
SPLIT = ("step_length_left_m", "step_length_right_m", "step_length_asymmetry_pct", "double_support_pct")
# what needs the left/right step split (docs/metrics.md, "Sensors without a common clock")


def _metrics(step_m: float, sd_m: float, n_used: int, n_found: int, **extra: Any) -> dict[str, Any]:
    """A metrics document shaped like ``SessionMetrics.as_dict()`` (+ side_consistency)."""
    one = {"mean": step_m, "sd": sd_m, "cv_pct": 100 * sd_m / step_m, "n": n_used // 2}
    return {
        "n_steps": n_found,
        "n_steps_included": n_used,
        "n_steps_by_flag": {TURN: n_found - n_used - 1, "bout_start": 1, "backward": 2},
        "excluded_flags": ["bout_start", "irregular", TURN],
        "step_length_m": {"both": {**one, "n": n_used}, "left": one, "right": one},
        "gait_speed_mps": 1.0,
        "cadence_spm": 118.571,
        "step_length_asymmetry_pct": 14.6,
        "side_consistency": {"swapped": False},
        **extra,
    }


def _seed(
    db_session: Session,
    clinic_id: str,
    patient_id: str,
    visits: list[dict[str, Any]],
) -> list[str]:
    """One visit a month per entry: ``condition``, ``step`` (m), ``sd``, ``used``/``found`` steps,
    ``analyses`` [(sensors, method)] (default one 4-sensor default analysis), ``warnings``, ``swapped``,
    ``version`` (algorithm_version) and ``body`` (the body size in the analysis' parameters)."""
    start = datetime(2021, 1, 4, 10, tzinfo=UTC)
    ids: list[str] = []
    for i, v in enumerate(visits):
        vid, rid = uuid.uuid4(), uuid.uuid4()
        db_session.execute(
            insert(Visit).values(
                id=vid,
                clinic_id=clinic_id,
                patient_id=patient_id,
                visit_at=start + timedelta(days=30 * i),
                condition=v.get("condition", "medication OFF"),
                test="straight_walk",
            )
        )
        blobs = Recording.metadata.tables["raw_blob"]
        db_session.execute(insert(blobs).values(sha256=rid.hex * 2, size_bytes=1, data=b"x"))
        db_session.execute(
            insert(Recording).values(
                id=rid,
                clinic_id=clinic_id,
                visit_id=vid,
                sha256=rid.hex * 2,
                size_bytes=1,
                filename="walk.csv",
                format="canonical",
                sample_rate_hz=100.0,
                duration_s=60.0,
                sensors=[],
                device_ids={},
                warnings=[],
            )
        )
        for sensors, method in v.get("analyses", [(4, "best")]):
            step = v["step"] if method == "best" else 0.28
            swapped = v.get("swapped", False)
            metrics = _metrics(step, v.get("sd", 0.04), v.get("used", 60), v.get("found", 80))
            metrics["side_consistency"] = {"swapped": swapped}
            metrics["step_length_m"]["left"]["mean"] = step - 0.05
            metrics["step_length_m"]["right"]["mean"] = step + 0.05
            aid = uuid.uuid4()
            ids.append(str(aid))
            db_session.execute(
                insert(Analysis).values(
                    id=aid,
                    clinic_id=clinic_id,
                    recording_id=rid,
                    sensors=sensors,
                    thigh="left" if sensors == 3 else None,
                    method=method,
                    algorithm_version=v.get("version", "test"),
                    parameters={"body": v["body"]} if "body" in v else {},
                    status="done",
                    metrics=metrics,
                    warnings=v.get("warnings", []),
                    summary={
                        "step_length_m": step,
                        "step_length_left_m": None if swapped else step - 0.05,
                        "step_length_right_m": None if swapped else step + 0.05,
                        "step_length_asymmetry_pct": None if swapped else 100 * -0.1 / step,
                        "gait_speed_mps": v.get("speed", 1.0),
                        "cadence_spm": 118.571,
                        "double_support_pct": 22.4,
                    },
                    finished_at=start + timedelta(days=30 * i, hours=1),
                )
            )
    db_session.flush()
    return ids


def _patient(api: TestClient, mrn: str) -> tuple[str, str]:
    visit = make_visit(api, mrn=mrn)  # a visit without analysis: never in the trends
    return api.get("/api/v1/auth/me").json()["clinic_id"], visit.patient_id


def _step(trends: dict[str, Any]) -> dict[str, Any]:
    return next(m for m in trends["metrics"] if m["metric"] == "step_length_m")


def test_steps_used_reasons_and_warnings_reach_the_trends_and_an_unreliable_visit_is_set_apart(
    api: TestClient, db_session: Session
) -> None:
    clinic_id, patient_id = _patient(api, "Q-1")
    ids = _seed(
        db_session,
        clinic_id,
        patient_id,
        [
            {"step": 0.60, "used": 35, "found": 116, "warnings": ["sample rate assumed: 100 Hz"]},
            {"step": 0.40, "used": 6, "found": 90},  # below the default minimum of 10 steps
            {"step": 0.66, "used": 40, "found": 50},
        ],
    )
    trends = api.get(f"/api/v1/patients/{patient_id}/trends").json()
    assert trends["shown"]["min_steps_for_mean"] == 10
    first = next(a for a in trends["analyses"] if a["analysis_id"] == ids[0])
    assert (first["n_steps_used"], first["n_steps_found"]) == (35, 116)
    # Only the flags that kept steps out, most frequent first (backward is informational).
    assert [(e["flag"], e["count"]) for e in first["exclusions"]] == [(TURN, 80), ("bout_start", 1)]
    assert first["warnings"] == ["sample rate assumed: 100 Hz"]
    assert first["reliable"] is True
    # 35 of 116 steps: fewer than half of the session, said; 40 of 50 is not partial
    assert (first["partial"], first["share_used"]) == (True, pytest.approx(35 / 116))
    third = next(a for a in trends["analyses"] if a["analysis_id"] == ids[2])
    assert third["partial"] is False
    points = _step(trends)["series"][0]["points"]
    assert [p["reliable"] for p in points] == [True, False, True]
    assert points[1]["change"] is None  # an unreliable mean is not compared …
    assert points[2]["compared_with"] == points[0]["visit_id"]  # … nor used as the baseline
    assert points[2]["change"] == pytest.approx(0.06, abs=1e-4)  # m, to 0.1 mm
    # The clinician's table says it in words.
    report = api.get(f"/api/v1/patients/{patient_id}/report").json()
    rows = report["tables"]["visits"]["rows"]
    assert rows[0]["cells"][3] == "35 of 116 (80 turning, 1 first step of a walk)"
    assert [r["unreliable"] for r in rows] == [False, True, False]
    assert "unreliable: fewer than 10 steps" in rows[1]["cells"][-1]
    assert rows[0]["cells"][-1] == (
        "partial: the means rest on 30 % of the steps (fewer than half); 1 data-quality note (below)"
    )
    assert rows[2]["cells"][-1] == ""
    assert [r["cells"] for r in report["tables"]["quality"]["rows"]] == [
        ["2021-01-04", "sample rate assumed: 100 Hz"]
    ]
    html = api.get(f"/api/v1/patients/{patient_id}/report.html").text
    assert "35 of 116 (80 turning, 1 first step of a walk)" in html
    assert '<tr class="unreliable">' in html


def test_conditions_are_compared_like_with_like(api: TestClient, db_session: Session) -> None:
    """OFF, ON, OFF, ON: the ON visits' longer steps are not a change from the OFF visit before them."""
    clinic_id, patient_id = _patient(api, "Q-2")
    _seed(
        db_session,
        clinic_id,
        patient_id,
        [
            {"condition": "medication OFF", "step": 0.50},
            {"condition": "medication ON", "step": 0.60},
            {"condition": "Medication OFF ", "step": 0.51},
            {"condition": "medication ON", "step": 0.61},
        ],
    )
    step = _step(api.get(f"/api/v1/patients/{patient_id}/trends").json())
    assert [s["label"] for s in step["series"]] == [
        "medication OFF · straight walk",
        "medication ON · straight walk",
    ]
    for series in step["series"]:
        assert len(series["points"]) == 2
        assert series["points"][1]["change"] == pytest.approx(0.01, abs=1e-4)
        assert series["points"][1]["mcid_level"] is None
        assert series["points"][1]["real_change"] is False


def test_a_real_change_exceeds_both_the_mcid_and_the_measurement_uncertainty(
    api: TestClient, db_session: Session
) -> None:
    clinic_id, patient_id = _patient(api, "Q-3")
    # +5 cm twice: with 60 steps at SD 4 cm (margin ≈ 2 cm), then with 12 steps at SD 20 cm (margin ≈ 16 cm).
    _seed(
        db_session,
        clinic_id,
        patient_id,
        [
            {"step": 0.55, "speed": 1.00},
            {"step": 0.60, "speed": 1.10},
            {"step": 0.65, "sd": 0.20, "used": 12, "speed": 1.20},
        ],
    )
    trends = api.get(f"/api/v1/patients/{patient_id}/trends").json()
    first, clear, noisy = _step(trends)["series"][0]["points"]
    se_60, se_12 = 0.04 / 60**0.5, 0.20 / 12**0.5  # the seeded visits' SD/√n, m
    # The value's uncertainty (± prints 1.96 × it): SE over the steps ⊕ the real-walking error of the value,
    # a worst case taken as a 95 % bound, relative to the reference: ± = √((1.96·SE)² + (e/(1-e)·v)²)
    # = 0.0559 m, so that it reaches the true value of a 0.60 m step 8.4 % short, 0.655 m.
    assert Z * clear["uncertainty"] == pytest.approx(((Z * se_60) ** 2 + (K_4 * 0.60) ** 2) ** 0.5, abs=1e-5)
    assert Z * clear["uncertainty"] == pytest.approx(0.0559, abs=1e-4)
    assert 0.60 + Z * clear["uncertainty"] >= 0.60 / (1 - REAL_4)
    # The change's margin: the two SEs ⊕ the simulator error of each value (the real-walking bias is assumed
    # to repeat between visits and cancel).
    assert clear["change_margin"] == pytest.approx(
        Z * (2 * se_60**2 + (SIM_4 * 0.55) ** 2 + (SIM_4 * 0.60) ** 2) ** 0.5, abs=1e-5
    )
    assert noisy["change_margin"] == pytest.approx(
        Z * (se_60**2 + se_12**2 + (SIM_4 * 0.60) ** 2 + (SIM_4 * 0.65) ** 2) ** 0.5, abs=1e-5
    )
    assert (clear["mcid_level"], clear["real_change"]) == ("meaningful", True)
    assert noisy["change_margin"] > 0.1
    assert (noisy["mcid_level"], noisy["real_change"]) == ("meaningful", False)
    speed = next(m for m in trends["metrics"] if m["metric"] == "gait_speed_mps")["series"][0]["points"]
    # gait speed: the step length's relative SE times the speed ⊕ the real-walking error of the speed
    assert Z * speed[1]["uncertainty"] == pytest.approx(
        ((Z * se_60 / 0.60 * 1.10) ** 2 + (K_4 * 1.10) ** 2) ** 0.5, abs=1e-5
    )
    assert speed[2]["real_change"] is False
    changes = api.get(f"/api/v1/patients/{patient_id}/report").json()["tables"]["changes"]["rows"]
    verdicts = [r["cells"][-1] for r in changes if r["cells"][0] == "Step length"]
    assert verdicts == ["a real change", "may be measurement noise: within the margin of the change"]
    assert changes[0]["cells"][4].startswith("+0.05 ± 0.02")
    assert first["change_margin"] is None


def test_a_values_plus_minus_carries_the_real_walking_error_and_a_change_is_judged_without_it(
    api: TestClient, db_session: Session
) -> None:
    """A 4-sensor visit of 400 steps (SE 0.2 cm): its ± is at least the configuration's real-walking error of the
    value (8.4 % of the reference, 9.2 % of the value, a 95 % bound) — not the simulator's best case — while a +4 cm change to the next such
    visit, analysed alike, is still judged on the two SEs and the simulator error, and is real though inside
    the two values' ±."""
    assert all(REAL_ERROR_PCT[k] >= SIM_ERROR_PCT[k] for k in SIM_ERROR_PCT)  # the simulator is the best case
    clinic_id, patient_id = _patient(api, "Q-8")
    _seed(
        db_session,
        clinic_id,
        patient_id,
        [{"step": 0.60, "used": 400, "found": 420}, {"step": 0.64, "used": 400, "found": 420}],
    )
    first, second = _step(api.get(f"/api/v1/patients/{patient_id}/trends").json())["series"][0]["points"]
    se = 0.04 / 400**0.5
    for p, v in ((first, 0.60), (second, 0.64)):
        assert Z * p["uncertainty"] >= v / (1 - REAL_4) - v  # ± reaches a true value 8.4 % above …
        assert Z * p["uncertainty"] == pytest.approx(((Z * se) ** 2 + (K_4 * v) ** 2) ** 0.5, abs=1e-5)
        assert Z * p["uncertainty"] > 3 * Z * (se**2 + (SIM_4 * v) ** 2) ** 0.5  # … far above the simulator's
    margin = Z * (2 * se**2 + (SIM_4 * 0.60) ** 2 + (SIM_4 * 0.64) ** 2) ** 0.5
    assert second["change_margin"] == pytest.approx(margin, abs=1e-5)
    assert second["change"] == pytest.approx(0.04, abs=1e-4)
    assert second["change"] < Z * second["uncertainty"]  # inside the value's own ±, yet …
    assert (second["mcid_level"], second["real_change"]) == ("meaningful", True)  # … a real change
    report = api.get(f"/api/v1/patients/{patient_id}/report").json()
    cells = report["tables"]["visits"]["rows"][0]["cells"]
    assert f"0.60 ± {Z * first['uncertainty']:.2f}" in cells
    assert any(
        "real-walking error is assumed to repeat between visits" in n for n in report["tables"]["notes"]
    )


def test_trends_show_the_clinics_chosen_configuration_and_method(
    api: TestClient, admin_api: TestClient, db_session: Session
) -> None:
    clinic_id, patient_id = _patient(api, "Q-4")
    _seed(
        db_session,
        clinic_id,
        patient_id,
        [
            {"step": 0.68, "analyses": [(4, "best"), (4, "paper"), (2, "best")]},
            {"step": 0.70, "analyses": [(2, "best")]},  # only 2 sensors this time
        ],
    )
    trends = api.get(f"/api/v1/patients/{patient_id}/trends").json()
    step = _step(trends)
    # Default: the most sensors of each visit with the default method — the paper run and the 2-sensor
    # comparison of the first visit stay on its comparison panel; the 4- and 2-sensor visits are not compared.
    assert [(s["config"]["sensors"], s["config"]["method"]) for s in step["series"]] == [
        (4, "best"),
        (2, "best"),
    ]
    assert [len(s["points"]) for s in step["series"]] == [1, 1]
    assert step["series"][0]["label"].endswith("4 sensors (shanks and thighs), default method")
    assert len(trends["analyses"]) == 2
    assert api.put("/api/v1/settings/trends", json={"trend_method": "paper"}).status_code == 403
    bad = admin_api.put("/api/v1/settings/trends", json={"trend_method": "magic"})
    assert bad.status_code == 422
    assert "magic" in bad.json()["detail"] if "detail" in bad.json() else "magic" in bad.text
    assert admin_api.put("/api/v1/settings/trends", json={"trend_sensors": 7}).status_code == 422
    paper = admin_api.put("/api/v1/settings/trends", json={"trend_method": "paper"})
    assert paper.json() == {"trend_sensors": None, "trend_method": "paper", "min_steps_for_mean": 10}
    assert api.get("/api/v1/settings/trends").json()["trend_method"] == "paper"
    step = _step(api.get(f"/api/v1/patients/{patient_id}/trends").json())
    assert [[p["value"] for p in s["points"]] for s in step["series"]] == [[0.28]]


def test_a_left_right_swap_is_said_instead_of_an_asymmetry(api: TestClient, db_session: Session) -> None:
    clinic_id, patient_id = _patient(api, "Q-5")
    swap = "left and right step lengths swap at 69 s (…)"
    _seed(db_session, clinic_id, patient_id, [{"step": 0.68, "swapped": True, "warnings": [swap]}])
    trends = api.get(f"/api/v1/patients/{patient_id}/trends").json()
    assert trends["analyses"][0]["sides_swapped"] is True
    asym = next(m for m in trends["metrics"] if m["metric"] == "step_length_asymmetry_pct")
    assert asym["series"][0]["points"][0]["value"] is None
    cells = api.get(f"/api/v1/patients/{patient_id}/report").json()["tables"]["visits"]["rows"][0]["cells"]
    assert (cells[5], cells[6]) == ("swapped", "–")
    assert "left and right swap inside the recording" in cells[-1]
    bundle = api.get(f"/api/v1/patients/{patient_id}/fhir").json()
    observations = [e["resource"] for e in bundle["entry"] if e["resource"]["resourceType"] == "Observation"]
    codes = {c["code"] for o in observations for c in o["code"]["coding"]}
    assert "step-length" in codes
    assert not codes & {"step-length-left", "step-length-right", "step-length-asymmetry"}
    panel = next(o for o in observations if "hasMember" in o)
    notes = [n["text"] for n in panel["note"]]
    assert notes[0] == "60 of 80 steps used in the means; left out: 19 turning, 1 first step of a walk"
    assert any("exchange their step lengths" in n for n in notes)
    assert f"data quality: {swap}" in notes


def test_the_report_is_rounded_and_labelled_for_a_clinician(api: TestClient, db_session: Session) -> None:
    clinic_id, patient_id = _patient(api, "Q-6")
    _seed(db_session, clinic_id, patient_id, [{"step": 0.6834}, {"step": 0.7311}])
    report = api.get(f"/api/v1/patients/{patient_id}/report").json()
    cols = report["tables"]["visits"]["columns"]
    row = dict(zip(cols, report["tables"]["visits"]["rows"][0]["cells"], strict=True))
    assert row["Cadence (steps/min)"] == "119"
    # ± √((1.96·SD/√n)² + (real-walking error × value)²) = √(0.0101² + 0.0574²) = 0.058, to the cm
    assert row["Step length (m)"] == "0.68 ± 0.06"
    assert row["Left / right (m)"] == "0.63 / 0.73"
    assert row["Asymmetry (%)"] == "-14.6"
    assert row["Test"] == "straight walk"
    assert row["Double support (%)"] == "22"
    html = api.get(f"/api/v1/patients/{patient_id}/report.html").text
    for text in ("0.63 / 0.73", ">119<", "straight walk", "Results per visit", "a real change"):
        assert text in html
    assert "straight_walk" not in html
    assert "4 sensors · best" not in html


def test_a_condition_in_the_report_charts_is_shown_not_read_as_markup(
    api: TestClient, db_session: Session
) -> None:
    clinic_id, patient_id = _patient(api, "Q-7")
    _seed(
        db_session, clinic_id, patient_id, [{"condition": '<a href="https://x.example">OFF</a>', "step": 0.6}]
    )
    figure = api.get(f"/api/v1/patients/{patient_id}/report").json()["figures"]["step_length_m"]
    trace = figure["data"][0]
    # escaped as Plotly decodes it for display (&lt; &gt; &amp;; it has no &quot;, so quotes stay quotes)
    assert trace["name"] == '&lt;a href="https://x.example"&gt;OFF&lt;/a&gt; · straight walk'
    assert "<a href" not in trace["hovertext"][0]


def test_warnings_repeated_for_several_sensors_are_said_once() -> None:
    from gaitlab.trends.labels import summarise_warnings

    got = summarise_warnings(
        [
            "left_shank: no standing period; mounting angle assumed 0",
            "walk.txt: sample rate ASSUMED to be 58 Hz",
            "right_shank: no standing period; mounting angle assumed 0",
            "right_shank: channel RS_acc_x saturates at ±19.61 m/s² on 9.5 % of the samples (flagged as clipped)",
            "left_shank: channel LS_acc_z saturates at ±19.61 m/s² on 10.7 % of the samples (flagged as clipped)",
            "left_shank: timestamp jitter 12 % of the sample interval",
        ]
    )
    assert got == [
        "no standing period; mounting angle assumed 0 (left shank, right shank)",
        "walk.txt: sample rate ASSUMED to be 58 Hz",
        "2 channel(s) saturate at ±19.61 m/s² on up to 10.7 % of the samples (flagged as clipped): RS_acc_x, LS_acc_z",
        "timestamp jitter 12 % of the sample interval (left shank)",
    ]


def test_the_sensors_saturated_as_clinicians_read_it_are_one_line_in_a_report() -> None:
    """The report reads the clinician's wording (one line per sensor and instrument): several sensors whose
    accelerometer clipped are one line naming them, with the largest share; a gyroscope is a line of its own."""
    from gaitlab.importers.findings import clinician_findings
    from gaitlab.trends.labels import summarise_warnings

    got = summarise_warnings(
        clinician_findings(
            [
                "right_shank: channel RS_acc_x saturates at ±19.61 m/s² on 9.5 % of the samples (flagged as clipped)",
                "right_shank: channel RS_acc_y saturates at ±19.61 m/s² on 2.0 % of the samples (flagged as clipped)",
                "left_shank: channel LS_acc_z saturates at ±19.61 m/s² on 10.7 % of the samples (flagged as clipped)",
                "left_shank: channel LS_gyr_z saturates at ±34.9 rad/s on 0.3 % of the samples (flagged as clipped)",
            ],
            after_import=True,
        )
    )
    assert len(got) == 2, got
    accelerometers = next(line for line in got if "accelerometer" in line)
    assert accelerometers.startswith(
        "2 sensors: the accelerometer reached its limit (±19.61 m/s²) on up to 10.7 %"
    )
    assert accelerometers.endswith("(right shank 2 axes, left shank 1 axis)")
    assert any(line.startswith("left shank: the gyroscope reached its limit") for line in got)


def test_a_method_without_a_real_walking_figure_takes_a_floor(monkeypatch: pytest.MonkeyPatch) -> None:
    """No real-recording figure: the larger of its simulator figure and ``best``'s real-walking figure."""
    from gaitlab.trends import service

    monkeypatch.setitem(service.SIM_ERROR_PCT, ("untried", 4), 2.0)
    monkeypatch.setitem(service.SIM_ERROR_PCT, ("untried", 2), 40.0)
    assert service.real_error_pct("untried", 4) == pytest.approx(100 * REAL_4)
    assert service.real_error_pct("untried", 2) == 40.0
    assert service.real_error_pct("unknown", 4) is None
    assert service.real_error_pct("best", 3) == pytest.approx(100 * REAL_3)


def test_a_change_between_visits_analysed_differently_is_judged_with_the_real_walking_error(
    api: TestClient, db_session: Session
) -> None:
    """+5 cm each time, 60 steps at SD 4 cm: between visits analysed with another length estimation (another
    gaitcore release) or another body size the systematic error need not cancel, so the margin adds the
    real-walking error of both to the alike margin (≈ 7.8 cm) and +5 cm is not called real; between visits
    analysed alike — a retrained freezing-of-gait model alone included — the margin is the two SEs ⊕ the
    simulator error (≈ 2.4 cm) and it is."""
    clinic_id, patient_id = _patient(api, "Q-9")
    body = {"height_m": 1.70, "shank_m": 0.43, "thigh_m": 0.45}
    edited = {**body, "shank_m": 0.40}  # the patient's segment lengths edited after the third visit
    _seed(
        db_session,
        clinic_id,
        patient_id,
        [
            {"step": 0.55, "version": "gaitcore-0.3.1+fog-hgb1-0f3c2a11", "body": body},
            {"step": 0.60, "version": "gaitcore-0.3.2+fog-hgb1-0f3c2a11", "body": body},  # new estimator
            {"step": 0.65, "version": "gaitcore-0.3.2+fog-hgb2-aad71a0b", "body": body},  # new FoG model only
            {"step": 0.70, "version": "gaitcore-0.3.2+fog-hgb2-aad71a0b", "body": edited},  # another body
            {"step": 0.75, "version": "gaitcore-0.3.2+fog-hgb2-aad71a0b", "body": edited},  # alike
        ],
    )
    points = _step(api.get(f"/api/v1/patients/{patient_id}/trends").json())["series"][0]["points"]
    se = 0.04 / 60**0.5
    for i, alike in ((1, False), (2, True), (3, False), (4, True)):
        p, v1, v2 = points[i], 0.50 + 0.05 * i, 0.55 + 0.05 * i
        margin_alike = Z * (2 * se**2 + (SIM_4 * v1) ** 2 + (SIM_4 * v2) ** 2) ** 0.5
        assert p["change"] == pytest.approx(0.05, abs=1e-4)
        if alike:
            assert p["change_margin"] == pytest.approx(margin_alike, abs=1e-5)
            assert p["change_margin"] < 0.025
            assert (p["mcid_level"], p["real_change"]) == ("meaningful", True)
        else:
            real = (K_4 * v1 / Z) ** 2 + (K_4 * v2 / Z) ** 2
            differently = Z * (2 * se**2 + (SIM_4 * v1) ** 2 + (SIM_4 * v2) ** 2 + real) ** 0.5
            assert p["change_margin"] == pytest.approx(differently, abs=1e-5)
            assert p["change_margin"] > 0.07
            assert (p["mcid_level"], p["real_change"]) == ("meaningful", False)


def test_body_sizes_are_compared_as_the_worker_reads_them(api: TestClient, db_session: Session) -> None:
    """No body recorded (parameters={}), a null body and a body with every size unknown are the same run for
    the worker (segment lengths assumed from its default height): alike, the tighter margin. Unknown against
    a known height is not; the same known height twice is."""
    clinic_id, patient_id = _patient(api, "Q-10")
    unknown = {"height_m": None, "shank_m": None, "thigh_m": None}  # what _body_size writes without sizes
    height = {"height_m": 1.70, "shank_m": None, "thigh_m": None}
    _seed(
        db_session,
        clinic_id,
        patient_id,
        [
            {"step": 0.55},  # parameters={}
            {"step": 0.60, "body": None},  # parameters={"body": None}
            {"step": 0.65, "body": unknown},
            {"step": 0.70, "body": height},  # a height entered since
            {"step": 0.75, "body": dict(height)},
        ],
    )
    points = _step(api.get(f"/api/v1/patients/{patient_id}/trends").json())["series"][0]["points"]
    se = 0.04 / 60**0.5
    for i, alike in ((1, True), (2, True), (3, False), (4, True)):
        v1, v2 = 0.50 + 0.05 * i, 0.55 + 0.05 * i
        margin = 2 * se**2 + (SIM_4 * v1) ** 2 + (SIM_4 * v2) ** 2
        if not alike:
            margin += (K_4 * v1 / Z) ** 2 + (K_4 * v2 / Z) ** 2
        assert points[i]["change_margin"] == pytest.approx(Z * margin**0.5, abs=1e-5), i
        assert points[i]["real_change"] is alike


def test_the_length_version_drops_only_the_freezing_model_which_cannot_change_lengths() -> None:
    from gaitcore import ALGORITHM_VERSION
    from gaitcore.steplength import INFORMATIONAL_FLAGS
    from gaitlab.analyses.fog_model import load_fog_model
    from gaitlab.trends.service import length_version

    # The premise: freezing only flags steps, and a freezing flag never keeps a step out of the means.
    assert "freezing" in INFORMATIONAL_FLAGS
    shipped = f"{ALGORITHM_VERSION}+{load_fog_model()[0].version}"  # as gaitcore.pipeline builds it
    assert shipped != ALGORITHM_VERSION
    assert length_version(shipped) == ALGORITHM_VERSION
    assert length_version("gaitcore-0.3.2+fog-hgb2-aad71a0b") == "gaitcore-0.3.2"
    assert length_version("gaitcore-0.3.2") == "gaitcore-0.3.2"
    assert length_version("gaitcore-0.3.1+fog-hgb2-aad71a0b") != length_version("gaitcore-0.3.2")


def test_a_change_analysed_differently_never_has_a_narrower_margin_for_any_configuration() -> None:
    """For every (method, sensors) of the docs' error table: two visits of 0.55 and 0.60 m, 60 steps at SD
    4 cm; the margin between visits analysed differently is the alike one plus both real-walking terms, so
    never narrower (before the fix, paper 4 sensors at 0.60 m: alike 91.3 cm, differently 66.5 cm)."""
    from gaitlab.trends import repository
    from gaitlab.trends.service import change_margin, uncertainties

    quality = repository.Quality(*([None] * len(repository.Quality._fields)))
    table = _docs_error_table()
    assert len(table) == 12
    se = 0.04 / 60**0.5
    for (method, sensors), (sim_pct, real_pct) in table.items():
        row = repository.TrendRow(
            uuid.uuid4(), datetime(2021, 1, 4, tzinfo=UTC), None, "straight_walk", uuid.uuid4(), sensors,
            "left" if sensors == 3 else None, method, (), (), (), quality, "gaitcore-0.3.2", None,
        )  # fmt: skip
        one, two = (uncertainties("step_length_m", row, v, 0.04, 60) for v in (0.55, 0.60))
        alike, differently = change_margin(one, two, True), change_margin(one, two, False)
        assert alike is not None
        assert differently is not None
        sim, k = sim_pct / 100, to_measured(real_pct / 100)
        expected = 2 * se**2 + (sim * 0.55) ** 2 + (sim * 0.60) ** 2
        assert alike == pytest.approx(Z * expected**0.5, rel=1e-9), (method, sensors)
        expected += (k * 0.55 / Z) ** 2 + (k * 0.60 / Z) ** 2
        assert differently == pytest.approx(Z * expected**0.5, rel=1e-9), (method, sensors)
        assert differently >= alike, (method, sensors)
    assert table[("paper", 4)] == pytest.approx((100 * PAPER_SIM_4, 100 * PAPER_REAL_4))


def test_the_paper_method_across_a_release_has_the_wider_margin(
    api: TestClient, admin_api: TestClient, db_session: Session
) -> None:
    """The configuration the review found inverted, through the endpoint: paper with 4 sensors (0.28 m steps
    in the seeds), a new gaitcore release between the first two visits, none between the last two."""
    clinic_id, patient_id = _patient(api, "Q-11")
    paper = [(4, "paper")]
    _seed(
        db_session,
        clinic_id,
        patient_id,
        [
            {"step": 0.6, "analyses": paper, "version": "gaitcore-0.3.1+fog-hgb2-aad71a0b"},
            {"step": 0.6, "analyses": paper, "version": "gaitcore-0.3.2+fog-hgb2-aad71a0b"},
            {"step": 0.6, "analyses": paper, "version": "gaitcore-0.3.2+fog-hgb2-aad71a0b"},
        ],
    )
    assert admin_api.put("/api/v1/settings/trends", json={"trend_method": "paper"}).status_code == 200
    _, across, within = _step(api.get(f"/api/v1/patients/{patient_id}/trends").json())["series"][0]["points"]
    se, v = 0.04 / 60**0.5, 0.28
    alike = 2 * se**2 + 2 * (PAPER_SIM_4 * v) ** 2
    assert within["change_margin"] == pytest.approx(Z * alike**0.5, abs=1e-5)
    differently = alike + 2 * (to_measured(PAPER_REAL_4) * v / Z) ** 2
    assert across["change_margin"] == pytest.approx(Z * differently**0.5, abs=1e-5)
    assert across["change_margin"] > within["change_margin"]


def _docs_error_table() -> dict[tuple[str, int], tuple[float, float]]:
    """docs/metrics.md's table of the two error figures: (method, sensors) → (simulator MAE %, real-walking %)."""
    text = (Path(__file__).resolve().parents[2] / "docs" / "metrics.md").read_text(encoding="utf-8")
    row = re.compile(r"^\s*\| (\w+) \| ([234]) \| ([\d.]+) % \| ([\d.]+) % \|", re.MULTILINE)
    return {(m, int(n)): (float(sim), float(real)) for m, n, sim, real in row.findall(text)}


def test_the_docs_error_table_and_the_constants_agree() -> None:
    table = _docs_error_table()
    assert len(table) == 12  # 4 methods × 4/3/2 sensors
    assert table[("best", 4)] == (100 * SIM_4, 100 * REAL_4)  # the reference figures above
    assert table[("best", 3)][1] == pytest.approx(100 * REAL_3)
    assert {k: sim for k, (sim, _) in table.items()} == SIM_ERROR_PCT
    assert {k: real for k, (_, real) in table.items()} == REAL_ERROR_PCT


def test_the_trends_count_the_visits_analysed_before_an_upgrade_of_the_length_estimation(
    api: TestClient, db_session: Session, engine: Engine, monkeypatch: pytest.MonkeyPatch
) -> None:
    """After a software upgrade every visit analysed earlier is on an older length estimation: the trends
    say which and how many, from the same single query (the same statement count for 2 visits as for 5); a
    newer FoG model alone does not count, a re-analysed visit (its newest analysis on the running version)
    no longer does, and a visit analysed with a newer release (after a downgrade) is not "older"."""
    import gaitcore
    from gaitlab.trends.service import length_version

    running = length_version(gaitcore.ALGORITHM_VERSION)
    assert running == "gaitcore-0.3.3"  # the release these versions are written against
    clinic_id, patient_id = _patient(api, "Q-20")
    ids = _seed(
        db_session,
        clinic_id,
        patient_id,
        [
            {"step": 0.55, "version": "gaitcore-0.3.2+fog-hgb1-0f3c2a11"},
            {"step": 0.60, "version": "gaitcore-0.3.2+fog-hgb2-aad71a0b"},
            {"step": 0.65, "version": "gaitcore-0.3.3+fog-hgb1-0f3c2a11"},  # another FoG model only
            {"step": 0.70, "version": "gaitcore-0.3.3"},
            {"step": 0.75, "version": "gaitcore-0.3.3+fog-hgb2-aad71a0b"},
        ],
    )

    statements: list[str] = []

    def count(_conn: Any, _cursor: Any, statement: str, *_: Any) -> None:
        statements.append(statement)

    event.listen(engine, "before_cursor_execute", count)
    try:
        trends = api.get(f"/api/v1/patients/{patient_id}/trends").json()
    finally:
        event.remove(engine, "before_cursor_execute", count)
    assert trends["current_length_version"] == "gaitcore-0.3.3"
    assert trends["visits_on_older_version"] == 2
    assert [a["analysis_id"] for a in trends["analyses"]] == ids
    assert [a["length_version"] for a in trends["analyses"]] == ["gaitcore-0.3.2"] * 2 + [
        "gaitcore-0.3.3"
    ] * 3
    assert [a["older_version"] for a in trends["analyses"]] == [True, True, False, False, False]

    # The count rests on the rows already read: a patient with 2 visits costs as many statements.
    _, small = _patient(api, "Q-21")
    _seed(db_session, clinic_id, small, [{"step": 0.55, "version": "gaitcore-0.3.2"}] * 2)
    fewer: list[str] = []

    def count_small(_conn: Any, _cursor: Any, statement: str, *_: Any) -> None:
        fewer.append(statement)

    event.listen(engine, "before_cursor_execute", count_small)
    try:
        assert api.get(f"/api/v1/patients/{small}/trends").json()["visits_on_older_version"] == 2
    finally:
        event.remove(engine, "before_cursor_execute", count_small)
    assert len(fewer) == len(statements)

    # The first visit re-analysed with the running version: its newest analysis is the one in the trends.
    first = db_session.get(Analysis, uuid.UUID(ids[0]))
    assert first is not None
    again = uuid.uuid4()
    db_session.execute(
        insert(Analysis).values(
            id=again,
            clinic_id=clinic_id,
            recording_id=first.recording_id,
            sensors=4,
            method="best",
            algorithm_version=f"{gaitcore.ALGORITHM_VERSION}+fog-hgb2-aad71a0b",
            parameters={},
            status="done",
            metrics=first.metrics,
            warnings=[],
            summary=first.summary,
            created_at=first.created_at + timedelta(days=400),
            finished_at=first.created_at + timedelta(days=400),
        )
    )
    db_session.flush()
    trends = api.get(f"/api/v1/patients/{patient_id}/trends").json()
    assert trends["analyses"][0]["analysis_id"] == str(again)
    assert trends["visits_on_older_version"] == 1

    # An upgrade to 0.4.0: every visit is on an older version; a downgrade to 0.3.1: none is.
    monkeypatch.setattr(gaitcore, "ALGORITHM_VERSION", "gaitcore-0.4.0")
    trends = api.get(f"/api/v1/patients/{patient_id}/trends").json()
    assert (trends["current_length_version"], trends["visits_on_older_version"]) == ("gaitcore-0.4.0", 5)
    monkeypatch.setattr(gaitcore, "ALGORITHM_VERSION", "gaitcore-0.3.2")
    trends = api.get(f"/api/v1/patients/{patient_id}/trends").json()
    assert trends["visits_on_older_version"] == 0


def test_an_older_length_version_is_compared_by_release_number() -> None:
    from gaitlab.trends.service import older_length_version

    assert older_length_version("gaitcore-0.3.9", "gaitcore-0.3.10") is True  # not by text
    assert older_length_version("gaitcore-0.3.10", "gaitcore-0.3.9") is False  # newer
    assert older_length_version("gaitcore-0.3.2", "gaitcore-0.3.2") is False
    assert older_length_version("gaitcore-0.3", "gaitcore-0.3.1") is True
    # Not a release of the running estimator (the tests' "test", a development build): to re-analyse.
    assert older_length_version("test", "gaitcore-0.3.2") is True
    assert older_length_version("gaitcore-0.3.2.dev1", "gaitcore-0.3.2") is True


def test_a_visit_without_a_common_clock_reports_no_left_right_split(
    api: TestClient, db_session: Session
) -> None:
    clinic_id, patient_id = _patient(api, "Q-CLOCK")
    (aid,) = _seed(db_session, clinic_id, patient_id, [{"step": 0.61, "used": 226, "found": 228}])
    analysis = db_session.get(Analysis, uuid.UUID(aid))
    assert analysis is not None
    # as the pipeline writes it for TRIPOD's Physilog shanks: every step flagged, informational with 2 sensors
    analysis.metrics = {**analysis.metrics, "n_steps_by_flag": {"unsynchronised": 228, "bout_start": 1}}
    db_session.flush()
    trends = api.get(f"/api/v1/patients/{patient_id}/trends").json()
    (a,) = trends["analyses"]
    assert (a["split_unknown"], a["partial"]) == (True, False)
    row = api.get(f"/api/v1/patients/{patient_id}/report").json()["tables"]["visits"]["rows"][0]
    assert row["cells"][5] == "not known (no common clock)"  # not "0.56 / 0.66"
    assert row["cells"][6] == "–"
    assert row["cells"][9] == "not known (no common clock)"  # not the stored 22 %
    # The stored summary (an analysis from before the split was known) still has split-based values: the
    # trends leave them out, and keep what each foot's strides give.
    points = {m["metric"]: m["series"][0]["points"][0] for m in trends["metrics"]}
    for metric in SPLIT:
        assert (points[metric]["value"], points[metric]["uncertainty"]) == (None, None), metric
        assert (points[metric]["sd"], points[metric]["n"], points[metric]["change"]) == (None, None, None)
    assert points["step_length_m"]["value"] == pytest.approx(0.61)
    assert points["cadence_spm"]["value"] == pytest.approx(118.571)
