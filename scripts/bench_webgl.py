"""Frame times of the browser's WebGL2 renderer, in headless Chromium, as the lab's tests run it.

    .venv/bin/python scripts/bench_webgl.py [--triangles 16000 100000] [--frames 30] [--size 512]
    .venv/bin/python scripts/bench_webgl.py --gpu      # Chromium's own GPU choice instead of SwiftShader
    .venv/bin/python scripts/bench_webgl.py --build before=/tmp/dist-old --build after=frontend/dist

Serves the built app (`npm run build`) with the service on a free loopback port, opens it in
Debian's Chromium (SwiftShader pinned, as in tests/browser, unless --gpu), and for a lit sphere of
about each size (3 lights: point, directional, spot) calls `window.lightlab.benchmark()`: frames
drawn back to back, each waited for with a one-pixel `readPixels`, warm (the programs compiled and
the mesh uploaded before timing). "drag" changes the first light's diffuse color before every frame,
as a slider does; its shader compiles and buffer uploads must be 0. Results go to stdout as a
Markdown table for BENCHMARKS.md ("Browser").

With --build NAME=DIR (repeated) several builds of the app are timed in the same browser, each in
its own page and served from its own port, interleaved case by case (a build's frames never all run
while the machine is busier), so that a change can be measured against the build before it.
"""

from __future__ import annotations

import argparse
import json
import math
import platform
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path
from typing import Any

from benchmark import sphere_scene_json  # scripts/: the same frame as the reference benchmark

from lightlab.crosscheck.browser import HEADLESS_ARGS, SWIFTSHADER_ARGS

ROOT = Path(__file__).resolve().parents[1]
DIST = ROOT / "frontend" / "dist"


def serve(dist: Path = DIST) -> tuple[str, Any]:
    """The service with the built app `dist`, on a free loopback port, in a thread."""
    import socket

    import uvicorn

    from lightlab.api import create_app
    from lightlab.api.config import Settings

    tmp = tempfile.mkdtemp(prefix="lightlab-bench-")
    app = create_app(Settings(data_dir=Path(tmp), frontend_dir=dist, render_prestart=False, render_workers=1,
                              instructor_token="benchmark-token-0123456789"))
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    server = uvicorn.Server(uvicorn.Config(app, host="127.0.0.1", port=port, log_level="warning"))
    threading.Thread(target=server.run, daemon=True).start()
    while not server.started:
        time.sleep(0.05)
    return f"http://127.0.0.1:{port}", server


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0] if __doc__ else None)
    parser.add_argument("--triangles", type=int, nargs="+", default=[16_000, 100_000])
    parser.add_argument("--frames", type=int, default=30)
    parser.add_argument("--size", type=int, default=512, help="viewport width and height")
    parser.add_argument("--gpu", action="store_true", help="let Chromium pick its GPU backend (no SwiftShader)")
    parser.add_argument("--build", action="append", default=[], metavar="NAME=DIR",
                        help="time the app built in DIR (repeatable; default: frontend/dist)")
    args = parser.parse_args(argv)
    builds: list[tuple[str, Path]] = []
    for item in args.build or [f"ours={DIST}"]:
        name, sep, folder = item.partition("=")
        if not sep or not name or not folder:
            print(f"bench_webgl: --build {item!r}: expected NAME=DIR, e.g. before=/tmp/dist", file=sys.stderr)
            return 2
        builds.append((name, Path(folder)))
    for name, folder in builds:
        if not (folder / "index.html").is_file():
            print(f"bench_webgl: build {name}: no index.html in {folder}; build the frontend first: npm run build",
                  file=sys.stderr)
            return 1
    from playwright.sync_api import sync_playwright

    servers = [(name, *serve(folder)) for name, folder in builds]
    chromium_args = HEADLESS_ARGS + ([] if args.gpu else SWIFTSHADER_ARGS)
    version = subprocess.run(["/usr/bin/chromium", "--version"], capture_output=True, text=True).stdout.strip()
    rows = []
    with sync_playwright() as p, tempfile.TemporaryDirectory(prefix="lightlab-bench-profile-") as profile:
        context = p.chromium.launch_persistent_context(profile, executable_path="/usr/bin/chromium", headless=True,
                                                       args=chromium_args, device_scale_factor=1)
        pages = []
        for k, (name, url, _) in enumerate(servers):
            page = context.pages[0] if k == 0 else context.new_page()
            page.goto(url + "/")
            page.evaluate("() => window.lightlab.ready")
            pages.append((name, page))
        renderer = pages[0][1].evaluate("""() => { const gl = document.getElementById('gl-canvas').getContext('webgl2');
            const info = gl.getExtension('WEBGL_debug_renderer_info');
            return info ? gl.getParameter(info.UNMASKED_RENDERER_WEBGL) : gl.getParameter(gl.RENDERER); }""")
        for triangles in args.triangles:
            for per_fragment in (False, True):
                scene = sphere_scene_json(triangles, args.size, per_fragment)
                for name, page in pages:
                    page.bring_to_front()
                    page.evaluate("async (s) => { await window.lightlab.loadScene(s); }", scene)
                    page.evaluate("() => window.lightlab.benchmark({frames: 2})")  # warm-up
                    for vary in (False, True):
                        r = page.evaluate("(o) => window.lightlab.benchmark(o)", {"frames": args.frames, "vary": vary})
                        rows.append({"build": name, "lighting": "per fragment" if per_fragment else "per vertex",
                                     "mode": "drag" if vary else "static", **r})
        context.close()
    for _, _, server in servers:
        server.should_exit = True

    print(f"WebGL2, {args.size}x{args.size}, 3 lights, {args.frames} frames each, warm; {version}; "
          f"renderer: {renderer}; {platform.machine()}, {platform.system()}")
    print()
    several = len(servers) > 1
    print(("| build " if several else "") + "| triangles | lighting | frames | median ms | p95 ms | min ms "
          "| fps (median) | compiles | uploads |")
    print(("|---" if several else "") + "|---:|---|---|---:|---:|---:|---:|---:|---:|")
    for r in rows:
        fps = 1000 / r["medianMs"] if r["medianMs"] > 0 else math.inf
        print((f"| {r['build']} " if several else "") + f"| {r['triangles']:,} | {r['lighting']} | {r['mode']} | "
              f"{r['medianMs']:.1f} | {r['p95Ms']:.1f} | {r['minMs']:.1f} | {fps:.1f} | {r['shaderCompiles']} | "
              f"{r['bufferUploads']} |")
    print()
    print(json.dumps(rows))
    return 0


if __name__ == "__main__":
    sys.exit(main())
