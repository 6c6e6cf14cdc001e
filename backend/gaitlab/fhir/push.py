"""Push a transaction Bundle (:func:`gaitlab.fhir.bundle.transaction_bundle`) to an EHR's FHIR server.

``POST {base}`` with ``Content-Type: application/fhir+json``; the server answers with a
``transaction-response`` Bundle whose entries are in the order of the request's. Any failure — transport,
HTTP status, an entry that did not succeed, a body that is not a transaction response — raises
:class:`FhirPushError` with the server's ``OperationOutcome`` text when it sent one.
"""

from __future__ import annotations

import ipaddress
import json
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any
from urllib.parse import urlsplit

import httpx

from gaitlab.fhir.bundle import FHIR_JSON, dumps


class FhirPushError(Exception):
    """A push failed. ``status_code``: the HTTP status (None: no response); ``outcome``: the
    OperationOutcome the server returned, if any."""

    def __init__(
        self, message: str, *, status_code: int | None = None, outcome: Mapping[str, Any] | None = None
    ):
        super().__init__(message)
        self.status_code = status_code
        self.outcome = dict(outcome) if outcome is not None else None


@dataclass(frozen=True)
class PushEntry:
    """The server's answer for one request entry."""

    full_url: str | None
    resource_type: str | None
    status: str
    location: str | None

    @property
    def created(self) -> bool:
        """Whether this entry created a resource (``201``) rather than matched or updated one."""
        return self.status.strip().startswith("201")


@dataclass(frozen=True)
class PushResult:
    """The outcome of a successful push."""

    status_code: int
    entries: tuple[PushEntry, ...]
    response: Mapping[str, Any]

    @property
    def created(self) -> tuple[PushEntry, ...]:
        """The entries that created a resource."""
        return tuple(e for e in self.entries if e.created)


def outcome_text(outcome: Mapping[str, Any]) -> str:
    """A one-line summary of an OperationOutcome's issues (severity, code, diagnostics / details)."""
    parts = []
    for issue in outcome.get("issue") or []:
        if not isinstance(issue, Mapping):
            continue
        details = issue.get("details")
        text = issue.get("diagnostics") or (details.get("text") if isinstance(details, Mapping) else None)
        head = "/".join(str(x) for x in (issue.get("severity"), issue.get("code")) if x)
        parts.append(f"{head}: {text}" if text else head)
    return "; ".join(p for p in parts if p) or "no issue text"


def _is_loopback(host: str | None) -> bool:
    if host is None:
        return False
    if host == "localhost":
        return True
    try:
        return ipaddress.ip_address(host).is_loopback
    except ValueError:
        return False


def _json_body(response: httpx.Response) -> Any:
    try:
        return response.json()
    except (json.JSONDecodeError, UnicodeDecodeError):
        return None


def push_transaction(
    bundle: Mapping[str, Any], fhir_base_url: str, *, token: str | None = None, timeout_s: float = 30.0
) -> PushResult:
    """POST the transaction ``bundle`` to the FHIR server at ``fhir_base_url``.

    ``token``: an OAuth 2 bearer token (sent as ``Authorization: Bearer …``); refused over plain http except
    to a loopback address. Raises :class:`FhirPushError` on any failure, ``ValueError`` on bad arguments.
    """
    if bundle.get("resourceType") != "Bundle" or bundle.get("type") != "transaction":
        raise ValueError("push_transaction needs a Bundle of type 'transaction'")
    url = fhir_base_url.rstrip("/")
    parts = urlsplit(url)
    if parts.scheme not in ("http", "https") or not parts.hostname:
        raise ValueError(f"fhir_base_url must be an absolute http(s) URL, got {fhir_base_url!r}")
    if token is not None and parts.scheme == "http" and not _is_loopback(parts.hostname):
        raise ValueError("refusing to send a bearer token over plain http; use https")

    headers = {"Content-Type": FHIR_JSON, "Accept": FHIR_JSON}
    if token is not None:
        headers["Authorization"] = f"Bearer {token}"
    try:
        response = httpx.post(url, content=dumps(bundle), headers=headers, timeout=timeout_s)
    except httpx.HTTPError as exc:
        raise FhirPushError(f"could not reach the FHIR server at {url}: {exc}") from exc

    body = _json_body(response)
    if response.status_code >= 400:
        outcome = (
            body if isinstance(body, Mapping) and body.get("resourceType") == "OperationOutcome" else None
        )
        text = (
            outcome_text(outcome) if outcome is not None else (response.text[:500] or response.reason_phrase)
        )
        raise FhirPushError(
            f"FHIR server rejected the transaction (HTTP {response.status_code}): {text}",
            status_code=response.status_code,
            outcome=outcome,
        )
    if not (isinstance(body, Mapping) and body.get("resourceType") == "Bundle"):
        raise FhirPushError(
            f"FHIR server answered HTTP {response.status_code} without a Bundle",
            status_code=response.status_code,
        )
    if body.get("type") != "transaction-response":
        raise FhirPushError(
            f"FHIR server answered a {body.get('type')!r} Bundle, expected 'transaction-response'",
            status_code=response.status_code,
        )

    requests = list(bundle.get("entry") or [])
    answers = list(body.get("entry") or [])
    if len(answers) != len(requests):
        raise FhirPushError(
            f"transaction response has {len(answers)} entries for {len(requests)} requests",
            status_code=response.status_code,
        )
    entries = []
    for req, ans in zip(requests, answers, strict=True):
        res = ans.get("response") if isinstance(ans, Mapping) else None
        if not isinstance(res, Mapping) or not isinstance(res.get("status"), str):
            raise FhirPushError(
                "transaction response entry without response.status", status_code=response.status_code
            )
        status = res["status"].strip()
        if status[:1] != "2":
            outcome = res.get("outcome")
            detail = f": {outcome_text(outcome)}" if isinstance(outcome, Mapping) else ""
            raise FhirPushError(
                f"entry {req.get('fullUrl')} failed with {status}{detail}",
                status_code=response.status_code,
                outcome=outcome if isinstance(outcome, Mapping) else None,
            )
        resource = req.get("resource")
        entries.append(
            PushEntry(
                full_url=req.get("fullUrl"),
                resource_type=resource.get("resourceType") if isinstance(resource, Mapping) else None,
                status=status,
                location=res.get("location"),
            )
        )
    return PushResult(status_code=response.status_code, entries=tuple(entries), response=body)
