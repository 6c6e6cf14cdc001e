"""Import limits (issue 22, items 1 and 5): HDF5 files that declare more than they hold, decompression bombs,
and real compressed recordings bigger once decompressed than as uploaded."""

from __future__ import annotations

import gzip
import io
import tracemalloc
import zipfile
from collections.abc import Callable
from pathlib import Path

import h5py
import numpy as np
import pytest

from conftest import HEADER, canonical_text, walking_like
from gaitlab.importers import ImportLimits, RecordingImportError, load_bytes

TIME0_US = 1_600_000_000_000_000


def apdm_h5(n: int = 1280, fs: float = 128.0, bomb_shape: tuple[int, int] | None = None) -> bytes:
    """An APDM Opal .h5 with two shank sensors; ``bomb_shape``: the second sensor's three datasets are
    chunked and never written, declaring that shape (a few kB on disk whatever the shape)."""
    buffer = io.BytesIO()
    with h5py.File(buffer, "w") as f:
        for k, (sid, label) in enumerate((("1234", "Left Lower Leg"), ("5678", "Right Lower Leg"))):
            g = f.create_group(f"Sensors/{sid}")
            g.create_group("Configuration").attrs["Label 0"] = np.bytes_(label)
            if bomb_shape is not None and k == 1:
                g.create_dataset("Accelerometer", shape=bomb_shape, dtype="f8", chunks=(4096, 3))
                g.create_dataset("Gyroscope", shape=bomb_shape, dtype="f8", chunks=(4096, 3))
                g.create_dataset("Time", shape=(bomb_shape[0],), dtype="u8", chunks=(4096,))
                continue
            t, acc, gyr = walking_like(n, fs, k)
            g.create_dataset("Accelerometer", data=acc)
            g.create_dataset("Gyroscope", data=np.radians(gyr))
            g.create_dataset("Time", data=(TIME0_US + t * 1e6).astype(np.uint64))
    return buffer.getvalue()


def peak_traced_bytes(action: Callable[[], object]) -> int:
    """The peak of the memory Python and numpy allocated while ``action`` ran (its exception swallowed)."""
    tracemalloc.start()
    try:
        action()
    except RecordingImportError:
        pass
    finally:
        _, peak = tracemalloc.get_traced_memory()
        tracemalloc.stop()
    return peak


@pytest.mark.parametrize("n_samples", [20_000_000, 100_000_000_000])
def test_hdf5_bomb_is_refused_before_reading(n_samples: int) -> None:
    data = apdm_h5(bomb_shape=(n_samples, 3))
    assert len(data) < 100_000  # the bomb: a small file declaring hundreds of MB to TB
    with pytest.raises(
        RecordingImportError, match=rf"bomb.h5: Sensors/5678/Accelerometer declares {n_samples} samples"
    ):
        load_bytes("bomb.h5", data)
    assert peak_traced_bytes(lambda: load_bytes("bomb.h5", data)) < 20_000_000


def test_hdf5_datasets_over_the_decompression_limit_are_refused() -> None:
    data = apdm_h5(bomb_shape=(2_000_000, 3))  # under the sample limit; 3 × 48 MB as 64-bit floats
    limits = ImportLimits(max_decompressed_bytes=90_000_000)
    with pytest.raises(
        RecordingImportError,
        match=r"big.h5: Sensors/5678/Gyroscope declares shape \(2000000, 3\) \(float64\)",
    ):
        load_bytes("big.h5", data, limits=limits)


def test_hdf5_sample_limit_is_a_setting() -> None:
    data = apdm_h5(n=1280)
    assert load_bytes("walk.h5", data, limits=ImportLimits(max_samples=1280)).format == "apdm_h5"
    with pytest.raises(
        RecordingImportError,
        match=r"Sensors/1234/Accelerometer declares 1280 samples, over the limit of 1279",
    ):
        load_bytes("walk.h5", data, limits=ImportLimits(max_samples=1279))


def test_hdf5_non_numeric_and_misshapen_datasets_are_named() -> None:
    buffer = io.BytesIO()
    with h5py.File(buffer, "w") as f:
        g = f.create_group("Sensors/1")
        g.create_dataset("Accelerometer", data=np.array([b"a", b"b"]))
        g.create_dataset("Gyroscope", data=np.zeros((2, 3)))
        g.create_dataset("Time", data=np.arange(2))
    with pytest.raises(RecordingImportError, match=r"x.h5: Sensors/1/Accelerometer holds \|S1 values"):
        load_bytes("x.h5", buffer.getvalue())
    buffer = io.BytesIO()
    with h5py.File(buffer, "w") as f:
        g = f.create_group("Sensors/1")
        g.create_dataset("Accelerometer", data=np.zeros((2, 3)))
        g.create_dataset("Gyroscope", data=np.zeros((3, 2)))
        g.create_dataset("Time", data=np.arange(2))
    with pytest.raises(
        RecordingImportError, match=r"x.h5: Sensors/1/Gyroscope has shape \(3, 2\), expected \(n, 3\)"
    ):
        load_bytes("x.h5", buffer.getvalue())


def test_gzip_bomb_is_refused_while_decompressing() -> None:
    row = b"left_shank,0.00,0.0,9.81,0.0,0.0,0.0,0.0\n"
    content = HEADER.encode() + b"\n" + row * 5_000_000
    bomb = gzip.compress(content)  # 210 MB in 0.6 MB: within both size limits, but 350-fold
    with pytest.raises(RecordingImportError, match=r"walk.csv.gz: decompresses more than 100-fold"):
        load_bytes("walk.csv.gz", bomb)
    # Stopped once past 100 × its size (+ the buffer's growth), never holding the 210 MB it expands to.
    peak = peak_traced_bytes(lambda: load_bytes("walk.csv.gz", bomb))
    assert peak < 100 * len(bomb) + 16_000_000 < len(content) / 2


def test_gzip_over_the_decompression_limit_is_refused_and_under_it_accepted() -> None:
    text = canonical_text(n=2000).encode()
    packed = gzip.compress(text)
    assert len(text) < 100 * len(packed)
    with pytest.raises(
        RecordingImportError,
        match=rf"walk.csv.gz: decompresses to more than the limit of {len(text) - 1} bytes",
    ):
        load_bytes("walk.csv.gz", packed, limits=ImportLimits(max_decompressed_bytes=len(text) - 1))
    # The content may be larger than the upload limit: that limit is on the file as uploaded.
    limits = ImportLimits(max_bytes=len(packed), max_decompressed_bytes=len(text))
    assert load_bytes("walk.csv.gz", packed, limits=limits).format == "canonical"


def test_zip_uses_the_same_decompression_limit() -> None:
    text = canonical_text(n=2000).encode()
    buffer = io.BytesIO()
    with zipfile.ZipFile(buffer, "w", zipfile.ZIP_DEFLATED) as z:
        z.writestr("walk.csv", text)
    packed = buffer.getvalue()
    with pytest.raises(RecordingImportError, match=r"walk.zip: expands to .* over the decompression limit"):
        load_bytes("walk.zip", packed, limits=ImportLimits(max_decompressed_bytes=len(text) - 1))
    limits = ImportLimits(max_bytes=len(packed), max_decompressed_bytes=len(text))
    assert load_bytes("walk.zip", packed, limits=limits).format == "canonical"


def test_hdf5_data_kept_in_another_file_is_refused(tmp_path: Path) -> None:
    """A dataset with external storage would make the server read one of its own files into the import."""
    secret = tmp_path / "secret.bin"
    secret.write_bytes(np.full((100, 3), 42.0).tobytes())
    buffer = io.BytesIO()
    with h5py.File(buffer, "w") as f:
        g = f.create_group("Sensors/1")
        g.create_dataset("Accelerometer", shape=(100, 3), dtype="f8", external=[(str(secret), 0, 2400)])
        g.create_dataset("Gyroscope", data=np.zeros((100, 3)))
        g.create_dataset("Time", data=np.arange(100, dtype=np.uint64))
    with pytest.raises(
        RecordingImportError, match=r"ext.h5: Sensors/1/Accelerometer keeps its data outside the file"
    ):
        load_bytes("ext.h5", buffer.getvalue())


def test_hdf5_chunks_larger_than_their_dataset_are_refused() -> None:
    """h5py reads a whole chunk: a (2000, 3) dataset in one (2**24, 3) chunk would allocate 400 MB."""
    buffer = io.BytesIO()
    with h5py.File(buffer, "w") as f:
        g = f.create_group("Sensors/1")
        g.create_dataset("Accelerometer", shape=(2000, 3), maxshape=(None, 3), dtype="f8", chunks=(2**24, 3))
        g.create_dataset("Gyroscope", data=np.zeros((2000, 3)))
        g.create_dataset("Time", data=np.arange(2000, dtype=np.uint64))
    data = buffer.getvalue()
    with pytest.raises(RecordingImportError, match=r"chunk.h5: Sensors/1/Accelerometer declares chunks of"):
        load_bytes("chunk.h5", data)
    assert peak_traced_bytes(lambda: load_bytes("chunk.h5", data)) < 20_000_000
