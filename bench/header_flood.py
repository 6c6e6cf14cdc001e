"""Endless header (review finding 1): what does one unfinished 300 MB header block cost the server?

Starts the real app in a child process as ``gaitlab serve`` / ``gaitlab run`` serve it
(``gaitlab.platform.runner.server_config``; no database is needed: the request never completes), reads its
resident memory (``/proc/PID/status``: VmRSS, and VmHWM = the peak), sends ``GET /api/health`` with one
header whose value never ends (``--mb`` megabytes in 64 KiB writes, no blank line), and reads the memory
again after the server has closed the connection (or the whole block was sent). Prints what the server
answered. ``--server httptools`` runs uvicorn's httptools protocol without any bound instead (the probe's
reference). Linux only (``/proc``).

    .venv/bin/python bench/header_flood.py                      # as configured (MAX_HEADER_BYTES, 64 KiB)
    .venv/bin/python bench/header_flood.py --server httptools   # no bound: the behaviour the probe saw
"""

from __future__ import annotations

import argparse
import os
import socket
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
HOST = "127.0.0.1"
CHUNK = b"a" * 65536

SERVERS = {
    "app": """
import uvicorn
from gaitlab.app import create_app
from gaitlab.config import Settings
from gaitlab.platform.runner import server_config
settings = Settings()
uvicorn.Server(server_config(settings, create_app(settings))).run()
""",
    "httptools": """
import uvicorn
from gaitlab.app import create_app
from gaitlab.config import Settings
settings = Settings()
uvicorn.run(create_app(settings), host=settings.host, port=settings.port, log_level="warning",
            http="httptools", proxy_headers=False)
""",
}


def _memory_mb(pid: int) -> dict[str, float]:
    out = {}
    for line in Path(f"/proc/{pid}/status").read_text().splitlines():
        key, _, value = line.partition(":")
        if key in ("VmRSS", "VmHWM"):
            out[key] = int(value.split()[0]) / 1024
    return out


def _free_port() -> int:
    with socket.socket() as s:
        s.bind((HOST, 0))
        return int(s.getsockname()[1])


def main() -> int:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("--server", choices=sorted(SERVERS), default="app")
    parser.add_argument("--mb", type=int, default=300, help="size of the unfinished header, MB")
    parser.add_argument(
        "--backend", default=str(ROOT / "backend"), help="backend folder to import gaitlab from"
    )
    args = parser.parse_args()
    port = _free_port()
    env = {**os.environ, "HOST": HOST, "PORT": str(port), "LOG_LEVEL": "warning", "PYTHONPATH": args.backend}
    server = subprocess.Popen([sys.executable, "-c", SERVERS[args.server]], env=env, cwd=ROOT)
    try:
        deadline = time.monotonic() + 60
        while True:
            try:
                with socket.create_connection((HOST, port), timeout=1) as sock:
                    sock.sendall(b"GET /api/openapi.json HTTP/1.1\r\nHost: x\r\nConnection: close\r\n\r\n")
                    while sock.recv(65536):
                        pass
                break
            except OSError:
                if time.monotonic() > deadline or server.poll() is not None:
                    raise SystemExit("the server did not start") from None
                time.sleep(0.2)
        time.sleep(1.0)
        before = _memory_mb(server.pid)
        sent = 0
        answer = b""
        t0 = time.perf_counter()
        with socket.create_connection((HOST, port), timeout=30) as sock:
            sock.sendall(b"GET /api/health HTTP/1.1\r\nHost: x\r\nX-Big: ")
            try:
                while sent < args.mb * 1_000_000:
                    sock.sendall(CHUNK)
                    sent += len(CHUNK)
            except (BrokenPipeError, ConnectionResetError):
                pass
            try:
                sock.settimeout(5)
                while data := sock.recv(65536):
                    answer += data
            except (TimeoutError, ConnectionResetError):
                pass
        elapsed = time.perf_counter() - t0
        time.sleep(1.0)
        after = _memory_mb(server.pid)
        head = answer.split(b"\r\n\r\n", 1)
        print(f"server: {args.server}   backend: {args.backend}")
        print(f"sent {sent / 1e6:.1f} MB of header in {elapsed:.1f} s before the connection ended")
        print(f"answer: {head[0].splitlines()[0].decode() if answer else '(none)'}")
        if len(head) == 2:
            print(f"  headers: {b' | '.join(head[0].splitlines()[1:]).decode()}")
            print(f"  body: {head[1][:200].decode(errors='replace')}")
        print(
            f"resident memory: before {before['VmRSS']:.0f} MB, peak {after['VmHWM']:.0f} MB, "
            f"after {after['VmRSS']:.0f} MB"
        )
    finally:
        server.terminate()
        server.wait(10)
    return 0


if __name__ == "__main__":
    sys.exit(main())
