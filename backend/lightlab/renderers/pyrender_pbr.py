"""The `pyrender` renderer: the same scene through a physically based pipeline ("then and now").

pyrender (https://pyrender.readthedocs.io) draws glTF 2.0's metallic-roughness model with a
Cook-Torrance BRDF (GGX distribution, Schlick Fresnel, Smith-Schlick geometry), lights in
physical units with inverse-square falloff, linear-light shading and a gamma of 2.2 on output.
This module maps the fixed-function scene onto it, once per frame, by the formulas below; the
page's "Then and now" panel shows the two images side by side with the same table.

Material (one per side; `lighting.material_terms` applies glColorMaterial first)

    base colour  = d_cm.rgb ^ 2.2          the diffuse, read as a display (sRGB-like) value and
                                           made linear; pyrender's output gamma undoes the 2.2
    roughness    = (2 / (s + 2)) ^ (1/4)   s = GL_SHININESS. Walter et al., "Microfacet Models for
                                           Refraction" (EGSR 2007, sec. 5.2): a Blinn-Phong lobe
                                           (n.h)^s has the width of a microfacet distribution with
                                           alpha = sqrt(2 / (s + 2)); pyrender's shader squares its
                                           roughness into alpha, so roughness = sqrt(alpha).
                                           s = 0 -> 1 (matte), 30 -> 0.50, 128 -> 0.35
    metallic     = clamp(t(s_cm) . t(d_cm) / (t(d_cm) . t(d_cm)), 0, 1),  t(c) = c - mean(c)
                                           how much of the diffuse's own tint the highlight
                                           carries. A white or grey GL_SPECULAR (plastic, paint:
                                           the highlight keeps the light's colour) gives 0; a
                                           highlight tinted like the diffuse (brass, gold) gives
                                           up to 1. A grey diffuse has no tint to follow: 0.
    emissive     = e_cm.rgb ^ 1.1          pyrender 0.1.45 adds emissive_factor^2 (its mesh.frag
                                           multiplies the factor by itself), so e^1.1 squared is the
                                           linear e^2.2, shown as e
    alpha        dropped: the fixed-function image does not blend (no GL_BLEND), so it is opaque
    a_cm         dropped: a PBR material has one albedo, the base colour lights the ambient too
    s_cm strength dropped for dielectrics: pyrender's dielectric reflectance (F0) is 4 %, and every
                 surface has a highlight, even one with GL_SPECULAR black (Fresnel)

Lights (placed by `lighting.place_lights`, in eye coordinates: the camera sits at the origin)

    w = 0               -> DirectionalLight along -position.xyz (a spot cutoff on a directional
                           light is GL's constant factor spot(L), folded into its intensity)
    w != 0, cutoff 180  -> PointLight at position.xyz / w
    w != 0, cutoff < 90 -> SpotLight along spot_direction,
                           outer cone = radians(GL_SPOT_CUTOFF),
                           inner cone = acos(0.5 ^ (1 / GL_SPOT_EXPONENT)), the angle where
                           cos^exponent falls to 1/2, at most the outer cone (exponent 0: equal,
                           a hard edge like GL's)
    colour              = d_cl.rgb normalised to a largest channel of 1, then ^ 2.2;
                           s_cl is dropped (a PBR light has one colour)
    intensity           = K * m ^ 2.2 * d_ref^2 * att(d_ref),  K = pi, m = max(d_cl.rgb),
                           att(d) = 1 / (kc + kl d + kq d^2),
                           d_ref = distance from the light to the camera's look-at point (gluLookAt's
                           center). With K = pi a white light at intensity pi, facing a surface,
                           gives a Lambertian base colour c its own colour c (pyrender's diffuse is
                           c (1 - F) / pi): the two images agree at d_ref, and pyrender's falloff is
                           inverse-square from there; kc, kl and kq only set that one level. A
                           directional light has intensity K * m ^ 2.2 * spot.
    ambient light       = (a_cs + sum of the enabled lights' a_cl).rgb ^ 2.2 as pyrender's scene
                           ambient_light (added as base colour x ambient); GL's attenuation and spot
                           factor of each light's ambient are dropped.
    pyrender draws at most 4 lights of each kind (the nearest ones when there are more).

Camera and state

    perspective -> PerspectiveCamera(yfov = radians(fovy), aspectRatio = width / height, near, far)
    ortho       -> OrthographicCamera(xmag = (right - left) / 2, ymag = (top - bottom) / 2), moved to
                   the centre of the box and back along z so that its near plane is in front of it
                   (pyrender's needs near > 0): the same box. pyrender would widen xmag to the
                   viewport's aspect; glOrtho does not, so the camera keeps it. A mirrored or reversed
                   box is refused.
    geometry    -> each object's vertices and normals in eye coordinates (its modelview applied here,
                   as `transforms` builds it: pyrender's nodes keep only translation, rotation and
                   scale, so a shear or a mirror would be lost in a node)
    faces       -> front faces (by GL_FRONT_FACE) with the front material, back faces as separate
                   reversed triangles: with two-sided lighting the back material and negated normals,
                   else the front ones; GL_CULL_FACE leaves out either set
    flat        -> each triangle takes the normal and colour of its last vertex (GL's provoking vertex)
    lighting off-> pyrender's flat (unlit) pass with the object's colour as is (no gamma)
    dropped     -> GL_NORMALIZE / GL_RESCALE_NORMAL (pyrender normalises every normal), depth test off
                   (pyrender always tests depth), local viewer (pyrender's viewer is always local),
                   separate specular colour, per_fragment_lighting (pyrender always shades per pixel)
    pyrender's own: it clamps n . l at 0.001, not 0, so a side turned away from a light still gets
                   0.1 % of it (lifted to about 4 % by the output gamma); it has no anti-aliasing here

pyrender 0.1.45 needs two adjustments, both made here: PyOpenGL's OSMesa platform (pyrender's
own pin of PyOpenGL 3.1.0 predates PyOpenGL's working OSMesa support, so the set-up installs it
without that pin, beside the PyOpenGL >= 3.1.7 the `opengl` renderer uses), and `np.infty`, which
numpy 2 removed and pyrender's Mesh.bounds still uses (an alias of `np.inf`, set before import).

The context is OSMesa's (software, llvmpipe), a 3.3 core profile created by pyrender in the same
process as the `opengl` renderer's compatibility context: each renderer makes its own current
before drawing, under its own lock.
"""

from __future__ import annotations

import contextlib
import math
import os
import threading
from dataclasses import dataclass
from typing import Any, Literal

import numpy as np
from numpy.typing import NDArray

from ..lighting import EyeLight, material_terms, place_lights, spot_effect
from ..meshes import DEFAULT_LIBRARY, AssetLibrary, Mesh, build_mesh
from ..scene.model import Material, OrthoCamera, PerspectiveCamera, Scene, SceneObject
from ..transforms import compose, normal_matrix, view_matrix
from . import RendererUnavailable

F64 = NDArray[np.float64]
Side = Literal["front", "back"]

GAMMA = 2.2
"""pyrender's output encoding (mesh.frag: pow(color, 1 / 2.2)); GL colours are read as display values."""
K = math.pi
"""Intensity of a white light that gives a Lambertian surface facing it its base colour."""
MIN_ROUGHNESS = 0.04  # pyrender's shader clamps roughness to at least this

_INSTALL_HINT = (
    "the pyrender renderer needs pyrender with PyOpenGL >= 3.1.7 and Mesa's OSMesa; pyrender pins PyOpenGL "
    "3.1.0 (no working OSMesa), so it is installed in two steps: pip install 'lightlab[pbr]' (what pyrender "
    "imports; in a checkout '.[pbr]'), then pip install --no-deps pyrender, with apt-get install libosmesa6; "
    "scripts/setup.sh does all of it in a checkout"
)
_lock = threading.Lock()
_offscreen: Any = None


# --------------------------------------------------------------------------- the mapping (pure)


def to_linear(rgb: Any) -> F64:
    """A display value (0..1, clamped below at 0) made linear: c ^ 2.2."""
    return np.power(np.maximum(np.asarray(rgb, dtype=np.float64), 0.0), GAMMA)


def roughness_of(shininess: float) -> float:
    """(2 / (s + 2)) ^ (1/4): pyrender's roughness whose alpha (= roughness^2) is Walter's sqrt(2 / (s + 2))."""
    return float((2.0 / (shininess + 2.0)) ** 0.25)


def metallic_of(diffuse: Any, specular: Any) -> float:
    """How much of the diffuse's tint the highlight carries: t(s).t(d) / t(d).t(d), clamped to [0, 1]."""
    d = np.asarray(diffuse, dtype=np.float64)[:3]
    s = np.asarray(specular, dtype=np.float64)[:3]
    td, ts = d - d.mean(), s - s.mean()
    norm = float(td @ td)
    if norm < 1e-9:
        return 0.0
    return float(np.clip((ts @ td) / norm, 0.0, 1.0))


def emissive_of(emission: Any) -> F64:
    """e ^ 1.1: pyrender adds the square of its emissive factor, e ^ 2.2, linear for e."""
    return np.power(np.maximum(np.asarray(emission, dtype=np.float64)[:3], 0.0), GAMMA / 2.0)


def spot_cones(cutoff_degrees: float, exponent: float) -> tuple[float, float]:
    """(inner, outer) cone angles in radians: outer = the cutoff, inner = acos(0.5 ^ (1 / exponent)) at most outer."""
    outer = math.radians(cutoff_degrees)
    if exponent <= 0:
        return outer, outer
    return min(math.acos(0.5 ** (1.0 / exponent)), outer), outer


def attenuation_at(kc: float, kl: float, kq: float, d: float) -> float:
    """GL's 1 / (kc + kl d + kq d^2)."""
    return 1.0 / (kc + kl * d + kq * d * d)


def point_intensity(strength: float, kc: float, kl: float, kq: float, d_ref: float) -> float:
    """K * strength^2.2 * d_ref^2 * att(d_ref): pyrender's I / d^2 equals GL's att(d) at d = d_ref."""
    d = max(d_ref, 1e-3)
    return float(K * strength**GAMMA * d * d * attenuation_at(kc, kl, kq, d))


@dataclass(frozen=True)
class PbrMaterial:
    """One side's metallic-roughness material."""

    base_color: F64  # (3,) linear
    metallic: float
    roughness: float
    emissive: F64  # (3,) pyrender's emissive factor


def pbr_material(diffuse: Any, specular: Any, emission: Any, shininess: float) -> PbrMaterial:
    return PbrMaterial(base_color=to_linear(np.asarray(diffuse, dtype=np.float64)[:3]),
                       metallic=metallic_of(diffuse, specular), roughness=roughness_of(shininess),
                       emissive=emissive_of(emission))


@dataclass(frozen=True)
class PbrLight:
    """One GL light as pyrender's: kind, colour (linear, largest channel 1), intensity, pose (eye coordinates)."""

    kind: str  # "directional" | "point" | "spot"
    color: F64
    intensity: float
    pose: F64  # (4, 4): pyrender lights shine along the pose's -z
    inner_cone: float = 0.0
    outer_cone: float = 0.0


def _frame_along(z_axis: F64, position: F64) -> F64:
    """A rigid pose whose +z is `z_axis` (unit) and whose origin is `position`."""
    helper = np.array([0.0, 1.0, 0.0]) if abs(z_axis[1]) < 0.9 else np.array([1.0, 0.0, 0.0])
    x = np.cross(helper, z_axis)
    x /= np.linalg.norm(x)
    y = np.cross(z_axis, x)
    pose = np.eye(4)
    pose[:3, 0], pose[:3, 1], pose[:3, 2], pose[:3, 3] = x, y, z_axis, position
    return pose


def pbr_light(light: EyeLight, look_at_eye: F64) -> PbrLight | None:
    """pyrender's light for one placed GL light; None when its diffuse is black (it adds nothing)."""
    rgb = np.maximum(light.diffuse[:3], 0.0)
    strength = float(rgb.max())
    if strength <= 0:
        return None
    color = np.power(rgb / strength, GAMMA)
    if light.is_directional:
        to_light = light.position[:3] / np.linalg.norm(light.position[:3])
        spot = float(spot_effect(light, to_light[None, :])[0])
        return PbrLight("directional", color, K * strength**GAMMA * spot, _frame_along(to_light, np.zeros(3)))
    where = light.position[:3] / light.position[3]
    d_ref = float(np.linalg.norm(where - look_at_eye))
    intensity = point_intensity(strength, light.constant_attenuation, light.linear_attenuation,
                                light.quadratic_attenuation, d_ref)
    if light.spot_cutoff == 180:
        return PbrLight("point", color, intensity, _frame_along(np.array([0.0, 0.0, 1.0]), where))
    inner, outer = spot_cones(light.spot_cutoff, light.spot_exponent)
    return PbrLight("spot", color, intensity, _frame_along(-light.spot_direction, where), inner, outer)


def ambient_light(scene: Scene) -> F64:
    """(a_cs + sum of the enabled lights' a_cl).rgb ^ 2.2: pyrender's scene ambient_light."""
    total = np.asarray(scene.light_model.ambient[:3], dtype=np.float64).copy()
    for light in scene.lights:
        if light.enabled:
            total += np.asarray(light.ambient[:3], dtype=np.float64)
    return to_linear(total)


@dataclass(frozen=True)
class CameraSpec:
    """pyrender's camera: kind, its parameters, and its pose in eye coordinates."""

    kind: str  # "perspective" | "ortho"
    pose: F64
    znear: float
    zfar: float
    yfov: float = 0.0
    aspect: float = 1.0
    xmag: float = 1.0
    ymag: float = 1.0


def camera_spec(scene: Scene) -> CameraSpec:
    cam = scene.camera
    if isinstance(cam, PerspectiveCamera):
        return CameraSpec("perspective", np.eye(4), cam.near, cam.far, yfov=math.radians(cam.fovy),
                          aspect=scene.viewport.width / scene.viewport.height)
    assert isinstance(cam, OrthoCamera)
    if cam.right < cam.left or cam.top < cam.bottom or cam.far < cam.near:
        raise RendererUnavailable("camera: pyrender's orthographic camera cannot draw a mirrored or reversed box "
                                  "(right < left, top < bottom or far < near)")
    shift = 1.0 - cam.near if cam.near <= 0 else 0.0  # pyrender's near must be > 0: the same box from further back
    pose = np.eye(4)
    pose[:3, 3] = ((cam.left + cam.right) / 2.0, (cam.bottom + cam.top) / 2.0, shift)
    return CameraSpec("ortho", pose, cam.near + shift, cam.far + shift,
                      xmag=(cam.right - cam.left) / 2.0, ymag=(cam.top - cam.bottom) / 2.0)


@dataclass(frozen=True)
class Part:
    """Triangles of one object with one material, in eye coordinates, front faces counter-clockwise."""

    positions: F64  # (n, 3)
    normals: F64  # (n, 3)
    indices: NDArray[np.int64]  # (m, 3)
    colors: F64 | None  # (n, 4) multipliers (linear, or as is when unlit), None for none
    material: PbrMaterial | None  # None: unlit, the base colour is `unlit_color`
    unlit_color: F64  # (4,)


def _side_material(obj: SceneObject, side: Side, scene: Scene, colors: F64) -> tuple[PbrMaterial, F64 | None]:
    """The PBR material of one side, and per-vertex linear multipliers when glColorMaterial tracks the diffuse."""
    terms = material_terms(obj.material, side, scene.color_material, colors)
    m = pbr_material(terms.diffuse.mean(axis=0), terms.specular.mean(axis=0), terms.emission.mean(axis=0),
                     terms.shininess)
    if len(terms.diffuse) == 1:
        return m, None
    per_vertex = np.concatenate([to_linear(terms.diffuse[:, :3]), np.ones((len(colors), 1))], axis=1)
    return PbrMaterial(np.ones(3), m.metallic, m.roughness, m.emissive), per_vertex


def object_parts(scene: Scene, obj: SceneObject, mesh: Mesh, view: F64) -> list[Part]:
    """The parts pyrender draws for one object (see the module docstring: faces, flat, lighting off)."""
    modelview = view @ compose(obj.transform)
    P = np.concatenate([mesh.positions, np.ones((mesh.vertex_count, 1))], axis=1) @ modelview.T
    P = P[:, :3] / P[:, 3:4]
    N = mesh.normals @ normal_matrix(modelview).T
    colors = mesh.colors if mesh.colors is not None else np.tile(np.asarray(obj.color), (mesh.vertex_count, 1))
    indices = mesh.indices
    if scene.shade_model == "flat":  # one vertex per corner, each with its triangle's provoking (last) vertex
        last = np.repeat(indices[:, 2], 3)
        P, N, colors = P[indices.reshape(-1)], N[last], colors[last]
        indices = np.arange(P.shape[0], dtype=np.int64).reshape(-1, 3)
    front = indices if scene.front_face == "ccw" else indices[:, ::-1]
    back = front[:, ::-1]
    faces: list[tuple[Side, NDArray[np.int64], F64]] = []
    if scene.cull_face not in ("front", "front_and_back"):
        faces.append(("front", front, N))
    if scene.cull_face not in ("back", "front_and_back"):
        two_side = scene.light_model.two_side and scene.lighting
        faces.append(("back" if two_side else "front", back, -N if two_side else N))
    parts = []
    for side, tris, normals in faces:
        if not scene.lighting:
            unlit = np.clip(colors, 0.0, 1.0)
            parts.append(Part(P, normals, np.ascontiguousarray(tris), unlit, None, np.ones(4)))
            continue
        material, per_vertex = _side_material(obj, side, scene, colors)
        parts.append(Part(P, normals, np.ascontiguousarray(tris), per_vertex, material, np.ones(4)))
    return parts


def material_summary(material: Material) -> dict[str, Any]:
    """The front material's mapping in numbers (for the page's table and the tests)."""
    m = pbr_material(material.diffuse, material.specular, material.emission, material.shininess)
    return {"base_color": m.base_color.tolist(), "metallic": m.metallic, "roughness": m.roughness,
            "emissive": m.emissive.tolist()}


# --------------------------------------------------------------------------- pyrender


def _pyrender() -> Any:
    """pyrender, imported with PyOpenGL's OSMesa platform (the one the `opengl` renderer uses too)."""
    os.environ.setdefault("PYOPENGL_PLATFORM", "osmesa")
    if os.environ["PYOPENGL_PLATFORM"] != "osmesa":
        raise RendererUnavailable(f"PYOPENGL_PLATFORM is {os.environ['PYOPENGL_PLATFORM']!r}, not 'osmesa'; "
                                  f"{_INSTALL_HINT}")
    vars(np).setdefault("infty", np.inf)  # numpy 2 removed np.infty; pyrender 0.1.45's Mesh.bounds uses it
    try:
        import pyrender
    except Exception as exc:  # ImportError, or a library under it failing to load
        raise RendererUnavailable(f"{_INSTALL_HINT} ({type(exc).__name__}: {exc})") from None
    return pyrender


def _renderer(pyrender: Any, width: int, height: int) -> Any:
    """The process's OffscreenRenderer, resized (OSMesa's buffer is remade at a new size)."""
    global _offscreen
    if _offscreen is None:
        try:
            _offscreen = pyrender.OffscreenRenderer(width, height)
        except Exception as exc:
            raise RendererUnavailable(f"pyrender cannot create an OSMesa context ({type(exc).__name__}: {exc}); "
                                      f"{_INSTALL_HINT}") from None
    _offscreen.viewport_width, _offscreen.viewport_height = width, height
    return _offscreen


def _forget_renderer() -> None:
    """Drop the process's OffscreenRenderer (after a failure); the next frame makes a new context."""
    global _offscreen
    if _offscreen is not None:
        with contextlib.suppress(Exception):  # a broken context: nothing more to free
            _offscreen.delete()
    _offscreen = None


def _pyrender_scene(pyrender: Any, scene: Scene, assets: AssetLibrary) -> Any:
    view = view_matrix(scene)
    meshes = [build_mesh(o.mesh, assets, f"objects[{k}].mesh") for k, o in enumerate(scene.objects)]
    out = pyrender.Scene(bg_color=np.asarray(scene.clear_color, dtype=np.float64),
                         ambient_light=ambient_light(scene))
    for obj, mesh in zip(scene.objects, meshes, strict=True):
        if not obj.visible or mesh.triangle_count == 0:
            continue
        primitives = []
        for part in object_parts(scene, obj, mesh, view):
            if part.material is None:
                material = pyrender.MetallicRoughnessMaterial(baseColorFactor=part.unlit_color, doubleSided=False)
            else:
                m = part.material
                material = pyrender.MetallicRoughnessMaterial(
                    baseColorFactor=np.append(m.base_color, 1.0), metallicFactor=m.metallic,
                    roughnessFactor=m.roughness, emissiveFactor=m.emissive, alphaMode="OPAQUE", doubleSided=False)
            primitives.append(pyrender.Primitive(
                positions=part.positions.astype(np.float32), normals=part.normals.astype(np.float32),
                indices=part.indices.astype(np.uint32), color_0=None if part.colors is None
                else part.colors.astype(np.float32), material=material))
        if primitives:  # none when GL_CULL_FACE is GL_FRONT_AND_BACK
            out.add(pyrender.Mesh(primitives=primitives, name=obj.name or None))
    if scene.lighting:
        look_at = view @ np.append(np.asarray(scene.camera.center, dtype=np.float64), 1.0)
        for light in place_lights(scene, view):
            mapped = pbr_light(light, look_at[:3])
            if mapped is None:
                continue
            if mapped.kind == "directional":
                node = pyrender.DirectionalLight(color=mapped.color, intensity=mapped.intensity)
            elif mapped.kind == "point":
                node = pyrender.PointLight(color=mapped.color, intensity=mapped.intensity)
            else:
                node = pyrender.SpotLight(color=mapped.color, intensity=mapped.intensity,
                                          innerConeAngle=mapped.inner_cone, outerConeAngle=mapped.outer_cone)
            out.add(node, pose=mapped.pose)
    camera, pose = pyrender_camera(pyrender, scene)
    out.add(camera, pose=pose)
    return out


def pyrender_camera(pyrender: Any, scene: Scene) -> tuple[Any, F64]:
    """pyrender's camera for the scene's, and its pose in eye coordinates."""
    cam = camera_spec(scene)
    if cam.kind == "perspective":
        camera = pyrender.PerspectiveCamera(yfov=cam.yfov, aspectRatio=cam.aspect, znear=cam.znear, zfar=cam.zfar)
    else:
        camera = _box_camera(pyrender)(xmag=cam.xmag, ymag=cam.ymag, znear=cam.znear, zfar=cam.zfar)
    return camera, cam.pose


_box_camera_class: Any = None


def _box_camera(pyrender: Any) -> Any:
    """OrthographicCamera keeping its xmag: pyrender's own widens xmag to the viewport's aspect, glOrtho does not."""
    global _box_camera_class
    if _box_camera_class is None:
        class BoxCamera(pyrender.OrthographicCamera):  # type: ignore[misc]
            def get_projection_matrix(self, width: int | None = None, height: int | None = None) -> Any:
                return super().get_projection_matrix()

        _box_camera_class = BoxCamera
    return _box_camera_class


def render_pyrender(scene: Scene, assets: AssetLibrary = DEFAULT_LIBRARY) -> NDArray[np.uint8]:
    """Draw `scene` with pyrender's metallic-roughness pipeline: (H, W, 3) uint8, row 0 at the top."""
    pyrender = _pyrender()
    width, height = scene.viewport.width, scene.viewport.height
    built = _pyrender_scene(pyrender, scene, assets)
    flags = pyrender.RenderFlags.NONE if scene.lighting else pyrender.RenderFlags.FLAT
    with _lock:
        renderer = _renderer(pyrender, width, height)
        try:
            color, _ = renderer.render(built, flags=flags)
        except RendererUnavailable:
            raise
        except Exception as exc:  # a GL error from the context: drop it, the next frame makes a new one
            _forget_renderer()
            raise RendererUnavailable(f"pyrender failed to draw this scene ({type(exc).__name__}: {exc})") from None
    image = np.ascontiguousarray(color[:, :, :3], dtype=np.uint8)
    if image.shape != (height, width, 3):
        raise RendererUnavailable(f"pyrender answered a {image.shape} image for a {width} x {height} viewport")
    return image
