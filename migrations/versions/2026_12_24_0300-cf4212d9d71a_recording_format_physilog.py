"""recording: the format "physilog" (Gait Up Physilog CSV exports) is known

Revision ID: cf4212d9d71a
Revises: 215757e8013c
Create Date: 2026-12-24 03:00:00+00:00
"""

from collections.abc import Sequence

from alembic import op

revision: str = "cf4212d9d71a"
down_revision: str | None = "215757e8013c"
branch_labels: str | Sequence[str] | None = None
depends_on: str | Sequence[str] | None = None

_BEFORE = "format IN ('canonical', 'metabase', 'apdm_h5', 'wide_csv', 'hugadb')"
_AFTER = "format IN ('canonical', 'metabase', 'apdm_h5', 'wide_csv', 'hugadb', 'physilog')"


def upgrade() -> None:
    op.drop_constraint(op.f("ck_recording_format_known"), "recording", type_="check")
    op.create_check_constraint(op.f("ck_recording_format_known"), "recording", _AFTER)


def downgrade() -> None:
    # Refused (by the check) while physilog recordings exist: delete or convert them first.
    op.drop_constraint(op.f("ck_recording_format_known"), "recording", type_="check")
    op.create_check_constraint(op.f("ck_recording_format_known"), "recording", _BEFORE)
