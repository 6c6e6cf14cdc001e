"""user_account.deactivated_at and api_client.revoked_at: a clinic can remove a user's or an EHR client's access
(and give a user's back) without deleting the row the audit trail names

Revision ID: 9b3e5d2a7c41
Revises: f7a2c4e91b03
Create Date: 2026-12-24 03:45:00+00:00
"""

from collections.abc import Sequence

import sqlalchemy as sa
from alembic import op

revision: str = "9b3e5d2a7c41"
down_revision: str | None = "f7a2c4e91b03"
branch_labels: str | Sequence[str] | None = None
depends_on: str | Sequence[str] | None = None


def upgrade() -> None:
    op.add_column(
        "user_account",
        sa.Column(
            "deactivated_at",
            sa.DateTime(timezone=True),
            nullable=True,
            comment="When an admin deactivated the user (NULL: active); a deactivated user cannot sign in",
        ),
    )
    op.add_column(
        "api_client",
        sa.Column(
            "revoked_at",
            sa.DateTime(timezone=True),
            nullable=True,
            comment="When an admin revoked the client (NULL: active); its tokens are refused from then on",
        ),
    )


def downgrade() -> None:
    # Dropping the columns would give a deactivated user or a revoked client its access back: refuse while
    # any exists (reactivate or delete them first, on purpose).
    bind = op.get_bind()
    users = bind.scalar(sa.text("SELECT count(*) FROM user_account WHERE deactivated_at IS NOT NULL"))
    clients = bind.scalar(sa.text("SELECT count(*) FROM api_client WHERE revoked_at IS NOT NULL"))
    if users or clients:
        raise RuntimeError(
            f"downgrade refused: {users} deactivated user(s) and {clients} revoked API client(s) would get "
            "their access back; reactivate or delete them first"
        )
    op.drop_column("api_client", "revoked_at")
    op.drop_column("user_account", "deactivated_at")
