"""The field reference of docs/scene-format.md, generated from the scene model and its JSON Schema.

    .venv/bin/python scripts/gen_scene_docs.py            # rewrite the generated section
    .venv/bin/python scripts/gen_scene_docs.py --check    # exit 1 if it is stale; write nothing

Only the text between `BEGIN` and `END` (two HTML comments) is generated; the introduction around
them is written by hand and kept. One table per model, in the order a scene reaches them from its
top level, one row per field in definition order: the JSON path (`lights[i].spot_cutoff`), the type,
the default, the range (the bounds the JSON Schema and the validator check), the OpenGL call and the
description. All of it comes from `lightlab.scene.model`: the types, bounds and descriptions from
the JSON Schema generated from it (the committed `frontend/src/scene/scene.schema.json` is the same
text, kept fresh by its own test), the field order and the defaults of fields whose default is
built (`default_factory`, absent from the schema) from the pydantic models themselves.

A description that stands for an OpenGL call starts with the call in backticks and a colon (see the
model's docstring); that call fills the OpenGL column, and a field the lab adds shows a dash there.
"""

from __future__ import annotations

import argparse
import json
import re
import sys
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from pydantic import BaseModel
from pydantic.fields import FieldInfo

from lightlab.scene import model as m
from lightlab.scene.schema import scene_schema

ROOT = Path(__file__).resolve().parents[1]
DOC_PATH = ROOT / "docs" / "scene-format.md"
ROOT_MODEL = "LightlabScene"  # the schema's title, which stands for `Scene`

BEGIN = ("<!-- BEGIN GENERATED FIELD REFERENCE: written by scripts/gen_scene_docs.py from the scene model; "
         "do not edit by hand, run `.venv/bin/python scripts/gen_scene_docs.py` -->")
END = "<!-- END GENERATED FIELD REFERENCE -->"
HEADER = ("| JSON path | Type | Default | Range | OpenGL | Description |", "|---|---|---|---|---|---|")
NO_CALL = "—"
INDEX_NAMES = "ijk"
# One or more calls in backticks (joined by " + ", " / " or " or "), then ": " and the prose.
_CALL = re.compile(r"^(`gl[^`]*`(?:(?: \+ | / | or )`gl[^`]*`)*): (.*)$", re.DOTALL)


@dataclass(frozen=True)
class Section:
    """A model and the JSON paths a scene reaches it at (the first names its rows)."""

    name: str
    model: type[BaseModel]
    paths: list[str]


def split_call(description: str) -> tuple[str, str]:
    """(the OpenGL call, the prose) of a field's description; the call is NO_CALL where there is none."""
    found = _CALL.match(description)
    if found is None:
        return NO_CALL, description
    prose = found.group(2)
    return found.group(1), prose[:1].upper() + prose[1:]


def _model(name: str) -> type[BaseModel]:
    found = m.Scene if name == ROOT_MODEL else getattr(m, name)
    assert isinstance(found, type) and issubclass(found, BaseModel), name
    return found


def _ref_name(ref: str) -> str:
    return ref.removeprefix("#/$defs/")


def _refs(node: dict[str, Any]) -> list[str]:
    """The models a property's schema refers to, the array items' included, in schema order."""
    if "$ref" in node:
        return [_ref_name(node["$ref"])]
    found: list[str] = []
    for key in ("oneOf", "anyOf"):
        for alt in node.get(key, []):
            found += _refs(alt)
    if isinstance(node.get("items"), dict):
        found += _refs(node["items"])
    return found


def _is_array_of_models(node: dict[str, Any]) -> bool:
    return node.get("type") == "array" and isinstance(node.get("items"), dict) and bool(_refs(node["items"]))


def sections(schema: dict[str, Any]) -> list[Section]:
    """Every model, breadth first from the scene in field order, with every path it is reached at."""
    found: dict[str, Section] = {ROOT_MODEL: Section(ROOT_MODEL, m.Scene, [""])}
    queue = [ROOT_MODEL]
    while queue:
        section = found[queue.pop(0)]
        props = _properties(schema, section.name)
        for path in section.paths[:1]:
            depth = path.count("[")
            for field in section.model.model_fields:
                node = props[field]
                child = f"{path}.{field}" if path else field
                if _is_array_of_models(node):
                    child += f"[{INDEX_NAMES[depth]}]"
                for name in _refs(node):
                    if name not in found:
                        found[name] = Section(name, _model(name), [])
                        queue.append(name)
                    if child not in found[name].paths:
                        found[name].paths.append(child)
    return list(found.values())


def _properties(schema: dict[str, Any], name: str) -> dict[str, Any]:
    node = schema if name == ROOT_MODEL else schema["$defs"][name]
    props: dict[str, Any] = node["properties"]
    return props


# ---------------------------------------------------------------- cells


def plain(value: Any) -> Any:
    """JSON data with whole floats written as integers (`[0, 0, 5]`, as one writes a scene)."""
    if isinstance(value, float) and value.is_integer():
        return int(value)
    if isinstance(value, (list, tuple)):
        return [plain(v) for v in value]
    if isinstance(value, dict):
        return {k: plain(v) for k, v in value.items()}
    return value


def json_text(value: Any) -> str:
    return json.dumps(plain(value), ensure_ascii=False)


def _number(x: float) -> str:
    return json_text(x)


def default_cell(field: FieldInfo, node: dict[str, Any]) -> str:
    """`required`, or the default as JSON; a built default (a model) is `{}`: every field at its default."""
    if field.is_required():
        return "required"
    if field.default_factory is not None:
        built = field.default_factory()  # type: ignore[call-arg]
        return f"`{{}}` ({type(built).__name__} defaults)" if isinstance(built, BaseModel) else f"`{json_text(built)}`"
    return f"`{json_text(node.get('default', field.default))}`"


def type_cell(node: dict[str, Any]) -> str:
    if "$ref" in node:
        name = _ref_name(node["$ref"])
        return f"[{name}](#{name.lower()})"
    if "oneOf" in node:
        return " or ".join(type_cell(alt) for alt in node["oneOf"])
    if "anyOf" in node:
        kinds: list[str] = []
        for alt in node["anyOf"]:
            kind = type_cell(alt)
            if kind not in kinds:
                kinds.append(kind)
        if "number" in kinds and "integer" in kinds:  # a constant like 180 among the numbers
            kinds.remove("integer")
        return " or ".join(kinds)
    if "const" in node:
        return _json_type(node["const"])
    if "enum" in node:
        return _json_type(node["enum"][0])
    json_type = node.get("type")
    if json_type == "array":
        if "prefixItems" in node:
            items = [type_cell(item) for item in node["prefixItems"]]
            if len(set(items)) == 1:
                return f"array of {len(items)} {items[0]}s"
            return "[" + ", ".join(items) + "]"
        return f"array of ({type_cell(node['items'])})"
    assert isinstance(json_type, str), node
    return json_type


def _json_type(value: Any) -> str:
    if isinstance(value, bool):
        return "boolean"
    if isinstance(value, str):
        return "string"
    return "integer" if isinstance(value, int) else "number"


def range_cell(node: dict[str, Any]) -> str:
    """What the schema allows beyond the type (the validator checks the same)."""
    if "$ref" in node or "oneOf" in node:
        return NO_CALL
    if "anyOf" in node:
        parts = [range_cell(alt) for alt in node["anyOf"]]
        # an object's range is its own table's; `or null` alone would read as the only value allowed
        return NO_CALL if NO_CALL in parts else " or ".join(parts)
    if "const" in node:
        return f"`{json_text(node['const'])}`"
    if "enum" in node:
        return ", ".join(f"`{json_text(v)}`" for v in node["enum"])
    kind = node.get("type")
    if kind == "null":
        return "`null`"
    if kind == "boolean":
        return "`true`, `false`"
    if kind in ("number", "integer"):
        # an unbounded integer is an index, whose bound is another field's length (said in its description)
        return _interval(node) or ("any finite number" if kind == "number" else NO_CALL)
    if kind == "string":
        lo, hi = node.get("minLength"), node.get("maxLength")
        if lo and hi:
            return f"{lo} to {hi} characters"
        return f"at most {hi} characters" if hi else "any"
    if kind == "array":
        if "prefixItems" in node:
            inner = {range_cell(item) for item in node["prefixItems"]}
            if inner == {"any finite number"}:
                return "any finite numbers"
            return inner.pop() if len(inner) == 1 else NO_CALL
        lo, hi = node.get("minItems"), node.get("maxItems")
        count = (f"{lo} to {hi} items" if lo and hi else f"at most {hi} items" if hi
                 else f"at least {lo} item{'s' if lo != 1 else ''}" if lo else "")
        inner_range = range_cell(node["items"])
        if inner_range == NO_CALL:
            return count or NO_CALL
        return f"{count}; each: {inner_range}" if count else f"each: {inner_range}"
    return NO_CALL


def _interval(node: dict[str, Any]) -> str:
    lo = node.get("minimum", node.get("exclusiveMinimum"))
    hi = node.get("maximum", node.get("exclusiveMaximum"))
    lo_open, hi_open = "exclusiveMinimum" in node, "exclusiveMaximum" in node
    if lo is not None and hi is not None:
        return f"{'(' if lo_open else '['}{_number(lo)}, {_number(hi)}{')' if hi_open else ']'}"
    if lo is not None:
        return f"{'>' if lo_open else '>='} {_number(lo)}"
    if hi is not None:
        return f"{'<' if hi_open else '<='} {_number(hi)}"
    return ""


def _cell(text: str) -> str:
    return " ".join(text.split()).replace("|", "\\|")


# ---------------------------------------------------------------- the section


def reference_text() -> str:
    """The generated section, markers included."""
    schema = scene_schema()
    out = [BEGIN, ""]
    for section in sections(schema):
        node = schema if section.name == ROOT_MODEL else schema["$defs"][section.name]
        title = "Scene" if section.name == ROOT_MODEL else section.name
        where = ("The document itself." if section.paths == [""]
                 else "At " + " and ".join(f"`{p}`" for p in section.paths) + ".")
        out += [f"### {title}", "", _cell(f"{where} {node.get('description', '')}"), "", *HEADER]
        props = _properties(schema, section.name)
        prefix = section.paths[0]
        for name, field in section.model.model_fields.items():
            prop = props[name]
            call, prose = split_call(prop.get("description", ""))
            path = f"{prefix}.{name}" if prefix else name
            cells = [f"`{path}`", type_cell(prop), default_cell(field, prop), range_cell(prop), call, prose]
            out.append("| " + " | ".join(_cell(c) for c in cells) + " |")
        out.append("")
    out.append(END)
    return "\n".join(out)


def rendered(doc: str) -> str:
    """`doc` with its generated section replaced by a fresh one; the markers must be there once each."""
    start, end = doc.find(BEGIN), doc.find(END)
    if doc.count(BEGIN) != 1 or doc.count(END) != 1 or end < start:
        raise SystemExit(f"{DOC_PATH.relative_to(ROOT)}: needs the marker lines {BEGIN!r} and then {END!r}, "
                         "once each, around the generated section")
    return doc[:start] + reference_text() + doc[end + len(END):]


def is_stale() -> bool:
    doc = DOC_PATH.read_text(encoding="utf-8")
    return rendered(doc) != doc


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0] if __doc__ else None)
    parser.add_argument("--check", action="store_true", help="exit 1 if the generated section is stale; write nothing")
    args = parser.parse_args(argv)
    if not DOC_PATH.is_file():
        print(f"{DOC_PATH.relative_to(ROOT)} is missing: it holds the hand-written introduction and the markers "
              "this script fills in", file=sys.stderr)
        return 1
    if args.check:
        if is_stale():
            print(f"stale: {DOC_PATH.relative_to(ROOT)} (run: .venv/bin/python scripts/gen_scene_docs.py)")
            return 1
        return 0
    DOC_PATH.write_text(rendered(DOC_PATH.read_text(encoding="utf-8")), encoding="utf-8")
    print(f"wrote {DOC_PATH.relative_to(ROOT)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
