"""The importers know nothing of HTTP or the database: ``backend/gaitlab/importers`` imports, of the back end,
only itself and the numerical core, and no web, database, validation or job-queue library.

Read from the sources (the AST walk of :mod:`test_import_cycles`), deferred imports included.
"""

from __future__ import annotations

import ast
from pathlib import Path

from test_import_cycles import BACKEND, _runtime_imports, import_graph, module_files

PACKAGE = "gaitlab.importers"
ALLOWED_BACKEND = ("gaitcore", PACKAGE)
BANNED_LIBRARIES = {
    "fastapi", "starlette", "sqlalchemy", "psycopg", "alembic", "procrastinate", "pydantic", "httpx",
    "requests", "uvicorn",
}  # fmt: skip


def _ours(name: str, package: str) -> bool:
    return name == package or name.startswith(package + ".")


def backend_offenders(root: Path = BACKEND) -> list[str]:
    """``module → imported module`` for each back-end import of the importers outside :data:`ALLOWED_BACKEND`."""
    modules = module_files(root)
    graph = import_graph(modules)
    return sorted(
        f"{name} → {target}"
        for name, targets in graph.items()
        if _ours(name, PACKAGE)
        for target in targets
        if not any(_ours(target, allowed) for allowed in ALLOWED_BACKEND)
    )


def library_offenders(root: Path = BACKEND) -> list[str]:
    """``module → library`` for each import of a :data:`BANNED_LIBRARIES` library by the importers."""
    out: list[str] = []
    for name, path in module_files(root).items():
        if not _ours(name, PACKAGE):
            continue
        for node in _runtime_imports(ast.parse(path.read_text(), str(path))):
            names = (
                [alias.name for alias in node.names]
                if isinstance(node, ast.Import)
                else [node.module or ""]
                if node.level == 0
                else []
            )
            out += [f"{name} → {n}" for n in names if n.split(".")[0] in BANNED_LIBRARIES]
    return sorted(out)


def test_importers_import_only_themselves_and_the_core() -> None:
    modules = module_files()
    assert sum(_ours(name, PACKAGE) for name in modules) >= 10, "the importers package is missing"
    assert backend_offenders() == []


def test_importers_import_no_web_or_database_library() -> None:
    assert library_offenders() == []


def test_the_rules_catch_a_web_import(tmp_path: Path) -> None:
    # The check bites: an importer module reaching into the web domain (deferred) and one importing SQLAlchemy.
    pkg = tmp_path / "gaitlab" / "importers"
    pkg.mkdir(parents=True)
    (tmp_path / "gaitlab" / "__init__.py").write_text("")
    (tmp_path / "gaitlab" / "recordings").mkdir()
    (tmp_path / "gaitlab" / "recordings" / "__init__.py").write_text("")
    (tmp_path / "gaitlab" / "recordings" / "storage.py").write_text("")
    (tmp_path / "gaitcore").mkdir()
    (tmp_path / "gaitcore" / "__init__.py").write_text("")
    (pkg / "__init__.py").write_text("from gaitlab.importers import load\n")
    (pkg / "load.py").write_text("import gaitcore\n\ndef f():\n    from gaitlab.recordings import storage\n")
    (pkg / "tables.py").write_text("from sqlalchemy import text\nimport numpy\n")
    assert backend_offenders(tmp_path) == ["gaitlab.importers.load → gaitlab.recordings.storage"]
    assert library_offenders(tmp_path) == ["gaitlab.importers.tables → sqlalchemy"]
