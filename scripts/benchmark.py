"""Frame times of the renderers: a 512x512 frame of a lit sphere, warm, measured in one run.

    .venv/bin/python scripts/benchmark.py [--triangles 16000 100000] [--repeat 5]

For each size: `reference` and (where Mesa is available) `opengl`, each timed after one warm-up
frame (context creation and first-draw shader compilation excluded), best and median of
`--repeat` frames, and the ratio reference / opengl from the same run. Both renderers are called as
the service calls them (from the scene: each builds its mesh), in a process whose allocator is tuned
as the render workers' is (`--default-allocator` leaves it alone). Results go to stdout as a
Markdown table for BENCHMARKS.md.
"""

from __future__ import annotations

import argparse
import math
import platform
import statistics
import time
from collections.abc import Callable
from functools import partial
from typing import Any

from lightlab.meshes import DEFAULT_LIBRARY
from lightlab.renderers import RendererUnavailable
from lightlab.renderers.allocator import keep_freed_memory
from lightlab.renderers.reference import render
from lightlab.scene import Scene, parse_scene
from lightlab.scene.model import SphereMesh


def sphere_scene_json(triangles: int, size: int = 512, per_fragment: bool = False) -> dict[str, Any]:
    """A sphere of about `triangles` triangles (2 * slices * (stacks - 1), slices = 2 * stacks), lit by
    3 lights (point, directional, spot with attenuation), `size` x `size` pixels; shared with
    scripts/bench_webgl.py so both benchmarks draw the same frame."""
    stacks = max(2, round(math.sqrt(triangles / 4)))
    return {
        "format": "lightlab-scene/1",
        "viewport": {"width": size, "height": size},
        "camera": {"eye": [0, 0, 3.2]},
        "per_fragment_lighting": per_fragment,
        "lights": [
            {"position": [2, 2, 3, 1], "diffuse": [0.9, 0.8, 0.7, 1], "specular": [1, 1, 1, 1]},
            {"position": [-1, 0.5, 1, 0], "diffuse": [0.2, 0.3, 0.6, 1], "specular": [0.5, 0.5, 0.5, 1]},
            {"position": [0, 3, 0, 1], "spot_direction": [0, -1, 0], "spot_cutoff": 40, "spot_exponent": 8,
             "diffuse": [0.5, 0.5, 0.5, 1], "linear_attenuation": 0.2},
        ],
        "objects": [{"mesh": {"primitive": "sphere", "slices": 2 * stacks, "stacks": stacks},
                     "material": {"diffuse": [0.3, 0.5, 0.8, 1], "specular": [1, 1, 1, 1], "shininess": 30}}],
    }


def sphere_scene(triangles: int) -> Scene:
    return parse_scene(sphere_scene_json(triangles))


def timed(fn: Callable[[], Any], repeat: int) -> list[float]:
    fn()  # warm-up: context creation, first-draw compilation, caches
    times = []
    for _ in range(repeat):
        start = time.perf_counter()
        fn()
        times.append(time.perf_counter() - start)
    return times


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--triangles", type=int, nargs="+", default=[16000, 100000])
    parser.add_argument("--repeat", type=int, default=5)
    parser.add_argument("--default-allocator", action="store_true",
                        help="leave glibc's allocator as it is (the render workers tune it: renderers/allocator.py)")
    args = parser.parse_args()
    tuned = not args.default_allocator and keep_freed_memory()
    print(f"python {platform.python_version()}, {platform.machine()}, repeat {args.repeat}, "
          f"allocator {'tuned as the render workers tune it' if tuned else 'glibc defaults'}\n")
    print("| triangles | reference best / median (s) | opengl best / median (s) | ratio (best) |")
    print("|---|---|---|---|")
    for n in args.triangles:
        scene = sphere_scene(n)
        mesh = scene.objects[0].mesh
        assert isinstance(mesh, SphereMesh)
        count = 2 * mesh.slices * (mesh.stacks - 1)
        ref = timed(partial(render, scene, DEFAULT_LIBRARY), args.repeat)
        try:
            from lightlab.renderers.opengl import render_opengl

            gl: list[float] | None = timed(partial(render_opengl, scene, DEFAULT_LIBRARY), args.repeat)
        except RendererUnavailable as exc:
            print(f"(opengl unavailable: {exc})")
            gl = None
        gl_text = "n/a" if gl is None else f"{min(gl):.3f} / {statistics.median(gl):.3f}"
        ratio = "n/a" if gl is None else f"{min(ref) / min(gl):.2f}x"
        print(f"| {count} | {min(ref):.3f} / {statistics.median(ref):.3f} | {gl_text} | {ratio} |")


if __name__ == "__main__":
    main()
