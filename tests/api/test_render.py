"""POST /api/render: PNGs of the right size, the same pixels as the renderer, the cache and its ETag."""

from __future__ import annotations

import json
import threading
from collections.abc import Iterator

import httpx
import numpy as np
import pytest
from fastapi.testclient import TestClient

from lightlab.api.cache import cache_key, canonical_json, etag_matches
from lightlab.compare import compare_maps, read_png
from lightlab.meshes import build_mesh, scene_triangles
from lightlab.renderers import render_image
from lightlab.scene import parse_scene
from support import small_scene

from .conftest import assert_error, scene_bytes


@pytest.fixture(scope="module")
def render_client(tmp_path_factory: pytest.TempPathFactory) -> Iterator[TestClient]:
    """One app for the whole module (its render workers start once)."""
    from lightlab.api import create_app
    from lightlab.api.config import Settings

    from .conftest import TOKEN, UNLIMITED_CLIENTS

    data = tmp_path_factory.mktemp("render-data")
    settings = Settings(data_dir=data, instructor_token=TOKEN, render_prestart=True, render_workers=2,
                        **UNLIMITED_CLIENTS,
                        max_viewport_pixels=256 * 256, max_scene_triangles=20_000,
                        frontend_dir=data / "no-frontend", max_scene_bytes=512 * 1024)
    with TestClient(create_app(settings), raise_server_exceptions=False) as client:
        yield client


def render(client: TestClient, scene: dict[str, object] | bytes | str, **params: str) -> httpx.Response:
    body = scene if isinstance(scene, (bytes, str)) else scene_bytes(scene)
    response: httpx.Response = client.post("/api/render", content=body, params=params,
                                           headers={"content-type": "application/json"})
    return response


def test_render_answers_the_renderers_png(render_client: TestClient) -> None:
    scene = small_scene(title="png")
    response = render_client.post("/api/render", json=scene)
    assert response.status_code == 200, response.text
    assert response.headers["content-type"] == "image/png"
    image = read_png(response.content)
    assert image.shape == (48, 64, 3)
    assert np.array_equal(image, render_image(parse_scene(scene), "reference"))


def test_opengl_renderer_agrees_with_the_reference(render_client: TestClient) -> None:
    scene = small_scene(title="opengl")
    reference = render_client.post("/api/render", json=scene)
    opengl = render_client.post("/api/render", json=scene, params={"renderer": "opengl"})
    assert opengl.status_code == 200, opengl.text
    assert opengl.headers["etag"] != reference.headers["etag"]  # the renderer is part of the key
    result, _ = compare_maps(read_png(reference.content), read_png(opengl.content))
    assert result.agree, result.summary()


def test_identical_scenes_are_served_from_the_cache(render_client: TestClient) -> None:
    scene = small_scene(title="cached")
    first = render_client.post("/api/render", json=scene)
    # the same scene: other key order, spacing, integers for floats and defaults written out
    same = {"objects": [{"material": {"diffuse": [0.2, 0.5, 0.9, 1.0]}, "mesh": {"stacks": 8, "slices": 16,
                                                                                "primitive": "sphere",
                                                                                "radius": 1}}],
            "lights": [{"position": [1.0, 2.0, 3.0, 0.0], "enabled": True}], "title": "cached",
            "viewport": {"height": 48, "width": 64}, "format": "lightlab-scene/1", "depth_test": True}
    second = render(render_client, json.dumps(same, indent=3))
    assert first.headers["x-lightlab-cache"] == "miss"
    assert second.headers["x-lightlab-cache"] == "hit"
    assert second.headers["etag"] == first.headers["etag"]
    assert second.content == first.content
    assert first.headers["etag"] == f'"{cache_key(canonical_json(parse_scene(scene)), "reference")}"'


def test_if_none_match_answers_304_without_a_body(render_client: TestClient) -> None:
    scene = small_scene(title="etag")
    etag = render_client.post("/api/render", json=scene).headers["etag"]
    for header in (etag, f"W/{etag}", f'"other", {etag}', "*"):
        response = render_client.post("/api/render", json=scene, headers={"If-None-Match": header})
        assert response.status_code == 304, header
        assert response.content == b""
        assert response.headers["etag"] == etag
    other = render_client.post("/api/render", json=scene, headers={"If-None-Match": '"something-else"'})
    assert other.status_code == 200


def test_a_class_opening_one_preset_costs_one_render(render_client: TestClient) -> None:
    scene = small_scene(title="a class at once", viewport={"width": 200, "height": 200})
    cache = render_client.app.state.lightlab.cache  # type: ignore[attr-defined]
    misses_before = cache.stats()["misses"]
    results: list[int] = []
    barrier = threading.Barrier(12)

    def student() -> None:
        barrier.wait()
        results.append(render_client.post("/api/render", json=scene).status_code)

    threads = [threading.Thread(target=student) for _ in range(12)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert results == [200] * 12
    assert cache.stats()["misses"] == misses_before + 1


def test_shipped_asset_renders(render_client: TestClient) -> None:
    scene = small_scene(objects=[{"mesh": {"asset": "gem"}}])
    response = render_client.post("/api/render", json=scene)
    assert response.status_code == 200, response.text
    assert read_png(response.content).shape == (48, 64, 3)


# --------------------------------------------------------------------------- errors


def test_invalid_scene_is_422_with_the_validators_path(render_client: TestClient) -> None:
    scene = small_scene(lights=[{"spot_cutoff": 95}])
    error = assert_error(render_client.post("/api/render", json=scene), 422, "lights[0].spot_cutoff")
    assert error["message"] == "lights[0].spot_cutoff: must be in [0, 90] or exactly 180 (got 95)"


@pytest.mark.parametrize(("scene", "path"), [
    ({"format": "lightlab-scene/1", "objects": [{"mesh": {"primitive": "cube", "size": 0}}]},
     "objects[0].mesh.size"),
    ({"format": "lightlab-scene/1", "colour": [1, 0, 0, 1]}, "colour"),
    ({"format": "lightlab-scene/2"}, "format"),
    ({"format": "lightlab-scene/1", "viewport": {"width": 2049}}, "viewport.width"),
    ({"format": "lightlab-scene/1", "lights": [{}] * 9}, "lights"),
])
def test_invalid_scenes(render_client: TestClient, scene: dict[str, object], path: str) -> None:
    assert_error(render_client.post("/api/render", json=scene), 422, path)


@pytest.mark.parametrize("body", [b"{not json", b"", b'{"format": "lightlab-scene/1",', b"\xff\xfe"])
def test_bad_json_is_400(render_client: TestClient, body: bytes) -> None:
    assert_error(render(render_client, body), 400, contains="JSON")


def test_a_json_array_is_not_a_scene(render_client: TestClient) -> None:
    assert_error(render(render_client, b"[1, 2]"), 422, contains="JSON object")


def test_nan_is_refused(render_client: TestClient) -> None:
    body = b'{"format": "lightlab-scene/1", "clear_color": [NaN, 0, 0, 1]}'
    assert_error(render(render_client, body), 422, "clear_color[0]")


def test_unknown_renderer_is_422(render_client: TestClient) -> None:
    assert_error(render_client.post("/api/render", json=small_scene(), params={"renderer": "vulkan"}), 422,
                 "renderer")


def test_viewport_over_the_servers_limit(render_client: TestClient) -> None:
    scene = small_scene(viewport={"width": 512, "height": 512})
    assert_error(render_client.post("/api/render", json=scene), 422, "viewport", contains="65536 pixels")


def test_too_many_triangles(render_client: TestClient) -> None:
    objects = [{"mesh": {"primitive": "sphere", "slices": 64, "stacks": 32}}] * 3  # 3968 each
    objects.append({"mesh": {"primitive": "plane", "nx": 100, "nz": 100}})  # 20000
    error = assert_error(render_client.post("/api/render", json=small_scene(objects=objects)), 422,
                         "objects[3].mesh")
    assert "20000" in error["message"]


def test_unknown_asset_is_422_naming_it(render_client: TestClient) -> None:
    scene = small_scene(objects=[{"mesh": {"asset": "dragon"}}])
    error = assert_error(render_client.post("/api/render", json=scene), 422, "objects[0].mesh.asset")
    assert "teapot" in error["message"]  # it says what exists


def test_per_fragment_lighting_is_not_for_opengl(render_client: TestClient) -> None:
    scene = small_scene(per_fragment_lighting=True)
    assert_error(render_client.post("/api/render", json=scene, params={"renderer": "opengl"}), 422,
                 "per_fragment_lighting")
    assert render_client.post("/api/render", json=scene).status_code == 200


def test_body_over_the_limit_is_413(render_client: TestClient) -> None:
    big = b'{"format": "lightlab-scene/1", "title": "' + b"x" * (600 * 1024) + b'"}'
    assert_error(render(render_client, big), 413)


def test_streamed_body_over_the_limit_is_413(render_client: TestClient) -> None:
    def chunks() -> Iterator[bytes]:
        yield b'{"format": "lightlab-scene/1", "title": "'
        for _ in range(100):
            yield b"x" * 10_000
        yield b'"}'

    response = render_client.post("/api/render", content=chunks(), headers={"content-type": "application/json"})
    assert_error(response, 413)


# --------------------------------------------------------------------------- the pieces


@pytest.mark.parametrize("mesh", [
    {"primitive": "sphere", "slices": 7, "stacks": 2}, {"primitive": "sphere", "slices": 32, "stacks": 16},
    {"primitive": "cube"}, {"primitive": "plane", "nx": 3, "nz": 5}, {"primitive": "torus", "sides": 5, "rings": 9},
])
def test_triangle_counts_follow_the_spec(mesh: dict[str, object]) -> None:
    scene = parse_scene({"format": "lightlab-scene/1", "objects": [{"mesh": mesh}]})
    spec = scene.objects[0].mesh
    assert scene_triangles(spec, lambda name: 0) == build_mesh(spec).triangle_count


def test_canonical_json_round_trips() -> None:
    scene = parse_scene(small_scene(camera={"projection": "ortho", "left": -3}))
    canonical = canonical_json(scene)
    assert canonical_json(parse_scene(canonical)) == canonical


@pytest.mark.parametrize(("header", "expected"), [
    (None, False), ("", False), ('"abc"', True), ('W/"abc"', True), ('"x", "abc"', True), ("*", True),
    ('"abcd"', False),
])
def test_etag_matching(header: str | None, expected: bool) -> None:
    assert etag_matches(header, '"abc"') is expected



def test_a_finished_render_is_never_neither_cached_nor_in_flight() -> None:
    """Between the end of a render and its caching, a request for the key must find one or the other."""
    import asyncio
    import concurrent.futures

    from lightlab.api.cache import RenderCache

    cache = RenderCache(max_bytes=1 << 20, max_entries=8)
    states: list[tuple[bool, bool]] = []

    class WatchingLock:
        def __init__(self) -> None:
            self._lock = threading.Lock()

        def __enter__(self) -> None:
            self._lock.acquire()

        def __exit__(self, *_: object) -> None:
            states.append(("k" in cache._items, "k" in cache._inflight))
            self._lock.release()

    cache._lock = WatchingLock()  # type: ignore[assignment]
    future: concurrent.futures.Future[bytes] = concurrent.futures.Future()

    async def ask() -> tuple[bytes, bool]:
        _, started, joined = cache.lookup_or_start("k", lambda: future)
        assert started is future
        result = await asyncio.wrap_future(future)
        cache.leave("k")
        return result, joined

    async def main() -> tuple[bytes, bool]:
        task = asyncio.ensure_future(ask())
        await asyncio.sleep(0)
        future.set_result(b"png")
        return await task

    assert asyncio.run(main()) == (b"png", False)
    started = states.index((False, True))  # registered in flight
    assert all(cached or in_flight for cached, in_flight in states[started:]), states
    assert states[-1] == (True, False)
    assert cache.get("k") == b"png"
