"""The conformance corpus: every scene of tests/conformance/scenes/ drawn by the reference renderer
and by Mesa's fixed-function pipeline (the `opengl` renderer) must agree with no non-matching pixel
at all (the lab's goal between the two; the comparison of docs/rasterization.md judged with the
reference's triangle-id buffer), and with the depth test on, the 24-bit depth buffers must be
equal at every pixel: the reference computes Mesa's float32 depth (raster/depth.py), so a depth
that differs anywhere is a difference in the pipeline even where the image does not show it.

The counts are printed per scene at the end of the run (see `pytest_terminal_summary` in
conftest.py). A scene that fails leaves reference.png, opengl.png and heatmap.png in
artifacts/conformance/<scene>/ (the root is $LIGHTLAB_ARTIFACTS, else artifacts/ at the repository
root).

The corpus tests themselves check that the scenes exercise every field of the scene format and
every value of its enumerations, so a new field cannot be added without a scene for it.
"""

from __future__ import annotations

import json
import os
import re
import types
import typing
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from PIL import Image
from pydantic import BaseModel

from conftest import ConformanceRow, Recorder
from lightlab.compare import compare_maps, heatmap
from lightlab.raster.depth import DEPTH_MAX
from lightlab.renderers import RendererUnavailable
from lightlab.renderers.opengl import render_opengl, render_opengl_buffers
from lightlab.renderers.reference import render
from lightlab.scene import Scene, load_scene, parse_scene

REPO = Path(__file__).resolve().parents[1]
SCENE_DIR = Path(__file__).resolve().parent / "conformance" / "scenes"
# Scenes built to sit on float32 thresholds (a vertex exactly on a spot cone, surfaces one depth step
# apart, triangles seen edge-on, docs/real-opengl.md): what they show is decided by each
# implementation's own rounding, so they are checked against Mesa here, and not against the browser.
THRESHOLD_DIR = SCENE_DIR.parent / "thresholds"
SCENES = sorted(SCENE_DIR.glob("*.json")) + sorted(THRESHOLD_DIR.glob("*.json"))
NAME = re.compile(r"^\d{2}-[a-z0-9]+(-[a-z0-9]+)*\.json$")

# Scenes on which Mesa 22.3.6 (llvmpipe) itself departs from the scene format, each with the reason; they
# are strict xfails, so a fix (in Mesa, or a workaround in renderers/opengl.py) makes them fail
# loudly as XPASS until they are taken off this list. (The two Mesa color-material bugs found so far
# are worked around in renderers/opengl.py `_draw`, so the list is empty.)
KNOWN_MESA_BUGS: dict[str, str] = {}


def _raw(path: Path) -> dict[str, Any]:
    data = json.loads(path.read_text(encoding="utf-8"))
    assert isinstance(data, dict)
    return data


def _artifact_dir(scene: str) -> Path:
    root = Path(os.environ["LIGHTLAB_ARTIFACTS"]) if os.environ.get("LIGHTLAB_ARTIFACTS") else REPO / "artifacts"
    return root / "conformance" / scene


@pytest.fixture(scope="module")
def opengl_available() -> None:
    """Skip the renderer comparison where OSMesa is missing (never in CI, where it must run)."""
    probe = parse_scene({"format": "lightlab-scene/1", "viewport": {"width": 1, "height": 1}})
    try:
        render_opengl(probe)
    except RendererUnavailable as exc:
        if os.environ.get("CI"):
            pytest.fail(f"the opengl renderer must run in CI: {exc}")
        pytest.skip(f"the opengl renderer is unavailable here: {exc}")


def _scene_params() -> Iterator[Any]:
    for path in SCENES:
        reason = KNOWN_MESA_BUGS.get(path.stem)
        marks = [pytest.mark.xfail(reason=reason, strict=True)] if reason else []
        yield pytest.param(path, id=path.stem, marks=marks)


@pytest.mark.usefixtures("opengl_available")
@pytest.mark.parametrize("path", list(_scene_params()))
def test_scene_conforms(path: Path, conformance_report: Recorder) -> None:
    scene = load_scene(path)
    reference = render(scene)
    opengl, opengl_depth = render_opengl_buffers(scene)
    comparison, maps = compare_maps(reference.image, opengl, reference.coverage_id())
    depth_differing = (int((np.rint(reference.depth * DEPTH_MAX).astype(np.int64) != opengl_depth).sum())
                       if scene.depth_test else None)
    conformance_report.append(ConformanceRow(path.stem, comparison.non_matching, comparison.non_matching_inside,
                                             comparison.max_channel_difference, comparison.agree,
                                             "known Mesa bug, xfail" if path.stem in KNOWN_MESA_BUGS else "",
                                             depth_differing))
    if comparison.non_matching or depth_differing:
        out = _artifact_dir(path.stem)
        out.mkdir(parents=True, exist_ok=True)
        Image.fromarray(reference.image).save(out / "reference.png")
        Image.fromarray(opengl).save(out / "opengl.png")
        Image.fromarray(heatmap(reference.image, maps)).save(out / "heatmap.png")
        pytest.fail(f"{path.stem}: {comparison.summary()}; depth values differing: {depth_differing}; "
                    f"images in {out}")


def test_opengl_refuses_per_fragment_lighting() -> None:
    """per_fragment_lighting is the lab's extension, which fixed-function OpenGL cannot draw."""
    scene = parse_scene({"format": "lightlab-scene/1", "per_fragment_lighting": True, "lights": [{}],
                         "objects": [{"mesh": {"primitive": "sphere"}}]})
    with pytest.raises(RendererUnavailable, match=r"per_fragment_lighting: .*not OpenGL.*reference renderer"):
        render_opengl(scene)
    assert render(scene).image.shape == (512, 512, 3)  # the reference draws it


# ---------------------------------------------------------------- the corpus itself


def _members(annotation: Any) -> Iterator[Any]:
    """The pydantic models and Literal types inside a field's annotation (through unions, lists,
    Optional and Annotated)."""
    origin = typing.get_origin(annotation)
    if origin is typing.Annotated:
        yield from _members(typing.get_args(annotation)[0])
    elif origin is typing.Literal:
        yield annotation
    elif origin in (typing.Union, types.UnionType, list):
        for arg in typing.get_args(annotation):
            yield from _members(arg)
    elif isinstance(annotation, type) and issubclass(annotation, BaseModel):
        yield annotation


def schema_fields(model: type[BaseModel] = Scene, prefix: str = "") -> dict[str, set[Any]]:
    """Every field path of the scene format (`lights.spot_cutoff`, `objects.mesh.slices`; list items
    share their list's path) with the values of its Literal types (empty where it has none)."""
    fields: dict[str, set[Any]] = {}
    for name, info in model.model_fields.items():
        path = f"{prefix}{name}"
        choices = fields.setdefault(path, set())
        for member in _members(info.annotation):
            if isinstance(member, type) and issubclass(member, BaseModel):
                for sub, values in schema_fields(member, f"{path}.").items():
                    fields.setdefault(sub, set()).update(values)
            else:
                choices.update(typing.get_args(member))
    return fields


def corpus_values(value: Any, prefix: str = "", out: dict[str, list[Any]] | None = None) -> dict[str, list[Any]]:
    """Every field path set in a scene document, with the values given to it."""
    out = {} if out is None else out
    if isinstance(value, dict):
        for key, item in value.items():
            path = f"{prefix}{key}"
            out.setdefault(path, []).append(item)
            corpus_values(item, f"{path}.", out)
    elif isinstance(value, list):
        for item in value:
            if isinstance(item, dict):
                corpus_values(item, prefix, out)
    return out


def test_corpus_files() -> None:
    assert len(SCENES) >= 44
    for path in SCENES:
        assert NAME.match(path.name), f"{path.name}: name it NN-short-name.json"
        raw = _raw(path)
        assert raw.get("title") and raw.get("description"), f"{path.name}: needs a title and a description"
        scene = load_scene(path)  # valid
        assert not scene.per_fragment_lighting, f"{path.name}: the opengl renderer cannot draw per_fragment_lighting"
    numbers = [path.name[:2] for path in SCENES]
    assert len(set(numbers)) == len(numbers), "scene numbers must be unique"


def test_corpus_covers_every_field_and_value() -> None:
    seen: dict[str, list[Any]] = {}
    for path in SCENES:
        corpus_values(_raw(path), out=seen)
    for field, choices in schema_fields().items():
        if field == "per_fragment_lighting":
            continue  # not drawable by OpenGL; tested above
        assert field in seen, f"no scene sets {field}"
        missing = {c for c in choices if c not in seen[field]}
        assert not missing, f"no scene sets {field} to {sorted(missing)}"
    filled: dict[str, list[Any]] = {}  # with the defaults filled in
    for path in SCENES:
        corpus_values(load_scene(path).model_dump(mode="json"), out=filled)
    for field, values in filled.items():
        if all(isinstance(v, bool) for v in values) and field != "per_fragment_lighting":
            assert set(values) == {True, False}, f"{field}: the corpus should have it both true and false"


def test_corpus_covers_combinations() -> None:
    scenes = [load_scene(path) for path in SCENES]
    culling = {(s.cull_face, s.front_face) for s in scenes}
    assert culling == {(c, f) for c in ("none", "back", "front", "front_and_back") for f in ("ccw", "cw")}
    assert {(s.normalize, s.rescale_normal) for s in scenes} == {(a, b) for a in (False, True) for b in (False, True)}
    assert {s.front_face for s in scenes if s.light_model.two_side} == {"ccw", "cw"}
    material_tracking = {(s.color_material.mode, s.color_material.face) for s in scenes if s.color_material}
    assert {m for m, _ in material_tracking} >= {"emission", "ambient", "diffuse", "specular", "ambient_and_diffuse"}
    assert {f for _, f in material_tracking} == {"front", "back", "front_and_back"}
    both_kinds = set()  # (mode, face) tracked on per-vertex colors and on an object color in one scene
    for s in scenes:
        kinds = {"colors" if getattr(o.mesh, "colors", None) is not None else "color" for o in s.objects}
        if s.color_material is not None and s.lighting and kinds == {"colors", "color"}:
            both_kinds.add((s.color_material.mode, s.color_material.face))
    assert {m for m, _ in both_kinds} == {m for m, _ in material_tracking}
    assert {f for _, f in both_kinds} == {"front", "back", "front_and_back"}
    lights = [light for s in scenes for light in s.lights]
    assert {light.spot_exponent for light in lights if light.is_spot} >= {0, 128}
    assert {light.frame for light in lights} == {"eye", "world", "model"}
    assert any(not light.is_directional and light.position[3] not in (0, 1) for light in lights)
    assert any(light.is_spot and light.is_directional for light in lights)
    for name in ("constant", "linear", "quadratic"):  # each coefficient alone, with the others 0
        alone = [light for light in lights if not light.is_directional and all(
            (getattr(light, f"{k}_attenuation") != 0) == (k == name) for k in ("constant", "linear", "quadratic"))]
        assert alone, f"no positional light with {name}_attenuation alone"
    shininess = {s_.shininess for s in scenes for o in s.objects for s_ in (o.material,)}
    assert {0, 128} <= shininess
    assert any(len(s.lights) == 8 for s in scenes) and any(not s.lights and s.lighting for s in scenes)
    assert any(not s.objects for s in scenes)
    assert any(s.viewport.width != s.viewport.height for s in scenes)
    assert any(tuple(s.camera.up) != (0, 1, 0) for s in scenes)
    # the corpus stays quick: one scene is larger, because float32 snapping decides coverage only
    # where a float32 ulp is a sizeable part of a subpixel (x near 1000)
    large = [path.stem for path, s in zip(SCENES, scenes, strict=True)
             if s.viewport.width * s.viewport.height > 512 * 512]
    assert large == ["83-dense-sphere-1024x768"]
