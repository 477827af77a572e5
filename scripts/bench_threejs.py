"""Frame times of the browser's WebGL2 renderer beside three.js drawing the same sphere, in one run.

    .venv/bin/python scripts/bench_threejs.py [--triangles 16000 100000] [--frames 30] [--rounds 2] [--size 512]

The lab's page is served and timed as scripts/bench_webgl.py times it (`window.lightlab.benchmark`:
warm frames, each waited for with a one-pixel `readPixels`). three.js (the dev dependency `three`,
node_modules/three/build) draws the same frame in a second page of the same headless Chromium
(SwiftShader pinned): a sphere of the same slices and stacks (the same triangles), 512x512, the same
camera, a point, a directional and a spot light of 40 degrees, timed the same way (`renderer.render`
then a one-pixel `readPixels`). Our per-fragment lighting is set beside MeshPhongMaterial (per
fragment) and our per-vertex lighting beside MeshLambertMaterial (three.js lights it per fragment
too), each with no culling (`cull_face: none` / `side: DoubleSide`) and with back faces culled
(`cull_face: back` / `side: FrontSide`). The cases are interleaved, ours then three.js's, and the
whole sequence runs `--rounds` times; a cell is the median of its rounds' medians. The table goes to
stdout, in Markdown, for BENCHMARKS.md.
"""

from __future__ import annotations

import argparse
import json
import math
import platform
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path
from typing import Any

from bench_webgl import DIST, serve  # scripts/
from benchmark import sphere_scene_json  # scripts/: the same frame as the reference benchmark

from lightlab.crosscheck.browser import HEADLESS_ARGS, SWIFTSHADER_ARGS

ROOT = Path(__file__).resolve().parents[1]
THREE = ROOT / "node_modules" / "three"
THREE_ORIGIN = "http://three.bench.invalid"

# The three.js page: `window.bench.setup(options)` builds the frame, `window.bench.run(frames)` times it.
THREE_PAGE = """<!doctype html>
<html><head><meta charset="utf-8"><title>three.js benchmark</title></head>
<body style="margin:0"><canvas id="c"></canvas>
<script type="module">
import * as THREE from './three.module.js';
const canvas = document.getElementById('c');
const renderer = new THREE.WebGLRenderer({ canvas, antialias: false, powerPreference: 'high-performance' });
renderer.setPixelRatio(1);
let frame = null;
function setup(o) {
  if (frame !== null) frame.mesh.geometry.dispose();
  renderer.setSize(o.size, o.size, false);
  const scene = new THREE.Scene();
  scene.background = new THREE.Color(0, 0, 0);
  const camera = new THREE.PerspectiveCamera(o.camera.fovy, 1, o.camera.near, o.camera.far);
  camera.position.set(...o.camera.eye);
  camera.lookAt(0, 0, 0);
  scene.add(new THREE.AmbientLight(0xffffff, 0.2));  // GL's global ambient
  for (const l of o.lights) {
    const color = new THREE.Color(l.diffuse[0], l.diffuse[1], l.diffuse[2]);
    let light;
    if (l.position[3] === 0) {
      light = new THREE.DirectionalLight(color, 1);
    } else if (l.spot_cutoff !== undefined) {
      light = new THREE.SpotLight(color, 1, 0, l.spot_cutoff * Math.PI / 180, 0, 0);
      light.target.position.set(...l.spot_direction.map((d, k) => l.position[k] + d));
      scene.add(light.target);
    } else {
      light = new THREE.PointLight(color, 1, 0, 0);
    }
    light.position.set(l.position[0], l.position[1], l.position[2]);
    scene.add(light);
  }
  const side = o.culled ? THREE.FrontSide : THREE.DoubleSide;
  const color = new THREE.Color(...o.diffuse);
  const material = o.material === 'phong'
    ? new THREE.MeshPhongMaterial({ color, specular: 0xffffff, shininess: o.shininess, side })
    : new THREE.MeshLambertMaterial({ color, side });
  const mesh = new THREE.Mesh(new THREE.SphereGeometry(1, o.slices, o.stacks), material);
  scene.add(mesh);
  frame = { scene, camera, mesh };
  renderer.compile(scene, camera);
  renderer.render(scene, camera);
  return mesh.geometry.index.count / 3;
}
function run(frames) {
  const gl = renderer.getContext();
  const pixel = new Uint8Array(4);
  const times = [];
  for (let i = 0; i < frames; i++) {
    const t0 = performance.now();
    renderer.render(frame.scene, frame.camera);
    gl.readPixels(0, 0, 1, 1, gl.RGBA, gl.UNSIGNED_BYTE, pixel);
    times.push(performance.now() - t0);
  }
  times.sort((a, b) => a - b);
  return { medianMs: times[Math.floor(times.length / 2)], minMs: times[0], programs: renderer.info.programs.length };
}
window.bench = { setup, run, ready: true, revision: THREE.REVISION };
</script></body></html>
"""

# (row label, ours per fragment?, ours culled?, three.js material) in the order they run, ours first
CASES = [
    ("ours, per fragment, no culling (the default)", ("ours", True, False)),
    ("three.js MeshPhongMaterial, both sides drawn", ("phong", True, False)),
    ("ours, per fragment, back faces culled", ("ours", True, True)),
    ("three.js MeshPhongMaterial, front side only", ("phong", True, True)),
    ("ours, per vertex, no culling", ("ours", False, False)),
    ("three.js MeshLambertMaterial (per fragment), both sides drawn", ("lambert", False, False)),
    ("ours, per vertex, back faces culled", ("ours", False, True)),
    ("three.js MeshLambertMaterial (per fragment), front side only", ("lambert", False, True)),
]


def three_options(scene: dict[str, Any], material: str, culled: bool) -> dict[str, Any]:
    """The three.js frame of the lab's `scene` (sphere_scene_json's): its camera, lights, mesh and material."""
    obj = scene["objects"][0]
    return {
        "size": scene["viewport"]["width"],
        "camera": {"eye": scene["camera"]["eye"], "fovy": 45, "near": 0.1, "far": 100},  # the format's defaults
        "lights": scene["lights"],
        "slices": obj["mesh"]["slices"],
        "stacks": obj["mesh"]["stacks"],
        "diffuse": obj["material"]["diffuse"][:3],
        "shininess": obj["material"]["shininess"],
        "material": material,
        "culled": culled,
    }


def serve_three(page: Any) -> None:
    """Answer the three.js page's requests from the page above and node_modules/three/build."""
    build = THREE / "build"

    def handle(route: Any) -> None:
        name = route.request.url.removeprefix(THREE_ORIGIN + "/")
        if name == "":
            route.fulfill(status=200, content_type="text/html", body=THREE_PAGE)
        elif "/" not in name and (build / name).is_file():
            route.fulfill(status=200, content_type="text/javascript", body=(build / name).read_text(encoding="utf-8"))
        else:
            route.fulfill(status=404, body=f"bench_threejs: no {name!r} in {build}")

    page.route(THREE_ORIGIN + "/**", handle)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0] if __doc__ else None)
    parser.add_argument("--triangles", type=int, nargs="+", default=[16_000, 100_000])
    parser.add_argument("--frames", type=int, default=30)
    parser.add_argument("--rounds", type=int, default=2, help="times the whole interleaved sequence runs")
    parser.add_argument("--size", type=int, default=512, help="viewport width and height")
    args = parser.parse_args(argv)
    if not (DIST / "index.html").is_file():
        print("bench_threejs: build the frontend first: npm run build", file=sys.stderr)
        return 1
    if not (THREE / "build" / "three.module.js").is_file():
        print(f"bench_threejs: three.js is not installed ({THREE}): npm install", file=sys.stderr)
        return 1
    from playwright.sync_api import sync_playwright

    url, server = serve()
    version = subprocess.run(["/usr/bin/chromium", "--version"], capture_output=True, text=True).stdout.strip()
    times: dict[tuple[str, int], list[float]] = {}
    triangles_of: dict[int, int] = {}
    with sync_playwright() as p, tempfile.TemporaryDirectory(prefix="lightlab-bench-profile-") as profile:
        context = p.chromium.launch_persistent_context(profile, executable_path="/usr/bin/chromium", headless=True,
                                                       args=HEADLESS_ARGS + SWIFTSHADER_ARGS, device_scale_factor=1)
        ours = context.pages[0]
        ours.goto(url + "/")
        ours.evaluate("() => window.lightlab.ready")
        three = context.new_page()
        serve_three(three)
        three.goto(THREE_ORIGIN + "/")
        three.wait_for_function("() => window.bench !== undefined && window.bench.ready")
        revision = three.evaluate("() => window.bench.revision")
        renderer = ours.evaluate("""() => { const gl = document.getElementById('gl-canvas').getContext('webgl2');
            const info = gl.getExtension('WEBGL_debug_renderer_info');
            return info ? gl.getParameter(info.UNMASKED_RENDERER_WEBGL) : gl.getParameter(gl.RENDERER); }""")
        for _ in range(args.rounds):
            for n in args.triangles:
                for label, (who, per_fragment, culled) in CASES:
                    scene = sphere_scene_json(n, args.size, per_fragment)
                    if who == "ours":
                        ours.bring_to_front()
                        ours.evaluate("async (s) => { await window.lightlab.loadScene(s); }",
                                      {**scene, "cull_face": "back" if culled else "none"})
                        ours.evaluate("() => window.lightlab.benchmark({frames: 2})")  # warm-up
                        r = ours.evaluate("(o) => window.lightlab.benchmark(o)", {"frames": args.frames})
                        drawn = int(r["triangles"])
                    else:
                        three.bring_to_front()
                        drawn = int(three.evaluate("(o) => window.bench.setup(o)", three_options(scene, who, culled)))
                        three.evaluate("() => window.bench.run(2)")  # warm-up
                        r = three.evaluate("(n) => window.bench.run(n)", args.frames)
                    times.setdefault((label, n), []).append(float(r["medianMs"]))
                    if triangles_of.setdefault(n, drawn) != drawn:
                        print(f"bench_threejs: {label}: {drawn} triangles, the others {triangles_of[n]}",
                              file=sys.stderr)
                        return 1
        context.close()
    server.should_exit = True

    print(f"WebGL2, {args.size}x{args.size}, 3 lights (point, directional, spot), {args.frames} warm frames per "
          f"case, median of {args.rounds} interleaved rounds; three.js r{revision}; {version}; renderer: {renderer}; "
          f"{platform.machine()}, {platform.system()}")
    print()
    print("| frame | " + " | ".join(f"{triangles_of[n]:,} triangles" for n in args.triangles) + " |")
    print("|---|" + "---:|" * len(args.triangles))
    for label, _ in CASES:
        cells = [statistics.median(times[(label, n)]) for n in args.triangles]
        print(f"| {label} | " + " | ".join(f"{c:.0f} ms" if math.isfinite(c) else "-" for c in cells) + " |")
    print()
    print(json.dumps({f"{label} @ {n}": v for (label, n), v in times.items()}))
    return 0


if __name__ == "__main__":
    sys.exit(main())
