"""Scene validation: every kind of bad input names the JSON path of the first bad value with a
useful message, and the defaults are the scene format's (docs/scene-format.md)."""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

import pytest

from lightlab.scene import SceneError, load_scene, parse_scene
from lightlab.scene.model import OrthoCamera, PerspectiveCamera, Rotate, Scale, Translate

FORMAT = "lightlab-scene/1"
TRI = {"positions": [[0, 0, 0], [1, 0, 0], [0, 1, 0]], "normals": [[0, 0, 1]] * 3, "indices": [[0, 1, 2]]}


def doc(**fields: Any) -> dict[str, Any]:
    return {"format": FORMAT, **fields}


def with_object(**fields: Any) -> dict[str, Any]:
    return doc(objects=[{"mesh": {"primitive": "cube"}, **fields}])


def with_mesh(mesh: dict[str, Any]) -> dict[str, Any]:
    return doc(objects=[{"mesh": mesh}])


def with_light(index: int = 0, **fields: Any) -> dict[str, Any]:
    return doc(lights=[{} for _ in range(index)] + [fields])


def error_of(data: str | bytes | dict[str, Any]) -> SceneError:
    with pytest.raises(SceneError) as info:
        parse_scene(data)
    return info.value


CASES: list[tuple[str, dict[str, Any], str, str]] = [
    # (id, document, path, message fragment)
    # ---- viewport
    ("viewport-0", doc(viewport={"width": 0, "height": 4}), "viewport.width", "must be in [1, 2048] (got 0)"),
    ("viewport-2049", doc(viewport={"width": 4, "height": 2049}), "viewport.height", "must be in [1, 2048]"),
    ("viewport-negative", doc(viewport={"width": -3}), "viewport.width", "must be in [1, 2048]"),
    # ---- lights
    ("spot-cutoff-91", with_light(spot_cutoff=91), "lights[0].spot_cutoff", "must be in [0, 90] or exactly 180"),
    ("spot-cutoff-180.5", with_light(2, spot_cutoff=180.5), "lights[2].spot_cutoff",
     "must be in [0, 90] or exactly 180 (got 180.5)"),
    ("spot-cutoff--1", with_light(spot_cutoff=-1), "lights[0].spot_cutoff", "must be in [0, 90] or exactly 180"),
    ("spot-cutoff-179", with_light(spot_cutoff=179.9), "lights[0].spot_cutoff", "must be in [0, 90] or exactly 180"),
    ("spot-exponent-129", with_light(spot_exponent=129), "lights[0].spot_exponent", "must be in [0, 128] (got 129)"),
    ("spot-exponent--1", with_light(spot_exponent=-1), "lights[0].spot_exponent", "must be in [0, 128]"),
    ("attenuation-negative-c", with_light(constant_attenuation=-1), "lights[0].constant_attenuation", "must be >= 0"),
    ("attenuation-negative-l", with_light(linear_attenuation=-0.5), "lights[0].linear_attenuation",
     "must be >= 0 (got -0.5)"),
    ("attenuation-negative-q", with_light(quadratic_attenuation=-2), "lights[0].quadratic_attenuation",
     "must be >= 0"),
    ("attenuation-all-0", with_light(constant_attenuation=0), "lights[0].quadratic_attenuation",
     "may not all be 0"),
    ("attenuation-all-0-explicit", with_light(1, constant_attenuation=0, linear_attenuation=0,
                                              quadratic_attenuation=0),
     "lights[1].quadratic_attenuation", "the three attenuation coefficients may not all be 0"),
    ("spot-direction-0", with_light(spot_direction=[0, 0, 0]), "lights[0].spot_direction", "must not be all 0"),
    ("light-transform-world", with_light(transform=[{"translate": [1, 0, 0]}]), "lights[0].transform",
     'only allowed with frame "model"'),
    ("light-transform-eye", with_light(frame="eye", transform=[{"rotate": [90, 0, 1, 0]}]), "lights[0].transform",
     'frame is "eye"'),
    ("light-frame-bad", with_light(frame="object"), "lights[0].frame", "must be"),
    ("light-position-3", with_light(position=[0, 0, 1]), "lights[0].position", "too short"),
    ("nine-lights", doc(lights=[{}] * 9), "lights", "at most 8"),
    # ---- material
    ("shininess--1", with_object(material={"shininess": -1}), "objects[0].material.shininess",
     "must be in [0, 128] (got -1)"),
    ("shininess-129", with_object(material={"shininess": 129}), "objects[0].material.shininess",
     "must be in [0, 128]"),
    ("back-shininess-129", with_object(material={"back": {"shininess": 129}}), "objects[0].material.back.shininess",
     "must be in [0, 128]"),
    ("back-shininess--1", with_object(material={"back": {"shininess": -1}}), "objects[0].material.back.shininess",
     "must be in [0, 128]"),
    ("back-unknown", with_object(material={"back": {"glossy": 1}}), "objects[0].material.back.glossy",
     "unknown field"),
    # ---- meshes
    ("sphere-slices-2", with_mesh({"primitive": "sphere", "slices": 2}), "objects[0].mesh.slices",
     "must be in [3, 512] (got 2)"),
    ("sphere-slices-513", with_mesh({"primitive": "sphere", "slices": 513}), "objects[0].mesh.slices",
     "must be in [3, 512]"),
    ("sphere-stacks-1", with_mesh({"primitive": "sphere", "stacks": 1}), "objects[0].mesh.stacks",
     "must be in [2, 512] (got 1)"),
    ("sphere-stacks-513", with_mesh({"primitive": "sphere", "stacks": 513}), "objects[0].mesh.stacks",
     "must be in [2, 512]"),
    ("plane-nx-0", with_mesh({"primitive": "plane", "nx": 0}), "objects[0].mesh.nx", "must be in [1, 1024] (got 0)"),
    ("plane-nz-1025", with_mesh({"primitive": "plane", "nz": 1025}), "objects[0].mesh.nz", "must be in [1, 1024]"),
    ("torus-sides-2", with_mesh({"primitive": "torus", "sides": 2}), "objects[0].mesh.sides",
     "must be in [3, 512] (got 2)"),
    ("torus-rings-513", with_mesh({"primitive": "torus", "rings": 513}), "objects[0].mesh.rings",
     "must be in [3, 512]"),
    ("sphere-radius-0", with_mesh({"primitive": "sphere", "radius": 0}), "objects[0].mesh.radius",
     "must be > 0 (got 0)"),
    ("sphere-radius-negative", with_mesh({"primitive": "sphere", "radius": -1}), "objects[0].mesh.radius",
     "must be > 0"),
    ("cube-size-0", with_mesh({"primitive": "cube", "size": 0}), "objects[0].mesh.size", "must be > 0"),
    ("cube-size-negative", with_mesh({"primitive": "cube", "size": -2.5}), "objects[0].mesh.size",
     "must be > 0 (got -2.5)"),
    ("plane-width-0", with_mesh({"primitive": "plane", "width": 0}), "objects[0].mesh.width", "must be > 0"),
    ("plane-depth-negative", with_mesh({"primitive": "plane", "depth": -1}), "objects[0].mesh.depth", "must be > 0"),
    ("torus-major-0", with_mesh({"primitive": "torus", "major_radius": 0}), "objects[0].mesh.major_radius",
     "must be > 0"),
    ("torus-minor-negative", with_mesh({"primitive": "torus", "minor_radius": -0.1}), "objects[0].mesh.minor_radius",
     "must be > 0"),
    ("sphere-slices-float", with_mesh({"primitive": "sphere", "slices": 8.0}), "objects[0].mesh.slices",
     "must be an integer"),
    ("unknown-primitive", with_mesh({"primitive": "cone"}), "objects[0].mesh", '"sphere" | "cube"'),
    ("mesh-kind-missing", with_mesh({"radius": 1}), "objects[0].mesh", "must be"),
    ("mesh-missing", doc(objects=[{}]), "objects[0].mesh", "is required"),
    ("asset-empty", with_mesh({"asset": ""}), "objects[0].mesh.asset", "at least 1"),
    # ---- inline meshes
    ("index-out-of-range", with_mesh({**TRI, "indices": [[0, 1, 2], [0, 1, 3]]}), "objects[0].mesh.indices[1][2]",
     "must be in [0, 2] (got 3)"),
    ("index-negative", with_mesh({**TRI, "indices": [[-1, 1, 2]]}), "objects[0].mesh.indices[0][0]",
     "must be in [0, 2] (got -1)"),
    ("index-float", with_mesh({**TRI, "indices": [[0, 1, 2.0]]}), "objects[0].mesh.indices[0][2]",
     "must be an integer"),
    ("index-two-items", with_mesh({**TRI, "indices": [[0, 1]]}), "objects[0].mesh.indices[0]", "too short"),
    ("normals-count", with_mesh({**TRI, "normals": [[0, 0, 1]] * 2}), "objects[0].mesh.normals",
     "one normal per position (3), got 2"),
    ("normals-missing", with_mesh({"positions": TRI["positions"], "indices": TRI["indices"]}),
     "objects[0].mesh.normals", "is required"),
    ("colors-count", with_mesh({**TRI, "colors": [[1, 1, 1, 1]] * 4}), "objects[0].mesh.colors",
     "one color per position (3), got 4"),
    ("colors-rgb", with_mesh({**TRI, "colors": [[1, 1, 1]] * 3}), "objects[0].mesh.colors[0]", "too short"),
    ("positions-empty", with_mesh({"positions": [], "normals": [], "indices": []}), "objects[0].mesh.positions",
     "at least 1"),
    # ---- transforms
    ("rotate-axis-0", with_object(transform=[{"rotate": [30, 0, 0, 0]}]), "objects[0].transform[0].rotate",
     "must not be all 0"),
    ("transform-op-unknown", with_object(transform=[{"translate": [0, 0, 0]}, {"shear": [1, 0, 0]}]),
     "objects[0].transform[1]", '"translate"'),
    ("translate-2", with_object(transform=[{"translate": [1, 2]}]), "objects[0].transform[0].translate", "too short"),
    ("light-rotate-axis-0", with_light(frame="model", transform=[{"rotate": [30, 0, 0, 0]}]),
     "lights[0].transform[0].rotate", "must not be all 0"),
    # ---- camera
    ("fovy-0", doc(camera={"fovy": 0}), "camera.fovy", "must be in (0, 180) (got 0)"),
    ("fovy-180", doc(camera={"fovy": 180}), "camera.fovy", "must be in (0, 180)"),
    ("near-0", doc(camera={"near": 0}), "camera.near", "must be > 0"),
    ("near-negative", doc(camera={"near": -1}), "camera.near", "must be > 0"),
    ("far-equal-near", doc(camera={"near": 5, "far": 5}), "camera.far", "must be greater than near (5)"),
    ("far-below-near", doc(camera={"near": 5, "far": 1}), "camera.far", "must be greater than near"),
    ("ortho-left-right", doc(camera={"projection": "ortho", "left": 1, "right": 1}), "camera.right",
     "must differ from left"),
    ("ortho-bottom-top", doc(camera={"projection": "ortho", "bottom": 0, "top": 0}), "camera.top",
     "must differ from bottom"),
    ("ortho-near-far", doc(camera={"projection": "ortho", "near": 3, "far": 3}), "camera.far",
     "must differ from near"),
    ("ortho-fovy", doc(camera={"projection": "ortho", "fovy": 45}), "camera.fovy", "unknown field"),
    ("eye-center", doc(camera={"eye": [1, 2, 3], "center": [1, 2, 3]}), "camera.center", "must differ from eye"),
    ("up-parallel", doc(camera={"up": [0, 0, 2]}), "camera.up", "parallel to the view direction"),
    ("up-antiparallel", doc(camera={"eye": [0, 5, 0], "up": [0, 1, 0]}), "camera.up", "parallel"),
    ("up-zero", doc(camera={"up": [0, 0, 0]}), "camera.up", "must not be 0"),
    ("projection-bad", doc(camera={"projection": "fisheye"}), "camera", '"perspective" or "ortho"'),
    # ---- top level strings and enums
    ("title-201", doc(title="x" * 201), "title", "at most 200 characters"),
    ("description-4001", doc(description="x" * 4001), "description", "at most 4000 characters"),
    ("name-201", with_object(name="n" * 201), "objects[0].name", "at most 200 characters"),
    ("shade-model-bad", doc(shade_model="phong"), "shade_model", "must be"),
    ("cull-face-bad", doc(cull_face="both"), "cull_face", "must be"),
    ("color-control-bad", doc(light_model={"color_control": "separate"}), "light_model.color_control", "must be"),
    ("color-material-mode", doc(color_material={"mode": "shininess"}), "color_material.mode", "must be"),
    ("color-material-face", doc(color_material={"face": "both"}), "color_material.face", "must be"),
    # ---- unknown fields
    ("unknown-top", doc(colour=[1, 1, 1, 1]), "colour", "unknown field"),
    ("unknown-light", with_light(1, cutoff=30), "lights[1].cutoff", "unknown field"),
    ("unknown-mesh", with_mesh({"primitive": "cube", "radius": 1}), "objects[0].mesh.radius", "unknown field"),
    ("unknown-inline-mesh", with_mesh({**TRI, "uvs": []}), "objects[0].mesh.uvs", "unknown field"),
    ("unknown-transform-op", with_object(transform=[{"scale": [1, 1, 1], "pivot": [0, 0, 0]}]),
     "objects[0].transform[0].pivot", "unknown field"),
    ("unknown-camera", doc(camera={"zoom": 2}), "camera.zoom", "unknown field"),
    ("unknown-material", with_object(material={"gloss": 2}), "objects[0].material.gloss", "unknown field"),
    ("unknown-viewport", doc(viewport={"width": 4, "height": 4, "dpi": 2}), "viewport.dpi", "unknown field"),
    ("unknown-light-model", doc(light_model={"ambient": [0, 0, 0, 1], "twoside": True}), "light_model.twoside",
     "unknown field"),
    # ---- wrong types
    ("string-for-number", with_light(spot_exponent="2"), "lights[0].spot_exponent", "must be a number"),
    ("string-in-rgba", doc(clear_color=[1, "0", 0, 1]), "clear_color[1]", "must be a number"),
    ("bool-for-number", with_light(spot_exponent=True), "lights[0].spot_exponent", "must be a number"),
    ("float-viewport", doc(viewport={"width": 2.0, "height": 4}), "viewport.width", "must be an integer"),
    ("fractional-viewport", doc(viewport={"width": 2.5, "height": 4}), "viewport.width", "must be an integer"),
    ("string-viewport", doc(viewport={"width": "4", "height": 4}), "viewport.width", "must be an integer"),
    ("int-for-bool", doc(lighting=1), "lighting", "must be true or false"),
    ("string-for-bool", doc(depth_test="true"), "depth_test", "must be true or false"),
    ("int-for-bool-light", with_light(enabled=0), "lights[0].enabled", "must be true or false"),
    ("object-for-array", doc(clear_color={"r": 1, "g": 0, "b": 0, "a": 1}), "clear_color", "must be an array"),
    ("object-for-lights", doc(lights={"0": {}}), "lights", "must be an array"),
    ("array-for-object", doc(camera=[0, 0, 5]), "camera", "must be"),
    ("array-for-viewport", doc(viewport=[4, 4]), "viewport", "must be an object"),
    ("rgba-3", doc(clear_color=[1, 1, 1]), "clear_color", "too short"),
    ("rgba-5", doc(clear_color=[1, 1, 1, 1, 1]), "clear_color", "at most 4 items"),
    ("rgba-3-light", with_light(diffuse=[1, 1, 1]), "lights[0].diffuse", "too short"),
    ("rgba-3-material", with_object(material={"ambient": [0.2, 0.2, 0.2]}), "objects[0].material.ambient",
     "too short"),
    ("null-for-number", with_light(spot_exponent=None), "lights[0].spot_exponent", "must be a number"),
    ("number-for-string", doc(title=5), "title", "must be a string"),
    ("number-for-asset", with_mesh({"asset": 5}), "objects[0].mesh.asset", "must be a string"),
    ("object-for-transform", with_object(transform={"translate": [0, 0, 0]}), "objects[0].transform",
     "must be an array"),
    # ---- NaN / Infinity given as Python floats
    ("nan-float", doc(clear_color=[math.nan, 0, 0, 1]), "clear_color[0]", "finite"),
    ("inf-float", with_light(position=[0, 0, math.inf, 1]), "lights[0].position[2]", "finite"),
    ("minus-inf-float", with_object(transform=[{"scale": [1, -math.inf, 1]}]), "objects[0].transform[0].scale[1]",
     "finite"),
    ("nan-in-range-field", with_light(spot_cutoff=math.nan), "lights[0].spot_cutoff", "finite"),
    ("nan-camera", doc(camera={"fovy": math.nan}), "camera.fovy", "finite"),
    ("nan-mesh-position", with_mesh({**TRI, "positions": [[0, 0, 0], [1, math.nan, 0], [0, 1, 0]]}),
     "objects[0].mesh.positions[1][1]", "finite"),
]


@pytest.mark.parametrize(("data", "path", "fragment"), [c[1:] for c in CASES], ids=[c[0] for c in CASES])
def test_bad_scene_names_path_and_reason(data: dict[str, Any], path: str, fragment: str) -> None:
    err = error_of(data)
    assert err.path == path, err
    assert fragment in err.message, err
    assert str(err) == f"{path}: {err.message}"
    assert "\n" not in str(err)


@pytest.mark.parametrize(("data", "path", "fragment"), [c[1:] for c in CASES], ids=[c[0] for c in CASES])
def test_bad_scene_same_error_from_json_text(data: dict[str, Any], path: str, fragment: str) -> None:
    text = json.dumps(data)  # NaN/Infinity become the JS-style literals
    err = error_of(text)
    assert err.path == path and fragment in err.message
    assert (err.path, err.message) == (error_of(text.encode()).path, error_of(text.encode()).message)


@pytest.mark.parametrize(
    ("text", "path"),
    [
        ('{"format": "lightlab-scene/1", "clear_color": [NaN, 0, 0, 1]}', "clear_color[0]"),
        ('{"format": "lightlab-scene/1", "clear_color": [0, Infinity, 0, 1]}', "clear_color[1]"),
        ('{"format": "lightlab-scene/1", "clear_color": [0, 0, -Infinity, 1]}', "clear_color[2]"),
        ('{"format": "lightlab-scene/1", "lights": [{"spot_exponent": NaN}]}', "lights[0].spot_exponent"),
        ('{"format": "lightlab-scene/1", "viewport": {"width": NaN}}', "viewport.width"),
        ('{"format": "lightlab-scene/1", "camera": {"far": Infinity}}', "camera.far"),
    ],
)
def test_nan_and_infinity_literals(text: str, path: str) -> None:
    err = error_of(text)
    assert err.path == path
    assert "finite" in err.message or "integer" in err.message


def test_nan_message_is_explicit() -> None:
    err = error_of('{"format": "lightlab-scene/1", "clear_color": [NaN, 0, 0, 1]}')
    assert err.message == "must be a finite number (NaN and Infinity are not allowed)"


def test_first_error_is_reported() -> None:
    # two bad values: the first in document order is named
    err = error_of(doc(viewport={"width": 0, "height": 0}, lights=[{"spot_cutoff": 100}]))
    assert err.path == "viewport.width"


def test_unknown_field_lists_allowed_fields() -> None:
    err = error_of(with_light(colour=[1, 1, 1, 1]))
    assert "allowed:" in err.message and "spot_cutoff" in err.message and "diffuse" in err.message
    err = error_of(with_mesh({"primitive": "sphere", "size": 1}))
    assert "slices" in err.message and "radius" in err.message


# ---------------------------------------------------------------- the document itself


def test_format_missing() -> None:
    err = error_of({"title": "x"})
    assert err.path == "format" and "required" in err.message and FORMAT in err.message


@pytest.mark.parametrize("value", ["lightlab-scene/2", "", 1, None, ["lightlab-scene/1"]])
def test_format_wrong(value: Any) -> None:
    err = error_of({"format": value})
    assert err.path == "format" and FORMAT in err.message


def test_format_wrong_names_the_value() -> None:
    assert '"lightlab-scene/2"' in error_of({"format": "lightlab-scene/2"}).message


@pytest.mark.parametrize("text", ["not json", "{", '{"format": "lightlab-scene/1",}', "", "   "])
def test_not_json(text: str) -> None:
    err = error_of(text)
    assert err.path == "" and "not valid JSON" in err.message and "line 1" in err.message
    assert str(err) == err.message


@pytest.mark.parametrize("text", ["[]", "[1, 2]", '"scene"', "42", "null", "true"])
def test_json_that_is_not_an_object(text: str) -> None:
    err = error_of(text)
    assert err.path == "" and "JSON object" in err.message


def test_json_with_a_trailing_document() -> None:
    err = error_of('{"format": "lightlab-scene/1"} {}')
    assert err.path == "" and "not valid JSON" in err.message


def test_valid_json_in_bytes_and_text() -> None:
    assert parse_scene(b'{"format": "lightlab-scene/1"}').format == FORMAT
    assert parse_scene('{"format": "lightlab-scene/1"}').format == FORMAT
    assert parse_scene(" \n" + json.dumps({"format": FORMAT, "title": "caf\u00e9"}) + "\n").title == "caf\u00e9"


def test_bytes_that_are_not_utf8_are_a_scene_error() -> None:
    err = error_of(b"\x89PNG\r\n\x1a\n\x00\x00\x00\rIHDR\xff\xfe")
    assert err.path == ""


def test_load_scene_missing_file(tmp_path: Path) -> None:
    with pytest.raises(SceneError) as info:
        load_scene(tmp_path / "nope.json")
    assert info.value.path == "" and "cannot read" in info.value.message


def test_load_scene_directory(tmp_path: Path) -> None:
    with pytest.raises(SceneError) as info:
        load_scene(tmp_path)
    assert "cannot read" in info.value.message


def test_load_scene_reads_a_file(tmp_path: Path) -> None:
    p = tmp_path / "s.json"
    p.write_text(json.dumps(doc(title="t")), encoding="utf-8")
    assert load_scene(p).title == "t"
    p.write_text(json.dumps(doc(viewport={"width": 0})), encoding="utf-8")
    with pytest.raises(SceneError) as info:
        load_scene(str(p))
    assert info.value.path == "viewport.width"


# ---------------------------------------------------------------- what is valid


@pytest.mark.parametrize(
    "data",
    [
        with_light(spot_cutoff=0),
        with_light(spot_cutoff=90),
        with_light(spot_cutoff=180),
        with_light(spot_cutoff=45.5, spot_exponent=128),
        with_light(spot_exponent=0),
        with_light(constant_attenuation=0, linear_attenuation=1),
        with_light(constant_attenuation=0, quadratic_attenuation=0.1),
        with_light(frame="model", transform=[{"rotate": [90, 0, 1, 0]}, {"translate": [0, 0, 1]}]),
        with_light(frame="model"),
        with_light(frame="eye", transform=[]),
        with_light(position=[0, 0, 0, 1]),
        with_light(diffuse=[2, -1, 0, 1]),  # rgba: any sign and size
        doc(lights=[{}] * 8),
        doc(viewport={"width": 1, "height": 2048}),
        doc(title="x" * 200, description="y" * 4000),
        doc(camera={"fovy": 179.9, "near": 0.001, "far": 0.002}),
        doc(camera={"projection": "ortho", "left": 2, "right": -2, "near": 10, "far": -10}),
        doc(camera={"up": [0, 1, 1]}),
        doc(color_material=None),
        doc(color_material={"face": "back", "mode": "specular"}),
        with_object(material={"shininess": 128, "back": {"shininess": 0}}),
        with_mesh({"primitive": "sphere", "slices": 3, "stacks": 2}),
        with_mesh({"primitive": "sphere", "slices": 512, "stacks": 512, "radius": 0.001}),
        with_mesh({"primitive": "plane", "nx": 1024, "nz": 1}),
        with_mesh({"primitive": "torus", "sides": 3, "rings": 512}),
        with_mesh({**TRI, "colors": [[1, 0, 0, 1]] * 3}),
        with_mesh({**TRI, "indices": []}),
        with_mesh({"asset": "teapot"}),
        with_object(transform=[{"rotate": [0, 0, 0, 1]}, {"scale": [0, 1, -1]}]),
    ],
)
def test_valid_scenes(data: dict[str, Any]) -> None:
    parse_scene(data)
    parse_scene(json.dumps(data))


def test_integers_are_numbers() -> None:
    scene = parse_scene(doc(clear_color=[1, 0, 0, 1], lights=[{"spot_cutoff": 30, "spot_exponent": 2}]))
    assert scene.clear_color == (1.0, 0.0, 0.0, 1.0)
    assert scene.lights[0].spot_cutoff == 30


# ---------------------------------------------------------------- defaults


def test_top_level_defaults() -> None:
    s = parse_scene({"format": FORMAT})
    assert s.title == "" and s.description == ""
    assert (s.viewport.width, s.viewport.height) == (512, 512)
    assert s.clear_color == (0, 0, 0, 1)
    assert s.depth_test is True and s.lighting is True
    assert s.shade_model == "smooth" and s.front_face == "ccw" and s.cull_face == "none"
    assert s.normalize is False and s.rescale_normal is False
    assert s.color_material is None and s.per_fragment_lighting is False
    assert s.lights == [] and s.objects == []
    assert s.light_model.ambient == (0.2, 0.2, 0.2, 1.0)
    assert s.light_model.local_viewer is False and s.light_model.two_side is False
    assert s.light_model.color_control == "single_color"


def test_viewport_partial_default() -> None:
    s = parse_scene(doc(viewport={"width": 64}))
    assert (s.viewport.width, s.viewport.height) == (64, 512)


def test_perspective_camera_defaults() -> None:
    cam = parse_scene({"format": FORMAT}).camera
    assert isinstance(cam, PerspectiveCamera)
    assert cam.eye == (0, 0, 5) and cam.center == (0, 0, 0) and cam.up == (0, 1, 0)
    assert cam.projection == "perspective" and cam.fovy == 45 and cam.near == 0.1 and cam.far == 100
    cam = parse_scene(doc(camera={"fovy": 30})).camera
    assert isinstance(cam, PerspectiveCamera) and cam.fovy == 30 and cam.far == 100


def test_ortho_camera_defaults() -> None:
    cam = parse_scene(doc(camera={"projection": "ortho"})).camera
    assert isinstance(cam, OrthoCamera)
    assert (cam.left, cam.right, cam.bottom, cam.top, cam.near, cam.far) == (-2, 2, -2, 2, -10, 10)
    assert cam.eye == (0, 0, 5) and cam.center == (0, 0, 0) and cam.up == (0, 1, 0)


def test_light_defaults_by_index() -> None:
    s = parse_scene(doc(lights=[{}, {}, {"diffuse": [0.5, 0.5, 0.5, 1]}]))
    white, black = (1, 1, 1, 1), (0, 0, 0, 1)
    assert s.lights[0].diffuse == white and s.lights[0].specular == white
    assert s.lights[1].diffuse == black and s.lights[1].specular == black
    assert s.lights[2].diffuse == (0.5, 0.5, 0.5, 1) and s.lights[2].specular == black
    for light in s.lights:
        assert light.enabled is True
        assert light.ambient == black
        assert light.position == (0, 0, 1, 0)
        assert light.spot_direction == (0, 0, -1)
        assert light.spot_exponent == 0 and light.spot_cutoff == 180
        assert (light.constant_attenuation, light.linear_attenuation, light.quadratic_attenuation) == (1, 0, 0)
        assert light.frame == "world" and light.transform == []


def test_light0_explicit_black_stays_black() -> None:
    s = parse_scene(doc(lights=[{"diffuse": [0, 0, 0, 1], "specular": [0.1, 0.2, 0.3, 1]}]))
    assert s.lights[0].diffuse == (0, 0, 0, 1) and s.lights[0].specular == (0.1, 0.2, 0.3, 1)


def test_material_and_object_defaults() -> None:
    o = parse_scene(with_object()).objects[0]
    assert o.name == "" and o.transform == [] and o.color == (1, 1, 1, 1) and o.visible is True
    m = o.material
    assert m.ambient == (0.2, 0.2, 0.2, 1) and m.diffuse == (0.8, 0.8, 0.8, 1)
    assert m.specular == (0, 0, 0, 1) and m.emission == (0, 0, 0, 1) and m.shininess == 0 and m.back is None


def test_material_back_overrides_single_fields() -> None:
    m = parse_scene(with_object(material={"diffuse": [1, 0, 0, 1], "shininess": 10,
                                          "back": {"diffuse": [0, 0, 1, 1]}})).objects[0].material
    back = m.side("back")
    assert back.diffuse == (0, 0, 1, 1) and back.shininess == 10 and back.ambient == (0.2, 0.2, 0.2, 1)
    assert m.side("front").diffuse == (1, 0, 0, 1)


def test_primitive_defaults() -> None:
    s = parse_scene(doc(objects=[{"mesh": {"primitive": p}} for p in ("sphere", "cube", "plane", "torus")]))
    sphere, cube, plane, torus = (o.mesh for o in s.objects)
    assert (sphere.radius, sphere.slices, sphere.stacks) == (1, 32, 16)  # type: ignore[union-attr]
    assert cube.size == 1  # type: ignore[union-attr]
    assert (plane.width, plane.depth, plane.nx, plane.nz) == (2, 2, 1, 1)  # type: ignore[union-attr]
    assert (torus.major_radius, torus.minor_radius, torus.sides, torus.rings) == (  # type: ignore[union-attr]
        0.7, 0.3, 16, 32)


def test_color_material_defaults() -> None:
    cm = parse_scene(doc(color_material={})).color_material
    assert cm is not None and cm.face == "front_and_back" and cm.mode == "ambient_and_diffuse"


def test_transform_ops_parse_in_order() -> None:
    ops = parse_scene(with_object(transform=[{"translate": [1, 2, 3]}, {"rotate": [90, 0, 1, 0]},
                                             {"scale": [2, 2, 2]}])).objects[0].transform
    assert isinstance(ops[0], Translate) and ops[0].translate == (1, 2, 3)
    assert isinstance(ops[1], Rotate) and ops[1].rotate == (90, 0, 1, 0)
    assert isinstance(ops[2], Scale) and ops[2].scale == (2, 2, 2)


# ---------------------------------------------------------------- the committed schema


def test_committed_schema_is_not_stale() -> None:
    from lightlab.scene.schema import schema_text

    committed = Path(__file__).resolve().parents[1] / "frontend" / "src" / "scene" / "scene.schema.json"
    assert committed.read_text(encoding="utf-8") == schema_text(), (
        "stale: run `.venv/bin/lightlab schema -o frontend/src/scene/scene.schema.json`")


def test_schema_text_is_a_json_schema() -> None:
    from lightlab.scene.schema import schema_text

    schema = json.loads(schema_text())
    assert schema["$schema"].startswith("https://json-schema.org/")
    assert "format" in schema["required"]
    assert schema["additionalProperties"] is False
    text = schema_text()
    assert '"maximum": 2048' in text and '"const": 180' in text
