"""The lab page as a student works in it, with real keyboard, mouse and file input: typed values
and their errors, sliders by keyboard and by drag (one undo step each), undo and redo across every
kind of change, the orbit camera, the light gizmos, scene files in and out, a mesh uploaded and
drawn, lights and objects added, removed and reordered, resets, and the share link.
"""

from __future__ import annotations

import base64
import json
import math
from pathlib import Path
from typing import Any

import httpx
import numpy as np
import pytest

from lightlab.renderers.reference import render
from lightlab.scene import parse_scene
from lightlab.transforms import projection_matrix, view_matrix

from .conftest import LabPage
from .controls import scene, select_light, select_object, type_number, value_at, wait_for

SCENE: dict[str, Any] = {
    "format": "lightlab-scene/1",
    "title": "Page test",
    "viewport": {"width": 200, "height": 160},
    "camera": {"eye": [0, 1, 5], "center": [0, 0, 0]},
    "lights": [{"position": [1, 1.5, 2, 1], "diffuse": [1, 0.8, 0.2, 1]},
               {"position": [-1, 0.5, 1, 0], "diffuse": [0.2, 0.3, 0.9, 1]}],
    "objects": [
        {"name": "ball", "mesh": {"primitive": "sphere", "slices": 16, "stacks": 8},
         "material": {"specular": [1, 1, 1, 1], "shininess": 20}},
        {"name": "box", "mesh": {"primitive": "cube", "size": 0.8}, "transform": [{"translate": [1.2, 0, -0.5]}]},
    ],
}

TETRA_OBJ = b"""# a tetrahedron
v 0 1 0
v -1 -0.6 0.8
v 1 -0.6 0.8
v 0 -0.6 -1
f 1 2 3
f 1 3 4
f 1 4 2
f 2 4 3
"""


@pytest.fixture
def page(lab: LabPage) -> LabPage:
    lab.open()
    lab.load(SCENE)
    return lab


def undo(lab: LabPage) -> None:
    lab.page.keyboard.press("Control+z")


def redo(lab: LabPage) -> None:
    lab.page.keyboard.press("Control+Shift+z")


def gizmos(lab: LabPage) -> list[dict[str, Any]]:
    lab.page.evaluate("() => new Promise((r) => requestAnimationFrame(() => requestAnimationFrame(r)))")
    return list(json.loads(lab.page.locator("#overlay").get_attribute("data-gizmos") or "[]"))


def window_of_light(s: dict[str, Any], i: int) -> tuple[float, float]:
    """Where the reference's own transforms put GL_LIGHTi on the image (x right, y down, image pixels)."""
    from lightlab.lighting import place_lights

    sc = parse_scene(s)
    placed = place_lights(sc, view_matrix(sc))[i]
    x, y, z, w = placed.position
    clip = projection_matrix(sc) @ np.array([x / w, y / w, z / w, 1.0])
    ndc = clip[:3] / clip[3]
    return (ndc[0] + 1) * sc.viewport.width / 2, sc.viewport.height - (ndc[1] + 1) * sc.viewport.height / 2


# ---------------------------------------------------------------- typed values, keys, one step per gesture


def test_a_typed_value_is_drawn_and_an_out_of_range_one_says_why_and_changes_nothing(page: LabPage) -> None:
    select_object(page, 0, "front")
    type_number(page, "objects.0.material.shininess", 64)
    assert value_at(page, "objects.0.material.shininess") == 64
    message = page.page.locator('.ctl[data-field="objects.0.material.shininess"] .msg')
    type_number(page, "objects.0.material.shininess", 129)
    assert message.inner_text() == "objects[0].material.shininess: must be in [0, 128] (got 129)"
    assert value_at(page, "objects.0.material.shininess") == 64
    page.page.locator('input[type=number][data-path="objects.0.material.shininess"]').fill("")
    assert "objects[0].material.shininess" in message.inner_text()
    undo(page)  # the bad values made no step: undo takes back the 64
    wait_for(page, "s.objects[0].material.shininess === 20")


def test_sliders_and_boxes_answer_arrow_page_home_and_end_keys(page: LabPage) -> None:
    select_object(page, 0, "front")
    slider = page.page.locator('input[type=range][data-path="objects.0.material.shininess"]')
    slider.focus()
    page.page.keyboard.press("ArrowRight")
    wait_for(page, "s.objects[0].material.shininess === 21")
    page.page.keyboard.press("PageUp")
    wait_for(page, "s.objects[0].material.shininess > 21")
    page.page.keyboard.press("End")
    wait_for(page, "s.objects[0].material.shininess === 128")
    page.page.keyboard.press("Home")
    wait_for(page, "s.objects[0].material.shininess === 0")
    box = page.page.locator('input[type=number][data-path="objects.0.material.shininess"]')
    box.focus()
    page.page.keyboard.press("ArrowUp")
    wait_for(page, "s.objects[0].material.shininess === 1")
    page.page.keyboard.press("PageUp")
    wait_for(page, "s.objects[0].material.shininess === 11")
    page.page.keyboard.press("ArrowDown")
    wait_for(page, "s.objects[0].material.shininess === 10")


def test_a_slider_drag_is_one_undo_step(page: LabPage) -> None:
    select_light(page, 0)
    slider = page.page.locator('input[type=range][data-path="lights.0.linear_attenuation"]')
    slider.scroll_into_view_if_needed()
    box = slider.bounding_box()
    assert box is not None
    y = box["y"] + box["height"] / 2
    page.page.mouse.move(box["x"] + 4, y)
    page.page.mouse.down()
    seen = set()
    for n in range(1, 9):
        page.page.mouse.move(box["x"] + 4 + n * (box["width"] - 8) / 8, y)
        seen.add(value_at(page, "lights.0.linear_attenuation"))
    page.page.mouse.up()
    dragged = value_at(page, "lights.0.linear_attenuation")
    assert dragged > 1.5 and len(seen) >= 4, seen  # many values on the way
    undo(page)
    wait_for(page, "s.lights[0].linear_attenuation === 0")  # the whole drag in one step
    assert "open a scene" in (page.page.locator("#undo").get_attribute("title") or ""), "the step before is the load"
    page.page.locator("#redo").click()
    wait_for(page, f"s.lights[0].linear_attenuation === {dragged}")


def test_undo_and_redo_take_back_every_kind_of_change(page: LabPage) -> None:
    states = [scene(page)]
    page.page.locator('[data-role="add-light"]').click()  # a light added
    wait_for(page, "s.lights.length === 3")
    states.append(scene(page))
    page.page.get_by_role("button", name="remove objects[1]").click()  # an object removed
    wait_for(page, "s.objects.length === 1")
    states.append(scene(page))
    page.page.locator('input[type=radio][data-path="shade_model"][value="flat"]').check(force=True)  # a value
    wait_for(page, "s.shade_model === 'flat'")
    states.append(scene(page))
    page.load({**SCENE, "title": "Another scene"})  # a scene opened
    states.append(scene(page))
    for expected in reversed(states[:-1]):
        undo(page)
        page.page.wait_for_function("(t) => JSON.stringify(window.lightlab.getScene()) === t",
                                    arg=json.dumps(expected, separators=(",", ":")), timeout=10_000)
    assert scene(page) == states[0]
    for expected in states[1:]:
        redo(page)
        page.page.wait_for_function("(t) => JSON.stringify(window.lightlab.getScene()) === t",
                                    arg=json.dumps(expected, separators=(",", ":")), timeout=10_000)


# ---------------------------------------------------------------- the orbit camera and the gizmos


def drag(lab: LabPage, dx: float, dy: float, shift: bool = False) -> None:
    box = lab.page.locator("#view").bounding_box()
    assert box is not None
    x, y = box["x"] + box["width"] / 2, box["y"] + box["height"] / 2
    if shift:
        lab.page.keyboard.down("Shift")
    lab.page.mouse.move(x, y)
    lab.page.mouse.down()
    for n in range(1, 6):
        lab.page.mouse.move(x + dx * n / 5, y + dy * n / 5)
    lab.page.mouse.up()
    if shift:
        lab.page.keyboard.up("Shift")


def distance(camera: dict[str, Any]) -> float:
    return math.dist(camera["eye"], camera["center"])


def test_orbiting_writes_the_camera_by_mouse_wheel_and_keyboard(page: LabPage) -> None:
    start = scene(page)["camera"]
    drag(page, 60, 0)
    turned = scene(page)["camera"]
    assert turned["eye"] != start["eye"] and turned["center"] == start["center"]
    assert math.isclose(distance(turned), distance(start), rel_tol=1e-5)
    undo(page)  # one drag, one step
    wait_for(page, f"JSON.stringify(s.camera.eye) === '{json.dumps(start['eye'], separators=(',', ':'))}'")

    box = page.page.locator("#view").bounding_box()
    assert box is not None
    page.page.mouse.move(box["x"] + 50, box["y"] + 50)
    page.page.mouse.wheel(0, -300)
    page.page.wait_for_function(f"() => Math.hypot(...window.lightlab.getScene().camera.eye.map((v, n) => v - "
                                f"window.lightlab.getScene().camera.center[n])) < {distance(start) * 0.9}")
    drag(page, 40, 30, shift=True)
    panned = scene(page)["camera"]
    assert panned["center"] != start["center"], "shift-drag pans"

    page.page.locator("#view").focus()
    page.page.keyboard.press("ArrowLeft")
    after_key = scene(page)["camera"]
    assert after_key["eye"] != panned["eye"]
    page.page.keyboard.press("Home")
    wait_for(page, f"JSON.stringify(s.camera) === '{json.dumps(start, separators=(',', ':'))}'")
    # and a share link keeps a view: the camera is the scene's own
    drag(page, -80, 20)
    assert scene(page)["camera"] != start


def test_orbiting_never_moves_an_eye_frame_light_relative_to_the_viewer(page: LabPage) -> None:
    lights = [{"frame": "eye", "position": [0.4, 0.3, -1, 1], "diffuse": [1, 1, 1, 1]},
              {"frame": "world", "position": [-0.5, 0.6, 1, 1], "diffuse": [0.5, 0.5, 0.5, 1]}]
    page.load({**SCENE, "lights": lights})
    before = {g["light"]: g["anchor"] for g in gizmos(page)}
    before_image = page.snapshot()
    drag(page, 70, 25)
    after = {g["light"]: g["anchor"] for g in gizmos(page)}
    assert after[0] == before[0], "the eye-frame light stays where it was on screen"
    assert after[1] != before[1], "the world light stays in the world, so it moves on screen"
    assert not np.array_equal(before_image, page.snapshot())


def test_a_gizmo_is_where_the_lighting_puts_its_light_and_follows_every_change(page: LabPage) -> None:
    g = {x["light"]: x for x in gizmos(page)}
    assert g[0]["kind"] == "point" and g[1]["kind"] == "directional"
    expected = window_of_light(scene(page), 0)
    assert g[0]["anchor"] == pytest.approx(expected, abs=1e-6)
    select_light(page, 0)
    type_number(page, "lights.0.position.0", -0.5)
    moved = {x["light"]: x for x in gizmos(page)}[0]
    assert moved["anchor"] == pytest.approx(window_of_light(scene(page), 0), abs=1e-6)
    assert moved["anchor"] != g[0]["anchor"]
    # the overlay draws it in the light's diffuse color, at that spot
    x, y = (round(v) for v in moved["anchor"])
    pixel = page.page.evaluate(f"""() => {{ const c = document.getElementById('overlay');
        const s = c.width / {SCENE['viewport']['width']};
        return Array.from(c.getContext('2d').getImageData(Math.round({x} * s), Math.round({y} * s), 1, 1).data); }}""")
    assert pixel[:3] == [255, 204, 51] and pixel[3] == 255, pixel
    # a spot light's cone, a frame change: the gizmo follows
    page.page.locator('input[type=radio][data-path="lights.0.kind"][value="spot"]').check(force=True)
    wait_for(page, "s.lights[0].spot_cutoff === 30")
    spot = {x["light"]: x for x in gizmos(page)}[0]
    assert spot["kind"] == "spot" and spot["lines"] >= 6
    page.page.locator('select[data-path="lights.0.frame"]').select_option("eye")
    wait_for(page, "s.lights[0].frame === 'eye'")
    assert {x["light"]: x for x in gizmos(page)}[0]["anchor"] != spot["anchor"]
    page.page.locator('input[type=checkbox][data-path="lights.0.enabled"]').uncheck()
    assert [x["light"] for x in gizmos(page)] == [1], "a light switched off has no gizmo"


def test_overlays_never_touch_the_image(page: LabPage) -> None:
    plain = page.snapshot()
    for option in ("normals", "wireframe"):
        page.page.locator(f"#show-{option}").check()
    page.page.evaluate("() => new Promise((r) => requestAnimationFrame(() => requestAnimationFrame(r)))")
    ink = page.page.evaluate("""() => { const c = document.getElementById('overlay');
        const d = c.getContext('2d').getImageData(0, 0, c.width, c.height).data;
        let n = 0; for (let i = 3; i < d.length; i += 4) if (d[i] > 0) n++; return n; }""")
    assert ink > 2000, "normals and wireframe are drawn on the overlay"
    assert np.array_equal(plain, page.snapshot()), "snapshot() is the fixed-function image alone"
    reference = render(parse_scene(SCENE))
    from lightlab.compare import compare_maps

    result, _ = compare_maps(reference.image, page.snapshot(), reference.coverage_id())
    assert result.agree, result.summary()


# ---------------------------------------------------------------- files and meshes


def test_a_scene_saved_to_a_file_opens_again_exactly(page: LabPage, tmp_path: Path) -> None:
    type_number(page, "camera.fovy", 38)
    saved_scene = scene(page)
    with page.page.expect_download() as download:
        page.page.locator("#save-file").click()
    path = tmp_path / download.value.suggested_filename
    download.value.save_as(path)
    assert path.name == "page-test.json"
    assert json.loads(path.read_text(encoding="utf-8")) == saved_scene
    page.load({**SCENE, "title": "Something else"})
    page.page.locator("#scene-file").set_input_files(str(path))
    wait_for(page, "s.title === 'Page test' && s.camera.fovy === 38")
    assert scene(page) == saved_scene
    # dropped on the page, too
    page.load({**SCENE, "title": "Something else"})
    drop(page, path.name, path.read_bytes())
    wait_for(page, "s.title === 'Page test'")
    assert scene(page) == saved_scene


def drop(lab: LabPage, name: str, data: bytes) -> None:
    """Drop a file on the page, as dragging it from the desktop does."""
    lab.page.evaluate("""([name, b64]) => {
        const bytes = Uint8Array.from(atob(b64), (c) => c.charCodeAt(0));
        const dt = new DataTransfer();
        dt.items.add(new File([bytes], name));
        document.body.dispatchEvent(new DragEvent('dragover', { dataTransfer: dt, bubbles: true, cancelable: true }));
        document.body.dispatchEvent(new DragEvent('drop', { dataTransfer: dt, bubbles: true, cancelable: true }));
    }""", [name, base64.b64encode(data).decode("ascii")])


@pytest.mark.parametrize(("name", "data", "says"), [
    ("broken.json", b'{"format": "lightlab-scene/1", ', "not valid JSON"),
    ("bad.json", json.dumps({**SCENE, "lights": [{"spot_cutoff": 95}]}).encode(), "lights[0].spot_cutoff"),
    ("latin1.json", '{"title": "caf\xe9"}'.encode("latin-1"), "not UTF-8"),
    ("notes.txt", b"hello", "drop a scene file (.json) or a mesh file"),
])
def test_a_bad_file_shows_an_error_and_loses_nothing(page: LabPage, tmp_path: Path, name: str, data: bytes,
                                                    says: str) -> None:
    type_number(page, "camera.fovy", 41)
    before = scene(page)
    if name.endswith(".json"):
        path = tmp_path / name
        path.write_bytes(data)
        page.page.locator("#scene-file").set_input_files(str(path))
    else:
        drop(page, name, data)
    error = page.page.locator("#error")
    error.wait_for(state="visible")
    assert name in error.inner_text() and says in error.inner_text(), error.inner_text()
    assert scene(page) == before, "the scene is as it was"
    undo(page)  # and its history too
    wait_for(page, "s.camera.fovy === 45")


def test_a_mesh_uploaded_from_the_page_is_drawn_as_the_reference_draws_it(page: LabPage, tmp_path: Path) -> None:
    page.load({**SCENE, "objects": []})
    path = tmp_path / "tetra.obj"
    path.write_bytes(TETRA_OBJ)
    page.page.locator('.objects [data-role="mesh-file"]').set_input_files(str(path))
    wait_for(page, "s.objects.length === 1", timeout=30_000)
    obj = scene(page)["objects"][0]
    assert len(obj["mesh"]["asset"]) == 64 and obj["name"] == "uploaded mesh"
    page.page.wait_for_function("() => window.lightlab.stats.bufferUploads > 0")
    page.page.evaluate("() => window.lightlab.loadScene(window.lightlab.getScene())")
    png = page.page.evaluate("() => window.lightlab.snapshot()")
    compared = httpx.post(f"{page.url}/api/compare", data={"scene": json.dumps(scene(page))}, files={
        "image": ("canvas.png", base64.b64decode(png.split(",", 1)[1]), "image/png")}, timeout=60).json()
    assert compared.get("agree") is True, compared
    assert compared["matching_fraction"] > 0.999
    # the upload is offered again in the mesh menu, under its file name
    select_object(page, 0)
    options = page.page.locator('select[data-path="objects.0.mesh.asset"] option').all_inner_texts()
    assert any("tetra.obj (uploaded, 4 triangles)" in o for o in options), options
    # a file the service refuses says why, and nothing changes
    bad = tmp_path / "empty.stl"
    bad.write_bytes(b"")
    page.page.locator('.objects .object-editor [data-role="mesh-file"]').set_input_files(str(bad))
    status = page.page.locator(".objects .object-editor .upload-status")
    page.page.wait_for_function("() => document.querySelector('.objects .object-editor .upload-status')"
                                ".textContent.includes('was not uploaded')", timeout=30_000)
    assert "the file is empty" in status.inner_text()
    assert scene(page)["objects"][0] == obj


def test_dropping_a_mesh_file_adds_it_to_the_scene(page: LabPage) -> None:
    drop(page, "tetra.obj", TETRA_OBJ)
    wait_for(page, "s.objects.length === 3", timeout=30_000)
    assert scene(page)["objects"][2]["name"] == "tetra.obj"


# ---------------------------------------------------------------- structure, resets, names, links


def test_lights_up_to_gl_light7_objects_added_removed_and_drawn_in_the_order_given(page: LabPage) -> None:
    add = page.page.locator('[data-role="add-light"]')
    for n in range(3, 9):
        add.click()
        wait_for(page, f"s.lights.length === {n}")
    assert page.page.locator('[data-role="add-light"]').is_disabled()
    assert page.page.locator('article.light-card[data-light="7"]').is_visible()
    page.page.locator('[data-role="remove-light"]').click()
    wait_for(page, "s.lights.length === 7")
    # with the z-buffer off, the order of drawing decides who is in front
    page.load({**SCENE, "depth_test": False, "objects": [
        {"name": "near", "mesh": {"primitive": "cube"}, "transform": [{"translate": [0, 0, 1]}],
         "material": {"emission": [1, 0, 0, 1]}},
        {"name": "far", "mesh": {"primitive": "cube"}, "transform": [{"translate": [0, 0, -1]}],
         "material": {"emission": [0, 1, 0, 1]}}]})
    centre = page.snapshot()[80, 100]
    assert centre[1] > centre[0], "drawn last, the far cube covers the near one"
    page.page.get_by_role("button", name="draw objects[1] earlier").click()
    wait_for(page, "s.objects[0].name === 'far'")
    centre = page.snapshot()[80, 100]
    assert centre[0] > centre[1], "now the near cube is drawn last"
    page.page.locator('[data-role="add-torus"]').click()
    wait_for(page, "s.objects.length === 3 && s.objects[2].mesh.primitive === 'torus'")
    page.page.get_by_role("button", name="remove objects[0]").click()
    wait_for(page, "s.objects.length === 2 && s.objects[0].name === 'near'")


def test_resets_per_control_light_material_and_scene(page: LabPage) -> None:
    select_light(page, 0)
    reset = page.page.locator('button[data-role="reset"][data-path="lights.0.constant_attenuation"]')
    assert reset.is_disabled(), "at its default, a value has nothing to reset"
    type_number(page, "lights.0.constant_attenuation", 3)
    reset.click()
    wait_for(page, "s.lights[0].constant_attenuation === 1")
    page.page.locator('button[data-role="reset"][data-path="lights.0.diffuse"]').click()
    wait_for(page, "s.lights[0].diffuse.join() === '1,1,1,1'")  # GL_LIGHT0's default is white
    select_light(page, 1)
    page.page.locator('button[data-role="reset"][data-path="lights.1.diffuse"]').click()
    wait_for(page, "s.lights[1].diffuse.join() === '0,0,0,1'")  # the others' is black
    page.page.locator('[data-role="reset-light"]').click()
    wait_for(page, "s.lights[1].position.join() === '0,0,1,0' && s.lights[1].frame === 'world'")
    select_object(page, 0, "front")
    page.page.locator('[data-role="reset-material"]').click()
    wait_for(page, "s.objects[0].material.shininess === 0 && s.objects[0].material.specular.join() === '0,0,0,1'")
    page.page.locator("#reset-scene").click()
    wait_for(page, "s.lights[1].position[0] === -1 && s.objects[0].material.shininess === 20")
    assert scene(page) == parse_scene(SCENE).model_dump(mode="json")
    undo(page)  # a reset is a step like any other
    wait_for(page, "s.objects[0].material.shininess === 0")


COURSE_NAMES = [
    "GL_LIGHT0", "GL_LIGHT1", "GL_AMBIENT", "GL_DIFFUSE", "GL_SPECULAR", "GL_POSITION", "GL_SPOT_DIRECTION",
    "GL_SPOT_EXPONENT", "GL_SPOT_CUTOFF", "GL_CONSTANT_ATTENUATION", "GL_LINEAR_ATTENUATION",
    "GL_QUADRATIC_ATTENUATION", "GL_EMISSION", "GL_SHININESS", "GL_FRONT_AND_BACK", "GL_BACK",
    "GL_LIGHT_MODEL_AMBIENT", "GL_LIGHT_MODEL_LOCAL_VIEWER", "GL_LIGHT_MODEL_TWO_SIDE", "GL_LIGHT_MODEL_COLOR_CONTROL",
    "GL_SMOOTH", "GL_FLAT", "GL_CCW", "GL_CW", "GL_DEPTH_TEST", "GL_LIGHTING", "GL_NORMALIZE", "GL_RESCALE_NORMAL",
    "GL_CULL_FACE", "GL_COLOR_MATERIAL", "GL_SINGLE_COLOR", "GL_SEPARATE_SPECULAR_COLOR",
]


def test_controls_show_their_opengl_names_and_the_call_they_make(page: LabPage) -> None:
    page.load({**SCENE, "lights": [{"position": [0, 2, 0, 1], "spot_cutoff": 30, "spot_direction": [0, -1, 0]}]})
    select_light(page, 0)
    text = page.page.locator("main").inner_text().replace("\u200b", "")
    options = " ".join(page.page.locator("main select option, main .segments label").all_inner_texts())
    missing = [n for n in COURSE_NAMES if n not in text and n not in options]
    assert not missing, missing
    call = page.page.locator("#gl-call")
    page.page.locator('.ctl[data-field="lights.0.spot_cutoff"]').hover()
    assert call.inner_text() == "glLightf(GL_LIGHT0, GL_SPOT_CUTOFF, 30.0);"
    meta = page.page.locator("#call .meta").inner_text()
    assert "in degrees" in meta and "0 to 90, or 180" in meta and "default 180" in meta
    type_number(page, "lights.0.spot_cutoff", 12.5)
    page.page.mouse.move(2, 2)  # the pointer away: the focused control's call shows
    page.page.locator('input[type=number][data-path="lights.0.spot_cutoff"]').focus()
    assert call.inner_text() == "glLightf(GL_LIGHT0, GL_SPOT_CUTOFF, 12.5);"
    page.page.locator('input[type=radio][data-path="front_face"][value="ccw"]').focus()
    assert call.inner_text() == "glFrontFace(GL_CCW);"
    page.page.keyboard.press("ArrowRight")  # radio buttons: the arrow keys pick
    wait_for(page, "s.front_face === 'cw'")
    assert call.inner_text() == "glFrontFace(GL_CW);"


def test_the_share_link_opens_the_same_image_pixel_for_pixel(page: LabPage) -> None:
    drag(page, 45, -20)
    type_number(page, "camera.fovy", 33.3)
    image = page.snapshot()
    page.page.locator("#share").click()
    url = page.page.evaluate("() => location.href")
    assert "#scene=" in url
    page.open(url[len(page.url):])
    assert np.array_equal(page.snapshot(), image)


def test_clicking_a_lights_gizmo_or_pressing_its_number_selects_it(page: LabPage) -> None:
    page.load({**SCENE, "lights": [{"position": [-0.8, 0.5, 1.5, 1]}, {"position": [0.8, -0.3, 1.5, 1],
                                                                       "diffuse": [1, 0, 0, 1]}]})
    anchor = {g["light"]: g["anchor"] for g in gizmos(page)}[1]
    view = page.page.locator("#view").bounding_box()
    assert view is not None
    page.page.mouse.click(view["x"] + 1 + anchor[0], view["y"] + 1 + anchor[1])  # the frame's 1 px border
    page.page.locator('article.light-card.selected[data-light="1"]').wait_for()
    camera = scene(page)["camera"]
    assert camera == parse_scene(SCENE).model_dump(mode="json")["camera"], "a click is not an orbit"
    page.page.locator("#view").focus()
    page.page.keyboard.press("0")
    page.page.locator('article.light-card.selected[data-light="0"]').wait_for()


def test_the_scenes_menu_lists_lessons_and_instructor_presets_apart(page: LabPage) -> None:
    slug = "menu-test-preset"
    headers = {"Authorization": "Bearer browser-test-token"}
    httpx.delete(f"{page.url}/api/presets/{slug}", headers=headers)
    created = httpx.post(f"{page.url}/api/presets", headers=headers, json={
        "slug": slug, "title": "Two lights, one teapot", "description": "An instructor's own preset: try GL_SHININESS.",
        "author": "tests", "tags": [], "scene": SCENE})
    assert created.status_code == 201, created.text
    page.open()
    page.page.locator("#scenes").click()
    instructor = page.page.locator('#scenes-dialog section[data-source="instructor"]')
    entry = instructor.locator(f'button[data-slug="{slug}"]')
    entry.wait_for()
    assert "Two lights, one teapot" in entry.inner_text() and "try GL_SHININESS" in entry.inner_text()
    lessons = page.page.locator('#scenes-dialog section[data-source="lesson"] button[data-slug]')
    listed = httpx.get(f"{page.url}/api/presets").json()["data"]
    assert lessons.count() == sum(1 for p in listed if p["source"] == "lesson") >= 14
    assert instructor.locator("button[data-slug]").count() == sum(1 for p in listed if p["source"] == "instructor")
    entry.click()
    wait_for(page, "s.title === 'Page test'")
    assert "try GL_SHININESS" in page.page.locator("#scene-description").inner_text()
