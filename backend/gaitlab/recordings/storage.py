"""The raw store: uploaded files kept byte for byte, content-addressed by SHA-256, written once.

Layout: ``<raw_store_dir>/sha256/<ab>/<abcdef…>`` (read-only files). An upload is streamed into
``<raw_store_dir>/tmp/`` while its hash is computed and its size limited, then moved into place with an
atomic rename; a file already present is never rewritten (same name ⇒ same bytes). A staged file whose
database transaction later rolls back stays as an unreferenced blob: harmless, and reused if the same
bytes are uploaded again.
"""

from __future__ import annotations

import hashlib
import os
import re
import tempfile
from collections.abc import AsyncIterator
from dataclasses import dataclass
from pathlib import Path

_SHA256 = re.compile(r"^[0-9a-f]{64}$")
CHUNK = 1 << 20


class UploadTooLargeError(Exception):
    """The upload exceeded the size limit while it was being read."""

    def __init__(self, limit: int) -> None:
        super().__init__(f"the upload is larger than the limit of {limit} bytes")
        self.limit = limit


class RawFileMissingError(Exception):
    """The raw store has no file for a recording's hash (lost volume, another machine's disk)."""


@dataclass
class StagedUpload:
    """A received upload in the store's temporary area, not yet committed."""

    path: Path
    sha256: str
    size: int

    def read(self) -> bytes:
        return self.path.read_bytes()

    def discard(self) -> None:
        """Remove the temporary file (no-op once committed)."""
        self.path.unlink(missing_ok=True)


class RawStore:
    """Content-addressed, write-once store of raw uploads under ``root``."""

    def __init__(self, root: Path) -> None:
        self.root = root

    def path_for(self, sha256: str) -> Path:
        if not _SHA256.match(sha256):
            raise ValueError(f"not a SHA-256 hex digest: {sha256!r}")
        return self.root / "sha256" / sha256[:2] / sha256

    def exists(self, sha256: str) -> bool:
        return self.path_for(sha256).is_file()

    def _tmp_dir(self) -> Path:
        tmp = self.root / "tmp"
        tmp.mkdir(parents=True, exist_ok=True)
        return tmp

    async def receive(self, chunks: AsyncIterator[bytes], max_bytes: int) -> StagedUpload:
        """Stream ``chunks`` into a temporary file, hashing them; :class:`UploadTooLargeError` past ``max_bytes``."""
        fd, name = tempfile.mkstemp(dir=self._tmp_dir(), prefix="upload-")
        path = Path(name)
        digest = hashlib.sha256()
        size = 0
        try:
            with os.fdopen(fd, "wb") as out:
                async for chunk in chunks:
                    if not chunk:
                        continue
                    size += len(chunk)
                    if size > max_bytes:
                        raise UploadTooLargeError(max_bytes)
                    digest.update(chunk)
                    out.write(chunk)
                out.flush()
                os.fsync(out.fileno())
        except BaseException:
            path.unlink(missing_ok=True)
            raise
        return StagedUpload(path, digest.hexdigest(), size)

    def stage_bytes(self, data: bytes) -> StagedUpload:
        """Stage in-memory bytes (seed data, tests) like an upload."""
        fd, name = tempfile.mkstemp(dir=self._tmp_dir(), prefix="upload-")
        with os.fdopen(fd, "wb") as out:
            out.write(data)
        return StagedUpload(Path(name), hashlib.sha256(data).hexdigest(), len(data))

    def commit(self, staged: StagedUpload) -> Path:
        """Move a staged upload to its content address (atomic rename; an existing file is kept as is)."""
        final = self.path_for(staged.sha256)
        if final.is_file():
            staged.discard()
            return final
        final.parent.mkdir(parents=True, exist_ok=True)
        staged.path.chmod(0o444)
        os.replace(staged.path, final)
        dir_fd = os.open(final.parent, os.O_RDONLY)
        try:
            os.fsync(dir_fd)
        finally:
            os.close(dir_fd)
        return final

    def open_path(self, sha256: str) -> Path:
        """The stored file of ``sha256``; :class:`RawFileMissingError` when absent."""
        path = self.path_for(sha256)
        if not path.is_file():
            raise RawFileMissingError(f"raw file {sha256} is not in the raw store at {self.root}")
        return path

    def read(self, sha256: str) -> bytes:
        return self.open_path(sha256).read_bytes()
