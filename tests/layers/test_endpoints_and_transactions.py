"""Two layering rules of the back end, checked on the source (AST), like the query check beside it.

* Only :mod:`gaitlab.db` commits or rolls back the request's session (:func:`gaitlab.db.get_session`, and
  :func:`gaitlab.db.record_after_rollback` for the record of a refused request). The two start-up scripts
  that run outside any request (the seed and the role setup) are the only other ``commit()`` calls.
* Endpoint modules (those that make an ``APIRouter``) hold HTTP only: they import no repository (they call
  services) and define no pydantic model (those live in the domain's ``schemas.py``).
"""

from __future__ import annotations

import ast
import textwrap
from pathlib import Path

APP = Path(__file__).resolve().parents[2] / "backend" / "gaitlab"
TRANSACTION_CALLS = {"commit", "rollback"}
OUTSIDE_REQUESTS = {"platform/runner.py": {"commit"}, "platform/db_roles.py": {"commit"}}
"""Start-up scripts with connections of their own (the seed, the database roles): no request involved."""


def transaction_calls(source: str) -> list[str]:
    """``line: receiver.method()`` of every ``.commit()`` / ``.rollback()`` call in ``source``."""
    return [
        f"{node.lineno}: {ast.unparse(node.func)}()"
        for node in ast.walk(ast.parse(source))
        if isinstance(node, ast.Call)
        and isinstance(node.func, ast.Attribute)
        and node.func.attr in TRANSACTION_CALLS
    ]


def endpoint_offences(source: str) -> list[str]:
    """In a module that makes an ``APIRouter``: imports of a repository and pydantic model classes."""
    tree = ast.parse(source)
    makes_router = any(
        isinstance(node, ast.Call) and ast.unparse(node.func).endswith("APIRouter") for node in ast.walk(tree)
    )
    if not makes_router:
        return []
    found: list[str] = []
    models = {"BaseModel", "pydantic.BaseModel", "RootModel"}
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom):
            module = node.module or ""
            if module.endswith(".repository") or any(a.name == "repository" for a in node.names):
                found.append(f"{node.lineno}: from {module} import {', '.join(a.name for a in node.names)}")
        elif isinstance(node, ast.Import):
            found += [f"{node.lineno}: import {a.name}" for a in node.names if a.name.endswith(".repository")]
        elif isinstance(node, ast.ClassDef) and {ast.unparse(b) for b in node.bases} & models:
            models.add(node.name)  # a model, or a subclass of one made here
            found.append(f"{node.lineno}: class {node.name}")
    return found


def _modules() -> list[Path]:
    files = sorted(APP.rglob("*.py"))
    assert len(files) > 50, f"implausibly few modules under {APP}"
    return files


def test_only_the_db_module_commits_or_rolls_back() -> None:
    offenders = []
    for path in _modules():
        name = path.relative_to(APP).as_posix()
        if name == "db.py":
            continue
        allowed = OUTSIDE_REQUESTS.get(name, set())
        offenders += [
            f"{name}:{call}"
            for call in transaction_calls(path.read_text())
            if call.rsplit(".", 1)[-1].removesuffix("()") not in allowed
        ]
    assert offenders == []


def test_endpoint_modules_call_services_and_define_no_models() -> None:
    endpoint_modules = [p for p in _modules() if "APIRouter(" in p.read_text()]
    assert len(endpoint_modules) > 10, "implausibly few endpoint modules"
    offenders = [
        f"{path.relative_to(APP)}:{offence}"
        for path in endpoint_modules
        for offence in endpoint_offences(path.read_text())
    ]
    assert offenders == []


def test_the_checks_find_what_they_look_for() -> None:
    assert transaction_calls(
        textwrap.dedent(
            """
            def f(session, conn):
                session.rollback()
                conn.commit()
            """
        )
    ) == ["3: session.rollback()", "4: conn.commit()"]
    assert endpoint_offences(
        textwrap.dedent(
            """
            from pydantic import BaseModel
            from gaitlab.users import repository, service
            import gaitlab.audit.repository
            router = APIRouter()
            class PushOut(BaseModel):
                n: int
            class Created(PushOut): ...
            class FhirResponse(Response): ...
            """
        )
    ) == [
        "3: from gaitlab.users import repository, service",
        "4: import gaitlab.audit.repository",
        "6: class PushOut",
        "8: class Created",
    ]
    # A module without a router (a service, the schemas) may do both.
    assert endpoint_offences("from gaitlab.users import repository\nclass A(BaseModel): ...\n") == []
