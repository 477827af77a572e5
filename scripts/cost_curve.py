"""Cost curve of the renderers: frame time and peak memory against triangles and against pixels.

    .venv/bin/python scripts/cost_curve.py [--repeat 5] [--limit-s 180] [--markdown]

With --markdown the tables and the fitted growth orders, for BENCHMARKS.md; without it every point as
JSON. Progress goes to stderr.

The scene is scripts/benchmark.py's lit sphere (`sphere_scene_json`). One sphere holds at most
2 * 512 * 255 triangles there (slices = 2 * stacks, slices <= 512), so a scene past that is a grid
of g x g spheres of radius 1/g (1M triangles: 2 x 2) covering the same area of the image: along the
triangle axis the fragments stay about the same and only the triangles grow. Every scene is passed
through the service's own checks (`lightlab.api.scenes.prepare` with the default Settings), so each
point is one the service accepts, and its triangle count is the service's.

Each point (renderer, triangles, viewport) runs in a fresh child process, so its peak memory is that
render's alone: the child reports its own VmHWM (peak resident set, /proc/self/status) once after
its imports and the scene's parse ("baseline") and once after its frames ("peak"). Nothing is
subtracted in the tables; the growth orders of memory are fitted to peak - baseline, what the frames
added to a process that had already loaded numpy, pydantic and lightlab's renderer module.
Timing is warm as in scripts/benchmark.py: one frame first, then best and median of `--repeat`.

Bounded in time: a point whose time, extrapolated from the points before it on the same axis, would
run past `--limit-s` (its frames and its start together) is skipped and marked so, and a child that
runs past the limit anyway is stopped and marked so.

The largest scene the service accepts (max_scene_triangles at max_viewport_pixels) is drawn last by
each renderer under the render worker's memory limit (RLIMIT_DATA = worker_memory_bytes, as
`render_pool._limit_memory` sets it): a MemoryError there is what the service answers with a 422.
When it fails, it is drawn again without the limit to measure what it needs; when it is drawn, the
least RLIMIT_DATA it is drawn under is found by bisection (to 64 MiB). The service's limits bound
triangles and pixels but not fragments, so last comes overdraw: 1 to 64 planes that each cover the
largest viewport (2 triangles each), one behind the other, under the same limit.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import platform
import statistics
import subprocess
import sys
import time
from dataclasses import asdict, dataclass
from datetime import date
from pathlib import Path
from typing import TYPE_CHECKING, Any

from benchmark import sphere_scene_json  # scripts/: the same frame as the reference benchmark

from lightlab.api.config import Settings
from lightlab.scene.model import MAX_VIEWPORT

if TYPE_CHECKING:
    from collections.abc import Callable

    from lightlab.meshes import AssetLibrary
    from lightlab.scene import Scene

MAX_SPHERE_TRIANGLES = 2 * 512 * 255  # sphere_scene_json's slices = 2 * stacks, and the model's slices <= 512
RENDERERS = ("reference", "opengl")
OVERDRAW_PLANES = (1, 4, 16, 32, 48, 64)
MiB = 1024 * 1024


def cost_scene_json(triangles: int, width: int, height: int) -> dict[str, Any]:
    """About `triangles` triangles of lit spheres on a `width` x `height` viewport: one sphere up to
    MAX_SPHERE_TRIANGLES, else g x g spheres of radius 1/g in the unit sphere's square."""
    grid = 1
    while triangles / (grid * grid) > MAX_SPHERE_TRIANGLES:
        grid += 1
    scene = sphere_scene_json(triangles // (grid * grid), width)
    scene["viewport"] = {"width": width, "height": height}
    if grid > 1:
        (sphere,) = scene["objects"]
        radius = 1.0 / grid
        scene["objects"] = [
            {**sphere, "mesh": {**sphere["mesh"], "radius": radius},
             "transform": [{"translate": [-1 + (2 * i + 1) * radius, -1 + (2 * j + 1) * radius, 0]}]}
            for i in range(grid) for j in range(grid)]
    return scene


def overdraw_scene_json(planes: int, width: int, height: int) -> dict[str, Any]:
    """`planes` planes of 2 triangles, each covering the whole viewport, one behind the other, in the
    sphere scene's lights and material: planes x pixels fragments from 2 x planes triangles."""
    scene = sphere_scene_json(1000, width)
    scene["viewport"] = {"width": width, "height": height}
    material = scene["objects"][0]["material"]
    scene["objects"] = [{"mesh": {"primitive": "plane", "width": 10, "depth": 10}, "material": material,
                         "transform": [{"translate": [0, 0, -0.01 * k]}, {"rotate": [90, 1, 0, 0]}]}
                        for k in range(planes)]
    return scene


def largest_viewport(settings: Settings) -> tuple[int, int]:
    """The squarest viewport of the most pixels the service draws: width x height <= max_viewport_pixels,
    each side within the scene model's 1..MAX_VIEWPORT."""
    best = (0, 0)
    for width in range(1, MAX_VIEWPORT + 1):
        height = min(MAX_VIEWPORT, settings.max_viewport_pixels // width)
        if height >= 1 and (width * height, -abs(width - height)) > (best[0] * best[1], -abs(best[0] - best[1])):
            best = (width, height)
    return best


def high_water_kib() -> int:
    """VmHWM of this process: its peak resident set so far, in KiB."""
    for line in Path("/proc/self/status").read_text().splitlines():
        if line.startswith("VmHWM:"):
            return int(line.split()[1])
    raise RuntimeError("/proc/self/status has no VmHWM line (not Linux?)")


def child(renderer: str, triangles: int, width: int, height: int, repeat: int, memory_limit: int,
          overdraw: int) -> dict[str, Any]:
    """One point, in this (fresh) process: the service's checks, a warm-up frame, `repeat` timed frames."""
    from lightlab.api.scenes import ScenePolicy, prepare
    from lightlab.meshes import DEFAULT_LIBRARY, AssetError
    from lightlab.renderers.reference import render as render_reference

    render: Callable[[Scene, AssetLibrary], Any] = render_reference
    if renderer == "opengl":
        from lightlab.renderers.opengl import render_opengl

        render = render_opengl

    def no_assets(name: str) -> int:
        raise AssetError(f"the cost curve's scenes have no assets ({name!r})")

    data = overdraw_scene_json(overdraw, width, height) if overdraw else cost_scene_json(triangles, width, height)
    prepared = prepare(data, renderer=renderer,
                       policy=ScenePolicy.of(Settings()), triangles_of=no_assets)
    scene = prepared.scene
    result: dict[str, Any] = {"triangles": prepared.triangles, "baseline_kib": high_water_kib()}
    if memory_limit > 0:
        import resource

        from lightlab.api.render_pool import _limit_memory  # the worker's own rule, not a copy of it

        _limit_memory(memory_limit)
        result["limit_bytes"] = resource.getrlimit(resource.RLIMIT_DATA)[0]
    from lightlab.renderers.allocator import keep_freed_memory

    keep_freed_memory()  # as the render worker does
    times: list[float] = []
    try:
        render(scene, DEFAULT_LIBRARY)  # warm-up: context creation, first-draw compilation, mesh generation
        for _ in range(repeat):
            start = time.perf_counter()
            render(scene, DEFAULT_LIBRARY)
            times.append(time.perf_counter() - start)
    except MemoryError as exc:
        result["error"] = f"MemoryError ({exc})" if str(exc) else "MemoryError"
    result["times"] = times
    result["peak_kib"] = high_water_kib()
    return result


@dataclass
class Point:
    renderer: str
    triangles: int
    width: int
    height: int
    times: list[float]
    baseline_kib: int = 0
    peak_kib: int = 0
    wall_s: float = 0.0
    note: str = ""
    overdraw: int = 0  # full-viewport planes instead of spheres, when > 0

    @property
    def ok(self) -> bool:
        return bool(self.times) and not self.note

    @property
    def pixels(self) -> int:
        return self.width * self.height

    @property
    def best(self) -> float:
        return min(self.times)


def run_point(renderer: str, triangles: int, width: int, height: int, repeat: int, limit_s: float,
              memory_limit: int = 0, overdraw: int = 0) -> Point:
    command = [sys.executable, __file__, "--child", renderer, str(triangles), str(width), str(height),
               "--repeat", str(repeat), "--memory-limit", str(memory_limit), "--overdraw", str(overdraw)]
    start = time.perf_counter()
    try:
        done = subprocess.run(command, capture_output=True, text=True, timeout=limit_s, check=False)
    except subprocess.TimeoutExpired:
        return Point(renderer, triangles, width, height, [], wall_s=limit_s,
                     note=f"stopped: ran past the limit of {limit_s:.0f} s", overdraw=overdraw)
    wall = time.perf_counter() - start
    lines = done.stdout.strip().splitlines()
    if done.returncode != 0 or not lines:
        tail = (done.stderr.strip().splitlines() or [f"exit status {done.returncode}"])[-1]
        return Point(renderer, triangles, width, height, [], wall_s=wall, note=f"failed: {tail}", overdraw=overdraw)
    out = json.loads(lines[-1])
    return Point(renderer, out["triangles"], width, height, out["times"], out["baseline_kib"], out["peak_kib"],
                 wall, out.get("error", ""), overdraw)


def size_of(p: Point, axis: str) -> int:
    return p.triangles if axis == "triangles" else p.pixels


def predicted_s(before: list[Point], axis: str, size: int, repeat: int) -> float | None:
    """Wall time of a point at `size` on `axis` from the points before it on that axis: the log-log
    slope of the last two (or linear growth after one), its start-up taken as the last one's."""
    done = [p for p in before if p.ok]
    if not done:
        return None
    last = done[-1]
    x_last = size_of(last, axis)
    slope = 1.0
    if len(done) >= 2 and size_of(done[-2], axis) != x_last:
        prev = done[-2]
        slope = max(0.0, math.log(last.best / prev.best) / math.log(x_last / size_of(prev, axis)))
    frame = last.best * float((size / x_last) ** slope)
    start_up = max(0.0, last.wall_s - (repeat + 1) * last.best)
    return start_up + (repeat + 1) * frame


def least_limit(renderer: str, triangles: int, width: int, height: int, high: int, limit_s: float,
                step: int = 64 * MiB) -> tuple[int, int]:
    """(low, high): the scene fails under RLIMIT_DATA = low and is drawn under high (one frame each try),
    found by bisection to `step`; `high` is where it is known to be drawn."""
    low = 0
    while high - low > step:
        middle = (low + high) // 2
        if run_point(renderer, triangles, width, height, 0, limit_s, middle).note:
            low = middle
        else:
            high = middle
    return low, high


def series(renderer: str, axis: str, sizes: list[tuple[int, int, int]], repeat: int, limit_s: float) -> list[Point]:
    points: list[Point] = []
    for triangles, width, height in sizes:
        guess = predicted_s(points, axis, triangles if axis == "triangles" else width * height, repeat)
        if guess is not None and guess > limit_s:
            points.append(Point(renderer, triangles, width, height, [],
                                note=f"skipped: predicted {guess:.0f} s, past the limit of {limit_s:.0f} s"))
        else:
            points.append(run_point(renderer, triangles, width, height, repeat, limit_s))
        print(f"  {renderer} {axis} {triangles} @ {width}x{height}: "
              f"{describe_time(points[-1])}, peak {describe_memory(points[-1])}", file=sys.stderr, flush=True)
    return points


def slope(xs: list[float], ys: list[float]) -> float | None:
    """Least-squares slope of log y against log x."""
    pairs = [(math.log(x), math.log(y)) for x, y in zip(xs, ys, strict=True) if x > 0 and y > 0]
    if len(pairs) < 2:
        return None
    mx = statistics.fmean(p[0] for p in pairs)
    my = statistics.fmean(p[1] for p in pairs)
    sxx = math.fsum((p[0] - mx) ** 2 for p in pairs)
    return math.fsum((p[0] - mx) * (p[1] - my) for p in pairs) / sxx if sxx else None


def growth(points: list[Point], axis: str) -> str:
    ok = [p for p in points if p.ok]
    xs = [float(size_of(p, axis)) for p in ok]
    t = slope(xs, [p.best for p in ok])
    m = slope(xs, [float(p.peak_kib - p.baseline_kib) for p in ok])
    t_text = "n/a" if t is None else f"{axis}^{t:.2f}"
    m_text = "n/a" if m is None else f"{axis}^{m:.2f}"
    text = f"time grows as {t_text}, memory above the baseline as {m_text} (fit to {len(ok)} points)"
    if len(ok) >= 3:
        # The fixed cost of a frame (its pixels, for the triangle axis) flattens the fit over all points;
        # the last step is where the axis's own cost dominates.
        t_last = slope(xs[-2:], [p.best for p in ok[-2:]])
        m_last = slope(xs[-2:], [float(p.peak_kib - p.baseline_kib) for p in ok[-2:]])
        if t_last is not None and m_last is not None:
            text += f"; over the last step, {axis}^{t_last:.2f} and {axis}^{m_last:.2f}"
    return text


def describe_time(p: Point) -> str:
    return p.note or f"{p.best:.3f} / {statistics.median(p.times):.3f}"


def describe_memory(p: Point) -> str:
    if not p.peak_kib:
        return "n/a"
    return f"{p.peak_kib / 1024:.0f} ({p.baseline_kib / 1024:.0f})"


def table(ref: list[Point], gl: list[Point], axis: str) -> list[str]:
    head = "triangles" if axis == "triangles" else "viewport (pixels)"
    rows = [f"| {head} | reference best / median (s) | opengl best / median (s) | ratio (best) "
            "| reference peak (baseline) MiB | opengl peak (baseline) MiB | ratio (peak) |",
            "|---|---|---|---|---|---|---|"]
    for r, g in zip(ref, gl, strict=True):
        label = f"{r.triangles}" if axis == "triangles" else f"{r.width}x{r.height} ({r.pixels})"
        ratio = f"{r.best / g.best:.2f}x" if r.ok and g.ok else "n/a"
        mem_ratio = f"{r.peak_kib / g.peak_kib:.2f}x" if r.peak_kib and g.peak_kib else "n/a"
        rows.append(f"| {label} | {describe_time(r)} | {describe_time(g)} | {ratio} | {describe_memory(r)} "
                    f"| {describe_memory(g)} | {mem_ratio} |")
    return rows


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=5, help="timed frames per point, after one warm-up frame")
    parser.add_argument("--limit-s", type=float, default=180.0, help="wall time of one point (one child process)")
    parser.add_argument("--markdown", action="store_true",
                        help="the tables and fits as Markdown for BENCHMARKS.md (default: every point as JSON)")
    parser.add_argument("--child", nargs=4, metavar=("RENDERER", "TRIANGLES", "WIDTH", "HEIGHT"),
                        help=argparse.SUPPRESS)
    parser.add_argument("--memory-limit", type=int, default=0, help=argparse.SUPPRESS)
    parser.add_argument("--overdraw", type=int, default=0, help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.child:
        renderer, triangles, width, height = args.child
        if renderer not in RENDERERS:
            parser.error(f"--child: renderer {renderer!r} is not one of {', '.join(RENDERERS)}")
        print(json.dumps(child(renderer, int(triangles), int(width), int(height), args.repeat, args.memory_limit,
                               args.overdraw)))
        return

    settings = Settings()
    big_w, big_h = largest_viewport(settings)
    triangle_sizes = [(n, 512, 512) for n in (1_000, 10_000, 100_000, settings.max_scene_triangles)]
    pixel_sizes = [(100_000, s, s) for s in (256, 512, 1024)]
    if (big_w, big_h) not in [(w, h) for _, w, h in pixel_sizes]:
        pixel_sizes.append((100_000, big_w, big_h))
    load_before = os.getloadavg()
    started = time.perf_counter()
    by_axis: dict[str, dict[str, list[Point]]] = {"triangles": {}, "pixels": {}}
    for renderer in RENDERERS:
        by_axis["triangles"][renderer] = series(renderer, "triangles", triangle_sizes, args.repeat, args.limit_s)
        by_axis["pixels"][renderer] = series(renderer, "pixels", pixel_sizes, args.repeat, args.limit_s)
    largest: dict[str, list[Point]] = {}
    needed: dict[str, tuple[int, int]] = {}
    for renderer in RENDERERS:
        limited = run_point(renderer, settings.max_scene_triangles, big_w, big_h, args.repeat, args.limit_s,
                            settings.worker_memory_bytes)
        largest[renderer] = [limited]
        if not limited.ok:
            largest[renderer].append(run_point(renderer, settings.max_scene_triangles, big_w, big_h, args.repeat,
                                               args.limit_s))
        print(f"  {renderer} largest: {describe_time(limited)}, peak {describe_memory(limited)}",
              file=sys.stderr, flush=True)
        if limited.ok:
            needed[renderer] = least_limit(renderer, settings.max_scene_triangles, big_w, big_h,
                                           settings.worker_memory_bytes, args.limit_s)
    overdraw: dict[str, list[Point]] = {}
    for renderer in RENDERERS:
        overdraw[renderer] = []
        for planes in OVERDRAW_PLANES:
            overdraw[renderer].append(run_point(renderer, 0, big_w, big_h, args.repeat, args.limit_s,
                                                settings.worker_memory_bytes, planes))
            print(f"  {renderer} overdraw {planes} @ {big_w}x{big_h}: {describe_time(overdraw[renderer][-1])}, "
                  f"peak {describe_memory(overdraw[renderer][-1])}", file=sys.stderr, flush=True)
    load_after = os.getloadavg()
    elapsed = time.perf_counter() - started

    out: list[str] = []
    out.append(f"python {platform.python_version()}, {platform.machine()}, {os.cpu_count()} cores, "
               f"{date.today().isoformat()}, repeat {args.repeat}, limit {args.limit_s:.0f} s a point, "
               f"{elapsed:.0f} s in all; load average (1, 5, 15 min) before "
               f"{', '.join(f'{x:.2f}' for x in load_before)}, after {', '.join(f'{x:.2f}' for x in load_after)}")
    out.append("")
    out.append("Against triangles, 512x512:")
    out.append("")
    out += table(by_axis["triangles"]["reference"], by_axis["triangles"]["opengl"], "triangles")
    out.append("")
    out.append(f"Against pixels, {by_axis['pixels']['reference'][0].triangles} triangles:")
    out.append("")
    out += table(by_axis["pixels"]["reference"], by_axis["pixels"]["opengl"], "pixels")
    out.append("")
    for axis in ("triangles", "pixels"):
        for renderer in RENDERERS:
            out.append(f"- {renderer}, against {axis}: {growth(by_axis[axis][renderer], axis)}")
    out.append("")
    limit_gib = settings.worker_memory_bytes / (1024 * MiB)
    out.append(f"The largest scene the service accepts ({largest['reference'][0].triangles} triangles, "
               f"{big_w}x{big_h}), under the worker's memory limit (RLIMIT_DATA {limit_gib:g} GiB):")
    out.append("")
    out.append("| renderer | memory limit | best / median (s) | peak (baseline) MiB |")
    out.append("|---|---|---|---|")
    for renderer in RENDERERS:
        for p in largest[renderer]:
            limit_text = f"{limit_gib:g} GiB" if p is largest[renderer][0] else "none"
            out.append(f"| {renderer} | {limit_text} | {describe_time(p)} | {describe_memory(p)} |")
    out.append("")
    for renderer, (low, high) in needed.items():
        out.append(f"- {renderer}: fails under RLIMIT_DATA {low / MiB:.0f} MiB, draws it under {high / MiB:.0f} MiB "
                   "(bisection, one frame a try)")
    out.append("")
    out.append(f"Overdraw: full-viewport planes one behind the other at {big_w}x{big_h}, under the same limit:")
    out.append("")
    out.append("| planes (triangles) | fragments | reference best / median (s) | reference peak (baseline) MiB "
               "| opengl best / median (s) | opengl peak (baseline) MiB |")
    out.append("|---|---|---|---|---|---|")
    for r, g in zip(overdraw["reference"], overdraw["opengl"], strict=True):
        out.append(f"| {r.overdraw} ({2 * r.overdraw}) | {r.overdraw * r.pixels} | {describe_time(r)} "
                   f"| {describe_memory(r)} | {describe_time(g)} | {describe_memory(g)} |")
    out.append("")
    for renderer in RENDERERS:
        ok = [p for p in overdraw[renderer] if p.ok]
        m = slope([float(p.overdraw * p.pixels) for p in ok], [float(p.peak_kib - p.baseline_kib) for p in ok])
        m_text = "n/a" if m is None else f"fragments^{m:.2f}"
        per = "n/a"
        if len(ok) >= 2:
            fragments = (ok[-1].overdraw - ok[-2].overdraw) * ok[-1].pixels
            per = f"{(ok[-1].peak_kib - ok[-2].peak_kib) * 1024 / fragments:.0f}"
        out.append(f"- {renderer}: memory above the baseline grows as {m_text}, {per} bytes a fragment "
                   f"between the last two planes counts that were drawn")
    if args.markdown:
        print("\n".join(out))
    else:
        every = {"triangles": by_axis["triangles"], "pixels": by_axis["pixels"], "largest": largest,
                 "overdraw": overdraw}
        print(json.dumps({"header": out[0], "points": {axis: {r: [asdict(p) for p in ps] for r, ps in rows.items()}
                                                        for axis, rows in every.items()},
                          "least_memory_limit_bytes": needed}, indent=1))


if __name__ == "__main__":
    main()
