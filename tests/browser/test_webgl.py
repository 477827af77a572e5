"""The browser's WebGL2 renderer against the reference renderer, in headless Chromium.

Each scene of the conformance corpus (tests/conformance/scenes) and of the per-fragment lighting
scenes here (tests/browser/scenes) is opened through `window.lightlab.loadScene`, the canvas is
read back with `snapshot()`, and the image must *agree* with `lightlab.renderers.reference` under
the lab's comparison (docs/rasterization.md: `lightlab.compare.compare_maps`, with the reference's
triangle-id buffer for the edge rule). On a disagreement both images, the heatmap and the figures are kept under
artifacts/browser/<scene>/.

Also: the automation interface (links, getScene, errors), and that dragging a slider on a
100k-triangle scene recompiles no shader and uploads no buffer.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import pytest

from lightlab.compare import compare_maps, heatmap, png_bytes
from lightlab.renderers.reference import render
from lightlab.scene import parse_scene

from .conftest import FIGURES_KEY, LabPage

ROOT = Path(__file__).resolve().parents[2]
CORPUS = sorted((ROOT / "tests" / "conformance" / "scenes").glob("*.json"))
# Scenes on float32 thresholds: each implementation's rounding decides them (docs/real-opengl.md), and
# the browser's GPU cannot be made to round as Mesa's pipeline does (the reference does, exactly).
THRESHOLDS = sorted((ROOT / "tests" / "conformance" / "thresholds").glob("*.json"))
OWN = sorted((Path(__file__).parent / "scenes").glob("*.json"))
ARTIFACTS = ROOT / "artifacts" / "browser"


def test_the_corpus_is_there() -> None:
    assert len(CORPUS) >= 44, f"the conformance corpus has {len(CORPUS)} scenes, expected at least 44"
    assert len(OWN) >= 3


@pytest.mark.parametrize("path", CORPUS + OWN, ids=lambda p: p.stem)
def test_scene_agrees_with_reference(lab: LabPage, path: Path, record_property: Any) -> None:
    data = json.loads(path.read_text(encoding="utf-8"))
    reference = render(parse_scene(data))
    lab.load(data)
    image = lab.snapshot()
    result, maps = compare_maps(reference.image, image, reference.coverage_id())
    record_property(FIGURES_KEY, json.dumps({"scene": path.stem, **result.to_dict()}))
    print(f"{path.stem}: {result.summary()}")
    if not result.agree:
        out = ARTIFACTS / path.stem
        out.mkdir(parents=True, exist_ok=True)
        (out / "reference.png").write_bytes(png_bytes(reference.image))
        (out / "webgl.png").write_bytes(png_bytes(image))
        (out / "heatmap.png").write_bytes(png_bytes(heatmap(reference.image, maps)))
        (out / "figures.json").write_text(json.dumps(result.to_dict(), indent=2) + "\n", encoding="utf-8")
    assert result.agree, f"{path.stem}: {result.summary()} (images in {ARTIFACTS / path.stem})"


@pytest.mark.parametrize("path", THRESHOLDS, ids=lambda p: p.stem)
def test_threshold_scene_differs_only_where_rounding_decides(lab: LabPage, path: Path, record_property: Any) -> None:
    # A vertex on a spot cone may fall the other way and light its triangles differently, a sliver
    # may show its other side or be culled by the other test: a few hundred pixels of an image (1311 on
    # the slivers of 81, 2.2%), never a broken one.
    data = json.loads(path.read_text(encoding="utf-8"))
    reference = render(parse_scene(data))
    lab.load(data)
    result, _ = compare_maps(reference.image, lab.snapshot(), reference.coverage_id())
    record_property(FIGURES_KEY, json.dumps({"scene": path.stem, **result.to_dict()}))
    print(f"{path.stem}: {result.summary()}")
    assert result.matching_fraction >= 0.97, f"{path.stem}: {result.summary()}"


def big_scene() -> dict[str, Any]:
    """About 100k triangles: a sphere of 316 slices and 160 stacks (2 * 316 * 159 = 100,488), 3 lights."""
    return {
        "format": "lightlab-scene/1",
        "title": "100k triangles",
        "viewport": {"width": 256, "height": 256},
        "camera": {"eye": [0, 0, 3.2]},
        "lights": [
            {"position": [2, 2, 3, 1], "specular": [1, 1, 1, 1]},
            {"position": [-1, 0.5, 1, 0], "diffuse": [0.2, 0.3, 0.6, 1]},
            {"position": [0, 3, 0, 1], "spot_direction": [0, -1, 0], "spot_cutoff": 40, "spot_exponent": 8,
             "diffuse": [0.5, 0.5, 0.5, 1]},
        ],
        "objects": [{"mesh": {"primitive": "sphere", "slices": 316, "stacks": 160},
                     "material": {"diffuse": [0.3, 0.5, 0.8, 1], "specular": [1, 1, 1, 1], "shininess": 30}}],
    }


def drag(lab: LabPage, data_path: str, steps: int = 12) -> None:
    """Drag the slider bound to `data_path` from its left end to its right end with the mouse."""
    slider = lab.page.locator(f'input[type="range"][data-path="{data_path}"]')
    slider.scroll_into_view_if_needed()
    box = slider.bounding_box()
    assert box is not None, data_path
    y = box["y"] + box["height"] / 2
    lab.page.mouse.move(box["x"] + 2, y)
    lab.page.mouse.down()
    for k in range(1, steps + 1):  # the last step goes past the right end: the slider stops at its maximum
        lab.page.mouse.move(box["x"] + 2 + (box["width"] + 16) * k / steps, y)
    lab.page.mouse.up()


def test_dragging_sliders_on_100k_triangles_updates_uniforms_only(lab: LabPage) -> None:
    lab.load(big_scene())
    assert lab.page.evaluate("() => document.querySelector('#stats') !== null")
    before = lab.stats()
    image_before = lab.snapshot()
    drag(lab, "lights.0.position.0")
    drag(lab, "objects.0.material.shininess")
    lab.page.evaluate("() => new Promise((r) => requestAnimationFrame(() => requestAnimationFrame(r)))")
    after = lab.stats()
    scene = lab.page.evaluate("() => window.lightlab.getScene()")
    print(f"slider drags on 100,488 triangles: {after['frames'] - before['frames']:.0f} frames, "
          f"{after['shaderCompiles'] - before['shaderCompiles']:.0f} shader compiles, "
          f"{after['bufferUploads'] - before['bufferUploads']:.0f} buffer uploads, "
          f"{after['uniformUpdates'] - before['uniformUpdates']:.0f} uniform updates")
    assert scene["lights"][0]["position"][0] == 10, "the position slider moved to its right end"
    assert scene["objects"][0]["material"]["shininess"] == 128
    assert after["frames"] >= before["frames"] + 2, "the drags redrew"
    assert after["uniformUpdates"] > before["uniformUpdates"]
    assert after["shaderCompiles"] == before["shaderCompiles"], "a slider recompiled a shader"
    assert after["bufferUploads"] == before["bufferUploads"], "a slider re-uploaded a buffer"
    assert after["bufferBytes"] == before["bufferBytes"]
    assert (lab.snapshot() != image_before).any(), "the picture changed"
