"""The schema says what the server answers a caller without credentials: every signed-in route of /api/v1
declares 401 and 403 with the error shape (an outside probe found 401 only on sign-in and /me, so generated
EHR clients had no type for the commonest refusal), and each of them really answers 401 in that shape."""

from __future__ import annotations

import re
import uuid

from fastapi.testclient import TestClient

OPEN = {"/api/v1/auth/login", "/api/v1/auth/logout", "/api/v1/auth/me", "/api/v1/oauth/token"}
OPEN_PREFIX = "/api/v1/auth/"


def test_every_signed_in_route_declares_and_answers_401(client: TestClient) -> None:
    schema = client.get("/api/openapi.json").json()
    error_ref = "#/components/schemas/ErrorOut"
    checked = 0
    for path, operations in schema["paths"].items():
        if not path.startswith("/api/v1/") or path in OPEN or path.startswith(OPEN_PREFIX):
            continue
        for method, operation in operations.items():
            for status in ("401", "403"):
                declared = operation["responses"].get(status)
                assert declared, f"{method.upper()} {path}: no {status} in the schema"
                assert declared["content"]["application/json"]["schema"]["$ref"] == error_ref
            url = re.sub(r"\{[^}]+\}", lambda _: str(uuid.uuid4()), path)
            answer = client.request(method.upper(), url)
            # without a session: 401, or 403 for a write refused first for its missing CSRF header
            assert answer.status_code in (401, 403), f"{method.upper()} {path}: {answer.status_code}"
            if method == "get":
                assert answer.status_code == 401, f"GET {path}: {answer.status_code}"
            assert set(answer.json()) == {"error", "detail"}, f"{method.upper()} {path}"
            checked += 1
    assert checked >= 50
