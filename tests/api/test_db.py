"""The database layer: migrations match the models, timestamps are UTC, crud's guarantees without the API."""

from __future__ import annotations

from datetime import UTC

import pytest
from alembic.autogenerate import compare_metadata
from alembic.migration import MigrationContext

from lightlab.db import crud
from lightlab.db.models import Base
from lightlab.db.session import current_revision, make_engine, session_factory, upgrade
from support import small_scene


def test_migrations_create_exactly_the_models(engine_url: str) -> None:
    engine = make_engine(engine_url)
    try:
        assert current_revision(engine) is None
        assert upgrade(engine) == "0004_meshes"
        assert upgrade(engine) == "0004_meshes"  # a second start changes nothing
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
            preset, rows = crud.list_versions(session, slug="p")
            assert preset.version == 2 and [v.version for v in rows] == [2, 1]
            with pytest.raises(crud.PresetNotFoundError):
                crud.get_preset(session, slug="nobody")
            with pytest.raises(crud.VersionNotFoundError):
                crud.get_version(session, slug="p", version=3)
    finally:
        engine.dispose()


def test_a_delete_without_a_version_is_never_stale(engine_url: str, monkeypatch: pytest.MonkeyPatch) -> None:
    """An edit that commits while a delete without a version runs must not make the delete a 409."""
    from sqlalchemy import event

    engine = make_engine(engine_url)
    upgrade(engine)
    sessions = session_factory(engine)
    content = crud.Content(title="T", description="", author="", tags=[], scene=small_scene())
    updates: list[str] = []
    event.listen(engine, "before_cursor_execute",
                 lambda _c, _cur, statement, *_: updates.append(statement)
                 if statement.lstrip().upper().startswith("UPDATE PRESETS") else None)
    real_get = crud.get_preset
    raced: list[int] = []

    def racing_get(session: object, **kwargs: object) -> object:
        if not updates and not raced:  # a read before the delete's UPDATE: another client edits now
            raced.append(1)
            with sessions() as other:
                crud.update_preset(other, slug="p", expected_version=1, changes={"title": "edited"})
        return real_get(session, **kwargs)  # type: ignore[arg-type]

    try:
        with sessions() as session:
            crud.create_preset(session, slug="p", content=content)
        updates.clear()
        monkeypatch.setattr(crud, "get_preset", racing_get)
        with sessions() as session:
            deleted = crud.delete_preset(session, slug="p")
        assert deleted.deleted is not None
        monkeypatch.setattr(crud, "get_preset", real_get)
        with sessions() as session:
            with pytest.raises(crud.PresetNotFoundError):
                crud.get_preset(session, slug="p")
            with pytest.raises(crud.PresetNotFoundError):  # already deleted
                crud.delete_preset(session, slug="p")
            with pytest.raises(crud.PresetNotFoundError):
                crud.delete_preset(session, slug="never-was")
    finally:
        engine.dispose()


@pytest.mark.parametrize(("url", "expected"), [
    ("postgres://u:p@h/db", "postgresql+psycopg://u:p@h/db"),
    ("postgresql://u@h:5432/db", "postgresql+psycopg://u@h:5432/db"),
    ("postgresql+psycopg://u@h/db", "postgresql+psycopg://u@h/db"),
    ("sqlite:///data/lab.db", "sqlite:///data/lab.db"),
])
def test_normalize_url_picks_psycopg(url: str, expected: str) -> None:
    from lightlab.api.config import Settings
    from lightlab.db.session import normalize_url

    assert normalize_url(url) == expected
    assert Settings(database_url=url).sqlalchemy_url == expected
