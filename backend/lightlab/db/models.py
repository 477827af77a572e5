"""The tables: `presets` (the current state of each preset) and `preset_versions` (every state it had);
`exercises` and `exercise_versions` likewise, and `exercise_attempts` (each check a student made).

Every write (create, update, rollback, delete) appends one row to `preset_versions` with the
whole preset as it is after the write, in the same transaction that changes `presets`: the
history is complete, and a rollback is itself a new version whose content is an old one's.
A deleted preset keeps its row (with `deleted` set) and its history, so it can be restored.
Exercises are kept the same way; their attempts are only ever appended. `meshes` holds the uploaded
mesh files as stored (so that every replica of the service draws every upload).
"""

from __future__ import annotations

from datetime import UTC, datetime
from typing import Any

from sqlalchemy import JSON, Boolean, DateTime, ForeignKey, Index, Integer, LargeBinary, String, Text, TypeDecorator
from sqlalchemy.engine import Dialect
from sqlalchemy.orm import DeclarativeBase, Mapped, mapped_column

from ..presets.metadata import AUTHOR_MAX, SLUG_MAX, TITLE_MAX


class UTCDateTime(TypeDecorator[datetime]):
    """A timezone-aware UTC datetime on every database (SQLite keeps no zone: it is added back on load)."""

    impl = DateTime(timezone=True)
    cache_ok = True

    def process_bind_param(self, value: datetime | None, dialect: Dialect) -> datetime | None:
        if value is None:
            return None
        if value.tzinfo is None:
            raise ValueError("naive datetime: give it a timezone")
        return value.astimezone(UTC)

    def process_result_value(self, value: datetime | None, dialect: Dialect) -> datetime | None:
        if value is None:
            return None
        return value.replace(tzinfo=UTC) if value.tzinfo is None else value.astimezone(UTC)


JSONType = JSON()  # not JSONB: a scene comes back exactly as it was written, key order included

SLUG_LENGTH = SLUG_MAX  # the metadata's own limits (presets/metadata.py)
TITLE_LENGTH = TITLE_MAX
AUTHOR_LENGTH = AUTHOR_MAX


class Base(DeclarativeBase):
    pass


class PresetContent:
    """What an edit writes and a version keeps: the same columns in `presets` and `preset_versions`."""

    title: Mapped[str] = mapped_column(String(TITLE_LENGTH))
    description: Mapped[str] = mapped_column(Text, default="")
    author: Mapped[str] = mapped_column(String(AUTHOR_LENGTH), default="")
    tags: Mapped[list[str]] = mapped_column(JSONType, default=list)
    scene: Mapped[dict[str, Any]] = mapped_column(JSONType)


CONTENT_FIELDS = tuple(PresetContent.__annotations__)  # title, description, author, tags, scene


class Preset(PresetContent, Base):
    """A preset as it is now (its latest version)."""

    __tablename__ = "presets"

    slug: Mapped[str] = mapped_column(String(SLUG_LENGTH), primary_key=True)
    version: Mapped[int] = mapped_column(Integer)
    created: Mapped[datetime] = mapped_column(UTCDateTime)
    updated: Mapped[datetime] = mapped_column(UTCDateTime)
    deleted: Mapped[datetime | None] = mapped_column(UTCDateTime, nullable=True, default=None)


class PresetVersion(PresetContent, Base):
    """One version of a preset: its whole content after one write."""

    __tablename__ = "preset_versions"

    slug: Mapped[str] = mapped_column(String(SLUG_LENGTH), ForeignKey("presets.slug", ondelete="CASCADE"),
                                      primary_key=True)
    version: Mapped[int] = mapped_column(Integer, primary_key=True)
    action: Mapped[str] = mapped_column(String(16))  # create | update | rollback | delete
    rolled_back_to: Mapped[int | None] = mapped_column(Integer, nullable=True, default=None)
    written: Mapped[datetime] = mapped_column(UTCDateTime)


# --------------------------------------------------------------------------- exercises

NAME_LENGTH = 80  # a student's name, as typed


class ExerciseContent:
    """What an exercise write sets and a version keeps: the same columns in `exercises` and `exercise_versions`."""

    title: Mapped[str] = mapped_column(String(TITLE_LENGTH))
    description: Mapped[str] = mapped_column(Text, default="")
    author: Mapped[str] = mapped_column(String(AUTHOR_LENGTH), default="")
    start_scene: Mapped[dict[str, Any]] = mapped_column(JSONType)
    target_scene: Mapped[dict[str, Any]] = mapped_column(JSONType)
    unlocked: Mapped[list[str]] = mapped_column(JSONType)  # dotted scene paths the student may change
    hints: Mapped[dict[str, str]] = mapped_column(JSONType, default=dict)  # unlocked path -> hint
    # {"max_channel_diff", "min_matching"}; null: the format's own rule
    tolerance: Mapped[dict[str, Any] | None] = mapped_column(JSONType, nullable=True, default=None)


EXERCISE_FIELDS = tuple(ExerciseContent.__annotations__)


class Exercise(ExerciseContent, Base):
    """An exercise as it is now (its latest version)."""

    __tablename__ = "exercises"

    slug: Mapped[str] = mapped_column(String(SLUG_LENGTH), primary_key=True)
    version: Mapped[int] = mapped_column(Integer)
    created: Mapped[datetime] = mapped_column(UTCDateTime)
    updated: Mapped[datetime] = mapped_column(UTCDateTime)
    deleted: Mapped[datetime | None] = mapped_column(UTCDateTime, nullable=True, default=None)


class ExerciseVersion(ExerciseContent, Base):
    """One version of an exercise: its whole content after one write."""

    __tablename__ = "exercise_versions"

    slug: Mapped[str] = mapped_column(String(SLUG_LENGTH), ForeignKey("exercises.slug", ondelete="CASCADE"),
                                      primary_key=True)
    version: Mapped[int] = mapped_column(Integer, primary_key=True)
    action: Mapped[str] = mapped_column(String(16))  # create | update | rollback | delete
    rolled_back_to: Mapped[int | None] = mapped_column(Integer, nullable=True, default=None)
    written: Mapped[datetime] = mapped_column(UTCDateTime)


class Attempt(Base):
    """One check of a student's image against an exercise's target, as the service judged it."""

    __tablename__ = "exercise_attempts"
    __table_args__ = (Index("ix_exercise_attempts_slug_name", "exercise_slug", "name"),)

    id: Mapped[int] = mapped_column(Integer, primary_key=True, autoincrement=True)
    exercise_slug: Mapped[str] = mapped_column(String(SLUG_LENGTH), ForeignKey("exercises.slug", ondelete="CASCADE"))
    exercise_version: Mapped[int] = mapped_column(Integer)  # the version the student checked against
    name: Mapped[str] = mapped_column(String(NAME_LENGTH))
    at: Mapped[datetime] = mapped_column(UTCDateTime)
    passed: Mapped[bool] = mapped_column(Boolean)
    message: Mapped[str] = mapped_column(Text)
    figures: Mapped[dict[str, Any]] = mapped_column(JSONType)  # the comparison's figures, heatmap left out


class StoredMesh(Base):
    """An uploaded mesh: its arrays as the render workers store them (a compressed `.npz`), by the sha256 of
    the uploaded file. Written once, never changed; removed only by the upload quota (oldest unused first)."""

    __tablename__ = "meshes"

    id: Mapped[str] = mapped_column(String(64), primary_key=True)
    data: Mapped[bytes] = mapped_column(LargeBinary)
    size: Mapped[int] = mapped_column(Integer)  # len(data): the quota counts it
    vertex_count: Mapped[int] = mapped_column(Integer)
    triangle_count: Mapped[int] = mapped_column(Integer)
    created: Mapped[datetime] = mapped_column(UTCDateTime, default=lambda: datetime.now(UTC), index=True)
