"""The server bounds the request line and headers (MAX_HEADER_BYTES): an endless header block is answered 431
with the API's error shape instead of being held in memory (the probe saw one anonymous connection with a
300 MB header grow the server from 301 MB to 859 MB resident). Runs a real uvicorn server on a free port
with the configuration ``gaitlab run`` uses; no database is needed."""

from __future__ import annotations

import asyncio
import contextlib
import json
import re
import socket
import threading
import time
from collections.abc import Iterator
from pathlib import Path

import pytest
import uvicorn
from fastapi import FastAPI, Request
from uvicorn.importer import import_from_string
from uvicorn.server import ServerState

from gaitlab.config import Settings, get_settings
from gaitlab.platform.http_protocol import BoundedHttpToolsProtocol
from gaitlab.platform.runner import server_config

REPO = Path(__file__).resolve().parents[2]
LIMIT = 16 * 1024

pytestmark = pytest.mark.timeout(60)


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


def _echo_app() -> FastAPI:
    app = FastAPI()

    @app.api_route("/echo", methods=["GET", "POST"])
    async def echo(request: Request) -> dict[str, int]:
        body = await request.body()
        return {"headers": sum(len(k) + len(v) for k, v in request.headers.items()), "body": len(body)}

    return app


@pytest.fixture
def port() -> Iterator[int]:
    """A server started with ``gaitlab run``'s uvicorn configuration (limit: 16 KiB)."""
    settings = Settings(port=_free_port(), max_header_bytes=LIMIT, log_level="warning")
    server = uvicorn.Server(server_config(settings, _echo_app()))
    thread = threading.Thread(target=server.run, daemon=True)
    thread.start()
    deadline = time.monotonic() + 20
    while not server.started:
        assert time.monotonic() < deadline, "server did not start"
        time.sleep(0.02)
    yield settings.port
    server.should_exit = True
    thread.join(10)


def _receive_all(sock: socket.socket) -> bytes:
    out = b""
    while True:
        data = sock.recv(65536)
        if not data:
            return out
        out += data


def _responses(raw: bytes) -> list[tuple[int, dict[str, object]]]:
    """(status, JSON body) of each response in ``raw`` (content-length framed)."""
    out = []
    while raw:
        head, _, rest = raw.partition(b"\r\n\r\n")
        status = int(head.split(b" ", 2)[1])
        length = int(re.search(rb"content-length: (\d+)", head, flags=re.I).group(1))  # type: ignore[union-attr]
        out.append((status, json.loads(rest[:length])))
        raw = rest[length:]
    return out


def test_an_endless_header_block_is_refused_before_it_ends(port: int) -> None:
    with socket.create_connection(("127.0.0.1", port), timeout=10) as sock:
        sock.sendall(b"GET /echo HTTP/1.1\r\nHost: x\r\nX-Big: ")
        sent = 0
        try:
            while sent < 4 * LIMIT:  # never finished: no blank line is ever sent
                sock.sendall(b"a" * 1024)
                sent += 1024
                time.sleep(0.001)
        except (BrokenPipeError, ConnectionResetError):
            pass  # the server closed the connection: what is wanted
        answer = _receive_all(sock)
    assert _responses(answer) == [
        (
            431,
            {
                "error": "request_header_fields_too_large",
                "detail": f"the request line and headers are over the limit of {LIMIT} bytes",
            },
        )
    ]


def test_many_small_headers_count_together(port: int) -> None:
    headers = b"".join(b"X-%d: %s\r\n" % (i, b"v" * 20) for i in range(2000))  # ≈ 56 kB
    with socket.create_connection(("127.0.0.1", port), timeout=10) as sock:
        with contextlib.suppress(BrokenPipeError, ConnectionResetError):
            sock.sendall(b"GET /echo HTTP/1.1\r\nHost: x\r\n" + headers + b"\r\n")
        assert _responses(_receive_all(sock))[0][0] == 431


def test_headers_within_the_limit_and_large_bodies_pass(port: int) -> None:
    body = b"x" * 1_000_000  # the body arrives in the same reads as the headers: it must not count
    request = (
        b"POST /echo HTTP/1.1\r\nHost: x\r\nX-Ok: " + b"a" * 8000 + b"\r\n"
        b"Content-Type: application/octet-stream\r\nContent-Length: %d\r\n\r\n" % len(body)
    ) + body
    second = b"GET /echo HTTP/1.1\r\nHost: x\r\nX-Ok: " + b"b" * 12000 + b"\r\nConnection: close\r\n\r\n"
    with socket.create_connection(("127.0.0.1", port), timeout=10) as sock:
        # two requests on one connection whose headers together exceed the limit: each is judged alone
        sock.sendall(request + second)
        answers = _responses(_receive_all(sock))
    assert [status for status, _ in answers] == [200, 200]
    assert answers[0][1]["body"] == len(body)


def test_the_uvicorn_command_of_docker_names_the_bounded_protocol(monkeypatch: pytest.MonkeyPatch) -> None:
    dockerfile = (REPO / "Dockerfile").read_text()
    compose = (REPO / "docker-compose.yml").read_text()
    name = "gaitlab.platform.http_protocol:BoundedHttpToolsProtocol"
    assert re.search(rf'^CMD \[.*"uvicorn".*"--http", "{re.escape(name)}"', dockerfile, flags=re.M)
    launches = [line for line in compose.splitlines() if "exec uvicorn" in line]
    assert launches
    assert all(f"--http {name}" in line for line in launches)
    protocol = import_from_string(name)
    monkeypatch.setenv("MAX_HEADER_BYTES", "12345")
    get_settings.cache_clear()
    try:
        config = uvicorn.Config(_echo_app(), http=protocol)
        config.load()
        loop = asyncio.new_event_loop()
        instance = config.http_protocol_class(  # type: ignore[call-arg]
            config=config, server_state=ServerState(), app_state={}, _loop=loop
        )
        loop.close()
        assert isinstance(instance, BoundedHttpToolsProtocol)
        assert instance.max_header_bytes == 12345
    finally:
        get_settings.cache_clear()


def test_a_malformed_request_is_answered_in_the_error_shape(port: int) -> None:
    with socket.create_connection(("127.0.0.1", port), timeout=10) as sock:
        sock.sendall(b"POST /echo HTTP/1.1\r\nHost: x\r\nContent-Length: abc\r\n\r\n")
        answer = _receive_all(sock)
    assert b"content-type: application/json" in answer
    assert _responses(answer) == [
        (400, {"error": "bad_request", "detail": "Invalid HTTP request received (malformed HTTP)"})
    ]
