"""docs/architecture.md names real files and functions: a hop that no longer exists fails here."""

from __future__ import annotations

import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
DOC = ROOT / "docs" / "architecture.md"
SEARCHED = [ROOT / "backend", ROOT / "frontend" / "src"]
HOP = re.compile(r"`([\w./-]+\.(?:py|tsx?)): ([A-Za-z_][\w.]*)`")


def _files_ending_with(tail: str) -> list[Path]:
    name = tail.rsplit("/", 1)[-1]
    return [
        path
        for base in SEARCHED
        for path in base.rglob(name)
        if path.as_posix().endswith("/" + tail) and "node_modules" not in path.parts
    ]


def _defines(path: Path, name: str) -> bool:
    text = path.read_text(encoding="utf-8")
    last = name.split(".")[-1]
    patterns = [
        rf"^\s*(?:async\s+)?def {last}\b",
        rf"^\s*class {last}\b",
        rf"^export (?:async )?function {last}\b",
        rf"^export (?:const|class) {last}\b",
        rf"^(?:async )?function {last}\b",
    ]
    return any(re.search(p, text, re.MULTILINE) for p in patterns)


def test_every_hop_names_an_existing_file_and_function() -> None:
    hops = HOP.findall(DOC.read_text(encoding="utf-8"))
    assert len(hops) >= 20, "the hop list is the document's point"
    missing = []
    for tail, name in hops:
        files = _files_ending_with(tail)
        if not files:
            missing.append(f"{tail} (no such file)")
        elif not any(_defines(f, name) for f in files):
            missing.append(f"{tail}: {name} (not defined there)")
    assert not missing, "docs/architecture.md names what is not there: " + "; ".join(missing)
