"""Shared test vectors that lock the browser's TypeScript to the Python reference.

    .venv/bin/python scripts/gen_vectors.py            # (re)write every file below
    .venv/bin/python scripts/gen_vectors.py --check    # exit 1 naming the files that are stale

Writes, all from the Python implementation (the source of truth):

- `tests/vectors/bad-scenes.json`: `[{name, scene, path, message}]`, what `lightlab.scene.parse_scene`
  says about each bad scene; the browser's validator must say exactly the same.
- `tests/vectors/defaults.json`: `[{name, scene, filled}]`, a valid scene and its `model_dump` with
  every default filled in (the browser's `getScene()`).
- `tests/vectors/primitives.json`: `[{mesh, positions, normals, indices}]` from `lightlab.meshes.primitives`.
- `tests/vectors/lighting.json`: eye-space points lit by `lightlab.lighting`, each term on its own, plus
  the matrices of `lightlab.transforms` (view, projection, modelview, normal matrix, light frames).
- `frontend/src/scene/field-order.gen.json`: each model's fields in definition order. The committed
  JSON Schema lists properties sorted by name, but pydantic reports the first bad field in definition
  order and lists allowed fields in that order, so the browser's validator needs it.
- `frontend/src/app/comparison-rule.gen.json`: the comparison's rule (`lightlab.compare`: a channel's
  tolerance in 1/255 steps, the share of pixels that must match) and how far an exercise may loosen it
  (`lightlab.exercises`), which the page shows and checks a tolerance form against.

NaN and infinities, which JSON cannot hold, are written as `{"$number": "NaN" | "Infinity" | "-Infinity"}`.
"""

from __future__ import annotations

import argparse
import copy
import json
import math
import sys
from collections.abc import Callable
from pathlib import Path
from typing import Any, Literal

import numpy as np
from pydantic import BaseModel

from lightlab import compare, exercises, lighting, transforms
from lightlab.meshes import primitives
from lightlab.scene import SceneError, parse_scene
from lightlab.scene import model as m

ROOT = Path(__file__).resolve().parents[1]
VECTORS = ROOT / "tests" / "vectors"
FIELD_ORDER_PATH = ROOT / "frontend" / "src" / "scene" / "field-order.gen.json"
COMPARISON_RULE_PATH = ROOT / "frontend" / "src" / "app" / "comparison-rule.gen.json"

F = "lightlab-scene/1"
NAN, INF = float("nan"), float("inf")
CUBE: dict[str, Any] = {"mesh": {"primitive": "cube"}}
TRI: dict[str, Any] = {"positions": [[0, 0, 0], [1, 0, 0], [0, 1, 0]], "normals": [[0, 0, 1]] * 3,
                       "indices": [[0, 1, 2]]}


def scene(**fields: Any) -> dict[str, Any]:
    return {"format": F, **fields}


def obj(**fields: Any) -> dict[str, Any]:
    return {**CUBE, **fields}


def inline(**fields: Any) -> dict[str, Any]:
    return {"mesh": {**copy.deepcopy(TRI), **fields}}


# ---------------------------------------------------------------- bad scenes

BAD_SCENES: list[tuple[str, Any]] = [
    # the document itself and its format
    ("not an object: array", [1, 2]),
    ("not an object: number", 5),
    ("not an object: string", "lightlab"),
    ("not an object: null", None),
    ("format missing", {}),
    ("format null", {"format": None}),
    ("format wrong string", {"format": "lightlab-scene/2"}),
    ("format number", {"format": 5}),
    ("format non-ascii and nested", {"format": ["é", 1.5, {"k": "\u2603\U0001f600"}, True, None]}),
    # types at the top level
    ("viewport not an object", scene(viewport=[512, 512])),
    ("viewport null", scene(viewport=None)),
    ("viewport width zero", scene(viewport={"width": 0})),
    ("viewport height too big", scene(viewport={"width": 100, "height": 4096})),
    ("viewport width not integer", scene(viewport={"width": 100.5})),
    ("viewport width bool", scene(viewport={"width": True})),
    ("viewport width string", scene(viewport={"width": "512"})),
    ("clear color null", scene(clear_color=None)),
    ("clear color object", scene(clear_color={"r": 1})),
    ("clear color string", scene(clear_color="#ffffff")),
    ("clear color too short", scene(clear_color=[1, 0, 0])),
    ("clear color too long", scene(clear_color=[1, 0, 0, 1, 1])),
    ("clear color too long with bad item", scene(clear_color=["x", 0, 0, 1, 1])),
    ("clear color bad item before missing", scene(clear_color=[1, "a"])),
    ("clear color NaN", scene(clear_color=[0, NAN, 0, 1])),
    ("clear color Infinity", scene(clear_color=[0, 0, -INF, 1])),
    ("clear color bool item", scene(clear_color=[0, 0, True, 1])),
    ("depth_test not bool", scene(depth_test=1)),
    ("lighting string", scene(lighting="yes")),
    ("shade_model unknown", scene(shade_model="phong")),
    ("shade_model number", scene(shade_model=5)),
    ("front_face unknown", scene(front_face="clockwise")),
    ("cull_face unknown", scene(cull_face="both")),
    ("normalize null", scene(normalize=None)),
    ("title too long", scene(title="x" * 201)),
    ("title too long in code points", scene(title="\U0001f600" * 201)),
    ("title not string", scene(title=5)),
    ("description too long", scene(description="d" * 4001)),
    ("unknown top-level field", scene(lightning=True)),
    ("unknown field comes after field errors", scene(zzz=1, viewport={"width": 0})),
    ("first field error in definition order", scene(viewport={"width": 0}, camera={"fovy": 0})),
    ("definition order, not name order", scene(shade_model="x", cull_face="x")),
    # camera
    ("camera not an object", scene(camera=5)),
    ("camera null", scene(camera=None)),
    ("camera unknown projection", scene(camera={"projection": "fisheye"})),
    ("camera projection null", scene(camera={"projection": None})),
    ("camera projection number", scene(camera={"projection": 1})),
    ("camera fovy zero", scene(camera={"fovy": 0})),
    ("camera fovy 180", scene(camera={"fovy": 180})),
    ("camera near negative", scene(camera={"near": -1})),
    ("camera far before near", scene(camera={"near": 0.1, "far": 0.05})),
    ("camera far equals near", scene(camera={"near": 2.5, "far": 2.5})),
    ("camera eye equals center", scene(camera={"eye": [1, 2, 3], "center": [1, 2, 3]})),
    ("camera eye equals default center", scene(camera={"eye": [0, 0, 0]})),
    ("camera look-at before depth range", scene(camera={"eye": [0, 0, 0], "near": 2, "far": 1})),
    ("camera up parallel", scene(camera={"up": [0, 0, 1]})),
    ("camera up zero", scene(camera={"up": [0, 0, 0]})),
    ("camera up anti-parallel scaled", scene(camera={"eye": [0, 3, 0], "up": [0, 1e-3, 0]})),
    ("camera unknown field", scene(camera={"fov": 45})),
    ("camera ortho unknown field", scene(camera={"projection": "ortho", "fovy": 45})),
    ("camera ortho left equals right", scene(camera={"projection": "ortho", "left": 1, "right": 1})),
    ("camera ortho bottom equals top", scene(camera={"projection": "ortho", "bottom": 0, "top": 0})),
    ("camera ortho near equals far", scene(camera={"projection": "ortho", "near": 3, "far": 3})),
    ("camera ortho left checked first", scene(camera={"projection": "ortho", "near": 3, "far": 3, "left": 0,
                                                      "right": 0})),
    ("camera ortho bad number", scene(camera={"projection": "ortho", "left": "a"})),
    ("camera eye too short", scene(camera={"eye": [0, 0]})),
    # light model, color material
    ("light_model null", scene(light_model=None)),
    ("light_model ambient bad item", scene(light_model={"ambient": [0.2, 0.2, "0.2", 1]})),
    ("light_model color_control unknown", scene(light_model={"color_control": "separate"})),
    ("light_model unknown field", scene(light_model={"twoside": True})),
    ("color_material not an object", scene(color_material="diffuse")),
    ("color_material mode unknown", scene(color_material={"mode": "shininess"})),
    ("color_material face unknown", scene(color_material={"face": "both"})),
    ("per_fragment_lighting number", scene(per_fragment_lighting=0)),
    # lights
    ("lights not an array", scene(lights={"0": {}})),
    ("nine lights", scene(lights=[{}] * 9)),
    ("nine lights, first bad: length first", scene(lights=[{"zz": 1}] + [{}] * 8)),
    ("light not an object", scene(lights=[{}, 5])),
    ("light unknown field", scene(lights=[{"enabled": True, "cutoff": 30}])),
    ("light enabled number", scene(lights=[{"enabled": 1}])),
    ("light diffuse too short", scene(lights=[{"diffuse": [1, 1, 1]}])),
    ("light specular string", scene(lights=[{"specular": "white"}])),
    ("light position NaN w", scene(lights=[{"position": [1, 2, 3, NAN]}])),
    ("spot cutoff 95", scene(lights=[{"spot_cutoff": 95}])),
    ("spot cutoff negative", scene(lights=[{"spot_cutoff": -1}])),
    ("spot cutoff 180.5", scene(lights=[{"spot_cutoff": 180.5}])),
    ("spot cutoff fraction", scene(lights=[{"spot_cutoff": 90.000001}])),
    ("spot cutoff string", scene(lights=[{"spot_cutoff": "180"}])),
    ("spot cutoff NaN", scene(lights=[{"spot_cutoff": NAN}])),
    ("spot exponent negative tiny", scene(lights=[{"spot_exponent": -0.00001}])),
    ("spot exponent huge", scene(lights=[{"spot_exponent": 1e300}])),
    ("spot exponent 129.5", scene(lights=[{"spot_exponent": 129.5}])),
    ("spot exponent 1e20", scene(lights=[{"spot_exponent": 1e20}])),
    ("spot exponent 1e16+", scene(lights=[{"spot_exponent": 12345678901234567.0}])),
    ("spot direction zero", scene(lights=[{"spot_direction": [0, 0, 0]}])),
    ("spot direction zero before cutoff", scene(lights=[{"spot_cutoff": 100, "spot_direction": [0, 0, 0]}])),
    ("spot direction negative zero", scene(lights=[{"spot_direction": [-0.0, 0, 0]}])),
    ("linear attenuation negative", scene(lights=[{"linear_attenuation": -2.5e-7}])),
    ("constant attenuation negative small", scene(lights=[{"constant_attenuation": -1e-300}])),
    ("quadratic attenuation negative", scene(lights=[{"quadratic_attenuation": -123456.789}])),
    ("attenuation all zero", scene(lights=[{"constant_attenuation": 0}])),
    ("attenuation all zero explicit", scene(lights=[{"constant_attenuation": 0.0, "linear_attenuation": 0,
                                                     "quadratic_attenuation": 0}])),
    ("attenuation checked before transform", scene(lights=[{"constant_attenuation": 0,
                                                            "transform": [{"translate": [1, 1, 1]}]}])),
    ("transform without frame model", scene(lights=[{"transform": [{"scale": [1, 1, 1]}]}])),
    ("transform with frame eye", scene(lights=[{"frame": "eye", "transform": [{"rotate": [5, 0, 1, 0]}]}])),
    ("light frame unknown", scene(lights=[{"frame": "model"}, {"frame": "object"}])),
    ("light semantic error before later field error", scene(lights=[{"constant_attenuation": 0}, {"zz": 1}])),
    ("light transform op unknown", scene(lights=[{"frame": "model", "transform": [{"shear": [1, 0, 0]}]}])),
    ("light transform rotate axis zero", scene(lights=[{"frame": "model", "transform": [{"rotate": [90, 0, 0, 0]}]}])),
    # objects and meshes
    ("objects not an array", scene(objects={})),
    ("objects null", scene(objects=None)),
    ("object not an object", scene(objects=[5])),
    ("object mesh missing", scene(objects=[{}])),
    ("object mesh not an object", scene(objects=[{"mesh": 5}])),
    ("object mesh unknown kind", scene(objects=[{"mesh": {"primitive": "cone"}}])),
    ("object mesh primitive number", scene(objects=[{"mesh": {"primitive": 5}}])),
    ("object mesh without kind", scene(objects=[{"mesh": {"radius": 1}}])),
    ("object unknown field", scene(objects=[obj(colour=[1, 1, 1, 1])])),
    ("object name not string", scene(objects=[obj(name=5)])),
    ("object name too long", scene(objects=[obj(name="n" * 201)])),
    ("object visible string", scene(objects=[obj(visible="no")])),
    ("object color too long", scene(objects=[obj(color=[1, 1, 1, 1, 1])])),
    ("second object bad", scene(objects=[obj(), obj(color=[1, 1, 1])])),
    ("sphere radius zero", scene(objects=[{"mesh": {"primitive": "sphere", "radius": 0}}])),
    ("sphere radius negative", scene(objects=[{"mesh": {"primitive": "sphere", "radius": -0.5}}])),
    ("sphere slices 2", scene(objects=[{"mesh": {"primitive": "sphere", "slices": 2}}])),
    ("sphere slices 1000", scene(objects=[{"mesh": {"primitive": "sphere", "slices": 1000}}])),
    ("sphere stacks fraction", scene(objects=[{"mesh": {"primitive": "sphere", "stacks": 2.5}}])),
    ("sphere stacks NaN", scene(objects=[{"mesh": {"primitive": "sphere", "stacks": NAN}}])),
    ("sphere radius Infinity", scene(objects=[{"mesh": {"primitive": "sphere", "radius": INF}}])),
    ("sphere radius string", scene(objects=[{"mesh": {"primitive": "sphere", "radius": "1"}}])),
    ("sphere unknown field", scene(objects=[{"mesh": {"primitive": "sphere", "segments": 8}}])),
    ("cube size zero", scene(objects=[{"mesh": {"primitive": "cube", "size": 0}}])),
    ("cube size bool", scene(objects=[{"mesh": {"primitive": "cube", "size": True}}])),
    ("cube unknown field", scene(objects=[{"mesh": {"primitive": "cube", "radius": 1}}])),
    ("cube with asset field", scene(objects=[{"mesh": {"primitive": "cube", "asset": "teapot"}}])),
    ("plane nx zero", scene(objects=[{"mesh": {"primitive": "plane", "nx": 0}}])),
    ("plane nz too big", scene(objects=[{"mesh": {"primitive": "plane", "nz": 1025}}])),
    ("plane depth negative", scene(objects=[{"mesh": {"primitive": "plane", "depth": -2}}])),
    ("torus sides 2", scene(objects=[{"mesh": {"primitive": "torus", "sides": 2}}])),
    ("torus minor radius zero", scene(objects=[{"mesh": {"primitive": "torus", "minor_radius": 0}}])),
    ("torus rings string", scene(objects=[{"mesh": {"primitive": "torus", "rings": "32"}}])),
    ("asset empty", scene(objects=[{"mesh": {"asset": ""}}])),
    ("asset not string", scene(objects=[{"mesh": {"asset": 5}}])),
    ("asset too long", scene(objects=[{"mesh": {"asset": "a" * 201}}])),
    ("asset unknown field", scene(objects=[{"mesh": {"asset": "teapot", "scale": 2}}])),
    ("inline positions empty", scene(objects=[inline(positions=[])])),
    ("inline positions not array", scene(objects=[inline(positions=5)])),
    ("inline normals missing", scene(objects=[{"mesh": {"positions": [[0, 0, 0]], "indices": []}}])),
    ("inline indices missing", scene(objects=[{"mesh": {"positions": [[0, 0, 0]], "normals": [[0, 0, 1]]}}])),
    ("inline position too short", scene(objects=[inline(positions=[[0, 0, 0], [1, 0], [0, 1, 0]])])),
    ("inline position bad number", scene(objects=[inline(positions=[[0, 0, 0], [1, 0, None], [0, 1, 0]])])),
    ("inline normals count", scene(objects=[inline(normals=[[0, 0, 1]] * 2)])),
    ("inline colors count", scene(objects=[inline(colors=[[1, 0, 0, 1]])])),
    ("inline colors item too short", scene(objects=[inline(colors=[[1, 0, 0, 1], [1, 0, 0], [1, 0, 0, 1]])])),
    ("inline index out of range", scene(objects=[inline(indices=[[0, 1, 2], [0, 2, 3]])])),
    ("inline index negative", scene(objects=[inline(indices=[[0, -1, 2]])])),
    ("inline index fraction", scene(objects=[inline(indices=[[0, 1, 1.5]])])),
    ("inline index triangle too long", scene(objects=[inline(indices=[[0, 1, 2, 0]])])),
    ("inline index triangle too short", scene(objects=[inline(indices=[[0, 1]])])),
    ("inline normals count before index range", scene(objects=[inline(normals=[[0, 0, 1]], indices=[[0, 1, 7]])])),
    ("inline unknown field", scene(objects=[inline(uvs=[])])),
    ("inline colors null is fine, index bad", scene(objects=[inline(colors=None, indices=[[3, 0, 0]])])),
    # transforms
    ("transform not an array", scene(objects=[obj(transform={"translate": [1, 0, 0]})])),
    ("transform op not an object", scene(objects=[obj(transform=[5])])),
    ("transform op unknown", scene(objects=[obj(transform=[{"shear": [1, 0, 0]}])])),
    ("transform op empty", scene(objects=[obj(transform=[{}])])),
    ("translate too short", scene(objects=[obj(transform=[{"translate": [1, 0]}])])),
    ("translate extra field", scene(objects=[obj(transform=[{"translate": [1, 0, 0], "by": 2}])])),
    ("rotate extra field", scene(objects=[obj(transform=[{"rotate": [90, 0, 1, 0], "by": 2}])])),
    ("scale extra field", scene(objects=[obj(transform=[{"scale": [2, 2, 2], "by": 2}])])),
    ("translate and rotate together", scene(objects=[obj(transform=[{"rotate": [90, 0, 1, 0],
                                                                      "translate": [1, 0, 0]}])])),
    ("rotate axis zero", scene(objects=[obj(transform=[{"rotate": [90, 0, 0, 0]}])])),
    ("rotate too short", scene(objects=[obj(transform=[{"rotate": [90, 0, 1]}])])),
    ("rotate too long", scene(objects=[obj(transform=[{"rotate": [90, 0, 1, 0, 0]}])])),
    ("rotate null", scene(objects=[obj(transform=[{"rotate": None}])])),
    ("scale NaN", scene(objects=[obj(transform=[{"translate": [0, 0, 0]}, {"scale": [1, NAN, 1]}])])),
    # materials
    ("material not an object", scene(objects=[obj(material="shiny")])),
    ("material null", scene(objects=[obj(material=None)])),
    ("material unknown field", scene(objects=[obj(material={"color": [1, 1, 1, 1]})])),
    ("material shininess 200", scene(objects=[obj(material={"shininess": 200})])),
    ("material shininess negative", scene(objects=[obj(material={"shininess": -1})])),
    ("material diffuse too short", scene(objects=[obj(material={"diffuse": [1, 1, 1]})])),
    ("material back not an object", scene(objects=[obj(material={"back": 5})])),
    ("material back unknown field", scene(objects=[obj(material={"back": {"colour": [1, 1, 1, 1]}})])),
    ("material back shininess 200", scene(objects=[obj(material={"back": {"shininess": 200}})])),
    ("material back diffuse string", scene(objects=[obj(material={"back": {"diffuse": "red"}})])),
    ("material back nested back", scene(objects=[obj(material={"back": {"back": None}})])),
]


def _encode_special(v: Any) -> Any:
    """JSON data with non-finite floats replaced by `{"$number": ...}` markers."""
    if isinstance(v, float) and not math.isfinite(v):
        return {"$number": "NaN" if math.isnan(v) else ("Infinity" if v > 0 else "-Infinity")}
    if isinstance(v, dict):
        return {k: _encode_special(x) for k, x in v.items()}
    if isinstance(v, list):
        return [_encode_special(x) for x in v]
    return v


def bad_scene_vectors() -> list[dict[str, Any]]:
    out = []
    for name, data in BAD_SCENES:
        try:
            # parse_scene reads a dict through json.dumps; a non-dict document goes in as JSON text
            parse_scene(data if isinstance(data, dict) else json.dumps(data))
        except SceneError as exc:
            out.append({"name": name, "scene": _encode_special(data), "path": exc.path, "message": exc.message})
            continue
        raise AssertionError(f"bad-scene vector {name!r} is valid")
    names = [v["name"] for v in out]
    assert len(names) == len(set(names)), "bad-scene names must be unique"
    return out


# ---------------------------------------------------------------- valid scenes with their defaults

GOOD_SCENES: list[tuple[str, dict[str, Any]]] = [
    ("minimal", scene()),
    ("one light, one cube", scene(lights=[{}], objects=[obj()])),
    ("light defaults by index", scene(lights=[{}, {}, {"diffuse": [0.5, 0.5, 0.5, 1]}, {"specular": [1, 0, 0, 1]}])),
    ("ortho camera", scene(camera={"projection": "ortho", "left": -3})),
    ("explicit perspective", scene(camera={"projection": "perspective", "eye": [1, 2, 3]})),
    ("every mesh kind", scene(objects=[
        {"mesh": {"primitive": "sphere"}}, {"mesh": {"primitive": "cube", "size": 2}},
        {"mesh": {"primitive": "plane", "nx": 3}}, {"mesh": {"primitive": "torus", "rings": 5}},
        {"mesh": {"asset": "teapot"}}, {"mesh": copy.deepcopy(TRI)},
        {"mesh": {**copy.deepcopy(TRI), "colors": [[1, 0, 0, 1]] * 3}},
    ])),
    ("materials with back", scene(objects=[obj(material={"shininess": 5, "back": {"diffuse": [1, 0, 0, 1]}}),
                                           obj(material={"back": {}})])),
    ("transforms and model-frame light", scene(
        lights=[{"frame": "model", "transform": [{"rotate": [30, 0, 1, 0]}, {"translate": [1, 0, 0]}]}],
        objects=[obj(transform=[{"scale": [1, 2, 1]}, {"rotate": [10, 1, 0, 0]}], name="box", visible=False)])),
    ("everything set", scene(
        title="t", description="d", viewport={"width": 320, "height": 200}, clear_color=[0.1, 0.2, 0.3, 1],
        depth_test=False, lighting=False, shade_model="flat", front_face="cw", cull_face="back",
        normalize=True, rescale_normal=True,
        light_model={"ambient": [0, 0, 0, 1], "local_viewer": True, "two_side": True,
                     "color_control": "separate_specular_color"},
        color_material={"face": "back"}, per_fragment_lighting=True)),
    ("color material defaults", scene(color_material={})),
]


def default_vectors() -> list[dict[str, Any]]:
    return [{"name": name, "scene": data, "filled": parse_scene(data).model_dump(mode="json")}
            for name, data in GOOD_SCENES]


# ---------------------------------------------------------------- primitives

PRIMITIVE_SPECS: list[dict[str, Any]] = [
    {"primitive": "sphere"},
    {"primitive": "sphere", "radius": 0.55, "slices": 7, "stacks": 5},
    {"primitive": "sphere", "radius": 2.5, "slices": 3, "stacks": 2},
    {"primitive": "sphere", "radius": 0.1, "slices": 5, "stacks": 3},
    {"primitive": "cube"},
    {"primitive": "cube", "size": 0.8},
    {"primitive": "plane"},
    {"primitive": "plane", "width": 3, "depth": 6, "nx": 12, "nz": 24},
    {"primitive": "plane", "width": 0.7, "depth": 1.3, "nx": 3, "nz": 1},
    {"primitive": "torus"},
    {"primitive": "torus", "major_radius": 0.9, "minor_radius": 0.4, "sides": 5, "rings": 3},
    {"primitive": "torus", "major_radius": 0.45, "minor_radius": 0.2, "sides": 10, "rings": 20},
]

GENERATORS: dict[str, Callable[..., Any]] = {
    "sphere": primitives.sphere, "cube": primitives.cube, "plane": primitives.plane, "torus": primitives.torus,
}


def primitive_vectors() -> list[dict[str, Any]]:
    out = []
    for spec in PRIMITIVE_SPECS:
        params = {k: v for k, v in spec.items() if k != "primitive"}
        mesh = GENERATORS[spec["primitive"]](**params)
        out.append({"mesh": spec, "positions": mesh.positions.tolist(), "normals": mesh.normals.tolist(),
                    "indices": mesh.indices.tolist()})
    return out


# ---------------------------------------------------------------- lighting and transforms

LIGHTING_CASES: list[tuple[str, dict[str, Any]]] = [
    ("default light, default material", scene(lights=[{}], objects=[obj()])),
    ("point light with attenuation, specular", scene(
        lights=[{"position": [1.5, 2, 2, 1], "diffuse": [0.9, 0.8, 0.7, 1], "ambient": [0.1, 0.1, 0.2, 1],
                 "constant_attenuation": 0.5, "linear_attenuation": 0.3, "quadratic_attenuation": 0.1}],
        objects=[obj(material={"specular": [1, 1, 1, 1], "shininess": 40, "diffuse": [0.2, 0.4, 0.9, 1]})])),
    ("positional light with w = 2", scene(lights=[{"position": [2, 4, 6, 2]}],
                                          objects=[obj(material={"specular": [0.5, 0.5, 0.5, 1], "shininess": 3})])),
    ("spot light, exponent 12", scene(
        lights=[{"position": [0, 2, 0.5, 1], "spot_direction": [0, -1, -0.2], "spot_cutoff": 35,
                 "spot_exponent": 12}],
        objects=[obj()])),
    ("spot on a directional light", scene(
        lights=[{"position": [0, 0, 1, 0], "spot_direction": [0, 0.3, -1], "spot_cutoff": 20,
                 "spot_exponent": 2}], objects=[obj()])),
    ("spot cutoff 0 lights nothing", scene(lights=[{"position": [0, 0, 3, 1], "spot_cutoff": 0}], objects=[obj()])),
    ("shininess 0: the specular factor is f", scene(
        lights=[{"position": [1, 1, 1, 0]}], objects=[obj(material={"specular": [0.4, 0.5, 0.6, 1]})])),
    ("shininess 128, local viewer", scene(
        light_model={"local_viewer": True}, lights=[{"position": [-1, 2, 4, 1]}],
        objects=[obj(material={"specular": [1, 1, 1, 1], "shininess": 128})])),
    ("separate specular, two lights", scene(
        light_model={"color_control": "separate_specular_color", "ambient": [0.3, 0.1, 0.1, 1]},
        lights=[{"position": [1, 1, 2, 0]}, {"position": [-2, 0, 1, 1], "diffuse": [0, 0.5, 1, 1],
                                               "specular": [0.3, 0.3, 0.3, 1]}],
        objects=[obj(material={"specular": [0.8, 0.8, 0.8, 1], "shininess": 16, "emission": [0.05, 0, 0, 1]})])),
    ("eight lights", scene(
        lights=[{"position": [math.cos(k), math.sin(k), 1.0, float(k % 2)], "diffuse": [0.2, 0.1 * k, 0.3, 1],
                 "specular": [0.1, 0.1, 0.1 * k, 1], "ambient": [0.01 * k, 0, 0, 1],
                 "enabled": k != 5} for k in range(8)],
        objects=[obj(material={"specular": [1, 1, 1, 1], "shininess": 7})])),
    ("light frames", scene(
        camera={"eye": [1, 2, 4], "center": [0, 0.2, 0], "up": [0.1, 1, 0]},
        lights=[{"frame": "eye", "position": [0, 0, 1, 0]},
                {"frame": "world", "position": [1, 1, 1, 1], "spot_direction": [-1, -1, -1], "spot_cutoff": 60,
                 "diffuse": [0.5, 0.5, 0.5, 1]},
                {"frame": "model", "transform": [{"rotate": [45, 0, 1, 0]}, {"translate": [0, 1, 2]},
                                                 {"scale": [2, 2, 2]}],
                 "position": [0.5, 0, 0, 1], "spot_direction": [0, -1, 0], "spot_cutoff": 80,
                 "spot_exponent": 1, "diffuse": [0.3, 0.6, 0.3, 1]}],
        objects=[obj()])),
    ("color material ambient and diffuse", scene(
        color_material={}, lights=[{"position": [0, 1, 1, 0]}], objects=[obj()])),
    ("color material emission on the back", scene(
        color_material={"face": "back", "mode": "emission"}, light_model={"two_side": True},
        lights=[{"position": [0, 1, 1, 0]}], objects=[obj(material={"back": {"diffuse": [1, 0, 0, 1]}})])),
    ("color material specular", scene(
        color_material={"mode": "specular"}, lights=[{"position": [0, 1, 1, 0]}],
        objects=[obj(material={"shininess": 10})])),
    ("over-bright and negative colors", scene(
        light_model={"ambient": [2, -1, 0.5, 1]},
        lights=[{"position": [0, 1, 1, 0], "diffuse": [3, -2, 1, 1], "specular": [-1, 2, 0.5, 1]}],
        objects=[obj(material={"diffuse": [1.5, 0.5, -0.5, 0.7], "specular": [1, 1, 1, 1], "shininess": 2})])),
]


def _points(rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Eye positions, normals and vertex colors: random ones plus the edge cases of the equation."""
    P = rng.uniform(-2.0, 2.0, (12, 3)) + np.array([0.0, 0.0, -4.0])
    N = rng.normal(size=(12, 3))
    N[:8] /= np.linalg.norm(N[:8], axis=1, keepdims=True)  # 8 unit normals, 4 of other lengths
    P = np.vstack([P, [[0, 0, -5], [0.5, -0.25, -3], [0, 0, -5]]])
    N = np.vstack([N, [[0, 0, 1], [0, 0, 0], [1, 0, 0]]])  # facing the viewer, zero, edge-on
    colors = rng.uniform(-0.2, 1.2, (len(P), 4))
    return P, N, colors


def _vec(a: Any) -> Any:
    return np.asarray(a, dtype=np.float64).tolist()


def lighting_vectors() -> dict[str, Any]:
    rng = np.random.default_rng(20261213)
    cases = []
    for name, data in LIGHTING_CASES:
        sc = parse_scene(data)
        view = transforms.view_matrix(sc)
        lights = lighting.place_lights(sc, view)
        P, N, colors = _points(rng)
        material = sc.objects[0].material
        sides = []
        sides_and_signs: tuple[tuple[Literal["front", "back"], float], ...] = (("front", 1.0), ("back", -1.0))
        for side, sign in sides_and_signs:
            mat = lighting.material_terms(material, side, sc.color_material, colors)
            n = sign * N
            terms = []
            for light in lights:
                L, d = lighting.vertex_to_light(light, P)
                att = lighting.attenuation(light, d, len(P))
                spot = lighting.spot_effect(light, L)
                h = lighting.half_vector(L, P, sc.light_model.local_viewer)
                n_dot_L = np.einsum("ij,ij->i", n, L)
                n_dot_h = np.einsum("ij,ij->i", n, h)
                terms.append({
                    "L": _vec(L), "d": None if d is None else _vec(d), "attenuation": _vec(att),
                    "spot": _vec(spot), "h": _vec(h),
                    "ambient": _vec(np.broadcast_to(lighting.ambient_term(mat, light), (len(P), 3))),
                    "diffuse": _vec(lighting.diffuse_term(n_dot_L, mat, light)),
                    "specular": _vec(lighting.specular_term(n_dot_L, n_dot_h, mat, light)),
                })
            primary, secondary = lighting.light_points(P, n, mat, lights, sc.light_model)
            sides.append({
                "side": side,
                "material": {k: _vec(np.broadcast_to(getattr(mat, k), (len(P), 4)))
                             for k in ("emission", "ambient", "diffuse", "specular")} | {"shininess": mat.shininess},
                "scene_color": _vec(lighting.scene_color(mat, sc.light_model, len(P))),
                "terms": terms,
                "primary": _vec(primary),
                "secondary": _vec(secondary),
            })
        cases.append({
            "name": name,
            "scene": data,
            "view": _vec(view),
            "lights": [{"position": _vec(lt.position), "spot_direction": _vec(lt.spot_direction)} for lt in lights],
            "P": _vec(P), "N": _vec(N), "colors": _vec(colors),
            "sides": sides,
        })
    return {"cases": cases, "transforms": transform_vectors()}


TRANSFORM_CASES: list[dict[str, Any]] = [
    scene(),
    scene(viewport={"width": 320, "height": 200}, camera={"eye": [1, 2, 4], "center": [0, 0.2, 0], "up": [0.1, 1, 0],
                                                            "fovy": 60, "near": 0.5, "far": 20},
          objects=[obj(transform=[{"translate": [1, 2, 3]}, {"rotate": [30, 1, 1, 0]}, {"scale": [2, 2, 2]}])]),
    scene(camera={"projection": "ortho", "left": -3, "right": 1, "bottom": -1, "top": 2, "near": 1, "far": 7,
                  "eye": [0, 5, 0.01], "up": [0, 0, -1]},
          objects=[obj(transform=[{"scale": [1, 3, 0.5]}, {"rotate": [-75, 0, 0, 2]}]),
                   obj(transform=[{"rotate": [10, 1e-7, 0, 0]}]),
                   obj(transform=[{"scale": [0, 1, 1]}])]),
    scene(viewport={"width": 7, "height": 5}, camera={"eye": [0, 0, -3], "up": [1, 0, 0], "fovy": 170},
          objects=[obj(transform=[{"rotate": [400, 0.3, -0.2, 0.9]}, {"translate": [-1, 0, 0.5]},
                                  {"scale": [-1, 1, 1]}])]),
]


def transform_vectors() -> list[dict[str, Any]]:
    out = []
    for data in TRANSFORM_CASES:
        sc = parse_scene(data)
        view = transforms.view_matrix(sc)
        objects = []
        for o in sc.objects:
            mv = view @ transforms.compose(o.transform)
            objects.append({"modelview": _vec(mv), "normal_matrix": _vec(transforms.normal_matrix(mv)),
                            "rescale_factor": transforms.rescale_factor(mv)})
        out.append({"scene": data, "view": _vec(view), "projection": _vec(transforms.projection_matrix(sc)),
                    "objects": objects})
    return out


# ---------------------------------------------------------------- field order


def field_order() -> dict[str, list[str]]:
    """{model name as in the schema's $defs (the root as "LightlabScene"): its fields in order}."""
    models: dict[str, type[BaseModel]] = {"LightlabScene": m.Scene}
    stack: list[type[BaseModel]] = [m.Scene]
    while stack:
        model = stack.pop()
        for field in model.model_fields.values():
            for found in _models_in(field.annotation):
                if found.__name__ not in models:
                    models[found.__name__] = found
                    stack.append(found)
    return {name: list(model.model_fields) for name, model in sorted(models.items())}


def _models_in(annotation: Any) -> list[type[BaseModel]]:
    import typing

    if isinstance(annotation, type) and issubclass(annotation, BaseModel):
        return [annotation]
    return [found for arg in typing.get_args(annotation) for found in _models_in(arg)]


# ---------------------------------------------------------------- the comparison's rule


def comparison_rule() -> dict[str, Any]:
    """The rule two renders agree by, and the ranges an exercise's tolerance may take (each `[lo, hi]`)."""
    return {
        "tolerance": compare.TOLERANCE,
        "min_matching": compare.MIN_MATCHING,
        "exercise_limits": {
            "max_channel_diff": list(exercises.MAX_CHANNEL_DIFF_RANGE),
            "min_matching": list(exercises.MIN_MATCHING_RANGE),
        },
    }


# ---------------------------------------------------------------- writing


def _lines(items: list[Any]) -> str:
    """A JSON array with one compact item per line: small diffs, fast to parse."""
    body = ",\n".join(json.dumps(item, ensure_ascii=False, separators=(",", ":"), allow_nan=False) for item in items)
    return f"[\n{body}\n]\n"


def outputs() -> dict[Path, str]:
    """Every generated file and its text."""
    light = lighting_vectors()
    return {
        VECTORS / "bad-scenes.json": _lines(bad_scene_vectors()),
        VECTORS / "defaults.json": _lines(default_vectors()),
        VECTORS / "primitives.json": _lines(primitive_vectors()),
        VECTORS / "lighting.json": json.dumps(light, separators=(",", ":"), allow_nan=False) + "\n",
        FIELD_ORDER_PATH: json.dumps(field_order(), indent=2) + "\n",
        COMPARISON_RULE_PATH: json.dumps(comparison_rule(), indent=2, allow_nan=False) + "\n",
    }


# How far a float of a written file may be from the one generated now and still be fresh. numpy's
# transcendental functions and its matrix inverse take CPU-specific SIMD paths (AVX-512 machines use
# other kernels for `power` than AVX2 ones), so the same code gives values a few units in the last
# place apart on different machines; any change to what the vectors say moves them by far more.
FRESH_REL_TOL = 1e-12


def _same(written: Any, now: Any) -> bool:
    """The same JSON value, floats within FRESH_REL_TOL of each other."""
    if isinstance(written, float) and isinstance(now, float):
        return math.isclose(written, now, rel_tol=FRESH_REL_TOL, abs_tol=0.0)
    if isinstance(written, dict) and isinstance(now, dict):
        return written.keys() == now.keys() and all(_same(written[k], now[k]) for k in written)
    if isinstance(written, list) and isinstance(now, list):
        return len(written) == len(now) and all(_same(a, b) for a, b in zip(written, now, strict=True))
    return type(written) is type(now) and written == now


def stale_files() -> list[Path]:
    """The files missing or saying something other than what would be generated now."""
    stale = []
    for path, text in outputs().items():
        if not path.exists():
            stale.append(path)
            continue
        written = path.read_text(encoding="utf-8")
        if written != text and not (path.suffix == ".json" and _same(json.loads(written), json.loads(text))):
            stale.append(path)
    return stale


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0] if __doc__ else None)
    parser.add_argument("--check", action="store_true", help="exit 1 if a file is missing or stale; write nothing")
    args = parser.parse_args(argv)
    if args.check:
        stale = stale_files()
        for path in stale:
            print(f"stale: {path.relative_to(ROOT)} (run: .venv/bin/python scripts/gen_vectors.py)")
        return 1 if stale else 0
    VECTORS.mkdir(parents=True, exist_ok=True)
    for path, text in outputs().items():
        path.write_text(text, encoding="utf-8")
        print(f"wrote {path.relative_to(ROOT)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
