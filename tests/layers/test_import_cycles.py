"""No import cycle among the back end's modules (``backend/gaitlab``, ``backend/gaitcore``).

The graph is read from the sources (an AST walk): every ``import`` and ``from … import`` of a back-end module,
at module level or deferred inside a function (a deferred import is how a cycle is usually hidden), except
those under ``if TYPE_CHECKING:``, which never run. Its strongly connected components (Tarjan) of more than
one module — or a module importing itself — are the cycles.
"""

from __future__ import annotations

import ast
from collections.abc import Iterable, Mapping
from pathlib import Path

BACKEND = Path(__file__).resolve().parents[2] / "backend"
PACKAGES = ("gaitlab", "gaitcore")


def module_files(root: Path = BACKEND) -> dict[str, Path]:
    """Dotted module name → source file, for every module of the back end's packages."""
    out: dict[str, Path] = {}
    for package in PACKAGES:
        for path in sorted((root / package).rglob("*.py")):
            parts = list(path.relative_to(root).with_suffix("").parts)
            if parts[-1] == "__init__":
                parts.pop()
            out[".".join(parts)] = path
    assert out, f"no sources under {root}"
    return out


def _is_type_checking(test: ast.expr) -> bool:
    return (isinstance(test, ast.Name) and test.id == "TYPE_CHECKING") or (
        isinstance(test, ast.Attribute) and test.attr == "TYPE_CHECKING"
    )


def _runtime_imports(tree: ast.AST) -> Iterable[ast.Import | ast.ImportFrom]:
    """The import statements of ``tree`` that run (all but those under ``if TYPE_CHECKING:``)."""
    stack: list[ast.AST] = [tree]
    while stack:
        node = stack.pop()
        if isinstance(node, ast.Import | ast.ImportFrom):
            yield node
        if isinstance(node, ast.If) and _is_type_checking(node.test):
            stack.extend(node.orelse)
            continue
        stack.extend(ast.iter_child_nodes(node))


def _resolve(name: str, modules: Mapping[str, Path]) -> str | None:
    """The longest prefix of dotted ``name`` that is a module of ours (None: not ours)."""
    parts = name.split(".")
    while parts:
        candidate = ".".join(parts)
        if candidate in modules:
            return candidate
        parts.pop()
    return None


def import_graph(modules: Mapping[str, Path]) -> dict[str, set[str]]:
    """Module → the back-end modules it imports."""
    graph: dict[str, set[str]] = {name: set() for name in modules}
    for name, path in modules.items():
        is_package = path.name == "__init__.py"
        for node in _runtime_imports(ast.parse(path.read_text(), str(path))):
            targets: list[str] = []
            if isinstance(node, ast.Import):
                targets = [alias.name for alias in node.names]
            else:
                base = node.module or ""
                if node.level:
                    anchor = name.split(".") if is_package else name.split(".")[:-1]
                    anchor = anchor[: len(anchor) - (node.level - 1)]
                    base = ".".join([*anchor, *([base] if base else [])])
                # ``from pkg import sub`` imports the submodule when there is one, else names of ``pkg``.
                targets = [
                    f"{base}.{alias.name}" if f"{base}.{alias.name}" in modules else base
                    for alias in node.names
                ]
            for target in targets:
                resolved = _resolve(target, modules)
                if resolved is not None:
                    graph[name].add(resolved)
    return graph


def cycles(graph: Mapping[str, Iterable[str]]) -> list[list[str]]:
    """The import cycles of ``graph``: its strongly connected components of more than one node, and the nodes
    with an edge to themselves (Tarjan's algorithm, iterative), each sorted, in sorted order."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    on_stack: set[str] = set()
    stack: list[str] = []
    found: list[list[str]] = []
    counter = 0
    for root in sorted(graph):
        if root in index:
            continue
        work: list[tuple[str, list[str]]] = [(root, sorted(graph.get(root, ())))]
        index[root] = low[root] = counter
        counter += 1
        stack.append(root)
        on_stack.add(root)
        while work:
            node, pending = work[-1]
            if pending:
                succ = pending.pop(0)
                if succ not in index:
                    index[succ] = low[succ] = counter
                    counter += 1
                    stack.append(succ)
                    on_stack.add(succ)
                    work.append((succ, sorted(graph.get(succ, ()))))
                elif succ in on_stack:
                    low[node] = min(low[node], index[succ])
                continue
            work.pop()
            if work:
                parent = work[-1][0]
                low[parent] = min(low[parent], low[node])
            if low[node] == index[node]:
                component: list[str] = []
                while True:
                    member = stack.pop()
                    on_stack.discard(member)
                    component.append(member)
                    if member == node:
                        break
                if len(component) > 1 or node in graph.get(node, ()):
                    found.append(sorted(component))
    return sorted(found)


def test_backend_has_no_import_cycle() -> None:
    modules = module_files()
    graph = import_graph(modules)
    assert sum(len(edges) for edges in graph.values()) > 100, "the import graph is implausibly small"
    assert cycles(graph) == []


def test_the_analysis_service_does_not_import_the_task() -> None:
    # The cycle this test was written for (issue 24): the service deferred the job through the task module.
    # The task runs the job's steps (analyses/job.py); neither the request side nor the job imports the task.
    graph = import_graph(module_files())
    for module in ("service", "results", "job"):
        assert "gaitlab.analyses.tasks" not in graph[f"gaitlab.analyses.{module}"], module
    assert "gaitlab.analyses.job" in graph["gaitlab.analyses.tasks"]
    assert "gaitlab.analyses.service" not in graph["gaitlab.analyses.job"]


def test_cycles_are_found_in_a_synthetic_graph() -> None:
    graph = {
        "a": {"b"},
        "b": {"c"},
        "c": {"a", "d"},  # a → b → c → a
        "d": {"e"},
        "e": set(),
        "f": {"f"},  # imports itself
        "g": {"h"},
        "h": {"g"},  # a pair
        "i": {"a"},  # leads into a cycle, is not in one
    }
    assert cycles(graph) == [["a", "b", "c"], ["f"], ["g", "h"]]
    assert cycles({"a": {"b"}, "b": {"c"}, "c": set()}) == []


def test_a_deferred_import_cycle_is_found_in_sources(tmp_path: Path) -> None:
    # The shape of the old cycle, on disk: a module-level import one way, a function-level one back; an
    # import under ``if TYPE_CHECKING:`` does not count.
    pkg = tmp_path / "gaitlab" / "jobs"
    pkg.mkdir(parents=True)
    (tmp_path / "gaitlab" / "__init__.py").write_text("")
    (pkg / "__init__.py").write_text("")
    (pkg / "service.py").write_text("def create():\n    from gaitlab.jobs.tasks import defer\n    defer()\n")
    (pkg / "tasks.py").write_text("from gaitlab.jobs import service\n\ndef defer():\n    pass\n")
    (pkg / "types.py").write_text(
        "from typing import TYPE_CHECKING\nif TYPE_CHECKING:\n    from gaitlab.jobs import helper\n"
    )
    (pkg / "helper.py").write_text("from . import types\n")
    modules = module_files(tmp_path)
    graph = import_graph(modules)
    assert graph["gaitlab.jobs.helper"] == {"gaitlab.jobs.types"}
    assert cycles(graph) == [["gaitlab.jobs.service", "gaitlab.jobs.tasks"]]


def test_the_job_deferred_by_name_is_the_tasks_own() -> None:
    # An API server never imports the task module now: the job it defers by name (task unknown to its app)
    # must be the row the registered task would write.
    from procrastinate import tasks as procrastinate_tasks

    from gaitlab.analyses import queue, tasks

    unknown = procrastinate_tasks.configure_task(
        name=queue.TASK_NAME, job_manager=queue.app.job_manager, queue=queue.QUEUE, lock="analysis:x"
    )
    registered = tasks.analyze.configure(lock="analysis:x")
    by_name = queue.app.configure_task(queue.TASK_NAME, queue=queue.QUEUE, lock="analysis:x")
    assert unknown.job == registered.job == by_name.job
    assert registered.job.queue == "analyses"
    assert registered.job.task_name == "gaitlab.analyze"
