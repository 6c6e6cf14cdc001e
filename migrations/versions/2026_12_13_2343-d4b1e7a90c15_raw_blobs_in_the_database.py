"""raw files in the database: raw_blob (content-addressed, write-once), recording.sha256 references it

Upgrade copies the files of the old filesystem raw store (``$VAR_DIR/raw/sha256/<ab>/<sha256>``) of every
existing recording into ``raw_blob`` (each checked against its hash) and fails, naming them, if some are
missing. Downgrade writes the blobs back to that directory before dropping the table.

Revision ID: d4b1e7a90c15
Revises: c3a0f0000003
Create Date: 2026-12-13 23:43:00+00:00
"""

import hashlib
import os
from collections.abc import Sequence
from pathlib import Path

import sqlalchemy as sa
from alembic import op
from dotenv import dotenv_values  # what pydantic-settings reads .env with (one of its dependencies)

revision: str = "d4b1e7a90c15"
down_revision: str | None = "c3a0f0000003"
branch_labels: str | Sequence[str] | None = None
depends_on: str | Sequence[str] | None = None


def _old_var_dir() -> Path:
    """``VAR_DIR`` found the way the settings found it at this revision (pydantic-settings, ``env_file=".env"``,
    ``case_sensitive=False``): the process environment, then ``.env`` in the working directory, the name in
    any case; unset or empty, ``var/`` at the repository's root. Resolved here, not by importing
    ``gaitlab.config``, so that later changes to the settings cannot move the old store."""
    for name, value in os.environ.items():
        if name.upper() == "VAR_DIR" and value:
            return Path(value)
    for name, dot_value in dotenv_values(Path.cwd() / ".env").items():
        if name.upper() == "VAR_DIR" and dot_value:
            return Path(dot_value)
    return Path(__file__).resolve().parents[2] / "var"


def _old_store() -> Path:
    """The old raw store, ``<VAR_DIR>/raw/sha256`` (see `_old_var_dir`)."""
    return _old_var_dir() / "raw" / "sha256"


def upgrade() -> None:
    op.create_table(
        "raw_blob",
        sa.Column(
            "sha256",
            sa.String(length=64),
            nullable=False,
            comment="SHA-256 of the bytes, lowercase hex (the content address)",
        ),
        sa.Column("size_bytes", sa.BigInteger(), nullable=False),
        sa.Column(
            "data",
            sa.LargeBinary(),
            nullable=False,
            comment="The uploaded bytes, byte for byte (TOAST storage EXTERNAL)",
        ),
        sa.Column("stored_at", sa.DateTime(timezone=True), server_default=sa.text("now()"), nullable=False),
        sa.CheckConstraint("sha256 ~ '^[0-9a-f]{64}$'", name=op.f("ck_raw_blob_sha256_hex")),
        sa.CheckConstraint("size_bytes > 0", name=op.f("ck_raw_blob_size_positive")),
        sa.CheckConstraint("octet_length(data) = size_bytes", name=op.f("ck_raw_blob_size_matches")),
        sa.PrimaryKeyConstraint("sha256", name=op.f("pk_raw_blob")),
    )
    # Out of line and uncompressed: substring() slices read only their TOAST chunks (streamed downloads).
    op.execute("ALTER TABLE raw_blob ALTER COLUMN data SET STORAGE EXTERNAL")

    bind = op.get_bind()
    hashes = bind.execute(sa.text("SELECT DISTINCT sha256 FROM recording ORDER BY sha256")).scalars().all()
    if hashes:
        root = _old_store()
        missing: list[str] = []
        for sha in hashes:
            path = root / sha[:2] / sha
            if not path.is_file():
                missing.append(sha)
                continue
            data = path.read_bytes()
            if hashlib.sha256(data).hexdigest() != sha:
                raise RuntimeError(f"{path}: its content does not have the SHA-256 of its name")
            bind.execute(
                sa.text(
                    "INSERT INTO raw_blob (sha256, size_bytes, data) VALUES (:sha, :size, :data) "
                    "ON CONFLICT DO NOTHING"
                ),
                {"sha": sha, "size": len(data), "data": data},
            )
        if missing:
            raise RuntimeError(
                f"{len(missing)} recording(s) have no raw file under {root} (set VAR_DIR, in the "
                f"environment or in .env, to the old raw store's parent, or delete those recordings): {', '.join(missing[:10])}"
            )

    op.create_index(op.f("ix_recording_sha256"), "recording", ["sha256"], unique=False)
    op.create_foreign_key(
        op.f("fk_recording_sha256_raw_blob"), "recording", "raw_blob", ["sha256"], ["sha256"]
    )


def downgrade() -> None:
    bind = op.get_bind()
    hashes = bind.execute(sa.text("SELECT sha256 FROM raw_blob ORDER BY sha256")).scalars().all()
    if hashes:
        root = _old_store()
        for sha in hashes:
            path = root / sha[:2] / sha
            if path.is_file():
                continue
            data = bind.execute(
                sa.text("SELECT data FROM raw_blob WHERE sha256 = :sha"), {"sha": sha}
            ).scalar_one()
            path.parent.mkdir(parents=True, exist_ok=True)
            tmp = path.with_suffix(".tmp")
            tmp.write_bytes(data)
            tmp.chmod(0o444)
            os.replace(tmp, path)
    op.drop_constraint(op.f("fk_recording_sha256_raw_blob"), "recording", type_="foreignkey")
    op.drop_index(op.f("ix_recording_sha256"), table_name="recording")
    op.drop_table("raw_blob")
