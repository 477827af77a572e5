"""A scene where it enters the service: parsed once, checked against the server's limits, made canonical."""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass
from typing import Any

from ..meshes import AssetError
from ..scene import Scene, SceneError, parse_scene
from ..scene.model import AssetMesh, CubeMesh, InlineMesh, PlaneMesh, SphereMesh, TorusMesh
from .cache import cache_key, canonical_json
from .config import Settings
from .errors import ApiError
from .meshstore import MeshStore


@dataclass(frozen=True)
class PreparedScene:
    scene: Scene
    canonical: str  # the JSON the workers get, and the cache key's input
    triangles: int


def primitive_triangles(spec: Any) -> int | None:
    """Triangles of a primitive or inline mesh, by the spec's generation rules; None for an asset."""
    if isinstance(spec, SphereMesh):
        return 2 * spec.slices * (spec.stacks - 1)  # the pole rows emit one triangle per cell
    if isinstance(spec, CubeMesh):
        return 12
    if isinstance(spec, PlaneMesh):
        return 2 * spec.nx * spec.nz
    if isinstance(spec, TorusMesh):
        return 2 * spec.sides * spec.rings
    if isinstance(spec, InlineMesh):
        return len(spec.indices)
    return None


def parse(data: str | bytes | dict[str, Any], prefix: str = "") -> Scene:
    """parse_scene, with its error as an ApiError (422 naming the path under `prefix`, 400 for bad JSON)."""
    if isinstance(data, bytes):
        try:
            data = data.decode("utf-8")
        except UnicodeDecodeError as exc:
            where = f"{prefix}: " if prefix else ""
            raise ApiError(400, f"{where}not valid JSON: not UTF-8 text (byte {exc.start})", prefix or None) from None
    try:
        return parse_scene(data)
    except SceneError as exc:
        raise ApiError.from_scene_error(exc, prefix) from None


def object_triangles(scene: Scene, meshes: MeshStore, prefix: str = "") -> Iterator[tuple[int, int]]:
    """(k, triangles of objects[k]) for each object; an asset that does not exist is a 422 naming it."""
    for k, obj in enumerate(scene.objects):
        count = primitive_triangles(obj.mesh)
        if count is None:
            assert isinstance(obj.mesh, AssetMesh)
            try:
                count = meshes.counts(obj.mesh.asset)[1]
            except AssetError as exc:
                raise ApiError.from_scene_error(SceneError(f"objects[{k}].mesh.asset", str(exc)), prefix) from None
        yield k, count


def check_assets(scene: Scene, meshes: MeshStore, prefix: str = "") -> int:
    """Every asset the scene names exists; answers the scene's triangle count."""
    return sum(count for _, count in object_triangles(scene, meshes, prefix))


def prepare(data: str | bytes | dict[str, Any], *, renderer: str, settings: Settings, meshes: MeshStore,
            prefix: str = "") -> PreparedScene:
    """Parse and check a scene to be drawn by `renderer`; every refusal is a 4xx ApiError naming its path."""
    scene = parse(data, prefix)

    def where(path: str) -> str:
        return ".".join(p for p in (prefix, path) if p)

    pixels = scene.viewport.width * scene.viewport.height
    if pixels > settings.max_viewport_pixels:
        raise ApiError(422, f"{where('viewport')}: {scene.viewport.width} x {scene.viewport.height} = {pixels} "
                            f"pixels is more than this server draws ({settings.max_viewport_pixels} pixels)",
                       where("viewport"))
    if renderer == "opengl" and scene.per_fragment_lighting:
        raise ApiError(422, f"{where('per_fragment_lighting')}: is the lab's extension, not OpenGL: the opengl "
                            "renderer cannot draw it (use the reference renderer)", where("per_fragment_lighting"))
    total = 0
    for k, count in object_triangles(scene, meshes, prefix):
        total += count
        if total > settings.max_scene_triangles:
            path = where(f"objects[{k}].mesh")
            raise ApiError(422, f"{path}: the scene has more triangles than this server draws "
                                f"({settings.max_scene_triangles}): objects[0..{k}] have {total}", path)
    return PreparedScene(scene, canonical_json(scene), total)


def key_of(prepared: PreparedScene, renderer: str) -> str:
    return cache_key(prepared.canonical, renderer)
