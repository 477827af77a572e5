"""The scene format, version 1, as pydantic models: the one source of truth.

Every default and range of the format is written here once, each field with its description (what
it is, the OpenGL call it stands for, its range). The JSON Schema (`lightlab schema`, committed as
`frontend/src/scene/scene.schema.json`) is generated from these models, the browser's TypeScript
types from that schema, and the field reference in `docs/scene-format.md` by
`scripts/gen_scene_docs.py`; the service's OpenAPI document carries the same schema.

A description that stands for an OpenGL call starts with the call in backticks and a colon
(`` `glLightf(GL_LIGHTi, GL_SPOT_CUTOFF, c)`: ... ``); the docs generator reads the call from there.

Validation runs in pydantic's strict JSON mode: no coercion ("2" is not a number, 2.0 is not an
integer), unknown fields, NaN and Infinity are errors. Ranges are checked by `Range` so that the
message says what is allowed (`must be in [0, 128]`) and the schema carries the same bounds.
Checks that span several fields (an index past the end of `positions`, attenuation all zero)
are model validators that raise `SemanticError` carrying the sub-path of the bad value.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Annotated, Any, Literal

from pydantic import (
    AfterValidator,
    BaseModel,
    ConfigDict,
    Discriminator,
    Field,
    GetCoreSchemaHandler,
    GetJsonSchemaHandler,
    Tag,
    WithJsonSchema,
    model_validator,
)
from pydantic.json_schema import JsonSchemaValue
from pydantic_core import CoreSchema, PydanticCustomError, core_schema

FORMAT = "lightlab-scene/1"
MAX_LIGHTS = 8
MAX_VIEWPORT = 2048


def semantic_error(subpath: str, message: str) -> PydanticCustomError:
    """An error about a value below the model being validated (`subpath` like `indices[3][1]`)."""
    return PydanticCustomError("semantic", "{message}", {"message": message, "subpath": subpath})


def _fmt(x: float) -> str:
    return str(int(x)) if float(x).is_integer() else repr(x)


@dataclass(frozen=True)
class Range:
    """Annotation restricting a number to an interval, with a message that names the interval.

    `Annotated[float, Range(0, 128)]`: validated after the type, and written into the JSON Schema
    as `minimum`/`maximum` (or the exclusive forms), so the browser checks the same bounds.
    """

    lo: float | None = None
    hi: float | None = None
    lo_open: bool = False
    hi_open: bool = False

    @property
    def allowed(self) -> str:
        lo, hi = self.lo, self.hi
        if lo is not None and hi is not None:
            left, right = "(" if self.lo_open else "[", ")" if self.hi_open else "]"
            return f"must be in {left}{_fmt(lo)}, {_fmt(hi)}{right}"
        if lo is not None:
            return f"must be {'>' if self.lo_open else '>='} {_fmt(lo)}"
        assert hi is not None
        return f"must be {'<' if self.hi_open else '<='} {_fmt(hi)}"

    def check(self, v: float) -> float:
        too_low = self.lo is not None and (v <= self.lo if self.lo_open else v < self.lo)
        too_high = self.hi is not None and (v >= self.hi if self.hi_open else v > self.hi)
        if too_low or too_high:
            raise PydanticCustomError("range", "{allowed} (got {got})", {"allowed": self.allowed, "got": _fmt(v)})
        return v

    def __get_pydantic_core_schema__(self, source: Any, handler: GetCoreSchemaHandler) -> CoreSchema:
        return core_schema.no_info_after_validator_function(self.check, handler(source))

    def __get_pydantic_json_schema__(self, schema: CoreSchema, handler: GetJsonSchemaHandler) -> JsonSchemaValue:
        json_schema = handler(schema)
        if self.lo is not None:
            json_schema["exclusiveMinimum" if self.lo_open else "minimum"] = self.lo
        if self.hi is not None:
            json_schema["exclusiveMaximum" if self.hi_open else "maximum"] = self.hi
        return json_schema


Vec3 = tuple[float, float, float]
RGBA = tuple[float, float, float, float]
Positive = Annotated[float, Range(0, None, lo_open=True)]
NonNegative = Annotated[float, Range(0, None)]
Exponent = Annotated[float, Range(0, 128)]


def _check_cutoff(v: float) -> float:
    if not (0 <= v <= 90 or v == 180):
        raise PydanticCustomError("range", "must be in [0, 90] or exactly 180 (got {got})", {"got": _fmt(v)})
    return v


SpotCutoff = Annotated[
    float,
    AfterValidator(_check_cutoff),
    WithJsonSchema({"anyOf": [{"type": "number", "minimum": 0, "maximum": 90}, {"const": 180}]}),
]


def _nonzero(v: tuple[float, ...], what: str) -> tuple[float, ...]:
    if all(c == 0 for c in v):
        raise PydanticCustomError("nonzero", "{what} must not be all 0", {"what": what})
    return v


NonZeroVec3 = Annotated[Vec3, AfterValidator(lambda v: _nonzero(v, "the direction"))]


class Strict(BaseModel):
    """Base of every scene model: strict, closed, finite."""

    model_config = ConfigDict(strict=True, extra="forbid", allow_inf_nan=False, validate_default=False)


# ---------------------------------------------------------------- transforms


class Translate(Strict):
    """A translation, one step of a `transform` list."""

    translate: Vec3 = Field(description="`glTranslatef(x, y, z)`: moves by [x, y, z], in the units of the current "
                                        "coordinates.")


def _check_axis(v: tuple[float, float, float, float]) -> tuple[float, float, float, float]:
    if v[1] == 0 and v[2] == 0 and v[3] == 0:
        raise PydanticCustomError("nonzero", "the axis (items 1..3) must not be all 0", {})
    return v


class Rotate(Strict):
    """A rotation, one step of a `transform` list."""

    rotate: Annotated[tuple[float, float, float, float], AfterValidator(_check_axis)] = Field(
        description="`glRotatef(angle, x, y, z)`: [angle, x, y, z], a rotation by `angle` degrees, counter-clockwise "
                    "as seen from the tip of the axis [x, y, z] looking toward the origin; the axis is normalized and "
                    "must not be all 0."
    )


class Scale(Strict):
    """A scaling, one step of a `transform` list."""

    scale: Vec3 = Field(description="`glScalef(x, y, z)`: scales by x, y and z along the axes. A non-uniform scale "
                                    "changes the length of the normals too (see `normalize` and `rescale_normal`); a "
                                    "negative factor mirrors the geometry.")


def _op_kind(v: Any) -> str | None:
    if isinstance(v, dict):
        for key in ("translate", "rotate", "scale"):
            if key in v:
                return key
    if isinstance(v, (Translate, Rotate, Scale)):
        return next(iter(type(v).model_fields))
    return None


TransformOp = Annotated[
    Annotated[Translate, Tag("translate")] | Annotated[Rotate, Tag("rotate")] | Annotated[Scale, Tag("scale")],
    Discriminator(
        _op_kind,
        custom_error_type="transform_op",
        custom_error_message='must be {"translate": [x,y,z]}, {"rotate": [angle,x,y,z]} or {"scale": [x,y,z]}',
    ),
]
Transform = list[TransformOp]

# ---------------------------------------------------------------- camera


class _CameraBase(Strict):
    """The view both cameras share: gluLookAt(eye, center, up)."""

    eye: Vec3 = Field((0.0, 0.0, 5.0), description="`gluLookAt(eye, center, up)`: where the camera is, in world "
                                                  "coordinates.")
    center: Vec3 = Field((0.0, 0.0, 0.0), description="`gluLookAt(eye, center, up)`: the point the camera looks at, "
                                                     "in world coordinates; must differ from `eye`.")
    up: Vec3 = Field((0.0, 1.0, 0.0), description="`gluLookAt(eye, center, up)`: the direction that is up in the "
                                                 "image; must not be 0 or parallel to the view direction "
                                                 "(center - eye). It need not be perpendicular to it.")

    @model_validator(mode="after")
    def _check_look_at(self) -> _CameraBase:
        f = [c - e for c, e in zip(self.center, self.eye, strict=True)]
        if all(x == 0 for x in f):
            raise semantic_error("center", "must differ from eye")
        u = self.up
        cross = (u[1] * f[2] - u[2] * f[1], u[2] * f[0] - u[0] * f[2], u[0] * f[1] - u[1] * f[0])
        scale = math.hypot(*u) * math.hypot(*f)
        if scale == 0 or math.hypot(*cross) <= 1e-12 * scale:
            raise semantic_error("up", "must not be 0 or parallel to the view direction (center - eye)")
        return self


class PerspectiveCamera(_CameraBase):
    """gluPerspective(fovy, width/height, near, far) after gluLookAt(eye, center, up)."""

    projection: Literal["perspective"] = Field("perspective", description="Which projection: \"perspective\" "
                                                                          "(may be left out) or \"ortho\".")
    fovy: Annotated[float, Range(0, 180, lo_open=True, hi_open=True)] = Field(
        45.0, description="`gluPerspective(fovy, aspect, near, far)`: the vertical field of view, in degrees; the "
                          "aspect is the viewport's width / height.")
    near: Positive = Field(0.1, description="`gluPerspective(fovy, aspect, near, far)`: the distance from the eye "
                                            "to the near clipping plane; nearer geometry is clipped. A small near "
                                            "wastes depth precision.")
    far: Positive = Field(100.0, description="`gluPerspective(fovy, aspect, near, far)`: the distance from the eye "
                                             "to the far clipping plane; must be greater than `near`.")

    @model_validator(mode="after")
    def _check_depth_range(self) -> PerspectiveCamera:
        if not self.near < self.far:
            raise semantic_error("far", f"must be greater than near ({_fmt(self.near)})")
        return self


class OrthoCamera(_CameraBase):
    """glOrtho(left, right, bottom, top, near, far) after gluLookAt(eye, center, up)."""

    projection: Literal["ortho"] = Field(description="Which projection: \"ortho\" (required for this camera).")
    left: float = Field(-2.0, description="`glOrtho(left, right, bottom, top, near, far)`: the x of the left "
                                          "clipping plane, in eye coordinates.")
    right: float = Field(2.0, description="`glOrtho(left, right, bottom, top, near, far)`: the x of the right "
                                          "clipping plane, in eye coordinates; must differ from `left`.")
    bottom: float = Field(-2.0, description="`glOrtho(left, right, bottom, top, near, far)`: the y of the bottom "
                                            "clipping plane, in eye coordinates.")
    top: float = Field(2.0, description="`glOrtho(left, right, bottom, top, near, far)`: the y of the top clipping "
                                        "plane, in eye coordinates; must differ from `bottom`.")
    near: float = Field(-10.0, description="`glOrtho(left, right, bottom, top, near, far)`: the distance to the near "
                                           "clipping plane along the view direction; negative is behind the eye.")
    far: float = Field(10.0, description="`glOrtho(left, right, bottom, top, near, far)`: the distance to the far "
                                         "clipping plane along the view direction; must differ from `near`.")

    @model_validator(mode="after")
    def _check_extent(self) -> OrthoCamera:
        for a, b in (("left", "right"), ("bottom", "top"), ("near", "far")):
            if getattr(self, a) == getattr(self, b):
                raise semantic_error(b, f"must differ from {a}")
        return self


def _projection_kind(v: Any) -> str:
    if isinstance(v, dict):
        kind = v.get("projection", "perspective")
        return kind if isinstance(kind, str) else "invalid"
    return "ortho" if isinstance(v, OrthoCamera) else "perspective"


Camera = Annotated[
    Annotated[PerspectiveCamera, Tag("perspective")] | Annotated[OrthoCamera, Tag("ortho")],
    Discriminator(
        _projection_kind,
        custom_error_type="projection",
        custom_error_message='projection must be "perspective" or "ortho"',
    ),
]

# ---------------------------------------------------------------- lighting state


class Viewport(Strict):
    """glViewport(0, 0, width, height): the size of the image, in pixels."""

    width: Annotated[int, Range(1, MAX_VIEWPORT)] = Field(
        512, description="`glViewport(0, 0, width, height)`: the image's width in pixels.")
    height: Annotated[int, Range(1, MAX_VIEWPORT)] = Field(
        512, description="`glViewport(0, 0, width, height)`: the image's height in pixels.")


class LightModel(Strict):
    """glLightModel: the lighting state that is not one light's; defaults are OpenGL's."""

    ambient: RGBA = Field((0.2, 0.2, 0.2, 1.0), description=(
        "`glLightModelfv(GL_LIGHT_MODEL_AMBIENT, rgba)`: the global ambient light a_cs, multiplied by the material's "
        "ambient and added to every lit point whatever the lights."))
    local_viewer: bool = Field(False, description=(
        "`glLightModeli(GL_LIGHT_MODEL_LOCAL_VIEWER, b)`: true: the specular half vector uses the direction from each "
        "point to the eye; false: the direction to the eye is taken as +z (eye coordinates) at every point, as if "
        "the eye were infinitely far away."))
    two_side: bool = Field(False, description=(
        "`glLightModeli(GL_LIGHT_MODEL_TWO_SIDE, b)`: true: back faces are lit with the back material and the "
        "reversed normal; false: both sides are lit as the front, with the normal as given."))
    color_control: Literal["single_color", "separate_specular_color"] = Field("single_color", description=(
        "`glLightModeli(GL_LIGHT_MODEL_COLOR_CONTROL, mode)`: GL_SINGLE_COLOR adds the specular term into the one "
        "color; GL_SEPARATE_SPECULAR_COLOR keeps it as a secondary color, clamped on its own and added after."))


Face = Literal["front", "back", "front_and_back"]
ColorMaterialMode = Literal["emission", "ambient", "diffuse", "specular", "ambient_and_diffuse"]


class ColorMaterial(Strict):
    """glEnable(GL_COLOR_MATERIAL) + glColorMaterial(face, mode); defaults are OpenGL's."""

    face: Face = Field("front_and_back", description=(
        "`glColorMaterial(face, mode)`: which side's material follows the vertex color (GL_FRONT, GL_BACK or "
        "GL_FRONT_AND_BACK)."))
    mode: ColorMaterialMode = Field("ambient_and_diffuse", description=(
        "`glColorMaterial(face, mode)`: which material color the vertex color replaces (GL_EMISSION, GL_AMBIENT, "
        "GL_DIFFUSE, GL_SPECULAR or GL_AMBIENT_AND_DIFFUSE)."))


WHITE: RGBA = (1.0, 1.0, 1.0, 1.0)
BLACK: RGBA = (0.0, 0.0, 0.0, 1.0)


class Light(Strict):
    """GL_LIGHTi, i its index in `lights`. `diffuse` and `specular` default by index (white for light 0,
    black else), as in OpenGL; every other default is OpenGL's too."""

    enabled: bool = Field(True, description=(
        "`glEnable(GL_LIGHTi)`: whether the light counts; a disabled light keeps its settings and adds nothing."))
    ambient: RGBA = Field(BLACK, description=(
        "`glLightfv(GL_LIGHTi, GL_AMBIENT, rgba)`: the light's ambient color a_cl, multiplied by the material's "
        "ambient; it reaches every point, lit side or not (still attenuated and spotted)."))
    diffuse: RGBA | None = Field(default=None, description=(
        "`glLightfv(GL_LIGHTi, GL_DIFFUSE, rgba)`: the light's diffuse color d_cl, multiplied by the material's "
        "diffuse and by n.L. Left out or null: OpenGL's default for the index, [1,1,1,1] for light 0, else "
        "[0,0,0,1]."))
    specular: RGBA | None = Field(default=None, description=(
        "`glLightfv(GL_LIGHTi, GL_SPECULAR, rgba)`: the light's specular color s_cl, multiplied by the material's "
        "specular and by (n.h)^shininess. Left out or null: OpenGL's default for the index, [1,1,1,1] for light 0, "
        "else [0,0,0,1]."))
    position: tuple[float, float, float, float] = Field((0.0, 0.0, 1.0, 0.0), description=(
        "`glLightfv(GL_LIGHTi, GL_POSITION, xyzw)`: transformed by the modelview of `frame`. w = 0: a directional "
        "light shining from the direction [x, y, z], never attenuated; else a positional light at [x/w, y/w, z/w]. "
        "The default, [0, 0, 1, 0], shines from +z toward -z."))
    spot_direction: NonZeroVec3 = Field((0.0, 0.0, -1.0), description=(
        "`glLightfv(GL_LIGHTi, GL_SPOT_DIRECTION, xyz)`: the axis of the spot cone, transformed by the modelview of "
        "`frame` (without its translation) and normalized; must not be all 0. Used only when `spot_cutoff` is not "
        "180."))
    spot_exponent: Exponent = Field(0.0, description=(
        "`glLightf(GL_LIGHTi, GL_SPOT_EXPONENT, e)`: how the light falls off from the cone's axis: the spot factor is "
        "t^e, t the cosine of the angle between the axis and the direction from the light to the point. 0: even "
        "across the cone."))
    spot_cutoff: SpotCutoff = Field(180.0, description=(
        "`glLightf(GL_LIGHTi, GL_SPOT_CUTOFF, c)`: the cone's half-angle in degrees; a point is lit only strictly "
        "inside it (as in Mesa, so 0 lights nothing). 180, the default: no spot, light in every direction. "
        "Directional lights can be spots too."))
    constant_attenuation: NonNegative = Field(1.0, description=(
        "`glLightf(GL_LIGHTi, GL_CONSTANT_ATTENUATION, kc)`: kc in att = 1 / (kc + kl d + kq d^2), d the distance "
        "from the light in eye coordinates; positional lights only. The three may not all be 0."))
    linear_attenuation: NonNegative = Field(0.0, description=(
        "`glLightf(GL_LIGHTi, GL_LINEAR_ATTENUATION, kl)`: kl in att = 1 / (kc + kl d + kq d^2); positional "
        "lights only."))
    quadratic_attenuation: NonNegative = Field(0.0, description=(
        "`glLightf(GL_LIGHTi, GL_QUADRATIC_ATTENUATION, kq)`: kq in att = 1 / (kc + kl d + kq d^2); positional "
        "lights only. The error for three zero coefficients names this field."))
    frame: Literal["world", "eye", "model"] = Field("world", description=(
        "`glLightfv(GL_LIGHTi, GL_POSITION / GL_SPOT_DIRECTION)`: the modelview current at those calls (the lab's "
        "name for where they are made): \"eye\", the identity, before gluLookAt: the light moves with the camera; "
        "\"world\", after gluLookAt: the light stays put in the scene; \"model\", after gluLookAt and the "
        "light's own `transform`."))
    transform: Transform = Field(default_factory=list, description=(
        '`glTranslatef` / `glRotatef` / `glScalef`: the light\'s own modelling transform, only with frame "model": '
        "issued after gluLookAt inside glPushMatrix / glPopMatrix, in array order (the last step acts on the "
        "position first)."))

    @model_validator(mode="after")
    def _check(self) -> Light:
        if self.constant_attenuation == 0 and self.linear_attenuation == 0 and self.quadratic_attenuation == 0:
            raise semantic_error(
                "quadratic_attenuation", "the three attenuation coefficients may not all be 0"
            )
        if self.transform and self.frame != "model":
            raise semantic_error("transform", f'is only allowed with frame "model" (frame is "{self.frame}")')
        return self

    @property
    def is_directional(self) -> bool:
        return self.position[3] == 0

    @property
    def is_spot(self) -> bool:
        return self.spot_cutoff != 180


class MaterialBack(Strict):
    """Overrides for GL_BACK; a missing field keeps the front value. Seen only with `light_model.two_side`."""

    ambient: RGBA | None = Field(None, description=(
        "`glMaterialfv(GL_BACK, GL_AMBIENT, rgba)`: the back faces' ambient color; null: the front value."))
    diffuse: RGBA | None = Field(None, description=(
        "`glMaterialfv(GL_BACK, GL_DIFFUSE, rgba)`: the back faces' diffuse color; null: the front value."))
    specular: RGBA | None = Field(None, description=(
        "`glMaterialfv(GL_BACK, GL_SPECULAR, rgba)`: the back faces' specular color; null: the front value."))
    emission: RGBA | None = Field(None, description=(
        "`glMaterialfv(GL_BACK, GL_EMISSION, rgba)`: the back faces' emitted color; null: the front value."))
    shininess: Exponent | None = Field(None, description=(
        "`glMaterialf(GL_BACK, GL_SHININESS, s)`: the back faces' specular exponent; null: the front value."))


class Material(Strict):
    """glMaterialfv(GL_FRONT_AND_BACK, ...), then `back` for GL_BACK; defaults are OpenGL's."""

    ambient: RGBA = Field((0.2, 0.2, 0.2, 1.0), description=(
        "`glMaterialfv(GL_FRONT_AND_BACK, GL_AMBIENT, rgba)`: a_cm, multiplied by the global ambient and by each "
        "light's ambient."))
    diffuse: RGBA = Field((0.8, 0.8, 0.8, 1.0), description=(
        "`glMaterialfv(GL_FRONT_AND_BACK, GL_DIFFUSE, rgba)`: d_cm, multiplied by each light's diffuse and by n.L; "
        "its alpha is the lit color's alpha."))
    specular: RGBA = Field(BLACK, description=(
        "`glMaterialfv(GL_FRONT_AND_BACK, GL_SPECULAR, rgba)`: s_cm, multiplied by each light's specular and by "
        "(n.h)^shininess. The default, black, shows no highlight."))
    emission: RGBA = Field(BLACK, description=(
        "`glMaterialfv(GL_FRONT_AND_BACK, GL_EMISSION, rgba)`: e_cm, added to the color whatever the lights."))
    shininess: Exponent = Field(0.0, description=(
        "`glMaterialf(GL_FRONT_AND_BACK, GL_SHININESS, s)`: the specular exponent in (n.h)^s; higher is a smaller, "
        "sharper highlight. 0: the specular factor is 1 wherever the light reaches the front (n.L > 0)."))
    back: MaterialBack | None = Field(None, description=(
        "`glMaterialfv(GL_BACK, ...)`: what differs on back faces, used only with `light_model.two_side`; null: "
        "the back is the front."))

    def side(self, face: Literal["front", "back"]) -> Material:
        """The material of one side, `back` merged in for the back side."""
        if face == "front" or self.back is None:
            return self.model_copy(update={"back": None})
        overrides = {k: v for k, v in self.back.model_dump().items() if v is not None}
        return self.model_copy(update={**overrides, "back": None})


# ---------------------------------------------------------------- meshes


class SphereMesh(Strict):
    """A sphere centred on the origin, poles on the y axis, with exact unit normals."""

    primitive: Literal["sphere"] = Field(description="Which primitive: \"sphere\".")
    radius: Positive = Field(1.0, description="The sphere's radius.")
    slices: Annotated[int, Range(3, 512)] = Field(32, description=(
        "How many divisions around the y axis (longitude). Fewer slices show the facets of Gouraud shading."))
    stacks: Annotated[int, Range(2, 512)] = Field(16, description=(
        "How many divisions from pole to pole (latitude)."))


class CubeMesh(Strict):
    """An axis-aligned cube centred on the origin: 24 vertices, 4 per face, each with its face's normal."""

    primitive: Literal["cube"] = Field(description="Which primitive: \"cube\".")
    size: Positive = Field(1.0, description="The length of an edge.")


class PlaneMesh(Strict):
    """A grid in the xz plane at y = 0, centred on the origin, facing +y."""

    primitive: Literal["plane"] = Field(description="Which primitive: \"plane\".")
    width: Positive = Field(2.0, description="The extent along x.")
    depth: Positive = Field(2.0, description="The extent along z.")
    nx: Annotated[int, Range(1, 1024)] = Field(1, description=(
        "How many cells along x (2 triangles each). Lighting is computed at the vertices (unless "
        "`per_fragment_lighting`), so a spot or a close point light needs many cells to show on a plane."))
    nz: Annotated[int, Range(1, 1024)] = Field(1, description="How many cells along z (2 triangles each).")


class TorusMesh(Strict):
    """A torus centred on the origin, around the y axis."""

    primitive: Literal["torus"] = Field(description="Which primitive: \"torus\".")
    major_radius: Positive = Field(0.7, description="The distance from the centre to the middle of the tube.")
    minor_radius: Positive = Field(0.3, description="The tube's radius.")
    sides: Annotated[int, Range(3, 512)] = Field(16, description="How many divisions around the tube.")
    rings: Annotated[int, Range(3, 512)] = Field(32, description="How many divisions along the major circle.")


class AssetMesh(Strict):
    """A mesh from a file: one shipped with the lab or one uploaded to the service."""

    asset: str = Field(min_length=1, max_length=200, description=(
        "A shipped asset's name (its file stem: \"teapot\", \"gem\") or an uploaded mesh's id; an unknown name is "
        "an error that lists what exists."))


class InlineMesh(Strict):
    """A mesh given in the scene itself, as the arrays of glDrawElements(GL_TRIANGLES)."""

    positions: list[Vec3] = Field(min_length=1, description=(
        "`glVertexPointer`: the vertices [x, y, z], in object coordinates."))
    normals: list[Vec3] = Field(description=(
        "`glNormalPointer`: one normal per position, in object coordinates; not normalized for you (see "
        "`normalize`)."))
    indices: list[tuple[int, int, int]] = Field(description=(
        "`glDrawElements(GL_TRIANGLES, ...)`: the triangles, each three indices into `positions` (each in [0, n-1], "
        "n the number of positions); their winding decides which side is the front (see `front_face`)."))
    colors: list[RGBA] | None = Field(None, description=(
        "`glColorPointer`: one color per position, in place of the object's `color`; null: every vertex has the "
        "object's color."))

    @model_validator(mode="after")
    def _check_counts(self) -> InlineMesh:
        n = len(self.positions)
        if len(self.normals) != n:
            raise semantic_error("normals", f"must have one normal per position ({n}), got {len(self.normals)}")
        if self.colors is not None and len(self.colors) != n:
            raise semantic_error("colors", f"must have one color per position ({n}), got {len(self.colors)}")
        for t, tri in enumerate(self.indices):
            for k, i in enumerate(tri):
                if not 0 <= i < n:
                    raise semantic_error(f"indices[{t}][{k}]", f"must be in [0, {n - 1}] (got {i}): {n} positions")
        return self


PRIMITIVES = ("sphere", "cube", "plane", "torus")


def _mesh_kind(v: Any) -> str | None:
    if isinstance(v, dict):
        if "primitive" in v:
            p = v["primitive"]
            return p if p in PRIMITIVES else None
        if "asset" in v:
            return "asset"
        if "positions" in v:
            return "inline"
        return None
    for tag, cls in MESH_TYPES.items():
        if isinstance(v, cls):
            return tag
    return None


MeshSpec = Annotated[
    Annotated[SphereMesh, Tag("sphere")]
    | Annotated[CubeMesh, Tag("cube")]
    | Annotated[PlaneMesh, Tag("plane")]
    | Annotated[TorusMesh, Tag("torus")]
    | Annotated[AssetMesh, Tag("asset")]
    | Annotated[InlineMesh, Tag("inline")],
    Discriminator(
        _mesh_kind,
        custom_error_type="mesh_kind",
        custom_error_message=(
            'must be {"primitive": "sphere" | "cube" | "plane" | "torus", ...}, {"asset": name} '
            'or inline {"positions", "normals", "indices"}'
        ),
    ),
]
MESH_TYPES: dict[str, type[Strict]] = {
    "sphere": SphereMesh,
    "cube": CubeMesh,
    "plane": PlaneMesh,
    "torus": TorusMesh,
    "asset": AssetMesh,
    "inline": InlineMesh,
}


class SceneObject(Strict):
    """One mesh drawn with its own modelview, material and color."""

    name: str = Field(default="", max_length=200, description="A label for people (the page shows it); not drawn.")
    mesh: MeshSpec = Field(description=(
        "The geometry: a primitive ({\"primitive\": \"sphere\" | \"cube\" | \"plane\" | \"torus\", ...}), a "
        "mesh file ({\"asset\": name}) or an inline mesh ({\"positions\", \"normals\", \"indices\"})."))
    transform: Transform = Field(default_factory=list, description=(
        "`glTranslatef` / `glRotatef` / `glScalef`: the modelling transform, issued after gluLookAt inside "
        "glPushMatrix / glPopMatrix, in array order, so the last step acts on the vertices first."))
    material: Material = Field(default_factory=Material, description=(
        "`glMaterial`: the object's material; left out, OpenGL's default material."))
    color: RGBA = Field(WHITE, description=(
        "`glColor4f(r, g, b, a)`: the vertex color: what is drawn with `lighting` off, and what `color_material` "
        "puts into the material. An inline mesh's `colors` replace it."))
    visible: bool = Field(True, description="false: the object stays in the scene but is not drawn.")


# ---------------------------------------------------------------- the scene


class Scene(Strict):
    """One lightlab scene: everything a renderer needs to draw one frame."""

    format: Literal["lightlab-scene/1"] = Field(description=(
        "The format and its version; required, and always \"lightlab-scene/1\"."))
    title: str = Field(default="", max_length=200, description="The scene's title, shown by the page.")
    description: str = Field(default="", max_length=4000, description=(
        "The lesson text the page shows beside the image, in paragraphs separated by blank lines."))
    viewport: Viewport = Field(default_factory=Viewport, description=(
        "`glViewport(0, 0, width, height)`: the image's size in pixels."))
    clear_color: RGBA = Field(BLACK, description=(
        "`glClearColor(r, g, b, a)`: the background; each channel is clamped to [0, 1] when it is written."))
    camera: Camera = Field(default_factory=PerspectiveCamera, description=(
        "`gluLookAt` + `gluPerspective` or `glOrtho`: the view and the projection; \"projection\" picks the "
        "camera, \"perspective\" when left out."))
    depth_test: bool = Field(True, description=(
        "`glEnable(GL_DEPTH_TEST)` + `glDepthFunc(GL_LESS)`: nearer fragments hide farther ones (the depth buffer "
        "is cleared to 1). false: later objects and triangles paint over earlier ones."))
    lighting: bool = Field(True, description=(
        "`glEnable(GL_LIGHTING)`: false: every vertex has its color (the object's `color` or the mesh's `colors`), "
        "clamped, and materials and lights are ignored."))
    shade_model: Literal["smooth", "flat"] = Field("smooth", description=(
        "`glShadeModel(mode)`: GL_SMOOTH interpolates the vertices' colors across a triangle (Gouraud); GL_FLAT "
        "gives the whole triangle the color of its last vertex."))
    front_face: Literal["ccw", "cw"] = Field("ccw", description=(
        "`glFrontFace(mode)`: which winding, seen in the image, makes a triangle front-facing: GL_CCW "
        "(counter-clockwise) or GL_CW."))
    cull_face: Literal["none", "back", "front", "front_and_back"] = Field("none", description=(
        "`glEnable(GL_CULL_FACE)` + `glCullFace(mode)`: which triangles are not drawn: GL_BACK, GL_FRONT or "
        "GL_FRONT_AND_BACK; \"none\": culling disabled."))
    normalize: bool = Field(False, description=(
        "`glEnable(GL_NORMALIZE)`: normals are scaled to unit length after the normal matrix, so scaling and "
        "unnormalized mesh normals light correctly. Takes precedence over `rescale_normal`."))
    rescale_normal: bool = Field(False, description=(
        "`glEnable(GL_RESCALE_NORMAL)`: normals are multiplied by one factor from the modelview, which makes unit "
        "normals unit again under a uniform scale (only then)."))
    light_model: LightModel = Field(default_factory=LightModel, description=(
        "`glLightModel`: the global ambient light, the local viewer, two-sided lighting and the color control."))
    color_material: ColorMaterial | None = Field(None, description=(
        "`glEnable(GL_COLOR_MATERIAL)` + `glColorMaterial(face, mode)`: the vertex color replaces a material color; "
        "null: disabled, the material is used as given."))
    per_fragment_lighting: bool = Field(False, description=(
        "Not OpenGL: the lab's extension that lights every pixel, with the eye position and normal interpolated and "
        "the normal renormalized, instead of every vertex (Gouraud). Only with `lighting` on and shade_model "
        "\"smooth\"; the reference renderer and the page draw it, the opengl renderer refuses it."))
    lights: list[Light] = Field(default_factory=list, max_length=MAX_LIGHTS, description=(
        "GL_LIGHT0 to GL_LIGHT7: the light at index i is GL_LIGHTi. No lights: only the emission and the global "
        "ambient light a lit scene."))
    objects: list[SceneObject] = Field(default_factory=list, description="What is drawn, in array order.")

    @model_validator(mode="after")
    def _fill_light_defaults(self) -> Scene:
        """Give each light the diffuse and specular OpenGL gives GL_LIGHTi."""
        for i, light in enumerate(self.lights):
            default = WHITE if i == 0 else BLACK
            if light.diffuse is None:
                light.diffuse = default
            if light.specular is None:
                light.specular = default
        return self
