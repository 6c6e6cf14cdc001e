"""The numerical core stays pure: no web, database or HTTP imports and no file I/O."""

from __future__ import annotations

import ast
import subprocess
import sys
from pathlib import Path

CORE = Path(__file__).resolve().parents[2] / "backend" / "gaitcore"
BANNED_MODULES = {
    "fastapi", "starlette", "sqlalchemy", "psycopg", "alembic", "procrastinate", "pydantic",
    "httpx", "requests", "urllib", "h5py", "pathlib", "shutil", "gaitlab", "pandas",
}  # fmt: skip
BANNED_CALLS = {"open", "loadtxt", "genfromtxt", "load", "save", "savez", "fromfile", "tofile", "read_csv"}


def _core_files() -> list[Path]:
    files = sorted(CORE.rglob("*.py"))
    assert files, f"no sources under {CORE}"
    return files


def test_core_imports_nothing_banned() -> None:
    offenders = []
    for path in _core_files():
        for node in ast.walk(ast.parse(path.read_text(), str(path))):
            names: list[str] = []
            if isinstance(node, ast.Import):
                names = [a.name for a in node.names]
            elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
                names = [node.module]
            offenders += [f"{path.name}: {n}" for n in names if n.split(".")[0] in BANNED_MODULES]
    assert offenders == []


def test_core_opens_no_files() -> None:
    offenders = []
    for path in _core_files():
        for node in ast.walk(ast.parse(path.read_text(), str(path))):
            if isinstance(node, ast.Call):
                func = node.func
                name = (
                    func.id
                    if isinstance(func, ast.Name)
                    else func.attr
                    if isinstance(func, ast.Attribute)
                    else ""
                )
                if name in BANNED_CALLS:
                    offenders.append(f"{path.name}:{node.lineno}: {name}()")
    assert offenders == []


def test_ruff_rule_rejects_a_banned_import() -> None:
    # The nested ruff config is what stops a banned import at lint time; prove it bites (code on stdin,
    # named as if it lived in the core, so the core's config applies).
    proc = subprocess.run(
        [
            sys.executable,
            "-m",
            "ruff",
            "check",
            "--no-cache",
            "--stdin-filename",
            str(CORE / "_probe.py"),
            "-",
        ],
        input="import sqlalchemy\n\nprint(sqlalchemy)\n",
        capture_output=True,
        text=True,
        cwd=CORE.parents[1],
    )
    assert proc.returncode != 0
    assert "TID251" in proc.stdout
    assert "sqlalchemy" in proc.stdout
