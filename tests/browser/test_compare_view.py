"""The page's "Compare with reference" view and the lesson text, as a student meets them.

The view shows the canvas (its drawing buffer), the service's render of the same scene and the diff
heatmap side by side at one pixel size, with the verdict and figures; it compares on Refresh
only, turns stale when the scene changes, and shows the service's own message when it refuses (the
opengl renderer and `per_fragment_lighting`) or cannot be reached. A preset's description is shown
near the title.
"""

from __future__ import annotations

import json
from typing import Any

import httpx
import pytest

from lightlab.compare import png_bytes

from .conftest import LabPage, pick_preset

SCENE: dict[str, Any] = {
    "format": "lightlab-scene/1",
    "title": "Compare me",
    "viewport": {"width": 120, "height": 90},
    "camera": {"eye": [0, 0.6, 3.2]},
    "lights": [{"position": [1, 2, 3, 1], "specular": [1, 1, 1, 1]}],
    "objects": [{"mesh": {"primitive": "sphere", "slices": 20, "stacks": 10},
                 "material": {"diffuse": [0.8, 0.3, 0.2, 1], "specular": [1, 1, 1, 1], "shininess": 30}}],
}
PER_FRAGMENT = {**SCENE, "title": "Phong", "per_fragment_lighting": True}
FIGURES = ["matching", "inside", "max", "mae", "psnr", "differing"]
IMAGES = ["canvas", "server", "heatmap"]


def state(lab: LabPage) -> str:
    return str(lab.page.evaluate("() => document.getElementById('compare').dataset.state"))


def open_view(lab: LabPage) -> None:
    lab.page.click("#open-compare")
    assert lab.page.locator("#compare").evaluate("(d) => d.open") is True
    assert lab.page.locator("#compare-refresh").is_visible()


def refresh(lab: LabPage, until: str = "done") -> None:
    lab.page.click("#compare-refresh")
    lab.page.wait_for_function(
        "() => ['done', 'error'].includes(document.getElementById('compare').dataset.state)", timeout=60_000)
    assert state(lab) == until, lab.page.locator("#compare").inner_text()


def images(lab: LabPage) -> dict[str, dict[str, Any]]:
    """Each image of the view: whether it is loaded, its natural and its shown size."""
    return {key: dict(lab.page.locator(f"#compare img[data-image={key}]").evaluate(
        """(img) => ({ complete: img.complete, naturalWidth: img.naturalWidth, naturalHeight: img.naturalHeight,
                       width: img.getBoundingClientRect().width, height: img.getBoundingClientRect().height,
                       rendering: getComputedStyle(img).imageRendering })""")) for key in IMAGES}


def figures(lab: LabPage) -> dict[str, str]:
    rows = lab.page.locator("#compare-figures tr")
    return {rows.nth(i).get_attribute("data-figure") or "": rows.nth(i).locator("td.value").inner_text()
            for i in range(rows.count())}


def test_refresh_shows_the_three_images_the_verdict_and_the_figures(lab: LabPage) -> None:
    lab.open()
    lab.load(SCENE)
    open_view(lab)
    assert state(lab) == "empty"
    assert lab.page.locator("#compare .compare-result").is_hidden(), "nothing is compared before Refresh"
    refresh(lab)

    shown = images(lab)
    for key, img in shown.items():
        assert img["complete"] and (img["naturalWidth"], img["naturalHeight"]) == (120, 90), key
        assert img["rendering"] == "pixelated", key
    sizes = {(img["width"], img["height"]) for img in shown.values()}
    assert len(sizes) == 1, f"the three images are shown at one pixel size: {sizes}"
    width, height = sizes.pop()
    assert width / 120 == height / 90 and width >= 120, "small scenes are magnified by a whole factor"
    captions = lab.page.locator("#compare figcaption .label").all_inner_texts()
    assert captions == ["Canvas: WebGL2 in this browser", "Service: the reference renderer", "Differences: heatmap"]

    verdict = lab.page.locator("#compare-verdict")
    assert verdict.locator(".badge").inner_text().lower() == "agree"
    assert "the same image" in verdict.inner_text()
    got = figures(lab)
    assert list(got) == FIGURES
    assert got["inside"] == "0"
    assert got["matching"].endswith("%") and float(got["matching"].rstrip("%")) >= 99.9
    assert got["max"].endswith("/ 255") and got["mae"].endswith("/ 255")
    assert got["psnr"].endswith("dB") or got["psnr"].startswith("∞")
    legend = lab.page.locator("#compare .legend").inner_text()
    for words in ("dark blue", "cyan", "on an edge", "inside a triangle"):
        assert words in legend
    assert lab.page.locator("#compare .compare-error").is_hidden()


def test_the_canvas_image_is_the_snapshot_and_the_figures_are_the_services(lab: LabPage) -> None:
    lab.open()
    lab.load(SCENE)
    open_view(lab)
    refresh(lab)
    canvas_src = lab.page.locator("#compare img[data-image=canvas]").get_attribute("src")
    assert canvas_src == lab.page.evaluate("() => window.lightlab.snapshot()")
    png = lab.snapshot()
    answer = httpx.post(f"{lab.url}/api/compare", data={"scene": json.dumps(SCENE)},
                        files={"image": ("canvas.png", png_bytes(png), "image/png")}).json()
    got = figures(lab)
    assert got["inside"] == str(answer["non_matching_inside"])
    assert got["max"] == f"{answer['max_channel_difference']} / 255"
    assert got["mae"] == f"{answer['mean_absolute_error']:.3f} / 255"


def test_a_scene_change_marks_the_comparison_stale_without_sending_anything(lab: LabPage) -> None:
    lab.open()
    lab.load(SCENE)
    open_view(lab)
    refresh(lab)
    sent: list[str] = []
    lab.page.on("request", lambda r: sent.append(r.url) if "/api/" in r.url else None)
    for value in ("0.5", "0.6", "0.7"):  # a slider on the move
        lab.page.locator("input[type=number][data-path='lights.0.diffuse.0']").fill(value)
    assert state(lab) == "stale"
    assert "scene changed" in lab.page.locator("#compare .compare-status").inner_text()
    lab.page.wait_for_timeout(300)
    assert sent == [], "no comparison while the scene changes"
    refresh(lab)
    assert lab.page.locator("#compare .compare-status").inner_text() == "Up to date."
    assert lab.page.locator("#compare-verdict .badge").inner_text().lower() == "agree"


def test_against_the_opengl_renderer(lab: LabPage) -> None:
    lab.open()
    lab.load(SCENE)
    open_view(lab)
    lab.page.select_option("#compare-renderer", "opengl")
    assert lab.page.locator("#compare .compare-limit").is_hidden()
    refresh(lab)
    assert lab.page.locator("#compare figcaption .label").nth(1).inner_text() == "Service: the opengl renderer (Mesa)"
    assert lab.page.locator("#compare-verdict .badge").inner_text().lower() == "agree"


def test_opengl_refuses_per_fragment_lighting_with_the_services_message(lab: LabPage) -> None:
    lab.open()
    lab.load(PER_FRAGMENT)
    open_view(lab)
    lab.page.select_option("#compare-renderer", "opengl")
    assert "per_fragment_lighting" in lab.page.locator("#compare .compare-limit").inner_text()
    refresh(lab, until="error")
    error = lab.page.locator("#compare .compare-error")
    assert error.is_visible()
    text = error.inner_text()
    assert "per_fragment_lighting: is the lab's extension, not OpenGL" in text
    assert "HTTP 422" in text
    assert lab.page.locator("#compare .compare-result").is_hidden()
    lab.page.select_option("#compare-renderer", "reference")  # the reference renderer draws it
    refresh(lab)
    assert error.is_hidden()
    assert lab.page.locator("#compare-verdict .badge").inner_text().lower() == "agree"


def test_a_service_that_cannot_be_reached_is_named(lab: LabPage) -> None:
    lab.open()
    lab.load(SCENE)
    open_view(lab)
    lab.page.route("**/api/compare", lambda route: route.abort())
    try:
        refresh(lab, until="error")
    finally:
        lab.page.unroute("**/api/compare")
    text = lab.page.locator("#compare .compare-error").inner_text()
    assert "No answer from the lab's service" in text and "cannot be reached" in text


@pytest.fixture(scope="module")
def preset(lab: LabPage) -> dict[str, Any]:
    presets = httpx.get(f"{lab.url}/api/presets").json()["data"]
    with_text = [p for p in presets if p.get("description")]
    assert with_text, "the lessons have descriptions"
    return dict(httpx.get(f"{lab.url}/api/presets/{with_text[0]['slug']}").json())


def test_a_presets_lesson_text_is_shown_near_the_title(lab: LabPage, preset: dict[str, Any]) -> None:
    lab.open(f"/?preset={preset['slug']}")
    lesson = lab.page.locator("#scene-description")
    assert lesson.is_visible()
    assert lesson.inner_text() == preset["description"]
    # it stays while the student changes the scene
    lab.page.locator("input[type=number][data-path='lights.0.diffuse.0']").fill("0.4")
    assert lesson.inner_text() == preset["description"]
    # another scene has its own description, or none
    lab.load({**SCENE, "description": "Look at the highlight."})
    assert lesson.inner_text() == "Look at the highlight."
    lab.load(SCENE)
    assert lesson.is_hidden()
    assert "no lesson text" in lab.page.locator("#lesson").inner_text()


def test_picking_a_preset_from_the_menu_shows_its_lesson_text(lab: LabPage, preset: dict[str, Any]) -> None:
    lab.open()
    assert lab.page.locator("#scene-description").is_hidden()
    pick_preset(lab, preset["slug"])
    lab.page.wait_for_function("(t) => document.getElementById('scene-description').innerText === t",  # paragraphs
                               arg=preset["description"], timeout=30_000)
    assert lab.page.locator("#scene-description").is_visible()
