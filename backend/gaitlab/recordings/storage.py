"""The raw store: uploaded files kept byte for byte in PostgreSQL, content-addressed by SHA-256, written once.

This module is the repository of ``raw_blob`` (the only code that queries that table; services call
:class:`RawStore`): its queries stream bytes through the driver's own cursor (``COPY``, ``substring``
slices), so they stay together with the chunking and hashing they serve instead of moving to
``recordings/repository.py``, which holds the ORM queries of recordings.

Every process that has the database URL can read every raw file (API servers and workers on any machine),
and a ``pg_dump`` backs the raw bytes up together with everything else.

Storage: one ``raw_blob`` row per distinct content (``bytea`` column, TOAST storage ``EXTERNAL``: out of
line, uncompressed, so ``substring`` slices cost only the chunks they touch). Large objects would stream
on the server side too, but need their own lifetime management (``lo_unlink``, orphans, no foreign key from
``recording``) and permissions; with the upload limit at a few hundred MB ``bytea`` keeps one simple,
referentially checked path.

Writing: an upload is streamed into a temporary file while its hash is computed and its size limited
(:meth:`RawStore.receive`), then :meth:`RawStore.put` streams that file into the row with ``COPY … FROM
STDIN (FORMAT BINARY)`` in 1 MiB pieces, so this process never holds a second copy of the bytes for the
database. ``COPY`` has no ``ON CONFLICT``: the same effect comes from "lock the existing row, else copy in a
savepoint; a unique violation (a concurrent upload of the same bytes committed first) rolls back the
savepoint and finds that row". The lock (``FOR KEY SHARE``) keeps a concurrent patient deletion from
removing the blob before this transaction's recording references it.

Reading: :meth:`RawStore.iter_chunks` yields ``substring`` slices in binary (no hex text), for downloads;
:meth:`RawStore.read` assembles them for the analysis job.

Deleting: :meth:`RawStore.delete_unreferenced`, in the deleting transaction, removes the blobs no recording
references any more (row locks first, so an upload relying on a blob is waited for).
"""

from __future__ import annotations

import hashlib
import os
import re
import struct
import tempfile
from collections.abc import AsyncIterator, Iterator, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import psycopg
from sqlalchemy import text
from sqlalchemy.orm import Session

_SHA256 = re.compile(r"^[0-9a-f]{64}$")
CHUNK = 1 << 20

_COPY_SQL = "COPY raw_blob (sha256, size_bytes, data) FROM STDIN (FORMAT BINARY)"
_COPY_SIGNATURE = b"PGCOPY\n\xff\r\n\x00" + struct.pack("!ii", 0, 0)  # flags, header extension length
_COPY_TRAILER = struct.pack("!h", -1)
_MAX_FIELD = (1 << 30) - 1  # bytea's limit (1 GB)


class UploadTooLargeError(Exception):
    """The upload exceeded the size limit while it was being read."""

    def __init__(self, limit: int) -> None:
        super().__init__(f"the upload is larger than the limit of {limit} bytes")
        self.limit = limit


class RawFileMissingError(Exception):
    """The raw store has no blob for a recording's hash."""


def check_sha256(sha256: str) -> str:
    if not _SHA256.match(sha256):
        raise ValueError(f"not a SHA-256 hex digest: {sha256!r}")
    return sha256


@dataclass
class StagedUpload:
    """A received upload in a temporary file (the process's temp dir), not yet in the database."""

    path: Path
    sha256: str
    size: int

    def read(self) -> bytes:
        return self.path.read_bytes()

    def chunks(self, size: int = CHUNK) -> Iterator[bytes]:
        with self.path.open("rb") as src:
            while piece := src.read(size):
                yield piece

    def discard(self) -> None:
        """Remove the temporary file."""
        self.path.unlink(missing_ok=True)


def _staging_file() -> tuple[int, Path]:
    fd, name = tempfile.mkstemp(prefix="gaitlab-upload-")
    return fd, Path(name)


def _dbapi(session: Session) -> psycopg.Connection[Any]:
    """The psycopg connection under ``session``'s current transaction."""
    conn = session.connection().connection.dbapi_connection
    assert isinstance(conn, psycopg.Connection)
    return conn


class RawStore:
    """Content-addressed, write-once store of raw uploads in the ``raw_blob`` table."""

    async def receive(self, chunks: AsyncIterator[bytes], max_bytes: int) -> StagedUpload:
        """Stream ``chunks`` into a temporary file, hashing them; :class:`UploadTooLargeError` past ``max_bytes``."""
        fd, path = _staging_file()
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
        except BaseException:
            path.unlink(missing_ok=True)
            raise
        return StagedUpload(path, digest.hexdigest(), size)

    def stage_bytes(self, data: bytes) -> StagedUpload:
        """Stage in-memory bytes (seed data, tests) like an upload."""
        fd, path = _staging_file()
        with os.fdopen(fd, "wb") as out:
            out.write(data)
        return StagedUpload(path, hashlib.sha256(data).hexdigest(), len(data))

    def _lock_existing(self, session: Session, sha256: str) -> bool:
        found = session.execute(
            text("SELECT 1 FROM raw_blob WHERE sha256 = :sha FOR KEY SHARE"), {"sha": sha256}
        ).first()
        return found is not None

    def put(self, session: Session, staged: StagedUpload) -> None:
        """Store ``staged`` under its hash in ``session``'s transaction (kept as is when already there)."""
        sha = check_sha256(staged.sha256)
        if not 0 < staged.size <= _MAX_FIELD:
            raise ValueError(f"a raw file must have 1 to {_MAX_FIELD} bytes, not {staged.size}")
        for _ in range(3):
            if self._lock_existing(session, sha):
                return
            try:
                with (
                    session.begin_nested(),
                    _dbapi(session).cursor() as cur,
                    cur.copy(_COPY_SQL) as copy,
                ):
                    key = sha.encode("ascii")
                    copy.write(
                        _COPY_SIGNATURE
                        + struct.pack("!hi", 3, len(key))
                        + key
                        + struct.pack("!iqi", 8, staged.size, staged.size)
                    )
                    for piece in staged.chunks():
                        copy.write(piece)
                    copy.write(_COPY_TRAILER)
                return
            except psycopg.errors.UniqueViolation:
                continue  # a concurrent upload of the same bytes committed first: lock and use its row
        raise RuntimeError(f"raw file {sha}: could not store it (concurrent deletes and uploads)")

    def exists(self, session: Session, sha256: str) -> bool:
        return self.size(session, sha256) is not None

    def size(self, session: Session, sha256: str) -> int | None:
        """The stored size of ``sha256`` (None: no such blob)."""
        found = session.execute(
            text("SELECT size_bytes FROM raw_blob WHERE sha256 = :sha"), {"sha": check_sha256(sha256)}
        ).scalar()
        return None if found is None else int(found)

    def iter_chunks(self, session: Session, sha256: str, chunk: int = CHUNK) -> Iterator[bytes]:
        """The bytes of ``sha256`` in slices of ``chunk`` bytes; :class:`RawFileMissingError` when absent."""
        size = self.size(session, sha256)
        if size is None:
            raise RawFileMissingError(f"raw file {sha256} is not in the raw store")
        with _dbapi(session).cursor(binary=True) as cur:
            for offset in range(0, size, chunk):
                cur.execute(
                    "SELECT substring(data FROM %s::int FOR %s::int) FROM raw_blob WHERE sha256 = %s",
                    (offset + 1, chunk, sha256),
                )
                row = cur.fetchone()
                if row is None:
                    raise RawFileMissingError(f"raw file {sha256} was deleted while it was being read")
                yield bytes(row[0])

    def read(self, session: Session, sha256: str) -> bytes:
        """All the bytes of ``sha256``; :class:`RawFileMissingError` when absent."""
        buffer = bytearray()
        for piece in self.iter_chunks(session, sha256):
            buffer += piece
        return bytes(buffer)

    def delete_unreferenced(self, session: Session, hashes: Sequence[str]) -> list[str]:
        """Delete the blobs of ``hashes`` that no recording (of any clinic) references; returns those deleted."""
        wanted = sorted({check_sha256(h) for h in hashes})
        if not wanted:
            return []
        # Lock in a fixed order (no deadlock between two deletions); waits for uploads that hold a blob.
        session.execute(
            text("SELECT sha256 FROM raw_blob WHERE sha256 = ANY(:h) ORDER BY sha256 FOR UPDATE"),
            {"h": wanted},
        )
        deleted = session.execute(
            text(
                "DELETE FROM raw_blob b WHERE b.sha256 = ANY(:h) "
                "AND NOT EXISTS (SELECT 1 FROM recording r WHERE r.sha256 = b.sha256) RETURNING b.sha256"
            ),
            {"h": wanted},
        ).scalars()
        return sorted(deleted)
