"""Regressions of the browser app found in review: panels that undid edits, errors that outlived the
next good scene, a canvas shown stretched, a failing frame that hung `loadScene`.
"""

from __future__ import annotations

from typing import Any

import httpx

from .conftest import LabPage, pick_preset
from .controls import scene, select_light, select_object, type_number, wait_for

SCENE: dict[str, Any] = {
    "format": "lightlab-scene/1",
    "title": "Regressions",
    "viewport": {"width": 96, "height": 64},
    "lights": [{"position": [1, 2, 3, 1]}, {"diffuse": [0.2, 0.1, 0.4, 1]}],
    "objects": [
        {"mesh": {"primitive": "sphere", "slices": 12, "stacks": 8}, "transform": [{"rotate": [30, 0, 1, 0]}]},
        {"mesh": {"primitive": "cube"}},
    ],
}


def test_adding_and_removing_in_the_panels_keeps_the_edits_made_since_they_were_built(lab: LabPage) -> None:
    lab.open()
    lab.load(SCENE)
    type_number(lab, "lights.0.constant_attenuation", 2.5)
    lab.page.locator('[data-role="add-light"]').click()
    wait_for(lab, "s.lights.length === 3")
    assert scene(lab)["lights"][0]["constant_attenuation"] == 2.5

    select_light(lab, 1)
    lab.page.locator('input[type=radio][data-path="lights.1.kind"][value="point"]').check(force=True)
    wait_for(lab, "s.lights[1].position[3] === 1")
    type_number(lab, "lights.1.linear_attenuation", 0.5)
    select_light(lab, 2)
    lab.page.locator('[data-role="remove-light"]').click()
    wait_for(lab, "s.lights.length === 2")
    assert scene(lab)["lights"][1]["linear_attenuation"] == 0.5

    select_object(lab, 0)
    type_number(lab, "objects.0.transform.0.rotate.0", 75)
    lab.page.get_by_role("button", name="add glScalef to objects[0]'s transform", exact=False).click()
    wait_for(lab, "s.objects[0].transform.length === 2")
    assert scene(lab)["objects"][0]["transform"] == [{"rotate": [75, 0, 1, 0]}, {"scale": [1, 1, 1]}]

    select_object(lab, 0, "front")
    type_number(lab, "objects.0.material.shininess", 77)
    lab.page.locator('[data-role="add-sphere"]').click()
    wait_for(lab, "s.objects.length === 3")
    assert scene(lab)["objects"][0]["material"]["shininess"] == 77

    select_object(lab, 0)
    type_number(lab, "objects.0.color.0", 0.25)
    lab.page.get_by_role("button", name="remove objects[1]").click()
    wait_for(lab, "s.objects.length === 2")
    assert scene(lab)["objects"][0]["color"][0] == 0.25

    select_object(lab, 0, "front")
    type_number(lab, "objects.0.material.diffuse.1", 0.125)
    select_object(lab, 0, "back")
    lab.page.locator('input[type=checkbox][data-path="objects.0.material.back"]').check()
    wait_for(lab, "s.objects[0].material.back !== null")
    lab.page.locator('input[data-role="override"][data-path="objects.0.material.back.diffuse"]').check()
    wait_for(lab, "s.objects[0].material.back.diffuse !== null")
    assert scene(lab)["objects"][0]["material"]["back"]["diffuse"][1] == 0.125

    select_light(lab, 0)
    type_number(lab, "lights.0.quadratic_attenuation", 0.75)
    lab.page.locator('select[data-path="lights.0.frame"]').select_option("model")
    wait_for(lab, "s.lights[0].frame === 'model'")
    assert scene(lab)["lights"][0]["quadratic_attenuation"] == 0.75

    type_number(lab, "camera.eye.0", 1.5)
    lab.page.locator('select[data-path="camera.projection"]').select_option("ortho")
    wait_for(lab, "s.camera.projection === 'ortho'")
    assert scene(lab)["camera"]["eye"][0] == 1.5


def error_shown(lab: LabPage) -> bool:
    return bool(lab.page.locator("#error").is_visible())


def test_a_good_load_scene_clears_the_error_of_a_bad_one(lab: LabPage) -> None:
    lab.open()
    assert lab.load_error({**SCENE, "lights": [{"spot_cutoff": 95}]}).startswith("lights[0].spot_cutoff")
    assert error_shown(lab)
    lab.load(SCENE)
    assert not error_shown(lab)


def test_a_bad_links_error_goes_once_a_preset_opens(lab: LabPage) -> None:
    presets = httpx.get(f"{lab.url}/api/presets").json()["data"]
    lab.open("/#scene=%%%not-base64")
    assert error_shown(lab) and "not base64url" in lab.page.locator("#error").inner_text()
    slug = presets[0]["slug"]
    pick_preset(lab, slug)
    lab.page.wait_for_function("() => document.getElementById('error').hidden", timeout=10_000)
    assert scene(lab)["title"] == httpx.get(f"{lab.url}/api/presets/{slug}").json()["scene"].get("title", "")


def test_a_controls_error_is_shown_under_it_and_goes_once_its_value_is_good(lab: LabPage) -> None:
    lab.open()
    lab.load({**SCENE, "lights": [{"position": [1, 2, 3, 1], "spot_cutoff": 30}]})
    message = lab.page.locator('.ctl[data-field="lights.0.spot_exponent"] .msg')
    type_number(lab, "lights.0.spot_exponent", 500)
    assert message.is_visible()
    assert message.inner_text() == "lights[0].spot_exponent: must be in [0, 128] (got 500)"
    assert scene(lab)["lights"][0]["spot_exponent"] == 0, "nothing changed"
    type_number(lab, "lights.0.spot_exponent", 5)
    assert message.is_hidden()
    assert scene(lab)["lights"][0]["spot_exponent"] == 5
    lab.load_error({**SCENE, "lights": [{"spot_cutoff": 95}]})
    type_number(lab, "lights.0.spot_exponent", 6)
    assert error_shown(lab), "a control's good value does not take away a scene's error"


def canvas_sizes(lab: LabPage) -> list[float]:
    return list(lab.page.evaluate("""() => { const c = document.getElementById('gl-canvas');
        const r = c.getBoundingClientRect(); return [c.width, c.height, r.width, r.height]; }"""))


def test_the_canvas_is_shown_at_its_drawing_buffers_size_after_a_control_changes_it(lab: LabPage) -> None:
    lab.open()
    lab.load(SCENE)
    assert canvas_sizes(lab) == [96, 64, 96, 64]
    type_number(lab, "viewport.width", 300)
    lab.page.wait_for_function("() => document.getElementById('gl-canvas').width === 300", timeout=10_000)
    assert canvas_sizes(lab) == [300, 64, 300, 64]
    type_number(lab, "viewport.height", 120)
    lab.page.wait_for_function("() => document.getElementById('gl-canvas').height === 120", timeout=10_000)
    assert canvas_sizes(lab) == [300, 120, 300, 120]


def test_a_frame_that_cannot_be_drawn_rejects_load_scene_instead_of_hanging(lab: LabPage) -> None:
    lab.open()
    try:
        got = lab.page.evaluate("""async (s) => {
            const proto = WebGL2RenderingContext.prototype;
            window.__clear = proto.clear;
            proto.clear = () => { throw new Error('the GPU said no'); };
            const hang = new Promise((resolve) => setTimeout(() => resolve('hung'), 5000));
            const load = window.lightlab.loadScene(s).then(() => 'resolved', (e) => e.message);
            const got = await Promise.race([load, hang]);
            proto.clear = window.__clear;
            return got;
        }""", SCENE)
        assert got == "the GPU said no"
        assert error_shown(lab) and "the GPU said no" in lab.page.locator("#error").inner_text()
        lab.load(SCENE)  # draws again
        assert not error_shown(lab)
    finally:
        lab.open()


def test_a_lost_webgl_context_is_named(lab: LabPage) -> None:
    lab.open()
    try:
        lab.page.evaluate("""() => document.getElementById('gl-canvas').getContext('webgl2')
            .getExtension('WEBGL_lose_context').loseContext()""")
        lab.page.wait_for_function("() => !document.getElementById('error').hidden", timeout=10_000)
        assert "WebGL context was lost" in lab.page.locator("#error").inner_text()
    finally:
        lab.open()


# ---------------------------------------------------------------- found in the review of the lab page


def test_undo_while_typing_in_a_text_box_shows_the_undone_text(lab: LabPage) -> None:
    lab.open()
    lab.load(SCENE)
    title = lab.page.locator('input[type=text][data-path="title"]')
    title.fill("Regressions XYZ")
    wait_for(lab, "s.title === 'Regressions XYZ'")
    title.press("Control+z")
    wait_for(lab, "s.title === 'Regressions'")
    assert title.input_value() == "Regressions", "the box shows the scene's value after an undo"
    title.press("End")
    title.type("!")
    wait_for(lab, "s.title === 'Regressions!'")


ONE_TRIANGLE: dict[str, Any] = {"positions": [[0, 0, 0], [1, 0, 0], [0, 1, 0]], "normals": [[0, 0, 1]] * 3,
                                "indices": [[0, 1, 2]]}


def test_typed_triangles_can_grow_a_vertex_at_a_time(lab: LabPage) -> None:
    lab.open()
    lab.load({**SCENE, "objects": [{"mesh": ONE_TRIANGLE}]})
    select_object(lab, 0)
    lab.page.locator("details.inline-arrays > summary").click()
    positions = lab.page.locator('textarea[data-path="objects.0.mesh.positions"]')
    normals = lab.page.locator('textarea[data-path="objects.0.mesh.normals"]')
    indices = lab.page.locator('textarea[data-path="objects.0.mesh.indices"]')
    positions.fill("[[0,0,0],[1,0,0],[0,1,0],[1,1,0]]")
    positions.press("Tab")
    message = lab.page.locator('.ctl[data-field="objects.0.mesh.normals"] .msg')
    assert message.is_visible() and "objects[0].mesh.normals" in message.inner_text(), message.inner_text()
    assert positions.input_value() == "[[0,0,0],[1,0,0],[0,1,0],[1,1,0]]", "what was typed stays until it is valid"
    assert len(scene(lab)["objects"][0]["mesh"]["positions"]) == 3, "nothing changed yet"
    normals.fill("[[0,0,1],[0,0,1],[0,0,1],[0,0,1]]")
    normals.press("Tab")
    indices.fill("[[0,1,2],[1,3,2]]")
    indices.press("Tab")
    wait_for(lab, "s.objects[0].mesh.positions.length === 4 && s.objects[0].mesh.indices.length === 2")
    assert message.is_hidden()
    lab.page.locator('.ctl[data-field="objects.0.mesh.primitive"]').hover()
    assert len(lab.page.locator("#gl-call").inner_text()) < 200, "the call bar names the mesh, not its numbers"


def test_typing_as_the_arrays_open_replaces_them(lab: LabPage) -> None:
    """A box typed into at once as "Edit the arrays" opens gets what was typed, not the arrays with
    it added after them. The disclosure's `toggle` event comes a task after the click that opens it;
    a loaded machine (twice in CI) let a test select the still empty box and type in between, and the
    arrays written out at `toggle` put the caret after themselves, so the typing was appended and
    refused as JSON. Here the same order is forced: click, select, a task for `toggle`, type."""
    lab.open()
    lab.load({**SCENE, "objects": [{"mesh": ONE_TRIANGLE}]})
    select_object(lab, 0)
    typed = "[[0,0,0],[2,0,0],[0,2,0]]"
    lab.page.evaluate("""async (typed) => {
        const box = document.querySelector('textarea[data-path="objects.0.mesh.positions"]');
        box.closest('details').querySelector('summary').click();
        box.focus();
        box.select();
        await new Promise((resolve) => { setTimeout(resolve, 0); });  // the toggle event's task
        document.execCommand('insertText', false, typed);
    }""", typed)
    positions = lab.page.locator('textarea[data-path="objects.0.mesh.positions"]')
    assert positions.input_value() == typed
    positions.press("Tab")
    wait_for(lab, "s.objects[0].mesh.positions[1][0] === 2")
    assert lab.page.locator('.ctl[data-field="objects.0.mesh.positions"] .msg').is_hidden()
    # the boxes not typed into were written out when it opened
    assert lab.page.locator('textarea[data-path="objects.0.mesh.indices"]').input_value() == "[[0,1,2]]"


def focused(lab: LabPage) -> str:
    return str(lab.page.evaluate("() => { const e = document.activeElement;"
                                 " return e.dataset.key || e.dataset.path || e.id || e.tagName; }"))


def test_the_focus_survives_the_rebuilds_it_causes(lab: LabPage) -> None:
    lab.open()
    lab.load(SCENE)
    lab.page.locator('[data-key="select-light-1"]').focus()
    lab.page.keyboard.press("Enter")
    lab.page.locator('article.light-card.selected[data-light="1"]').wait_for()
    assert focused(lab) == "select-light-1"
    lab.page.locator('[data-key="remove-light-1"]').focus()
    lab.page.keyboard.press("Enter")
    wait_for(lab, "s.lights.length === 1")
    assert focused(lab) == "h-lights", "the removed light's section heading, not the page"
    lab.page.locator('[data-key="material-tab-front"]').focus()
    lab.page.keyboard.press("ArrowRight")
    lab.page.locator('[data-key="material-tab-back"][aria-selected="true"]').wait_for()
    assert focused(lab) == "material-tab-back", "the focus follows the selected tab"
    lab.page.locator('[data-key="add-sphere"]').focus()
    lab.page.keyboard.press("Enter")
    wait_for(lab, "s.objects.length === 3")
    assert focused(lab) == "add-sphere"
    lab.page.locator('input[type=radio][data-path="lights.0.kind"][value="directional"]').focus()
    lab.page.keyboard.press("ArrowRight")  # to Spot: a rebuild-free change, the same radio group
    wait_for(lab, "s.lights[0].spot_cutoff === 30")
    assert lab.page.evaluate("() => document.activeElement.value") == "spot"


def test_undoing_the_opening_of_a_preset_brings_back_the_lesson_and_the_address(lab: LabPage) -> None:
    presets = [p for p in httpx.get(f"{lab.url}/api/presets").json()["data"] if p["description"]]
    lab.open()
    lab.load({**SCENE, "description": "My own lesson."})
    pick_preset(lab, presets[0]["slug"])
    lesson = lab.page.locator("#scene-description")
    lab.page.wait_for_function("(t) => document.getElementById('scene-description').textContent.includes(t)",
                               arg=presets[0]["description"][:40])
    lab.page.keyboard.press("Control+z")
    wait_for(lab, "s.description === 'My own lesson.'")
    assert lesson.inner_text() == "My own lesson."
    assert "preset=" not in lab.page.evaluate("() => location.search")
    lab.page.keyboard.press("Control+Shift+z")
    lab.page.wait_for_function("(slug) => location.search.includes(slug)", arg=presets[0]["slug"])


def test_a_change_to_the_same_value_makes_no_undo_step(lab: LabPage) -> None:
    lab.open()
    lab.load(SCENE)
    assert "open a scene" in (lab.page.locator("#undo").get_attribute("title") or "")
    lab.page.locator("#reset-view").click()  # the view is the scene's own already
    lab.page.locator("#reset-scene").click()  # and the scene is as it was opened
    assert "open a scene" in (lab.page.locator("#undo").get_attribute("title") or ""), "still the same step"


def test_removing_an_object_keeps_the_selection_on_the_object_it_was_on(lab: LabPage) -> None:
    lab.open()
    lab.load({**SCENE, "objects": [{"name": n, "mesh": {"primitive": "cube"}} for n in ("a", "b", "c")]})
    select_object(lab, 2)
    lab.page.get_by_role("button", name="remove objects[0]").click()
    wait_for(lab, "s.objects.length === 2")
    assert "objects[1]: c" in lab.page.locator("li.object-row.selected").inner_text()
    lab.page.get_by_role("button", name="draw objects[1] earlier").click()
    wait_for(lab, "s.objects[0].name === 'c'")
    assert "objects[0]: c" in lab.page.locator("li.object-row.selected").inner_text(), "moving keeps it too"


def test_a_directional_light_with_a_cone_shows_its_cone(lab: LabPage) -> None:
    """The format lets a w = 0 light have a cutoff (the spot test then sees one direction everywhere)."""
    lab.open()
    lab.load({**SCENE, "lights": [{"position": [0, 1, 1, 0], "spot_cutoff": 40, "spot_exponent": 3}]})
    cutoff = lab.page.locator('input[type=number][data-path="lights.0.spot_cutoff"]')
    assert cutoff.is_visible() and cutoff.input_value() == "40"
    assert lab.page.locator('input[type=radio][data-path="lights.0.kind"][value="directional"]').is_checked()
    type_number(lab, "lights.0.spot_cutoff", 180)
    lab.page.locator('input[type=number][data-path="camera.fovy"]').focus()  # leave the box: no cone, no controls
    lab.page.wait_for_function("() => document.querySelector('input[type=number][data-path=\"lights.0.spot_cutoff\"]')"
                               ".closest('[hidden]') !== null")
