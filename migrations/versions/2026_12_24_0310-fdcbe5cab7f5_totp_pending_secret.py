"""user_account.totp_pending_secret: a TOTP re-enrolment keeps the confirmed secret in use until the new one is
confirmed (an unconfirmed secret moves there)

Revision ID: fdcbe5cab7f5
Revises: cf4212d9d71a
Create Date: 2026-12-24 03:10:00+00:00
"""

from collections.abc import Sequence

import sqlalchemy as sa
from alembic import op

revision: str = "fdcbe5cab7f5"
down_revision: str | None = "cf4212d9d71a"
branch_labels: str | Sequence[str] | None = None
depends_on: str | Sequence[str] | None = None


def upgrade() -> None:
    op.add_column(
        "user_account",
        sa.Column(
            "totp_pending_secret",
            sa.String(length=64),
            nullable=True,
            comment="Base32 secret of an enrolment not yet confirmed (the confirmed one stays in use until then)",
        ),
    )
    op.alter_column(
        "user_account",
        "totp_secret",
        existing_type=sa.String(length=64),
        comment="Base32 TOTP secret in use (RFC 6238)",
        existing_comment="Base32 TOTP secret (RFC 6238)",
    )
    # An enrolment in progress (a secret never confirmed) becomes a pending one: totp_secret is the factor in use.
    op.execute(
        "UPDATE user_account SET totp_pending_secret = totp_secret, totp_secret = NULL "
        "WHERE totp_confirmed_at IS NULL AND totp_secret IS NOT NULL"
    )


def downgrade() -> None:
    # Before this revision an unconfirmed secret lived in totp_secret; a pending re-enrolment of a confirmed
    # factor is dropped (the confirmed factor stays, as it was in use).
    op.execute(
        "UPDATE user_account SET totp_secret = totp_pending_secret "
        "WHERE totp_secret IS NULL AND totp_pending_secret IS NOT NULL"
    )
    op.alter_column(
        "user_account",
        "totp_secret",
        existing_type=sa.String(length=64),
        comment="Base32 TOTP secret (RFC 6238)",
        existing_comment="Base32 TOTP secret in use (RFC 6238)",
    )
    op.drop_column("user_account", "totp_pending_secret")
