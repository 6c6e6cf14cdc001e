"""auth: roles' second factor, session MFA flag, login throttle, OAuth clients, append-only audit trail

Revision ID: c3a0f0000003
Revises: e90f98eb6b92
Create Date: 2026-12-13 23:40:00+00:00
"""

from collections.abc import Sequence

import sqlalchemy as sa
from alembic import op

revision: str = "c3a0f0000003"
down_revision: str | None = "e90f98eb6b92"
branch_labels: str | Sequence[str] | None = None
depends_on: str | Sequence[str] | None = None

_APPEND_ONLY = """
CREATE FUNCTION audit_event_append_only() RETURNS trigger LANGUAGE plpgsql AS $$
BEGIN
  RAISE EXCEPTION 'audit_event is append-only (% refused)', TG_OP USING ERRCODE = 'insufficient_privilege';
END $$;
CREATE TRIGGER audit_event_no_update_delete BEFORE UPDATE OR DELETE ON audit_event
  FOR EACH ROW EXECUTE FUNCTION audit_event_append_only();
CREATE TRIGGER audit_event_no_truncate BEFORE TRUNCATE ON audit_event
  FOR EACH STATEMENT EXECUTE FUNCTION audit_event_append_only();
REVOKE UPDATE, DELETE, TRUNCATE ON audit_event FROM PUBLIC;
"""


def upgrade() -> None:
    op.add_column(
        "user_account",
        sa.Column(
            "totp_secret", sa.String(length=64), nullable=True, comment="Base32 TOTP secret (RFC 6238)"
        ),
    )
    op.add_column(
        "user_account",
        sa.Column(
            "totp_confirmed_at",
            sa.DateTime(timezone=True),
            nullable=True,
            comment="When the TOTP enrolment was confirmed (NULL: not in use)",
        ),
    )
    op.add_column(
        "user_account",
        sa.Column(
            "totp_last_counter",
            sa.BigInteger(),
            nullable=True,
            comment="Time step of the last accepted code (a code is accepted once)",
        ),
    )
    op.add_column(
        "user_session",
        sa.Column(
            "mfa", sa.Boolean(), server_default="false", nullable=False, comment="Signed in with a TOTP code"
        ),
    )
    op.alter_column(
        "user_session",
        "expires_at",
        existing_type=sa.DateTime(timezone=True),
        comment="Absolute timeout",
        existing_nullable=False,
    )
    op.create_table(
        "login_throttle",
        sa.Column("key", sa.String(length=400), nullable=False),
        sa.Column("failures", sa.Integer(), nullable=False),
        sa.Column("last_failure_at", sa.DateTime(timezone=True), nullable=False),
        sa.Column("blocked_until", sa.DateTime(timezone=True), nullable=True),
        sa.PrimaryKeyConstraint("key", name=op.f("pk_login_throttle")),
    )
    op.create_table(
        "api_client",
        sa.Column("id", sa.Uuid(), nullable=False),
        sa.Column("clinic_id", sa.Uuid(), nullable=False),
        sa.Column("client_id", sa.String(length=100), nullable=False),
        sa.Column("name", sa.String(length=200), nullable=False),
        sa.Column(
            "secret_hash",
            sa.String(length=500),
            nullable=False,
            comment="argon2id hash of the client secret",
        ),
        sa.Column(
            "scopes",
            sa.String(length=500),
            nullable=False,
            comment="Space-separated scopes it may be granted",
        ),
        sa.Column("created_at", sa.DateTime(timezone=True), server_default=sa.text("now()"), nullable=False),
        sa.ForeignKeyConstraint(
            ["clinic_id"], ["clinic.id"], name=op.f("fk_api_client_clinic_id_clinic"), ondelete="CASCADE"
        ),
        sa.PrimaryKeyConstraint("id", name=op.f("pk_api_client")),
        sa.UniqueConstraint("client_id", name=op.f("uq_api_client_client_id")),
    )
    op.create_index(op.f("ix_api_client_clinic_id"), "api_client", ["clinic_id"], unique=False)
    op.create_table(
        "audit_event",
        sa.Column("id", sa.BigInteger(), autoincrement=True, nullable=False),
        sa.Column("occurred_at", sa.DateTime(timezone=True), nullable=False, comment="UTC"),
        sa.Column("clinic_id", sa.Uuid(), nullable=True),
        sa.Column(
            "actor_type", sa.String(length=20), nullable=False, comment="user, api_client or anonymous"
        ),
        sa.Column("actor_id", sa.String(length=100), nullable=True),
        sa.Column("actor_label", sa.String(length=320), nullable=True, comment="E-mail or OAuth client id"),
        sa.Column(
            "action", sa.String(length=20), nullable=False, comment="read, create, update, delete, login, …"
        ),
        sa.Column(
            "resource", sa.String(length=300), nullable=False, comment="Method and route, e.g. GET /api/v1/…"
        ),
        sa.Column("resource_id", sa.String(length=100), nullable=True, comment="The id in the route"),
        sa.Column("patient_id", sa.Uuid(), nullable=True),
        sa.Column("outcome", sa.String(length=20), nullable=False, comment="success or failure"),
        sa.Column("status_code", sa.Integer(), nullable=False),
        sa.Column("source_ip", sa.String(length=64), nullable=True),
        sa.Column("prev_hash", sa.String(length=64), nullable=False),
        sa.Column("hash", sa.String(length=64), nullable=False),
        sa.PrimaryKeyConstraint("id", name=op.f("pk_audit_event")),
    )
    op.create_index("ix_audit_event_clinic_id_id", "audit_event", ["clinic_id", "id"], unique=False)
    op.create_index("ix_audit_event_patient_id", "audit_event", ["patient_id"], unique=False)
    op.execute(_APPEND_ONLY)


def downgrade() -> None:
    op.drop_index("ix_audit_event_patient_id", table_name="audit_event")
    op.drop_index("ix_audit_event_clinic_id_id", table_name="audit_event")
    op.drop_table("audit_event")  # drops its triggers
    op.execute("DROP FUNCTION audit_event_append_only()")
    op.drop_index(op.f("ix_api_client_clinic_id"), table_name="api_client")
    op.drop_table("api_client")
    op.drop_table("login_throttle")
    op.alter_column(
        "user_session",
        "expires_at",
        existing_type=sa.DateTime(timezone=True),
        comment=None,
        existing_comment="Absolute timeout",
        existing_nullable=False,
    )
    op.drop_column("user_session", "mfa")
    op.drop_column("user_account", "totp_last_counter")
    op.drop_column("user_account", "totp_confirmed_at")
    op.drop_column("user_account", "totp_secret")
