"""The lab embedded in another page (`?embed=1`), talking to its host with postMessage.

The host is a page of another origin (a second loopback server, written by the test): it embeds an
exercise and a preset in a 640x480 iframe and drives them. The lab posts `lightlab:ready` once
drawn, `lightlab:state` after each change (through `lightlab:setScene` or a control in the frame)
and in answer to `lightlab:getState`, `lightlab:checked` after each check, and `lightlab:error` for
what it refuses (a locked or invalid scene); it answers its parent only. The example host page
(frontend/public/embed-example.html) is served at /embed-example.html and does the same by its
buttons.
"""

from __future__ import annotations

import json
import threading
import time
import urllib.parse
from collections.abc import Iterator
from functools import partial
from http.server import SimpleHTTPRequestHandler, ThreadingHTTPServer
from pathlib import Path
from typing import Any

import httpx
import pytest

from .test_layout_and_access import SHOTS, inject_axe

TOKEN = "browser-test-token"  # the conftest's service's instructor token (conftest._make_app)
PATH = "objects.0.material.shininess"
SCENE: dict[str, Any] = {
    "format": "lightlab-scene/1", "title": "Embedded highlight", "description": "One light on a shiny sphere.",
    "viewport": {"width": 160, "height": 120}, "camera": {"eye": [0, 0.4, 3.2]},
    "lights": [{"position": [2, 2, 3, 1], "diffuse": [0.8, 0.8, 0.8, 1], "specular": [1, 1, 1, 1]}],
    "objects": [{"mesh": {"primitive": "sphere", "slices": 32, "stacks": 16},
                 "material": {"diffuse": [0.3, 0.5, 0.9, 1], "specular": [0.9, 0.9, 0.9, 1], "shininess": 10}}],
}
HOST = """<!doctype html>
<html lang="en"><head><meta charset="utf-8"><title>A host page</title></head>
<body style="margin: 0">
<iframe id="lab" title="Lighting Lab" width="640" height="480" style="border: 0; display: block"></iframe>
<script>
  window.received = [];
  const frame = document.getElementById('lab');
  frame.src = new URLSearchParams(location.search).get('src');
  window.addEventListener('message', (e) => { if (e.source === frame.contentWindow) window.received.push(e.data); });
  window.send = (m) => frame.contentWindow.postMessage(m, '*');
</script>
</body></html>
"""


@pytest.fixture(scope="module")
def host_url(tmp_path_factory: pytest.TempPathFactory) -> Iterator[str]:
    """A loopback server of its own (another origin than the lab's) serving the host page."""
    root: Path = tmp_path_factory.mktemp("embed-host")
    (root / "host.html").write_text(HOST, encoding="utf-8")

    class Quiet(SimpleHTTPRequestHandler):
        def log_message(self, format: str, *args: Any) -> None:
            pass

    server = ThreadingHTTPServer(("127.0.0.1", 0), partial(Quiet, directory=str(root)))
    thread = threading.Thread(target=server.serve_forever, name="embed-host", daemon=True)
    thread.start()
    try:
        yield f"http://127.0.0.1:{server.server_address[1]}"
    finally:
        server.shutdown()
        server.server_close()


@pytest.fixture(scope="module")
def exercise(server_url: str) -> str:
    """An exercise (made through the API: the page's authoring is test_exercise_flow's): its slug."""
    target = json.loads(json.dumps(SCENE))
    target["objects"][0]["material"]["shininess"] = 80
    slug = "embedded-highlight"
    answer = httpx.post(f"{server_url}/api/exercises", headers={"Authorization": f"Bearer {TOKEN}"}, timeout=60, json={
        "slug": slug, "title": "Make the highlight small", "description": "Find the exponent.", "author": "Ada",
        "start_scene": SCENE, "target_scene": target, "unlocked": [PATH], "hints": {},
        "tolerance": {"max_channel_diff": 8, "min_matching": 0.99}})
    assert answer.status_code == 201, answer.text
    return slug


class Host:
    """The host page in a tab of its own, with the lab in its iframe."""

    def __init__(self, page: Any) -> None:
        self.page = page

    def received(self) -> list[dict[str, Any]]:
        return list(self.page.evaluate("() => window.received"))

    def wait(self, predicate: str, timeout: int = 60_000) -> dict[str, Any]:
        """The first message since `since` for which `predicate` (JS, of message `m`) holds."""
        handle = self.page.wait_for_function(
            f"() => window.received.slice(window.since ?? 0).find((m) => {predicate}) ?? null", timeout=timeout)
        return dict(handle.json_value())

    def mark(self) -> None:
        """Later waits look only at messages from now on."""
        self.page.evaluate("() => { window.since = window.received.length; }")

    def send(self, message: dict[str, Any]) -> None:
        self.page.evaluate("(m) => window.send(m)", message)

    @property
    def frame(self) -> Any:
        frame = self.page.frame(name="lab") or next(f for f in self.page.frames if f != self.page.main_frame)
        return frame


@pytest.fixture
def host(chromium: Any, host_url: str, server_url: str) -> Iterator[Any]:
    pages: list[Any] = []

    def make(lab_suffix: str) -> Host:
        page = chromium.new_page()
        pages.append(page)
        page.set_viewport_size({"width": 1100, "height": 820})
        page.goto(f"{host_url}/host.html?src={urllib.parse.quote(server_url + lab_suffix, safe='')}")
        return Host(page)

    yield make
    for page in pages:
        page.close()


def frame_axe(frame: Any) -> list[dict[str, Any]]:
    inject_axe(frame)
    found = frame.evaluate("""async () => {
        const r = await axe.run(document, { resultTypes: ['violations'] });
        return r.violations.map((v) => ({ id: v.id, impact: v.impact, help: v.help,
            nodes: v.nodes.slice(0, 5).map((n) => n.target.join(' ')) })); }""")
    return [v for v in found if v["impact"] in ("serious", "critical")]


def fits(host: Host, width: int, height: int, selectors: list[str]) -> None:
    """Nothing runs off the frame sideways, and each of `selectors` is inside it without scrolling."""
    frame = host.frame
    host.page.evaluate("([w, h]) => { const f = document.getElementById('lab'); f.width = w; f.height = h; }",
                       [width, height])
    frame.wait_for_function("([w, h]) => innerWidth === w && innerHeight === h", arg=[width, height])
    frame.evaluate("() => new Promise((r) => requestAnimationFrame(() => requestAnimationFrame(r)))")
    assert frame.evaluate("() => document.documentElement.scrollWidth") <= width, "no sideways scrolling"
    for selector in selectors:
        r = frame.locator(selector).first.evaluate(
            "(e) => { const b = e.getBoundingClientRect(); return [b.left, b.top, b.right, b.bottom]; }")
        assert r[0] >= 0 and r[1] >= 0 and r[2] <= width + 0.5 and r[3] <= height + 0.5, (selector, r, width, height)


def test_an_embedded_exercise_posts_ready_state_and_checks_and_is_driven_by_its_host(
        host: Any, exercise: str) -> None:
    h = host(f"/?embed=1&exercise={exercise}")
    h.wait("m.type === 'lightlab:ready'")
    frame = h.frame
    # only the canvas and what the exercise needs: no header, no lesson, no code tab
    assert not frame.locator("header.top").is_visible()
    assert not frame.locator("#tab-code").is_visible()
    for shown in ("#exercise-target-image", "#gl-canvas", "#exercise-check", f'input[type=number][data-path="{PATH}"]'):
        assert frame.locator(shown).is_visible(), shown

    # getState is answered with the scene
    h.mark()
    h.send({"type": "lightlab:getState"})
    state = h.wait("m.type === 'lightlab:state'")
    assert state["scene"]["objects"][0]["material"]["shininess"] == 10
    assert state["scene"]["title"] == "Embedded highlight"

    # setScene changes the iframe's scene (an unlocked value): a state follows, and getState agrees
    wrong = json.loads(json.dumps(SCENE))
    wrong["objects"][0]["material"]["shininess"] = 30
    h.mark()
    h.send({"type": "lightlab:setScene", "scene": wrong})
    state = h.wait("m.type === 'lightlab:state'")
    assert state["scene"]["objects"][0]["material"]["shininess"] == 30
    h.mark()
    h.send({"type": "lightlab:getState"})
    assert h.wait("m.type === 'lightlab:state'")["scene"]["objects"][0]["material"]["shininess"] == 30
    assert frame.evaluate("() => window.lightlab.getScene().objects[0].material.shininess") == 30

    # a locked change and an invalid scene are refused with an error naming the path; nothing changes
    for bad, words in (({**SCENE, "lights": [{**SCENE["lights"][0], "diffuse": [1, 0, 0, 1]}]},
                        ["lights.0.diffuse", "locked in this exercise", PATH]),
                       ({**SCENE, "viewport": {"width": -4, "height": 120}}, ["viewport"]),
                       ("not a scene", ["needs a scene"])):
        h.mark()
        h.send({"type": "lightlab:setScene", "scene": bad})
        error = h.wait("m.type === 'lightlab:error'")
        assert all(w in error["message"] for w in words), error
    h.mark()
    h.send({"type": "lightlab:noSuchThing"})
    assert "lightlab:noSuchThing" in h.wait("m.type === 'lightlab:error'")["message"]
    assert frame.evaluate("() => window.lightlab.getScene().objects[0].material.shininess") == 30

    # a change through a control in the iframe is posted too
    h.mark()
    box = frame.locator(f'input[type=number][data-path="{PATH}"]')
    box.fill("80")
    box.press("Tab")
    state = h.wait("m.type === 'lightlab:state' && m.scene.objects[0].material.shininess === 80")
    assert state["scene"]["lights"][0]["diffuse"] == [0.8, 0.8, 0.8, 1]

    # a check in the iframe: lightlab:checked with the verdict and its message
    frame.locator("#student-name").fill("Lin")
    h.mark()
    frame.locator("#exercise-check").click()
    checked = h.wait("m.type === 'lightlab:checked'", timeout=120_000)
    assert checked["passed"] is True and checked["message"], checked
    h.send({"type": "lightlab:setScene", "scene": wrong})
    h.wait("m.type === 'lightlab:state' && m.scene.objects[0].material.shininess === 30")
    h.mark()
    frame.locator("#exercise-check").click()
    checked = h.wait("m.type === 'lightlab:checked'", timeout=120_000)
    assert checked["passed"] is False and "GL_SHININESS" in checked["message"], checked

    # only its parent is answered: a message from the frame's own window is not
    count = len(h.received())
    frame.evaluate("() => window.postMessage({ type: 'lightlab:getState' }, '*')")
    time.sleep(0.5)
    assert len(h.received()) == count
    # what went to the host is these messages only, with nothing of an instructor's in them
    sent = h.received()
    assert {m["type"] for m in sent} <= {"lightlab:ready", "lightlab:state", "lightlab:checked", "lightlab:error"}
    assert TOKEN not in json.dumps(sent) and "token" not in json.dumps(sent).lower()

    # it fits a 640x480 frame and a larger one; no serious accessibility violation
    SHOTS.mkdir(parents=True, exist_ok=True)
    for width, height in ((640, 480), (1024, 768)):
        fits(h, width, height, ["#exercise-target-image", "#gl-canvas", "#exercise-check",
                                f'input[type=number][data-path="{PATH}"]'])
        h.page.screenshot(path=str(SHOTS / f"embed-exercise-{width}x{height}.png"),
                          clip={"x": 0, "y": 0, "width": width, "height": height})
    assert frame_axe(frame) == []


def test_an_embedded_preset_shows_the_canvas_and_its_controls_and_answers_its_host(host: Any) -> None:
    h = host("/?embed=1&preset=shininess-specular")
    h.wait("m.type === 'lightlab:ready'")
    frame = h.frame
    assert not frame.locator("header.top").is_visible()
    assert not frame.locator("#lesson").is_visible()
    assert frame.locator("#gl-canvas").is_visible() and frame.locator("#panels").is_visible()
    h.mark()
    h.send({"type": "lightlab:getState"})
    scene = h.wait("m.type === 'lightlab:state'")["scene"]
    scene["lights"][0]["diffuse"] = [1, 0, 0, 1]
    h.mark()
    h.send({"type": "lightlab:setScene", "scene": scene})
    assert h.wait("m.type === 'lightlab:state'")["scene"]["lights"][0]["diffuse"] == [1, 0, 0, 1]
    h.mark()
    h.send({"type": "lightlab:getState"})
    assert h.wait("m.type === 'lightlab:state'")["scene"]["lights"][0]["diffuse"] == [1, 0, 0, 1]
    # nothing is locked in a preset: a control in the frame changes anything, and it is posted
    h.mark()
    frame.locator('input[type=number][data-path="lights.0.diffuse.1"]').fill("0.5")
    frame.locator('input[type=number][data-path="lights.0.diffuse.1"]').press("Tab")
    assert h.wait("m.type === 'lightlab:state' && m.scene.lights[0].diffuse[1] === 0.5")
    for width, height in ((640, 480), (1024, 768)):
        fits(h, width, height, ["#gl-canvas"])
        h.page.screenshot(path=str(SHOTS / f"embed-preset-{width}x{height}.png"),
                          clip={"x": 0, "y": 0, "width": width, "height": height})
    assert frame_axe(frame) == []


def test_the_example_host_page_is_served_logs_the_messages_and_gets_and_sets_the_scene(
        chromium: Any, server_url: str) -> None:
    assert httpx.get(f"{server_url}/embed-example.html").status_code == 200
    page = chromium.new_page()
    try:
        page.goto(f"{server_url}/embed-example.html")
        log = page.locator("#log")
        log.locator("li", has_text="lightlab:ready").wait_for(timeout=60_000)
        # on ready it asks for the state itself; the button asks again
        states = log.locator("li", has_text="lightlab:state")
        states.first.wait_for(timeout=30_000)
        page.locator("#get-state").click()
        states.nth(1).wait_for(timeout=30_000)
        scene = json.loads(page.locator("#scene").input_value())
        assert scene["format"] == "lightlab-scene/1"
        scene["title"] = "Set by the host"
        page.locator("#scene").fill(json.dumps(scene))
        page.locator("#set-scene").click()
        log.locator("li", has_text="Set by the host").wait_for(timeout=30_000)
        frame = next(f for f in page.frames if f != page.main_frame)
        assert frame.evaluate("() => window.lightlab.getScene().title") == "Set by the host"
        page.locator("#scene").fill("{ not json")
        page.locator("#set-scene").click()
        log.locator("li.error", has_text="not JSON").wait_for()
        # an address that would run script in the example page's own origin is refused, never loaded
        page.goto(f"{server_url}/embed-example.html?src=javascript:document.title='owned'")
        log.locator("li.error", has_text="only http: and https:").wait_for(timeout=30_000)
        assert page.title() != "owned"
        assert (page.locator("#lab").get_attribute("src") or "") == ""
    finally:
        page.close()
