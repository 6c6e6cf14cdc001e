"""Reference cases: IMUs synthesised from the Neura Vicon walk (S03, walk 1), for ``bench/real.py``.

Data: ``../shared/data/neura-vicon/S03-Trial-Walk-1.mat`` (its README in ``../shared/data/README.md``): 22
Plug-in-Gait markers in mm at 100 Hz, lab frame z up: ≈ 11 s standing, a straight walk, a 180° turn, the walk
back, ≈ 6 s standing. No IMU: :func:`gaitcore.simulate.mocap.synthesize_imus` makes the four leg sensors'
signals (skin-mounted 2–4 cm off the segment line, any mounting rotation, BMI160-like biases and noise) and
the truth (Bonci/Zeni heel strikes and toe-offs, heel prints, steps, strides, sagittal tilts, the turn).

Each case also carries a sacrum sensor (``MocapImuConfig(pelvis_sensor=True)``: the pelvis' rigid frame from its
four markers, the leg sensors' error model, its own random stream, so the leg sensors are those without it);
``bench/real.py`` scores the configurations ``4p`` and ``3p`` with it (ψ from the sacrum sensor) beside ``4``
and ``3`` without it.

Each case is one draw (seed) of placements, mountings and errors at 100 or 50 Hz, written as a canonical CSV
in memory and read back by the app's own importer (as an upload would be). One clock for IMUs and truth
(``clock="shared"``). The turn is kept out of the step and tilt scores (``exclude_s``). The subject's height
is not in the file: it is the one whose Winter ratios (thigh 0.245 H, shank 0.246 H, as
``gaitcore.anthropometry``) give the markers' mean segment lengths — what a clinic measuring the legs would
enter, no fit to the IMU analysis.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from gaitcore.conventions import LEG_LOCATIONS
from gaitcore.simulate.mocap import MocapImuConfig, MocapImus, synthesize_imus
from gaitlab.importers import ImportedRecording, load_bytes
from gaitlab.importers.canonical import write_canonical_csv
from real_cases import ReferenceCase, SideReference

FILE = Path("neura-vicon") / "S03-Trial-Walk-1.mat"
MARKER_RATE_HZ = 100.0
DRAWS: tuple[tuple[int, float], ...] = ((1, 100.0), (2, 100.0), (3, 100.0), (4, 50.0), (5, 50.0), (6, 50.0))
"""(seed, sample rate) of each case."""
WINTER_THIGH, WINTER_SHANK = 0.245, 0.246


def read_markers(path: Path) -> dict[str, np.ndarray]:
    """The .mat file's marker arrays by name, mm."""
    import scipy.io

    mat = scipy.io.loadmat(str(path))
    return {k: np.asarray(v, dtype=np.float64) for k, v in mat.items() if not k.startswith("__")}


def recording_of(imus: MocapImus, name: str) -> ImportedRecording:
    """The synthesised sensors as the app imports them (canonical CSV through ``load_bytes``)."""
    streams = {loc: (s.time_s, s.acc_mps2, s.gyr_radps) for loc, s in imus.sensors.items()}
    return load_bytes(f"{name}.csv", write_canonical_csv(streams))


def height_from_segments(imus: MocapImus) -> float:
    """Height whose Winter ratios give the markers' mean thigh and shank lengths, m."""
    seg = imus.segment_lengths_m
    thigh = 0.5 * (seg["left_thigh"] + seg["right_thigh"]) / WINTER_THIGH
    shank = 0.5 * (seg["left_shank"] + seg["right_shank"]) / WINTER_SHANK
    return 0.5 * (thigh + shank)


def case_of(imus: MocapImus, name: str) -> ReferenceCase:
    """One synthesised recording with the markers' truth."""
    truth = imus.truth
    sides = {
        side: SideReference(
            heel_strikes_s=truth.heel_strikes_s[side],
            stride_lengths_m=truth.stride_lengths_m[side],
            step_lengths_m=truth.step_lengths_m[side],
            toe_offs_s=truth.toe_offs_s[side],
        )
        for side in ("left", "right")
    }
    cfg = imus.config
    offsets = ", ".join(
        f"{loc} {100 * np.hypot(*imus.offsets_m[loc]):.1f} cm" for loc in sorted(imus.offsets_m)
    )
    return ReferenceCase(
        name=name,
        recording=recording_of(imus, name),
        height_m=height_from_segments(imus),
        configurations=("4", "4p", "3", "3p", "2") if "sacrum" in imus.sensors else ("4", "3", "2"),
        left=sides["left"],
        right=sides["right"],
        clock="shared",
        tilt_deg={
            loc: (imus.time_s, np.degrees(truth.tilt_rad[loc]))
            for loc in imus.sensors
            if loc in LEG_LOCATIONS
        },
        exclude_s=truth.turns_s,
        source=(
            f"neura-vicon S03 walk 1 markers → gaitcore.simulate.mocap (seed {cfg.seed}, "
            f"{cfg.sample_rate_hz:g} Hz, off the segment line: {offsets})"
        ),
    )


def cases(data_dir: Path) -> list[ReferenceCase]:
    """The synthesised recordings of :data:`DRAWS` (``[]`` without the data)."""
    path = data_dir / FILE
    if not path.is_file():
        return []
    markers = read_markers(path)
    out = []
    for seed, rate in DRAWS:
        imus = synthesize_imus(
            markers, MARKER_RATE_HZ, "mm", MocapImuConfig(seed=seed, sample_rate_hz=rate, pelvis_sensor=True)
        )
        out.append(case_of(imus, f"vicon-s03-{rate:g}hz-seed{seed}"))
    return out


if __name__ == "__main__":  # a look at the truth of each case
    import sys

    root = (
        Path(sys.argv[1])
        if len(sys.argv) > 1
        else Path(__file__).resolve().parents[1] / ".." / "shared" / "data"
    )
    for c in cases(root):
        print(c.name, f"height {c.height_m:.3f} m", c.source)
        for side, ref in (("left", c.left), ("right", c.right)):
            print(f"  {side}: HS {np.round(ref.heel_strikes_s, 3)}")
            print(
                f"  {side}: step {np.round(ref.step_lengths_m, 3)} stride {np.round(ref.stride_lengths_m, 3)}"
            )
        print("  turns", c.exclude_s)
