"""The browser app as a student and a test meet it: links, presets, the automation interface, errors.

`/#scene=` and `/?preset=` open scenes; `getScene()` gives the scene with every default filled in,
exactly as pydantic fills it; a bad scene (in a link or through `loadScene`) is named with the
backend's own message and leaves the app usable; the canvas's drawing buffer is the viewport.
"""

from __future__ import annotations

import base64
import json
from pathlib import Path
from typing import Any

import httpx

from lightlab.compare import compare_maps
from lightlab.renderers.reference import render
from lightlab.scene import SceneError, parse_scene

from .conftest import LabPage

ROOT = Path(__file__).resolve().parents[2]
VECTORS = ROOT / "tests" / "vectors" / "bad-scenes.json"

SMALL = {
    "format": "lightlab-scene/1",
    "title": "A link's scene",
    "viewport": {"width": 96, "height": 64},
    "lights": [{"position": [1, 2, 3, 1]}, {"diffuse": [0.2, 0.1, 0.4, 1]}],
    "objects": [{"mesh": {"primitive": "torus", "sides": 10, "rings": 20}, "transform": [{"rotate": [50, 1, 0, 0]}],
                 "material": {"specular": [1, 1, 1, 1], "shininess": 12}}],
}


def link(scene: Any) -> str:
    raw = json.dumps(scene).encode("utf-8")
    return "/#scene=" + base64.urlsafe_b64encode(raw).decode("ascii").rstrip("=")


def python_error(scene: Any) -> str:
    try:
        parse_scene(scene if isinstance(scene, dict) else json.dumps(scene))
    except SceneError as exc:
        return str(exc)
    raise AssertionError("the scene is valid")


def test_a_scene_link_opens_with_defaults_filled_in_as_the_backend_fills_them(lab: LabPage) -> None:
    lab.open(link(SMALL))
    got = lab.page.evaluate("() => window.lightlab.getScene()")
    assert got == parse_scene(SMALL).model_dump(mode="json")
    assert got["lights"][1]["specular"] == [0, 0, 0, 1]  # GL_LIGHT1's default
    canvas = lab.page.evaluate("""() => { const c = document.getElementById('gl-canvas');
        return [c.width, c.height, c.getBoundingClientRect().width, c.getBoundingClientRect().height]; }""")
    assert canvas == [96, 64, 96, 64], "drawing buffer and CSS size are the viewport's"
    reference = render(parse_scene(SMALL))
    result, _ = compare_maps(reference.image, lab.snapshot(), reference.coverage_id())
    assert result.agree, result.summary()
    assert lab.page.locator("#error").is_hidden()


def test_a_bad_scene_in_a_link_shows_the_backends_message_and_the_app_stays_usable(lab: LabPage) -> None:
    bad = {**SMALL, "lights": [{"spot_cutoff": 95}]}
    lab.open(link(bad))
    error = lab.page.locator("#error")
    assert error.is_visible()
    text = error.inner_text()
    assert "lights[0].spot_cutoff" in text and "must be in [0, 90] or exactly 180 (got 95)" in text
    assert python_error(bad) == "lights[0].spot_cutoff: must be in [0, 90] or exactly 180 (got 95)"
    lab.load(SMALL)  # still usable
    assert lab.page.evaluate("() => window.lightlab.getScene().title") == SMALL["title"]


def test_a_link_that_is_not_base64url_json_is_an_error_too(lab: LabPage) -> None:
    lab.open("/#scene=%%%not-base64")
    assert "not base64url" in lab.page.locator("#error").inner_text()
    lab.open("/#scene=" + base64.urlsafe_b64encode(b'{"format": ').decode().rstrip("="))
    assert "not valid JSON" in lab.page.locator("#error").inner_text()


def test_load_scene_rejects_with_the_backends_messages(lab: LabPage) -> None:
    lab.open()
    vectors = json.loads(VECTORS.read_text(encoding="utf-8"))
    picked = [v for v in vectors if "$number" not in json.dumps(v["scene"])][::12]
    assert len(picked) >= 10
    for v in picked:
        expected = f"{v['path']}: {v['message']}" if v["path"] else v["message"]
        assert lab.load_error(v["scene"]) == expected, v["name"]
    assert lab.load_error({**SMALL, "objects": [{"mesh": {"asset": "no-such-mesh"}}]}).startswith(
        "objects[0].mesh.asset: unknown asset 'no-such-mesh'")


def test_a_preset_link_opens_the_services_preset(lab: LabPage) -> None:
    presets = httpx.get(f"{lab.url}/api/presets").json()["data"]
    assert presets, "the service has presets"
    slug = presets[0]["slug"]
    scene = httpx.get(f"{lab.url}/api/presets/{slug}").json()["scene"]
    lab.open(f"/?preset={slug}")
    assert lab.page.evaluate("() => window.lightlab.getScene()") == parse_scene(scene).model_dump(mode="json")
    lab.page.locator("#scenes").click()
    menu = lab.page.locator("#scenes-dialog button[data-slug]")
    menu.first.wait_for()
    assert menu.count() == len(presets)
    lab.page.keyboard.press("Escape")


def test_assets_come_from_the_mesh_endpoint(lab: LabPage) -> None:
    lab.open()
    scene = {"format": "lightlab-scene/1", "viewport": {"width": 120, "height": 90},
             "camera": {"eye": [0, 1.5, 4]}, "lights": [{}], "objects": [{"mesh": {"asset": "gem"}}]}
    lab.load(scene)
    reference = render(parse_scene(scene))
    result, _ = compare_maps(reference.image, lab.snapshot(), reference.coverage_id())
    assert result.agree, result.summary()
