"""Every leaf field of the scene format's schema can be set from the page's own controls.

The leaves come from the committed schema (not from a list kept here), so a field added to the
format fails this test until the page has a control for it. Each is set through its control (typed,
picked, ticked) and read back with `getScene()`; union members (each mesh kind, each transform op,
the ortho camera) are reached through the page too, by its kind menus.
"""

from __future__ import annotations

import math
import time
from typing import Any

import pytest

from .conftest import LabPage
from .controls import leaf_patterns, reveal, scene, set_through_page, value_at, wait_for

RICH: dict[str, Any] = {
    "format": "lightlab-scene/1",
    "viewport": {"width": 160, "height": 120},
    "lights": [
        {"position": [1, 2, 3, 1], "spot_cutoff": 30, "spot_direction": [0, -1, -1], "frame": "model",
         "transform": [{"translate": [0, 0.5, 0]}, {"rotate": [20, 0, 1, 0]}, {"scale": [1, 1, 1]}]},
        {"position": [-1, 1, 1, 0], "diffuse": [0.3, 0.3, 0.4, 1]},
    ],
    "objects": [
        {"name": "ball", "mesh": {"primitive": "sphere", "slices": 12, "stacks": 6},
         "transform": [{"translate": [-0.5, 0, 0]}, {"rotate": [10, 1, 0, 0]}, {"scale": [1, 1, 1]}],
         "material": {"back": {"ambient": [0.1, 0, 0, 1], "diffuse": [0.5, 0, 0, 1], "specular": [0, 0, 0, 1],
                               "emission": [0, 0, 0, 1], "shininess": 5}}},
        {"mesh": {"primitive": "cube", "size": 0.5}},
        {"mesh": {"primitive": "plane", "nx": 2, "nz": 2}, "transform": [{"translate": [0, -1, 0]}]},
        {"mesh": {"primitive": "torus", "sides": 8, "rings": 12}},
        {"mesh": {"asset": "gem"}},
        {"mesh": {"positions": [[0, 0, 0], [1, 0, 0], [0, 1, 0]], "normals": [[0, 0, 1]] * 3,
                  "indices": [[0, 1, 2]], "colors": [[1, 1, 1, 1]] * 3}},
    ],
    "color_material": {"face": "front", "mode": "diffuse"},
}

# which object of RICH has the mesh a field belongs to; which transform op a kind is
MESH_OBJECT = {"radius": 0, "slices": 0, "stacks": 0, "size": 1, "width": 2, "depth": 2, "nx": 2, "nz": 2,
               "major_radius": 3, "minor_radius": 3, "sides": 3, "rings": 3, "asset": 4,
               "positions": 5, "normals": 5, "indices": 5, "colors": 5}
OP_INDEX = {"translate": 0, "rotate": 1, "scale": 2}

# values that a field's own range cannot suggest (cross-field rules: near < far, up off the view)
NEW_VALUES: dict[str, Any] = {
    "title": "Every field", "description": "Set from the page.", "objects.*.name": "renamed",
    "viewport.width": 170, "viewport.height": 110,
    "camera.eye": [0.5, 1.5, 6], "camera.center": [0, 0.25, 0], "camera.up": [0.1, 1, 0],
    "camera.fovy": 50, "camera.near": 0.5, "camera.far": 40,
    "camera.left": -3, "camera.right": 3, "camera.bottom": -2.5, "camera.top": 2.5,
    "lights.*.position": [1.5, 2.5, 2, 1], "lights.*.spot_direction": [0.25, -1, -0.5],
    "lights.*.spot_cutoff": 42.5, "lights.*.transform.*.rotate": [35, 0, 1, 0.5],
    "objects.*.transform.*.rotate": [25, 1, 1, 0],
    "objects.*.mesh.asset": "teapot",
    "objects.*.mesh.positions": [[0, 0, 0], [1.5, 0, 0], [0, 1.5, 0]],
    "objects.*.mesh.normals": [[0, 0, 1], [0, 0.6, 0.8], [0, 0, 1]],
    "objects.*.mesh.indices": [[0, 2, 1]],
    "objects.*.mesh.colors": [[1, 0, 0, 1], [0, 1, 0, 1], [0, 0, 1, 1]],
}
# set last, by the menus and switches that change a value's kind; checked separately
KIND_LEAVES = {"format", "camera.projection", "objects.*.mesh.primitive", "color_material", "objects.*.material.back",
               "lights.*.frame"}
ORTHO_ONLY = {"camera.left", "camera.right", "camera.bottom", "camera.top"}


def concrete(pattern: str) -> str:
    """A path of RICH that has the field of `pattern`."""
    parts = pattern.split(".")
    out: list[str] = []
    for n, part in enumerate(parts):
        if part != "*":
            out.append(part)
        elif parts[n - 1] == "lights":
            out.append("0")
        elif parts[n - 1] == "objects":
            out.append(str(MESH_OBJECT.get(parts[-1], 0) if "mesh" in parts else 0))
        else:  # a transform op
            out.append(str(OP_INDEX[parts[n + 1]]))
    return ".".join(out)


def schema_node(pattern: str) -> dict[str, Any]:
    from .controls import SCHEMA

    node: dict[str, Any] = SCHEMA
    for part in pattern.split("."):
        if part == "*":
            node = node["items"]
            continue
        while "properties" not in node or part not in node["properties"]:
            if "$ref" in node:
                node = SCHEMA["$defs"][node["$ref"].rsplit("/", 1)[1]]
            elif "oneOf" in node or "anyOf" in node:
                alternatives = [a for a in node.get("oneOf", node.get("anyOf", [])) if "$ref" in a]
                node = next(SCHEMA["$defs"][a["$ref"].rsplit("/", 1)[1]] for a in alternatives
                            if part in SCHEMA["$defs"][a["$ref"].rsplit("/", 1)[1]]["properties"])
            else:
                raise KeyError(pattern)
        node = node["properties"][part]
    return node


def new_value(pattern: str, current: Any) -> Any:
    """A valid value other than `current`, from the field's schema (or NEW_VALUES)."""
    if pattern in NEW_VALUES:
        return NEW_VALUES[pattern]
    node = schema_node(pattern)
    alternatives = [a for a in node.get("anyOf", [node]) if a.get("type") != "null" and "const" not in a]
    node = {**node, **alternatives[0]} if alternatives else node
    kind = node.get("type")
    if isinstance(current, bool):
        return not current
    if "enum" in node:
        values = node["enum"]
        return values[(values.index(current) + 1) % len(values)]
    if kind in ("number", "integer"):
        low = node.get("minimum", node.get("exclusiveMinimum", None))
        high = node.get("maximum", node.get("exclusiveMaximum", None))
        candidate = low + (high - low) * 0.375 if low is not None and high is not None else (current or 0) + 0.75
        return round(candidate) if kind == "integer" else candidate
    if kind == "array" and isinstance(current, list) and all(isinstance(v, (int, float)) for v in current):
        return [round(0.2 + 0.15 * n, 2) for n in range(len(current))]  # an rgba, or a vector
    if kind == "string":
        return f"{current}-changed"
    raise AssertionError(f"no new value for {pattern} ({node})")


def same(a: Any, b: Any) -> bool:
    if isinstance(a, (int, float)) and isinstance(b, (int, float)) and not isinstance(a, bool):
        return math.isclose(a, b, rel_tol=1e-9, abs_tol=1e-12)
    if isinstance(a, list) and isinstance(b, list):
        return len(a) == len(b) and all(same(x, y) for x, y in zip(a, b, strict=True))
    return bool(a == b)


def settled_value(lab: LabPage, path: str, target: Any, timeout_s: float = 5.0) -> Any:
    """The scene's value at `path` once it is `target`, or after `timeout_s`: some controls apply on
    `change` (an inline mesh's array box when it is left), which a loaded machine may run after the
    test's next read."""
    deadline = time.monotonic() + timeout_s
    got = value_at(lab, path)
    while not same(got, target) and time.monotonic() < deadline:
        time.sleep(0.05)
        got = value_at(lab, path)
    return got


def control_state(lab: LabPage, path: str) -> dict[str, Any]:
    """What the page shows at `path`'s control, for a failure's message: its value, its message,
    whether it is the box the test typed into (an array box is marked) or a new one, and the focus."""
    return dict(lab.page.evaluate("""(path) => {
        const el = document.querySelector(`[data-path="${path}"]:not([type=range])`);
        const line = el?.closest('.ctl');
        return { found: el !== null, value: el?.value ?? null, typedInto: el?.dataset.typedByTest === '1',
                 open: el?.closest('details')?.open ?? null, message: line?.querySelector('.msg')?.textContent ?? null,
                 focus: document.activeElement?.getAttribute('data-path') ?? document.activeElement?.tagName ?? null };
    }""", path))


def test_the_schema_has_every_kind_of_leaf() -> None:
    leaves = leaf_patterns()
    assert len(leaves) >= 82
    for expected in ("lights.*.spot_cutoff", "objects.*.mesh.radius", "objects.*.material.back.shininess",
                     "camera.left", "objects.*.mesh.colors", "lights.*.transform.*.rotate"):
        assert expected in leaves


@pytest.fixture
def rich(lab: LabPage) -> LabPage:
    lab.open()
    lab.load(RICH)
    return lab


def test_every_leaf_field_can_be_set_from_the_page(rich: LabPage) -> None:
    lab = rich
    done: list[str] = []
    leaves = [p for p in leaf_patterns() if p not in KIND_LEAVES and p not in ORTHO_ONLY]
    for pattern in leaves:
        path = concrete(pattern)
        target = new_value(pattern, value_at(lab, path))
        set_through_page(lab, path, target)
        got = settled_value(lab, path, target)
        assert same(got, target), (f"{pattern}: set {target!r} through the page, the scene has {got!r}; "
                                   f"the page: {control_state(lab, path)}")
        done.append(pattern)

    # the ortho camera's box: switch the projection with its menu, then set its fields
    set_through_page(lab, "camera.projection", "ortho")
    wait_for(lab, "s.camera.projection === 'ortho'")
    for pattern in sorted(ORTHO_ONLY | {"camera.near", "camera.far"}):
        target = {"camera.near": -5, "camera.far": 8}.get(pattern, new_value(pattern, value_at(lab, pattern)))
        set_through_page(lab, pattern, target)
        assert same(value_at(lab, pattern), target), pattern
        done.append(pattern)
    set_through_page(lab, "camera.projection", "perspective")
    wait_for(lab, "s.camera.projection === 'perspective'")
    done.append("camera.projection")

    # the kind of a mesh, by its menu: every primitive
    reveal(lab, "objects.1")
    for primitive in ("sphere", "plane", "torus", "cube"):
        lab.page.locator('select[data-role="kind"][data-path="objects.1.mesh"]').select_option(primitive)
        wait_for(lab, f"s.objects[1].mesh.primitive === '{primitive}'")
    done.append("objects.*.mesh.primitive")

    # the switches of the optional parts: glColorMaterial and a back material of its own
    set_through_page(lab, "color_material", False)
    wait_for(lab, "s.color_material === null")
    set_through_page(lab, "color_material", True)
    wait_for(lab, "s.color_material !== null && s.color_material.mode === 'ambient_and_diffuse'")
    done.append("color_material")
    set_through_page(lab, "objects.0.material.back", False)
    wait_for(lab, "s.objects[0].material.back === null")
    set_through_page(lab, "objects.0.material.back", True)
    wait_for(lab, "s.objects[0].material.back !== null")
    done.append("objects.*.material.back")

    # a light's frame (leaving the model frame drops its transform, so it comes last)
    for frame in ("eye", "world", "model"):
        set_through_page(lab, "lights.0.frame", frame)
        wait_for(lab, f"s.lights[0].frame === '{frame}'")
    done.append("lights.*.frame")

    # the format has one value: the page shows it
    assert lab.page.locator('output[data-path="format"]').inner_text() == "lightlab-scene/1"
    done.append("format")

    assert set(done) == set(leaf_patterns()), "every leaf of the schema was set"
    assert lab.page.locator("#error").is_hidden(), lab.page.locator("#error").inner_text()
    assert scene(lab)["title"] == "Every field"
