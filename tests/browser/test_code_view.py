"""The scene as live OpenGL code in the page: the listing is the program `lightlab code` writes, it
follows every change with the changed lines highlighted, its numbers can be typed, dragged and
stepped (the scene follows, one undo step each), and the whole program can be edited as text and
read back, with the line of anything the reader cannot take.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import pytest

from lightlab.code import write_program
from lightlab.scene import parse_scene

from .conftest import LabPage
from .controls import scene, select_light, type_number, value_at, wait_for

SCENE: dict[str, Any] = {
    "format": "lightlab-scene/1",
    "title": "Code view",
    "viewport": {"width": 160, "height": 120},
    "lights": [{"position": [0, 2, 1, 1], "spot_cutoff": 30, "spot_direction": [0, -1, -0.5]}],
    "objects": [{"name": "ball", "mesh": {"primitive": "sphere", "slices": 16, "stacks": 8}}],
}


@pytest.fixture
def code(lab: LabPage) -> LabPage:
    lab.open()
    lab.load(SCENE)
    lab.page.locator("#tab-code").click()
    lab.page.locator("ol.listing li").first.wait_for(timeout=30_000)
    return lab


def listing_line(lab: LabPage, text: str) -> Any:
    return lab.page.locator("ol.listing li", has_text=text)


def test_the_listing_is_the_program_and_follows_every_change(code: LabPage) -> None:
    lab = code
    program = write_program(parse_scene(SCENE)).text.split("\n")
    shown = lab.page.locator("ol.listing li:not(.folded)")
    first_shown = int(shown.first.get_attribute("data-line") or 0)
    assert shown.first.inner_text().rstrip("\u200b") == program[first_shown - 1]
    assert listing_line(lab, "glLightf(GL_LIGHT0, GL_SPOT_CUTOFF, 30.0);").count() == 1
    assert lab.page.locator("ol.listing li.folded").count() == 1, "the shapes' loops are folded"
    lab.page.locator("#tab-controls").click()
    select_light(lab, 0)
    type_number(lab, "lights.0.spot_cutoff", 12.5)
    lab.page.locator("#tab-code").click()
    changed = lab.page.locator("ol.listing li.changed")
    changed.first.wait_for(timeout=30_000)
    assert changed.all_inner_texts() == ["  glLightf(GL_LIGHT0, GL_SPOT_CUTOFF, 12.5);"]
    # a change of structure: the new light's lines appear, highlighted
    lab.page.locator("#tab-controls").click()
    lab.page.locator('[data-role="add-light"]').click()
    lab.page.locator("#tab-code").click()
    lab.page.wait_for_function("() => [...document.querySelectorAll('ol.listing li.changed')]"
                               ".some((li) => li.textContent.includes('GL_LIGHT1, GL_DIFFUSE'))", timeout=30_000)


def test_a_number_of_the_listing_can_be_typed_dragged_and_stepped(code: LabPage) -> None:
    lab = code
    number = lab.page.locator('ol.listing .num[data-path="lights.0.spot_cutoff"]')
    number.click()
    box = lab.page.locator("ol.listing input.num-input")
    box.fill("20")
    box.press("Enter")
    wait_for(lab, "s.lights[0].spot_cutoff === 20")
    lab.page.wait_for_function("() => document.querySelector('ol.listing .num[data-path=\"lights.0.spot_cutoff\"]')"
                               ".textContent === '20.0'", timeout=30_000)
    # a drag sideways scrubs it, in one undo step
    number = lab.page.locator('ol.listing .num[data-path="lights.0.spot_cutoff"]')
    where = number.bounding_box()
    assert where is not None
    x, y = where["x"] + where["width"] / 2, where["y"] + where["height"] / 2
    lab.page.mouse.move(x, y)
    lab.page.mouse.down()
    for n in range(1, 9):
        lab.page.mouse.move(x + 10 * n, y)
    lab.page.mouse.up()
    dragged = value_at(lab, "lights.0.spot_cutoff")
    assert dragged > 25
    lab.page.keyboard.press("Control+z")
    wait_for(lab, "s.lights[0].spot_cutoff === 20")
    # the arrow keys step it
    lab.page.locator('ol.listing .num[data-path="lights.0.spot_cutoff"]').focus()
    lab.page.keyboard.press("ArrowUp")
    wait_for(lab, "s.lights[0].spot_cutoff === 20.5")  # GL_SPOT_CUTOFF's slider step
    # and a value the format does not allow is refused with its path, changing nothing
    lab.page.locator('ol.listing .num[data-path="objects.0.mesh.slices"]').click()
    box = lab.page.locator("ol.listing input.num-input")
    box.fill("2")
    box.press("Enter")
    assert "objects[0].mesh.slices: must be in [3, 512]" in lab.page.locator(".code-error").inner_text()
    assert scene(lab)["objects"][0]["mesh"]["slices"] == 16


HAND = """
#define W 160
#define H 120
void myinit(void) {
  glEnable(GL_DEPTH_TEST);
  glEnable(GL_LIGHTING);
  glEnable(GL_LIGHT0);
  glShadeModel(GL_FLAT);
}
void draw(void) {
  glViewport(0, 0, W, H);
  glMatrixMode(GL_PROJECTION);
  glLoadIdentity();
  gluPerspective(40.0, (double)W / H, 0.5, 20.0);
  glMatrixMode(GL_MODELVIEW);
  glLoadIdentity();
  gluLookAt(0, 0, 4, 0, 0, 0, 0, 1, 0);
  lab_torus("ring", 0.7, 0.3, 12, 24);
}
"""


def test_the_program_edited_as_text_reads_back_into_the_scene(code: LabPage, tmp_path: Path) -> None:
    lab = code
    with lab.page.expect_download() as download:
        lab.page.locator('[data-role="code-download"]').click()
    saved = tmp_path / download.value.suggested_filename
    download.value.save_as(saved)
    assert saved.name == "scene.c"
    assert saved.read_text() == write_program(parse_scene(SCENE)).text
    lab.page.locator('[data-role="code-edit"]').click()
    text = lab.page.locator("textarea.code-text")
    assert text.input_value() == saved.read_text()
    text.fill(HAND.replace("lab_torus", "glutSolidTorus"))
    lab.page.locator('[data-role="code-read"]').click()
    error = lab.page.locator(".code-error")
    error.wait_for(state="visible", timeout=30_000)
    assert error.inner_text().startswith("line 18: glutSolidTorus is not in the subset")
    selected = lab.page.evaluate("() => { const t = document.querySelector('textarea.code-text');"
                                 " return t.value.slice(t.selectionStart, t.selectionEnd); }")
    assert "glutSolidTorus" in selected, "the caret is on the line the reader refused"
    assert scene(lab)["title"] == "Code view", "nothing changed"
    text.fill(HAND)
    lab.page.locator('[data-role="code-read"]').click()
    wait_for(lab, "s.objects.length === 1 && s.objects[0].mesh.primitive === 'torus'", timeout=30_000)
    got = scene(lab)
    assert got["shade_model"] == "flat" and got["camera"]["fovy"] == 40 and got["objects"][0]["name"] == "ring"
    lab.page.keyboard.press("Control+z")
    wait_for(lab, "s.title === 'Code view'")
