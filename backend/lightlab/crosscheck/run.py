"""The cross-check itself: each scene in the browser, by `reference` and by `opengl`, compared."""

from __future__ import annotations

import json
import re
import urllib.error
import urllib.parse
import urllib.request
from collections.abc import Callable
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from ..compare import Comparison, heatmap, png_bytes
from ..meshes import AssetError, AssetLibrary, Mesh
from ..renderers import RendererUnavailable, compare_to_scene, render, render_image
from ..scene import SceneError, parse_scene
from .browser import BrowserError, lab_page, require_browser
from .report import write_report
from .server import running_lab


@dataclass(frozen=True)
class CrossScene:
    """One scene to check. `browser_scene`, when given, is what the browser is shown instead
    (tests use it to inject a deliberate mismatch)."""

    name: str
    scene: dict[str, Any]
    source: str = "file"
    browser_scene: dict[str, Any] | None = None


@dataclass
class CrossResult:
    """What one scene gave: comparisons against the reference, keyed by the other renderer
    (`browser`, `opengl`), the image files, and an error where a step failed."""

    name: str
    source: str
    comparisons: dict[str, Comparison] = field(default_factory=dict)
    images: dict[str, str] = field(default_factory=dict)  # label -> file name in the report folder
    error: str | None = None
    notes: list[str] = field(default_factory=list)

    @property
    def agree(self) -> bool:
        return self.error is None and "browser" in self.comparisons and all(
            c.agree for c in self.comparisons.values())

    def badness(self) -> tuple[int, float, int]:
        """Sort key, worst first: failures, then the lowest matching fraction, then most inside."""
        if self.error is not None:
            return (0, 0.0, 0)
        worst = min(self.comparisons.values(), key=lambda c: c.matching_fraction)
        inside = max(c.non_matching_inside for c in self.comparisons.values())
        return (1 if not self.agree else 2, worst.matching_fraction, -inside)


class LabAssets(AssetLibrary):
    """The shipped assets, and the lab's uploaded meshes fetched from its mesh endpoint, so the
    reference draws exactly the arrays the browser was served."""

    def __init__(self, base_url: str) -> None:
        super().__init__()
        self.base_url = base_url

    def _load(self, name: str) -> Mesh:
        try:
            return super()._load(name)
        except AssetError:
            pass
        try:
            with urllib.request.urlopen(f"{self.base_url}/api/meshes/{urllib.parse.quote(name)}",
                                        timeout=60) as response:
                data = json.load(response)
        except (urllib.error.URLError, OSError, ValueError) as exc:
            raise AssetError(f"unknown asset {name!r}: the lab does not serve it ({exc})") from None
        colors = None if data.get("colors") is None else np.asarray(data["colors"], dtype=np.float64)
        return Mesh(positions=np.asarray(data["positions"], dtype=np.float64).reshape(-1, 3),
                    normals=np.asarray(data["normals"], dtype=np.float64).reshape(-1, 3),
                    indices=np.asarray(data["indices"], dtype=np.int64).reshape(-1, 3), colors=colors)


def _slug(name: str) -> str:
    return re.sub(r"[^a-zA-Z0-9_.-]+", "-", name).strip("-") or "scene"


def preset_scenes(base_url: str) -> list[CrossScene]:
    """Every preset the lab lists, lesson and instructor alike."""
    with urllib.request.urlopen(f"{base_url}/api/presets", timeout=30) as response:
        listing = json.load(response)
    scenes = []
    for item in listing["data"]:  # PresetsPublic: {"data": [PresetSummary, ...], "count": n}
        slug = item["slug"]
        with urllib.request.urlopen(f"{base_url}/api/presets/{slug}", timeout=30) as response:
            preset = json.load(response)
        scenes.append(CrossScene(name=f"preset {slug}", scene=preset["scene"], source="preset"))
    return scenes


def check_one(item: CrossScene, draw: Callable[[dict[str, Any]], Any], out: Path, with_opengl: bool,
              assets: AssetLibrary) -> CrossResult:
    result = CrossResult(item.name, item.source)
    stem = _slug(item.name)
    try:
        scene = parse_scene(item.scene)
        reference = render(scene, "reference", assets)
    except SceneError as exc:
        result.error = f"invalid scene: {exc}"
        return result
    _save(out, result, "reference", f"{stem}.reference.png", png_bytes(reference.image))
    try:
        browser = draw(item.browser_scene if item.browser_scene is not None else item.scene)
    except BrowserError as exc:
        result.error = str(exc)
        return result
    _save(out, result, "browser", f"{stem}.browser.png", png_bytes(browser))
    others = {"browser": browser}
    if with_opengl:
        try:
            others["opengl"] = render_image(scene, "opengl", assets)
            _save(out, result, "opengl", f"{stem}.opengl.png", png_bytes(others["opengl"]))
        except RendererUnavailable as exc:  # per_fragment_lighting (renderers.refusal), or no Mesa here
            result.notes.append(f"opengl skipped: {exc}")
    for label, image in others.items():
        try:
            compared = compare_to_scene(scene, image, "reference", assets, reference=reference)
        except ValueError as exc:
            result.error = f"{label}: {exc}"
            return result
        result.comparisons[label] = compared.comparison
        _save(out, result, f"heatmap {label}", f"{stem}.heatmap-{label}.png",
              png_bytes(heatmap(reference.image, compared.maps)))
    return result


def _save(out: Path, result: CrossResult, label: str, name: str, data: bytes) -> None:
    (out / name).write_bytes(data)
    result.images[label] = name


def crosscheck(
    scenes: list[CrossScene],
    out_dir: Path,
    base_url: str | None = None,
    include_presets: bool = False,
    with_opengl: bool = True,
    step_timeout_s: float = 60.0,
    progress: Callable[[CrossResult], None] | None = None,
) -> list[CrossResult]:
    """Check every scene (and every preset of the lab with `include_presets`) and write
    `out_dir/index.html`. Starts a lab when none answers at `base_url`, and stops it after."""
    require_browser()  # before a lab is started for nothing
    out_dir.mkdir(parents=True, exist_ok=True)
    results: list[CrossResult] = []

    def run() -> None:
        with running_lab(base_url) as url:
            todo = [*scenes, *(preset_scenes(url) if include_presets else [])]
            assets = LabAssets(url)
            with lab_page(url, step_timeout_s) as page:
                for item in todo:
                    result = check_one(item, page.draw, out_dir, with_opengl, assets)
                    results.append(result)
                    if progress is not None:
                        progress(result)

    # Playwright's sync API refuses a thread that already runs an event loop or another Playwright
    # session (a test's browser fixture, a notebook, the service): the browser gets a thread of its own.
    with ThreadPoolExecutor(max_workers=1, thread_name_prefix="lightlab-crosscheck") as pool:
        pool.submit(run).result()
    results.sort(key=CrossResult.badness)
    write_report(results, out_dir / "index.html")
    return results
