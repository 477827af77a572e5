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
