"""The browser's part of what a class costs: the page's start-up to its first frame, and the bundle's size.

    npm run --silent build && .venv/bin/python scripts/bench_startup.py [--runs 5] [--page /?preset=term-diffuse]
    .venv/bin/python scripts/bench_startup.py --url http://127.0.0.1:8000    # a lab already running on loopback

Starts `lightlab serve` on a free loopback port (a fresh data folder, the built page of frontend/dist) unless
`--url` names one, and opens each `--page` in Debian's headless Chromium (SwiftShader pinned, as the browser
tests run it; never a downloaded browser), `--runs` times each way:
- cold: a new browser on a fresh profile (`--user-data-dir` of its own: no HTTP cache, no compiled code);
- warm: the same tab reloaded (the HTTP cache revalidated, V8's code cache and the GPU process kept).
Each run records, from the navigation's start: the Navigation Timing milestones (response end of the
document, DOMContentLoaded, load), when the page's script had arrived (Resource Timing), and when
`window.lightlab.ready` resolved, which is after the page has drawn its first frame of the scene
(caught by a setter on `window.lightlab` installed before any of the page's scripts runs, so that the
moment is the promise's own, not when this script asked). Then every file of frontend/dist with its
raw and gzip (level 6) sizes, and the totals.
Results go to stdout as Markdown tables for BENCHMARKS.md ("The browser's start-up").
"""

from __future__ import annotations

import argparse
import gzip
import os
import platform
import statistics
import subprocess
import sys
import tempfile
import time
import urllib.request
from pathlib import Path
from typing import Any
from urllib.parse import urlsplit

from lightlab.crosscheck.browser import CHROMIUM, CHROMIUM_ARGS
from lightlab.loopback import free_port

ROOT = Path(__file__).resolve().parents[1]
DIST = ROOT / "frontend" / "dist"
MILESTONES = (("response end", "responseEnd"), ("script received", "scriptEnd"),
              ("DOMContentLoaded", "domContentLoaded"), ("load", "load"), ("first frame", "ready"))

# Before the page's own scripts: the moment `window.lightlab.ready` resolves, kept in window.__startup.
CATCH_READY = """(() => {
  let api;
  Object.defineProperty(window, 'lightlab', { configurable: true, get() { return api; }, set(value) {
    api = value;
    Promise.resolve(value && value.ready).then(() => { window.__startupReady = performance.now(); },
      (err) => { window.__startupFailed = String(err); });
  } });
})();"""

MEASURE = """async () => {
  const deadline = performance.now() + 60000;
  while (window.__startupReady === undefined && window.__startupFailed === undefined) {
    if (performance.now() > deadline) throw new Error('window.lightlab.ready did not resolve within 60 s');
    await new Promise((r) => setTimeout(r, 20));
  }
  if (window.__startupFailed !== undefined) throw new Error('window.lightlab.ready failed: ' + window.__startupFailed);
  while (performance.getEntriesByType('navigation')[0].loadEventEnd === 0) await new Promise((r) => setTimeout(r, 20));
  const nav = performance.getEntriesByType('navigation')[0];
  const resources = performance.getEntriesByType('resource');
  const script = resources.find((e) => e.initiatorType === 'script' && e.name.includes('/assets/'));
  return { responseEnd: nav.responseEnd, scriptEnd: script ? script.responseEnd : null,
           domContentLoaded: nav.domContentLoadedEventEnd, load: nav.loadEventEnd, ready: window.__startupReady,
           transferred: resources.reduce((sum, e) => sum + e.transferSize, nav.transferSize) };
}"""


def start_lab(data_dir: Path) -> tuple[str, subprocess.Popen[bytes]]:
    """`lightlab serve` on a free loopback port, once it answers /api/health."""
    port = free_port()
    env = {**os.environ, "LIGHTLAB_INSTRUCTOR_TOKEN": "bench-startup-token-0123456789"}
    process = subprocess.Popen([sys.executable, "-m", "lightlab.cli", "serve", "--host", "127.0.0.1", "--port",
                                str(port), "--data-dir", str(data_dir), "--log-level", "warning"],
                               env=env, stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    url = f"http://127.0.0.1:{port}"
    deadline = time.monotonic() + 90
    while True:
        try:
            with urllib.request.urlopen(f"{url}/api/health", timeout=2) as answer:
                if answer.status == 200:
                    return url, process
        except OSError:
            pass
        if process.poll() is not None:
            raise SystemExit(f"bench_startup: lightlab serve exited with {process.returncode}: "
                             f"{process.stderr.read().decode(errors='replace')[-2000:] if process.stderr else ''}")
        if time.monotonic() > deadline:
            process.terminate()
            raise SystemExit(f"bench_startup: lightlab serve did not answer {url}/api/health within 90 s")
        time.sleep(0.2)


def measure_startup(url: str, pages: list[str], runs: int) -> dict[tuple[str, str], list[dict[str, Any]]]:
    from playwright.sync_api import sync_playwright

    results: dict[tuple[str, str], list[dict[str, Any]]] = {}
    with sync_playwright() as p:
        for _ in range(runs):
            for page_path in pages:  # interleaved, so that a busy moment of the machine is spread over both pages
                with tempfile.TemporaryDirectory(prefix="lightlab-startup-profile-") as profile:
                    context = p.chromium.launch_persistent_context(profile, executable_path=CHROMIUM, headless=True,
                                                                   args=CHROMIUM_ARGS, device_scale_factor=1)
                    try:
                        context.add_init_script(CATCH_READY)
                        page = context.pages[0] if context.pages else context.new_page()
                        page.goto(url + page_path, wait_until="commit")
                        results.setdefault((page_path, "cold"), []).append(page.evaluate(MEASURE))
                        page.reload(wait_until="commit")
                        results.setdefault((page_path, "warm"), []).append(page.evaluate(MEASURE))
                    finally:
                        context.close()
    return results


def bundle_rows(dist: Path) -> list[tuple[str, int, int]]:
    rows = []
    for path in sorted(p for p in dist.rglob("*") if p.is_file()):
        data = path.read_bytes()
        rows.append((path.relative_to(dist).as_posix(), len(data), len(gzip.compress(data, compresslevel=6, mtime=0))))
    return rows


def loads(name: str) -> bool:
    """Whether the lab's page loads the file: the document, its script and style (not source maps, not the
    embedding example)."""
    return name == "index.html" or (name.startswith("assets/") and not name.endswith(".map"))


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0] if __doc__ else None)
    parser.add_argument("--runs", type=int, default=5, help="runs of each page, cold and warm (median reported)")
    parser.add_argument("--page", dest="pages", action="append",
                        help="a page to open (repeatable; default: / and /?preset=term-diffuse)")
    parser.add_argument("--url", help="a lab already running on loopback (default: start lightlab serve)")
    args = parser.parse_args(argv)
    pages = args.pages or ["/", "/?preset=term-diffuse"]
    if not (DIST / "index.html").is_file():
        print("bench_startup: build the page first: npm run --silent build", file=sys.stderr)
        return 1
    if args.runs < 1:
        parser.error("--runs: at least 1")
    if args.url is not None and urlsplit(args.url).hostname not in ("127.0.0.1", "localhost", "::1"):
        parser.error(f"--url {args.url!r}: only a lab on loopback (127.0.0.1, ::1 or localhost)")

    version = subprocess.run([CHROMIUM, "--version"], capture_output=True, text=True).stdout.strip()
    load_before = os.getloadavg()[0]
    with tempfile.TemporaryDirectory(prefix="lightlab-startup-") as tmp:
        process = None
        if args.url is None:
            url, process = start_lab(Path(tmp) / "data")
        else:
            url = args.url.rstrip("/")
        try:
            results = measure_startup(url, pages, args.runs)
        finally:
            if process is not None:
                process.terminate()
                process.wait(timeout=30)

    print(f"Start-up in {version}, SwiftShader, headless; {args.runs} runs each, median (min-max) ms from the "
          f"navigation's start; {os.cpu_count()} cores, {platform.machine()}; load average {load_before:.2f} "
          f"before, {os.getloadavg()[0]:.2f} after; {time.strftime('%Y-%m-%d %H:%M')}")
    print()
    print("| page | cache | " + " | ".join(name for name, _ in MILESTONES) + " | transferred KB |")
    print("|---|---|" + "---:|" * (len(MILESTONES) + 1))
    for (page_path, cache), runs in results.items():
        cells = []
        for _, key in MILESTONES:
            values = [r[key] for r in runs if r[key] is not None]
            cells.append(f"{statistics.median(values):.0f} ({min(values):.0f}-{max(values):.0f})" if values else "-")
        transferred = statistics.median(r["transferred"] for r in runs) / 1000
        print(f"| `{page_path}` | {cache} | " + " | ".join(cells) + f" | {transferred:.1f} |")
    print()
    rows = bundle_rows(DIST)
    print("| file of frontend/dist | bytes | gzip -6 bytes |")
    print("|---|---:|---:|")
    for name, raw, packed in rows:
        print(f"| {name} | {raw:,} | {packed:,} |")
    page_rows = [r for r in rows if loads(r[0])]
    print(f"| **what the page loads** ({len(page_rows)} files) | **{sum(r[1] for r in page_rows):,}** | "
          f"**{sum(r[2] for r in page_rows):,}** |")
    print(f"| all {len(rows)} files | {sum(r[1] for r in rows):,} | {sum(r[2] for r in rows):,} |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
