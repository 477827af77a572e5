"""One APIRouter per resource: render, presets, meshes, compare, health."""
