"""Fixtures of the browser tests: the built app served on loopback, headless Chromium, one lab page.

The app is `frontend/dist` (`npm run build`) served by the real service (`lightlab.api.create_app`,
which also answers `/api/meshes/{name}`), run with uvicorn in a thread on a free loopback port.
Chromium is Debian's (`/usr/bin/chromium`), driven by Playwright for Python, headless with
SwiftShader pinned so that rasterization is repeatable, in a fresh profile, at device scale 1.
One page is opened per test process and reused: scenes are opened through `window.lightlab`.

Per-scene figures are attached to each test report (`user_properties`) and printed at the end of the
run, from every xdist worker.
"""

from __future__ import annotations

import base64
import tempfile
import threading
import time
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from numpy.typing import NDArray

from lightlab.compare import read_png
from lightlab.crosscheck.browser import CHROMIUM as CHROMIUM_PATH
from lightlab.crosscheck.browser import CHROMIUM_ARGS
from lightlab.loopback import free_port
from support import reported_rows

ROOT = Path(__file__).resolve().parents[2]
DIST = ROOT / "frontend" / "dist"
CHROMIUM = Path(CHROMIUM_PATH)
FIGURES_KEY = "webgl_figures"

sync_api = pytest.importorskip("playwright.sync_api", reason="playwright is a dev dependency: pip install -e .[dev]")


def _make_app(data_dir: Path) -> Any:
    from lightlab.api import create_app
    from lightlab.api.config import Settings

    return create_app(Settings(data_dir=data_dir, frontend_dir=DIST, render_prestart=False, render_workers=1,
                               instructor_token="browser-test-token"))


@contextmanager
def serving(app: Any, name: str) -> Iterator[str]:
    """`app` served by uvicorn on a free loopback port, in a thread named `name`, while the block runs: its URL."""
    import uvicorn

    if not (DIST / "index.html").is_file():
        pytest.fail("the frontend is not built: run `npm run build` (scripts/test.sh does)")
    port = free_port()
    server = uvicorn.Server(uvicorn.Config(app, host="127.0.0.1", port=port, log_level="warning", lifespan="on"))
    thread = threading.Thread(target=server.run, name=name, daemon=True)
    thread.start()
    deadline = time.monotonic() + 30
    while not server.started:
        if not thread.is_alive() or time.monotonic() > deadline:
            pytest.fail("the service did not start")
        time.sleep(0.05)
    try:
        yield f"http://127.0.0.1:{port}"
    finally:
        server.should_exit = True
        thread.join(timeout=10)


@pytest.fixture(scope="session")
def server_url() -> Iterator[str]:
    """The service with the built frontend, on a free loopback port."""
    with tempfile.TemporaryDirectory(prefix="lightlab-browser-") as tmp, \
            serving(_make_app(Path(tmp)), "lightlab-browser-server") as url:
        yield url


@pytest.fixture(scope="session")
def chromium() -> Iterator[Any]:
    """A persistent context of headless Chromium in a fresh profile (its own --user-data-dir)."""
    if not CHROMIUM.exists():
        pytest.fail(f"{CHROMIUM} is missing: scripts/setup.sh installs Debian's chromium")
    with sync_api.sync_playwright() as p, tempfile.TemporaryDirectory(prefix="lightlab-chromium-") as profile:
        context = p.chromium.launch_persistent_context(
            profile, executable_path=str(CHROMIUM), headless=True, args=CHROMIUM_ARGS,
            device_scale_factor=1, viewport={"width": 1400, "height": 1000},
        )
        try:
            yield context
        finally:
            context.close()


class LabPage:
    """The app in one page, driven through `window.lightlab`."""

    def __init__(self, page: Any, url: str) -> None:
        self.page = page
        self.url = url
        self.console: list[str] = []
        page.on("console", lambda msg: self.console.append(f"{msg.type}: {msg.text}"))
        page.on("pageerror", lambda err: self.console.append(f"pageerror: {err}"))

    def open(self, suffix: str = "/") -> None:
        """A fresh load of the app at `suffix` (a change of the hash alone would not reload it)."""
        self.page.goto("about:blank")
        self.page.goto(self.url + suffix)
        try:
            self.page.wait_for_function("() => window.lightlab !== undefined", timeout=30_000)
        except sync_api.TimeoutError:
            pytest.fail("the app did not start; its console said:\n" + "\n".join(self.console))
        self.page.evaluate("() => window.lightlab.ready")

    def load(self, scene: dict[str, Any]) -> None:
        """loadScene: resolves once a frame of the scene is drawn."""
        self.page.evaluate("async (s) => { await window.lightlab.loadScene(s); }", scene)

    def load_error(self, scene: Any) -> str:
        """The message loadScene rejects with (`path: message`)."""
        return str(self.page.evaluate(
            "async (s) => { try { await window.lightlab.loadScene(s); return 'resolved'; }"
            " catch (e) { return e.message; } }", scene))

    def snapshot(self) -> NDArray[np.uint8]:
        url = str(self.page.evaluate("() => window.lightlab.snapshot()"))
        prefix = "data:image/png;base64,"
        assert url.startswith(prefix), url[:40]
        return read_png(base64.b64decode(url[len(prefix):]))

    def stats(self) -> dict[str, float]:
        return dict(self.page.evaluate("() => ({...window.lightlab.stats})"))


def pick_preset(lab: LabPage, slug: str) -> None:
    """Open a preset as a student does: the Scenes menu, then the preset's entry."""
    lab.page.locator("#scenes").click()
    entry = lab.page.locator(f'#scenes-dialog button[data-slug="{slug}"]')
    entry.wait_for(timeout=30_000)
    entry.click()
    lab.page.wait_for_function("(slug) => new URLSearchParams(location.search).get('preset') === slug", arg=slug,
                               timeout=30_000)


@pytest.fixture(scope="session")
def lab(chromium: Any, server_url: str) -> LabPage:
    page = chromium.pages[0] if chromium.pages else chromium.new_page()
    lab = LabPage(page, server_url)
    lab.open()
    return lab


def pytest_terminal_summary(terminalreporter: pytest.TerminalReporter) -> None:
    rows = reported_rows(terminalreporter, FIGURES_KEY)
    if not rows:
        return
    terminalreporter.section("WebGL2 (headless Chromium, SwiftShader) vs reference")
    width = max(len(r["scene"]) for r in rows)
    for r in sorted(rows, key=lambda r: r["scene"]):
        psnr = "inf" if r["psnr"] is None else f"{r['psnr']:.1f}"
        verdict = "agree" if r["agree"] else "DISAGREE"
        terminalreporter.write_line(
            f"{r['scene']:<{width}}  {verdict:<8} matching {100 * r['matching_fraction']:7.3f}%  "
            f"non-matching {r['non_matching']:4d} (inside {r['non_matching_inside']})  "
            f"max diff {r['max_channel_difference']:3d}  MAE {r['mean_absolute_error']:.3f}  PSNR {psnr} dB")
    agreeing = sum(r["agree"] for r in rows)
    terminalreporter.write_line(f"{len(rows)} scenes, {agreeing} agree")
