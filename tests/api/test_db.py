"""The database layer: migrations match the models, timestamps are UTC, crud's guarantees without the API."""

from __future__ import annotations

from datetime import UTC
from pathlib import Path

import pytest
from alembic.autogenerate import compare_metadata
from alembic.migration import MigrationContext

from lightlab.db import crud
from lightlab.db.models import Base
from lightlab.db.session import current_revision, make_engine, session_factory, upgrade

from .conftest import small_scene


@pytest.fixture
def engine_url(tmp_path: Path, database_url: str | None) -> str:
    if database_url is None:
        return f"sqlite:///{tmp_path / 'lab.db'}"
    return database_url.replace("postgresql://", "postgresql+psycopg://", 1)


def test_migrations_create_exactly_the_models(engine_url: str) -> None:
    engine = make_engine(engine_url)
    try:
        assert current_revision(engine) is None
        assert upgrade(engine) == "0001_presets"
        assert upgrade(engine) == "0001_presets"  # a second start changes nothing
        with engine.connect() as connection:
            diff = compare_metadata(MigrationContext.configure(connection, opts={"compare_type": True}),
                                    Base.metadata)
        assert diff == []
    finally:
        engine.dispose()


def test_crud_versions_and_utc_times(engine_url: str) -> None:
    engine = make_engine(engine_url)
    upgrade(engine)
    sessions = session_factory(engine)
    content = crud.Content(title="T", description="", author="", tags=["a"], scene=small_scene())
    try:
        with sessions() as session:
            preset = crud.create_preset(session, slug="p", content=content)
            assert preset.version == 1 and preset.created.tzinfo is not None
            with pytest.raises(crud.SlugTakenError):
                crud.create_preset(session, slug="p", content=content)
            crud.update_preset(session, slug="p", expected_version=1, changes={"title": "U"})
            with pytest.raises(crud.StaleVersionError) as stale:
                crud.update_preset(session, slug="p", expected_version=1, changes={"title": "V"})
            assert stale.value.current == 2
            with pytest.raises(ValueError, match="not content fields"):
                crud.update_preset(session, slug="p", expected_version=2, changes={"version": 9})
        with sessions() as session:
            got = crud.get_preset(session, slug="p")
            assert got.title == "U" and got.updated.utcoffset() == UTC.utcoffset(None)
            assert [v.version for v in crud.list_versions(session, slug="p")] == [2, 1]
            with pytest.raises(crud.PresetNotFoundError):
                crud.get_preset(session, slug="nobody")
            with pytest.raises(crud.VersionNotFoundError):
                crud.get_version(session, slug="p", version=3)
    finally:
        engine.dispose()
