"""Exercises: a start scene, a target scene whose image the student reproduces, the parameters the student may
change, hints, and the comparison rule; the students' checks are recorded as attempts.

Students read an exercise without its target scene (they see its image, `target.png`) and post their
image to `check`. Instructors (the token) write exercises, versioned like presets (a stale edit gets
409 naming who wrote the current version and when; every write keeps the earlier versions, `/versions`,
and `/rollback` brings an earlier one back as the next version, restoring a deleted exercise too), read
them whole with `?full=1`, and read the attempts as JSON or CSV. The history is the instructors' only:
it holds the target scenes.
"""

from __future__ import annotations

import base64
import csv
import hashlib
import io
import logging
import math
import re
import unicodedata
from datetime import datetime
from typing import Annotated, Any, Literal

from fastapi import APIRouter, Depends, Header, Path, Query, Request, Response
from fastapi.security import HTTPAuthorizationCredentials
from sqlalchemy.orm import Session
from starlette.concurrency import run_in_threadpool

from ...db import crud
from ...db.models import NAME_LENGTH, Exercise, ExerciseVersion
from ...exercises import Tolerance, UnlockedPathError, check_unlocked, filled, first_locked_change, is_unlocked
from ...presets.metadata import SLUG_MAX, SLUG_PATTERN
from ..cache import cache_key, etag_matches
from ..deps import AppState, InstructorDep, SessionDep, StateDep, bearer, require_instructor
from ..errors import ApiError, responses, stale_version
from ..render_pool import CompareJob, FeedbackJob, RenderJob
from ..scenes import PreparedScene, prepare
from ..schemas import (
    SCENE_REF,
    AttemptPublic,
    AttemptReceipt,
    AttemptsPublic,
    CompareResult,
    ExerciseCheck,
    ExerciseCreate,
    ExerciseFull,
    ExercisePublic,
    ExerciseRollback,
    ExercisesPublic,
    ExerciseSummary,
    ExerciseUpdate,
    ExerciseVersionPublic,
    ExerciseVersionsPublic,
    ExerciseVersionSummary,
)
from ._multipart import file_field, multipart_body, read_form, read_limited, text_field
from .compare import _check_png

log = logging.getLogger("lightlab.api")

router = APIRouter(prefix="/exercises", tags=["exercises"])

RENDERER = "reference"
SlugPath = Annotated[str, Path(description="the exercise's slug", max_length=200)]
VersionPath = Annotated[int, Path(description="a version number", ge=1, le=2**31 - 1)]
Credentials = Annotated[HTTPAuthorizationCredentials | None, Depends(bearer)]
WRITE_ERRORS = (400, 401, 403, 413, 422, 429, 503)
CONTENT = ("title", "description", "author", "start_scene", "target_scene", "unlocked", "hints", "tolerance")
CSV_COLUMNS = ("name", "at", "passed", "message", "first_success", "exercise_version")

CHECK_BODY = multipart_body(
    {
        "scene": {"allOf": [{"$ref": SCENE_REF}], "description": "the student's scene, as JSON text: the start scene "
                  "with only unlocked paths changed"},
        "image": {"type": "string", "format": "binary",
                  "description": "the student's image (the page's snapshot), a PNG of the target's viewport size"},
        "name": {"type": "string", "minLength": 1, "maxLength": NAME_LENGTH,
                 "description": "the student's name as typed (trimmed; 1 to 80 characters)"},
    },
    required=["scene", "image", "name"],
    encoding={"scene": {"contentType": "application/json"}, "image": {"contentType": "image/png"}},
)


# --------------------------------------------------------------------------- helpers


def _valid_slug(slug: str) -> bool:
    return len(slug) <= SLUG_MAX and re.match(SLUG_PATTERN, slug) is not None


def _not_found(slug: str, exc: crud.ExerciseNotFoundError | None = None) -> ApiError:
    if exc is not None and exc.deleted is not None:
        return ApiError(404, f"exercise {slug!r} was deleted at {exc.deleted.isoformat()}; its versions are at "
                             f"/api/exercises/{slug}/versions and a rollback (or creating it again) restores it")
    return ApiError(404, f"no exercise {slug!r}")


def _get(session: Session, slug: str, *, include_deleted: bool = False) -> Exercise:
    if not _valid_slug(slug):
        raise _not_found(slug)
    try:
        return crud.get_exercise(session, slug=slug, include_deleted=include_deleted)
    except crud.ExerciseNotFoundError as exc:
        raise _not_found(slug, exc) from None


def _load(state: AppState, slug: str) -> Exercise:
    """The exercise (not deleted), from a session of its own: for the async routes, in a thread."""
    with state.sessions() as session:
        return _get(session, slug)


def _public_fields(exercise: Exercise) -> dict[str, Any]:
    return {"slug": exercise.slug, "title": exercise.title, "description": exercise.description,
            "version": exercise.version, "start_scene": exercise.start_scene, "unlocked": list(exercise.unlocked),
            "hints": dict(exercise.hints), "tolerance": exercise.tolerance,
            "target_image": f"/api/exercises/{exercise.slug}/target.png?v={exercise.version}"}


def _public(exercise: Exercise) -> ExercisePublic:
    return ExercisePublic(**_public_fields(exercise))


def _full(exercise: Exercise) -> ExerciseFull:
    return ExerciseFull(**_public_fields(exercise), target_scene=exercise.target_scene, author=exercise.author,
                        created=exercise.created, updated=exercise.updated)


def _prepared(state: AppState, scene: str | dict[str, Any], prefix: str) -> PreparedScene:
    """An instructor's scene (stored, or in a write's body, bounded by its size), checked here."""
    return prepare(scene, renderer=RENDERER, policy=state.jobs.policy, triangles_of=state.meshes.triangles,
                   prefix=prefix)


def _check_content(state: AppState, content: dict[str, Any]) -> None:
    """The scenes are valid and drawable here, of one size; the unlocked paths are in the start scene and every
    hint is for an unlocked path. Else a 422 naming the field."""
    start = _prepared(state, content["start_scene"], "start_scene").scene
    target = _prepared(state, content["target_scene"], "target_scene").scene
    if (start.viewport.width, start.viewport.height) != (target.viewport.width, target.viewport.height):
        raise ApiError(422, f"target_scene.viewport: is {target.viewport.width}x{target.viewport.height}, the start "
                            f"scene's is {start.viewport.width}x{start.viewport.height}: the student's image is "
                            "compared with the target's, so they must be the same size", "target_scene.viewport")
    unlocked: list[str] = content["unlocked"]
    try:
        check_unlocked(unlocked, filled(start))
    except UnlockedPathError as exc:
        raise ApiError(422, f"unlocked[{exc.index}]: {exc.message}", f"unlocked[{exc.index}]") from None
    for path in content["hints"]:
        if not is_unlocked(path, unlocked):
            raise ApiError(422, f"hints.{path}: is a hint for a locked path; hints are for the unlocked ones "
                                f"({', '.join(unlocked)}) and the paths under them", f"hints.{path}")
    # a target that differs from the start where the student may not go could never be matched (the words,
    # title and description, are not drawn: they may differ)
    start_data, target_data = filled(start), filled(target)
    target_data.update(title=start_data["title"], description=start_data["description"])
    blocked = first_locked_change(start_data, target_data, unlocked)
    if blocked is not None:
        raise ApiError(422, f"target_scene.{blocked.path}: differs from the start scene ({blocked.detail}) but is "
                            f"locked, so no student could match the target: unlock it (unlocked now: "
                            f"{', '.join(unlocked)})", f"target_scene.{blocked.path}")


def _stale(exc: crud.StaleVersionError, session: Session) -> ApiError:
    """409 with who wrote the current version and when, and that exercise under `error.current`."""
    try:
        current: Exercise | None = crud.get_exercise(session, slug=exc.slug, include_deleted=True)
    except crud.ExerciseNotFoundError:
        current = None
    return stale_version("exercise", exc.slug, exc.expected, exc.current, current,
                         None if current is None else _full(current).model_dump(mode="json"))


# Invisible characters that would make two names look alike ("Ada" and "Ada\u200b") or reorder what the
# attempts table shows: zero-width spaces and joiners' lookalikes, and the bidirectional overrides.
# (The zero-width non-joiner and joiner stay: names in Persian and other scripts need them.)
_INVISIBLE = frozenset("\u200b\u2060\ufeff\u202a\u202b\u202c\u202d\u202e\u2066\u2067\u2068\u2069")


def student_name(raw: str | None) -> str:
    """The name as recorded: NFKC-normalized (so that lookalike spellings are one name), trimmed, inner runs of
    white space made one space; 422 unless 1..80 characters of plain, visible text."""
    name = " ".join(unicodedata.normalize("NFKC", raw or "").split())
    if not name:
        raise ApiError(422, f"name: is empty: type your name (1 to {NAME_LENGTH} characters)", "name")
    if len(name) > NAME_LENGTH:
        raise ApiError(422, f"name: is {len(name)} characters long, at most {NAME_LENGTH} are allowed", "name")
    if any(unicodedata.category(c) in ("Cc", "Cs") for c in name):
        raise ApiError(422, "name: must be plain text (no control characters)", "name")
    hidden = next((c for c in name if c in _INVISIBLE), None)
    if hidden is not None:
        raise ApiError(422, f"name: holds an invisible character (U+{ord(hidden):04X}) that would make it look like "
                            "another name: type it without", "name")
    return name


def csv_cell(value: object) -> str:
    """A CSV cell a spreadsheet shows as text: one starting with = + - @ (or a tab or carriage return, which
    some spreadsheets skip) gets a leading quote, so that it is never run as a formula."""
    text = "true" if value is True else "false" if value is False else str(value)
    return "'" + text if text[:1] in ("=", "+", "-", "@", "\t", "\r") else text


# --------------------------------------------------------------------------- instructors


@router.get("", summary="List the exercises", response_model=ExercisesPublic, responses=responses(401, 403, 429, 503))
def list_exercises(_: InstructorDep, session: SessionDep) -> ExercisesPublic:
    """Every exercise (not deleted) by slug, with how many checks students made (instructor token)."""
    counts = crud.attempt_counts(session)
    data = [ExerciseSummary(slug=e.slug, title=e.title, description=e.description, author=e.author,
                            version=e.version, created=e.created, updated=e.updated, attempts=counts.get(e.slug, 0))
            for e in crud.list_exercises(session)]
    return ExercisesPublic(data=data, count=len(data))


@router.post("", summary="Create an exercise", status_code=201, response_model=ExerciseFull,
             responses=responses(*WRITE_ERRORS, 409, 501))
def create_exercise(body: ExerciseCreate, _: InstructorDep, state: StateDep, session: SessionDep,
                    response: Response) -> ExerciseFull:
    """Version 1 of a new exercise (or the next version of a deleted one with this slug, keeping its history
    and attempts). The scenes must be drawable by this server and of the same viewport; every unlocked path
    must be a value of the start scene with its defaults filled in (a 422 names what is there); a hint is
    for an unlocked path."""
    content = body.model_dump(include=set(CONTENT))
    _check_content(state, content)
    try:
        exercise = crud.create_exercise(session, slug=body.slug, data=crud.ExerciseData(**content))
    except crud.SlugTakenError:
        raise ApiError(409, f"there is already an exercise {body.slug!r}: edit it (PATCH) or choose another slug",
                       "slug") from None
    response.headers["Location"] = f"/api/exercises/{exercise.slug}"
    return _full(exercise)


@router.patch("/{slug}", summary="Edit an exercise", response_model=ExerciseFull,
              responses=responses(*WRITE_ERRORS, 404, 409))
def update_exercise(_: InstructorDep, slug: SlugPath, body: ExerciseUpdate, state: StateDep,
                    session: SessionDep) -> ExerciseFull:
    """Change the fields given (`tolerance: null` sets the format's rule back); `version` is the version the
    edit started from (a stale one gets 409 naming who wrote the current version and when, with it under
    `error.current`). The exercise as edited is checked as a new one is."""
    changes: dict[str, Any] = {}
    for name in sorted(body.model_fields_set & set(CONTENT)):
        value = getattr(body, name)
        if name == "tolerance":
            changes[name] = None if value is None else value.model_dump()
        elif value is not None:
            changes[name] = value
    if not changes:
        raise ApiError(422, f"nothing to change: give at least one of {', '.join(CONTENT)}")
    current = _get(session, slug)
    try:
        if current.version != body.version:  # no point checking an edit of an old version
            raise crud.StaleVersionError(slug, body.version, current.version)
        _check_content(state, {**{name: getattr(current, name) for name in CONTENT}, **changes})
        session.rollback()  # end the read before the write takes the lock
        exercise = crud.update_exercise(session, slug=slug, expected_version=body.version, changes=changes)
    except crud.ExerciseNotFoundError as exc:
        raise _not_found(slug, exc) from None
    except crud.StaleVersionError as exc:
        raise _stale(exc, session) from None
    return _full(exercise)


@router.delete("/{slug}", summary="Delete an exercise", status_code=204, response_class=Response,
               responses={204: {"description": "Deleted (its history and attempts are kept)"},
                          **responses(401, 403, 429, 503, 404, 409, 422)})
def delete_exercise(_: InstructorDep, slug: SlugPath, session: SessionDep,
                    version: Annotated[int | None, Query(ge=1, le=2**31 - 1,
                                                         description="the version the deletion started from; "
                                                                     "a stale one gets 409")] = None) -> Response:
    """Mark the exercise deleted (a new version): students get 404 from then on; its history and its attempts
    stay (the attempts stay readable), and creating the slug again brings it back as its next version."""
    if not _valid_slug(slug):
        raise _not_found(slug)
    try:
        crud.delete_exercise(session, slug=slug, expected_version=version)
    except crud.ExerciseNotFoundError as exc:
        raise _not_found(slug, exc) from None
    except crud.StaleVersionError as exc:
        raise _stale(exc, session) from None
    return Response(status_code=204)


def _version_summary(row: ExerciseVersion) -> ExerciseVersionSummary:
    return ExerciseVersionSummary(version=row.version, action=row.action,
                                  rolled_back_to=row.rolled_back_to, written=row.written, title=row.title)


@router.get("/{slug}/versions", summary="The history of an exercise", response_model=ExerciseVersionsPublic,
            responses=responses(401, 403, 429, 503, 404, 422))
def list_versions(_: InstructorDep, slug: SlugPath, session: SessionDep) -> ExerciseVersionsPublic:
    """Every version, newest first; a deleted exercise's too (a rollback restores it). Instructor token: the
    versions hold the target scenes."""
    if not _valid_slug(slug):
        raise _not_found(slug)
    try:
        exercise, rows = crud.list_exercise_versions(session, slug=slug)
    except crud.ExerciseNotFoundError:
        raise _not_found(slug) from None
    return ExerciseVersionsPublic(slug=slug, current_version=exercise.version, deleted=exercise.deleted,
                                  data=[_version_summary(r) for r in rows], count=len(rows))


@router.get("/{slug}/versions/{version}", summary="One version of an exercise",
            response_model=ExerciseVersionPublic, responses=responses(401, 403, 429, 503, 404, 422))
def get_version(_: InstructorDep, slug: SlugPath, version: VersionPath,
                session: SessionDep) -> ExerciseVersionPublic:
    """The whole content the exercise had at `version`, its target scene included (instructor token); a
    deleted exercise's too."""
    if not _valid_slug(slug):
        raise _not_found(slug)
    try:
        row = crud.get_exercise_version(session, slug=slug, version=version)
    except crud.ExerciseNotFoundError:
        raise _not_found(slug) from None
    except crud.VersionNotFoundError as exc:
        raise ApiError(404, f"exercise {slug!r} has no version {version} (its versions are 1..{exc.latest})") from None
    return ExerciseVersionPublic(**_version_summary(row).model_dump(), slug=row.slug, description=row.description,
                                 author=row.author, start_scene=row.start_scene, target_scene=row.target_scene,
                                 unlocked=list(row.unlocked), hints=dict(row.hints), tolerance=row.tolerance)


@router.post("/{slug}/rollback", summary="Bring an earlier version back", response_model=ExerciseFull,
             responses=responses(*WRITE_ERRORS, 404, 409))
def rollback_exercise(_: InstructorDep, slug: SlugPath, body: ExerciseRollback,
                      session: SessionDep) -> ExerciseFull:
    """The content of `to_version` becomes the next version (history is never rewritten); restores a
    deleted exercise too. The attempts stay, each with the version it was checked against."""
    if not _valid_slug(slug):
        raise _not_found(slug)
    try:
        return _full(crud.rollback_exercise(session, slug=slug, to_version=body.to_version,
                                            expected_version=body.version))
    except crud.ExerciseNotFoundError:
        raise _not_found(slug) from None
    except crud.VersionNotFoundError as exc:
        raise ApiError(404, f"exercise {slug!r} has no version {exc.version} (its versions are 1..{exc.latest})",
                       "to_version") from None
    except crud.StaleVersionError as exc:
        raise _stale(exc, session) from None


@router.get(
    "/{slug}/attempts",
    summary="The students' checks of an exercise",
    response_model=AttemptsPublic,
    responses={200: {"content": {"text/csv": {"schema": {"type": "string"}}},
                     "description": "JSON, or with `format=csv` a CSV file with a header row: "
                                    f"{','.join(CSV_COLUMNS)}"},
               **responses(401, 403, 429, 503, 404, 422)},
)
def list_attempts(_: InstructorDep, slug: SlugPath, session: SessionDep,
                  format: Annotated[Literal["json", "csv"], Query(description="json, or csv for a spreadsheet")]
                  = "json") -> AttemptsPublic | Response:
    """Every check, oldest first: the name the student typed, when, the exercise's version, the verdict, the
    message, and whether it was that name's first success (instructor token; a deleted exercise's too)."""
    exercise = _get(session, slug, include_deleted=True)
    rows = crud.list_attempts(session, slug=exercise.slug)
    if format == "csv":
        out = io.StringIO()
        writer = csv.writer(out, lineterminator="\r\n")
        writer.writerow(CSV_COLUMNS)
        for row, first in rows:
            at = row.at.isoformat().replace("+00:00", "Z")  # as the JSON writes it
            writer.writerow([csv_cell(v) for v in (row.name, at, row.passed, row.message, first,
                                                    row.exercise_version)])
        return Response(out.getvalue(), media_type="text/csv; charset=utf-8",
                        headers={"Content-Disposition": f'attachment; filename="{exercise.slug}-attempts.csv"'})
    data = [AttemptPublic(id=row.id, name=row.name, at=row.at, exercise_version=row.exercise_version,
                          passed=row.passed, first_success=first, message=row.message) for row, first in rows]
    return AttemptsPublic(data=data, count=len(data))


# --------------------------------------------------------------------------- students


@router.get("/{slug}", summary="One exercise", response_model=ExerciseFull | ExercisePublic,
            responses=responses(401, 403, 429, 503, 404, 422))
def get_exercise(slug: SlugPath, request: Request, state: StateDep, session: SessionDep, credentials: Credentials,
                 full: Annotated[bool, Query(description="with the instructor token: the target scene, author and "
                                                         "times too")] = False) -> ExerciseFull | ExercisePublic:
    """What a student needs: the start scene, the unlocked paths, hints, the rule and the target's image URL
    (not the target scene); `?full=1` with the instructor token gives the exercise whole."""
    if full:
        require_instructor(request, state, credentials)
    exercise = _get(session, slug)
    return _full(exercise) if full else _public(exercise)


@router.get(
    "/{slug}/target.png",
    summary="The image the student must reproduce",
    response_class=Response,
    responses={
        200: {"content": {"image/png": {"schema": {"type": "string", "format": "binary"}}},
              "description": "The target scene drawn by the reference renderer, as an opaque RGB PNG. `ETag` "
                             "is the picture's digest (an edit of the target that changes it changes the ETag; "
                             "it reveals nothing of the scene); `Cache-Control: no-cache` has the browser ask with "
                             "`If-None-Match` (304)."},
        304: {"description": "Not modified: `If-None-Match` named the ETag of the current target"},
        **responses(404, 422, 429, 501, 503, 504),
    },
)
async def target_png(
    slug: SlugPath,
    request: Request,
    state: StateDep,
    v: Annotated[int | None, Query(ge=1, le=2**31 - 1, description="the exercise's version, as `target_image` "
                                   "gives it, so that a browser's cache tells versions apart")] = None,
    if_none_match: Annotated[str | None, Header(description="an ETag from an earlier target image")] = None,
) -> Response:
    """The target scene drawn by the reference renderer, the image the student's is compared with; open to
    students (the scene itself is not), through the render cache keyed by the canonical target scene."""
    exercise = await run_in_threadpool(_load, state, slug)
    prepared = await run_in_threadpool(_prepared, state, exercise.target_scene, "target_scene")
    # The target scene is the student's to find: neither its cache entry nor its ETag may be one that a
    # guessed scene gives. The entry is in a namespace of its own (/api/render never answers "hit" or 304
    # for it), and the ETag is the picture's digest, which says nothing the picture does not.
    key = cache_key(prepared.canonical, f"exercise-target/{RENDERER}")
    png, hit = await state.jobs.cached(request, key, RenderJob(prepared.canonical, RENDERER),
                                       scene_prefix="target_scene")
    etag = f'"{hashlib.sha256(png).hexdigest()[:32]}"'
    headers = {"ETag": etag, "Cache-Control": "no-cache", "X-Lightlab-Cache": "hit" if hit else "miss"}
    if etag_matches(if_none_match, etag):
        return Response(status_code=304, headers=headers)
    return Response(png, media_type="image/png", headers=headers)


def _verdict(figures: dict[str, Any], tolerance: Tolerance) -> str:
    share = f"{math.floor(10000 * figures['matching_fraction'] + 1e-9) / 100:.2f}%"  # never 100.00% unless all match
    if figures["agree"]:
        return f"Your image matches the target: {share} of its pixels match by {tolerance.describe()}."
    inside = figures["non_matching_inside"]
    return (f"Not yet: {share} of the pixels match the target, and {inside} pixel{'s' if inside != 1 else ''} "
            f"inside a triangle {'differ' if inside != 1 else 'differs'}; passing needs {tolerance.describe()}.")


async def _explain(request: Request, state: AppState, target: PreparedScene, student: PreparedScene, image: bytes,
                   unlocked: list[str]) -> dict[str, Any] | None:
    """The feedback engine's findings, or None when it gave none (the pool's time limit, the client's limits:
    the verdict stands without them, and the check is answered and recorded either way)."""
    try:
        feedback = await state.jobs.run(request, FeedbackJob(target.canonical, student.canonical, image,
                                                             tuple(unlocked)))
    except ApiError as exc:
        log.error("no feedback for a check (%s): %s", exc.status, exc.message)
        return None
    assert isinstance(feedback, dict)
    return feedback


def _record(state: AppState, exercise: Exercise, name: str, passed: bool, message: str,
            figures: dict[str, Any]) -> tuple[int, datetime, bool]:
    with state.sessions() as session:
        attempt, first = crud.record_attempt(session, slug=exercise.slug, version=exercise.version, name=name,
                                             passed=passed, message=message, figures=figures)
        return attempt.id, attempt.at, first


@router.post(
    "/{slug}/check",
    summary="Check a student's image against the target",
    response_model=ExerciseCheck,
    responses=responses(400, 404, 413, 422, 429, 501, 503, 504),
    openapi_extra=CHECK_BODY,
)
async def check(slug: SlugPath, request: Request, state: StateDep) -> ExerciseCheck:
    """The student's image against the reference render of the target scene, by the exercise's rule (the
    format's, or its looser tolerance), recorded as an attempt under `name`; when it fails, the feedback
    engine says why. A scene that changes a locked path is refused (422: `path` is that scene path, as the
    page names it, and the message lists the unlocked ones) and is no attempt."""
    if not _valid_slug(slug):
        raise _not_found(slug)
    settings = state.settings
    async with read_form(request, expected='a "scene" field (JSON), an "image" part (PNG) and a "name" field',
                         max_part_bytes=settings.max_scene_bytes) as form:
        name = student_name(text_field(form, "name"))
        scene_text = text_field(form, "scene")
        assert scene_text is not None
        exercise = await run_in_threadpool(_load, state, slug)
        student = await state.jobs.prepare(request, scene_text, renderer=RENDERER, prefix="scene")
        start = await run_in_threadpool(_prepared, state, exercise.start_scene, "start_scene")
        target = await run_in_threadpool(_prepared, state, exercise.target_scene, "target_scene")
        unlocked = list(exercise.unlocked)
        locked = first_locked_change(filled(start.scene), student.data(), unlocked)
        if locked is not None:
            raise ApiError(422, locked.message(unlocked), locked.path)
        image = await read_limited(file_field(form, "image"), "image", settings.max_image_bytes)
        _check_png(image, target.width, target.height)
    tolerance = Tolerance.of(exercise.tolerance)
    figures, heatmap_png = await state.jobs.run(request, CompareJob(target.canonical, image, RENDERER,
                                                                    tolerance.max_channel_diff,
                                                                    tolerance.min_matching),
                                                scene_prefix="target_scene")
    passed = bool(figures["agree"])
    if passed and student.canonical != target.canonical:
        # the image must be what the student's scene draws (by the exercise's rule, as the cross-check
        # proves browser and reference agree by the format's): the target's own picture sent with another
        # scene is no answer
        own, _ = await state.jobs.run(request, CompareJob(student.canonical, image, RENDERER,
                                                          tolerance.max_channel_diff, tolerance.min_matching),
                                      scene_prefix="scene")
        if not own["agree"]:
            raise ApiError(422, "image: it is not what this scene draws (compared with the reference renderer's "
                                "image of the scene sent by the format's rule): send snapshot() of the scene itself",
                           "image")
    feedback = None if passed else await _explain(request, state, target, student, image, unlocked)
    message = _verdict(figures, tolerance)
    if feedback is not None and isinstance(feedback.get("message"), str) and feedback["message"]:
        message = feedback["message"]
    attempt_id, at, first = await run_in_threadpool(_record, state, exercise, name, passed, message, figures)
    heatmap = base64.b64encode(heatmap_png).decode()
    return ExerciseCheck(passed=passed, comparison=CompareResult(renderer=RENDERER, **figures,
                                                                 heatmap_png_base64=heatmap),
                         heatmap=f"data:image/png;base64,{heatmap}", feedback=feedback, message=message,
                         attempt=AttemptReceipt(id=attempt_id, at=at, first_success=first))
