"""Start-up: the objects loaded at start are frozen out of the garbage collector's generations."""

from __future__ import annotations

import gc

from fastapi import FastAPI
from fastapi.testclient import TestClient


def test_startup_freezes_the_long_lived_objects(app: FastAPI) -> None:
    gc.unfreeze()
    assert gc.get_freeze_count() == 0
    try:
        with TestClient(app, base_url="https://testserver") as client:  # runs the lifespan
            assert gc.get_freeze_count() > 10_000
            assert client.get("/api/health").status_code in (200, 503)
    finally:
        gc.unfreeze()
