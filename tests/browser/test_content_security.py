"""The page works under the service's Content-Security-Policy: nothing it does is refused by the policy.

The policy allows the lab's own scripts, styles and fetches only (images also as data: and blob:);
a feature that needed more (an inline style attribute in HTML, a script from elsewhere, eval) would
break for every student. The test listens for `securitypolicyviolation` events and for the console
lines Chromium writes for a refusal while a student opens a preset, the gallery, the comparison
(a round trip to the service, with data: images), the OpenGL code, the pipeline's views and the
embed's example page.
"""

from __future__ import annotations

import httpx

from .conftest import LabPage, pick_preset
from .test_pipeline_views import show

WATCH = """() => {
  window.__cspViolations = [];
  document.addEventListener('securitypolicyviolation', (e) => {
    const where = `${e.sourceFile}:${e.lineNumber}`;
    window.__cspViolations.push(`${e.violatedDirective}: ${e.blockedURI || 'inline'} (${where})`);
  });
}"""


def violations(lab: LabPage) -> list[str]:
    seen = list(lab.page.evaluate("() => window.__cspViolations || []"))
    said = [line for line in lab.console if "Content Security Policy" in line]
    return seen + said


def test_the_page_is_served_with_the_policy(server_url: str) -> None:
    page = httpx.get(server_url + "/", timeout=10)
    policy = page.headers["Content-Security-Policy"]
    assert "script-src 'self';" in policy and "frame-ancestors *" in policy
    assert page.headers["X-Content-Type-Options"] == "nosniff"


def test_nothing_the_lab_does_is_refused_by_the_policy(lab: LabPage) -> None:
    lab.console.clear()
    lab.page.add_init_script(f"({WATCH})()")
    lab.open("/?preset=shininess-specular")
    lab.page.evaluate(f"({WATCH})")  # the init script covers later loads; this one is already running
    pick_preset(lab, "spot-exponent-cutoff")
    lab.page.click("#open-compare")
    lab.page.click("#compare-refresh")
    lab.page.wait_for_function(
        "() => ['done', 'error'].includes(document.getElementById('compare').dataset.state)", timeout=60_000)
    assert lab.page.locator("#compare").get_attribute("data-state") == "done"
    lab.page.keyboard.press("Escape")
    lab.page.locator("#tab-code").click()
    lab.page.wait_for_function("() => document.getElementById('side-code').innerText.includes('glLightfv')",
                               timeout=30_000)
    lab.page.locator("#tab-controls").click()
    for mode in ("ids", "depth", "diffuse"):  # the id view's legend has a colour swatch per object
        show(lab, mode)
    lab.page.locator("#scenes").click()
    lab.page.wait_for_function("() => [...document.querySelectorAll('#scenes-dialog img')].some((i) => "
                               "i.complete && i.naturalWidth > 0)", timeout=60_000)
    lab.page.keyboard.press("Escape")
    assert violations(lab) == []

    lab.page.goto(lab.url + "/embed-example.html")
    lab.page.wait_for_function("() => document.querySelector('#log li') !== null", timeout=60_000)
    assert violations(lab) == []
    lab.open()
