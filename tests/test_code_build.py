"""The programs `lightlab code` writes build and draw what the `opengl` renderer draws.

Every corpus scene and lesson is written as C, built offscreen with `cc -DLIGHTLAB_OFFSCREEN
scene.c -lOSMesa -lGLU -lm` against Debian's Mesa and GLU headers (scripts/setup.sh installs
them), run to a PPM, and compared with the opengl renderer (both are Mesa): 0 non-matching
pixels. A few are also built for a GLUT window (linked, not run: there is no display here).
"""

from __future__ import annotations

import json
import shutil
import subprocess
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from numpy.typing import NDArray

from lightlab.code import write_program
from lightlab.compare import compare_maps
from lightlab.renderers.opengl import render_opengl
from lightlab.renderers.reference import render
from lightlab.scene import parse_scene

ROOT = Path(__file__).resolve().parents[1]
# Not the threshold scenes (tests/conformance/thresholds): there even two programs on one Mesa differ,
# the C program calling gluLookAt and gluPerspective (GLU computes the view in float, the projection in
# double) and the opengl renderer loading the same matrices through glMultMatrixd and glFrustum
# (measured: 6 of the 12 disagree; docs/real-opengl.md).
SCENES = sorted((ROOT / "tests" / "conformance" / "scenes").glob("*.json")) + sorted(
    p for p in (ROOT / "backend" / "lightlab" / "presets" / "lessons").glob("*.json") if p.name != "course.json")
# a classic mistake's fix is drawn beside it: its program must build and draw too
FIXES = [p for p in SCENES if "fix" in json.loads(p.read_text(encoding="utf-8"))]
CASES = [pytest.param(p, False, id=p.stem) for p in SCENES] + [pytest.param(p, True, id=f"{p.stem}-fix") for p in FIXES]
CC = shutil.which("cc")
HEADERS = [Path("/usr/include/GL/osmesa.h"), Path("/usr/include/GL/glu.h"), Path("/usr/include/GL/glut.h")]


def scene_of(path: Path, fix: bool = False) -> Any:
    data = json.loads(path.read_text(encoding="utf-8"))
    return parse_scene(data["fix"]["scene"] if fix else data.get("scene", data))


def read_ppm(data: bytes) -> NDArray[np.uint8]:
    """A binary PPM (P6, maxval 255) as (H, W, 3) uint8."""
    magic, size, maxval, pixels = data.split(b"\n", 3)
    assert magic == b"P6" and maxval == b"255", (magic, maxval)
    width, height = (int(v) for v in size.split())
    return np.frombuffer(pixels, dtype=np.uint8).reshape(height, width, 3)


@pytest.fixture(scope="module")
def compiler() -> str:
    if CC is None or not all(h.exists() for h in HEADERS):
        missing = [str(h) for h in HEADERS if not h.exists()]
        pytest.fail(f"building the programs needs cc and {', '.join(missing) or 'the GL headers'}: "
                    "scripts/setup.sh installs gcc, libosmesa6-dev, libglu1-mesa-dev and freeglut3-dev")
    return CC


def build(compiler: str, source: Path, out: Path, *flags: str) -> None:
    libraries = ["-lOSMesa"] if "-DLIGHTLAB_OFFSCREEN" in flags else ["-lglut", "-lGL"]
    result = subprocess.run([compiler, "-std=c99", "-Wall", "-Wextra", "-Werror", "-O1", *flags, str(source),
                             "-o", str(out), *libraries, "-lGLU", "-lm"], capture_output=True, text=True, timeout=120)
    assert result.returncode == 0, f"{source.name} does not build:\n{result.stderr}"


@pytest.mark.parametrize(("path", "fix"), CASES)
def test_the_program_draws_what_the_opengl_renderer_draws(path: Path, fix: bool, tmp_path: Path, compiler: str) -> None:
    scene = scene_of(path, fix)
    source = tmp_path / "scene.c"
    source.write_text(write_program(scene).text, encoding="utf-8")
    build(compiler, source, tmp_path / "scene", "-DLIGHTLAB_OFFSCREEN")
    run = subprocess.run([str(tmp_path / "scene"), str(tmp_path / "out.ppm")], capture_output=True, text=True,
                         timeout=120)
    assert run.returncode == 0, run.stderr
    image = read_ppm((tmp_path / "out.ppm").read_bytes())
    assert image.shape == (scene.viewport.height, scene.viewport.width, 3)
    expected = render_opengl(scene)
    result, _ = compare_maps(expected, image, render(scene).coverage_id())
    assert result.non_matching == 0, result.summary()


@pytest.mark.parametrize("name", ["13-light-frame-eye", "51-ortho-camera", "56-teapot"])
def test_the_program_builds_for_a_glut_window(name: str, tmp_path: Path, compiler: str) -> None:
    source = tmp_path / "scene.c"
    source.write_text(write_program(scene_of(ROOT / "tests" / "conformance" / "scenes" / f"{name}.json")).text)
    build(compiler, source, tmp_path / "scene")
    assert (tmp_path / "scene").stat().st_size > 0


def test_the_offscreen_program_says_how_to_run_it(tmp_path: Path, compiler: str) -> None:
    source = tmp_path / "scene.c"
    source.write_text(write_program(scene_of(SCENES[0])).text)
    build(compiler, source, tmp_path / "scene", "-DLIGHTLAB_OFFSCREEN")
    run = subprocess.run([str(tmp_path / "scene")], capture_output=True, text=True, timeout=60)
    assert run.returncode == 2 and "usage:" in run.stderr and "OUT.ppm" in run.stderr
