"""The lesson presets shipped with the lab: one JSON file each in `lessons/`, read-only.

A lesson file holds `slug` (the file's stem), `title`, `description` (the lesson, for a student),
`things_to_try`, `author`, `tags`, `created`, `updated` and `scene` (the scene format). A classic
mistake's file also holds `fix`: the scene done right, what each of the two gets wrong or right,
and where their images differ (`differs`, which a test checks). `lessons/course.json` puts them in
the course's order (`course.py`). The scene served takes the lesson's description where it has
none of its own, so the lesson text travels with it. `load_lessons` validates every file at
start-up: a bad one is reported by its name and skipped, and the others still load.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass, field
from datetime import datetime
from pathlib import Path
from typing import Annotated, Any

from pydantic import AwareDatetime, BaseModel, ConfigDict, Field, ValidationError, model_validator

from ..meshes import DEFAULT_LIBRARY, AssetError, AssetLibrary
from ..resources import package_path
from ..scene import Scene, SceneError, parse_scene
from ..scene.model import AssetMesh
from ..scene.validate import format_path
from .course import COURSE_FILE, Course, load_course
from .metadata import Author, Description, Slug, Tags, Title

LESSONS_DIR = package_path("presets", "lessons")

log = logging.getLogger("lightlab.presets")


class Region(BaseModel):
    """Where a mistake's image and its fix's differ, as the lesson says: a box of the viewport."""

    model_config = ConfigDict(extra="forbid", strict=True)

    box: tuple[float, float, float, float] = Field(
        description="x0, y0, x1, y1 as fractions of the viewport's width and height, from its top left")
    at_least: float = Field(gt=0, le=1, description="the share of the box's pixels that differ by more than "
                                                    f"{8}/255 in some channel")

    @model_validator(mode="after")
    def _ordered(self) -> Region:
        x0, y0, x1, y1 = self.box
        if not (0 <= x0 < x1 <= 1 and 0 <= y0 < y1 <= 1):
            raise ValueError(f"box must be x0 < x1 and y0 < y1, each from 0 to 1; got {list(self.box)}")
        return self


class FixFile(BaseModel):
    """A classic mistake's other half: the lesson's scene is the mistake, this is its fix."""

    model_config = ConfigDict(extra="forbid", strict=True)

    mistake: str = Field(min_length=1, max_length=80, description="what the lesson's scene gets wrong, in a few words")
    fix: str = Field(min_length=1, max_length=80, description="what the fix does, in a few words")
    scene: dict[str, Any]
    differs: Region


class LessonFile(BaseModel):
    """The fields of a lesson file (the scene is validated on its own, with its JSON paths)."""

    model_config = ConfigDict(extra="forbid", strict=True)

    slug: Slug
    title: Title
    description: Description
    author: Author
    tags: Tags
    created: AwareDatetime
    updated: AwareDatetime
    things_to_try: list[Annotated[str, Field(min_length=1, max_length=400)]] = Field(default_factory=list,
                                                                                    max_length=12)
    fix: FixFile | None = None
    scene: dict[str, Any]


@dataclass(frozen=True)
class Fix:
    mistake: str
    fix: str
    scene: dict[str, Any]
    parsed: Scene = field(repr=False)
    differs: Region


@dataclass(frozen=True)
class Lesson:
    slug: str
    title: str
    description: str
    author: str
    tags: list[str]
    created: datetime
    updated: datetime
    scene: dict[str, Any]  # as written in the file, with the lesson's description where it has none
    parsed: Scene = field(repr=False)
    file: str = ""
    things_to_try: tuple[str, ...] = ()
    fix: Fix | None = None


@dataclass
class LessonSet:
    """The lessons that loaded, by slug, the course through them, and `errors`: (file name, why)."""

    lessons: dict[str, Lesson] = field(default_factory=dict)
    errors: list[tuple[str, str]] = field(default_factory=list)
    course: Course = field(default_factory=Course)


def _first_validation_error(exc: ValidationError) -> str:
    err = exc.errors(include_url=False)[0]
    if err["type"] == "json_invalid":
        return f"not valid JSON: {err.get('ctx', {}).get('error', err['msg'])}"
    if err["type"] == "model_type" and not err["loc"]:
        return "a lesson file must be a JSON object"
    path = format_path(tuple(err["loc"]))
    message = "is required" if err["type"] == "missing" else err["msg"]
    return f"{path}: {message}" if path else message


def load_lesson(path: Path, assets: AssetLibrary = DEFAULT_LIBRARY) -> Lesson:
    """One lesson file; raises ValueError saying what is wrong (the scene's errors with their path)."""
    try:
        text = path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise ValueError(f"cannot read it: {exc}") from None
    try:
        meta = LessonFile.model_validate_json(text)
    except ValidationError as exc:
        raise ValueError(_first_validation_error(exc)) from None
    if meta.slug != path.stem:
        raise ValueError(f'slug: must be the file name without .json ("{path.stem}"), got "{meta.slug}"')
    # The lesson text travels with the scene (a shared link, the cross-check) unless it has its own.
    scene_json = meta.scene if meta.scene.get("description") else {**meta.scene, "description": meta.description}
    scene = _checked(scene_json, "scene", assets)
    fix = None
    if meta.fix is not None:
        fix_json = meta.fix.scene if meta.fix.scene.get("description") else {**meta.fix.scene,
                                                                              "description": meta.description}
        fix = Fix(mistake=meta.fix.mistake, fix=meta.fix.fix, scene=fix_json,
                  parsed=_checked(fix_json, "fix.scene", assets), differs=meta.fix.differs)
        if (scene.viewport.width, scene.viewport.height) != (fix.parsed.viewport.width, fix.parsed.viewport.height):
            raise ValueError("fix.scene.viewport: must be the mistake's own size, so the two images can be compared")
    return Lesson(slug=meta.slug, title=meta.title, description=meta.description, author=meta.author,
                  tags=list(meta.tags), created=meta.created, updated=meta.updated, scene=scene_json,
                  parsed=scene, file=path.name, things_to_try=tuple(meta.things_to_try), fix=fix)


def _checked(scene_json: dict[str, Any], where: str, assets: AssetLibrary) -> Scene:
    """The parsed scene; raises ValueError with the path under `where` (an unknown asset is an error here)."""
    try:
        scene = parse_scene(scene_json)
        for k, obj in enumerate(scene.objects):
            if isinstance(obj.mesh, AssetMesh):
                try:
                    assets.resolve(obj.mesh.asset)
                except AssetError as exc:
                    raise SceneError(f"objects[{k}].mesh.asset", str(exc)) from None
    except SceneError as exc:
        raise ValueError(f"{where}.{exc}" if exc.path else f"{where}: {exc}") from None
    return scene


def load_lessons(directory: Path = LESSONS_DIR, assets: AssetLibrary = DEFAULT_LIBRARY) -> LessonSet:
    """Every `*.json` in `directory`, in name order; a bad file is logged by name and skipped."""
    result = LessonSet()
    if not directory.is_dir():
        log.warning("no lesson presets: %s is not a folder", directory)
        return result
    for path in sorted(p for p in directory.glob("*.json") if p.name != COURSE_FILE):
        try:
            lesson = load_lesson(path, assets)
        except ValueError as exc:
            log.error("lesson preset %s skipped: %s", path.name, exc)
            result.errors.append((path.name, str(exc)))
            continue
        result.lessons[lesson.slug] = lesson
    result.course = load_course(directory / COURSE_FILE, result.lessons, result.errors)
    log.info("loaded %d lesson presets from %s%s", len(result.lessons), directory,
             f" ({len(result.errors)} skipped)" if result.errors else "")
    return result
