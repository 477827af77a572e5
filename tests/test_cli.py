"""The `lightlab` command line: render, validate, schema, compare."""

from __future__ import annotations

import io
import json
import subprocess
import sys
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from PIL import Image

from lightlab.cli import main

SCENE: dict[str, Any] = {
    "format": "lightlab-scene/1",
    "viewport": {"width": 16, "height": 12},
    "camera": {"projection": "ortho", "left": -1, "right": 1, "bottom": -1, "top": 1},
    "clear_color": [0, 0, 1, 1],
    "lights": [{}],
    "objects": [{"mesh": {"primitive": "sphere", "slices": 8, "stacks": 4, "radius": 0.8}}],
}


def write_json(path: Path, data: Any) -> Path:
    path.write_text(json.dumps(data), encoding="utf-8")
    return path


def write_png(path: Path, image: np.ndarray[Any, Any]) -> Path:
    Image.fromarray(image.astype(np.uint8)).save(path, format="PNG")
    return path


def read_png(path: Path) -> np.ndarray[Any, Any]:
    with Image.open(path) as im:
        assert im.format == "PNG"
        return np.asarray(im.convert("RGB"))


def single_error_line(err: str) -> str:
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert lines[0].startswith("lightlab: "), err
    assert "Traceback" not in err
    return lines[0]


# ---------------------------------------------------------------- render


def test_render_writes_a_png(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    scene = write_json(tmp_path / "scene.json", SCENE)
    out = tmp_path / "out" / "image.png"  # the folder is created
    assert main(["render", str(scene), "-o", str(out)]) == 0
    image = read_png(out)
    assert image.shape == (12, 16, 3)
    assert tuple(image[0, 0]) == (0, 0, 255)  # the clear color in a corner
    center = image[6, 8]
    assert tuple(center) != (0, 0, 255) and center[0] == center[1] == center[2]  # a lit gray sphere
    assert "16x12" in capsys.readouterr().out
    assert not list(out.parent.glob("*.partial"))


def test_render_matches_the_reference_renderer(tmp_path: Path) -> None:
    from lightlab.renderers.reference import render
    from lightlab.scene import parse_scene

    scene = write_json(tmp_path / "scene.json", SCENE)
    out = tmp_path / "image.png"
    assert main(["render", str(scene), "-o", str(out), "--renderer", "reference"]) == 0
    np.testing.assert_array_equal(read_png(out), render(parse_scene(SCENE)).image)


def test_render_overwrites_an_existing_file(tmp_path: Path) -> None:
    scene = write_json(tmp_path / "scene.json", SCENE)
    out = tmp_path / "image.png"
    out.write_bytes(b"old")
    assert main(["render", str(scene), "-o", str(out)]) == 0
    assert read_png(out).shape == (12, 16, 3)


def test_render_via_subprocess(tmp_path: Path) -> None:
    scene = write_json(tmp_path / "scene.json", SCENE)
    out = tmp_path / "image.png"
    proc = subprocess.run([sys.executable, "-m", "lightlab.cli", "render", str(scene), "-o", str(out)],
                          capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stderr
    assert read_png(out).shape == (12, 16, 3)
    bad = write_json(tmp_path / "bad.json", {**SCENE, "viewport": {"width": 0, "height": 4}})
    bad_out = tmp_path / "bad.png"
    proc = subprocess.run([sys.executable, "-m", "lightlab.cli", "render", str(bad), "-o", str(bad_out)],
                          capture_output=True, text=True, timeout=120)
    assert proc.returncode == 1
    assert "viewport.width" in single_error_line(proc.stderr)
    assert not bad_out.exists()


def test_console_script_exists() -> None:
    script = Path(sys.executable).parent / "lightlab"
    if not script.exists():
        pytest.skip("no console script next to this interpreter")
    proc = subprocess.run([str(script), "--help"], capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0 and "render" in proc.stdout


@pytest.mark.parametrize(
    ("change", "path"),
    [
        ({"viewport": {"width": 0, "height": 4}}, "viewport.width"),
        ({"lights": [{"spot_cutoff": 95}]}, "lights[0].spot_cutoff"),
        ({"objects": [{"mesh": {"primitive": "sphere", "radius": 0}}]}, "objects[0].mesh.radius"),
        ({"objects": [{"mesh": {"asset": "no-such-asset"}}]}, "objects[0].mesh.asset"),
        ({"format": "lightlab-scene/9"}, "format"),
    ],
)
def test_render_bad_scene(tmp_path: Path, capsys: pytest.CaptureFixture[str], change: dict[str, Any],
                          path: str) -> None:
    scene = write_json(tmp_path / "bad.json", {**SCENE, **change})
    out = tmp_path / "image.png"
    assert main(["render", str(scene), "-o", str(out)]) == 1
    line = single_error_line(capsys.readouterr().err)
    assert line.startswith(f"lightlab: {path}: ")
    assert not out.exists()
    assert list(tmp_path.iterdir()) == [scene]  # no partial file either


def test_render_not_json(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    scene = tmp_path / "bad.json"
    scene.write_text("{ not json", encoding="utf-8")
    out = tmp_path / "image.png"
    assert main(["render", str(scene), "-o", str(out)]) == 1
    assert "not valid JSON" in single_error_line(capsys.readouterr().err)
    assert not out.exists()


def test_render_missing_scene_file(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "image.png"
    assert main(["render", str(tmp_path / "missing.json"), "-o", str(out)]) == 1
    line = single_error_line(capsys.readouterr().err)
    assert "cannot read" in line and "missing.json" in line
    assert not out.exists()


def test_render_binary_scene_file(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    scene = write_png(tmp_path / "scene.png", np.zeros((2, 2, 3)))  # a PNG passed as the scene
    out = tmp_path / "image.png"
    assert main(["render", str(scene), "-o", str(out)]) == 1
    single_error_line(capsys.readouterr().err)
    assert not out.exists()


def test_render_unwritable_output(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    scene = write_json(tmp_path / "scene.json", SCENE)
    blocker = tmp_path / "file"
    blocker.write_text("x", encoding="utf-8")
    assert main(["render", str(scene), "-o", str(blocker / "image.png")]) == 1  # a file where a folder should be
    assert "cannot write" in single_error_line(capsys.readouterr().err)


def test_render_requires_output(tmp_path: Path) -> None:
    scene = write_json(tmp_path / "scene.json", SCENE)
    with pytest.raises(SystemExit) as info:
        main(["render", str(scene)])
    assert info.value.code == 2


# ---------------------------------------------------------------- validate


def test_validate_ok(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    scene = write_json(tmp_path / "scene.json", SCENE)
    assert main(["validate", str(scene)]) == 0
    out = capsys.readouterr().out
    assert "valid" in out and "1 lights" in out and "1 objects" in out
    assert f"{2 * 8 * 3} triangles" in out  # sphere 8 slices, 4 stacks: 2 * 8 * (4 - 1)


def test_validate_bad(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    scene = write_json(tmp_path / "scene.json", {**SCENE, "lights": [{}, {"spot_exponent": 200}]})
    assert main(["validate", str(scene)]) == 1
    line = single_error_line(capsys.readouterr().err)
    assert line == "lightlab: lights[1].spot_exponent: must be in [0, 128] (got 200)"


def test_validate_unknown_asset(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    scene = write_json(tmp_path / "scene.json", {**SCENE, "objects": [{"mesh": {"asset": "nope"}}]})
    assert main(["validate", str(scene)]) == 1
    line = single_error_line(capsys.readouterr().err)
    assert "objects[0].mesh.asset" in line and "teapot" in line


def test_validate_missing_file(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["validate", str(tmp_path / "none.json")]) == 1
    assert "cannot read" in single_error_line(capsys.readouterr().err)


# ---------------------------------------------------------------- schema


def test_schema_prints_json(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["schema"]) == 0
    schema = json.loads(capsys.readouterr().out)
    assert "$schema" in schema
    assert schema["title"] == "LightlabScene"


def test_schema_to_file_matches_stdout(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    from lightlab.scene.schema import schema_text

    out = tmp_path / "schema.json"
    assert main(["schema", "-o", str(out)]) == 0
    assert out.read_text(encoding="utf-8") == schema_text()
    assert main(["schema"]) == 0
    assert capsys.readouterr().out == schema_text()


# ---------------------------------------------------------------- compare


def gradient(h: int = 16, w: int = 16) -> np.ndarray[Any, Any]:
    y, x = np.mgrid[0:h, 0:w]
    return np.stack([x * 16, y * 16, (x + y) * 8], axis=-1).astype(np.uint8)


def test_compare_identical(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    a = write_png(tmp_path / "a.png", gradient())
    b = write_png(tmp_path / "b.png", gradient())
    heat = tmp_path / "heat.png"
    assert main(["compare", str(a), str(b), "--heatmap", str(heat)]) == 0
    assert "agree" in capsys.readouterr().out
    assert read_png(heat).shape == (16, 16, 3)


def test_compare_small_differences_agree(tmp_path: Path) -> None:
    a = write_png(tmp_path / "a.png", gradient())
    b = write_png(tmp_path / "b.png", gradient() + 2)  # within 3/255 everywhere
    assert main(["compare", str(a), str(b)]) == 0


def test_compare_very_different(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    a = write_png(tmp_path / "a.png", gradient())
    b = write_png(tmp_path / "b.png", 255 - gradient())
    heat = tmp_path / "heat.png"
    assert main(["compare", str(a), str(b), "--heatmap", str(heat)]) == 1
    assert "DISAGREE" in capsys.readouterr().out
    image = read_png(heat)
    assert image.shape == (16, 16, 3)
    # without a scene every non-matching pixel counts as inside a triangle: painted red
    red = np.all(image == [255, 0, 40], axis=-1)
    assert red.mean() > 0.9


def test_compare_json_output(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    a = write_png(tmp_path / "a.png", gradient())
    b = write_png(tmp_path / "b.png", gradient())
    assert main(["compare", str(a), str(b), "--json"]) == 0
    figures = json.loads(capsys.readouterr().out)
    assert figures["agree"] is True and figures["matching_fraction"] == 1.0
    assert figures["psnr"] is None and figures["differing_pixels"] == 0
    assert figures["width"] == 16 and figures["height"] == 16


BIG_SCENE: dict[str, Any] = {**SCENE, "viewport": {"width": 40, "height": 30}}  # 1200 pixels


def one_pixel_changed(edge: bool) -> tuple[np.ndarray[Any, Any], np.ndarray[Any, Any]]:
    """The reference image of BIG_SCENE and a copy with one sphere pixel painted magenta: one on
    the silhouette (its 3x3 neighborhood touches the background) or one deep inside a triangle."""
    from lightlab.renderers.reference import render
    from lightlab.scene import parse_scene

    result = render(parse_scene(BIG_SCENE))
    cid = result.coverage_id()
    h, w = cid.shape
    candidates = []
    for y in range(1, h - 1):
        for x in range(1, w - 1):
            hood = cid[y - 1:y + 2, x - 1:x + 2]
            if cid[y, x] < 0:
                continue
            on_edge = bool((hood == -1).any())
            inside = bool((hood == cid[y, x]).all())
            if (edge and on_edge) or (not edge and inside):
                candidates.append((y, x))
    y, x = candidates[0]
    changed = result.image.copy()
    changed[y, x] = (255, 0, 128)  # matches nothing in a gray sphere on blue
    return result.image, changed


@pytest.mark.parametrize(("edge", "with_scene", "code"), [
    (True, True, 0),  # 1 of 1200 pixels off (99.92% >= 99.9%), on an edge: forgiven
    (True, False, 1),  # without the scene every pixel counts as inside a triangle
    (False, True, 1),  # inside a triangle: never forgiven
])
def test_compare_edge_rule(tmp_path: Path, capsys: pytest.CaptureFixture[str], edge: bool, with_scene: bool,
                           code: int) -> None:
    image, changed = one_pixel_changed(edge)
    a = write_png(tmp_path / "a.png", image)
    b = write_png(tmp_path / "b.png", changed)
    scene = write_json(tmp_path / "scene.json", BIG_SCENE)
    args = ["compare", str(a), str(b), "--json"] + (["--scene", str(scene)] if with_scene else [])
    assert main(args) == code
    figures = json.loads(capsys.readouterr().out)
    assert figures["non_matching"] == 1
    assert figures["non_matching_inside"] == (0 if code == 0 else 1)
    assert figures["max_channel_difference"] >= 100


def test_compare_size_mismatch(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    a = write_png(tmp_path / "a.png", gradient(16, 16))
    b = write_png(tmp_path / "b.png", gradient(8, 16))
    assert main(["compare", str(a), str(b)]) == 1
    assert "differ in size" in single_error_line(capsys.readouterr().err)


def test_compare_scene_viewport_mismatch(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    scene = write_json(tmp_path / "scene.json", SCENE)  # 16 x 12
    a = write_png(tmp_path / "a.png", gradient())  # 16 x 16
    assert main(["compare", str(a), str(a), "--scene", str(scene)]) == 1
    assert "viewport" in single_error_line(capsys.readouterr().err)


def test_compare_missing_image(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    a = write_png(tmp_path / "a.png", gradient())
    heat = tmp_path / "heat.png"
    assert main(["compare", str(a), str(tmp_path / "missing.png"), "--heatmap", str(heat)]) == 1
    line = single_error_line(capsys.readouterr().err)
    assert "cannot read" in line and "missing.png" in line
    assert not heat.exists()


def test_compare_unreadable_image(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    a = write_png(tmp_path / "a.png", gradient())
    junk = tmp_path / "junk.png"
    junk.write_bytes(b"this is not a png")
    assert main(["compare", str(junk), str(a)]) == 1
    line = single_error_line(capsys.readouterr().err)
    assert "junk.png" in line and ("not a readable image" in line or "cannot read" in line)


def test_compare_bad_scene(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    a = write_png(tmp_path / "a.png", gradient())
    scene = write_json(tmp_path / "scene.json", {**SCENE, "camera": {"fovy": 0}})
    assert main(["compare", str(a), str(a), "--scene", str(scene)]) == 1
    assert "camera.fovy" in single_error_line(capsys.readouterr().err)


def test_compare_reads_rgba_png(tmp_path: Path) -> None:
    rgba = np.concatenate([gradient(), np.full((16, 16, 1), 128, dtype=np.uint8)], axis=-1)
    a = tmp_path / "a.png"
    Image.fromarray(rgba, mode="RGBA").save(a, format="PNG")
    b = write_png(tmp_path / "b.png", gradient())
    assert main(["compare", str(a), str(b)]) == 0  # alpha dropped: the framebuffer is opaque


def test_unknown_command() -> None:
    with pytest.raises(SystemExit) as info:
        main(["paint"])
    assert info.value.code == 2
    with pytest.raises(SystemExit):
        main([])


def test_png_round_trip() -> None:
    from lightlab.compare import png_bytes
    from lightlab.compare import read_png as read

    data = png_bytes(gradient())
    with Image.open(io.BytesIO(data)) as im:
        assert im.format == "PNG" and im.mode == "RGB"
    np.testing.assert_array_equal(read(data), gradient())
