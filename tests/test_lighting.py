"""The lighting equation, term by term, against values worked out by hand.

Two kinds of check:
- direct calls of the functions in `lightlab.lighting` (one per term of the equation), and
- tiny rendered scenes: a 4x4 viewport, an ortho camera looking down -z from (0, 0, 5) and a quad
  facing the camera that covers every pixel, so every pixel shows the lit color of the vertices
  (all four vertices lit alike -> a constant image) and value = round(clamp(c) * 255).

With the default camera the view matrix is a pure translation by (0, 0, -5), so world directions
are eye directions and an object normal (0, 0, 1) is the eye normal (0, 0, 1).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np
import pytest
from numpy.typing import NDArray

from lightlab.lighting import (
    EyeLight,
    MaterialTerms,
    ambient_term,
    attenuation,
    diffuse_term,
    half_vector,
    light_points,
    material_terms,
    place_lights,
    scene_color,
    specular_term,
    spot_effect,
    vertex_to_light,
)
from lightlab.renderers.reference import eye_normals, render
from lightlab.scene import Scene, parse_scene
from lightlab.scene.model import ColorMaterial, LightModel, Material
from lightlab.transforms import rescale_factor, rotate, translate, view_matrix
from lightlab.transforms32 import cos_cutoff32

F64 = NDArray[np.float64]
SIN60 = math.sqrt(3.0) / 2.0  # = cos 30
NO_AMBIENT = {"ambient": [0, 0, 0, 1]}  # light_model with a_cs = 0


# ---------------------------------------------------------------- helpers


def px(c: float) -> int:
    """The framebuffer value of one channel: round(clamp(c, 0, 1) * 255)."""
    return int(np.rint(min(max(c, 0.0), 1.0) * 255.0))


def rgb(r: float, g: float, b: float) -> tuple[int, int, int]:
    return px(r), px(g), px(b)


def grey(c: float) -> tuple[int, int, int]:
    return rgb(c, c, c)


def quad(
    z: float = 0.0,
    normal: tuple[float, float, float] = (0.0, 0.0, 1.0),
    half: float = 2.0,
    ccw: bool = True,
    colors: list[list[float]] | None = None,
    normals: Sequence[Sequence[float]] | None = None,
) -> dict[str, Any]:
    """An inline square in the plane z = `z` (corners at +-half), counter-clockwise seen from +z."""
    h = half
    mesh: dict[str, Any] = {
        "positions": [[-h, -h, z], [h, -h, z], [h, h, z], [-h, h, z]],
        "normals": normals if normals is not None else [list(normal)] * 4,
        "indices": [[0, 1, 2], [0, 2, 3]] if ccw else [[0, 2, 1], [0, 3, 2]],
    }
    if colors is not None:
        mesh["colors"] = colors
    return mesh


def make_scene(objects: list[dict[str, Any]], **fields: Any) -> Scene:
    """A 4x4 ortho scene (view [-1, 1]^2, eye (0, 0, 5) looking at the origin)."""
    doc: dict[str, Any] = {
        "format": "lightlab-scene/1",
        "viewport": {"width": 4, "height": 4},
        "camera": {"projection": "ortho", "left": -1, "right": 1, "bottom": -1, "top": 1},
        "objects": objects,
    }
    doc.update(fields)
    return parse_scene(doc)


def one_quad(material: dict[str, Any] | None = None, mesh: dict[str, Any] | None = None,
             transform: list[dict[str, Any]] | None = None, color: list[float] | None = None,
             **fields: Any) -> Scene:
    obj: dict[str, Any] = {"mesh": mesh if mesh is not None else quad()}
    if material is not None:
        obj["material"] = material
    if transform is not None:
        obj["transform"] = transform
    if color is not None:
        obj["color"] = color
    return make_scene([obj], **fields)


def image_of(scene: Scene) -> NDArray[np.uint8]:
    return render(scene).image


def constant(scene: Scene) -> tuple[int, int, int]:
    """The one color of an image whose pixels are all alike (asserted)."""
    image = image_of(scene)
    first = image[0, 0]
    assert np.all(image == first), f"image is not constant:\n{image[..., 0]}\n{image[..., 1]}\n{image[..., 2]}"
    return int(first[0]), int(first[1]), int(first[2])


def eye_light(
    position: tuple[float, float, float, float] = (0.0, 0.0, 1.0, 0.0),
    spot_direction: tuple[float, float, float] = (0.0, 0.0, -1.0),
    ambient: tuple[float, float, float, float] = (0.0, 0.0, 0.0, 1.0),
    diffuse: tuple[float, float, float, float] = (1.0, 1.0, 1.0, 1.0),
    specular: tuple[float, float, float, float] = (1.0, 1.0, 1.0, 1.0),
    kc: float = 1.0,
    kl: float = 0.0,
    kq: float = 0.0,
    cutoff: float = 180.0,
    exponent: float = 0.0,
) -> EyeLight:
    """A light already in eye coordinates (spot direction normalized, as place_lights does)."""
    d = np.asarray(spot_direction, dtype=np.float64)
    return EyeLight(
        position=np.asarray(position, dtype=np.float64),
        spot_direction=d / np.linalg.norm(d),
        ambient=np.asarray(ambient, dtype=np.float64),
        diffuse=np.asarray(diffuse, dtype=np.float64),
        specular=np.asarray(specular, dtype=np.float64),
        constant_attenuation=kc,
        linear_attenuation=kl,
        quadratic_attenuation=kq,
        spot_cutoff=cutoff,
        spot_exponent=exponent,
    )


def terms(
    emission: tuple[float, ...] = (0.0, 0.0, 0.0, 1.0),
    ambient: tuple[float, ...] = (0.2, 0.2, 0.2, 1.0),
    diffuse: tuple[float, ...] = (0.8, 0.8, 0.8, 1.0),
    specular: tuple[float, ...] = (0.0, 0.0, 0.0, 1.0),
    shininess: float = 0.0,
) -> MaterialTerms:
    def row(v: tuple[float, ...]) -> F64:
        return np.asarray(v, dtype=np.float64)[None, :]

    return MaterialTerms(emission=row(emission), ambient=row(ambient), diffuse=row(diffuse),
                         specular=row(specular), shininess=shininess)


def pts(*rows: tuple[float, float, float]) -> F64:
    return np.asarray(rows, dtype=np.float64).reshape(-1, 3)


def unit(*v: float) -> tuple[float, float, float]:
    a = np.asarray(v, dtype=np.float64)
    a = a / np.linalg.norm(a)
    return float(a[0]), float(a[1]), float(a[2])


# ---------------------------------------------------------------- L, d and attenuation


def test_vertex_to_light_directional_is_unit_xyz_and_has_no_distance() -> None:
    light = eye_light(position=(0.0, 3.0, 4.0, 0.0))
    L, d = vertex_to_light(light, pts((0, 0, 0), (10, -7, 3)))
    # unit((0, 3, 4)) = (0, 0.6, 0.8), the same at every point
    np.testing.assert_allclose(L, [[0, 0.6, 0.8], [0, 0.6, 0.8]], atol=1e-15)
    assert d is None


def test_vertex_to_light_positional_divides_by_w() -> None:
    light = eye_light(position=(2.0, 4.0, 6.0, 2.0))  # xyz / w = (1, 2, 3)
    L, d = vertex_to_light(light, pts((1, 2, 0), (4, 6, 3)))
    # (1,2,3) - (1,2,0) = (0,0,3): L = (0,0,1), d = 3
    # (1,2,3) - (4,6,3) = (-3,-4,0): L = (-0.6,-0.8,0), d = 5
    np.testing.assert_allclose(L, np.array([[0, 0, 1], [-0.6, -0.8, 0]]), atol=1e-15)
    assert d is not None
    np.testing.assert_allclose(d, [3.0, 5.0])


@pytest.mark.parametrize(
    ("kc", "kl", "kq", "d", "expected"),
    [
        (2.0, 0.0, 0.0, 2.0, 0.5),  # 1 / 2
        (0.0, 0.5, 0.0, 2.0, 1.0),  # 1 / (0.5 * 2)
        (0.0, 0.5, 0.0, 4.0, 0.5),  # 1 / (0.5 * 4)
        (1.0, 0.5, 0.0, 2.0, 0.5),  # 1 / (1 + 0.5 * 2)
        (0.0, 0.0, 0.25, 2.0, 1.0),  # 1 / (0.25 * 2^2)
        (0.0, 0.0, 0.25, 4.0, 0.25),  # 1 / (0.25 * 4^2)
        (1.0, 1.0, 1.0, 1.0, 1.0 / 3.0),  # 1 / (1 + 1 + 1)
    ],
)
def test_attenuation_each_coefficient(kc: float, kl: float, kq: float, d: float, expected: float) -> None:
    light = eye_light(position=(0.0, 0.0, 0.0, 1.0), kc=kc, kl=kl, kq=kq)
    np.testing.assert_allclose(attenuation(light, np.array([d]), 1), [expected])


def test_directional_light_is_not_attenuated() -> None:
    light = eye_light(position=(0.0, 0.0, 1.0, 0.0), kc=2.0, kl=1.0, kq=1.0)
    np.testing.assert_array_equal(attenuation(light, None, 3), [1.0, 1.0, 1.0])


def equidistant_quad(z: float = 0.0) -> dict[str, Any]:
    """Quad with its corners at distance 4 from the z axis: (+-2*sqrt2, +-2*sqrt2, z)."""
    return quad(z=z, half=2.0 * math.sqrt(2.0))


@pytest.mark.parametrize(
    ("coefficients", "att"),
    [
        ({"constant_attenuation": 2}, 0.5),  # 1 / 2
        ({"constant_attenuation": 0, "linear_attenuation": 0.5}, 0.4),  # 1 / (0.5 * 5)
        ({"constant_attenuation": 0, "quadratic_attenuation": 0.25}, 0.16),  # 1 / (0.25 * 25)
        ({}, 1.0),
    ],
)
def test_attenuation_rendered(coefficients: dict[str, float], att: float) -> None:
    # Light at world (0,0,3) = eye (0,0,-2); the corners are at eye (+-2.83, +-2.83, -5):
    # d = sqrt(4^2 + 3^2) = 5 at every corner, n.L = 3/5 = 0.6.
    # color = att * 0.6 * d_cm (0.9) * d_cl (1) = att * 0.54; no ambient anywhere.
    scene = one_quad(
        material={"ambient": [0, 0, 0, 1], "diffuse": [0.9, 0.9, 0.9, 1]},
        mesh=equidistant_quad(),
        light_model=NO_AMBIENT,
        lights=[{"position": [0, 0, 3, 1], **coefficients}],
    )
    assert constant(scene) == grey(att * 0.54)


def test_directional_light_ignores_attenuation_rendered() -> None:
    # att = 1 for w = 0, whatever the coefficients: 1 * n.L (1) * 0.8 + a_cm * a_cs (0.04) = 0.84
    scene = one_quad(lights=[{"position": [0, 0, 1, 0], "constant_attenuation": 4, "quadratic_attenuation": 3}])
    assert constant(scene) == grey(0.84)


def test_attenuation_scales_the_light_ambient_too() -> None:
    # ambient only (diffuse 0): e + a_cm*a_cs + att * a_cm * a_cl = 0 + 0 + 0.5 * 1 * 0.7 = 0.35
    scene = one_quad(
        material={"ambient": [1, 1, 1, 1], "diffuse": [0, 0, 0, 1]},
        light_model=NO_AMBIENT,
        lights=[{"position": [0, 0, 3, 1], "constant_attenuation": 2, "ambient": [0.7, 0.7, 0.7, 1]}],
    )
    assert constant(scene) == grey(0.35)


# ---------------------------------------------------------------- ambient and emission


def test_ambient_term_and_scene_color_direct() -> None:
    mat = terms(emission=(0.1, 0.0, 0.3, 1.0), ambient=(0.5, 0.4, 1.0, 1.0))
    light = eye_light(ambient=(0.2, 0.5, 0.0, 1.0))
    # a_cm * a_cl = (0.5*0.2, 0.4*0.5, 1.0*0.0) = (0.1, 0.2, 0)
    np.testing.assert_allclose(ambient_term(mat, light), [[0.1, 0.2, 0.0]])
    # e_cm + a_cm * a_cs with a_cs = (0.2, 0.2, 0.2): (0.1 + 0.1, 0 + 0.08, 0.3 + 0.2)
    model = LightModel(ambient=(0.2, 0.2, 0.2, 1.0))
    np.testing.assert_allclose(scene_color(mat, model, 2), [[0.2, 0.08, 0.5], [0.2, 0.08, 0.5]])


def test_global_ambient_only_rendered() -> None:
    # no lights: color = e_cm + a_cm * a_cs = (0.5, 0.25, 1.0) * (0.4, 0.48, 0.8) = (0.2, 0.12, 0.8)
    scene = one_quad(material={"ambient": [0.5, 0.25, 1.0, 1]}, light_model={"ambient": [0.4, 0.48, 0.8, 1]})
    assert constant(scene) == rgb(0.2, 0.12, 0.8)


def test_global_plus_light_ambient_rendered() -> None:
    # a light behind the quad (n.L = -1) still adds its ambient term:
    # 0.2*0.2 + 0.2*(0.5, 0.25, 0) = (0.04 + 0.1, 0.04 + 0.05, 0.04) = (0.14, 0.09, 0.04)
    scene = one_quad(lights=[{"position": [0, 0, -1, 0], "ambient": [0.5, 0.25, 0, 1]}])
    assert constant(scene) == rgb(0.14, 0.09, 0.04)


def test_default_material_and_defaults_light0() -> None:
    # defaults: a_cm 0.2, d_cm 0.8, a_cs 0.2, light 0 white diffuse along +z: 0.04 + 0.8 = 0.84
    assert constant(one_quad(lights=[{}])) == grey(0.84)


def test_default_light1_is_dark() -> None:
    # light 1 has black diffuse and specular by default: only a_cm * a_cs = 0.04 remains
    assert constant(one_quad(lights=[{"enabled": False}, {}])) == grey(0.04)


def test_emission_rendered() -> None:
    # e_cm + a_cm * a_cs = (0.2, 0.4, 0.6) + 0.04; no lights at all
    scene = one_quad(material={"emission": [0.2, 0.4, 0.6, 1]})
    assert constant(scene) == rgb(0.24, 0.44, 0.64)


def test_emission_is_not_lit_by_lights() -> None:
    # same emission with a light behind the quad: + 0 diffuse, + 0 ambient (a_cl = 0)
    scene = one_quad(material={"emission": [0.2, 0.4, 0.6, 1]}, lights=[{"position": [0, 0, -1, 0]}])
    assert constant(scene) == rgb(0.24, 0.44, 0.64)


# ---------------------------------------------------------------- diffuse


@pytest.mark.parametrize(
    ("angle", "n_dot_L"),
    [(0.0, 1.0), (60.0, 0.5), (90.0, 0.0), (120.0, -0.5), (180.0, -1.0)],
)
def test_diffuse_term_at_angles(angle: float, n_dot_L: float) -> None:
    a = math.radians(angle)
    L = pts((0.0, math.sin(a), math.cos(a)))
    n = pts((0.0, 0.0, 1.0))
    dot = np.einsum("ij,ij->i", n, L)
    np.testing.assert_allclose(dot, [n_dot_L], atol=1e-12)
    mat = terms(diffuse=(0.8, 0.6, 0.4, 1.0))
    light = eye_light(diffuse=(1.0, 0.5, 1.0, 1.0))
    # (n.L)+ * d_cm * d_cl, d_cm * d_cl = (0.8, 0.3, 0.4)
    expected = max(n_dot_L, 0.0) * np.array([0.8, 0.3, 0.4])
    np.testing.assert_allclose(diffuse_term(dot, mat, light), [expected], atol=1e-12)


@pytest.mark.parametrize(
    ("angle", "expected"),
    [
        (0.0, 0.8),  # cos 0 * 0.8
        (60.0, 0.4),  # cos 60 * 0.8 = 0.5 * 0.8
        (90.0, 0.0),  # grazing
        (135.0, 0.0),  # beyond 90: (n.L)+ = 0
    ],
)
def test_diffuse_rendered_at_angles(angle: float, expected: float) -> None:
    a = math.radians(angle)
    scene = one_quad(light_model=NO_AMBIENT, lights=[{"position": [0, math.sin(a), math.cos(a), 0]}])
    assert constant(scene) == grey(expected)


# ---------------------------------------------------------------- the half vector and specular


def test_half_vector_infinite_viewer() -> None:
    # L = (0, sin60, cos60): L + (0,0,1) = (0, 0.866, 1.5), length sqrt(0.75 + 2.25) = sqrt 3
    # h = (0, 0.5, 0.866) whatever P
    L = pts((0.0, SIN60, 0.5), (0.0, SIN60, 0.5))
    h = half_vector(L, pts((5, 5, -1), (-3, 0, -10)), local_viewer=False)
    np.testing.assert_allclose(h, [[0, 0.5, SIN60], [0, 0.5, SIN60]], atol=1e-12)
    # L = (1, 0, 0): h = unit(1, 0, 1)
    h = half_vector(pts((1, 0, 0)), pts((0, 0, -1)), local_viewer=False)
    np.testing.assert_allclose(h, [[math.sqrt(0.5), 0, math.sqrt(0.5)]], atol=1e-12)


def test_half_vector_local_viewer() -> None:
    # P = (2, 2, -1): |P| = 3, unit(-P) = (-2/3, -2/3, 1/3); L = (0, 0, 1)
    # L + unit(-P) = (-2/3, -2/3, 4/3), length sqrt(24)/3: h = (-2, -2, 4) / sqrt 24
    h = half_vector(pts((0, 0, 1)), pts((2, 2, -1)), local_viewer=True)
    s24 = math.sqrt(24.0)
    np.testing.assert_allclose(h, [[-2 / s24, -2 / s24, 4 / s24]], atol=1e-12)
    # a point straight ahead of the eye: unit(-P) = (0, 0, 1), same as the infinite viewer
    h = half_vector(pts((0.0, SIN60, 0.5)), pts((0, 0, -7)), local_viewer=True)
    np.testing.assert_allclose(h, [[0, 0.5, SIN60]], atol=1e-12)


def test_specular_shininess_zero_is_f() -> None:
    mat = terms(specular=(0.5, 0.25, 1.0, 1.0), shininess=0.0)
    light = eye_light(specular=(1.0, 1.0, 0.5, 1.0))
    # s = 0: the factor is f = (n.L > 0), never pow(0, 0) and never (n.h)+:
    # n.L = 0.2 > 0 with n.h = -0.3 < 0 still gives s_cm * s_cl = (0.5, 0.25, 0.5)
    n_dot_L = np.array([0.2, 0.2, 0.0, -0.2])
    n_dot_h = np.array([-0.3, 0.0, 1.0, 1.0])
    expected = np.array([[0.5, 0.25, 0.5], [0.5, 0.25, 0.5], [0, 0, 0], [0, 0, 0]])
    np.testing.assert_allclose(specular_term(n_dot_L, n_dot_h, mat, light), expected)


def test_specular_shininess_128() -> None:
    mat = terms(specular=(1.0, 1.0, 1.0, 1.0), shininess=128.0)
    light = eye_light()
    n_dot_L = np.array([0.5, 0.5, 0.5, 0.0, 0.5])
    n_dot_h = np.array([1.0, 0.99, 0.5, 1.0, -0.5])
    # 1^128 = 1; 0.99^128 = 0.27625; 0.5^128 = 2.9e-39; n.L = 0 -> f = 0; (n.h)+ = 0
    got = specular_term(n_dot_L, n_dot_h, mat, light)[:, 0]
    np.testing.assert_allclose(got, [1.0, 0.99**128, 0.5**128, 0.0, 0.0], rtol=1e-12, atol=0)
    assert got[1] == pytest.approx(0.276252, abs=1e-6)


def test_specular_shininess_zero_where_n_dot_h_negative_through_light_points() -> None:
    # n tilted away from the viewer, the light grazing from +x: n.L > 0 but n.h < 0.
    n = pts(unit(0.3, 0.0, -0.954))
    L_dir = unit(1.0, 0.0, 0.1)
    light = eye_light(position=(*L_dir, 0.0), diffuse=(0.0, 0.0, 0.0, 1.0))
    h = half_vector(pts(L_dir), pts((0, 0, -5)), local_viewer=False)
    assert float(n[0] @ np.asarray(L_dir)) > 0 and float(n[0] @ h[0]) < 0  # the setup
    mat = terms(ambient=(0, 0, 0, 1), specular=(0.5, 0.5, 0.5, 1.0), shininess=0.0)
    primary, secondary = light_points(pts((0, 0, -5)), n, mat, [light], LightModel(ambient=(0, 0, 0, 1)))
    # f * s_cm * s_cl = 1 * 0.5 * 1
    np.testing.assert_allclose(primary, [[0.5, 0.5, 0.5, 1.0]])
    np.testing.assert_allclose(secondary, [[0, 0, 0]])
    # with shininess 1 the same vertex gets (n.h)+ = 0: no specular
    mat1 = terms(ambient=(0, 0, 0, 1), specular=(0.5, 0.5, 0.5, 1.0), shininess=1.0)
    primary, _ = light_points(pts((0, 0, -5)), n, mat1, [light], LightModel(ambient=(0, 0, 0, 1)))
    np.testing.assert_allclose(primary, [[0, 0, 0, 1.0]])


def test_specular_behind_the_surface_is_zero_with_shininess_zero() -> None:
    # light behind (n.L = -1): f = 0, even for s = 0
    mat = terms(ambient=(0, 0, 0, 1), diffuse=(0, 0, 0, 1), specular=(1, 1, 1, 1), shininess=0.0)
    primary, _ = light_points(pts((0, 0, -5)), pts((0, 0, 1)), mat, [eye_light(position=(0, 0, -1, 0))],
                              LightModel(ambient=(0, 0, 0, 1)))
    np.testing.assert_allclose(primary, [[0, 0, 0, 1]])


SPECULAR_ONLY = {"ambient": [0, 0, 0, 1], "diffuse": [0, 0, 0, 1], "specular": [1, 1, 1, 1]}


@pytest.mark.parametrize(
    ("shininess", "expected"),
    [
        (0.0, 1.0),  # f = 1
        (1.0, SIN60),  # n.h = cos 30
        (2.0, 0.75),  # cos^2 30
        (10.0, 0.75**5),  # cos^10 30 = 0.2373
        (128.0, 0.75**64),  # ~1e-8: black
    ],
)
def test_specular_rendered_infinite_viewer(shininess: float, expected: float) -> None:
    # light at 60 deg from the normal: h = (0, 0.5, cos30), n.h = cos 30
    scene = one_quad(material={**SPECULAR_ONLY, "shininess": shininess}, light_model=NO_AMBIENT,
                     lights=[{"position": [0, SIN60, 0.5, 0], "diffuse": [0, 0, 0, 1]}])
    assert constant(scene) == grey(expected)


@pytest.mark.parametrize(("local_viewer", "expected"), [(False, 1.0), (True, 2.0 / 3.0)])
def test_specular_rendered_local_viewer(local_viewer: bool, expected: float) -> None:
    # quad corners at world (+-2, +-2, 4) = eye (+-2, +-2, -1); light along the normal (0,0,1).
    # infinite viewer: h = unit(L + (0,0,1)) = (0,0,1), n.h = 1 -> 1
    # local viewer: |P| = 3, h = (-+2, -+2, 4)/sqrt 24, n.h = 4/sqrt 24; shininess 2: 16/24 = 2/3
    # (the same at all four corners, so the image is constant)
    scene = one_quad(
        material={**SPECULAR_ONLY, "shininess": 2},
        mesh=quad(z=4.0, half=2.0),
        light_model={**NO_AMBIENT, "local_viewer": local_viewer},
        lights=[{"diffuse": [0, 0, 0, 1]}],
    )
    assert constant(scene) == grey(expected)


# ---------------------------------------------------------------- spot lights


def test_spot_effect_direct() -> None:
    # -L = (0, -0.6, -0.8): t = dot(-L, (0,0,-1)) = 0.8
    L = pts((0.0, 0.6, 0.8))
    assert spot_effect(eye_light(cutoff=180.0), L)[0] == 1.0
    assert spot_effect(eye_light(cutoff=40.0), L)[0] == pytest.approx(1.0)  # cos 40 = 0.766 < 0.8: 0.8^0
    assert spot_effect(eye_light(cutoff=40.0, exponent=2.0), L)[0] == pytest.approx(0.64)  # 0.8^2
    assert spot_effect(eye_light(cutoff=40.0, exponent=128.0), L)[0] == pytest.approx(0.8**128, rel=1e-9)
    assert spot_effect(eye_light(cutoff=35.0), L)[0] == 0.0  # cos 35 = 0.819 > 0.8: outside
    # cutoff 180 lights everything, even behind the spot direction (t = -0.8)
    assert spot_effect(eye_light(cutoff=180.0, exponent=50.0), pts((0.0, -0.6, -0.8)))[0] == 1.0


def test_spot_exactly_at_cutoff_is_zero() -> None:
    # Mesa's test is strict (cos cutoff < t) against its float32 cos cutoff (cosf): a vertex with t
    # equal to that value is outside. For 45 degrees the value is 0.70710677 (float32 of cos 45).
    cos45 = float(np.float32(0.70710677))
    L = pts((0.0, -math.sqrt(1 - cos45**2), cos45))
    assert float(np.dot(-L[0], [0.0, 0.0, -1.0])) == cos45
    assert spot_effect(eye_light(cutoff=45.0), L)[0] == 0.0
    # just inside: t = cos45 + 1e-6 -> t^0 = 1
    L_in = pts(unit(0.0, -math.sqrt(1 - (cos45 + 1e-6) ** 2), cos45 + 1e-6))
    assert spot_effect(eye_light(cutoff=45.0), L_in)[0] == 1.0


def test_mesa_cos_60_is_below_one_half() -> None:
    # cosf(60 degrees as a float) is 0.49999997, not 0.5, so t = 0.5 exactly is inside the cone in
    # Mesa, and in the reference
    assert float(cos_cutoff32(60.0)) == float(np.float32(0.49999997))
    L = pts((0.0, -SIN60, 0.5))
    assert float(np.dot(-L[0], [0.0, 0.0, -1.0])) == 0.5
    assert spot_effect(eye_light(cutoff=60.0), L)[0] == 1.0
    assert float(cos_cutoff32(90.0)) == 0.0  # cosf(pi/2) is -4.4e-8, which Mesa stores as 0


def test_spot_cutoff_zero_lights_nothing() -> None:
    # t = 1 exactly along the spot direction, cos 0 = 1: t > 1 never holds
    L = pts((0.0, 0.0, 1.0))
    assert spot_effect(eye_light(cutoff=0.0), L)[0] == 0.0
    scene = one_quad(light_model=NO_AMBIENT, lights=[{"position": [0, 0, 10, 1], "spot_cutoff": 0}])
    assert constant(scene) == (0, 0, 0)


def spot_scene(cutoff: float, exponent: float) -> Scene:
    # A diamond at world z = 1 (eye z = -4) with corners (+-3, 0) and (0, +-3); a positional spot
    # at the eye (world (0,0,5) = eye origin) pointing down -z. At every corner P:
    # |P| = 5, L = -P/5, t = dot(-L, (0,0,-1)) = 4/5 = 0.8, n.L = L_z = 0.8, att = 1.
    mesh = {
        "positions": [[3, 0, 1], [0, 3, 1], [-3, 0, 1], [0, -3, 1]],
        "normals": [[0, 0, 1]] * 4,
        "indices": [[0, 1, 2], [0, 2, 3]],
    }
    return one_quad(
        material={"ambient": [0, 0, 0, 1], "diffuse": [1, 1, 1, 1]},
        mesh=mesh,
        light_model=NO_AMBIENT,
        lights=[{"position": [0, 0, 5, 1], "spot_cutoff": cutoff, "spot_exponent": exponent}],
    )


@pytest.mark.parametrize(
    ("cutoff", "exponent", "expected"),
    [
        (40.0, 0.0, 0.8),  # inside (cos 40 = 0.766 < 0.8): spot 1, diffuse 0.8
        (40.0, 2.0, 0.512),  # spot 0.8^2 = 0.64, times n.L 0.8
        (40.0, 10.0, 0.8**11),  # 0.8^10 * 0.8 = 0.0859
        (35.0, 0.0, 0.0),  # outside (cos 35 = 0.819 > 0.8)
        (90.0, 1.0, 0.64),  # 0.8 * 0.8
        (180.0, 100.0, 0.8),  # no spot: the exponent does nothing
    ],
)
def test_spot_rendered(cutoff: float, exponent: float, expected: float) -> None:
    assert constant(spot_scene(cutoff, exponent)) == grey(expected)


@pytest.mark.parametrize(
    ("cutoff", "exponent", "expected"),
    [
        (50.0, 2.0, 0.4),  # t = cos 45 = 0.7071 > cos 50 = 0.643: spot = 0.5, 0.5 * 0.8
        (50.0, 0.0, 0.8),  # spot = 1
        (30.0, 0.0, 0.0),  # cos 30 = 0.866 > 0.7071: outside
    ],
)
def test_directional_light_with_spot_cutoff(cutoff: float, exponent: float, expected: float) -> None:
    # directional light along +z: -L = (0,0,-1); spot_direction unit(0,1,-1): t = 1/sqrt2
    scene = one_quad(
        light_model=NO_AMBIENT,
        lights=[{"position": [0, 0, 1, 0], "spot_direction": [0, 1, -1], "spot_cutoff": cutoff,
                 "spot_exponent": exponent}],
    )
    assert constant(scene) == grey(expected)
    # the same through spot_effect directly
    light = eye_light(position=(0, 0, 1, 0), spot_direction=(0, 1, -1), cutoff=cutoff, exponent=exponent)
    L, _ = vertex_to_light(light, pts((0, 0, -5)))
    assert spot_effect(light, L)[0] == pytest.approx(expected / 0.8, abs=1e-12)


def test_spot_also_scales_light_ambient() -> None:
    # outside the cone even the light's ambient contribution is 0 (att * spot multiplies it)
    scene = one_quad(
        material={"ambient": [1, 1, 1, 1], "diffuse": [0, 0, 0, 1]},
        light_model=NO_AMBIENT,
        lights=[{"position": [0, 0, 1, 0], "spot_direction": [0, 1, -1], "spot_cutoff": 30,
                 "ambient": [0.5, 0.5, 0.5, 1]}],
    )
    assert constant(scene) == (0, 0, 0)


# ---------------------------------------------------------------- two-sided lighting


TWO_SIDED_MATERIAL = {
    "ambient": [0, 0, 0, 1],
    "emission": [0, 0, 0.4, 1],
    "diffuse": [0, 0.6, 0, 1],
    "back": {"emission": [0.4, 0, 0, 1], "diffuse": [0.4, 0, 0, 1]},
}


def test_two_sided_back_face_uses_back_material_and_negated_normal() -> None:
    # The quad is wound clockwise on screen (back-facing) and its normal points away from the
    # viewer, (0,0,-1). Light along +z (toward the viewer).
    # two_side: back material with n = (0,0,1): n.L = 1 -> e (0.4,0,0) + d (0.4,0,0) = (0.8, 0, 0)
    scene = one_quad(material=TWO_SIDED_MATERIAL, mesh=quad(normal=(0, 0, -1), ccw=False),
                     light_model={**NO_AMBIENT, "two_side": True}, lights=[{}])
    assert constant(scene) == rgb(0.8, 0.0, 0.0)


def test_one_sided_back_face_uses_front_material_and_front_normal() -> None:
    # without two_side: front material with n = (0,0,-1): n.L = -1 -> emission only (0, 0, 0.4)
    scene = one_quad(material=TWO_SIDED_MATERIAL, mesh=quad(normal=(0, 0, -1), ccw=False),
                     light_model=NO_AMBIENT, lights=[{}])
    assert constant(scene) == rgb(0.0, 0.0, 0.4)


def test_two_sided_front_face_uses_front_material() -> None:
    # front-facing quad with n = (0,0,1): e (0,0,0.4) + d (0,0.6,0) = (0, 0.6, 0.4), two_side or not
    for two_side in (False, True):
        scene = one_quad(material=TWO_SIDED_MATERIAL, light_model={**NO_AMBIENT, "two_side": two_side},
                         lights=[{}])
        assert constant(scene) == rgb(0.0, 0.6, 0.4)


def test_two_sided_back_face_without_back_material_uses_front_values() -> None:
    # no `back`: the back side has the front's material; negated normal (0,0,1): 0.8 diffuse
    scene = one_quad(mesh=quad(normal=(0, 0, -1), ccw=False), light_model={**NO_AMBIENT, "two_side": True},
                     lights=[{}])
    assert constant(scene) == grey(0.8)


def test_two_sided_facing_follows_front_face_cw() -> None:
    # with front_face cw the clockwise quad is front-facing: front material, n = (0,0,-1): (0, 0, 0.4)
    scene = one_quad(material=TWO_SIDED_MATERIAL, mesh=quad(normal=(0, 0, -1), ccw=False), front_face="cw",
                     light_model={**NO_AMBIENT, "two_side": True}, lights=[{}])
    assert constant(scene) == rgb(0.0, 0.0, 0.4)
    # and the counter-clockwise quad (object normal (0,0,1)) is back-facing: back material with the
    # negated normal (0,0,-1): n.L = -1 -> the back emission only, (0.4, 0, 0)
    scene = one_quad(material=TWO_SIDED_MATERIAL, front_face="cw",
                     light_model={**NO_AMBIENT, "two_side": True}, lights=[{}])
    assert constant(scene) == rgb(0.4, 0.0, 0.0)


# ---------------------------------------------------------------- clamping and the color sum


def gradient_quad(left: list[float], right: list[float],
                  normals: Sequence[Sequence[float]] | None = None) -> dict[str, Any]:
    """The quad exactly over the view ([-1,1]^2); left corners get `left`, right corners `right`.

    Pixel centers sit at x = -0.75, -0.25, 0.25, 0.75, so the weight of the left corners at
    columns 0..3 is 1 - u = 0.875, 0.625, 0.375, 0.125 (the color is affine in x in both triangles).
    """
    return quad(half=1.0, colors=[left, right, right, left], normals=normals)


LEFT_WEIGHTS = (0.875, 0.625, 0.375, 0.125)


def test_clamp_per_vertex_before_interpolation() -> None:
    # color_material diffuse; two white lights of 0.75 each along the normal:
    # left corners: diffuse = 1 * (0.75 + 0.75) = 1.5 -> clamped to 1 at the vertex; right corners: 0.
    # pixel = (1 - u) * 1 (not (1 - u) * 1.5): 0.875 -> 223, 0.625 -> 159, 0.375 -> 96, 0.125 -> 32
    half_white = [0.75, 0.75, 0.75, 1]
    scene = one_quad(
        material={"ambient": [0, 0, 0, 1]},
        mesh=gradient_quad([1, 1, 1, 1], [0, 0, 0, 1]),
        color_material={"face": "front_and_back", "mode": "diffuse"},
        light_model=NO_AMBIENT,
        lights=[{"diffuse": half_white}, {"diffuse": half_white}],
    )
    image = image_of(scene)
    assert [int(v) for v in image[1, :, 0]] == [px(w) for w in LEFT_WEIGHTS] == [223, 159, 96, 32]
    assert np.all(image == image[:1])  # every row alike


def test_clamp_per_channel() -> None:
    # red overflows (1.5 -> 1) without touching green (0.32) or blue (0): clamping is per channel
    scene = one_quad(material={"ambient": [0, 0, 0, 1], "diffuse": [1, 1, 1, 1]}, light_model=NO_AMBIENT,
                     lights=[{"diffuse": [1.5, 0.32, 0, 1]}])
    assert constant(scene) == rgb(1.0, 0.32, 0.0)


def test_negative_values_clamp_at_zero_per_vertex() -> None:
    # a negative light diffuse: 0.04 + 0.8 * -1 < 0 -> 0
    scene = one_quad(lights=[{"diffuse": [-1, 0.5, 1, 1]}])
    # (0.04 - 0.8, 0.04 + 0.4, 0.04 + 0.8) -> (0, 0.44, 0.84)
    assert constant(scene) == rgb(0.0, 0.44, 0.84)


def separate_specular_scene(color_control: str) -> Scene:
    # Left corners face the light (n = (0,0,1)), right corners face away (n = (0,0,-1): all 0).
    # Left corner: primary red = d_cm 1 * d_cl 1.5 = 1.5, green = blue = 0; specular with
    # shininess 0: f * s_cm * s_cl = 0.5 in every channel.
    normals = [[0, 0, 1], [0, 0, -1], [0, 0, -1], [0, 0, 1]]
    return one_quad(
        material={"ambient": [0, 0, 0, 1], "diffuse": [1, 1, 1, 1], "specular": [0.5, 0.5, 0.5, 1]},
        mesh=gradient_quad([1, 1, 1, 1], [1, 1, 1, 1], normals=normals),
        light_model={**NO_AMBIENT, "color_control": color_control},
        lights=[{"diffuse": [1.5, 0, 0, 1], "specular": [1, 1, 1, 1]}],
    )


def test_single_color_adds_specular_before_the_clamp() -> None:
    # single_color: left = clamp((1.5 + 0.5, 0.5, 0.5)) = (1, 0.5, 0.5); interpolated:
    # red (1 - u) * 1, green = blue = (1 - u) * 0.5
    image = image_of(separate_specular_scene("single_color"))
    assert [int(v) for v in image[0, :, 0]] == [px(w) for w in LEFT_WEIGHTS]  # 223, 159, 96, 32
    assert [int(v) for v in image[0, :, 1]] == [px(w * 0.5) for w in LEFT_WEIGHTS]  # 112, 80, 48, 16


def test_separate_specular_is_added_after_interpolation() -> None:
    # separate_specular_color: primary (1.5 -> 1, 0, 0) and secondary (0.5, 0.5, 0.5) are
    # interpolated on their own, then summed and clamped:
    # red = min((1 - u) * (1 + 0.5), 1): 0.875 -> 1.3125 -> 255, 0.625 -> 0.9375 -> 239,
    #       0.375 -> 0.5625 -> 143, 0.125 -> 0.1875 -> 48
    # green = (1 - u) * 0.5, as with single_color
    image = image_of(separate_specular_scene("separate_specular_color"))
    assert [int(v) for v in image[0, :, 0]] == [255, 239, 143, 48]
    assert [int(v) for v in image[0, :, 0]] == [px(min(1.5 * w, 1.0)) for w in LEFT_WEIGHTS]
    assert [int(v) for v in image[0, :, 1]] == [px(w * 0.5) for w in LEFT_WEIGHTS]


def test_light_points_returns_specular_as_secondary() -> None:
    mat = terms(ambient=(0, 0, 0, 1), diffuse=(1, 1, 1, 0.25), specular=(0.5, 0.5, 0.5, 1), shininess=0.0)
    light = eye_light(diffuse=(1.5, 0.0, 0.0, 1.0), specular=(1, 1, 1, 1))
    P, n = pts((0, 0, -5)), pts((0, 0, 1))
    separate = LightModel(ambient=(0, 0, 0, 1), color_control="separate_specular_color")
    primary, secondary = light_points(P, n, mat, [light], separate)
    # primary = clamp(diffuse) with alpha = d_cm alpha (0.25); secondary = clamp(specular)
    np.testing.assert_allclose(primary, [[1.0, 0.0, 0.0, 0.25]])
    np.testing.assert_allclose(secondary, [[0.5, 0.5, 0.5]])
    single = LightModel(ambient=(0, 0, 0, 1), color_control="single_color")
    primary, secondary = light_points(P, n, mat, [light], single)
    np.testing.assert_allclose(primary, [[1.0, 0.5, 0.5, 0.25]])  # (1.5 + 0.5 -> 1, 0.5, 0.5)
    np.testing.assert_allclose(secondary, [[0, 0, 0]])


def test_secondary_is_clamped_on_its_own() -> None:
    mat = terms(ambient=(0, 0, 0, 1), diffuse=(0, 0, 0, 1), specular=(1, 1, 1, 1), shininess=0.0)
    lights = [eye_light(specular=(0.75, 0.75, 0.75, 1)), eye_light(specular=(0.75, 0.75, 0.75, 1))]
    model = LightModel(ambient=(0, 0, 0, 1), color_control="separate_specular_color")
    _, secondary = light_points(pts((0, 0, -5)), pts((0, 0, 1)), mat, lights, model)
    np.testing.assert_allclose(secondary, [[1.0, 1.0, 1.0]])  # 0.75 + 0.75 -> 1


def test_alpha_is_diffuse_alpha_of_the_side() -> None:
    mat = terms(emission=(0, 0, 0, 0.9), ambient=(0, 0, 0, 0.1), diffuse=(0, 0, 0, 0.3))
    primary, _ = light_points(pts((0, 0, -5)), pts((0, 0, 1)), mat, [], LightModel())
    assert primary[0, 3] == pytest.approx(0.3)


# ---------------------------------------------------------------- color material


# Light at 60 deg from the normal: n.L = 0.5, n.h = cos 30, shininess 2: (n.h)^2 = 0.75.
# Light ambient a_cl = 0.5, global a_cs = 0.2, so the ambient weight is 0.2 + 0.5 = 0.7.
# color = e + 0.7 a + 0.5 d + 0.75 s. Material: e = 0, a = 0.2, d = 0.3, s = 0.
# Vertex color c = (0.4, 0.2, 0.1).
CM_MATERIAL = {"ambient": [0.2, 0.2, 0.2, 1], "diffuse": [0.3, 0.3, 0.3, 1], "shininess": 2}
CM_LIGHT = {"position": [0, SIN60, 0.5, 0], "ambient": [0.5, 0.5, 0.5, 1]}
C = (0.4, 0.2, 0.1)
BASE = 0.7 * 0.2 + 0.5 * 0.3  # 0.14 + 0.15 = 0.29, the material's own ambient + diffuse


@pytest.mark.parametrize(
    ("mode", "expected"),
    [
        (None, (BASE, BASE, BASE)),  # 0.29 -> 74
        ("emission", tuple(BASE + c for c in C)),  # e = c: (0.69, 0.49, 0.39)
        ("ambient", tuple(0.7 * c + 0.15 for c in C)),  # a = c: (0.43, 0.29, 0.22)
        ("diffuse", tuple(0.14 + 0.5 * c for c in C)),  # d = c: (0.34, 0.24, 0.19)
        ("specular", tuple(BASE + 0.75 * c for c in C)),  # s = c: (0.59, 0.44, 0.365)
        ("ambient_and_diffuse", tuple(1.2 * c for c in C)),  # a = d = c: 0.7c + 0.5c = (0.48, 0.24, 0.12)
    ],
)
def test_color_material_modes_rendered(mode: str | None, expected: tuple[float, float, float]) -> None:
    scene = one_quad(
        material=CM_MATERIAL,
        color=[*C, 1.0],
        color_material=None if mode is None else {"face": "front_and_back", "mode": mode},
        lights=[CM_LIGHT],
    )
    assert constant(scene) == rgb(*expected)


def test_color_material_default_is_ambient_and_diffuse_front_and_back() -> None:
    scene = one_quad(material=CM_MATERIAL, color=[*C, 1.0], color_material={}, lights=[CM_LIGHT])
    assert constant(scene) == rgb(0.48, 0.24, 0.12)


def test_color_material_uses_inline_vertex_colors() -> None:
    # per-vertex colors (all alike here) take precedence over the object's color
    mesh = quad(colors=[[*C, 1.0]] * 4)
    scene = one_quad(material=CM_MATERIAL, mesh=mesh, color=[1, 1, 1, 1],
                     color_material={"mode": "diffuse"}, lights=[CM_LIGHT])
    assert constant(scene) == rgb(0.34, 0.24, 0.19)


@pytest.mark.parametrize(
    ("face", "front_tracks", "back_tracks"),
    [("front", True, False), ("back", False, True), ("front_and_back", True, True)],
)
def test_color_material_faces_direct(face: str, front_tracks: bool, back_tracks: bool) -> None:
    material = Material(diffuse=(0.3, 0.3, 0.3, 1.0), back={"diffuse": (0.9, 0.9, 0.9, 1.0)})  # type: ignore[arg-type]
    cm = ColorMaterial(face=face, mode="diffuse")  # type: ignore[arg-type]
    colors = np.array([[0.4, 0.2, 0.1, 0.5]])
    front = material_terms(material, "front", cm, colors)
    back = material_terms(material, "back", cm, colors)
    np.testing.assert_allclose(front.diffuse, colors if front_tracks else [[0.3, 0.3, 0.3, 1.0]])
    np.testing.assert_allclose(back.diffuse, colors if back_tracks else [[0.9, 0.9, 0.9, 1.0]])
    # the other properties are untouched
    np.testing.assert_allclose(front.ambient, [[0.2, 0.2, 0.2, 1.0]])
    np.testing.assert_allclose(back.specular, [[0, 0, 0, 1.0]])


@pytest.mark.parametrize("mode", ["emission", "ambient", "diffuse", "specular", "ambient_and_diffuse"])
def test_color_material_modes_direct(mode: str) -> None:
    colors = np.array([[0.4, 0.2, 0.1, 1.0], [0.7, 0.6, 0.5, 1.0]])
    t = material_terms(Material(), "front", ColorMaterial(mode=mode), colors)  # type: ignore[arg-type]
    tracked = {"ambient", "diffuse"} if mode == "ambient_and_diffuse" else {mode}
    defaults: dict[str, list[float]] = {"emission": [0, 0, 0, 1], "ambient": [0.2, 0.2, 0.2, 1],
                                        "diffuse": [0.8, 0.8, 0.8, 1], "specular": [0, 0, 0, 1]}
    for name, default in defaults.items():
        got = getattr(t, name)
        if name in tracked:
            np.testing.assert_allclose(got, colors)
        else:
            np.testing.assert_allclose(np.broadcast_to(got, (2, 4)), np.array([default, default]))


@pytest.mark.parametrize(("face", "expected_back"), [("front", 0.4), ("back", 0.5), ("front_and_back", 0.5)])
def test_color_material_face_rendered_on_back_face(face: str, expected_back: float) -> None:
    # back-facing quad, two-sided, object normal (0,0,-1) -> lit normal (0,0,1), light along +z;
    # back material diffuse 0.4 (ambient 0); color_material diffuse with the color 0.5.
    # face "front" leaves the back side's 0.4; "back"/"front_and_back" replace it with 0.5.
    scene = one_quad(
        material={"ambient": [0, 0, 0, 1], "back": {"diffuse": [0.4, 0.4, 0.4, 1]}},
        mesh=quad(normal=(0, 0, -1), ccw=False),
        color=[0.5, 0.5, 0.5, 1],
        color_material={"face": face, "mode": "diffuse"},
        light_model={**NO_AMBIENT, "two_side": True},
        lights=[{}],
    )
    assert constant(scene) == grey(expected_back)


# ---------------------------------------------------------------- lighting off


def test_lighting_off_uses_vertex_color() -> None:
    scene = one_quad(material={"emission": [1, 1, 1, 1]}, color=[0.2, 0.4, 0.6, 1], lighting=False,
                     lights=[{}])
    assert constant(scene) == rgb(0.2, 0.4, 0.6)


def test_lighting_off_interpolates_inline_colors() -> None:
    # left corners red, right corners blue: red = (1 - u), blue = u at the pixel centers
    scene = one_quad(mesh=gradient_quad([1, 0, 0, 1], [0, 0, 1, 1]), lighting=False)
    image = image_of(scene)
    assert [int(v) for v in image[2, :, 0]] == [px(w) for w in LEFT_WEIGHTS]
    assert [int(v) for v in image[2, :, 2]] == [px(1 - w) for w in LEFT_WEIGHTS]
    assert np.all(image[..., 1] == 0)


def test_lighting_off_clamps_vertex_colors() -> None:
    scene = one_quad(color=[2, -1, 0.5, 1], lighting=False)
    assert constant(scene) == rgb(1.0, 0.0, 0.5)


# ---------------------------------------------------------------- normalize / rescale_normal


@pytest.mark.parametrize(
    ("factor", "flags", "expected"),
    [
        # glScale(2): normals go through the inverse transpose, diag(1/2): |n| = 0.5
        (2.0, {}, 0.04 + 0.8 * 0.5),  # neither: diffuse halves: 0.44
        (2.0, {"rescale_normal": True}, 0.84),  # f = 1/sqrt(0.5^2) = 2 -> unit
        (2.0, {"normalize": True}, 0.84),
        # glScale(0.5): |n| = 2, the diffuse doubles and clamps
        (0.5, {}, 0.04 + 0.8 * 2.0),  # 1.64 -> 1
        (0.5, {"rescale_normal": True}, 0.84),
        (0.5, {"normalize": True}, 0.84),
        (0.5, {"normalize": True, "rescale_normal": True}, 0.84),
    ],
)
def test_normalize_and_rescale_on_uniform_scale(factor: float, flags: dict[str, Any], expected: float) -> None:
    scene = one_quad(transform=[{"scale": [factor, factor, factor]}], lights=[{}], **flags)
    assert constant(scene) == grey(expected)


@pytest.mark.parametrize(
    ("flags", "expected"),
    [
        # object normal (0.6, 0, 0.8), glScale(2, 1, 1): inverse transpose diag(0.5, 1, 1)
        # -> n = (0.3, 0, 0.8), |n| = sqrt(0.73) = 0.8544, n.L = 0.8 (L = +z)
        ({}, 0.04 + 0.8 * 0.8),  # 0.68
        # rescale: f = 1/sqrt(m31^2 + m32^2 + m33^2) of the inverse = 1/sqrt(0+0+1) = 1: no help
        ({"rescale_normal": True}, 0.04 + 0.8 * 0.8),
        # normalize: n.L = 0.8 / sqrt(0.73) = 0.93633: 0.04 + 0.74906 = 0.78906
        ({"normalize": True}, 0.04 + 0.8 * 0.8 / math.sqrt(0.73)),
    ],
)
def test_normalize_fixes_non_uniform_scale_and_rescale_does_not(flags: dict[str, Any], expected: float) -> None:
    scene = one_quad(mesh=quad(normal=(0.6, 0.0, 0.8)), transform=[{"scale": [2, 1, 1]}], lights=[{}], **flags)
    assert constant(scene) == grey(expected)


def test_rescale_factor_uses_the_third_row_of_the_inverse() -> None:
    # MV = S(1,1,2) R_x(90): R_x(90) = [[1,0,0],[0,0,-1],[0,1,0]], so MV = [[1,0,0],[0,0,-1],[0,2,0]]
    # and MV^-1 = R^T S^-1 = [[1,0,0],[0,0,0.5],[0,-1,0]].
    # f = 1 / sqrt(m31^2 + m32^2 + m33^2) over row 3 of the inverse = 1 / sqrt(0 + 1 + 0) = 1
    # (column 3 would give 1 / 0.5 = 2)
    mv = np.diag([1.0, 1.0, 2.0, 1.0]) @ rotate(90, 1, 0, 0)
    assert rescale_factor(mv) == pytest.approx(1.0)
    assert rescale_factor(np.diag([3.0, 3.0, 3.0, 1.0])) == pytest.approx(3.0)
    assert rescale_factor(translate(4, 5, 6) @ np.diag([0.5, 0.5, 0.5, 1.0])) == pytest.approx(0.5)


@pytest.mark.parametrize(
    ("flags", "expected"),
    [
        # the plane (normal +y) rotated to face the camera, then z scaled by 2:
        # n = inverse-transpose(MV) (0,1,0) = (0, 0, 0.5) -> 0.04 + 0.8 * 0.5 = 0.44
        ({}, 0.44),
        ({"rescale_normal": True}, 0.44),  # f = 1 (see above): no help for this non-uniform scale
        ({"normalize": True}, 0.84),
    ],
)
def test_rescale_on_rotated_non_uniform_scale(flags: dict[str, Any], expected: float) -> None:
    scene = one_quad(mesh={"primitive": "plane", "width": 4, "depth": 4},
                     transform=[{"scale": [1, 1, 2]}, {"rotate": [90, 1, 0, 0]}], lights=[{}], **flags)
    assert constant(scene) == grey(expected)


def test_eye_normals_direct() -> None:
    mv = np.diag([2.0, 2.0, 2.0, 1.0])
    n = np.array([[0.0, 0.0, 1.0], [0.6, 0.8, 0.0]])
    base = parse_scene({"format": "lightlab-scene/1"})
    np.testing.assert_allclose(eye_normals(n, mv, base), 0.5 * n)
    rescaled = base.model_copy(update={"rescale_normal": True})
    np.testing.assert_allclose(eye_normals(n, mv, rescaled), n)
    normalized = base.model_copy(update={"normalize": True})
    np.testing.assert_allclose(eye_normals(n, mv, normalized), n)
    # a rotation leaves the length alone and turns the normal: R_y(90) (0,0,1) = (1,0,0)
    rot = np.eye(4)
    rot[:3, :3] = [[0, 0, 1], [0, 1, 0], [-1, 0, 0]]
    np.testing.assert_allclose(eye_normals(n[:1], rot, base), [[1.0, 0.0, 0.0]], atol=1e-15)


# ---------------------------------------------------------------- light frames


def test_place_lights_by_hand() -> None:
    # Camera at (5,0,0) looking at the origin, up y: s = f x up = (-1,0,0)x(0,1,0) = (0,0,-1),
    # u = s x f = (0,1,0), rows of the view: s, u, -f = (1,0,0); then translate by -eye.
    # So world (x, y, z) -> eye (-z, y, x - 5); a direction (x, y, z) -> (-z, y, x).
    scene = parse_scene({
        "format": "lightlab-scene/1",
        "camera": {"eye": [5, 0, 0]},
        "lights": [
            # world: (0,0,2) -> (-2, 0, -5); spot (0,0,-1) -> (1, 0, 0)
            {"position": [0, 0, 2, 1], "frame": "world"},
            # eye: unchanged
            {"position": [0, 0, 2, 1], "frame": "eye"},
            # disabled: not placed
            {"enabled": False},
            # model: T(0,1,0) R_y(90): (0,0,2) -> R: (2,0,0) -> T: (2,1,0) -> view: (0, 1, -3)
            # spot (0,0,-1) -> R: (-1,0,0) -> view: (0, 0, -1)
            {"position": [0, 0, 2, 1], "frame": "model",
             "transform": [{"translate": [0, 1, 0]}, {"rotate": [90, 0, 1, 0]}]},
            # a directional light in the world frame: (0,0,1,0) -> (-1, 0, 0, 0)
            {"position": [0, 0, 1, 0]},
        ],
    })
    placed = place_lights(scene, view_matrix(scene))
    assert len(placed) == 4
    np.testing.assert_allclose(placed[0].position, [-2, 0, -5, 1], atol=1e-12)
    np.testing.assert_allclose(placed[0].spot_direction, [1, 0, 0], atol=1e-12)
    np.testing.assert_allclose(placed[1].position, [0, 0, 2, 1], atol=1e-12)
    np.testing.assert_allclose(placed[1].spot_direction, [0, 0, -1], atol=1e-12)
    np.testing.assert_allclose(placed[2].position, [0, 1, -3, 1], atol=1e-12)
    np.testing.assert_allclose(placed[2].spot_direction, [0, 0, -1], atol=1e-12)
    np.testing.assert_allclose(placed[3].position, [-1, 0, 0, 0], atol=1e-12)
    # GL_LIGHT0 is white, the others black (their index in `lights`, not among enabled ones)
    np.testing.assert_array_equal(placed[0].diffuse, [1, 1, 1, 1])
    np.testing.assert_array_equal(placed[1].diffuse, [0, 0, 0, 1])
    np.testing.assert_array_equal(placed[3].specular, [0, 0, 0, 1])


def test_place_lights_normalizes_spot_direction() -> None:
    scene = parse_scene({"format": "lightlab-scene/1", "lights": [{"spot_direction": [0, 0, -7]}]})
    placed = place_lights(scene, view_matrix(scene))
    np.testing.assert_allclose(placed[0].spot_direction, [0, 0, -1])


def side_camera_scene(light: dict[str, Any]) -> Scene:
    # Camera at (5,0,0) looking at the origin; a quad in the plane x = 0 facing +x (toward the
    # camera), normal (1,0,0) in the world = (0,0,1) in eye space.
    mesh = {
        "positions": [[0, -2, 2], [0, -2, -2], [0, 2, -2], [0, 2, 2]],
        "normals": [[1, 0, 0]] * 4,
        "indices": [[0, 1, 2], [0, 2, 3]],
    }
    return make_scene([{"mesh": mesh}], camera={"projection": "ortho", "left": -1, "right": 1, "bottom": -1,
                                                 "top": 1, "eye": [5, 0, 0]},
                      lights=[light])


@pytest.mark.parametrize(
    ("light", "expected"),
    [
        # world (0,0,1,0) -> eye (-1,0,0): n.L = 0 -> ambient 0.04 only
        ({"position": [0, 0, 1, 0], "frame": "world"}, 0.04),
        # eye (0,0,1,0): along the eye normal: 0.04 + 0.8
        ({"position": [0, 0, 1, 0], "frame": "eye"}, 0.84),
        # model: R_y(90) (0,0,1) = (1,0,0) in the world -> eye (0,0,1): 0.84
        ({"position": [0, 0, 1, 0], "frame": "model", "transform": [{"rotate": [90, 0, 1, 0]}]}, 0.84),
        # model: R_y(30) (0,0,1) = (0.5, 0, cos30) -> eye (-cos30, 0, 0.5): n.L = 0.5 -> 0.44
        ({"position": [0, 0, 1, 0], "frame": "model", "transform": [{"rotate": [30, 0, 1, 0]}]}, 0.44),
        # model: R_y(-90) (0,0,1) = (-1,0,0): behind the quad -> 0.04
        ({"position": [0, 0, 1, 0], "frame": "model", "transform": [{"rotate": [-90, 0, 1, 0]}]}, 0.04),
    ],
)
def test_light_frames_rendered(light: dict[str, Any], expected: float) -> None:
    assert constant(side_camera_scene(light)) == grey(expected)


def test_model_frame_light_moves_around_a_stationary_object() -> None:
    # default camera; the quad faces +z. A model-frame light at (0,0,1,0) rotated about y by
    # a: L = (sin a, 0, cos a), n.L = cos a. 0 -> 0.84, 60 -> 0.44, 90 -> 0.04, 180 -> 0.04
    for angle, expected in ((0, 0.84), (60, 0.44), (90, 0.04), (180, 0.04)):
        scene = one_quad(lights=[{"frame": "model", "transform": [{"rotate": [angle, 0, 1, 0]}]}])
        assert constant(scene) == grey(expected), angle


def test_eye_frame_light_follows_the_camera() -> None:
    # an eye-frame headlight lights whatever faces the camera, wherever the camera is
    assert constant(side_camera_scene({"frame": "eye"})) == grey(0.84)
    assert constant(one_quad(lights=[{"frame": "eye"}])) == grey(0.84)


# ---------------------------------------------------------------- per-vertex vs per-fragment


def highlight_scene(per_fragment: bool, shade_model: str = "smooth") -> Scene:
    # A coarse sphere (8 slices, 4 stacks: vertices every 45 deg) and a very tight highlight
    # (shininess 128) aimed between vertices: at the normal with phi = 67.5, theta = 22.5.
    phi, theta = math.radians(67.5), math.radians(22.5)
    target = np.array([math.sin(phi) * math.sin(theta), math.cos(phi), math.sin(phi) * math.cos(theta)])
    L = 2 * target[2] * target - np.array([0.0, 0.0, 1.0])  # reflect the view direction: h = target
    return parse_scene({
        "format": "lightlab-scene/1",
        "viewport": {"width": 32, "height": 32},
        "camera": {"projection": "ortho", "left": -1.1, "right": 1.1, "bottom": -1.1, "top": 1.1},
        "shade_model": shade_model,
        "per_fragment_lighting": per_fragment,
        "light_model": NO_AMBIENT,
        "lights": [{"position": [*map(float, L), 0.0], "diffuse": [0, 0, 0, 1]}],
        "objects": [{"mesh": {"primitive": "sphere", "slices": 8, "stacks": 4},
                     "material": {**SPECULAR_ONLY, "shininess": 128}}],
    })


def test_per_fragment_lighting_shows_a_highlight_between_vertices() -> None:
    gouraud = image_of(highlight_scene(per_fragment=False))
    phong = image_of(highlight_scene(per_fragment=True))
    # per vertex: the nearest vertex normal is ~30 deg off h, cos^128 ~ 1e-8: no highlight at all
    assert int(gouraud.max()) <= 5
    # per pixel: some pixel's interpolated normal comes close to h
    assert int(phong.max()) >= 200
    # and the highlight lies in the upper right quadrant (theta > 0: +x; phi < 90: +y)
    y, x = np.unravel_index(int(np.argmax(phong[..., 0])), phong.shape[:2])
    assert y < 16 and x >= 16


def test_per_fragment_lighting_changes_nothing_with_flat_shading() -> None:
    a = image_of(highlight_scene(per_fragment=False, shade_model="flat"))
    b = image_of(highlight_scene(per_fragment=True, shade_model="flat"))
    np.testing.assert_array_equal(a, b)


def test_per_fragment_equals_per_vertex_on_a_uniformly_lit_quad() -> None:
    # where the equation is the same at every point (directional light, infinite viewer, flat
    # normal), Phong and Gouraud agree exactly: 0.04 + 0.8 * 0.5 + (cos 30)^2 * 0.5 = 0.815
    material = {"specular": [0.5, 0.5, 0.5, 1], "shininess": 2}
    light = [{"position": [0, SIN60, 0.5, 0]}]
    for per_fragment in (False, True):
        scene = one_quad(material=material, lights=light, per_fragment_lighting=per_fragment)
        assert constant(scene) == grey(0.04 + 0.4 + 0.75 * 0.5)


def test_per_fragment_two_sided_back_face() -> None:
    scene = one_quad(material=TWO_SIDED_MATERIAL, mesh=quad(normal=(0, 0, -1), ccw=False),
                     light_model={**NO_AMBIENT, "two_side": True}, lights=[{}], per_fragment_lighting=True)
    assert constant(scene) == rgb(0.8, 0.0, 0.0)


def test_per_fragment_one_sided_back_face() -> None:
    # without two_side a back face is lit per pixel with the front material and the front normal
    # (0,0,-1): n.L = -1 -> the front emission only, (0, 0, 0.4)
    scene = one_quad(material=TWO_SIDED_MATERIAL, mesh=quad(normal=(0, 0, -1), ccw=False),
                     light_model=NO_AMBIENT, lights=[{}], per_fragment_lighting=True)
    assert constant(scene) == rgb(0.0, 0.0, 0.4)
