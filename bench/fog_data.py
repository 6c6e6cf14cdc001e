"""The freezing-of-gait trials and healthy walks the FoG bench and its training script read (never copied).

- ``pd-fog-apdm``: 15 trials of pt5, pt6, pt7 (128 Hz, m/s² and rad/s, ``freeze_label``), shanks
  ``ankle_l``/``ankle_r`` (and the feet, ``foot_l``/``foot_r``: ``foot_signals``);
- healthy walking without freezing: HuGaDB's walking files (int16 counts by column position, ±2 g and
  ±2000 deg/s, the nominal 58 Hz the product's importer assumes) and the TRIPOD treadmill walk's shank Physilog
  CSVs (``LS``/``RS``: deg/s and g; no Physilog importer in the product yet).

Read directly with the standard library and numpy (the layouts are fixed; ``docs/formats.md`` and the
shared data's README give them), so the bench depends only on the files and the core.
"""

from __future__ import annotations

import csv
import gzip
import io
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from gaitcore.conventions import G_MPS2
from gaitcore.fog import FogConfig, window_centres_s

DATA = Path(__file__).resolve().parents[1] / ".." / "shared" / "data"
FloatArray = np.ndarray
HUGADB_RATE_HZ = 58.0


@dataclass(frozen=True)
class Trial:
    """One recording: both shanks (acc m/s², gyr rad/s, own axes), its rate and per-sample labels (None:
    a healthy walk, no freezing)."""

    name: str
    patient: str
    sample_rate_hz: float
    left: tuple[FloatArray, FloatArray]
    right: tuple[FloatArray, FloatArray]
    label: FloatArray | None

    @property
    def shanks(self) -> list[tuple[FloatArray, FloatArray]]:
        return [self.left, self.right]

    @property
    def duration_s(self) -> float:
        return self.left[0].shape[0] / self.sample_rate_hz


def available() -> bool:
    return (DATA / "pd-fog-apdm").is_dir()


def _read_fog(path: Path) -> tuple[list[str], FloatArray]:
    with gzip.open(path, "rt", newline="") as f:
        reader = csv.reader(f)
        header = next(reader)
        rows = [[float(v) if v else np.nan for v in row] for row in reader]
    return header, np.array(rows)


def foot_signals(path: Path) -> tuple[dict[str, tuple[FloatArray, FloatArray]], float]:
    """Both foot sensors of a pd-fog-apdm trial: ``{"left"|"right": (acc (n, 3) m/s², gyr (n, 3) rad/s)}``
    (own axes) and the sample rate in Hz. Only these columns are read.

    Also the reader of tests/core/test_footpath.py (bench/README.md, "Bench modules the tests import")."""
    with gzip.open(path, "rt") as fh:
        header = fh.readline().strip().split(",")
    names = ["time", *(f"imu_foot_{side}_{q}{a}" for side in "lr" for q in "ag" for a in "xyz")]
    data = np.loadtxt(path, delimiter=",", skiprows=1, usecols=[header.index(n) for n in names])
    fs = 1.0 / float(np.median(np.diff(data[:, 0])))
    feet = {
        side: (
            np.ascontiguousarray(data[:, 1 + 6 * k : 4 + 6 * k]),
            np.ascontiguousarray(data[:, 4 + 6 * k : 7 + 6 * k]),
        )
        for k, side in enumerate(("left", "right"))
    }
    return feet, fs


def fog_trials() -> list[Trial]:
    out = []
    for path in sorted((DATA / "pd-fog-apdm").glob("pt*.csv.gz")):
        header, table = _read_fog(path)
        col = {name: i for i, name in enumerate(header)}
        time_s = table[:, col["time"]]

        def leg(
            side: str, table: FloatArray = table, col: dict[str, int] = col
        ) -> tuple[FloatArray, FloatArray]:
            acc = table[:, [col[f"imu_ankle_{side}_a{a}"] for a in "xyz"]]
            gyr = table[:, [col[f"imu_ankle_{side}_g{a}"] for a in "xyz"]]
            return acc, gyr

        rate = 1.0 / float(np.median(np.diff(time_s)))
        out.append(
            Trial(
                path.name.removesuffix(".csv.gz"),
                path.name.split("_")[0],
                round(rate, 3),
                leg("l"),
                leg("r"),
                table[:, col["freeze_label"]],
            )
        )
    return out


def _physilog(path: Path) -> tuple[FloatArray, FloatArray, FloatArray]:
    with gzip.open(path, "rt") as f:
        lines = f.read().splitlines()
    start = next(i for i, line in enumerate(lines) if line.startswith("[s]")) + 1
    rows = np.loadtxt(io.StringIO("\n".join(lines[start:])), delimiter=",", usecols=range(7))
    return rows[:, 0], rows[:, 4:7] * G_MPS2, np.deg2rad(rows[:, 1:4])


def healthy_walks() -> list[Trial]:
    out = []
    for path in sorted((DATA / "hugadb").glob("HuGaDB_v1_walking_*.txt")):
        raw = np.loadtxt(path, skiprows=4, usecols=range(36))

        def shank(start: int, raw: FloatArray = raw) -> tuple[FloatArray, FloatArray]:
            acc = raw[:, start : start + 3] * (2.0 / 32768.0) * G_MPS2
            return acc, np.deg2rad(raw[:, start + 3 : start + 6] * (2000.0 / 32768.0))

        name = "hugadb_" + path.stem.removeprefix("HuGaDB_v1_walking_")
        out.append(Trial(name, "hugadb", HUGADB_RATE_HZ, shank(24), shank(6), None))
    imu = DATA / "tripod-treadmill" / "Sub_FZ" / "PWS" / "IMU"
    if (imu / "LS.csv.gz").exists():
        tl, al, gl = _physilog(imu / "LS.csv.gz")
        _, ar, gr = _physilog(imu / "RS.csv.gz")
        n = min(al.shape[0], ar.shape[0])
        rate = 1.0 / float(np.median(np.diff(tl)))
        out.append(Trial("tripod_FZ_PWS", "tripod", round(rate, 3), (al[:n], gl[:n]), (ar[:n], gr[:n]), None))
    return out


def window_labels(trial: Trial, config: FogConfig) -> FloatArray:
    """Each analysis window's label: the label of its centre sample (where its score is placed), 0/1."""
    assert trial.label is not None
    n = trial.label.shape[0]
    centres = window_centres_s(n, trial.sample_rate_hz, config)
    idx = np.clip(np.round(centres * trial.sample_rate_hz).astype(int), 0, n - 1)
    return np.asarray(trial.label[idx] >= 0.5, dtype=np.float64)


# simulated walking without freezing (gaitcore.simulate), a training complement: seeds and scenarios apart from
# the tests' (tests/core/test_fog.py simulates seeds 3 and 7); (kind, body, rate Hz, distance m, seed)
SIMULATED_WALKS = (
    ("normal", "m", 100.0, 30.0, 1001),
    ("normal", "l", 128.0, 20.0, 1002),
    ("turns", "m", 100.0, 20.0, 1003),
    ("asymmetric", "u", 50.0, 20.0, 1004),
    ("backward", "s", 128.0, 10.0, 1005),
    ("stumble", "l", 200.0, 20.0, 1006),
)


def simulated_walks() -> list[Trial]:
    """Simulated walks from standing to standing, no freezing (every label 0), shanks only."""
    from gaitcore.simulate import simulate
    from gaitcore.simulate.suites import _scenario

    out = []
    for kind, body, rate, dist, seed in SIMULATED_WALKS:
        kw: dict[str, object] = {"standing_start_s": 2.0, "standing_end_s": 1.5}
        if kind == "turns":
            kw["turns_deg"] = (180.0,)
        if kind == "asymmetric":
            kw["asymmetry_pct"] = 20.0
        if kind == "stumble":
            kw["stumbles"] = 1
        rec = simulate(_scenario(f"fog-train-{kind}", kind, rate, body, dist, **kw), seed=seed)  # type: ignore[arg-type]
        left = (rec.sensors["left_shank"].acc_mps2, rec.sensors["left_shank"].gyr_radps)
        right = (rec.sensors["right_shank"].acc_mps2, rec.sensors["right_shank"].gyr_radps)
        out.append(
            Trial(f"sim_{kind}_{seed}", "sim", rec.sample_rate_hz, left, right, np.zeros(rec.time_s.shape[0]))
        )
    return out
