"""The server bounds the request line and headers (MAX_HEADER_BYTES): an endless header block is refused while
it arrives instead of being held in memory (the probe saw one anonymous connection with a 300 MB header grow
the server from 301 MB to 859 MB resident). Runs the real server process with the command line of the Docker
image (``gaitlab serve``) on a free port; no database is needed."""

from __future__ import annotations

import contextlib
import json
import os
import re
import shlex
import socket
import subprocess
import sys
import time
from collections.abc import Iterator
from pathlib import Path

import pytest
import uvicorn
import yaml
from fastapi import FastAPI
from uvicorn.protocols.http.h11_impl import H11Protocol

from gaitlab.cli import _cmd_serve, build_parser
from gaitlab.config import Settings
from gaitlab.platform.runner import server_config

REPO = Path(__file__).resolve().parents[2]
LIMIT = 16 * 1024

pytestmark = pytest.mark.timeout(90)


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


def _docker_command() -> list[str]:
    """The Dockerfile's CMD (JSON exec form)."""
    line = next(x for x in (REPO / "Dockerfile").read_text().splitlines() if x.startswith("CMD "))
    command: list[str] = json.loads(line[4:])
    return command


def _with(command: list[str], option: str, value: str) -> list[str]:
    out = list(command)
    out[out.index(option) + 1] = value
    return out


@pytest.fixture(scope="module")
def port() -> Iterator[int]:
    """The Docker image's server command, run for real on loopback with MAX_HEADER_BYTES = 16 KiB."""
    port = _free_port()
    command = _with(_with(_docker_command(), "--host", "127.0.0.1"), "--port", str(port))
    assert command[0] == "gaitlab"
    env = {**os.environ, "MAX_HEADER_BYTES": str(LIMIT), "LOG_LEVEL": "warning"}
    env.pop("DATABASE_URL", None)
    # the `gaitlab` console script of this checkout (`entry`), with the Dockerfile's arguments
    server = subprocess.Popen(
        [sys.executable, "-c", "from gaitlab.cli import entry; entry()", *command[1:]],
        env=env,
        stderr=subprocess.PIPE,
    )
    try:
        deadline = time.monotonic() + 60
        while True:
            assert server.poll() is None, server.stderr.read().decode() if server.stderr else "server ended"
            try:
                with socket.create_connection(("127.0.0.1", port), timeout=1):
                    break
            except OSError:
                assert time.monotonic() < deadline, "server did not start"
                time.sleep(0.1)
        yield port
    finally:
        server.terminate()
        server.wait(15)


def _receive_all(sock: socket.socket) -> bytes:
    out = b""
    with contextlib.suppress(ConnectionResetError):
        while data := sock.recv(65536):
            out += data
    return out


def _responses(raw: bytes) -> list[tuple[int, bytes, bytes]]:
    """(status, head, body) of each response in ``raw`` (content-length or chunked framing)."""
    out = []
    while raw:
        head, _, rest = raw.partition(b"\r\n\r\n")
        status = int(head.split(b" ", 2)[1])
        length = re.search(rb"content-length: (\d+)", head, flags=re.I)
        if length is not None:
            body, raw = rest[: int(length.group(1))], rest[int(length.group(1)) :]
        else:  # chunked (uvicorn's plain-text 400) or until close
            body, raw = rest, b""
        out.append((status, head, body))
    return out


def test_an_endless_header_block_is_refused_while_it_arrives(port: int) -> None:
    sent = 0
    with socket.create_connection(("127.0.0.1", port), timeout=10) as sock:
        sock.sendall(b"GET /api/openapi.json HTTP/1.1\r\nHost: x\r\nX-Big: ")
        with contextlib.suppress(BrokenPipeError, ConnectionResetError):
            while sent < 64 * LIMIT:  # never finished: no blank line is ever sent
                sock.sendall(b"a" * 1024)
                sent += 1024
                time.sleep(0.001)
        answer = _receive_all(sock)
    # The server closed the connection soon after the limit (what it buffered is bounded by it) ...
    assert sent < 8 * LIMIT
    # ... with uvicorn's own answer to an unparsable request (h11: "receive buffer too long").
    assert [status for status, _, _ in _responses(answer)] == [400]


def test_a_complete_block_over_the_limit_is_refused_in_the_error_shape(port: int) -> None:
    headers = b"".join(b"X-%d: %s\r\n" % (i, b"v" * 20) for i in range(700))  # ≈ 19 kB of small headers
    with socket.create_connection(("127.0.0.1", port), timeout=10) as sock:
        with contextlib.suppress(BrokenPipeError, ConnectionResetError):
            sock.sendall(b"GET /api/openapi.json HTTP/1.1\r\nHost: x\r\n" + headers + b"\r\n")
        answers = _responses(_receive_all(sock))
    assert len(answers) == 1
    status, head, body = answers[0]
    if status == 400:  # the kernel split the block and h11 saw an unfinished one over the limit
        return
    assert status == 431
    assert b"content-type: application/json" in head.lower()
    assert json.loads(body) == {
        "error": "request_header_fields_too_large",
        "detail": f"the request line and headers are over the limit of {LIMIT} bytes",
    }


def test_headers_within_the_limit_and_large_bodies_pass(port: int) -> None:
    body = b"x" * 900_000  # the body arrives in the same reads as the headers: it must not count
    first = (
        b"POST /api/openapi.json HTTP/1.1\r\nHost: x\r\nX-Ok: " + b"a" * 8000 + b"\r\n"
        b"Content-Type: application/octet-stream\r\nContent-Length: %d\r\n\r\n" % len(body)
    ) + body
    second = (
        b"GET /api/openapi.json HTTP/1.1\r\nHost: x\r\nX-Ok: "
        + b"b" * 12000
        + b"\r\nConnection: close\r\n\r\n"
    )
    with socket.create_connection(("127.0.0.1", port), timeout=10) as sock:
        # two requests on one connection whose headers together exceed the limit: each is judged alone
        sock.sendall(first + second)
        answers = _responses(_receive_all(sock))
    # the POST reached the app (its body read whole by the body limit): the route only answers GET
    assert [status for status, _, _ in answers] == [405, 200]
    assert "paths" in json.loads(answers[1][2])


def test_a_malformed_request_is_refused(port: int) -> None:
    with socket.create_connection(("127.0.0.1", port), timeout=10) as sock:
        sock.sendall(b"POST /api/openapi.json HTTP/1.1\r\nHost: x\r\nContent-Length: abc\r\n\r\n")
        answer = _receive_all(sock)
    assert [status for status, _, _ in _responses(answer)] == [400]


def test_the_server_configuration_bounds_the_header_block() -> None:
    config = server_config(Settings(max_header_bytes=12345), FastAPI())
    config.load()
    assert config.http_protocol_class is H11Protocol
    assert config.h11_max_incomplete_event_size == 12345
    assert uvicorn.__version__.startswith("0.58.")  # the range pinned in pyproject.toml, tested here


def test_docker_and_compose_run_gaitlab_serve() -> None:
    command = _docker_command()
    args = build_parser().parse_args(command[1:])
    assert command[0] == "gaitlab"
    assert args.func is _cmd_serve
    assert (args.host, args.port) == ("0.0.0.0", 8000)
    api = yaml.safe_load((REPO / "docker-compose.yml").read_text())["services"]["api"]
    compose = api["command"]
    compose = shlex.split(compose) if isinstance(compose, str) else compose
    assert compose == command
