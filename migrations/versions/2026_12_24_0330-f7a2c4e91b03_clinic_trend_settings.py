"""clinic: the configuration and method trends and reports show, and the minimum of steps behind a mean

Revision ID: f7a2c4e91b03
Revises: fdcbe5cab7f5
Create Date: 2026-12-24 03:30:00+00:00
"""

from collections.abc import Sequence

import sqlalchemy as sa
from alembic import op

revision: str = "f7a2c4e91b03"
down_revision: str | None = "fdcbe5cab7f5"
branch_labels: str | Sequence[str] | None = None
depends_on: str | Sequence[str] | None = None


def upgrade() -> None:
    op.add_column(
        "clinic",
        sa.Column(
            "trend_sensors",
            sa.SmallInteger(),
            nullable=True,
            comment="Sensor configuration trends and reports show (NULL: the most sensors each visit was "
            "analysed with)",
        ),
    )
    op.add_column(
        "clinic",
        sa.Column(
            "trend_method",
            sa.String(length=40),
            server_default=sa.text("'best'"),
            nullable=False,
            comment="Estimator trends and reports show",
        ),
    )
    op.add_column(
        "clinic",
        sa.Column(
            "min_steps_for_mean",
            sa.Integer(),
            server_default=sa.text("10"),
            nullable=False,
            comment="Fewer steps in the means than this: the visit's means are marked unreliable",
        ),
    )
    op.create_check_constraint(
        op.f("ck_clinic_trend_sensors_known"), "clinic", "trend_sensors IS NULL OR trend_sensors IN (2, 3, 4)"
    )
    op.create_check_constraint(
        op.f("ck_clinic_min_steps_for_mean_positive"), "clinic", "min_steps_for_mean >= 1"
    )


def downgrade() -> None:
    op.drop_constraint(op.f("ck_clinic_min_steps_for_mean_positive"), "clinic", type_="check")
    op.drop_constraint(op.f("ck_clinic_trend_sensors_known"), "clinic", type_="check")
    op.drop_column("clinic", "min_steps_for_mean")
    op.drop_column("clinic", "trend_method")
    op.drop_column("clinic", "trend_sensors")
