"""The renderers: `reference` (numpy) and `opengl` (Mesa's fixed-function pipeline), and `pyrender`
(pyrender's physically based pipeline, the "then and now" comparison: not a fixed-function renderer).

`unavailable_renderers()` says which of them cannot run on this machine, and why, without drawing
anything: the service lists them in `/api/health` and answers 501 for them at once.
"""

from __future__ import annotations

import functools
import importlib.metadata
import importlib.util
import os
import subprocess
import sys
from collections.abc import Callable

import numpy as np
from numpy.typing import NDArray

from ..meshes import DEFAULT_LIBRARY, AssetLibrary
from ..scene.model import Scene
from .result import RenderResult

RENDERERS = ("reference", "opengl")
PBR_RENDERERS = ("pyrender",)  # draws the scene by another model (renderers/pyrender_pbr.py), so not in RENDERERS


class RendererUnavailable(RuntimeError):  # noqa: N818 (it is a condition, not a bug)
    """The renderer cannot run here (a library is missing) or cannot draw this scene."""


def render_image(
    scene: Scene, renderer: str = "reference", assets: AssetLibrary = DEFAULT_LIBRARY
) -> NDArray[np.uint8]:
    """The (H, W, 3) uint8 image of `scene`, row 0 at the top, from the named renderer."""
    return _renderer(renderer)(scene, assets)


def _renderer(name: str) -> Callable[[Scene, AssetLibrary], NDArray[np.uint8]]:
    if name == "reference":
        from .reference import render

        return lambda scene, assets: render(scene, assets).image
    if name == "opengl":
        from .opengl import render_opengl

        return render_opengl
    if name == "pyrender":
        from .pyrender_pbr import render_pyrender

        return render_pyrender
    raise ValueError(f"unknown renderer {name!r} (available: {', '.join(RENDERERS + PBR_RENDERERS)})")


# --------------------------------------------------------------------------- availability

MESA_HINT = "apt-get install libosmesa6 (Mesa's off-screen OpenGL), and pip install 'PyOpenGL>=3.1.7'"
PYOPENGL_MIN = (3, 1, 7)
PROBE_TIMEOUT_S = 30.0

# Run by a child Python (-I -S: nothing but ctypes): it opens libOSMesa the way PyOpenGL's osmesa
# platform does (OpenGL/platform/ctypesloader.py: `libOSMesa.so`, then `.so.9` down to `.so.0`, the first
# that loads wins, RTLD_GLOBAL) and looks up what the opengl renderer calls first. Exit 0: usable; else
# the reason on stdout. A child, so that the server never maps Mesa and LLVM, and a broken Mesa that
# crashes while loading takes down the probe and not the service.
_OSMESA_PROBE = r"""
import ctypes, ctypes.util, sys
if sys.platform.startswith("linux"):
    names = ["libOSMesa.so"] + ["libOSMesa.so.%d" % i for i in range(9, -1, -1)]
else:
    names = [n for n in (ctypes.util.find_library("OSMesa"),) if n]
errors = []
for name in names:
    try:
        lib = ctypes.CDLL(name, ctypes.RTLD_GLOBAL)
    except OSError as exc:
        errors.append(str(exc))
        continue
    missing = [s for s in ("OSMesaCreateContextExt", "OSMesaMakeCurrent", "glGetError") if not hasattr(lib, s)]
    if missing:
        print("%s loads but does not export %s" % (name, ", ".join(missing)))
        sys.exit(3)
    sys.exit(0)
if not errors:
    print("no libOSMesa was found")
else:
    more = " (and %d more names tried)" % (len(errors) - 1) if len(errors) > 1 else ""
    print("libOSMesa cannot be loaded: %s%s" % (errors[0], more))
sys.exit(2)
"""


def _version_tuple(text: str) -> tuple[int, ...]:
    parts: list[int] = []
    for piece in text.split("."):
        digits = "".join(c for c in piece if c.isdigit())
        if not digits:
            break
        parts.append(int(digits))
    return tuple(parts)


def _opengl_problem() -> str | None:
    """Why the opengl renderer cannot run here (what `opengl._gl` and PyOpenGL would trip over), or None."""
    platform = os.environ.get("PYOPENGL_PLATFORM", "osmesa")
    if platform != "osmesa":
        return (f"PYOPENGL_PLATFORM is {platform!r}: the opengl renderer draws through Mesa's OSMesa, so unset it "
                "or set it to 'osmesa'")
    if importlib.util.find_spec("OpenGL") is None:
        return f"PyOpenGL is not installed; {MESA_HINT}"
    try:
        version = importlib.metadata.version("PyOpenGL")
    except importlib.metadata.PackageNotFoundError:
        version = ""
    if version and _version_tuple(version) < PYOPENGL_MIN:
        return f"PyOpenGL {version} is installed, and its OSMesa platform needs 3.1.7 or newer; {MESA_HINT}"
    try:
        probe = subprocess.run([sys.executable, "-I", "-S", "-c", _OSMESA_PROBE], capture_output=True, text=True,
                               timeout=PROBE_TIMEOUT_S, check=False)
    except subprocess.TimeoutExpired:
        return f"loading Mesa's OSMesa took longer than {PROBE_TIMEOUT_S:g} s; {MESA_HINT}"
    except OSError as exc:
        return f"cannot run {sys.executable} to look for Mesa's OSMesa ({exc})"
    if probe.returncode == 0:
        return None
    detail = probe.stdout.strip() or (f"loading it killed the process (signal {-probe.returncode})"
                                      if probe.returncode < 0 else f"exit code {probe.returncode}")
    return f"Mesa's OSMesa is not usable: {detail}; {MESA_HINT}"


@functools.cache
def _unavailable() -> tuple[tuple[str, str], ...]:
    found: dict[str, str] = {}
    opengl = _opengl_problem()
    if opengl is not None:
        found["opengl"] = opengl
        found["pyrender"] = f"pyrender draws through OSMesa as well: {opengl}"
    elif importlib.util.find_spec("pyrender") is None:
        found["pyrender"] = ("pyrender is not installed: run scripts/setup.sh (it installs pyrender without its "
                             "PyOpenGL 3.1.0 pin), or pip install -e '.[pbr]' and pip install --no-deps pyrender")
    return tuple(found.items())


def unavailable_renderers() -> dict[str, str]:
    """The renderers that cannot run in this process's environment, each with the reason (what to install).

    Found once per process and cached: the environment variable PyOpenGL reads, PyOpenGL's version, and
    whether libOSMesa loads and exports OSMesa's entry points, tried in a child process exactly as
    PyOpenGL searches for it (no GL context is made, here or there). `reference` always runs.
    """
    return dict(_unavailable())


__all__ = ["PBR_RENDERERS", "RENDERERS", "RenderResult", "RendererUnavailable", "render_image",
           "unavailable_renderers"]
