"""step.stride_m: the striking foot's stride, kept per step, so a recording whose left/right step split is not
known (sensors without a common clock) still has each foot's strides in its step table

Revision ID: 3c8d1f6a2e57
Revises: 9b3e5d2a7c41
Create Date: 2026-12-24 12:30:00+00:00
"""

from collections.abc import Sequence

import sqlalchemy as sa
from alembic import op

revision: str = "3c8d1f6a2e57"
down_revision: str | None = "9b3e5d2a7c41"
branch_labels: str | Sequence[str] | None = None
depends_on: str | Sequence[str] | None = None


def upgrade() -> None:
    op.add_column(
        "step",
        sa.Column(
            "stride_m",
            sa.Float(),
            nullable=True,
            comment="The striking foot's measured stride (heel-print displacement), m; NULL: not measured",
        ),
    )


def downgrade() -> None:
    op.drop_column("step", "stride_m")
