"""Fixtures of the FHIR export tests: example inputs and a tiny in-memory FHIR server on 127.0.0.1.

The server implements just what a push needs: ``POST /`` of a ``transaction`` Bundle, with conditional
create (``ifNoneExist: identifier=system|value``) and update-as-create (``PUT Type/id``), ``urn:uuid:``
references rewritten to the assigned ids (an unresolved one fails the whole transaction), all-or-nothing,
answering a ``transaction-response`` Bundle.
"""

from __future__ import annotations

import copy
import itertools
import json
import re
import threading
from collections.abc import Iterator
from datetime import date, datetime
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer
from typing import Any
from urllib.parse import parse_qsl

import pytest

from gaitlab.fhir import FhirPatient, FhirRecording, FhirVisitResult


@pytest.fixture
def patient() -> FhirPatient:
    return FhirPatient(
        id="7d0c8c5e-2a41-4b4f-9f0e-3c6b1f0a9e11",
        mrn="MRN-0042",
        mrn_system="urn:oid:2.16.840.1.113883.19.5",
        family="Doe",
        given="Jane",
        birth_date=date(1948, 11, 2),
        sex="female",
    )


def make_recording(rid: str, sha_digit: str, *, device_ids: dict[str, str] | None = None) -> FhirRecording:
    return FhirRecording(
        id=rid,
        sha256_hex=sha_digit * 64,
        format="apdm_h5",
        content_type="application/x-hdf5",
        size_bytes=1_234_567,
        uploaded_at=datetime.fromisoformat("2025-02-01T09:30:00+01:00"),
        download_url=f"/api/v1/recordings/{rid}/raw",
        sensors=["left_shank", "right_shank", "left_thigh"],
        device_ids={"left_shank": "00:1B:44:11:3A:B7", "right_shank": "00:1B:44:11:3A:B8"}
        if device_ids is None
        else device_ids,
    )


def make_result(
    visit_id: str, analysis_id: str, patient_id: str, when: str, metrics: dict[str, float | None]
) -> FhirVisitResult:
    return FhirVisitResult(
        visit_id=visit_id,
        patient_id=patient_id,
        performed_at=datetime.fromisoformat(when),
        condition="OFF medication",
        test="10 m walk",
        analysis_id=analysis_id,
        algorithm_version="0.9.1",
        method="best",
        sensors=3,
        metrics=metrics,
        analysed_at=datetime.fromisoformat("2025-02-01T09:31:05+01:00"),
    )


METRICS_A: dict[str, float | None] = {
    "n_steps": 38,
    "n_steps_included": 33,
    "step_length_mean_m": 0.61234,
    "step_length_left_mean_m": 0.6391,
    "step_length_right_mean_m": 0.5855,
    "stride_length_mean_m": 1.2249,
    "cadence_spm": 103.77,
    "gait_speed_mps": 1.0581,
    "step_length_asymmetry_pct": 8.77,
    "stance_mean_pct": None,  # not measured: left out
    "swing_mean_pct": float("nan"),  # not finite: left out
}


@pytest.fixture
def metrics_a() -> dict[str, float | None]:
    """The metrics of the ``result`` fixture."""
    return dict(METRICS_A)


@pytest.fixture
def recording() -> FhirRecording:
    return make_recording("a1b2c3d4-0000-4000-8000-000000000001", "a")


@pytest.fixture
def result(patient: FhirPatient) -> FhirVisitResult:
    return make_result(
        "b1b2c3d4-0000-4000-8000-000000000001",
        "c1b2c3d4-0000-4000-8000-000000000001",
        patient.id,
        "2025-02-01T09:00:00+01:00",
        METRICS_A,
    )


@pytest.fixture
def second_visit(patient: FhirPatient) -> tuple[FhirRecording, FhirVisitResult]:
    rec = make_recording("a1b2c3d4-0000-4000-8000-000000000002", "b")
    res = make_result(
        "b1b2c3d4-0000-4000-8000-000000000002",
        "c1b2c3d4-0000-4000-8000-000000000002",
        patient.id,
        "2025-05-06T14:00:00+02:00",
        {"n_steps": 41, "cadence_spm": 108.0, "gait_speed_mps": 1.12, "step_length_mean_m": None},
    )
    return rec, res


# -- the tiny FHIR server -----------------------------------------------------------------------------------


def _outcome(code: str, text: str) -> dict[str, Any]:
    return {
        "resourceType": "OperationOutcome",
        "issue": [{"severity": "error", "code": code, "diagnostics": text}],
    }


def _split_token(token: str) -> tuple[str, str]:
    parts = re.split(r"(?<!\\)\|", token)
    if len(parts) != 2:
        raise ValueError(f"bad token {token!r}")
    system, value = (re.sub(r"\\(.)", r"\1", p) for p in parts)
    return system, value


class _TransactionError(Exception):
    def __init__(self, status: int, outcome: dict[str, Any]) -> None:
        super().__init__(status)
        self.status = status
        self.outcome = outcome


class FakeFhirServer:
    """In-memory FHIR server state (``store[type][id] = resource``) and its transaction logic."""

    def __init__(self) -> None:
        self.store: dict[str, dict[str, dict[str, Any]]] = {}
        self.required_token: str | None = None
        self.fail_with: tuple[int, dict[str, Any]] | None = None
        self.requests = 0
        self.base_url = ""
        self._ids = itertools.count(1)
        self._lock = threading.Lock()

    def count(self) -> dict[str, int]:
        return {t: len(rs) for t, rs in self.store.items()}

    def transact(self, bundle: Any) -> tuple[int, dict[str, Any]]:
        with self._lock:
            self.requests += 1
            if self.fail_with is not None:
                return self.fail_with
            try:
                return 200, self._transact(bundle)
            except _TransactionError as f:
                return f.status, f.outcome

    def _transact(self, bundle: Any) -> dict[str, Any]:
        if not isinstance(bundle, dict) or bundle.get("resourceType") != "Bundle":
            raise _TransactionError(400, _outcome("invalid", "body is not a Bundle"))
        if bundle.get("type") != "transaction":
            raise _TransactionError(400, _outcome("invalid", "only transaction Bundles are processed here"))
        store = copy.deepcopy(self.store)
        entries = bundle.get("entry") or []
        resolved: dict[str, str] = {}  # fullUrl → Type/id
        answers: list[dict[str, Any] | None] = [None] * len(entries)
        written: list[dict[str, Any]] = []
        # FHIR order of processing: POST before PUT.
        for method in ("POST", "PUT"):
            for i, entry in enumerate(entries):
                request = entry.get("request") or {}
                if request.get("method") != method:
                    if request.get("method") not in ("POST", "PUT"):
                        raise _TransactionError(
                            400, _outcome("not-supported", f"method {request.get('method')!r}")
                        )
                    continue
                resource = copy.deepcopy(entry["resource"])
                rtype = resource["resourceType"]
                if method == "POST":
                    if request.get("url") != rtype:
                        raise _TransactionError(
                            400, _outcome("invalid", f"POST url {request.get('url')!r} != {rtype}")
                        )
                    matches = self._matches(store.get(rtype, {}), request.get("ifNoneExist"))
                    if len(matches) > 1:
                        raise _TransactionError(412, _outcome("duplicate", f"{len(matches)} {rtype} match"))
                    if matches:
                        rid, status = matches[0], "200 OK"
                    else:
                        rid, status = str(next(self._ids)), "201 Created"
                        resource["id"] = rid
                        resource["meta"] = {"versionId": "1"}
                        store.setdefault(rtype, {})[rid] = resource
                        written.append(resource)
                else:
                    url_type, _, rid = str(request.get("url")).partition("/")
                    if url_type != rtype or not rid or resource.get("id") != rid:
                        raise _TransactionError(
                            400, _outcome("invalid", f"PUT url {request.get('url')!r} / id mismatch")
                        )
                    old = store.setdefault(rtype, {}).get(rid)
                    version = int(old["meta"]["versionId"]) + 1 if old else 1
                    status = "200 OK" if old else "201 Created"
                    resource["meta"] = {"versionId": str(version)}
                    store[rtype][rid] = resource
                    written.append(resource)
                if entry.get("fullUrl"):
                    resolved[entry["fullUrl"]] = f"{rtype}/{rid}"
                version_id = store[rtype][rid]["meta"]["versionId"]
                answers[i] = {
                    "response": {"status": status, "location": f"{rtype}/{rid}/_history/{version_id}"}
                }
        for resource in written:
            self._resolve(resource, resolved)
        self.store = store
        return {"resourceType": "Bundle", "type": "transaction-response", "entry": answers}

    @staticmethod
    def _matches(resources: dict[str, dict[str, Any]], if_none_exist: str | None) -> list[str]:
        if not if_none_exist:
            return []
        params = parse_qsl(if_none_exist, keep_blank_values=True, strict_parsing=True)
        if len(params) != 1 or params[0][0] != "identifier":
            raise _TransactionError(400, _outcome("not-supported", f"ifNoneExist {if_none_exist!r}"))
        system, value = _split_token(params[0][1])
        return [
            rid
            for rid, r in resources.items()
            if any(i.get("system") == system and i.get("value") == value for i in r.get("identifier", []))
        ]

    def _resolve(self, node: Any, resolved: dict[str, str]) -> None:
        if isinstance(node, dict):
            ref = node.get("reference")
            if isinstance(ref, str) and ref.startswith("urn:uuid:"):
                if ref not in resolved:
                    raise _TransactionError(400, _outcome("not-found", f"unresolved reference {ref}"))
                node["reference"] = resolved[ref]
            for v in node.values():
                self._resolve(v, resolved)
        elif isinstance(node, list):
            for v in node:
                self._resolve(v, resolved)


def _handler(server: FakeFhirServer) -> type[BaseHTTPRequestHandler]:
    class Handler(BaseHTTPRequestHandler):
        def log_message(self, format: str, *args: Any) -> None:  # quiet
            pass

        def _send(self, status: int, body: dict[str, Any]) -> None:
            data = json.dumps(body).encode()
            self.send_response(status)
            self.send_header("Content-Type", "application/fhir+json")
            self.send_header("Content-Length", str(len(data)))
            self.end_headers()
            self.wfile.write(data)

        def do_POST(self) -> None:
            length = int(self.headers.get("Content-Length") or 0)
            raw = self.rfile.read(length)
            if self.path != "/":
                self._send(404, _outcome("not-found", f"no endpoint {self.path}"))
                return
            token = server.required_token
            if token is not None and self.headers.get("Authorization") != f"Bearer {token}":
                self._send(401, _outcome("login", "invalid or missing bearer token"))
                return
            if (self.headers.get("Content-Type") or "").split(";")[0].strip() != "application/fhir+json":
                self._send(415, _outcome("not-supported", "Content-Type must be application/fhir+json"))
                return
            try:
                bundle = json.loads(raw)
            except json.JSONDecodeError:
                self._send(400, _outcome("structure", "body is not JSON"))
                return
            status, body = server.transact(bundle)
            self._send(status, body)

    return Handler


@pytest.fixture
def fhir_server() -> Iterator[FakeFhirServer]:
    """A FakeFhirServer listening on 127.0.0.1 (a free port) for the duration of the test."""
    state = FakeFhirServer()
    httpd = ThreadingHTTPServer(("127.0.0.1", 0), _handler(state))
    state.base_url = f"http://127.0.0.1:{httpd.server_address[1]}"
    thread = threading.Thread(target=httpd.serve_forever, kwargs={"poll_interval": 0.05}, daemon=True)
    thread.start()
    try:
        yield state
    finally:
        httpd.shutdown()
        httpd.server_close()
        thread.join(timeout=5)
