"""Only repositories query: no endpoint, service or dependency module of the app builds or runs a query.

An AST check, like the core's purity test: in ``backend/gaitlab/**/{endpoints,service,dependencies}.py`` no
query builder is imported from SQLAlchemy (``select``, ``insert``, ``update``, ``delete``, ``text``, … — nor
the ``sqlalchemy`` module itself, which would reach them as attributes) and no session or connection is asked
to run one (``.execute``, ``.scalars``, ``.scalar``, ``.query``; ``.get`` on a session, and in endpoints
``.add``/``.delete``/``.merge``/``.refresh`` too). Those live in the package's ``repository.py`` (the raw
store, :mod:`gaitlab.recordings.storage`, is the ``raw_blob`` table's repository).
"""

from __future__ import annotations

import ast
import textwrap
from pathlib import Path

APP = Path(__file__).resolve().parents[2] / "backend" / "gaitlab"
CHECKED = ("endpoints.py", "service.py", "dependencies.py")
QUERY_BUILDERS = {
    "select", "insert", "update", "delete", "text", "func", "exists", "union", "union_all", "literal_column",
    "table", "column", "distinct_on", "Select", "Insert", "Update", "Delete",
}  # fmt: skip
RUNS_A_QUERY = {"execute", "scalars", "scalar", "query", "exec_driver_sql"}
SESSION_ONLY = {"get"}
ENDPOINT_WRITES = {"add", "add_all", "delete", "merge", "refresh"}


def _session_names(tree: ast.AST) -> set[str]:
    """Names that hold a session or connection: parameters annotated ``…Session…``/``…Connection…``, the
    targets of ``with units() as x`` / ``with engine.connect() as x``, and any name containing "session"."""
    names: set[str] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.arg) and node.annotation is not None:
            annotation = ast.unparse(node.annotation)
            if "Session" in annotation or "Connection" in annotation:
                names.add(node.arg)
        elif isinstance(node, ast.withitem) and isinstance(node.optional_vars, ast.Name):
            call = node.context_expr
            if isinstance(call, ast.Call) and any(
                key in ast.unparse(call.func) for key in ("units", "connect", "begin", "Session")
            ):
                names.add(node.optional_vars.id)
        elif isinstance(node, ast.Name) and "session" in node.id.lower():
            names.add(node.id)
    return names


def query_offences(source: str, filename: str = "service.py") -> list[str]:
    """Where ``source`` (a module named ``filename``) builds or runs a query, as ``line: what``."""
    tree = ast.parse(source, filename)
    sessions = _session_names(tree)
    endpoint = Path(filename).name == "endpoints.py"
    found: list[str] = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            found += [f"{node.lineno}: import {a.name}" for a in node.names if a.name == "sqlalchemy"]
        elif isinstance(node, ast.ImportFrom) and (node.module or "").split(".")[0] == "sqlalchemy":
            found += [
                f"{node.lineno}: from {node.module} import {a.name}"
                for a in node.names
                if a.name in QUERY_BUILDERS
            ]
        elif isinstance(node, ast.Call) and isinstance(node.func, ast.Attribute):
            method, receiver = node.func.attr, node.func.value
            on_session = isinstance(receiver, ast.Name) and receiver.id in sessions
            if (
                method in RUNS_A_QUERY
                or (on_session and method in SESSION_ONLY)
                or (endpoint and on_session and method in ENDPOINT_WRITES)
            ):
                found.append(f"{node.lineno}: {ast.unparse(node.func)}()")
    return sorted(found, key=lambda item: int(item.split(":")[0]))


def _checked_files() -> list[Path]:
    files = sorted(p for p in APP.rglob("*.py") if p.name in CHECKED)
    assert len(files) > 20, f"implausibly few endpoint/service modules under {APP}"
    return files


def test_endpoints_services_and_dependencies_build_no_query() -> None:
    offenders = [
        f"{path.relative_to(APP)}:{offence}"
        for path in _checked_files()
        for offence in query_offences(path.read_text(), path.name)
    ]
    assert offenders == []


def test_every_query_run_outside_them_is_in_a_repository() -> None:
    # The other side of the rule, for the packages the issue named: their queries moved to repository.py.
    moved = ["auth/oauth.py", "auth/throttle.py", "audit/throttle.py", "platform/seed.py"]
    offenders = [f"{name}:{o}" for name in moved for o in query_offences((APP / name).read_text(), name)]
    assert offenders == []


def _check(code: str, filename: str = "service.py") -> list[str]:
    return query_offences(textwrap.dedent(code), filename)


def test_the_check_finds_queries() -> None:
    assert _check("from sqlalchemy import select\n") == ["1: from sqlalchemy import select"]
    assert _check("from sqlalchemy.dialects.postgresql import insert\n") == [
        "1: from sqlalchemy.dialects.postgresql import insert"
    ]
    assert _check("import sqlalchemy as sa\n") == ["1: import sqlalchemy"]
    assert _check(
        """
        def f(session, units, stmt):
            session.execute(stmt)
            with units() as own:
                own.scalars(stmt).all()
                own.get(Model, 1)
            return session.scalar(stmt)
        """
    ) == ["3: session.execute()", "5: own.scalars()", "6: own.get()", "7: session.scalar()"]
    assert _check(
        """
        def create(body, db: SessionDep):
            db.add(Model())
            db.refresh(model)
        """,
        "endpoints.py",
    ) == ["3: db.add()", "4: db.refresh()"]


def test_the_check_lets_the_rest_be() -> None:
    assert (
        _check(
            """
            from sqlalchemy import Engine
            from sqlalchemy.exc import IntegrityError
            from sqlalchemy.orm import Session

            def f(session: Session, params: dict[str, int]) -> int:
                session.add(Model())  # a service may add what it made (the repository queries)
                session.flush()
                return params.get("a", 0) + repository.count(session)
            """
        )
        == []
    )
