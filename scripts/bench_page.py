"""What one control change costs the lab page itself (not the GPU), in headless Chromium.

    npm run build && .venv/bin/python scripts/bench_page.py [--events 120] [--dist frontend/dist ...]

For each scene below, dispatches `--events` input events on a control, as a dragged slider or an
orbit does, and times each event's handler in the page (`performance.now()` around
`dispatchEvent`): validation of the changed value, the undo step, updating every control in place,
the call bar and the overlay's scheduling. The frame itself is drawn on the next animation frame
and is what scripts/bench_webgl.py times. Several `--dist` folders (builds of different commits)
are measured in one run, interleaved, so that their figures compare. Results go to stdout as a
Markdown table for BENCHMARKS.md ("The page").
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import tempfile
from pathlib import Path
from typing import Any

from bench_webgl import serve  # scripts/: the same service on loopback

from lightlab.crosscheck.browser import CHROMIUM_ARGS

ROOT = Path(__file__).resolve().parents[1]


def scenes() -> dict[str, dict[str, Any]]:
    base: dict[str, Any] = {
        "format": "lightlab-scene/1",
        "lights": [{"position": [1, 2, 3, 1]}, {"position": [-1, 1, 1, 0], "diffuse": [0.3, 0.3, 0.5, 1]}],
        "objects": [{"mesh": {"primitive": "sphere", "slices": 48, "stacks": 24},
                     "material": {"specular": [1, 1, 1, 1], "shininess": 30}}],
    }
    n = 30_000
    inline = {"positions": [[math.cos(i), math.sin(i), i / n] for i in range(n)], "normals": [[0, 0, 1]] * n,
              "indices": [[i, i + 1, i + 2] for i in range(0, n - 2, 3)]}
    cubes = [{"mesh": {"primitive": "cube"}, "transform": [{"translate": [k / 10, 0, 0]}]} for k in range(40)]
    return {
        "a sphere, 2 lights": base,
        "8 lights, 40 objects": {**base, "lights": [{"position": [1, 2, 3, 1]}] * 8, "objects": cubes},
        "+ an inline mesh of 30,000 vertices": {**base, "objects": [*base["objects"], {"mesh": inline}]},
    }


TIME_EVENTS = """([selector, events, kind]) => {
    const el = document.querySelector(selector);
    if (el === null) return null;
    const times = [];
    for (let n = 0; n < events; n++) {
        let event;
        if (kind === 'slider') { el.value = String((n % 20) / 10); event = new Event('input', { bubbles: true }); }
        else { event = new WheelEvent('wheel', { deltaY: n % 2 ? 40 : -40, bubbles: true, cancelable: true }); }
        const t0 = performance.now();
        el.dispatchEvent(event);
        times.push(performance.now() - t0);
    }
    el.dispatchEvent(new Event('change', { bubbles: true }));
    times.sort((a, b) => a - b);
    return { median: times[Math.floor(times.length / 2)], p95: times[Math.floor(times.length * 0.95)] };
}"""

CONTROLS = {
    "slider": 'input[type=range][data-path="lights.0.linear_attenuation"]',
    "wheel (zoom)": "#view",
}


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0] if __doc__ else None)
    parser.add_argument("--events", type=int, default=120)
    parser.add_argument("--dist", type=Path, nargs="+", default=[ROOT / "frontend" / "dist"],
                        help="built apps to measure (e.g. a build of another commit), interleaved in one run")
    parser.add_argument("--rounds", type=int, default=3, help="each figure is the best median of this many rounds")
    args = parser.parse_args(argv)
    from playwright.sync_api import sync_playwright

    servers = [serve(d) for d in args.dist]
    best: dict[tuple[int, str, str], dict[str, float]] = {}
    with sync_playwright() as p, tempfile.TemporaryDirectory(prefix="lightlab-bench-profile-") as profile:
        context = p.chromium.launch_persistent_context(profile, executable_path="/usr/bin/chromium", headless=True,
                                                       args=CHROMIUM_ARGS, device_scale_factor=1,
                                                       viewport={"width": 1280, "height": 720})
        page = context.pages[0]
        for _ in range(args.rounds):
            for n, (url, _server) in enumerate(servers):
                page.goto(url + "/")
                page.evaluate("() => window.lightlab.ready")
                for name, scene in scenes().items():
                    page.evaluate("async (s) => { await window.lightlab.loadScene(s); }", scene)
                    for control, selector in CONTROLS.items():
                        r = page.evaluate(TIME_EVENTS, [selector, args.events, control.split()[0]])
                        if r is None:
                            continue
                        key = (n, name, control)
                        if key not in best or r["median"] < best[key]["median"]:
                            best[key] = r
        context.close()
    for _url, server in servers:
        server.should_exit = True

    print(f"The page's own time per control change, {args.events} events, best of {args.rounds} rounds (ms)")
    print()
    print("| build | scene | control | median ms | p95 ms |")
    print("|---|---|---|---:|---:|")
    for (n, name, control), r in best.items():
        print(f"| {args.dist[n]} | {name} | {control} | {r['median']:.2f} | {r['p95']:.2f} |")
    print()
    print(json.dumps([{"build": str(args.dist[n]), "scene": s, "control": c, **r} for (n, s, c), r in best.items()]))
    return 0


if __name__ == "__main__":
    sys.exit(main())
