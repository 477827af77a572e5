"""`pip install .` gives a working lab: a wheel of the project, installed with its dependencies from the
package index (at the versions requirements.lock pins, as the Dockerfile installs them) into a fresh virtual
environment (no system site packages, nothing of the checkout on its path, run from a folder outside the
checkout), renders and validates a scene with a shipped mesh, serves the lab (its lessons, its migrations,
the built browser app when `npm run build` has made one), and `lightlab crosscheck` there, without the
optional Playwright, says how to install it.

The install takes a minute or two (less with pip's cache warm). It is skipped only on a machine that can
reach no package index and has no pip cache; under CI (CI=true) it always runs.
"""

from __future__ import annotations

import io
import json
import os
import shutil
import subprocess
import sys
import time
import urllib.error
import urllib.request
import zipfile
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from lightlab.loopback import free_port
from lightlab.renderers import render_image
from lightlab.scene import parse_scene

ROOT = Path(__file__).resolve().parents[1]
DIST = ROOT / "frontend" / "dist"
INSTALL_TIMEOUT_S = 900  # a cold pip cache downloads numpy, trimesh, SQLAlchemy, psycopg and the rest
SERVE_TIMEOUT_S = 120

# The shipped teapot (package data) under a spot light and a directional one, on a small viewport.
SCENE = {
    "format": "lightlab-scene/1",
    "viewport": {"width": 96, "height": 72},
    "camera": {"eye": [0, 1.2, 3.5], "center": [0, 0, 0], "fovy": 40, "near": 0.5, "far": 20},
    "lights": [
        {"position": [1, 2, 2, 1], "spot_direction": [-0.3, -0.6, -0.6], "spot_cutoff": 40, "spot_exponent": 4},
        {"position": [-0.7, 0.3, 0.6, 0], "diffuse": [1, 0.3, 0.3, 1]},
    ],
    "objects": [{"mesh": {"asset": "teapot"}, "material": {"diffuse": [0.2, 0.5, 0.9, 1], "shininess": 30,
                                                           "specular": [1, 1, 1, 1]}}],
}


def test_no_path_of_the_package_is_found_outside_it() -> None:
    """The package's data is found through lightlab.resources; a path built from `__file__` (climbing to the
    checkout's root, say) works in a checkout and breaks once installed."""
    climbing = ("__file__", "parents[", "parent.parent", "os.pardir", '"..",')
    found = [f"{path.relative_to(ROOT)}:{n}: {line.strip()}"
             for path in sorted((ROOT / "backend" / "lightlab").rglob("*.py"))
             for n, line in enumerate(path.read_text(encoding="utf-8").splitlines(), 1)
             if any(word in line for word in climbing)]
    assert not found, "paths outside lightlab.resources:\n" + "\n".join(found)


@dataclass(frozen=True)
class Installed:
    wheel: Path
    app: Path | None  # the built browser app the wheel was built with (a copy of frontend/dist), if any
    venv: Path
    work: Path  # the folder the commands run in, outside the checkout
    env: dict[str, str]

    def lightlab(self, *args: str, timeout: float = 120) -> subprocess.CompletedProcess[str]:
        return subprocess.run([str(self.venv / "bin" / "lightlab"), *args], cwd=self.work, env=self.env,
                              capture_output=True, text=True, timeout=timeout, check=False)


def _run(cmd: list[str], cwd: Path, env: dict[str, str], what: str) -> str:
    try:
        done = subprocess.run(cmd, cwd=cwd, env=env, capture_output=True, text=True, timeout=INSTALL_TIMEOUT_S,
                              check=False)
    except subprocess.TimeoutExpired:
        pytest.fail(f"{what} took longer than {INSTALL_TIMEOUT_S} s: {' '.join(cmd)}")
    if done.returncode != 0:
        pytest.fail(f"{what} failed (exit {done.returncode}): {' '.join(cmd)}\n{done.stdout[-3000:]}\n"
                    f"{done.stderr[-3000:]}")
    return done.stdout


def _clean_env() -> dict[str, str]:
    """This process's environment without what would let the new environment see the checkout's `.venv`."""
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "VIRTUAL_ENV", "PYTHONHOME")}
    env["PIP_DISABLE_PIP_VERSION_CHECK"] = "1"
    env["PIP_NO_INPUT"] = "1"
    return env


def _index_or_cache_available(env: dict[str, str], scratch: Path) -> str | None:
    """None when pip has a cache or reaches its package index; else why the test cannot run."""
    cache = subprocess.run([sys.executable, "-m", "pip", "cache", "dir"], env=env, capture_output=True,
                           text=True, check=False).stdout.strip()
    if cache and Path(cache).is_dir() and any(Path(cache).iterdir()):
        return None
    probe = subprocess.run([sys.executable, "-m", "pip", "download", "--no-deps", "--no-cache-dir", "-d",
                            str(scratch), "six"], env=env, capture_output=True, text=True, timeout=120, check=False)
    if probe.returncode == 0:
        return None
    return f"no package index reachable and no pip cache ({probe.stderr.strip().splitlines()[-1:]})"


def _copy_source(dest: Path) -> None:
    """What a `pip install .` of the checkout builds from: a copy, so that a build/ folder of the checkout
    (which setuptools does not empty) cannot put files into the wheel that the sources no longer have."""
    ignore = shutil.ignore_patterns("__pycache__", "*.pyc", "*.egg-info")
    shutil.copytree(ROOT / "backend", dest / "backend", ignore=ignore)
    for name in ("pyproject.toml", "setup.py", "README.md"):
        shutil.copy2(ROOT / name, dest / name)
    if (DIST / "index.html").is_file():
        shutil.copytree(DIST, dest / "frontend" / "dist")


def _install(tmp_path_factory: pytest.TempPathFactory) -> Installed:
    base = tmp_path_factory.mktemp("packaging")
    env = _clean_env()
    why = _index_or_cache_available(env, base / "probe")
    if why is not None:
        if os.environ.get("CI"):
            pytest.fail(f"the packaging test must run under CI, but {why}")
        pytest.skip(why)
    source, wheels, venv, work = base / "source", base / "wheels", base / "venv", base / "work"
    _copy_source(source)
    work.mkdir()
    _run([sys.executable, "-m", "pip", "wheel", "--no-deps", "-w", str(wheels), str(source)], base, env,
         "building the wheel")
    (wheel,) = wheels.glob("lightlab-*.whl")
    # The checkout's interpreter, as the base of a plain venv: no system site packages, not the checkout's .venv.
    _run([sys.executable, "-m", "venv", str(venv)], base, env, "creating the virtual environment")
    _run([str(venv / "bin" / "python"), "-m", "pip", "install", "-c", str(ROOT / "requirements.lock"), str(wheel)],
         base, env, "installing the wheel with its dependencies")
    app = source / "frontend" / "dist" / "index.html"
    return Installed(wheel=wheel, app=app if app.is_file() else None, venv=venv, work=work, env=env)


def test_pip_install_gives_a_working_lab(tmp_path_factory: pytest.TempPathFactory) -> None:
    """One test, so that pytest-xdist builds and installs once: each check says what failed."""
    installed = _install(tmp_path_factory)
    check_wheel_holds_the_package_data_and_no_generators(installed)
    check_installed_lightlab_is_not_the_checkout(installed)
    check_render_and_validate(installed)
    check_crosscheck_without_playwright_says_how_to_install_it(installed)
    with served(installed) as url:
        check_serve_answers_with_lessons_meshes_and_the_page(installed, url)


def check_wheel_holds_the_package_data_and_no_generators(installed: Installed) -> None:
    names = set(zipfile.ZipFile(installed.wheel).namelist())
    for needed in ("lightlab/assets/teapot.obj", "lightlab/assets/gem.obj", "lightlab/presets/lessons/course.json",
                   "lightlab/db/alembic.ini", "lightlab/db/migrations/env.py",
                   "lightlab/db/migrations/script.py.mako", "lightlab/db/migrations/versions/0001_presets.py"):
        assert needed in names, f"the wheel lacks {needed}"
    assert not [n for n in names if n.startswith(("lightlab/meshes/teapot", "lightlab/meshes/lowpoly"))], (
        "the asset generators are scripts (scripts/gen_teapot.py, scripts/gen_gem.py), not part of the package")
    assert ("lightlab/web/index.html" in names) == (installed.app is not None), (
        "the wheel carries the built browser app exactly when frontend/dist is built")


def check_installed_lightlab_is_not_the_checkout(installed: Installed) -> None:
    where = _run([str(installed.venv / "bin" / "python"), "-c", "import lightlab; print(lightlab.__file__)"],
                 installed.work, installed.env, "importing lightlab").strip()
    assert Path(where).is_relative_to(installed.venv), f"lightlab was imported from {where}"
    no_playwright = subprocess.run([str(installed.venv / "bin" / "python"), "-c", "import playwright"],
                                   env=installed.env, capture_output=True, check=False)
    assert no_playwright.returncode != 0, "Playwright is the optional extra `crosscheck`, not a dependency"


def check_render_and_validate(installed: Installed) -> None:
    scene_file = installed.work / "teapot.json"
    scene_file.write_text(json.dumps(SCENE), encoding="utf-8")
    validated = installed.lightlab("validate", scene_file.name)
    assert validated.returncode == 0, validated.stderr
    assert "valid" in validated.stdout and "4096 triangles" in validated.stdout, validated.stdout
    rendered = installed.lightlab("render", scene_file.name, "-o", "out.png")
    assert rendered.returncode == 0, rendered.stderr
    png = (installed.work / "out.png").read_bytes()
    assert png.startswith(b"\x89PNG\r\n\x1a\n")
    image = np.asarray(Image.open(io.BytesIO(png)).convert("RGB"))
    assert image.shape == (72, 96, 3)
    # The installed package draws what the checkout draws, pixel for pixel (and not an empty frame).
    expected = render_image(parse_scene(SCENE), "reference")
    np.testing.assert_array_equal(image, expected)
    assert len(np.unique(image.reshape(-1, 3), axis=0)) > 20

    bad = installed.work / "bad.json"
    bad.write_text(json.dumps({**SCENE, "objects": [{"mesh": {"asset": "no-such-mesh"}}]}), encoding="utf-8")
    refused = installed.lightlab("validate", bad.name)
    assert refused.returncode == 1 and "objects[0].mesh" in refused.stderr, refused.stderr


def check_crosscheck_without_playwright_says_how_to_install_it(installed: Installed) -> None:
    scene_file = installed.work / "cross.json"
    scene_file.write_text(json.dumps(SCENE), encoding="utf-8")
    started = time.monotonic()
    done = installed.lightlab("crosscheck", scene_file.name, "--url", "http://127.0.0.1:9", "--out", "report")
    assert done.returncode == 1
    assert "pip install 'lightlab[crosscheck]'" in done.stderr, done.stderr
    assert "chromium" in done.stderr.lower(), done.stderr
    assert "Traceback" not in done.stderr, done.stderr
    assert time.monotonic() - started < 30, "it should say so at once, before starting a lab"


@contextmanager
def served(installed: Installed) -> Iterator[str]:
    """`lightlab serve` of the installed package on a free loopback port, from a folder outside the checkout."""
    port = free_port()
    data = installed.work / "data"
    log = (installed.work / "serve.log").open("w", encoding="utf-8")
    proc = subprocess.Popen([str(installed.venv / "bin" / "lightlab"), "serve", "--port", str(port), "--data-dir",
                             str(data), "--render-workers", "1", "--log-level", "warning"],
                            cwd=installed.work, env=installed.env, stdout=log, stderr=subprocess.STDOUT)
    url = f"http://127.0.0.1:{port}"
    try:
        deadline = time.monotonic() + SERVE_TIMEOUT_S
        while True:
            try:
                with urllib.request.urlopen(f"{url}/api/presets", timeout=5) as response:
                    if response.status == 200:
                        break
            except (urllib.error.URLError, OSError):
                pass
            if proc.poll() is not None or time.monotonic() > deadline:
                log.flush()
                pytest.fail(f"`lightlab serve` did not start (exit {proc.poll()}): "
                            f"{(installed.work / 'serve.log').read_text(encoding='utf-8')[-3000:]}")
            time.sleep(0.3)
        yield url
    finally:
        proc.terminate()
        try:
            proc.wait(timeout=20)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.wait()
        log.close()


def check_serve_answers_with_lessons_meshes_and_the_page(installed: Installed, served: str) -> None:
    with urllib.request.urlopen(f"{served}/api/presets", timeout=10) as response:
        presets = json.loads(response.read())
    assert "utah-teapot" in json.dumps(presets), "the lesson presets (package data) are served"
    with urllib.request.urlopen(f"{served}/api/meshes/teapot", timeout=10) as response:
        assert response.status == 200
    with urllib.request.urlopen(f"{served}/", timeout=10) as response:
        page = response.read()
    if installed.app is not None:
        assert page == installed.app.read_bytes(), "the wheel's own copy of the built app is served"
    else:
        assert b"not built yet" in page and b"--frontend-dir" in page
