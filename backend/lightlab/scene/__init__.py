"""The scene format: pydantic models (the source of truth), validation and the JSON Schema."""

from .model import FORMAT, Light, Material, Scene, SceneObject
from .validate import SceneError, SceneLimits, load_scene, parse_scene

__all__ = ["FORMAT", "Light", "Material", "Scene", "SceneError", "SceneLimits", "SceneObject", "load_scene",
           "parse_scene"]
