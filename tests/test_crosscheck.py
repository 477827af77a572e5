"""The cross-check: every lesson preset and every conformance scene, drawn in headless Chromium
by the WebGL port, must agree with the reference renderer (and Mesa with it); a deliberate
mismatch must fail with its heatmap in the report."""

from __future__ import annotations

import copy
import json
import os
from collections.abc import Callable
from pathlib import Path

import pytest

from lightlab.cli import main
from lightlab.crosscheck import CrossScene, crosscheck

REPO = Path(__file__).resolve().parents[1]
CORPUS = sorted((REPO / "tests" / "conformance" / "scenes").glob("*.json"))
ARTIFACTS = Path(os.environ.get("LIGHTLAB_ARTIFACTS", REPO / "artifacts"))


@pytest.fixture(scope="module", autouse=True)
def built_frontend() -> None:
    """The lab serves frontend/dist; `scripts/test.sh` builds it before pytest runs."""
    if not (REPO / "frontend" / "dist" / "index.html").exists():
        if os.environ.get("CI"):
            pytest.fail("frontend/dist is missing: scripts/test.sh builds it with `npm run build`")
        pytest.skip("frontend/dist is missing: run `npm run build`")


def _corpus() -> list[CrossScene]:
    return [CrossScene(name=p.stem, scene=json.loads(p.read_text(encoding="utf-8"))) for p in CORPUS]


def test_presets_and_corpus_agree(record_property: Callable[[str, object], None]) -> None:
    out = ARTIFACTS / "crosscheck"
    results = crosscheck(_corpus(), out, base_url=None, include_presets=True)
    record_property("crosscheck_report", str(out / "index.html"))
    presets = [r for r in results if r.source == "preset"]
    assert len(presets) >= 8, "the lab should list its lesson presets"
    assert len(results) == len(CORPUS) + len(presets)
    failed = [f"{r.name}: {r.error or '; '.join(c.summary() for c in r.comparisons.values())}"
              for r in results if not r.agree]
    assert not failed, f"{len(failed)} scenes disagree (report: {out / 'index.html'}):\n" + "\n".join(failed)
    assert all("browser" in r.comparisons for r in results)
    html = (out / "index.html").read_text(encoding="utf-8")
    assert all(r.name in html for r in results)
    assert f"all {len(results)} scenes agree" in html


def test_a_deliberate_mismatch_fails_with_its_heatmap(tmp_path: Path) -> None:
    scene = json.loads(CORPUS[0].read_text(encoding="utf-8"))
    tampered = copy.deepcopy(scene)
    tampered.setdefault("lights", [{}])[0]["diffuse"] = [0.2, 1.0, 0.2, 1.0]  # the browser gets a green light
    results = crosscheck([CrossScene("injected-mismatch", scene, browser_scene=tampered)], tmp_path,
                         with_opengl=False)
    (result,) = results
    assert not result.agree
    browser = result.comparisons["browser"]
    assert browser.non_matching_inside > 0 and browser.matching_fraction < 0.999
    heatmap = tmp_path / result.images["heatmap browser"]
    assert heatmap.stat().st_size > 0
    html = (tmp_path / "index.html").read_text(encoding="utf-8")
    assert "1 of 1 scenes disagree" in html and result.images["heatmap browser"] in html


def test_cli_exits_1_when_a_scene_disagrees(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    good = CORPUS[0]
    bad = tmp_path / "not-a-scene.json"
    bad.write_text('{"format": "lightlab-scene/1", "viewport": {"width": 0}}', encoding="utf-8")
    code = main(["crosscheck", str(good), str(bad), "--out", str(tmp_path / "report"), "--url",
                 "http://127.0.0.1:9", "--no-opengl"])
    out = capsys.readouterr().out
    assert code == 1
    assert f"ok   {good.stem}" in out
    assert "FAIL not-a-scene: invalid scene: viewport.width: must be in [1, 2048] (got 0)" in out
    assert "1 of 2 scenes agree" in out
    assert (tmp_path / "report" / "index.html").exists()


def test_an_instructor_preset_with_an_uploaded_mesh_agrees(tmp_path: Path) -> None:
    """The reference draws the very arrays the lab served the browser, uploads included."""
    import httpx
    import trimesh

    from lightlab.crosscheck.server import running_lab

    token = os.environ.get("LIGHTLAB_INSTRUCTOR_TOKEN", "crosscheck-token-0123456789")
    with running_lab(None) as url:
        ply = trimesh.creation.icosphere(subdivisions=2).export(file_type="ply")
        upload = httpx.post(f"{url}/api/meshes", files={"file": ("ball.ply", ply)}, timeout=60)
        assert upload.status_code in (200, 201), upload.text
        scene = {"format": "lightlab-scene/1", "viewport": {"width": 96, "height": 96},
                 "lights": [{"position": [1, 2, 3, 0]}],
                 "objects": [{"mesh": {"asset": upload.json()["id"]}, "material": {"diffuse": [0.9, 0.5, 0.2, 1]}}]}
        created = httpx.post(f"{url}/api/presets", headers={"Authorization": f"Bearer {token}"}, timeout=60,
                             json={"slug": "uploaded-ball", "title": "An uploaded ball", "scene": scene})
        assert created.status_code == 201, created.text
        results = crosscheck([], tmp_path, base_url=url, include_presets=True)
    ball = next(r for r in results if r.name == "preset uploaded-ball")
    assert ball.agree, ball.error or [c.summary() for c in ball.comparisons.values()]
    assert set(ball.comparisons) == {"browser", "opengl"}
