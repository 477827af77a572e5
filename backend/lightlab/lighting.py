"""The OpenGL 1.x lighting equation (section 2.14, as Mesa implements it), in numpy.

    color = e_cm + a_cm * a_cs
          + sum over enabled lights of att * spot * (ambient + diffuse + specular)
    ambient  = a_cm * a_cl
    diffuse  = (n . L)+ * d_cm * d_cl
    specular = f * (n . h)+^s * s_cm * s_cl,   f = 1 where n . L > 0, else 0

Each term is a function named as in docs/lighting.md (and in the GLSL and TypeScript mirrors). The
same functions light vertices (Gouraud) and pixels (the `per_fragment_lighting` extension): every
array is `(n, k)` over n points.

A part of the equation can be drawn alone, as the page's views do (`u_terms`, `u_light_set` in
frontend/src/gl/chunks): `terms` names the parts kept (TERMS), `lights` the GL_LIGHTi counted;
each part is clamped like the whole.
"""

from __future__ import annotations

from collections.abc import Collection
from dataclasses import dataclass
from typing import Literal

import numpy as np
from numpy.typing import NDArray

from .scene.model import ColorMaterial, LightModel, Material, Scene
from .transforms import Mat4, light_frame_matrix
from .transforms32 import cos_cutoff32, dot3_32, light_direction32, light_position32, light_spot_direction32

F64 = NDArray[np.float64]

Term = Literal["emission", "global_ambient", "ambient", "diffuse", "specular"]
# The parts of the equation, as the page's TERMS (frontend/src/gl/constants.ts) names them.
TERMS: tuple[Term, ...] = ("emission", "global_ambient", "ambient", "diffuse", "specular")
ALL_TERMS: frozenset[Term] = frozenset(TERMS)


@dataclass(frozen=True)
class SpotCone32:
    """A spot light as Mesa's vertex program holds it, in float32 (`transforms32`), for deciding which
    vertices lie inside its cone exactly as Mesa does.

    position   : (3,) float32 STATE_LIGHT_POSITION's xyz (w divided out), or for a directional light
                 STATE_LIGHT_POSITION_NORMALIZED's (the unit vector toward it)
    direction  : (3,) float32 STATE_LIGHT_SPOT_DIR_NORMALIZED's xyz
    cos_cutoff : float32 its w, _CosCutoff
    """

    position: NDArray[np.float32]
    direction: NDArray[np.float32]
    cos_cutoff: np.float32


@dataclass(frozen=True)
class EyeLight:
    """One enabled GL_LIGHTi, with position and spot direction already in eye coordinates.

    position       : (4,) float64, M @ position at glLight time; w = 0 for a directional light
    spot_direction : (3,) float64, unit(upper 3x3 of M @ spot_direction)
    ambient, diffuse, specular : (4,) float64, a_cl, d_cl, s_cl
    cone32         : the same light in Mesa's float32, for its spot cone; None for a light without one
                     (cutoff 180), and for one made by hand, whose cone is decided in float64 against
                     Mesa's float32 cos cutoff
    """

    position: F64
    spot_direction: F64
    ambient: F64
    diffuse: F64
    specular: F64
    constant_attenuation: float
    linear_attenuation: float
    quadratic_attenuation: float
    spot_cutoff: float
    spot_exponent: float
    cone32: SpotCone32 | None = None

    @property
    def is_directional(self) -> bool:
        return bool(self.position[3] == 0)


def place_lights(scene: Scene, view: Mat4, lights: Collection[int] | None = None) -> list[EyeLight]:
    """The enabled lights of `scene`, transformed by the modelview of their `frame`; only the
    GL_LIGHTi with i in `lights` when it is given (the page's `u_light_set`)."""
    placed = []
    for i, light in enumerate(scene.lights):
        if not light.enabled or (lights is not None and i not in lights):
            continue
        assert light.diffuse is not None and light.specular is not None  # filled in by the scene model
        m = light_frame_matrix(light, view)
        direction = m[:3, :3] @ np.asarray(light.spot_direction, dtype=np.float64)
        directional = light.position[3] == 0
        cone32 = None if light.spot_cutoff == 180 else SpotCone32(
            light_direction32(scene, light) if directional else light_position32(scene, light)[:3],
            light_spot_direction32(scene, light), cos_cutoff32(light.spot_cutoff))
        placed.append(
            EyeLight(
                position=m @ np.asarray(light.position, dtype=np.float64),
                spot_direction=direction / np.linalg.norm(direction),
                ambient=np.asarray(light.ambient, dtype=np.float64),
                diffuse=np.asarray(light.diffuse, dtype=np.float64),
                specular=np.asarray(light.specular, dtype=np.float64),
                constant_attenuation=light.constant_attenuation,
                linear_attenuation=light.linear_attenuation,
                quadratic_attenuation=light.quadratic_attenuation,
                spot_cutoff=light.spot_cutoff,
                spot_exponent=light.spot_exponent,
                cone32=cone32,
            )
        )
    return placed


@dataclass(frozen=True)
class MaterialTerms:
    """The material of one side at n points (color material already applied).

    emission, ambient, diffuse, specular : (n, 4) float64 or (1, 4) float64 (broadcast)
    """

    emission: F64
    ambient: F64
    diffuse: F64
    specular: F64
    shininess: float


def material_terms(
    material: Material,
    side: Literal["front", "back"],
    color_material: ColorMaterial | None,
    vertex_colors: F64,
) -> MaterialTerms:
    """e_cm, a_cm, d_cm, s_cm, s of `side`; glColorMaterial swaps in the vertex colors `(n, 4)`."""
    m = material.side(side)
    terms = {
        "emission": np.asarray(m.emission, dtype=np.float64)[None, :],
        "ambient": np.asarray(m.ambient, dtype=np.float64)[None, :],
        "diffuse": np.asarray(m.diffuse, dtype=np.float64)[None, :],
        "specular": np.asarray(m.specular, dtype=np.float64)[None, :],
    }
    if color_material is not None and color_material.face in (side, "front_and_back"):
        tracked = ("ambient", "diffuse") if color_material.mode == "ambient_and_diffuse" else (color_material.mode,)
        for name in tracked:
            terms[name] = vertex_colors
    return MaterialTerms(shininess=m.shininess, **terms)


def dot(a: F64, b: F64) -> F64:
    """Row-wise dot product of (n, 3) arrays (b may be (3,)): (n,) float64."""
    return np.einsum("...i,...i->...", a, b) if b.ndim == a.ndim else a @ b


def length(v: F64) -> F64:
    """Row lengths of `v` (n, 3): (n,) float64."""
    lengths: F64 = np.sqrt(np.einsum("...i,...i->...", v, v))
    return lengths


def unit(v: F64, lengths: F64 | None = None) -> F64:
    """Rows of `v` (n, 3) scaled to unit length (`lengths` (n,) if known); a zero row stays zero."""
    n = (length(v) if lengths is None else lengths)[..., None]
    with np.errstate(divide="ignore", invalid="ignore"):
        scaled: F64 = v / n
    zero = n[..., 0] == 0
    if zero.any():  # rare: a point at the light, or a zero normal
        scaled[zero] = 0.0
    return scaled


def vertex_to_light(light: EyeLight, P: F64) -> tuple[F64, F64 | None]:
    """L, the unit vector from each point to the light, `(n, 3)`, and the distance d `(n,)`
    (None for a directional light, whose L is the unit vector along its xyz)."""
    if light.is_directional:
        L = unit(light.position[None, :3])
        return np.broadcast_to(L, P.shape), None
    to_light = light.position[:3] / light.position[3] - P
    d = length(to_light)
    return unit(to_light, d), d


def attenuation(light: EyeLight, d: F64 | None, n_points: int) -> F64:
    """att = 1 / (kc + kl*d + kq*d^2) for a positional light, 1 for a directional one: (n,)."""
    if d is None:
        return np.ones(n_points)
    return 1.0 / (light.constant_attenuation + light.linear_attenuation * d + light.quadratic_attenuation * d * d)


def spot_effect(light: EyeLight, L: F64, eye32: NDArray[np.float32] | None = None) -> F64:
    """spot = 1 for cutoff 180; else t = dot(-L, spot_direction): 0 outside the cone, else
    t^exponent. Directional lights have a spot effect too. (n,)

    Inside means cos(cutoff) < t, strictly, with Mesa's float32 cos(cutoff) (the C library's cosf: for
    60 degrees 0.49999997, not 0.5), so a vertex exactly on the cone is outside and cutoff 0 lights
    nothing ("0 where t < cos(cutoff)", read literally, would light it; Mesa's SLT does not). Given
    `eye32`, the vertices' eye positions (n, 3) float32 as Mesa's vertex program computes them, t is
    computed for the decision as that program does (`spot_cosine32`): on a cone that round numbers
    put vertices exactly on, float32 and float64 fall on different sides. t^exponent itself is the
    float64 value.
    """
    if light.spot_cutoff == 180:
        return np.ones(len(L))
    t = dot(-L, light.spot_direction)
    if eye32 is not None and light.cone32 is not None:
        inside = light.cone32.cos_cutoff < spot_cosine32(light.cone32, light.is_directional, eye32)
    else:
        inside = t > cos_cutoff32(light.spot_cutoff)
    return np.where(inside, np.power(np.maximum(t, 0.0), light.spot_exponent), 0.0)


def spot_cosine32(cone: SpotCone32, directional: bool, eye32: NDArray[np.float32]) -> NDArray[np.float32]:
    """t = DP3(-VPpli, spot direction) at vertices `eye32` (n, 3) float32, as ffvertex_prog.c's
    calculate_light_attenuation computes it on llvmpipe (measured bit for bit): VPpli = Ppli - V, then
    VPpli * (1 / sqrtf(DP3(VPpli, VPpli))), every operation rounded to float32, none fused; a
    directional light's VPpli is its normalized position, the same at every vertex. (n,) float32."""
    if directional:
        return np.broadcast_to(dot3_32(-cone.position, cone.direction), (len(eye32),))
    to_light = cone.position - eye32
    with np.errstate(divide="ignore", invalid="ignore"):  # a vertex at the light: NaN, outside, as in Mesa
        to_light *= (np.float32(1) / np.sqrt(dot3_32(to_light, to_light)))[:, None]
    return dot3_32(-to_light, cone.direction)


def half_vector(L: F64, P: F64, local_viewer: bool) -> F64:
    """h = unit(L + (0,0,1)), or unit(L + unit(-P)) with a local viewer: (n, 3)."""
    to_eye = unit(-P) if local_viewer else np.array([0.0, 0.0, 1.0])
    return unit(L + to_eye)


def ambient_term(mat: MaterialTerms, light: EyeLight) -> F64:
    """a_cm * a_cl: (n, 3)."""
    return mat.ambient[:, :3] * light.ambient[:3]


def diffuse_term(n_dot_L: F64, mat: MaterialTerms, light: EyeLight) -> F64:
    """(n . L)+ * (d_cm * d_cl): (n, 3). The product of the material's and the light's colors first,
    as Mesa does (its light products are computed once, on the CPU)."""
    return np.maximum(n_dot_L, 0.0)[:, None] * (mat.diffuse[:, :3] * light.diffuse[:3])


def specular_term(n_dot_L: F64, n_dot_h: F64, mat: MaterialTerms, light: EyeLight) -> F64:
    """f * (n . h)+^s * (s_cm * s_cl), with f = (n . L > 0); for s = 0 the factor is f: (n, 3)."""
    f = n_dot_L > 0
    if mat.shininess == 0:
        factor = f.astype(np.float64)  # never pow(0, 0)
    else:
        factor = np.where(f, np.power(np.maximum(n_dot_h, 0.0), mat.shininess), 0.0)
    return factor[:, None] * (mat.specular[:, :3] * light.specular[:3])


def scene_color(mat: MaterialTerms, light_model: LightModel, n_points: int,
                terms: Collection[Term] = ALL_TERMS) -> F64:
    """e_cm + a_cm * a_cs, or the one of them in `terms`: (n, 3)."""
    a_cs = np.asarray(light_model.ambient, dtype=np.float64)[:3]
    if "emission" in terms and "global_ambient" in terms:
        color = mat.emission[:, :3] + mat.ambient[:, :3] * a_cs
    elif "emission" in terms:
        color = mat.emission[:, :3]
    elif "global_ambient" in terms:
        color = mat.ambient[:, :3] * a_cs
    else:
        color = np.zeros((1, 3))
    return np.broadcast_to(color, (n_points, 3))


def light_points(
    P: F64,
    n: F64,
    mat: MaterialTerms,
    lights: list[EyeLight],
    light_model: LightModel,
    terms: Collection[Term] = ALL_TERMS,
    eye32: NDArray[np.float32] | None = None,
) -> tuple[F64, F64]:
    """The lit color of n points, each channel clamped to [0, 1].

    P : (n, 3) float64 eye positions; n : (n, 3) float64 eye normals (as the normalize mode left them)
    terms : the parts of the equation summed (all of them for the image; see the module docstring)
    eye32 : (n, 3) float32 the same positions as Mesa's vertex program computes them, for the spot
            cones (see `spot_effect`); None where the points are not vertices (per-fragment lighting)
    Returns (primary (n, 4), secondary (n, 3)): with `separate_specular_color` the specular sum
    is the secondary color; otherwise it is in the primary color and the secondary is 0.
    """
    count = len(P)
    separate = light_model.color_control == "separate_specular_color"
    primary = scene_color(mat, light_model, count, terms).copy()
    secondary = np.zeros((count, 3))
    for light in lights:
        L, d = vertex_to_light(light, P)
        att_spot = attenuation(light, d, count) * spot_effect(light, L, eye32)
        h = half_vector(L, P, light_model.local_viewer)
        n_dot_L = dot(n, L)
        n_dot_h = dot(n, h)
        # 0 + a + d is a + d exactly, so the whole equation is the image's to the bit
        ambient_and_diffuse = np.zeros((count, 3))
        if "ambient" in terms:
            ambient_and_diffuse += ambient_term(mat, light)
        if "diffuse" in terms:
            ambient_and_diffuse += diffuse_term(n_dot_L, mat, light)
        primary += att_spot[:, None] * ambient_and_diffuse
        if "specular" not in terms:
            continue
        specular = specular_term(n_dot_L, n_dot_h, mat, light)
        if separate:
            secondary += att_spot[:, None] * specular
        else:
            primary += att_spot[:, None] * specular
    alpha = np.broadcast_to(mat.diffuse[:, 3:4], (count, 1))
    return np.clip(np.concatenate([primary, alpha], axis=1), 0.0, 1.0), np.clip(secondary, 0.0, 1.0)
