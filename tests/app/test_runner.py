"""`gaitlab run` stops its worker and its embedded PostgreSQL on SIGTERM (systemd, `docker stop`, `timeout`)."""

from __future__ import annotations

import os
import signal
import socket
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import pytest

pytestmark = pytest.mark.timeout(180)


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


def _start(var_dir: Path) -> tuple[subprocess.Popen[str], list[str]]:
    env = {
        **{k: v for k, v in os.environ.items() if k not in ("DATABASE_URL", "DATABASE_MIGRATION_URL")},
        "VAR_DIR": str(var_dir),
        "PORT": str(_free_port()),
        "EMBEDDED_PG_PORT": str(_free_port()),
    }
    proc = subprocess.Popen(
        [sys.executable, "-c", "import sys; from gaitlab.cli import main; sys.exit(main(['run']))"],
        env=env,
        stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT,
        text=True,
    )
    return proc, []


def _read_until(proc: subprocess.Popen[str], lines: list[str], marker: str, timeout_s: float) -> None:
    assert proc.stdout is not None
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        line = proc.stdout.readline()
        if not line:
            break
        lines.append(line)
        if marker in line:
            return
    pytest.fail(f"{marker!r} not printed; output:\n{''.join(lines)}")


def _postmaster_running(var_dir: Path) -> bool:
    return (var_dir / "postgres" / "postmaster.pid").exists()


@pytest.mark.parametrize("when", ["during start-up", "while serving"])
def test_sigterm_stops_the_embedded_database(when: str) -> None:
    # Not pytest's tmp_path: as root the cluster runs as `postgres`, which must reach its directory.
    with tempfile.TemporaryDirectory(prefix="gaitlab-run-") as tmp:
        var_dir = Path(tmp)
        var_dir.chmod(0o755)
        _sigterm(var_dir, when)


def _sigterm(var_dir: Path, when: str) -> None:
    proc, lines = _start(var_dir)
    try:
        marker = "applying migrations" if when == "during start-up" else "serving http://"
        _read_until(proc, lines, marker, 120)
        assert _postmaster_running(var_dir)
        proc.send_signal(signal.SIGTERM)
        out, _ = proc.communicate(timeout=60)
        lines.append(out)
    finally:
        if proc.poll() is None:
            proc.kill()
    text = "".join(lines)
    assert "embedded PostgreSQL stopped" in text, text
    assert not _postmaster_running(var_dir), text
