"""audit: counters that bound the entries of denied anonymous requests (per address and overall); outcome
"denied"

Revision ID: 215757e8013c
Revises: d4b1e7a90c15
Create Date: 2026-12-14 00:52:00+00:00
"""

from collections.abc import Sequence

import sqlalchemy as sa
from alembic import op

revision: str = "215757e8013c"
down_revision: str | None = "d4b1e7a90c15"
branch_labels: str | Sequence[str] | None = None
depends_on: str | Sequence[str] | None = None


def upgrade() -> None:
    op.create_table(
        "audit_throttle",
        sa.Column("key", sa.String(length=120), nullable=False),
        sa.Column("window_start", sa.DateTime(timezone=True), nullable=False),
        sa.Column("logged", sa.Integer(), nullable=False, comment="Denied requests itemised in this window"),
        sa.Column(
            "suppressed", sa.Integer(), nullable=False, comment="Denied requests only counted in this window"
        ),
        sa.PrimaryKeyConstraint("key", name=op.f("pk_audit_throttle")),
    )
    op.alter_column(
        "audit_event",
        "outcome",
        existing_type=sa.String(length=20),
        existing_nullable=False,
        comment="success, failure or denied",
        existing_comment="success or failure",
    )


def downgrade() -> None:
    op.alter_column(
        "audit_event",
        "outcome",
        existing_type=sa.String(length=20),
        existing_nullable=False,
        comment="success or failure",
        existing_comment="success, failure or denied",
    )
    op.drop_table("audit_throttle")
