"""Headless Chromium driven by Playwright, set up so captures are repeatable.

Debian's chromium with SwiftShader pinned (the same rasterizer on every machine), a fresh
profile per session, device pixel ratio 1, and the drawing buffer read through the app's
`snapshot()` after `loadScene()` has drawn a frame, so nothing animates while capturing. Each
step has a time limit and says which step ran out of time.
"""

from __future__ import annotations

import base64
import shutil
import tempfile
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ..compare import read_png

CHROMIUM = "/usr/bin/chromium"
# SwiftShader pinned: the same software rasterizer everywhere, so captures repeat bit for bit.
SWIFTSHADER_ARGS = ["--use-angle=swiftshader", "--enable-unsafe-swiftshader"]
# Headless, as root, on a machine whose network is closed (no background connections).
HEADLESS_ARGS = ["--headless", "--no-sandbox", "--disable-background-networking", "--disable-component-update",
                 "--disable-sync", "--no-first-run", "--force-device-scale-factor=1"]
CHROMIUM_ARGS = HEADLESS_ARGS + SWIFTSHADER_ARGS


class BrowserError(RuntimeError):
    """A step in the browser failed or ran out of time; the message names the step."""


@dataclass
class LabPage:
    """One page of the lab, open and ready."""

    page: Any
    step_timeout_s: float

    def draw(self, scene: dict[str, Any]) -> NDArray[np.uint8]:
        """Load `scene` through `window.lightlab.loadScene` and return the drawing buffer (H, W, 3)."""
        try:
            url = self.page.evaluate(
                """async ([scene, ms]) => {
                    const limit = (p, what) => Promise.race([p, new Promise((_, reject) =>
                        setTimeout(() => reject(new Error(`${what} took longer than ${ms} ms`)), ms))]);
                    await limit(window.lightlab.loadScene(scene), "loadScene");
                    return await limit(window.lightlab.snapshot(), "snapshot");
                }""",
                [scene, int(self.step_timeout_s * 1000)],
            )
        except Exception as exc:  # Playwright's Error carries the page's message
            raise BrowserError(f"the browser could not draw the scene: {_first_line(exc)}") from None
        prefix = "data:image/png;base64,"
        if not isinstance(url, str) or not url.startswith(prefix):
            raise BrowserError("snapshot() did not return a PNG data URL")
        return read_png(base64.b64decode(url[len(prefix):]))


def _first_line(exc: BaseException) -> str:
    text = str(exc).strip()
    return text.splitlines()[0] if text else type(exc).__name__


def require_browser() -> None:
    """Raise `BrowserError` saying how to install what is missing: Playwright for Python (the optional
    `crosscheck` extra) or the system's Chromium, which Playwright drives instead of a browser of its own."""
    try:
        import playwright.sync_api  # noqa: F401
    except ImportError as exc:
        raise BrowserError(
            f"Playwright for Python is not installed ({exc}); it is the optional extra `crosscheck`: "
            "pip install 'lightlab[crosscheck]' (in a checkout: pip install '.[crosscheck]'). It drives the "
            f"system's Chromium ({CHROMIUM}: apt-get install chromium), so `playwright install` is not needed"
        ) from None
    if shutil.which(CHROMIUM) is None:
        raise BrowserError(f"{CHROMIUM} is missing: the cross-check drives the system's Chromium through Playwright; "
                           "apt-get install chromium")


@contextmanager
def lab_page(base_url: str, step_timeout_s: float = 60.0) -> Iterator[LabPage]:
    """Chromium on a fresh profile with the lab at `base_url` open and `window.lightlab.ready`."""
    require_browser()
    from playwright.sync_api import sync_playwright
    profile = tempfile.mkdtemp(prefix="lightlab-chromium-")
    try:
        with sync_playwright() as pw:
            context = pw.chromium.launch_persistent_context(
                profile, executable_path=CHROMIUM, headless=True, args=CHROMIUM_ARGS,
                device_scale_factor=1, viewport={"width": 1400, "height": 1000},
                timeout=step_timeout_s * 1000,
            )
            try:
                page = context.new_page()
                page.set_default_timeout(step_timeout_s * 1000)
                try:
                    page.goto(base_url, wait_until="load")
                    page.wait_for_function("() => window.lightlab && window.lightlab.ready")
                    page.evaluate("() => window.lightlab.ready")
                except Exception as exc:
                    raise BrowserError(f"the lab at {base_url} did not become ready: {_first_line(exc)}") from None
                yield LabPage(page, step_timeout_s)
            finally:
                context.close()
    finally:
        shutil.rmtree(profile, ignore_errors=True)
