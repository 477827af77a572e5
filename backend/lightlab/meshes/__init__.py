"""Meshes: the primitives (docs/primitives.md), inline data and mesh files (shipped assets and uploads)."""

from .assets import DEFAULT_LIBRARY, AssetError, AssetLibrary, load_mesh_file
from .build import build_mesh, scene_triangles
from .mesh import Mesh

__all__ = ["DEFAULT_LIBRARY", "AssetError", "AssetLibrary", "Mesh", "build_mesh", "load_mesh_file", "scene_triangles"]
