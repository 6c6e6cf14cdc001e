"""The access log holds no patient data: an upload's file name (in the query string, as the web app sends it)
often names the patient, so the log keeps only the values of known non-text parameters. Runs the Docker
image's server command (``gaitlab serve``) as a real process on a free port; no database is needed."""

from __future__ import annotations

import json
import os
import socket
import subprocess
import sys
import time
import urllib.error
import urllib.request
import uuid
from pathlib import Path

import pytest

from gaitlab.platform.access_log import redact_query

REPO = Path(__file__).resolve().parents[2]

pytestmark = pytest.mark.timeout(90)


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


def test_the_served_access_log_has_no_file_name_nor_unknown_query_text(tmp_path: Path) -> None:
    line = next(x for x in (REPO / "Dockerfile").read_text().splitlines() if x.startswith("CMD "))
    command: list[str] = json.loads(line[4:])
    port = _free_port()
    command[command.index("--host") + 1] = "127.0.0.1"
    command[command.index("--port") + 1] = str(port)
    env = {**os.environ, "LOG_LEVEL": "info"}
    env.pop("DATABASE_URL", None)
    out = (tmp_path / "server.log").open("wb")
    server = subprocess.Popen(
        [sys.executable, "-c", "from gaitlab.cli import entry; entry()", *command[1:]],
        env=env,
        stdout=out,
        stderr=subprocess.STDOUT,
    )
    try:
        deadline = time.monotonic() + 60
        while True:
            assert server.poll() is None, (tmp_path / "server.log").read_text()
            try:
                with socket.create_connection(("127.0.0.1", port), timeout=1):
                    break
            except OSError:
                assert time.monotonic() < deadline, "server did not start"
                time.sleep(0.1)
        visit = uuid.uuid4()
        query = "filename=Mueller_Hans_1948-11-02.csv&analyze=true&method=best&sensors=4"
        upload = urllib.request.Request(
            f"http://127.0.0.1:{port}/api/v1/visits/{visit}/recordings?{query}", data=b"x", method="POST"
        )
        search = f"http://127.0.0.1:{port}/api/v1/patients?q=Jane%20Doe&limit=5"
        for request in (upload, search):
            with pytest.raises(urllib.error.HTTPError):  # not signed in: 401 (403 without a CSRF header)
                urllib.request.urlopen(request, timeout=10)
        time.sleep(0.5)
    finally:
        server.terminate()
        server.wait(timeout=20)
        out.close()
    log = (tmp_path / "server.log").read_text()
    assert f"/api/v1/visits/{visit}/recordings?" in log, log  # the request is logged …
    for text in ("Mueller", "Hans", "1948", "Jane", "Doe"):
        assert text not in log, log
    # … with the parameters' names, and the values of the flags and choices
    assert "filename=…&analyze=true&method=best&sensors=4" in log, log
    assert "/api/v1/patients?q=…&limit=5" in log, log


def test_redact_query_keeps_the_path_and_known_values() -> None:
    assert redact_query("/api/v1/patients") == "/api/v1/patients"
    assert redact_query("/api/v1/audit?patient_id=7d0c&limit=50") == "/api/v1/audit?patient_id=7d0c&limit=50"
    assert redact_query("/x?filename=Doe%2C%20Jane.csv&thigh=left") == "/x?filename=…&thigh=left"
    assert redact_query("/x?filename") == "/x?filename=…"
