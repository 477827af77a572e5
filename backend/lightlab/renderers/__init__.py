"""The renderers: `reference` (numpy) and `opengl` (Mesa's fixed-function pipeline), and `pyrender`
(pyrender's physically based pipeline, the "then and now" comparison: not a fixed-function renderer).

`render(scene, renderer)` is the one entry point (a `Frame` from each), `refusal(scene, renderer)` the
one rule of what a renderer cannot draw, and `compare_to_scene` the one "draw this scene with that
renderer and compare an image with it" that the CLI, the service and the cross-check use.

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
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from ..compare import MIN_MATCHING, TOLERANCE, Comparison, ComparisonMaps, compare_maps
from ..meshes import DEFAULT_LIBRARY, AssetLibrary
from ..scene.model import Scene
from .result import Frame, RenderResult

RENDERERS = ("reference", "opengl")
PBR_RENDERERS = ("pyrender",)  # draws the scene by another model (renderers/pyrender_pbr.py), so not in RENDERERS


class RendererUnavailable(RuntimeError):  # noqa: N818 (it is a condition, not a bug)
    """The renderer cannot run here (a library is missing) or cannot draw this scene."""


def refusal(scene: Scene, renderer: str) -> tuple[str, str] | None:
    """Why `renderer` cannot draw `scene` whatever is installed, as (JSON path, reason), or None."""
    if renderer == "opengl" and scene.per_fragment_lighting:
        return ("per_fragment_lighting", "is the lab's extension, not OpenGL: the opengl renderer cannot draw it "
                                         "(use the reference renderer)")
    return None


def render(scene: Scene, renderer: str = "reference", assets: AssetLibrary = DEFAULT_LIBRARY) -> Frame:
    """`scene` drawn by the named renderer; RendererUnavailable where it cannot (`refusal`, or a library
    that is missing)."""
    refused = refusal(scene, renderer)
    if refused is not None:
        raise RendererUnavailable(f"{refused[0]}: {refused[1]}")
    if renderer == "reference":
        from .reference import render as render_reference

        result = render_reference(scene, assets)
        return Frame(renderer, result.image, result.depth, result.coverage_id())
    if renderer == "opengl":
        from ..raster.depth import DEPTH_MAX
        from .opengl import render_opengl_buffers

        image, stored = render_opengl_buffers(scene, assets)
        return Frame(renderer, image, stored / DEPTH_MAX, None)
    if renderer == "pyrender":
        from .pyrender_pbr import render_pyrender

        return Frame(renderer, render_pyrender(scene, assets), None, None)
    raise ValueError(f"unknown renderer {renderer!r} (available: {', '.join(RENDERERS + PBR_RENDERERS)})")


def render_image(
    scene: Scene, renderer: str = "reference", assets: AssetLibrary = DEFAULT_LIBRARY
) -> NDArray[np.uint8]:
    """The (H, W, 3) uint8 image of `scene`, row 0 at the top, from the named renderer."""
    if renderer == "opengl" and refusal(scene, renderer) is None:
        from .opengl import render_opengl  # no depth read back when only the image is asked for

        return render_opengl(scene, assets)
    return render(scene, renderer, assets).image


@dataclass(frozen=True)
class SceneComparison:
    """`image` against `scene` drawn by a renderer: the comparison, its maps, and the frame drawn."""

    comparison: Comparison
    maps: ComparisonMaps
    drawn: Frame


def compare_to_scene(scene: Scene, image: NDArray[np.uint8], renderer: str = "reference",
                     assets: AssetLibrary = DEFAULT_LIBRARY, *, tolerance: int = TOLERANCE,
                     min_matching: float = MIN_MATCHING, reference: Frame | None = None) -> SceneComparison:
    """Draw `scene` with `renderer` and compare `image` (H, W, 3) uint8 with it under the lab's rule
    (docs/rasterization.md), the edge rule judged with the reference's triangle ids. `reference` is the
    reference's frame of the same scene where the caller has it already (it is not drawn again)."""
    drawn = reference if renderer == "reference" and reference is not None else render(scene, renderer, assets)
    coverage = drawn.coverage
    if coverage is None:
        coverage = (reference if reference is not None else render(scene, "reference", assets)).coverage
    comparison, maps = compare_maps(drawn.image, image, coverage, tolerance=tolerance, min_matching=min_matching)
    return SceneComparison(comparison, maps, drawn)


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


__all__ = ["PBR_RENDERERS", "RENDERERS", "Frame", "RenderResult", "RendererUnavailable", "SceneComparison",
           "compare_to_scene", "refusal", "render", "render_image", "unavailable_renderers"]
