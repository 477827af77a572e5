"""The service's request and response bodies (pydantic), named as in full-stack-fastapi-template.

`scene` fields are plain JSON objects here, documented in OpenAPI as the scene format's schema
(`#/components/schemas/Scene`), and validated by `lightlab.scene.parse_scene` in the routes, so that
an invalid scene gets the validator's own message and JSON path.
"""

from __future__ import annotations

from datetime import datetime
from typing import Annotated, Any, Literal

from pydantic import BaseModel, ConfigDict, Field, WithJsonSchema

from ..presets.metadata import Author, Description, NoNul, Slug, Tags, Title, listed_once

SCENE_REF = "#/components/schemas/Scene"

SceneJSON = Annotated[
    dict[str, Any],
    # allOf: pydantic would try to resolve a bare $ref among its own definitions
    WithJsonSchema({"allOf": [{"$ref": SCENE_REF}], "description": "a scene in the lab's format"}),
]
Version = Annotated[int, Field(ge=1, le=2**31 - 1)]
Source = Literal["lesson", "instructor"]


class Closed(BaseModel):
    model_config = ConfigDict(extra="forbid")


# --------------------------------------------------------------------------- presets


class PresetBase(Closed):
    title: Title
    description: Description = ""
    author: Author = ""
    tags: Tags = Field(default_factory=list)


class PresetCreate(PresetBase):
    """A new instructor preset."""

    slug: Slug
    scene: SceneJSON


class PresetUpdate(Closed):
    """An edit: the version it started from, and the fields that change (the others keep their value)."""

    version: Version = Field(description="the version this edit started from; a stale one gets 409")
    title: Title | None = None
    description: Description | None = None
    author: Author | None = None
    tags: Tags | None = None
    scene: SceneJSON | None = None


class Rollback(Closed):
    """Make an earlier version's content the next version."""

    to_version: Version = Field(description="the version whose content comes back")
    version: Version = Field(description="the current version (the one this rollback started from)")


class PresetRollback(Rollback):
    """Make an earlier version's content the next version."""


class CoursePlace(BaseModel):
    """Where a lesson is on its path: the course, or the classic mistakes."""

    path: Literal["course", "mistakes"]
    number: int = Field(description="its number on the path, from 1")
    total: int
    chapter: str
    previous: str | None = Field(description="the slug of the lesson before it, null for the first")
    next: str | None = Field(description="the slug of the lesson after it, null for the last")


class PresetFix(BaseModel):
    """A classic mistake's fix: the preset's scene is the mistake, this scene is done right."""

    mistake: str = Field(description="what the preset's scene gets wrong, in a few words")
    fix: str = Field(description="what the fix does, in a few words")
    scene: SceneJSON
    differs: tuple[float, float, float, float] = Field(
        description="where the two images differ, as the lesson says: x0, y0, x1, y1, fractions of the viewport "
                    "from its top left")


class PresetSummary(BaseModel):
    slug: str
    title: str
    description: str
    author: str
    tags: list[str]
    created: datetime
    updated: datetime
    version: int
    source: Source = Field(description='"lesson": shipped with the lab, read-only; "instructor": in the database')
    course: CoursePlace | None = Field(default=None, description="a lesson's place in the course; null for others")


class PresetPublic(PresetSummary):
    """A preset with its scene."""

    scene: SceneJSON
    things_to_try: list[str] = Field(default_factory=list, description="a lesson's things to try, one each")
    fix: PresetFix | None = Field(default=None, description="a classic mistake's fix; null for others")


class CourseLesson(BaseModel):
    slug: str
    title: str
    number: int


class CourseChapter(BaseModel):
    title: str
    lessons: list[CourseLesson]


class CoursePublic(BaseModel):
    """The lessons in the course's order, in chapters, and the classic mistakes."""

    chapters: list[CourseChapter]
    mistakes: list[CourseLesson]


class PresetsPublic(BaseModel):
    data: list[PresetSummary]
    count: int
    unavailable: str | None = Field(default=None, description="only while the database is unreachable: why the "
                                    "instructors' presets are missing (the lessons are listed all the same)")


class VersionSummary(BaseModel):
    version: int
    action: Literal["create", "update", "rollback", "delete"]
    rolled_back_to: int | None = Field(description="for a rollback, the version whose content it restored")
    written: datetime
    title: str


class PresetVersionSummary(VersionSummary):
    pass  # its own name in the OpenAPI document, as before there were exercise versions


class PresetVersionPublic(PresetVersionSummary):
    slug: str
    description: str
    author: str
    tags: list[str]
    scene: SceneJSON


class PresetVersionsPublic(BaseModel):
    slug: str
    current_version: int
    deleted: datetime | None
    data: list[PresetVersionSummary]
    count: int


# --------------------------------------------------------------------------- meshes


class MeshInfo(BaseModel):
    id: str = Field(description="the content id (sha256 of the file) of an upload, or a shipped asset's name")
    vertex_count: int
    triangle_count: int


class ShippedMesh(BaseModel):
    name: str = Field(description='use it in a scene as `{"asset": name}`')
    vertex_count: int
    triangle_count: int


class ShippedMeshes(BaseModel):
    data: list[ShippedMesh]
    count: int


class MeshData(MeshInfo):
    """The arrays every renderer draws, the browser's included: one row per vertex or triangle."""

    positions: list[tuple[float, float, float]]
    normals: list[tuple[float, float, float]]
    indices: list[tuple[int, int, int]]
    colors: list[tuple[float, float, float, float]] | None


# --------------------------------------------------------------------------- compare


class CompareResult(BaseModel):
    """The comparison's figures (docs/rasterization.md) of the uploaded image against the server's render."""

    renderer: str = Field(description="the renderer the uploaded image was compared with")
    agree: bool = Field(description="the verdict by the lab's rule (docs/rasterization.md)")
    width: int
    height: int
    matching_fraction: float = Field(description="the smaller of the two directions")
    matching_fraction_a: float = Field(description="pixels of the server's render that match the image")
    matching_fraction_b: float = Field(description="pixels of the image that match the server's render")
    non_matching: int
    non_matching_inside: int = Field(description="non-matching pixels inside a triangle (must be 0)")
    max_channel_difference: int = Field(description="at pixels both cover, in 1/255 steps")
    mean_absolute_error: float = Field(description="in 1/255 steps")
    psnr: float | None = Field(description="dB; null for identical images")
    differing_pixels: int
    heatmap_png_base64: str = Field(description="the diff heatmap as a base64 PNG")


# --------------------------------------------------------------------------- health


class Health(BaseModel):
    status: Literal["ok"]
    version: str
    database: str = Field(description="the database's dialect: sqlite or postgresql")
    database_revision: str | None
    lessons: int
    lesson_errors: list[str] = Field(description="lesson files that were skipped, with why")
    renderers: list[str] = Field(description="the fixed-function renderers that run here, which /api/compare takes")
    draw_renderers: list[str] = Field(description="every renderer /api/render takes here: those, and pyrender's "
                                                  "physically based drawing of the same scene")
    unavailable_renderers: dict[str, str] = Field(description="renderers that cannot run on this server, each "
                                                              "with why (Mesa missing): they answer 501")
    render_pool: dict[str, Any]
    render_cache: dict[str, int]
    caches: dict[str, dict[str, int]] = Field(description="the other caches, each bounded in bytes")
    clients: dict[str, int] = Field(description="clients with render jobs remembered, their jobs running, "
                                                "and jobs refused (429) so far")
    failures: dict[str, int] = Field(description="failed renders remembered, and the answers given from them")
    limits: dict[str, int | float | None] = Field(description="every limit the service enforces, by its setting's "
                                                              "name (LIGHTLAB_<NAME> in the environment)")


# --------------------------------------------------------------------------- code


class CodeNumber(BaseModel):
    """Where the number of a scene field is in the program: edit it there and set `path` in the scene."""

    line: int = Field(description="from 1")
    start: int = Field(description="column of its first character, from 0")
    end: int = Field(description="column after its last character")
    path: str = Field(description="the scene path it stands for, dotted: lights.0.spot_cutoff")


class CodeFold(BaseModel):
    first: int
    last: int
    label: str = Field(description="what the folded lines hold (a mesh's arrays)")


class CodePublic(BaseModel):
    """The complete C program (OpenGL 1.x, GLU, GLUT or OSMesa) that draws the scene."""

    code: str
    numbers: list[CodeNumber]
    folds: list[CodeFold]


class CodeScene(BaseModel):
    """The scene a program draws, every default filled in."""

    scene: SceneJSON


# --------------------------------------------------------------------------- exercises


ScenePath = Annotated[str, Field(min_length=1, max_length=200, pattern=r"^[a-z_]+(\.([a-z_]+|0|[1-9][0-9]{0,3}))*$",
                                 description="a dotted scene path as the page names it: `lights.1.diffuse`, "
                                             "`objects.0.material.shininess`, `camera`",
                                 examples=["lights.0.position"])]
Unlocked = Annotated[list[ScenePath], Field(min_length=1, max_length=64), listed_once("path")]
Hint = Annotated[str, Field(min_length=1, max_length=1000), NoNul]
Hints = Annotated[dict[ScenePath, Hint], Field(max_length=64)]


class ExerciseTolerance(Closed):
    """A looser rule than the format's for this exercise (the interior rule, no non-matching pixel inside a
    triangle, stays)."""

    max_channel_diff: int = Field(default=3, ge=3, le=64, description="replaces the format's 3/255: how far, in "
                                  "1/255 steps, a pixel may be from one in its 3x3 neighbourhood and still match")
    min_matching: float = Field(default=0.999, ge=0.9, le=0.999, description="replaces the format's 0.999: the "
                                "smallest fraction of the pixels that must match, each way")


UNLOCKED_DESCRIPTION = ("the scene paths the student may change (a path unlocks everything under it); each must be a "
                        "value of the start scene with its defaults filled in. Everything else is locked")
HINTS_DESCRIPTION = "a hint for some of the unlocked paths, by path"
TOLERANCE_DESCRIPTION = "null: the format's comparison rule; else a looser one"


class ExerciseCreate(Closed):
    """A new exercise: the student starts from `start_scene` and must reproduce the image of `target_scene`."""

    slug: Slug
    title: Title
    description: Description = ""
    author: Author = ""
    start_scene: SceneJSON
    target_scene: SceneJSON
    unlocked: Unlocked = Field(description=UNLOCKED_DESCRIPTION)
    hints: Hints = Field(default_factory=dict, description=HINTS_DESCRIPTION)
    tolerance: ExerciseTolerance | None = Field(default=None, description=TOLERANCE_DESCRIPTION)


class ExerciseUpdate(Closed):
    """An edit: the version it started from, and the fields that change (the others keep their value;
    `tolerance: null` sets the format's rule back)."""

    version: Version = Field(description="the version this edit started from; a stale one gets 409")
    title: Title | None = None
    description: Description | None = None
    author: Author | None = None
    start_scene: SceneJSON | None = None
    target_scene: SceneJSON | None = None
    unlocked: Unlocked | None = Field(default=None, description=UNLOCKED_DESCRIPTION)
    hints: Hints | None = Field(default=None, description=HINTS_DESCRIPTION)
    tolerance: ExerciseTolerance | None = Field(default=None, description=TOLERANCE_DESCRIPTION)


class ExerciseSummary(BaseModel):
    slug: str
    title: str
    description: str
    author: str
    version: int
    created: datetime
    updated: datetime
    attempts: int = Field(description="checks students have made, every version's")


class ExercisesPublic(BaseModel):
    data: list[ExerciseSummary]
    count: int


class ExercisePublic(BaseModel):
    """What a student gets: everything but the target scene (its image is at `target_image`)."""

    slug: str
    title: str
    description: str
    version: int
    start_scene: SceneJSON
    unlocked: list[str]
    hints: dict[str, str]
    tolerance: ExerciseTolerance | None
    target_image: str = Field(description="the URL of the target's reference render (PNG)",
                              examples=["/api/exercises/my-exercise/target.png?v=1"])


class ExerciseFull(ExercisePublic):
    """An exercise as its instructors see it."""

    target_scene: SceneJSON
    author: str
    created: datetime
    updated: datetime


class ExerciseRollback(Rollback):
    """Make an earlier version's content the next version of the exercise (its attempts stay)."""


class ExerciseVersionSummary(VersionSummary):
    """One version of an exercise, in its history."""


class ExerciseVersionPublic(ExerciseVersionSummary):
    """One version of an exercise, whole: what it said after that write (the target's image is only drawn for
    the current version, at the exercise's `target_image`)."""

    slug: str
    description: str
    author: str
    start_scene: SceneJSON
    target_scene: SceneJSON
    unlocked: list[str]
    hints: dict[str, str]
    tolerance: ExerciseTolerance | None


class ExerciseVersionsPublic(BaseModel):
    slug: str
    current_version: int
    deleted: datetime | None
    data: list[ExerciseVersionSummary]
    count: int


class AttemptReceipt(BaseModel):
    id: int
    at: datetime
    first_success: bool = Field(description="this check passed, and none of this name's had before")


class ExerciseCheck(BaseModel):
    """The verdict on a student's image of an exercise, recorded as an attempt."""

    passed: bool
    comparison: CompareResult = Field(description="the student's image against the reference render of the target, "
                                                  "by the exercise's rule")
    heatmap: str = Field(description="the comparison's heatmap as a data URL (data:image/png;base64,...)")
    feedback: dict[str, Any] | None = Field(description="null when passed (or when no explanation could be made in "
                                                        "the time limit); else the feedback engine's findings: "
                                                        "message, terms, mistake")
    message: str = Field(description="the verdict for the student, in a sentence or two")
    attempt: AttemptReceipt


class AttemptPublic(BaseModel):
    id: int
    name: str
    at: datetime
    exercise_version: int = Field(description="the version of the exercise the student checked against")
    passed: bool
    first_success: bool = Field(description="the first check of this name that passed")
    message: str


class AttemptsPublic(BaseModel):
    data: list[AttemptPublic]
    count: int
