"""A scene where it enters the service: parsed once, checked against the server's limits, made canonical.

Small scenes are parsed here, in the server; a scene body over `api_parse_bytes` is parsed in a
render worker (`PrepareJob`), under the pool's admission, time and memory limits, so that no
request can hold the server's own process for long. Either way the route gets a `PreparedScene`.
"""

from __future__ import annotations

import json
from collections.abc import Callable, Iterator
from dataclasses import dataclass, field
from typing import Any

from ..meshes import AssetError, scene_triangles
from ..renderers import refusal
from ..scene import Scene, SceneError, SceneLimits, parse_scene
from ..scene.model import AssetMesh
from .cache import cache_key, canonical_json
from .config import Settings
from .errors import ApiError


@dataclass(frozen=True)
class ScenePolicy:
    """What this server draws (picklable: a render worker checks large scenes by the same rules)."""

    limits: SceneLimits
    max_viewport_pixels: int
    max_scene_triangles: int

    @classmethod
    def of(cls, settings: Settings) -> ScenePolicy:
        return cls(limits=SceneLimits(max_depth=settings.max_json_depth,
                                      max_inline_vertices=settings.max_inline_vertices,
                                      max_inline_triangles=settings.max_inline_triangles),
                   max_viewport_pixels=settings.max_viewport_pixels,
                   max_scene_triangles=settings.max_scene_triangles)


@dataclass(frozen=True)
class PreparedScene:
    """A valid scene within the limits: its canonical JSON (what the workers get and the cache keys),
    its triangles and viewport; `parsed` is the model when it was parsed in this process."""

    canonical: str
    triangles: int
    width: int
    height: int
    parsed: Scene | None = field(default=None, compare=False, repr=False)

    @property
    def scene(self) -> Scene:
        """The model (parsed again from the canonical JSON when it was prepared in a worker)."""
        if self.parsed is None:
            object.__setattr__(self, "parsed", parse_scene(self.canonical))
        assert self.parsed is not None
        return self.parsed

    def data(self) -> dict[str, Any]:
        """The scene as JSON data with every default filled in, without validating it again."""
        if self.parsed is not None:
            return self.parsed.model_dump(mode="json")
        loaded = json.loads(self.canonical)
        assert isinstance(loaded, dict)
        return loaded


def where(prefix: str, path: str) -> str:
    return ".".join(p for p in (prefix, path) if p)


def parse(data: str | bytes | dict[str, Any], prefix: str = "", limits: SceneLimits | None = None) -> Scene:
    """parse_scene, with its error as an ApiError (422 naming the path under `prefix`, 400 for bad JSON)."""
    if isinstance(data, bytes):
        try:
            data = data.decode("utf-8")
        except UnicodeDecodeError as exc:
            at = f"{prefix}: " if prefix else ""
            raise ApiError(400, f"{at}not valid JSON: not UTF-8 text (byte {exc.start})", prefix or None) from None
    try:
        return parse_scene(data, limits)
    except SceneError as exc:
        raise ApiError.from_scene_error(exc, prefix) from None


def object_triangles(scene: Scene, triangles_of: Callable[[str], int], prefix: str = "") -> Iterator[tuple[int, int]]:
    """(k, triangles of objects[k]) for each object; an asset that does not exist is a 422 naming it."""
    for k, obj in enumerate(scene.objects):
        try:
            count = scene_triangles(obj.mesh, triangles_of)
        except AssetError as exc:
            assert isinstance(obj.mesh, AssetMesh)
            raise ApiError.from_scene_error(SceneError(f"objects[{k}].mesh.asset", str(exc)), prefix) from None
        yield k, count


def check_assets(scene: Scene, triangles_of: Callable[[str], int], prefix: str = "") -> int:
    """Every asset the scene names exists; answers the scene's triangle count."""
    return sum(count for _, count in object_triangles(scene, triangles_of, prefix))


def prepare(data: str | bytes | dict[str, Any], *, renderer: str, policy: ScenePolicy,
            triangles_of: Callable[[str], int], prefix: str = "") -> PreparedScene:
    """Parse and check a scene to be drawn by `renderer`; every refusal is a 4xx ApiError naming its path.

    `triangles_of(asset)` answers an asset's triangle count (raising AssetError for an unknown one).
    """
    scene = parse(data, prefix, policy.limits)
    width, height = scene.viewport.width, scene.viewport.height
    if width * height > policy.max_viewport_pixels:
        raise ApiError(422, f"{where(prefix, 'viewport')}: {width} x {height} = {width * height} pixels is more "
                            f"than this server draws ({policy.max_viewport_pixels} pixels)", where(prefix, "viewport"))
    refused = refusal(scene, renderer)
    if refused is not None:
        raise ApiError(422, f"{where(prefix, refused[0])}: {refused[1]}", where(prefix, refused[0]))
    total = 0
    for k, count in object_triangles(scene, triangles_of, prefix):
        total += count
        if total > policy.max_scene_triangles:
            path = where(prefix, f"objects[{k}].mesh")
            raise ApiError(422, f"{path}: the scene has more triangles than this server draws "
                                f"({policy.max_scene_triangles}): objects[0..{k}] have {total}", path)
    return PreparedScene(canonical_json(scene), total, width, height, scene)


def key_of(prepared: PreparedScene, renderer: str) -> str:
    return cache_key(prepared.canonical, renderer)
