"""From a scene's mesh description to the `Mesh` the renderers draw."""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from ..scene.model import AssetMesh, CubeMesh, InlineMesh, PlaneMesh, SphereMesh, TorusMesh
from ..scene.validate import SceneError
from . import primitives
from .assets import DEFAULT_LIBRARY, AssetError, AssetLibrary
from .mesh import Mesh

MeshSpecType = SphereMesh | CubeMesh | PlaneMesh | TorusMesh | AssetMesh | InlineMesh


def build_mesh(spec: MeshSpecType, assets: AssetLibrary = DEFAULT_LIBRARY, path: str = "mesh") -> Mesh:
    """The vertices and triangles of one mesh description; `path` names it in errors."""
    if isinstance(spec, SphereMesh):
        return primitives.sphere(spec.radius, spec.slices, spec.stacks)
    if isinstance(spec, CubeMesh):
        return primitives.cube(spec.size)
    if isinstance(spec, PlaneMesh):
        return primitives.plane(spec.width, spec.depth, spec.nx, spec.nz)
    if isinstance(spec, TorusMesh):
        return primitives.torus(spec.major_radius, spec.minor_radius, spec.sides, spec.rings)
    if isinstance(spec, AssetMesh):
        try:
            return assets.resolve(spec.asset)
        except AssetError as exc:
            raise SceneError(f"{path}.asset", str(exc)) from None
    positions = np.array(spec.positions, dtype=np.float64).reshape(-1, 3)
    normals = np.array(spec.normals, dtype=np.float64).reshape(-1, 3)
    indices = np.array(spec.indices, dtype=np.int64).reshape(-1, 3)
    colors = None if spec.colors is None else np.array(spec.colors, dtype=np.float64).reshape(-1, 4)
    return Mesh(positions=positions, normals=normals, indices=indices, colors=colors)


def scene_triangles(spec: MeshSpecType, triangles_of: Callable[[str], int]) -> int:
    """Triangles `build_mesh(spec)` makes, without making them (the generation rules of docs/primitives.md);
    `triangles_of(name)` answers an asset's count (raising AssetError for an unknown one)."""
    if isinstance(spec, SphereMesh):
        return 2 * spec.slices * (spec.stacks - 1)  # the pole rows emit one triangle per cell
    if isinstance(spec, CubeMesh):
        return 12
    if isinstance(spec, PlaneMesh):
        return 2 * spec.nx * spec.nz
    if isinstance(spec, TorusMesh):
        return 2 * spec.sides * spec.rings
    if isinstance(spec, AssetMesh):
        return triangles_of(spec.asset)
    return len(spec.indices)
