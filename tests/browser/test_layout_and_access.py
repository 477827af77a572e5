"""The page at a laptop's size and a tablet's, by touch, and for everyone: screenshots at
1280x720 and 820x1180 (written to artifacts/screenshots/), the image and the selected light's
controls in view without scrolling, touch targets, orbit and pinch by touch, the keyboard's focus
always visible, and an axe-core audit with no serious or critical violation on the main page, a
lesson and the compare view.
"""

from __future__ import annotations

import math
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import httpx
import pytest

from .conftest import LabPage

ROOT = Path(__file__).resolve().parents[2]
SHOTS = ROOT / "artifacts" / "screenshots"
AXE = ROOT / "node_modules" / "axe-core" / "axe.min.js"


@pytest.fixture
def sized(chromium: Any, server_url: str) -> Iterator[Any]:
    """A page of its own, whose size a test sets (the shared page keeps its own)."""
    pages: list[Any] = []

    def make(width: int, height: int, suffix: str = "/") -> LabPage:
        page = chromium.new_page()
        pages.append(page)
        page.set_viewport_size({"width": width, "height": height})
        lab = LabPage(page, server_url)
        lab.open(suffix)
        page.evaluate("() => new Promise((r) => requestAnimationFrame(() => requestAnimationFrame(r)))")
        return lab

    yield make
    for page in pages:
        page.close()


def rect(lab: LabPage, selector: str) -> dict[str, float]:
    return dict(lab.page.locator(selector).first.evaluate(
        "(e) => { const r = e.getBoundingClientRect();"
        " return {top: r.top, bottom: r.bottom, left: r.left, right: r.right}; }"))


def lesson_slug() -> str:
    return "spot-exponent-cutoff"


@pytest.mark.parametrize("suffix", ["/", f"/?preset={lesson_slug()}"], ids=["default scene", "a lesson"])
def test_at_1280x720_the_image_and_the_selected_lights_controls_need_no_scrolling(sized: Any, suffix: str) -> None:
    lab = sized(1280, 720, suffix)
    SHOTS.mkdir(parents=True, exist_ok=True)
    name = "lab-1280x720.png" if suffix == "/" else "lesson-1280x720.png"
    lab.page.screenshot(path=str(SHOTS / name))
    assert lab.page.evaluate("() => [window.scrollX, window.scrollY]") == [0, 0]
    assert lab.page.evaluate("() => document.querySelector('.controls').scrollTop") == 0
    canvas = rect(lab, "#gl-canvas")
    assert canvas["top"] >= 0 and canvas["bottom"] <= 720 and canvas["left"] >= 0 and canvas["right"] <= 1280, canvas
    card = rect(lab, "article.light-card.selected")
    assert card["top"] >= 0 and card["bottom"] <= 720, f"the selected light's card ends at {card['bottom']}"
    # every control of it is on the screen, not clipped by its column
    inputs = lab.page.locator("article.light-card.selected input:not([type=radio]), article.light-card.selected select")
    assert inputs.count() > 15
    for n in range(inputs.count()):
        box = inputs.nth(n).bounding_box()
        if box is None:  # a group not shown for this kind of light
            continue
        assert box["y"] >= 0 and box["y"] + box["height"] <= 720, inputs.nth(n).get_attribute("data-path")
    # the image is shown at its own size: the drawing buffer is the viewport, pixel for pixel
    assert lab.page.evaluate("""() => { const c = document.getElementById('gl-canvas');
        return [c.width, c.height, c.getBoundingClientRect().width]; }""") == [512, 512, 512]


class Fingers:
    """Real touches through Chromium's input pipeline (they become pointer events of type touch)."""

    def __init__(self, lab: LabPage) -> None:
        self.page = lab.page
        self.cdp = lab.page.context.new_cdp_session(lab.page)

    def __call__(self, kind: str, points: list[tuple[float, float]]) -> None:
        self.cdp.send("Input.dispatchTouchEvent", {"type": kind, "touchPoints": [
            {"x": x, "y": y, "id": n, "radiusX": 4, "radiusY": 4, "force": 1} for n, (x, y) in enumerate(points)]})
        # a frame between touches, as real fingers take: a busy machine must not merge a gesture away
        self.page.evaluate("() => new Promise((r) => requestAnimationFrame(() => r()))")


def camera_distance(lab: LabPage) -> float:
    camera = lab.page.evaluate("() => window.lightlab.getScene().camera")
    return math.dist(camera["eye"], camera["center"])


def test_at_820x1180_a_tablet_held_upright_everything_works_by_touch(sized: Any) -> None:
    lab = sized(820, 1180)
    SHOTS.mkdir(parents=True, exist_ok=True)
    lab.page.screenshot(path=str(SHOTS / "lab-820x1180.png"))
    lab.page.screenshot(path=str(SHOTS / "lab-820x1180-full.png"), full_page=True)
    canvas = rect(lab, "#gl-canvas")
    assert canvas["left"] >= 0 and canvas["right"] <= 820 and canvas["bottom"] <= 1180
    assert lab.page.evaluate("() => document.documentElement.scrollWidth") <= 820, "nothing sticks out sideways"

    # targets a finger can hit: buttons, menus, boxes and the switches' segments are 40 px or more
    card = "article.light-card.selected"
    targets = lab.page.locator(f"{card} button, {card} select, {card} input[type=number], {card} .segments label")
    small = []
    for n in range(targets.count()):
        box = targets.nth(n).bounding_box()
        if box is not None and box["height"] < 40:
            small.append((targets.nth(n).evaluate("(e) => e.outerHTML.slice(0, 80)"), box["height"]))
    assert not small, small

    touch = Fingers(lab)
    # a tap switches a light off and on (scrolled up from under the image, which stays at the top)
    switch = lab.page.locator('input[type=checkbox][data-path="lights.0.enabled"]')
    switch.evaluate("(e) => e.scrollIntoView({ block: 'end' })")
    box = switch.bounding_box()
    assert box is not None
    for expected in (False, True):
        x, y = box["x"] + box["width"] / 2, box["y"] + box["height"] / 2
        touch("touchStart", [(x, y)])
        touch("touchEnd", [])
        lab.page.wait_for_function(f"() => window.lightlab.getScene().lights[0].enabled === {str(expected).lower()}")

    # one finger orbits, two fingers pinch to zoom
    view = lab.page.locator("#view").bounding_box()
    assert view is not None
    cx, cy = view["x"] + view["width"] / 2, view["y"] + view["height"] / 2
    eye = lab.page.evaluate("() => window.lightlab.getScene().camera.eye")
    touch("touchStart", [(cx, cy)])
    for n in range(1, 6):
        touch("touchMove", [(cx + 12 * n, cy)])
    touch("touchEnd", [])
    assert lab.page.evaluate("() => window.lightlab.getScene().camera.eye") != eye
    before = camera_distance(lab)
    lab.page.evaluate("""() => { window.__pointers = []; for (const t of ['pointerdown', 'pointerup', 'pointercancel'])
        document.getElementById('view').addEventListener(t, (e) => window.__pointers.push(`${t} ${e.pointerId}`)); }""")
    # one finger, then the second, as a hand does; each waits until the page has its pointer, so that a
    # busy machine cannot hand the second finger to Chromium before the first one's touch is settled
    downs = "(n) => window.__pointers.filter((p) => p.startsWith('pointerdown')).length >= n"
    touch("touchStart", [(cx - 40, cy)])
    lab.page.wait_for_function(downs, arg=1, timeout=10_000)
    touch("touchStart", [(cx - 40, cy), (cx + 40, cy)])
    lab.page.wait_for_function(downs, arg=2, timeout=10_000)
    for n in range(1, 6):
        touch("touchMove", [(cx - 40 - 16 * n, cy), (cx + 40 + 16 * n, cy)])
    touch("touchEnd", [])
    assert camera_distance(lab) < before * 0.7, ("spreading two fingers zooms in",
                                                 lab.page.evaluate("() => window.__pointers"))

    # a light selected by a tap opens where the student can see it: below the image, which stays on top
    choose = lab.page.locator('[data-key="select-light-1"]')
    choose.evaluate("(e) => e.scrollIntoView({ block: 'end' })")
    box = choose.bounding_box()
    assert box is not None
    touch("touchStart", [(box["x"] + box["width"] / 2, box["y"] + box["height"] / 2)])
    touch("touchEnd", [])
    lab.page.locator('article.light-card.selected[data-light="1"]').wait_for()
    lab.page.wait_for_timeout(300)
    stage_bottom = rect(lab, ".stage")["bottom"]
    opened = rect(lab, 'article.light-card.selected[data-light="1"]')
    assert opened["top"] >= stage_bottom - 1, f"the card ({opened['top']}) is under the image (to {stage_bottom})"
    # the object list's buttons and check boxes are finger-sized too
    rows = lab.page.locator(".object-row button, .object-row input[type=checkbox]")
    sizes = [rows.nth(n).bounding_box() for n in range(rows.count())]
    assert all(b is not None and b["height"] >= 28 and b["width"] >= 28 for b in sizes), sizes
    lab.page.screenshot(path=str(SHOTS / "lab-820x1180-after-touch.png"))


def inject_axe(target: Any) -> None:
    """axe-core into a page or frame, evaluated through the DevTools protocol: the page's
    Content-Security-Policy (its own scripts only) refuses a script tag that a test adds."""
    target.evaluate(AXE.read_text() + "\n;0")


def axe_violations(lab: LabPage) -> list[dict[str, Any]]:
    inject_axe(lab.page)
    found = lab.page.evaluate("""async () => {
        const r = await axe.run(document, { resultTypes: ['violations'] });
        return r.violations.map((v) => ({ id: v.id, impact: v.impact, help: v.help,
            nodes: v.nodes.slice(0, 5).map((n) => n.target.join(' ')) })); }""")
    return [v for v in found if v["impact"] in ("serious", "critical")]


def test_axe_finds_nothing_serious_on_the_main_page(sized: Any) -> None:
    lab = sized(1280, 900)
    assert axe_violations(lab) == []
    lab.page.locator("#tab-code").click()
    lab.page.locator("ol.listing li").first.wait_for(timeout=30_000)
    lab.page.screenshot(path=str(SHOTS / "code-1280x900.png"))
    assert axe_violations(lab) == [], "the OpenGL code"
    # the equation at a vertex, and the views of the pipeline with their captions
    box = lab.page.locator("#view").bounding_box()
    assert box is not None
    lab.page.mouse.click(box["x"] + box["width"] * 0.35, box["y"] + box["height"] * 0.45)
    # from the code, a click says where the table is rather than taking the code away
    lab.page.locator("#tab-code[aria-selected='true']").wait_for()
    lab.page.locator("#tab-probe").click()
    lab.page.locator("table.probe-table").wait_for(timeout=30_000)
    assert axe_violations(lab) == [], "the probe"
    for mode in ["depth", "observer"]:
        lab.page.locator("#view-mode").select_option(mode)
        lab.page.wait_for_function("(m) => document.getElementById('view-canvas').dataset.mode === m", arg=mode)
        lab.page.screenshot(path=str(SHOTS / f"view-{mode}-1280x900.png"))
        assert axe_violations(lab) == [], mode


def test_axe_finds_nothing_serious_on_a_lesson(sized: Any, server_url: str) -> None:
    slug = lesson_slug()
    assert httpx.get(f"{server_url}/api/presets/{slug}").status_code == 200
    lab = sized(1280, 900, f"/?preset={slug}")
    lab.page.locator("#scenes").click()
    lab.page.locator("#scenes-dialog button[data-slug]").first.wait_for()
    assert axe_violations(lab) == [], "the scenes menu open"
    lab.page.keyboard.press("Escape")
    assert axe_violations(lab) == []


def test_axe_finds_nothing_serious_on_the_compare_view(sized: Any) -> None:
    lab = sized(1280, 900)
    lab.page.locator("#open-compare").click()
    lab.page.locator("#compare-refresh").click()
    lab.page.wait_for_function("() => document.getElementById('compare').dataset.state === 'done'", timeout=60_000)
    lab.page.screenshot(path=str(SHOTS / "compare-1280x900.png"), full_page=True)
    assert axe_violations(lab) == []


def test_the_keyboard_reaches_the_controls_in_order_and_its_focus_is_always_visible(sized: Any) -> None:
    lab = sized(1280, 720)
    seen: list[str] = []
    for _ in range(70):
        lab.page.keyboard.press("Tab")
        info = lab.page.evaluate("""() => {
            const e = document.activeElement;
            // a radio button is drawn by the segment after it: its outline shows the focus
            const shown = e.matches('.segments input') ? e.nextElementSibling : e;
            const s = getComputedStyle(shown);
            const r = shown.getBoundingClientRect();
            return { id: e.id || e.dataset.path || e.textContent.trim().slice(0, 20), outline: s.outlineStyle,
                     width: parseFloat(s.outlineWidth), visible: r.width > 0 && r.height > 0 }; }""")
        assert info["visible"], info
        assert info["outline"] != "none" and info["width"] >= 2, info
        seen.append(info["id"])
    order = [s for s in seen if s in ("scenes", "undo", "view", "show-gizmos") or s.startswith("lights.0")]
    assert order.index("scenes") < order.index("view") < order.index("show-gizmos"), order
    assert any(s.startswith("lights.0") for s in order), "the keyboard gets to the first light's controls"
