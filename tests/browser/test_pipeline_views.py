"""Inside the pipeline, in the page: the equation at a vertex (the probe), each term on its own,
the depth buffer, the object ids with the draw order beside them, the world from outside (the
observer), and per vertex against per pixel (the split). Each view is checked against what it
claims to show: the rendered image, the reference renderer's per-vertex colors, depth and id
buffers, or the image of the same scene drawn another way.
"""

from __future__ import annotations

import base64
import json
import re
from typing import Any

import numpy as np
import pytest
from numpy.typing import NDArray

from lightlab.compare import compare_maps, read_png
from lightlab.lighting import place_lights
from lightlab.meshes import build_mesh
from lightlab.renderers.reference import render, vertex_stage
from lightlab.renderers.result import to_8bit
from lightlab.scene import parse_scene
from lightlab.transforms import compose, view_matrix

from .conftest import LabPage
from .controls import scene, select_light, type_number, wait_for

BALL: dict[str, Any] = {
    "format": "lightlab-scene/1",
    "title": "Probe",
    "viewport": {"width": 160, "height": 120},
    "clear_color": [0, 0, 0, 1],
    "light_model": {"ambient": [0.1, 0.1, 0.1, 1], "local_viewer": True},
    "lights": [
        {"position": [1, 2, 3, 1], "diffuse": [0.5, 0.45, 0.4, 1], "specular": [0.3, 0.3, 0.3, 1],
         "linear_attenuation": 0.05},
        {"position": [-1, 0.5, 1, 0], "diffuse": [0.1, 0.2, 0.35, 1], "specular": [0, 0, 0, 1]},
    ],
    "objects": [{"name": "ball", "mesh": {"primitive": "sphere", "slices": 32, "stacks": 16},
                 "material": {"emission": [0.05, 0.02, 0, 1], "shininess": 12,
                              "specular": [0.4, 0.4, 0.4, 1]}}],
}

# a near cube in front of a far plane, overlapping on screen: the order of drawing matters without GL_DEPTH_TEST
OVERLAP: dict[str, Any] = {
    "format": "lightlab-scene/1",
    "title": "Overlap",
    "viewport": {"width": 160, "height": 120},
    "camera": {"eye": [0, 1, 6], "center": [0, 0, 0]},
    "lights": [{"position": [1, 2, 3, 1]}],
    "objects": [
        {"name": "cube", "mesh": {"primitive": "cube", "size": 1.2}, "transform": [{"translate": [0, 0, 1]}]},
        {"name": "wall", "mesh": {"primitive": "plane", "width": 6, "depth": 6},
         "transform": [{"translate": [0, 0, -1.5]}, {"rotate": [90, 1, 0, 0]}]},
    ],
}


def show(lab: LabPage, mode: str) -> None:
    """Choose what the image shows, and wait until that view is drawn."""
    before = drawn(lab)
    lab.page.locator("#view-mode").select_option(mode)
    lab.page.wait_for_function(
        "([mode, before]) => { const c = document.getElementById('view-canvas');"
        " return c.dataset.mode === mode && Number(c.dataset.drawn) > before; }", arg=[mode, before], timeout=30_000)


def drawn(lab: LabPage) -> int:
    return int(lab.page.evaluate("() => Number(document.getElementById('view-canvas').dataset.drawn || 0)"))


def redrawn(lab: LabPage, before: int) -> None:
    lab.page.wait_for_function("(b) => Number(document.getElementById('view-canvas').dataset.drawn) > b",
                               arg=before, timeout=30_000)


def canvas_image(lab: LabPage, element_id: str) -> NDArray[np.uint8]:
    url = str(lab.page.evaluate(f"() => document.getElementById('{element_id}').toDataURL('image/png')"))
    return read_png(base64.b64decode(url.split(",", 1)[1]))


def view_image(lab: LabPage) -> NDArray[np.uint8]:
    """What the view shows, (H, W, 3) uint8, row 0 at the top."""
    return canvas_image(lab, "view-canvas")


@pytest.fixture
def fresh(lab: LabPage) -> LabPage:
    lab.open()
    return lab


# ---------------------------------------------------------------- the equation at a vertex

def probe_numbers(lab: LabPage) -> dict[str, Any]:
    table = lab.page.locator("table.probe-table")
    table.wait_for(timeout=30_000)
    at = [float(v) for v in (table.get_attribute("data-at") or "").split(",")]
    cells = lab.page.locator("table.probe-table tr", has=lab.page.locator("th", has_text=re.compile("^8-bit$")))
    shown = [int(t) for t in cells.locator("td.value").all_inner_texts()]
    return {"object": int(table.get_attribute("data-object") or -1),
            "vertex": int(table.get_attribute("data-vertex") or -1), "at": at, "bytes": shown}


def reference_vertex_color(data: dict[str, Any], k: int, vertex: int) -> NDArray[np.uint8]:
    """The reference's 8-bit color of one vertex (front side): primary + secondary, clamped."""
    s = parse_scene(data)
    view = view_matrix(s)
    lit = vertex_stage(s, k, build_mesh(s.objects[k].mesh), view, place_lights(s, view))
    primary, secondary = lit.front
    color = np.clip(primary[vertex, :3] + secondary[vertex], 0.0, 1.0)
    return to_8bit(color)


def test_the_probe_gives_the_color_the_image_has_and_the_reference_computes(fresh: LabPage) -> None:
    lab = fresh
    lab.load(BALL)
    box = lab.page.locator("#view").bounding_box()
    assert box is not None
    lab.page.mouse.click(box["x"] + 70, box["y"] + 50)
    numbers = probe_numbers(lab)
    assert numbers["object"] == 0
    assert lab.page.locator("#tab-probe").get_attribute("aria-selected") == "true"
    # the table a screen reader reads: a caption, column headers, one row per term
    assert lab.page.locator("table.probe-table caption").inner_text() == "The lighting equation at this vertex"
    columns = lab.page.locator('table.probe-table thead th[scope="col"]').all_inner_texts()
    assert columns == ["term", "how", "r", "g", "b"]
    rows = lab.page.locator('table.probe-table tbody th[scope="row"]').all_inner_texts()
    for term in ["emission", "global ambient", "attenuation", "spot", "ambient", "diffuse", "specular", "sum",
                 "clamped", "8-bit"]:
        assert term in rows, term
    assert lab.page.locator("table.probe-table tr.light-head").count() == 2
    # its final color is the reference's color of that vertex
    expected = reference_vertex_color(BALL, 0, numbers["vertex"])
    assert np.abs(np.asarray(numbers["bytes"]) - expected).max() <= 1, (numbers, expected)
    # and the rendered pixel at the vertex (smooth shading: the vertex's color, interpolated a fraction of a pixel)
    image = lab.snapshot()
    x, y = numbers["at"]
    pixel = image[int(y), int(x)].astype(int)
    assert np.abs(pixel - np.asarray(numbers["bytes"])).max() <= 4, (pixel, numbers)
    # the vectors at the vertex are drawn over the image
    marks = json.loads(lab.page.locator("#overlay").get_attribute("data-probe") or "[]")
    assert marks[:2] == ["n", "V"] and {"L0", "h0", "L1", "h1"} <= set(marks)


def test_the_probe_follows_the_keyboard_and_every_change(fresh: LabPage) -> None:
    lab = fresh
    lab.load(BALL)
    lab.page.locator("#view").focus()
    lab.page.keyboard.press("p")
    first = probe_numbers(lab)
    for _ in range(3):
        lab.page.keyboard.press("ArrowRight")
    lab.page.wait_for_function("(v) => document.querySelector('table.probe-table').dataset.vertex !== String(v)",
                               arg=first["vertex"], timeout=30_000)
    moved = probe_numbers(lab)
    assert moved["at"][0] > first["at"][0]
    # the scene changes: the table is worked out again for the same place
    lab.page.locator("#tab-controls").click()
    select_light(lab, 0)
    for channel in range(3):
        type_number(lab, f"lights.0.diffuse.{channel}", 1.0)
    wait_for(lab, "s.lights[0].diffuse.join() === '1,1,1,1'")
    lab.page.locator("#tab-probe").click()
    lab.page.wait_for_function("(b) => document.querySelector('table.probe-table').dataset.bytes !== b",
                               arg=",".join(map(str, moved["bytes"])), timeout=30_000)
    changed = {**BALL, "lights": [{**BALL["lights"][0], "diffuse": [1, 1, 1, 1]}, BALL["lights"][1]]}
    again = probe_numbers(lab)
    expected = reference_vertex_color(changed, 0, again["vertex"])
    assert np.abs(np.asarray(again["bytes"]) - expected).max() <= 1
    lab.page.locator("#view").focus()
    lab.page.keyboard.press("Escape")
    lab.page.keyboard.press("ArrowLeft")  # the arrows turn the camera again
    wait_for(lab, f"s.camera.eye.join() !== {json.dumps(BALL.get('camera', {}).get('eye', [0, 0, 5]))}.join()")
    # another scene opened: the probe was the last scene's, and is gone
    lab.load(OVERLAP)
    lab.page.locator("#probe-empty").wait_for()
    assert lab.page.locator("table.probe-table").count() == 0


# ---------------------------------------------------------------- each term on its own

def test_each_term_on_its_own_adds_up_to_the_image_and_changes_nothing(fresh: LabPage) -> None:
    lab = fresh
    lab.load(BALL)
    image = lab.snapshot().astype(int)
    before = scene(lab)
    terms = {}
    for mode in ["emission", "global_ambient", "ambient", "diffuse", "specular", "light0", "light1"]:
        show(lab, mode)
        terms[mode] = view_image(lab).astype(int)
        caption = lab.page.locator("#view-caption").inner_text()
        assert caption.strip(), mode
    drawn_pixels = image.max(axis=2) > 0
    # nothing in this scene clamps: the parts add up to the image, within the rounding of each part
    by_term = terms["emission"] + terms["global_ambient"] + terms["ambient"] + terms["diffuse"] + terms["specular"]
    by_light = terms["emission"] + terms["global_ambient"] + terms["light0"] + terms["light1"]
    for total in (by_term, by_light):
        off = np.abs(total - image).max(axis=2)[drawn_pixels]
        assert np.mean(off <= 3) > 0.99, np.percentile(off, [50, 99, 100])
    # each part is what it says: no specular light from GL_LIGHT1, emission the same everywhere on the ball
    assert terms["emission"][drawn_pixels].max(axis=0).tolist() == terms["emission"][drawn_pixels].min(axis=0).tolist()
    assert terms["specular"].sum() > 0 and terms["diffuse"].sum() > terms["specular"].sum()
    # the scene and its image are as they were
    assert scene(lab) == before
    assert np.array_equal(lab.snapshot().astype(int), image)
    show(lab, "image")
    assert lab.page.locator("#view-canvas").is_hidden()


# ---------------------------------------------------------------- the buffers and the order

def test_the_depth_view_is_the_z_buffer_near_dark_stretched_and_labelled(fresh: LabPage) -> None:
    lab = fresh
    lab.load({**OVERLAP, "depth_test": True})
    show(lab, "depth")
    gray = view_image(lab).astype(int)
    ref = render(parse_scene({**OVERLAP, "depth_test": True}))
    drawn_ref = ref.object_id >= 0
    near, far = float(ref.depth[drawn_ref].min()), float(ref.depth[drawn_ref].max())
    caption = lab.page.locator("#view-caption").inner_text()
    shown = [float(v) for v in re.findall(r"\((\d\.\d{5})\)", caption)]
    assert len(shown) == 2, caption
    assert abs(shown[0] - near) < 2e-5 and abs(shown[1] - far) < 2e-5, (shown, near, far)
    assert "dark is near" in caption and "light is far" in caption
    expected = 20 + np.rint((ref.depth - near) / (far - near) * 215)
    inside = drawn_ref & (gray[..., 0] == gray[..., 2])  # gray, not the blue of the cleared depth
    agree = np.abs(gray[..., 0] - expected) <= 3
    assert np.mean(agree[drawn_ref]) > 0.98
    assert np.mean(inside[drawn_ref]) > 0.98
    cleared = ~drawn_ref
    assert np.mean(np.all(gray[cleared] == [24, 40, 86], axis=1)) > 0.98
    # the cube (near) is darker than the wall (far)
    assert gray[ref.object_id == 0][:, 0].mean() < gray[ref.object_id == 1][:, 0].mean()
    # without GL_DEPTH_TEST nothing writes the depth buffer (as in OpenGL): all of it is the cleared 1
    before = drawn(lab)
    lab.page.locator("#view-depth-test").uncheck()
    redrawn(lab, before)
    wait_for(lab, "s.depth_test === false")
    lab.page.wait_for_function("() => document.getElementById('view-caption').textContent.includes('no fragment')")
    assert np.all(view_image(lab)[..., :3].reshape(-1, 3) == [24, 40, 86])


def legend(lab: LabPage) -> list[list[int]]:
    """The color of each object in the ids view, from the legend beside the draw order."""
    styles = lab.page.locator(".view-order-list .swatch").evaluate_all(
        "(els) => els.map((e) => getComputedStyle(e).backgroundColor)")
    return [[int(v) for v in re.findall(r"\d+", style)][:3] for style in styles]


def ids_of(image: NDArray[np.uint8], colors: list[list[int]]) -> NDArray[np.int64]:
    """The object index each pixel of the ids view shows (by its legend color), -1 where none."""
    out = np.full(image.shape[:2], -1, dtype=np.int64)
    for k, c in enumerate(colors):
        out[np.all(image.astype(int) == c, axis=2)] = k
    return out


def test_the_id_view_and_the_draw_order_show_why_painters_order_fails(fresh: LabPage) -> None:
    lab = fresh
    lab.load({**OVERLAP, "depth_test": False})
    show(lab, "ids")
    order = lab.page.locator(".view-order-list li").all_inner_texts()
    assert "objects[0] “cube”" in order[0] and "objects[1] “wall”" in order[1]

    def agrees_with_reference(data: dict[str, Any]) -> NDArray[np.int64]:
        ids = ids_of(view_image(lab), legend(lab))
        ref = render(parse_scene(data)).object_id
        assert np.mean(ids == ref) > 0.99
        return ids

    # depth test off: the wall, drawn last, covers the cube although it is behind it
    ids = agrees_with_reference({**OVERLAP, "depth_test": False})
    centre = ids[60, 80]
    assert centre == 1
    # draw the cube last: it shows
    before = drawn(lab)
    lab.page.locator('[data-key="view-order-0-down"]').click()
    redrawn(lab, before)
    wait_for(lab, "s.objects[0].name === 'wall'")
    # the list is drawn again, and the keyboard stays on it
    assert lab.page.evaluate("() => document.activeElement.closest('.view-order-list') !== null")
    swapped = {**OVERLAP, "depth_test": False, "objects": OVERLAP["objects"][::-1]}
    ids = agrees_with_reference(swapped)
    assert ids[60, 80] == 1  # objects[1] is the cube now
    # with GL_DEPTH_TEST the nearest wins whatever the order
    before = drawn(lab)
    lab.page.locator("#view-depth-test").check()
    redrawn(lab, before)
    wait_for(lab, "s.depth_test === true")
    agrees_with_reference({**swapped, "depth_test": True})
    lab.page.locator('[data-key="view-order-1-up"]').click()
    wait_for(lab, "s.objects[0].name === 'cube'")
    # one undo step each
    lab.page.keyboard.press("Control+z")
    wait_for(lab, "s.objects[0].name === 'wall' && s.depth_test === true")


# ---------------------------------------------------------------- the world from outside

def observer_scene(data: dict[str, Any], camera: dict[str, Any]) -> dict[str, Any]:
    """The scene as the observer sees it, worked out here from the format: every light moved to the world frame."""
    s = parse_scene(data)
    view = view_matrix(s)
    lights = []
    for light in s.lights:
        if light.frame == "eye":
            m = np.linalg.inv(view)
        elif light.frame == "world":
            m = np.eye(4)
        else:
            m = compose(light.transform)
        d = m[:3, :3] @ np.asarray(light.spot_direction)
        lights.append({**light.model_dump(mode="json"), "frame": "world", "transform": [],
                       "position": (m @ np.asarray(light.position)).tolist(), "spot_direction": d.tolist()})
    return {**s.model_dump(mode="json", exclude_none=True), "camera": camera, "lights": lights}


FRAMES: dict[str, Any] = {
    "format": "lightlab-scene/1",
    "title": "Frames",
    "viewport": {"width": 200, "height": 150},
    "camera": {"eye": [0, 1.5, 5], "center": [0, 0, 0]},
    "lights": [
        {"frame": "eye", "position": [0.6, 0.3, 0, 1], "diffuse": [0.9, 0.2, 0.2, 1]},
        {"frame": "world", "position": [-2, 2, 1, 1], "diffuse": [0.2, 0.9, 0.2, 1]},
    ],
    "objects": [{"mesh": {"primitive": "torus", "major_radius": 1, "minor_radius": 0.35}}],
}


def gizmos(lab: LabPage) -> dict[int, Any]:
    return {g["light"]: g for g in json.loads(lab.page.locator("#overlay").get_attribute("data-gizmos") or "[]")}


def anchor_moves(lab: LabPage, light: int, axis: int, start: float, to_be: str = "!==") -> None:
    """Wait until GL_LIGHTi's gizmo anchor (coordinate `axis`) compares to `start` as `to_be` says."""
    lab.page.wait_for_function(
        f"([i, a, x]) => JSON.parse(document.getElementById('overlay').dataset.gizmos)"
        f".find((g) => g.light === i).anchor[a] {to_be} x", arg=[light, axis, start], timeout=30_000)


def test_the_observer_sees_an_eye_light_travel_with_the_camera_and_a_world_light_stay(fresh: LabPage) -> None:
    lab = fresh
    lab.load(FRAMES)
    image = lab.snapshot()
    show(lab, "observer")
    assert lab.page.locator("#observer-inset").is_visible()
    caption = lab.page.locator("#view-caption").inner_text()
    assert "GL_LIGHT0: eye frame: it travels with the camera" in caption
    assert "GL_LIGHT1: world frame: it stays put" in caption
    # the observer's image is the scene drawn from the observer's place, as the reference draws it
    camera = json.loads(lab.page.locator("#view-canvas").get_attribute("data-observer") or "{}")
    seen = observer_scene(FRAMES, camera)
    ref = render(parse_scene(seen))
    result, _ = compare_maps(ref.image, view_image(lab), ref.coverage_id())
    assert result.agree, result.summary()
    # the camera's image beside it is the image itself
    assert np.array_equal(canvas_image(lab, "observer-inset"), image)
    start = gizmos(lab)
    # move the camera from its image (the keyboard on the inset): the eye light goes with it
    before = drawn(lab)
    lab.page.locator("#observer-inset").focus()
    for _ in range(4):
        lab.page.keyboard.press("ArrowLeft")
    redrawn(lab, before)
    anchor_moves(lab, 0, 0, start[0]["anchor"][0])
    assert scene(lab)["camera"]["eye"] != FRAMES["camera"]["eye"]
    after = gizmos(lab)
    assert np.hypot(*np.subtract(after[0]["anchor"], start[0]["anchor"])) > 10
    assert np.hypot(*np.subtract(after[1]["anchor"], start[1]["anchor"])) < 0.01
    # the observer itself walks around with the keyboard on the image: the scene's camera stays
    camera_now = scene(lab)["camera"]
    lab.page.locator("#view").focus()
    lab.page.keyboard.press("ArrowUp")
    anchor_moves(lab, 1, 1, after[1]["anchor"][1])
    assert scene(lab)["camera"] == camera_now
    lab.page.locator('[data-key="observer-reset"]').click()
    anchor_moves(lab, 1, 1, after[1]["anchor"][1], "===")


def test_a_light_dragged_in_the_observers_view_moves_in_its_own_frame(fresh: LabPage) -> None:
    lab = fresh
    lab.load(FRAMES)
    show(lab, "observer")
    box = lab.page.locator("#view").bounding_box()
    assert box is not None
    zoom = float(lab.page.evaluate("() => document.getElementById('gl-canvas').getBoundingClientRect().width")) / 200
    border = (box["width"] - 200 * zoom) / 2
    for light, frame in [(1, "world"), (0, "eye")]:
        anchor = gizmos(lab)[light]["anchor"]
        x, y = box["x"] + border + anchor[0] * zoom, box["y"] + border + anchor[1] * zoom
        lab.page.mouse.move(x, y)
        lab.page.mouse.down()
        lab.page.mouse.move(x - 15, y + 5, steps=3)
        lab.page.mouse.move(x - 30, y + 12, steps=3)
        lab.page.mouse.up()
        wait_for(lab, f"s.lights[{light}].position.join() !== {json.dumps(FRAMES['lights'][light]['position'])}.join()")
        moved = scene(lab)["lights"][light]
        assert moved["frame"] == frame and moved["position"][3] == 1
        lab.page.wait_for_function(
            "([i, x]) => Math.abs(JSON.parse(document.getElementById('overlay').dataset.gizmos)"
            ".find((g) => g.light === i).anchor[0] - x) < 1.5", arg=[light, anchor[0] - 30 / zoom], timeout=30_000)
        now = gizmos(lab)[light]["anchor"]
        assert abs(now[1] - (anchor[1] + 12 / zoom)) < 1.5, (now, anchor)
    # the camera's image folds away, so that nothing under it is out of reach
    toggle = lab.page.locator("#observer-inset-toggle")
    toggle.click()
    assert toggle.get_attribute("aria-expanded") == "false"
    assert lab.page.locator("#observer-inset").is_hidden()
    toggle.click()
    assert lab.page.locator("#observer-inset").is_visible()
    # each drag is one undo step
    lab.page.locator("#view").focus()
    lab.page.keyboard.press("Control+z")
    wait_for(lab, f"s.lights[0].position.join() === {json.dumps(FRAMES['lights'][0]['position'])}.join()")
    assert scene(lab)["lights"][1]["position"] != FRAMES["lights"][1]["position"]


# ---------------------------------------------------------------- per vertex against per fragment

def test_the_split_view_shows_per_vertex_left_and_per_pixel_right_of_its_divider(fresh: LabPage) -> None:
    lab = fresh
    coarse = {**BALL, "objects": [{**BALL["objects"][0], "mesh": {"primitive": "sphere", "slices": 8, "stacks": 5},
                                   "material": {"shininess": 60, "specular": [1, 1, 1, 1]}}]}
    lab.load({**coarse, "per_fragment_lighting": True})
    per_pixel = lab.snapshot()
    lab.load(coarse)
    per_vertex = lab.snapshot()
    assert not np.array_equal(per_pixel, per_vertex)
    show(lab, "split")
    divider = lab.page.locator("#split-divider")
    assert divider.get_attribute("aria-valuenow") == "50"

    def split_at(column: int) -> None:
        shown = view_image(lab)
        assert np.array_equal(shown[:, :column], per_vertex[:, :column])
        assert np.array_equal(shown[:, column:], per_pixel[:, column:])

    split_at(80)
    # drag the divider to a quarter of the way
    handle = divider.bounding_box()
    view = lab.page.locator("#gl-canvas").bounding_box()
    assert handle is not None and view is not None
    lab.page.mouse.move(handle["x"] + handle["width"] / 2, view["y"] + view["height"] / 2)
    lab.page.mouse.down()
    lab.page.mouse.move(view["x"] + view["width"] * 0.25, view["y"] + view["height"] / 2, steps=4)
    lab.page.mouse.up()
    assert divider.get_attribute("aria-valuenow") == "25"
    split_at(40)
    # and with the keyboard
    divider.focus()
    lab.page.keyboard.press("ArrowRight")
    assert divider.get_attribute("aria-valuenow") == "30"
    split_at(48)
    assert not scene(lab)["per_fragment_lighting"], "the split changes the view, not the scene"
