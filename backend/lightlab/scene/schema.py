"""The JSON Schema of the scene format, generated from the pydantic models.

The repository's committed copy, frontend/src/scene/scene.schema.json, is what the frontend generates its
TypeScript types from (it is no part of the installed package); a test fails when it is stale. Regenerate it
with `lightlab schema -o frontend/src/scene/scene.schema.json`.
"""

from __future__ import annotations

import json
from typing import Any

from .model import Scene


def scene_schema() -> dict[str, Any]:
    """The JSON Schema (draft 2020-12) of one scene document."""
    schema = Scene.model_json_schema(mode="validation")
    schema["$schema"] = "https://json-schema.org/draft/2020-12/schema"
    schema["$id"] = "https://lightlab.invalid/scene-format/1"
    schema["title"] = "LightlabScene"
    return schema


def schema_text() -> str:
    return json.dumps(scene_schema(), indent=2, sort_keys=True) + "\n"
