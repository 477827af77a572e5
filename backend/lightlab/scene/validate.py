"""Where a scene enters: parse JSON, validate it once, and name the first bad value by its path.

Every error reads `path: what is wrong, and what is allowed`, for example
`lights[2].spot_cutoff: must be in [0, 90] or exactly 180 (got 95)`. The same wording is used by
the CLI, the service and (through the shared bad-scene vectors) the browser.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from pydantic import BaseModel, ValidationError
from pydantic_core import ErrorDetails

from .. import jsontext
from .model import Scene

# Discriminator tags pydantic puts into error locations; they are not part of the JSON path.
_UNION_TAGS = {"sphere", "cube", "plane", "torus", "asset", "inline", "translate", "rotate", "scale",
               "perspective", "ortho"}


class SceneError(ValueError):
    """A scene that is not valid: `path` names the bad value (`""` for the document itself)."""

    def __init__(self, path: str, message: str) -> None:
        super().__init__(f"{path}: {message}" if path else message)
        self.path = path
        self.message = message


def format_path(loc: tuple[int | str, ...]) -> str:
    """`('lights', 2, 'spot_cutoff')` -> `lights[2].spot_cutoff`, without pydantic's union tags."""
    out = ""
    for i, part in enumerate(loc):
        if isinstance(part, int):
            out += f"[{part}]"
        elif not _is_union_tag(loc, i):
            out += f".{part}" if out else part
    return out


def _allowed_fields(loc: tuple[int | str, ...]) -> list[str] | None:
    """The field names of the model that holds `loc[-1]`, for 'unknown field' messages."""
    from . import model as m

    tagged: dict[str, type[BaseModel]] = {
        "sphere": m.SphereMesh, "cube": m.CubeMesh, "plane": m.PlaneMesh, "torus": m.TorusMesh,
        "asset": m.AssetMesh, "inline": m.InlineMesh, "perspective": m.PerspectiveCamera,
        "ortho": m.OrthoCamera, "translate": m.Translate, "rotate": m.Rotate, "scale": m.Scale,
    }
    model: type[BaseModel] | None = Scene
    for i, part in enumerate(loc[:-1]):
        if isinstance(part, int) or model is None:
            continue
        if _is_union_tag(loc, i):
            model = tagged[str(part)]
        elif part in model.model_fields:
            model = _model_of(model.model_fields[part].annotation)
        else:
            return None
    return list(model.model_fields) if model is not None else None


def _is_union_tag(loc: tuple[int | str, ...], i: int) -> bool:
    """Whether loc[i] is a discriminator tag pydantic inserted, not a field name."""
    part = loc[i]
    parent = loc[i - 1] if i > 0 else None
    grandparent = loc[i - 2] if i > 1 else None
    return part in _UNION_TAGS and (
        parent in ("mesh", "camera") or (isinstance(parent, int) and grandparent == "transform")
    )


def _model_of(annotation: Any) -> type[BaseModel] | None:
    """The BaseModel inside `X`, `X | None` or `list[X]`."""
    import typing

    if isinstance(annotation, type) and issubclass(annotation, BaseModel):
        return annotation
    for arg in typing.get_args(annotation):
        found = _model_of(arg)
        if found is not None:
            return found
    return None


def _describe(err: ErrorDetails) -> tuple[tuple[int | str, ...], str]:
    loc = tuple(err["loc"])
    kind = err["type"]
    ctx: dict[str, Any] = dict(err.get("ctx") or {})
    if kind == "semantic":
        sub = str(ctx["subpath"])
        extra: tuple[int | str, ...] = ()
        for piece in sub.replace("]", "").replace("[", ".").split("."):
            extra += (int(piece),) if piece.isdigit() else (piece,)
        return loc + extra, str(ctx["message"])
    if kind == "missing":
        return loc, "is required"
    if kind == "extra_forbidden":
        allowed = _allowed_fields(loc)
        hint = f" (allowed: {', '.join(allowed)})" if allowed else ""
        return loc, f"unknown field{hint}"
    if kind == "finite_number":
        return loc, "must be a finite number (NaN and Infinity are not allowed)"
    if kind in ("float_type", "float_parsing"):
        return loc, "must be a number"
    if kind in ("int_type", "int_parsing", "int_from_float"):
        return loc, "must be an integer"
    if kind == "bool_type":
        return loc, "must be true or false"
    if kind == "string_type":
        return loc, "must be a string"
    if kind in ("model_type", "model_attributes_type", "dict_type"):
        return loc, "must be an object"
    if kind in ("list_type", "tuple_type"):
        return loc, "must be an array"
    if kind == "too_long":
        what = "characters" if "string" in err["msg"] else "items"
        return loc, f"must have at most {ctx.get('max_length')} {what}"
    if kind == "too_short":
        what = "characters" if "string" in err["msg"] else "items"
        return loc, f"must have at least {ctx.get('min_length')} {what}"
    if kind == "string_too_long":
        return loc, f"must have at most {ctx.get('max_length')} characters"
    if kind == "string_too_short":
        return loc, f"must have at least {ctx.get('min_length')} characters"
    if kind == "literal_error":
        return loc, f"must be {ctx.get('expected', 'one of the allowed values')}"
    if kind == "json_invalid":
        return (), f"not valid JSON: {ctx.get('error', err['msg'])}"
    return loc, err["msg"][0].lower() + err["msg"][1:]


def _first_error(exc: ValidationError) -> SceneError:
    err = exc.errors(include_url=False)[0]
    loc, message = _describe(err)
    if err["type"] == "missing" and loc and isinstance(loc[-1], int):
        # a fixed-length array that is short reports its first missing item; say it as a length
        return SceneError(format_path(loc[:-1]), f"is too short: item {loc[-1]} is missing")
    return SceneError(format_path(loc), message)


@dataclass(frozen=True)
class SceneLimits:
    """What a server takes beyond the format's own rules, checked on the decoded JSON before the model
    validates it, so that an oversized scene costs no validation at all."""

    max_depth: int = jsontext.MAX_DEPTH
    max_inline_vertices: int | None = None
    max_inline_triangles: int | None = None


def _check_inline_sizes(raw: dict[str, Any], limits: SceneLimits) -> None:
    objects = raw.get("objects")
    if not isinstance(objects, list):
        return  # the model says what is wrong with it
    for k, obj in enumerate(objects):
        mesh = obj.get("mesh") if isinstance(obj, dict) else None
        if not isinstance(mesh, dict):
            continue
        for key, limit, what in (("positions", limits.max_inline_vertices, "positions"),
                                 ("indices", limits.max_inline_triangles, "triangles")):
            items = mesh.get(key)
            if limit is not None and isinstance(items, list) and len(items) > limit:
                raise SceneError(f"objects[{k}].mesh.{key}",
                                 f"has {len(items)} {what}; this server takes at most {limit} in an inline mesh "
                                 "(upload a larger mesh as a file and use it as an asset)")


def parse_scene(data: str | bytes | dict[str, Any], limits: SceneLimits | None = None) -> Scene:
    """Validate a scene given as JSON text or as already-decoded JSON.

    Raises `SceneError` naming the first bad value; JSON nested deeper than `limits.max_depth` or
    with an integer of more than Python's 4,300 digits is "not valid JSON", never a crash.
    """
    limits = limits or SceneLimits()
    if isinstance(data, dict):
        try:
            text = json.dumps(data, allow_nan=True)
        except (TypeError, ValueError, RecursionError) as exc:
            raise SceneError("", f"not JSON data: {exc}") from None
    else:
        try:
            text = data.decode("utf-8") if isinstance(data, bytes) else data
        except UnicodeDecodeError as exc:
            raise SceneError("", f"not a JSON text: byte {exc.start} is not UTF-8") from None
    try:
        # NaN stays visible, as a string, for pydantic to name
        raw = jsontext.loads(text, max_depth=limits.max_depth, parse_constant=lambda c: c)
    except jsontext.JsonTextError as exc:
        raise SceneError("", str(exc)) from None
    except json.JSONDecodeError as exc:
        raise SceneError("", f"not valid JSON: {exc.msg} at line {exc.lineno} column {exc.colno}") from exc
    if not isinstance(raw, dict):
        raise SceneError("", "a scene must be a JSON object")
    if raw.get("format") != "lightlab-scene/1":
        got = raw.get("format")
        if got is None:
            raise SceneError("format", 'is required and must be "lightlab-scene/1"')
        raise SceneError("format", f'must be "lightlab-scene/1" (got {_shown(got)})')
    _check_inline_sizes(raw, limits)
    try:
        return Scene.model_validate_json(text)
    except ValidationError as exc:
        raise _first_error(exc) from None


def _shown(value: Any, at_most: int = 60) -> str:
    """`value` as JSON, cut short: an error message never repeats a megabyte of the request."""
    text = json.dumps(value)
    return text if len(text) <= at_most else text[:at_most] + "..."


def load_scene(path: str | Path) -> Scene:
    """Read and validate a scene file; a missing or unreadable file is a `SceneError` too."""
    p = Path(path)
    try:
        data = p.read_bytes()
    except OSError as exc:
        raise SceneError("", f"cannot read {p}: {exc.strerror}") from exc
    return parse_scene(data)
