"""Operating the lab page's controls as a student does: find the control of a scene path, bring it
into view (select its light or object, open the right tab), and type, drag, click or pick.

Controls carry `data-path` (the scene path, dotted: `lights.0.spot_cutoff`); a number has a slider
(`input[type=range]`) and a typed box (`input[type=number]`), a color a picker and four boxes
(`path.0` … `path.3`), a switch a check box, a choice a `<select>` or radio buttons.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

from .conftest import LabPage

ROOT = Path(__file__).resolve().parents[2]
SCHEMA = json.loads((ROOT / "frontend" / "src" / "scene" / "scene.schema.json").read_text(encoding="utf-8"))


def _models(node: dict[str, Any]) -> list[str]:
    if "$ref" in node:
        return [node["$ref"].rsplit("/", 1)[1]]
    if "oneOf" in node:
        return [m for alt in node["oneOf"] for m in _models(alt)]
    if "anyOf" in node:
        return [m for alt in node["anyOf"] if "$ref" in alt for m in _models(alt)]
    return []


def leaf_patterns(model: str | None = None, prefix: str = "") -> list[str]:
    """Every leaf field of the format, from the committed schema, as `lights.*.spot_cutoff` patterns.

    A field holding a model contributes that model's fields (a nullable one, such as
    `color_material`, is a leaf too: its switch); a list of models contributes its items' fields
    under `*`; anything else is a leaf.
    """
    schema = SCHEMA if model is None else SCHEMA["$defs"][model]
    out: list[str] = []
    for field, node in schema["properties"].items():
        at = f"{prefix}.{field}" if prefix else field
        direct = _models(node)
        items = _models(node["items"]) if node.get("type") == "array" and "items" in node else []
        if direct:
            if any(alt.get("type") == "null" for alt in node.get("anyOf", [])):
                out.append(at)
            for m in direct:
                out.extend(leaf_patterns(m, at))
        elif items:
            for m in items:
                out.extend(leaf_patterns(m, f"{at}.*"))
        else:
            out.append(at)
    return list(dict.fromkeys(out))


def scene(lab: LabPage) -> dict[str, Any]:
    return dict(lab.page.evaluate("() => window.lightlab.getScene()"))


def value_at(lab: LabPage, path: str) -> Any:
    value: Any = scene(lab)
    for part in path.split("."):
        value = value[int(part)] if isinstance(value, list) else value[part]
    return value


def wait_for(lab: LabPage, predicate: str, timeout: int = 10_000) -> None:
    """Wait until `predicate` (JS, of the current scene `s`) holds."""
    lab.page.wait_for_function(f"() => {{ const s = window.lightlab.getScene(); return {predicate}; }}",
                               timeout=timeout)


def select_light(lab: LabPage, i: int) -> None:
    card = lab.page.locator(f'article.light-card[data-light="{i}"]')
    if "selected" not in (card.get_attribute("class") or ""):
        card.locator('[data-role="select-light"]').click()
        lab.page.locator(f'article.light-card.selected[data-light="{i}"]').wait_for()


def select_object(lab: LabPage, k: int, side: str | None = None) -> None:
    row = lab.page.locator(f'li.object-row[data-object="{k}"]')
    if "selected" not in (row.get_attribute("class") or ""):
        row.locator('[data-role="select-object"]').click()
        lab.page.locator(f'li.object-row.selected[data-object="{k}"]').wait_for()
    if side is not None:
        tab = lab.page.locator(f'[role="tab"][data-side="{side}"]')
        if tab.get_attribute("aria-selected") != "true":
            tab.click()
            lab.page.locator(f'[role="tab"][data-side="{side}"][aria-selected="true"]').wait_for()


def reveal(lab: LabPage, path: str) -> None:
    """Bring the control of `path` onto the page: select its light, or its object and material side."""
    parts = path.split(".")
    if parts[0] == "lights":
        select_light(lab, int(parts[1]))
    elif parts[0] == "objects":
        side = None
        if len(parts) > 2 and parts[2] == "material":
            side = "back" if len(parts) > 3 and parts[3] == "back" else "front"
        select_object(lab, int(parts[1]), side)


def type_number(lab: LabPage, path: str, value: float) -> None:
    """Type into the number box of `path`, then leave it (Tab), as a student does."""
    box = lab.page.locator(f'input[type=number][data-path="{path}"]')
    box.fill(repr(value))
    box.press("Tab")


def set_through_page(lab: LabPage, path: str, value: Any) -> None:
    """Set `path` to `value` through its control, whatever kind of control it is."""
    reveal(lab, path)
    page = lab.page
    if isinstance(value, bool):
        box = page.locator(f'input[type=checkbox][data-path="{path}"]')
        box.scroll_into_view_if_needed()
        if box.is_checked() != value:
            box.click()
        return
    if isinstance(value, (int, float)):
        type_number(lab, path, value)
        return
    if isinstance(value, str):
        select = page.locator(f'select[data-path="{path}"]')
        if select.count() == 1:
            select.select_option(value)
            return
        radio = page.locator(f'input[type=radio][data-path="{path}"][value="{value}"]')
        if radio.count() == 1:
            page.locator(f'label[for="{radio.get_attribute("id")}"]').click()
            return
        text = page.locator(f'input[type=text][data-path="{path}"], textarea[data-path="{path}"]')
        text.fill(value)
        text.press("Tab")
        return
    if isinstance(value, list) and all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in value):
        for n, v in enumerate(value):
            type_number(lab, f"{path}.{n}", v)
        return
    # an inline mesh's array: its JSON box (behind "Edit the arrays"), applied when left
    box = page.locator(f'textarea[data-path="{path}"]')
    details = box.locator("xpath=ancestor::details[1]")
    if details.get_attribute("open") is None:
        details.locator("summary").click()
    box.fill("" if value is None else json.dumps(value))
    # marked, so that a failure can tell whether the page replaced the box before it was left
    box.evaluate("el => { el.dataset.typedByTest = '1'; }")
    box.press("Tab")
