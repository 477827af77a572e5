"""Mesa missing: the `opengl` renderer is reported unavailable, everything else works.

The server runs with `LD_LIBRARY_PATH` naming a folder where every file name PyOpenGL's osmesa platform
tries (`libOSMesa.so`, `libOSMesa.so.9` ... `.so.0`) is a file that is not a library: the dynamic
linker finds those first and fails on each ("file too short"), as it fails on a machine without
libosmesa6, so neither the server nor its render workers (which inherit the environment) can load
OSMesa, while the machine's own Mesa stays in place for the tests beside this one.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from collections.abc import Iterator
from pathlib import Path

import httpx
import pytest

from support import small_scene

from .conftest import AUTH, LabServer, compare, error_of, preset_body

OSMESA_NAMES = ["libOSMesa.so"] + [f"libOSMesa.so.{i}" for i in range(10)]


def without_mesa(folder: Path) -> dict[str, str]:
    """The environment variables under which libOSMesa cannot be loaded (see the module docstring)."""
    folder.mkdir(parents=True, exist_ok=True)
    for name in OSMESA_NAMES:
        (folder / name).write_bytes(b"not a shared library\n")
    paths = [str(folder), *filter(None, os.environ.get("LD_LIBRARY_PATH", "").split(os.pathsep))]
    return {"LD_LIBRARY_PATH": os.pathsep.join(paths), "PYOPENGL_PLATFORM": "osmesa"}


@pytest.fixture(scope="module")
def no_mesa_lab(tmp_path_factory: pytest.TempPathFactory) -> Iterator[LabServer]:
    root = tmp_path_factory.mktemp("no-mesa")
    server = LabServer(data_dir=root / "data", prestart=True, env=without_mesa(root / "fake-libs"))
    try:
        yield server.start()
    finally:
        server.stop()


def test_the_probe_finds_no_osmesa_and_says_why(tmp_path: Path, render_lab: LabServer) -> None:
    env = {**os.environ, **without_mesa(tmp_path / "fake-libs")}
    probe = subprocess.run([sys.executable, "-c", "import json; from lightlab.renderers import unavailable_renderers; "
                            "print(json.dumps(unavailable_renderers()))"],
                           env=env, capture_output=True, text=True, timeout=60, check=True)
    found = json.loads(probe.stdout)
    assert set(found) >= {"opengl"}, found
    assert "libOSMesa" in found["opengl"] and "libosmesa6" in found["opengl"], found
    # with the machine's Mesa in reach (a server started without the trick), opengl is there
    health = render_lab.health()
    assert "opengl" not in health["unavailable_renderers"] and "opengl" in health["renderers"], health


def test_health_reports_opengl_unavailable(no_mesa_lab: LabServer) -> None:
    health = no_mesa_lab.health()
    assert health["status"] == "ok"
    assert "opengl" in health["unavailable_renderers"], health  # the contract: {name: reason}
    assert "libOSMesa" in health["unavailable_renderers"]["opengl"], health
    assert "opengl" not in health["renderers"] and "reference" in health["renderers"], health


def test_opengl_gets_501_and_everything_else_works(no_mesa_lab: LabServer) -> None:
    base = no_mesa_lab.url
    scene = small_scene()
    reference = httpx.post(f"{base}/api/render", json=scene, timeout=60)
    assert reference.status_code == 200 and reference.headers["content-type"] == "image/png", reference.text
    for response in (httpx.post(f"{base}/api/render?renderer=opengl", json=scene, timeout=60),
                     compare(base, reference.content, renderer="opengl")):
        error = error_of(response, 501)
        assert "OSMesa" in error["message"] and "libosmesa6" in error["message"], error

    compared = compare(base, reference.content)
    assert compared.status_code == 200 and compared.json()["agree"] is True, compared.text
    assert httpx.get(f"{base}/api/presets/flat-vs-smooth/thumbnail", timeout=60).status_code == 200
    created = httpx.post(f"{base}/api/presets", json=preset_body("without-mesa", "no Mesa"), headers=AUTH, timeout=30)
    assert created.status_code == 201, created.text
    edited = httpx.patch(f"{base}/api/presets/without-mesa", json={"version": 1, "title": "still no Mesa"},
                         headers=AUTH, timeout=30)
    assert edited.status_code == 200 and edited.json()["version"] == 2, edited.text
    assert no_mesa_lab.health()["render_pool"]["running_workers"] >= 1  # no worker died of it
    assert "Traceback" not in no_mesa_lab.log(), no_mesa_lab.log()
