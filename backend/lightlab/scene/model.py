"""The scene format, version 1, as pydantic models: the one source of truth.

Every default and range of `shared/spec/scene-format.md` is written here once. The JSON Schema
(`lightlab schema`, committed as `frontend/src/scene/scene.schema.json`) is generated from these
models, and the browser's TypeScript types are generated from that schema.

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
    translate: Vec3 = Field(description="glTranslatef(x, y, z)")


def _check_axis(v: tuple[float, float, float, float]) -> tuple[float, float, float, float]:
    if v[1] == 0 and v[2] == 0 and v[3] == 0:
        raise PydanticCustomError("nonzero", "the axis (items 1..3) must not be all 0", {})
    return v


class Rotate(Strict):
    rotate: Annotated[tuple[float, float, float, float], AfterValidator(_check_axis)] = Field(
        description="glRotatef(angle_degrees, x, y, z)"
    )


class Scale(Strict):
    scale: Vec3 = Field(description="glScalef(x, y, z)")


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
    eye: Vec3 = (0.0, 0.0, 5.0)
    center: Vec3 = (0.0, 0.0, 0.0)
    up: Vec3 = (0.0, 1.0, 0.0)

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

    projection: Literal["perspective"] = "perspective"
    fovy: Annotated[float, Range(0, 180, lo_open=True, hi_open=True)] = 45.0
    near: Positive = 0.1
    far: Positive = 100.0

    @model_validator(mode="after")
    def _check_depth_range(self) -> PerspectiveCamera:
        if not self.near < self.far:
            raise semantic_error("far", f"must be greater than near ({_fmt(self.near)})")
        return self


class OrthoCamera(_CameraBase):
    """glOrtho(left, right, bottom, top, near, far) after gluLookAt(eye, center, up)."""

    projection: Literal["ortho"]
    left: float = -2.0
    right: float = 2.0
    bottom: float = -2.0
    top: float = 2.0
    near: float = -10.0
    far: float = 10.0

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
    width: Annotated[int, Range(1, MAX_VIEWPORT)] = 512
    height: Annotated[int, Range(1, MAX_VIEWPORT)] = 512


class LightModel(Strict):
    """glLightModel."""

    ambient: RGBA = (0.2, 0.2, 0.2, 1.0)
    local_viewer: bool = False
    two_side: bool = False
    color_control: Literal["single_color", "separate_specular_color"] = "single_color"


Face = Literal["front", "back", "front_and_back"]
ColorMaterialMode = Literal["emission", "ambient", "diffuse", "specular", "ambient_and_diffuse"]


class ColorMaterial(Strict):
    """glEnable(GL_COLOR_MATERIAL) + glColorMaterial(face, mode); defaults are OpenGL's."""

    face: Face = "front_and_back"
    mode: ColorMaterialMode = "ambient_and_diffuse"


WHITE: RGBA = (1.0, 1.0, 1.0, 1.0)
BLACK: RGBA = (0.0, 0.0, 0.0, 1.0)


class Light(Strict):
    """GL_LIGHTi. `diffuse` and `specular` default by index (white for light 0, black else)."""

    enabled: bool = True
    ambient: RGBA = BLACK
    diffuse: RGBA | None = Field(default=None, description="default [1,1,1,1] for light 0, else [0,0,0,1]")
    specular: RGBA | None = Field(default=None, description="default [1,1,1,1] for light 0, else [0,0,0,1]")
    position: tuple[float, float, float, float] = (0.0, 0.0, 1.0, 0.0)
    spot_direction: NonZeroVec3 = (0.0, 0.0, -1.0)
    spot_exponent: Exponent = 0.0
    spot_cutoff: SpotCutoff = 180.0
    constant_attenuation: NonNegative = 1.0
    linear_attenuation: NonNegative = 0.0
    quadratic_attenuation: NonNegative = 0.0
    frame: Literal["world", "eye", "model"] = "world"
    transform: Transform = Field(default_factory=list, description='only with frame "model"')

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
    """Overrides for GL_BACK; a missing field keeps the front value."""

    ambient: RGBA | None = None
    diffuse: RGBA | None = None
    specular: RGBA | None = None
    emission: RGBA | None = None
    shininess: Exponent | None = None


class Material(Strict):
    """glMaterialfv(GL_FRONT_AND_BACK, ...), then `back` for GL_BACK."""

    ambient: RGBA = (0.2, 0.2, 0.2, 1.0)
    diffuse: RGBA = (0.8, 0.8, 0.8, 1.0)
    specular: RGBA = BLACK
    emission: RGBA = BLACK
    shininess: Exponent = 0.0
    back: MaterialBack | None = None

    def side(self, face: Literal["front", "back"]) -> Material:
        """The material of one side, `back` merged in for the back side."""
        if face == "front" or self.back is None:
            return self.model_copy(update={"back": None})
        overrides = {k: v for k, v in self.back.model_dump().items() if v is not None}
        return self.model_copy(update={**overrides, "back": None})


# ---------------------------------------------------------------- meshes


class SphereMesh(Strict):
    primitive: Literal["sphere"]
    radius: Positive = 1.0
    slices: Annotated[int, Range(3, 512)] = 32
    stacks: Annotated[int, Range(2, 512)] = 16


class CubeMesh(Strict):
    primitive: Literal["cube"]
    size: Positive = 1.0


class PlaneMesh(Strict):
    primitive: Literal["plane"]
    width: Positive = 2.0
    depth: Positive = 2.0
    nx: Annotated[int, Range(1, 1024)] = 1
    nz: Annotated[int, Range(1, 1024)] = 1


class TorusMesh(Strict):
    primitive: Literal["torus"]
    major_radius: Positive = 0.7
    minor_radius: Positive = 0.3
    sides: Annotated[int, Range(3, 512)] = 16
    rings: Annotated[int, Range(3, 512)] = 32


class AssetMesh(Strict):
    asset: str = Field(min_length=1, max_length=200, description="a shipped asset's name or an uploaded mesh's id")


class InlineMesh(Strict):
    positions: list[Vec3] = Field(min_length=1)
    normals: list[Vec3]
    indices: list[tuple[int, int, int]]
    colors: list[RGBA] | None = None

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
    name: str = Field(default="", max_length=200)
    mesh: MeshSpec
    transform: Transform = Field(default_factory=list)
    material: Material = Field(default_factory=Material)
    color: RGBA = WHITE
    visible: bool = True


# ---------------------------------------------------------------- the scene


class Scene(Strict):
    """One lightlab scene: everything a renderer needs to draw one frame."""

    format: Literal["lightlab-scene/1"]
    title: str = Field(default="", max_length=200)
    description: str = Field(default="", max_length=4000)
    viewport: Viewport = Field(default_factory=Viewport)
    clear_color: RGBA = BLACK
    camera: Camera = Field(default_factory=PerspectiveCamera)
    depth_test: bool = True
    lighting: bool = True
    shade_model: Literal["smooth", "flat"] = "smooth"
    front_face: Literal["ccw", "cw"] = "ccw"
    cull_face: Literal["none", "back", "front", "front_and_back"] = "none"
    normalize: bool = False
    rescale_normal: bool = False
    light_model: LightModel = Field(default_factory=LightModel)
    color_material: ColorMaterial | None = None
    per_fragment_lighting: bool = False
    lights: list[Light] = Field(default_factory=list, max_length=MAX_LIGHTS)
    objects: list[SceneObject] = Field(default_factory=list)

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
