"""sensor assignments (MAC / serial → location) and column-mapping templates of a clinic

Revision ID: e90f98eb6b92
Revises: 094947cc2502
Create Date: 2026-12-13 23:24:00.000000+00:00
"""

from collections.abc import Sequence

import sqlalchemy as sa
from alembic import op
from sqlalchemy.dialects import postgresql

revision: str = "e90f98eb6b92"
down_revision: str | None = "094947cc2502"
branch_labels: str | Sequence[str] | None = None
depends_on: str | Sequence[str] | None = None


def upgrade() -> None:
    op.create_table(
        "sensor_assignment",
        sa.Column("id", sa.Uuid(), nullable=False),
        sa.Column("clinic_id", sa.Uuid(), nullable=False),
        sa.Column(
            "device_id",
            sa.String(length=64),
            nullable=False,
            comment="Normalised MAC (EB:94:2C:ED:94:72) or serial (upper case)",
        ),
        sa.Column("location", sa.String(length=40), nullable=False, comment="Body location, e.g. left_shank"),
        sa.Column("updated_by", sa.Uuid(), nullable=True),
        sa.Column("updated_at", sa.DateTime(timezone=True), server_default=sa.text("now()"), nullable=False),
        sa.CheckConstraint(
            "device_id ~ '^[A-Z0-9][A-Z0-9._:-]*$'", name=op.f("ck_sensor_assignment_device_id_normalised")
        ),
        sa.CheckConstraint("location ~ '^[a-z][a-z_]*$'", name=op.f("ck_sensor_assignment_location_known")),
        sa.ForeignKeyConstraint(
            ["clinic_id"],
            ["clinic.id"],
            name=op.f("fk_sensor_assignment_clinic_id_clinic"),
            ondelete="CASCADE",
        ),
        sa.ForeignKeyConstraint(
            ["updated_by"],
            ["user_account.id"],
            name=op.f("fk_sensor_assignment_updated_by_user_account"),
            ondelete="SET NULL",
        ),
        sa.PrimaryKeyConstraint("id", name=op.f("pk_sensor_assignment")),
        sa.UniqueConstraint("clinic_id", "device_id", name=op.f("uq_sensor_assignment_clinic_id_device_id")),
    )
    op.create_index(op.f("ix_sensor_assignment_clinic_id"), "sensor_assignment", ["clinic_id"], unique=False)
    op.create_table(
        "column_template",
        sa.Column("id", sa.Uuid(), nullable=False),
        sa.Column("clinic_id", sa.Uuid(), nullable=False),
        sa.Column("name", sa.String(length=100), nullable=False, comment="Unique within the clinic"),
        sa.Column(
            "mapping",
            postgresql.JSONB(astext_type=sa.Text()),
            nullable=False,
            comment="ColumnMapping.to_dict(): time_column, time_unit, delimiter, columns[]",
        ),
        sa.Column("created_by", sa.Uuid(), nullable=True),
        sa.Column("created_at", sa.DateTime(timezone=True), server_default=sa.text("now()"), nullable=False),
        sa.Column("updated_at", sa.DateTime(timezone=True), server_default=sa.text("now()"), nullable=False),
        sa.CheckConstraint("length(trim(name)) > 0", name=op.f("ck_column_template_name_not_blank")),
        sa.CheckConstraint(
            "jsonb_typeof(mapping) = 'object'", name=op.f("ck_column_template_mapping_is_object")
        ),
        sa.ForeignKeyConstraint(
            ["clinic_id"], ["clinic.id"], name=op.f("fk_column_template_clinic_id_clinic"), ondelete="CASCADE"
        ),
        sa.ForeignKeyConstraint(
            ["created_by"],
            ["user_account.id"],
            name=op.f("fk_column_template_created_by_user_account"),
            ondelete="SET NULL",
        ),
        sa.PrimaryKeyConstraint("id", name=op.f("pk_column_template")),
        sa.UniqueConstraint("clinic_id", "name", name=op.f("uq_column_template_clinic_id_name")),
    )
    op.create_index(op.f("ix_column_template_clinic_id"), "column_template", ["clinic_id"], unique=False)
    op.add_column(
        "recording",
        sa.Column(
            "column_mapping",
            postgresql.JSONB(astext_type=sa.Text()),
            nullable=True,
            comment="The column mapping a wide CSV was imported with (a copy of the template used)",
        ),
    )


def downgrade() -> None:
    op.drop_column("recording", "column_mapping")
    op.drop_index(op.f("ix_column_template_clinic_id"), table_name="column_template")
    op.drop_table("column_template")
    op.drop_index(op.f("ix_sensor_assignment_clinic_id"), table_name="sensor_assignment")
    op.drop_table("sensor_assignment")
