"""What each view of "The image shows" adds to a change of the scene, in headless Chromium.

    npm run build && .venv/bin/python scripts/bench_views.py [--changes 40] [--rounds 3]

For each scene and each view, moves a slider `--changes` times and reads how long the view's own
redraw took (`#view-canvas`'s `data-ms`: its offscreen draws, their read-back and the 2D canvas;
the image itself is drawn apart and is what scripts/bench_webgl.py times). The split and the
observer draw the scene twice (two halves; the observer and the camera's image), every other view
once; "the image" draws nothing more. Results go to stdout as a Markdown table for BENCHMARKS.md
("The views").
"""

from __future__ import annotations

import argparse
import json
import sys
import tempfile
from pathlib import Path
from typing import Any

from bench_webgl import serve  # scripts/: the same service on loopback

from lightlab.crosscheck.browser import CHROMIUM_ARGS

ROOT = Path(__file__).resolve().parents[1]
MODES = ["image", "diffuse", "light0", "depth", "ids", "split", "observer"]


def scenes() -> dict[str, dict[str, Any]]:
    base: dict[str, Any] = {
        "format": "lightlab-scene/1",
        "lights": [{"position": [1, 2, 3, 1]}, {"position": [-1, 1, 1, 0], "diffuse": [0.3, 0.3, 0.5, 1]}],
        "objects": [{"mesh": {"primitive": "sphere", "slices": 48, "stacks": 24},
                     "material": {"specular": [1, 1, 1, 1], "shininess": 30}}],
    }
    return {
        "a sphere, 512x512": base,
        "the teapot, 512x512": {**base, "objects": [{"mesh": {"asset": "teapot"}}]},
        "a sphere, 1024x768": {**base, "viewport": {"width": 1024, "height": 768}},
    }


CHANGES = """async ([changes]) => {
    const slider = document.querySelector('input[type=range][data-path="lights.0.linear_attenuation"]');
    const view = document.getElementById('view-canvas');
    const times = [];
    for (let n = 0; n < changes; n++) {
        const before = Number(view.dataset.drawn || 0);
        slider.value = String(((n % 20) + 1) / 40);
        slider.dispatchEvent(new Event('input', { bubbles: true }));
        const t0 = performance.now();
        while (Number(view.dataset.drawn || 0) === before && performance.now() - t0 < 5000) {
            await new Promise((r) => requestAnimationFrame(r));
        }
        times.push(Number(view.dataset.ms));
    }
    slider.dispatchEvent(new Event('change', { bubbles: true }));
    times.sort((a, b) => a - b);
    return { median: times[Math.floor(times.length / 2)], p95: times[Math.floor(times.length * 0.95)] };
}"""


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0] if __doc__ else None)
    parser.add_argument("--changes", type=int, default=40)
    parser.add_argument("--rounds", type=int, default=3, help="each figure is the best median of this many rounds")
    args = parser.parse_args(argv)
    from playwright.sync_api import sync_playwright

    url, server = serve(ROOT / "frontend" / "dist")
    best: dict[tuple[str, str], dict[str, float]] = {}
    with sync_playwright() as p, tempfile.TemporaryDirectory(prefix="lightlab-bench-profile-") as profile:
        context = p.chromium.launch_persistent_context(profile, executable_path="/usr/bin/chromium", headless=True,
                                                       args=CHROMIUM_ARGS, device_scale_factor=1,
                                                       viewport={"width": 1280, "height": 900})
        page = context.pages[0]
        page.goto(url + "/")
        page.evaluate("() => window.lightlab.ready")
        for _ in range(args.rounds):
            for name, scene in scenes().items():
                page.evaluate("async (s) => { await window.lightlab.loadScene(s); }", scene)
                for mode in MODES:
                    page.locator("#view-mode").select_option(mode)
                    r = page.evaluate(CHANGES, [args.changes])
                    key = (name, mode)
                    if key not in best or r["median"] < best[key]["median"]:
                        best[key] = r
        context.close()
    server.should_exit = True

    print(f"The views' own redraw per change, {args.changes} changes, best of {args.rounds} rounds (ms)")
    print()
    print("| scene | view | median ms | p95 ms |")
    print("|---|---|---:|---:|")
    for (name, mode), r in best.items():
        print(f"| {name} | {mode} | {r['median']:.2f} | {r['p95']:.2f} |")
    print()
    print(json.dumps([{"scene": s, "view": m, **r} for (s, m), r in best.items()]))
    return 0


if __name__ == "__main__":
    sys.exit(main())
