"""Uvicorn's httptools HTTP/1.1 protocol with a bound on the request line and headers.

httptools keeps an unfinished request line and header block in memory however long it gets (uvicorn sets
no limit for it; only its h11 protocol has one), so one anonymous connection sending an endless header
grows the server by hundreds of megabytes. This protocol counts the bytes received while a request's
headers are incomplete and, over ``MAX_HEADER_BYTES``, answers 431 with the API's error shape and closes
the connection. Bodies are bounded elsewhere (:mod:`gaitlab.limits`, the upload's own limit). A request
httptools cannot parse gets uvicorn's 400 in the API's error shape too (uvicorn sends it as plain text).

``gaitlab run`` passes :func:`bounded_protocol` to uvicorn; a server started with the ``uvicorn`` command
(Dockerfile, docker compose) names :class:`BoundedHttpToolsProtocol` with ``--http``, which reads
``MAX_HEADER_BYTES`` from the settings.
"""

from __future__ import annotations

import json
from typing import Any

from uvicorn.protocols.http.httptools_impl import HttpToolsProtocol

HEADERS_TOO_LARGE = 431


def _error_body(max_header_bytes: int) -> bytes:
    return json.dumps(
        {
            "error": "request_header_fields_too_large",
            "detail": f"the request line and headers are over the limit of {max_header_bytes} bytes",
        }
    ).encode()


def too_large_response(max_header_bytes: int) -> bytes:
    """The complete HTTP response sent when the request line and headers exceed ``max_header_bytes``."""
    body = _error_body(max_header_bytes)
    head = (
        f"HTTP/1.1 {HEADERS_TOO_LARGE} Request Header Fields Too Large\r\n"
        "content-type: application/json\r\n"
        f"content-length: {len(body)}\r\n"
        "connection: close\r\n\r\n"
    ).encode()
    return head + body


def _refusal_app(max_header_bytes: int) -> Any:
    """An ASGI app answering every request 431 (the request whose parsed headers were over the limit)."""
    body = _error_body(max_header_bytes)

    async def app(_scope: Any, _receive: Any, send: Any) -> None:
        await send(
            {
                "type": "http.response.start",
                "status": HEADERS_TOO_LARGE,
                "headers": [
                    (b"content-type", b"application/json"),
                    (b"content-length", str(len(body)).encode()),
                    (b"connection", b"close"),
                ],
            }
        )
        await send({"type": "http.response.body", "body": body})

    return app


class BoundedHttpToolsProtocol(HttpToolsProtocol):
    """:class:`HttpToolsProtocol` that refuses a request line plus headers over ``max_header_bytes``.

    Two counts: the bytes received while a request's headers are incomplete (bounds what an unfinished block
    holds in memory: at most the limit and one read), and the parsed line and headers of a complete block
    (exact, also when the whole block arrives in one read), whose request then goes to a 431 answer instead
    of the application.
    """

    max_header_bytes: int | None = None
    """The limit, bytes; None: ``MAX_HEADER_BYTES`` of the settings (read when a connection is made)."""

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        super().__init__(*args, **kwargs)
        if self.max_header_bytes is None:
            from gaitlab.config import get_settings

            self.max_header_bytes = get_settings().max_header_bytes
        self._limit: int = self.max_header_bytes
        self._in_headers = True  # a request's line and headers are being received
        self._received = 0  # bytes received since its headers began (while they are incomplete)
        self._parsed = 0  # bytes of its request line and header fields parsed so far

    def send_400_response(self, msg: str) -> None:
        """uvicorn's answer to a request it cannot parse, in the API's error shape instead of plain text."""
        body = json.dumps({"error": "bad_request", "detail": f"{msg.rstrip('.')} (malformed HTTP)"}).encode()
        self.transport.write(
            b"HTTP/1.1 400 Bad Request\r\ncontent-type: application/json\r\n"
            + f"content-length: {len(body)}\r\nconnection: close\r\n\r\n".encode()
            + body
        )
        self.transport.close()

    def data_received(self, data: bytes) -> None:
        if self._in_headers:
            self._received += len(data)
        super().data_received(data)
        # Judged after parsing: the read that completes the headers may carry the start of a large body.
        if self._in_headers and self._received > self._limit and not self.transport.is_closing():
            self.transport.write(too_large_response(self._limit))
            self.transport.close()

    def on_message_begin(self) -> None:
        self._parsed = 0
        super().on_message_begin()

    def on_url(self, url: bytes) -> None:
        self._parsed += len(url)
        super().on_url(url)

    def on_header(self, name: bytes, value: bytes) -> None:
        self._parsed += len(name) + len(value) + 4  # ": " and CRLF
        super().on_header(name, value)

    def on_headers_complete(self) -> None:
        self._in_headers = False
        self._received = 0
        if self._parsed <= self._limit:
            super().on_headers_complete()
            return
        app = self.app
        self.app = _refusal_app(self._limit)  # as uvicorn does for its concurrency limit's 503
        try:
            super().on_headers_complete()
        finally:
            self.app = app

    def on_message_complete(self) -> None:
        self._in_headers = True  # the next request on this connection (keep-alive) starts its headers
        super().on_message_complete()


def bounded_protocol(max_header_bytes: int) -> type[BoundedHttpToolsProtocol]:
    """The protocol class for uvicorn's ``http=`` with this limit on the request line and headers."""
    return type(
        "BoundedHttpToolsProtocol", (BoundedHttpToolsProtocol,), {"max_header_bytes": max_header_bytes}
    )
