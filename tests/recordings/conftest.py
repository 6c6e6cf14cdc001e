"""Fixtures for the recording-import tests: synthetic files in tmp_path and the shared real data."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

HEADER = "location,time_s,acc_x_mps2,acc_y_mps2,acc_z_mps2,gyr_x_dps,gyr_y_dps,gyr_z_dps"
LOCS = ("left_shank", "right_shank", "left_thigh", "right_thigh")


def walking_like(n: int, fs: float, seed: int = 0) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Time (s), acc (m/s², ≈ gravity on y + swing) and gyro (°/s) for a plausible leg sensor."""
    rng = np.random.default_rng(seed)
    t = np.arange(n) / fs
    acc = np.column_stack(
        [2.0 * np.sin(2 * np.pi * t), 9.81 + 1.5 * np.cos(2 * np.pi * t), 0.3 * rng.standard_normal(n)]
    )
    gyr = np.column_stack(
        [10 * rng.standard_normal(n), 5 * rng.standard_normal(n), 150 * np.sin(2 * np.pi * t)]
    )
    return t, acc, gyr


def canonical_text(
    n: int = 500,
    fs: float = 100.0,
    locs: tuple[str, ...] = LOCS,
    header: str = HEADER,
    acc_scale: float = 1.0,
) -> str:
    """A canonical CSV with interleaved rows and a small per-sensor time offset."""
    lines = [header]
    data = {loc: walking_like(n, fs, k) for k, loc in enumerate(locs)}
    for i in range(n):
        for k, loc in enumerate(locs):
            t, a, g = data[loc]
            lines.append(
                f"{loc},{t[i] + 0.001 * k:.4f},{a[i, 0] * acc_scale:.5f},{a[i, 1] * acc_scale:.5f},"
                f"{a[i, 2] * acc_scale:.5f},{g[i, 0]:.4f},{g[i, 1]:.4f},{g[i, 2]:.4f}"
            )
    return "\n".join(lines) + "\n"


@pytest.fixture
def canonical_file(tmp_path: Path) -> Path:
    p = tmp_path / "rec.csv"
    p.write_text(canonical_text())
    return p


@pytest.fixture
def shared_data() -> Path:
    d = (Path(__file__).resolve().parents[2] / ".." / "shared" / "data").resolve()
    if not d.is_dir():
        pytest.skip(f"shared real data not available at {d}")
    return d
