"""Presets: the lessons shipped with the lab (read-only) and the instructors' (in the database).

Reads are open. Writes need the instructor token and name the version they started from; every
write keeps the earlier versions (`/versions`), and `/rollback` brings an earlier one back as the
next version. A deleted preset keeps its history and can be restored by a rollback.
"""

from __future__ import annotations

import dataclasses
import logging
import re
from typing import Annotated, Any

from fastapi import APIRouter, Depends, Path, Query, Response
from sqlalchemy.exc import SQLAlchemyError

from ...db import crud
from ...db.models import Preset, PresetVersion
from ...presets import Lesson
from ...presets.course import Course
from ...presets.metadata import SLUG_MAX, SLUG_PATTERN
from ..database import database_unavailable
from ..deps import AppState, InstructorDep, SessionDep, StateDep
from ..errors import ApiError, responses, stale_version
from ..scenes import check_assets, parse
from ..schemas import (
    CoursePlace,
    PresetCreate,
    PresetFix,
    PresetPublic,
    PresetRollback,
    PresetsPublic,
    PresetSummary,
    PresetUpdate,
    PresetVersionPublic,
    PresetVersionsPublic,
    PresetVersionSummary,
)

log = logging.getLogger("lightlab.api")

router = APIRouter(prefix="/presets", tags=["presets"])

SlugPath = Annotated[str, Path(description="the preset's slug", max_length=200)]
VersionPath = Annotated[int, Path(description="a version number", ge=1, le=2**31 - 1)]
WRITE_ERRORS = (400, 401, 403, 413, 422, 429, 503)


def _summary_fields(item: Lesson | Preset, course: Course | None = None) -> dict[str, Any]:
    """The fields of a PresetSummary: of a lesson (version 1, placed in `course`) or of an instructor's preset."""
    version, source = (1, "lesson") if isinstance(item, Lesson) else (item.version, "instructor")
    place = course.places.get(item.slug) if course is not None and isinstance(item, Lesson) else None
    return {"slug": item.slug, "title": item.title, "description": item.description, "author": item.author,
            "tags": list(item.tags), "created": item.created, "updated": item.updated,
            "version": version, "source": source,
            "course": None if place is None else CoursePlace(**dataclasses.asdict(place))}


def _lesson(lesson: Lesson, course: Course) -> PresetPublic:
    fix = lesson.fix
    return PresetPublic(**_summary_fields(lesson, course), scene=lesson.scene, things_to_try=list(lesson.things_to_try),
                        fix=None if fix is None else PresetFix(mistake=fix.mistake, fix=fix.fix, scene=fix.scene,
                                                               differs=fix.differs.box))


def _full(preset: Preset) -> PresetPublic:
    return PresetPublic(**_summary_fields(preset), scene=preset.scene)


def _valid_slug(slug: str) -> bool:
    return len(slug) <= SLUG_MAX and re.match(SLUG_PATTERN, slug) is not None


def _not_found(slug: str, exc: crud.PresetNotFoundError | None = None) -> ApiError:
    if exc is not None and exc.deleted is not None:
        return ApiError(404, f"preset {slug!r} was deleted at {exc.deleted.isoformat()}; its versions are at "
                             f"/api/presets/{slug}/versions and a rollback restores it")
    return ApiError(404, f"no preset {slug!r}")


def _refuse_lesson(state: AppState, slug: str) -> None:
    if slug in state.lessons.lessons:
        raise ApiError(403, f"{slug!r} is a lesson preset shipped with the lab: read-only (create an instructor "
                            "preset with another slug from its scene)", "slug")


def _writable_slug(slug: SlugPath, state: StateDep) -> str:
    """The slug of a write route: 403 for a lesson's, 404 for one no preset can have."""
    _refuse_lesson(state, slug)
    if not _valid_slug(slug):
        raise _not_found(slug)
    return slug


# After InstructorDep in a route's parameters: the token is checked first.
WritableSlug = Annotated[str, Depends(_writable_slug)]


def _checked_scene(state: AppState, scene: dict[str, Any]) -> dict[str, Any]:
    """The scene as given, once it is valid and every asset it names exists (else 422 at `scene.<path>`)."""
    check_assets(parse(scene, "scene", state.jobs.policy.limits), state.meshes.triangles, "scene")
    return scene


def _stale(exc: crud.StaleVersionError, session: SessionDep) -> ApiError:
    """409 with who wrote the current version and when, and that preset under `error.current`."""
    try:
        current: Preset | None = crud.get_preset(session, slug=exc.slug, include_deleted=True)
    except crud.PresetNotFoundError:
        current = None
    return stale_version("preset", exc.slug, exc.expected, exc.current, current,
                         None if current is None else _full(current).model_dump(mode="json"))


# --------------------------------------------------------------------------- reads


@router.get("", summary="List the presets", response_model=PresetsPublic)
def list_presets(state: StateDep, session: SessionDep) -> PresetsPublic:
    """The lesson presets (`source: "lesson"`), then the instructors' (`source: "instructor"`), each by slug.
    While the database is unreachable the lessons are still listed, and `unavailable` says why the
    instructors' presets are missing."""
    lessons = sorted(state.lessons.lessons.values(), key=lambda lesson: lesson.slug)
    data = [PresetSummary(**_summary_fields(lesson, state.lessons.course)) for lesson in lessons]
    try:
        stored = crud.list_presets(session)
    except SQLAlchemyError as exc:
        down = database_unavailable(exc)
        if down is None:
            raise
        log.warning("listing presets without the instructors': %s", down.cause)
        return PresetsPublic(data=data, count=len(data), unavailable=down.message())
    data += [PresetSummary(**_summary_fields(p)) for p in stored if p.slug not in state.lessons.lessons]
    return PresetsPublic(data=data, count=len(data))


@router.get("/{slug}", summary="One preset, with its scene", response_model=PresetPublic,
            responses=responses(404, 503))
def get_preset(slug: SlugPath, state: StateDep, session: SessionDep) -> PresetPublic:
    lesson = state.lessons.lessons.get(slug)
    if lesson is not None:
        return _lesson(lesson, state.lessons.course)
    if not _valid_slug(slug):
        raise _not_found(slug)
    try:
        return _full(crud.get_preset(session, slug=slug))
    except crud.PresetNotFoundError as exc:
        raise _not_found(slug, exc) from None


def _version_summary(row: PresetVersion) -> PresetVersionSummary:
    return PresetVersionSummary(version=row.version, action=row.action,
                                rolled_back_to=row.rolled_back_to, written=row.written, title=row.title)


@router.get("/{slug}/versions", summary="The history of an instructor preset", response_model=PresetVersionsPublic,
            responses=responses(404, 503))
def list_versions(slug: SlugPath, state: StateDep, session: SessionDep) -> PresetVersionsPublic:
    """Every version, newest first; a deleted preset's too (a rollback restores it)."""
    if slug in state.lessons.lessons:
        raise ApiError(404, f"{slug!r} is a lesson preset: lessons have no history (they change with the lab)")
    if not _valid_slug(slug):
        raise _not_found(slug)
    try:
        preset, rows = crud.list_versions(session, slug=slug)
    except crud.PresetNotFoundError:
        raise _not_found(slug) from None
    return PresetVersionsPublic(slug=slug, current_version=preset.version, deleted=preset.deleted,
                                data=[_version_summary(r) for r in rows], count=len(rows))


@router.get("/{slug}/versions/{version}", summary="One version of an instructor preset",
            response_model=PresetVersionPublic, responses=responses(404, 503))
def get_version(slug: SlugPath, version: VersionPath, session: SessionDep) -> PresetVersionPublic:
    if not _valid_slug(slug):
        raise _not_found(slug)
    try:
        row = crud.get_version(session, slug=slug, version=version)
    except crud.PresetNotFoundError:
        raise _not_found(slug) from None
    except crud.VersionNotFoundError as exc:
        raise ApiError(404, f"preset {slug!r} has no version {version} (its versions are 1..{exc.latest})") from None
    return PresetVersionPublic(**_version_summary(row).model_dump(), slug=row.slug, description=row.description,
                               author=row.author, tags=list(row.tags), scene=row.scene)


# --------------------------------------------------------------------------- writes


@router.post("", summary="Create an instructor preset", status_code=201, response_model=PresetPublic,
             responses=responses(*WRITE_ERRORS, 409))
def create_preset(body: PresetCreate, _: InstructorDep, state: StateDep, session: SessionDep,
                  response: Response) -> PresetPublic:
    """Version 1 of a new preset (or the next version of a deleted one with this slug, keeping its history)."""
    _refuse_lesson(state, body.slug)
    content = crud.Content(title=body.title, description=body.description, author=body.author,
                           tags=list(body.tags), scene=_checked_scene(state, body.scene))
    try:
        preset = crud.create_preset(session, slug=body.slug, content=content)
    except crud.SlugTakenError:
        raise ApiError(409, f"there is already a preset {body.slug!r}: edit it (PATCH) or choose another slug",
                       "slug") from None
    response.headers["Location"] = f"/api/presets/{preset.slug}"
    return _full(preset)


@router.patch("/{slug}", summary="Edit an instructor preset", response_model=PresetPublic,
              responses=responses(*WRITE_ERRORS, 404, 409))
def update_preset(_: InstructorDep, slug: WritableSlug, body: PresetUpdate, state: StateDep,
                  session: SessionDep) -> PresetPublic:
    """Change the fields given; `version` is the version the edit started from (a stale one gets 409 with
    the current version, in the message and in `X-Current-Version`)."""
    changes = body.model_dump(exclude_none=True, exclude={"version", "scene"})
    if body.scene is not None:
        changes["scene"] = _checked_scene(state, body.scene)
    if not changes:
        raise ApiError(422, "nothing to change: give at least one of title, description, author, tags, scene")
    try:
        return _full(crud.update_preset(session, slug=slug, expected_version=body.version, changes=changes))
    except crud.PresetNotFoundError as exc:
        raise _not_found(slug, exc) from None
    except crud.StaleVersionError as exc:
        raise _stale(exc, session) from None


@router.post("/{slug}/rollback", summary="Bring an earlier version back", response_model=PresetPublic,
             responses=responses(*WRITE_ERRORS, 404, 409))
def rollback_preset(_: InstructorDep, slug: WritableSlug, body: PresetRollback,
                    session: SessionDep) -> PresetPublic:
    """The content of `to_version` becomes the next version (history is never rewritten); restores a
    deleted preset too."""
    try:
        return _full(crud.rollback_preset(session, slug=slug, to_version=body.to_version,
                                          expected_version=body.version))
    except crud.PresetNotFoundError:
        raise _not_found(slug) from None
    except crud.VersionNotFoundError as exc:
        raise ApiError(404, f"preset {slug!r} has no version {exc.version} (its versions are 1..{exc.latest})",
                       "to_version") from None
    except crud.StaleVersionError as exc:
        raise _stale(exc, session) from None


@router.delete("/{slug}", summary="Delete an instructor preset", status_code=204, response_class=Response,
               responses={204: {"description": "Deleted (its history is kept)"},
                          **responses(401, 403, 429, 503, 404, 409, 422)})
def delete_preset(_: InstructorDep, slug: WritableSlug, session: SessionDep,
                  version: Annotated[int | None, Query(ge=1, le=2**31 - 1,
                                                       description="the version the deletion started from; "
                                                                   "a stale one gets 409")] = None) -> Response:
    try:
        crud.delete_preset(session, slug=slug, expected_version=version)
    except crud.PresetNotFoundError as exc:
        raise _not_found(slug, exc) from None
    except crud.StaleVersionError as exc:
        raise _stale(exc, session) from None
    return Response(status_code=204)
