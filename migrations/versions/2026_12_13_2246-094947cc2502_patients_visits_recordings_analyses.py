"""patients, visits, recordings, analyses, steps, traces, sign-in sessions, idempotency keys

Revision ID: 094947cc2502
Revises: b2d0f0000002
Create Date: 2026-12-13 22:46:52.527608+00:00
"""

from collections.abc import Sequence

import sqlalchemy as sa
from alembic import op
from sqlalchemy.dialects import postgresql

revision: str = "094947cc2502"
down_revision: str | None = "b2d0f0000002"
branch_labels: str | Sequence[str] | None = None
depends_on: str | Sequence[str] | None = None


def upgrade() -> None:
    op.create_table(
        "patient",
        sa.Column("id", sa.Uuid(), nullable=False),
        sa.Column("clinic_id", sa.Uuid(), nullable=False),
        sa.Column(
            "mrn",
            sa.String(length=64),
            nullable=False,
            comment="Medical record number (unique within the clinic)",
        ),
        sa.Column("name", sa.String(length=200), nullable=False),
        sa.Column("birth_date", sa.Date(), nullable=True),
        sa.Column("sex", sa.String(length=10), nullable=False),
        sa.Column("height_m", sa.Float(), nullable=True),
        sa.Column("shank_left_m", sa.Float(), nullable=True),
        sa.Column("shank_right_m", sa.Float(), nullable=True),
        sa.Column("thigh_left_m", sa.Float(), nullable=True),
        sa.Column("thigh_right_m", sa.Float(), nullable=True),
        sa.Column("diagnosis", sa.String(length=300), nullable=True),
        sa.Column("notes", sa.Text(), nullable=True),
        sa.Column("created_at", sa.DateTime(timezone=True), server_default=sa.text("now()"), nullable=False),
        sa.Column("updated_at", sa.DateTime(timezone=True), server_default=sa.text("now()"), nullable=False),
        sa.CheckConstraint(
            "sex IN ('female', 'male', 'other', 'unknown')", name=op.f("ck_patient_sex_known")
        ),
        sa.CheckConstraint(
            "(shank_left_m IS NULL OR (shank_left_m > 0.1 AND shank_left_m < 1.0)) AND (shank_right_m IS NULL OR (shank_right_m > 0.1 AND shank_right_m < 1.0)) AND (thigh_left_m IS NULL OR (thigh_left_m > 0.1 AND thigh_left_m < 1.0)) AND (thigh_right_m IS NULL OR (thigh_right_m > 0.1 AND thigh_right_m < 1.0))",
            name=op.f("ck_patient_segments_plausible"),
        ),
        sa.CheckConstraint(
            "height_m IS NULL OR (height_m > 0.5 AND height_m < 2.5)",
            name=op.f("ck_patient_height_plausible"),
        ),
        sa.CheckConstraint("length(trim(mrn)) > 0", name=op.f("ck_patient_mrn_not_blank")),
        sa.ForeignKeyConstraint(
            ["clinic_id"], ["clinic.id"], name=op.f("fk_patient_clinic_id_clinic"), ondelete="CASCADE"
        ),
        sa.PrimaryKeyConstraint("id", name=op.f("pk_patient")),
        sa.UniqueConstraint("clinic_id", "mrn", name=op.f("uq_patient_clinic_id_mrn")),
    )
    op.create_index(op.f("ix_patient_clinic_id"), "patient", ["clinic_id"], unique=False)
    op.create_table(
        "idempotency_key",
        sa.Column("id", sa.Uuid(), nullable=False),
        sa.Column("user_id", sa.Uuid(), nullable=False),
        sa.Column("key", sa.String(length=200), nullable=False),
        sa.Column(
            "fingerprint", sa.String(length=64), nullable=False, comment="SHA-256 of method, path and body"
        ),
        sa.Column("status_code", sa.Integer(), nullable=False),
        sa.Column("response", postgresql.JSONB(astext_type=sa.Text()), nullable=False),
        sa.Column("created_at", sa.DateTime(timezone=True), server_default=sa.text("now()"), nullable=False),
        sa.ForeignKeyConstraint(
            ["user_id"],
            ["user_account.id"],
            name=op.f("fk_idempotency_key_user_id_user_account"),
            ondelete="CASCADE",
        ),
        sa.PrimaryKeyConstraint("id", name=op.f("pk_idempotency_key")),
        sa.UniqueConstraint("user_id", "key", name=op.f("uq_idempotency_key_user_id_key")),
    )
    op.create_table(
        "user_session",
        sa.Column("id", sa.Uuid(), nullable=False),
        sa.Column("token_sha256", sa.String(length=64), nullable=False),
        sa.Column("user_id", sa.Uuid(), nullable=False),
        sa.Column("created_at", sa.DateTime(timezone=True), server_default=sa.text("now()"), nullable=False),
        sa.Column(
            "last_seen_at", sa.DateTime(timezone=True), server_default=sa.text("now()"), nullable=False
        ),
        sa.Column("expires_at", sa.DateTime(timezone=True), nullable=False),
        sa.CheckConstraint("expires_at > created_at", name=op.f("ck_user_session_expires_after_creation")),
        sa.ForeignKeyConstraint(
            ["user_id"],
            ["user_account.id"],
            name=op.f("fk_user_session_user_id_user_account"),
            ondelete="CASCADE",
        ),
        sa.PrimaryKeyConstraint("id", name=op.f("pk_user_session")),
        sa.UniqueConstraint("token_sha256", name=op.f("uq_user_session_token_sha256")),
    )
    op.create_index(op.f("ix_user_session_user_id"), "user_session", ["user_id"], unique=False)
    op.create_table(
        "visit",
        sa.Column("id", sa.Uuid(), nullable=False),
        sa.Column("clinic_id", sa.Uuid(), nullable=False),
        sa.Column("patient_id", sa.Uuid(), nullable=False),
        sa.Column("visit_at", sa.DateTime(timezone=True), nullable=False),
        sa.Column(
            "condition",
            sa.String(length=200),
            nullable=True,
            comment="Free text, e.g. 'medication ON', 'DBS 130 Hz 2.5 mA'",
        ),
        sa.Column("test", sa.String(length=30), nullable=False),
        sa.Column("notes", sa.Text(), nullable=True),
        sa.Column("created_at", sa.DateTime(timezone=True), server_default=sa.text("now()"), nullable=False),
        sa.CheckConstraint(
            "test IN ('straight_walk', 'timed_up_and_go', 'free_walk')", name=op.f("ck_visit_test_known")
        ),
        sa.ForeignKeyConstraint(
            ["clinic_id"], ["clinic.id"], name=op.f("fk_visit_clinic_id_clinic"), ondelete="CASCADE"
        ),
        sa.ForeignKeyConstraint(
            ["patient_id"], ["patient.id"], name=op.f("fk_visit_patient_id_patient"), ondelete="CASCADE"
        ),
        sa.PrimaryKeyConstraint("id", name=op.f("pk_visit")),
    )
    op.create_index(op.f("ix_visit_clinic_id"), "visit", ["clinic_id"], unique=False)
    op.create_index("ix_visit_patient_id_visit_at", "visit", ["patient_id", "visit_at"], unique=False)
    op.create_table(
        "recording",
        sa.Column("id", sa.Uuid(), nullable=False),
        sa.Column("clinic_id", sa.Uuid(), nullable=False),
        sa.Column("visit_id", sa.Uuid(), nullable=False),
        sa.Column(
            "sha256",
            sa.String(length=64),
            nullable=False,
            comment="SHA-256 of the raw bytes (the raw store's key)",
        ),
        sa.Column("size_bytes", sa.BigInteger(), nullable=False),
        sa.Column("filename", sa.String(length=255), nullable=False),
        sa.Column("format", sa.String(length=20), nullable=False),
        sa.Column("sample_rate_hz", sa.Float(), nullable=False),
        sa.Column("duration_s", sa.Float(), nullable=False),
        sa.Column(
            "sensors",
            postgresql.JSONB(astext_type=sa.Text()),
            nullable=False,
            comment="Sensors found: [{name, proposed_location, device_id, n_samples}]",
        ),
        sa.Column(
            "device_ids",
            postgresql.JSONB(astext_type=sa.Text()),
            nullable=False,
            comment="Location → device MAC / serial",
        ),
        sa.Column("warnings", postgresql.JSONB(astext_type=sa.Text()), nullable=False),
        sa.Column("uploaded_by", sa.Uuid(), nullable=True),
        sa.Column("uploaded_at", sa.DateTime(timezone=True), server_default=sa.text("now()"), nullable=False),
        sa.CheckConstraint(
            "format IN ('canonical', 'metabase', 'apdm_h5', 'wide_csv', 'hugadb')",
            name=op.f("ck_recording_format_known"),
        ),
        sa.CheckConstraint("sha256 ~ '^[0-9a-f]{64}$'", name=op.f("ck_recording_sha256_hex")),
        sa.CheckConstraint("sample_rate_hz > 0", name=op.f("ck_recording_rate_positive")),
        sa.CheckConstraint("size_bytes > 0", name=op.f("ck_recording_size_positive")),
        sa.ForeignKeyConstraint(
            ["clinic_id"], ["clinic.id"], name=op.f("fk_recording_clinic_id_clinic"), ondelete="CASCADE"
        ),
        sa.ForeignKeyConstraint(
            ["uploaded_by"],
            ["user_account.id"],
            name=op.f("fk_recording_uploaded_by_user_account"),
            ondelete="SET NULL",
        ),
        sa.ForeignKeyConstraint(
            ["visit_id"], ["visit.id"], name=op.f("fk_recording_visit_id_visit"), ondelete="CASCADE"
        ),
        sa.PrimaryKeyConstraint("id", name=op.f("pk_recording")),
        sa.UniqueConstraint("clinic_id", "sha256", name=op.f("uq_recording_clinic_id_sha256")),
    )
    op.create_index(op.f("ix_recording_clinic_id"), "recording", ["clinic_id"], unique=False)
    op.create_index(op.f("ix_recording_visit_id"), "recording", ["visit_id"], unique=False)
    op.create_table(
        "analysis",
        sa.Column("id", sa.Uuid(), nullable=False),
        sa.Column("clinic_id", sa.Uuid(), nullable=False),
        sa.Column("recording_id", sa.Uuid(), nullable=False),
        sa.Column("sensors", sa.SmallInteger(), nullable=False, comment="Sensor configuration: 2, 3 or 4"),
        sa.Column(
            "thigh",
            sa.String(length=5),
            nullable=True,
            comment="Measured thigh of the 3-sensor configuration",
        ),
        sa.Column("method", sa.String(length=40), nullable=False),
        sa.Column("algorithm_version", sa.String(length=40), nullable=False),
        sa.Column(
            "parameters",
            postgresql.JSONB(astext_type=sa.Text()),
            nullable=False,
            comment="Location mapping, body size, trace rate used",
        ),
        sa.Column("status", sa.String(length=10), nullable=False),
        sa.Column("error", sa.Text(), nullable=True, comment="Why the analysis failed"),
        sa.Column("progress", sa.Float(), nullable=False),
        sa.Column("attempts", sa.Integer(), nullable=False),
        sa.Column("job_id", sa.BigInteger(), nullable=True, comment="procrastinate job id"),
        sa.Column(
            "metrics",
            postgresql.JSONB(astext_type=sa.Text()),
            nullable=True,
            comment="SessionMetrics.as_dict()",
        ),
        sa.Column(
            "summary",
            postgresql.JSONB(astext_type=sa.Text()),
            nullable=True,
            comment="Flat scalar metrics used by trends ({name: value})",
        ),
        sa.Column("warnings", postgresql.JSONB(astext_type=sa.Text()), nullable=True),
        sa.Column("created_by", sa.Uuid(), nullable=True),
        sa.Column("created_at", sa.DateTime(timezone=True), server_default=sa.text("now()"), nullable=False),
        sa.Column("started_at", sa.DateTime(timezone=True), nullable=True),
        sa.Column("finished_at", sa.DateTime(timezone=True), nullable=True),
        sa.CheckConstraint(
            "status <> 'failed' OR error IS NOT NULL", name=op.f("ck_analysis_failed_has_reason")
        ),
        sa.CheckConstraint(
            "status IN ('queued', 'running', 'done', 'failed')", name=op.f("ck_analysis_status_known")
        ),
        sa.CheckConstraint(
            "thigh IS NULL OR thigh IN ('left', 'right')", name=op.f("ck_analysis_thigh_known")
        ),
        sa.CheckConstraint(
            "(sensors = 3) = (thigh IS NOT NULL)", name=op.f("ck_analysis_thigh_iff_three_sensors")
        ),
        sa.CheckConstraint("progress >= 0 AND progress <= 1", name=op.f("ck_analysis_progress_fraction")),
        sa.CheckConstraint("sensors IN (2, 3, 4)", name=op.f("ck_analysis_sensors_known")),
        sa.ForeignKeyConstraint(
            ["clinic_id"], ["clinic.id"], name=op.f("fk_analysis_clinic_id_clinic"), ondelete="CASCADE"
        ),
        sa.ForeignKeyConstraint(
            ["created_by"],
            ["user_account.id"],
            name=op.f("fk_analysis_created_by_user_account"),
            ondelete="SET NULL",
        ),
        sa.ForeignKeyConstraint(
            ["recording_id"],
            ["recording.id"],
            name=op.f("fk_analysis_recording_id_recording"),
            ondelete="CASCADE",
        ),
        sa.PrimaryKeyConstraint("id", name=op.f("pk_analysis")),
    )
    op.create_index(op.f("ix_analysis_clinic_id"), "analysis", ["clinic_id"], unique=False)
    op.create_index(op.f("ix_analysis_recording_id"), "analysis", ["recording_id"], unique=False)
    op.create_table(
        "analysis_trace",
        sa.Column("analysis_id", sa.Uuid(), nullable=False),
        sa.Column(
            "name",
            sa.String(length=80),
            nullable=False,
            comment="e.g. left_shank.tilt_deg, left_shank.bias.gyr_z_dps",
        ),
        sa.Column(
            "rate_hz",
            sa.Float(),
            nullable=True,
            comment="Uniform sample rate (None: irregular, e.g. heel strikes)",
        ),
        sa.Column("t0_s", sa.Float(), nullable=False),
        sa.Column("n", sa.Integer(), nullable=False),
        sa.Column(
            "data", sa.LargeBinary(), nullable=False, comment="n little-endian float32 values (NaN = gap)"
        ),
        sa.CheckConstraint(
            "n >= 0 AND octet_length(data) = 4 * n", name=op.f("ck_analysis_trace_data_is_n_float32")
        ),
        sa.CheckConstraint("rate_hz IS NULL OR rate_hz > 0", name=op.f("ck_analysis_trace_rate_positive")),
        sa.ForeignKeyConstraint(
            ["analysis_id"],
            ["analysis.id"],
            name=op.f("fk_analysis_trace_analysis_id_analysis"),
            ondelete="CASCADE",
        ),
        sa.PrimaryKeyConstraint("analysis_id", "name", name=op.f("pk_analysis_trace")),
    )
    op.create_table(
        "step",
        sa.Column("id", sa.BigInteger(), autoincrement=True, nullable=False),
        sa.Column("analysis_id", sa.Uuid(), nullable=False),
        sa.Column("index", sa.Integer(), nullable=False),
        sa.Column("side", sa.String(length=5), nullable=False),
        sa.Column("heel_strike_s", sa.Float(), nullable=False),
        sa.Column("length_m", sa.Float(), nullable=True),
        sa.Column("duration_s", sa.Float(), nullable=True),
        sa.Column("flags", postgresql.ARRAY(sa.String(length=40)), nullable=False),
        sa.CheckConstraint("side IN ('left', 'right')", name=op.f("ck_step_side_known")),
        sa.CheckConstraint("index >= 0", name=op.f("ck_step_index_nonnegative")),
        sa.ForeignKeyConstraint(
            ["analysis_id"], ["analysis.id"], name=op.f("fk_step_analysis_id_analysis"), ondelete="CASCADE"
        ),
        sa.PrimaryKeyConstraint("id", name=op.f("pk_step")),
        sa.UniqueConstraint("analysis_id", "index", name=op.f("uq_step_analysis_id_index")),
    )


def downgrade() -> None:
    op.drop_table("step")
    op.drop_table("analysis_trace")
    op.drop_index(op.f("ix_analysis_recording_id"), table_name="analysis")
    op.drop_index(op.f("ix_analysis_clinic_id"), table_name="analysis")
    op.drop_table("analysis")
    op.drop_index(op.f("ix_recording_visit_id"), table_name="recording")
    op.drop_index(op.f("ix_recording_clinic_id"), table_name="recording")
    op.drop_table("recording")
    op.drop_index("ix_visit_patient_id_visit_at", table_name="visit")
    op.drop_index(op.f("ix_visit_clinic_id"), table_name="visit")
    op.drop_table("visit")
    op.drop_index(op.f("ix_user_session_user_id"), table_name="user_session")
    op.drop_table("user_session")
    op.drop_table("idempotency_key")
    op.drop_index(op.f("ix_patient_clinic_id"), table_name="patient")
    op.drop_table("patient")
