"""POST /api/compare: an image against the server's render, with the comparison's figures and a heatmap."""

from __future__ import annotations

import base64
import io
import json
from collections.abc import Iterator

import httpx
import numpy as np
import pytest
from fastapi.testclient import TestClient
from PIL import Image

from lightlab.compare import png_bytes, read_png
from lightlab.renderers import render_image
from lightlab.scene import parse_scene
from support import small_scene

from .conftest import assert_error

SCENE = small_scene(title="compare")
FIGURES = {"renderer", "agree", "width", "height", "matching_fraction", "matching_fraction_a",
           "matching_fraction_b", "non_matching", "non_matching_inside", "max_channel_difference",
           "mean_absolute_error", "psnr", "differing_pixels", "heatmap_png_base64"}


@pytest.fixture(scope="module")
def compare_client(tmp_path_factory: pytest.TempPathFactory) -> Iterator[TestClient]:
    from lightlab.api import create_app
    from lightlab.api.config import Settings

    from .conftest import TOKEN, UNLIMITED_CLIENTS

    data = tmp_path_factory.mktemp("compare-data")
    settings = Settings(data_dir=data, instructor_token=TOKEN, render_prestart=False, render_workers=1,
                        **UNLIMITED_CLIENTS,
                        frontend_dir=data / "none")
    with TestClient(create_app(settings), raise_server_exceptions=False) as client:
        yield client


@pytest.fixture(scope="module")
def reference_png() -> bytes:
    return png_bytes(render_image(parse_scene(SCENE), "reference"))


def compare(client: TestClient, image: bytes, scene: object = SCENE, **fields: str) -> httpx.Response:
    data = {"scene": scene if isinstance(scene, str) else json.dumps(scene), **fields}
    files = {"image": ("drawn.png", image, "image/png")}
    response: httpx.Response = client.post("/api/compare", data=data, files=files)
    return response


def test_the_same_image_agrees(compare_client: TestClient, reference_png: bytes) -> None:
    response = compare(compare_client, reference_png)
    assert response.status_code == 200, response.text
    body = response.json()
    assert set(body) == FIGURES
    assert body["agree"] is True and body["renderer"] == "reference"
    assert body["non_matching"] == 0 and body["matching_fraction"] == 1.0 and body["psnr"] is None
    assert (body["width"], body["height"]) == (64, 48)
    heatmap = read_png(base64.b64decode(body["heatmap_png_base64"]))
    assert heatmap.shape == (48, 64, 3)


def test_a_difference_inside_a_triangle_disagrees(compare_client: TestClient, reference_png: bytes) -> None:
    image = read_png(reference_png).copy()
    image[20:26, 28:34] = (255, 0, 255)  # a blot in the middle of the sphere
    body = compare(compare_client, png_bytes(image)).json()
    assert body["agree"] is False
    assert body["non_matching_inside"] > 0 and body["max_channel_difference"] > 100
    heatmap = read_png(base64.b64decode(body["heatmap_png_base64"]))
    red = np.all(heatmap == (255, 0, 40), axis=2)  # not matching, inside a triangle
    assert red[20:26, 28:34].any() and not red[:18].any()


def test_against_the_opengl_renderer(compare_client: TestClient, reference_png: bytes) -> None:
    body = compare(compare_client, reference_png, renderer="opengl").json()
    assert body["renderer"] == "opengl" and body["agree"] is True


def test_an_rgba_png_is_compared_on_its_colors(compare_client: TestClient, reference_png: bytes) -> None:
    rgba = Image.open(io.BytesIO(reference_png)).convert("RGBA")
    buf = io.BytesIO()
    rgba.save(buf, format="PNG")
    assert compare(compare_client, buf.getvalue()).json()["agree"] is True


def test_compare_errors(compare_client: TestClient, reference_png: bytes) -> None:
    small = png_bytes(np.zeros((10, 10, 3), dtype=np.uint8))
    assert_error(compare(compare_client, small), 422, "image", contains="64x48")
    assert_error(compare(compare_client, b"not an image at all"), 400, "image")
    jpeg = io.BytesIO()
    Image.new("RGB", (64, 48)).save(jpeg, format="JPEG")
    assert_error(compare(compare_client, jpeg.getvalue()), 400, "image", contains="PNG")
    truncated = reference_png[: len(reference_png) // 2]
    assert_error(compare(compare_client, truncated), 400, "image")
    assert_error(compare(compare_client, reference_png, scene="{oops"), 400, "scene", contains="JSON")
    bad = small_scene(lights=[{"spot_cutoff": -1}])
    assert_error(compare(compare_client, reference_png, scene=bad), 422, "scene.lights[0].spot_cutoff")
    assert_error(compare(compare_client, reference_png, renderer="vulkan"), 422, "renderer")
    assert_error(compare_client.post("/api/compare", files={"image": ("a.png", reference_png)}), 422, "scene")
    assert_error(compare_client.post("/api/compare", files={"scene": (None, json.dumps(SCENE))}), 422, "image")
    assert_error(compare_client.post("/api/compare", data={"scene": json.dumps(SCENE)}), 400, contains="multipart")
    assert_error(compare_client.post("/api/compare", json=SCENE), 400, contains="multipart")
    per_fragment = small_scene(per_fragment_lighting=True)
    assert_error(compare(compare_client, reference_png, scene=per_fragment, renderer="opengl"), 422,
                 "scene.per_fragment_lighting")


def _png_header_only(width: int, height: int) -> bytes:
    """A PNG whose IHDR declares `width` x `height`, with one tiny IDAT (no real pixels)."""
    import struct
    import zlib

    def chunk(kind: bytes, body: bytes) -> bytes:
        return struct.pack(">I", len(body)) + kind + body + struct.pack(">I", zlib.crc32(kind + body))

    ihdr = struct.pack(">IIBBBBB", width, height, 8, 2, 0, 0, 0)
    return (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", ihdr) + chunk(b"IDAT", zlib.compress(b"\0" * 16))
            + chunk(b"IEND", b""))


def test_a_png_declaring_a_huge_size_is_refused_by_its_header(compare_client: TestClient) -> None:
    # Pillow raises DecompressionBombError (a plain Exception) for this header: it used to be a 500.
    error = assert_error(compare(compare_client, _png_header_only(30000, 30000)), 422, "image",
                         contains="30000x30000")
    assert "64x48" in error["message"]
    # Big but under Pillow's bomb limit: refused by the viewport check, still before decoding.
    assert_error(compare(compare_client, _png_header_only(8000, 8000)), 422, "image", contains="8000x8000")
