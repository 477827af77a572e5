"""uploaded meshes in the database, so that every replica draws every upload

Revision ID: 0004_meshes
Revises: 0003_exercise_rollbacks
Create Date: 2026-12-15
"""

from __future__ import annotations

from collections.abc import Sequence

import sqlalchemy as sa
from alembic import op

revision: str = "0004_meshes"
down_revision: str | None = "0003_exercise_rollbacks"
branch_labels: str | Sequence[str] | None = None
depends_on: str | Sequence[str] | None = None


def upgrade() -> None:
    # The uploads a data folder already holds are adopted by the service at its next start (it knows the
    # folder; a migration does not).
    op.create_table(
        "meshes",
        sa.Column("id", sa.String(64), primary_key=True),
        sa.Column("data", sa.LargeBinary(), nullable=False),
        sa.Column("size", sa.Integer(), nullable=False),
        sa.Column("vertex_count", sa.Integer(), nullable=False),
        sa.Column("triangle_count", sa.Integer(), nullable=False),
        sa.Column("created", sa.DateTime(timezone=True), nullable=False),
    )
    op.create_index("ix_meshes_created", "meshes", ["created"])


def downgrade() -> None:
    op.drop_index("ix_meshes_created", table_name="meshes")
    op.drop_table("meshes")
