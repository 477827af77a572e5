"""POST /api/render?renderer=pyrender: the "then and now" image, through the render pool like the others."""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
import pytest
from fastapi.testclient import TestClient

from lightlab.compare import read_png
from lightlab.renderers import render_image
from lightlab.scene import parse_scene
from support import small_scene

from .conftest import assert_error


def test_pyrender_answers_a_png_of_the_viewport(client: TestClient) -> None:
    scene = small_scene(title="then and now")
    response = client.post("/api/render", json=scene, params={"renderer": "pyrender"})
    assert response.status_code == 200, response.text
    assert response.headers["content-type"] == "image/png"
    assert response.headers["x-lightlab-cache"] == "miss"
    image = read_png(response.content)
    assert image.shape == (48, 64, 3)
    direct = render_image(parse_scene(scene), "pyrender")  # here, in this process: the worker drew the same
    assert np.abs(image.astype(int) - direct).max() <= 1
    reference = client.post("/api/render", json=scene)
    assert reference.headers["etag"] != response.headers["etag"], "the renderer is part of the cache key"
    assert not np.array_equal(read_png(reference.content), image), "another model, another image"
    again = client.post("/api/render", json=scene, params={"renderer": "pyrender"})
    assert again.headers["x-lightlab-cache"] == "hit" and again.content == response.content
    # the lab's per-fragment extension is no obstacle: pyrender shades every pixel anyway
    phong = client.post("/api/render", json=small_scene(per_fragment_lighting=True), params={"renderer": "pyrender"})
    assert phong.status_code == 200, phong.text


def test_a_scene_pyrender_cannot_draw_is_a_clear_501(client: TestClient) -> None:
    mirrored = small_scene(camera={"projection": "ortho", "left": 2, "right": -2})
    assert_error(client.post("/api/render", json=mirrored, params={"renderer": "pyrender"}), 501,
                 contains="mirrored")


def test_pyrender_without_osmesa_is_a_clear_501(make_client: Callable[..., TestClient],
                                                 monkeypatch: pytest.MonkeyPatch) -> None:
    """A machine where pyrender cannot start (here: PyOpenGL told to use EGL) answers why, not a crash."""
    monkeypatch.setenv("PYOPENGL_PLATFORM", "egl")  # the worker processes start with this environment
    client = make_client()
    assert_error(client.post("/api/render", json=small_scene(), params={"renderer": "pyrender"}), 501,
                 contains="pyrender")
    assert client.post("/api/render", json=small_scene()).status_code == 200, "the reference still draws"


def test_the_openapi_document_offers_pyrender(client: TestClient) -> None:
    params = client.get("/openapi.json").json()["paths"]["/api/render"]["post"]["parameters"]
    renderer = next(p for p in params if p["name"] == "renderer")
    assert "pyrender" in renderer["schema"]["enum"]
    compare_form = client.get("/openapi.json").json()["paths"]["/api/compare"]["post"]
    assert "pyrender" not in str(compare_form), "compare stays with the fixed-function renderers"
