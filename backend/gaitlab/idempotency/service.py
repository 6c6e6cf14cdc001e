"""Replay or remember the response of a request carrying an ``Idempotency-Key`` header."""

from __future__ import annotations

import hashlib
from dataclasses import dataclass
from typing import Any

from fastapi import FastAPI, Request
from fastapi.responses import JSONResponse
from sqlalchemy.orm import Session

from gaitlab.auth.service import CurrentUser
from gaitlab.errors import ApiError
from gaitlab.idempotency import repository

MAX_KEY_LENGTH = 200


@dataclass(frozen=True)
class StoredResponse:
    status_code: int
    body: dict[str, Any]


class ReplayInstead(Exception):  # noqa: N818 - control flow, not a failure
    """A concurrent request with the same key finished first: roll this one back, answer with its response."""

    def __init__(self, response: StoredResponse) -> None:
        super().__init__("replaying the first response of an Idempotency-Key")
        self.response = response


def install_replay_handler(app: FastAPI) -> None:
    """Answer :class:`ReplayInstead` with the stored response (after the request's session rolled back)."""

    @app.exception_handler(ReplayInstead)
    async def _replay(_: Request, exc: ReplayInstead) -> JSONResponse:
        return JSONResponse(
            exc.response.body, status_code=exc.response.status_code, headers={"Idempotent-Replayed": "true"}
        )


def fingerprint(*parts: str) -> str:
    """SHA-256 of the request's identifying parts (method, path, query, body hash)."""
    return hashlib.sha256("\x1f".join(parts).encode()).hexdigest()


def check_key(key: str | None) -> str | None:
    if key is None:
        return None
    key = key.strip()
    if not key or len(key) > MAX_KEY_LENGTH:
        raise ApiError(
            422, "validation_error", f"header Idempotency-Key: expected 1 to {MAX_KEY_LENGTH} characters"
        )
    return key


def replay(session: Session, user: CurrentUser, key: str | None, print_: str) -> StoredResponse | None:
    """The first response to this key, or None; 422 if the key was used for a different request."""
    if key is None:
        return None
    found = repository.get(session, user.id, key)
    if found is None:
        return None
    if found.fingerprint != print_:
        raise ApiError(
            422,
            "idempotency_key_reused",
            f"Idempotency-Key {key!r} was already used for a different request; use a new key per request",
        )
    return StoredResponse(found.status_code, found.response)


def remember(
    session: Session, user: CurrentUser, key: str | None, print_: str, response: StoredResponse
) -> StoredResponse:
    """Store ``response`` as the key's first response; if a concurrent request won, replay its response."""
    if key is None:
        return response
    if repository.try_add(session, user.id, key, print_, response.status_code, response.body):
        return response
    first = replay(session, user, key, print_)
    if first is None:  # pragma: no cover - the row that conflicted is gone again
        raise ApiError(409, "conflict", f"a request with Idempotency-Key {key!r} is in progress; retry")
    raise ReplayInstead(first)
