"""Cross-check by browser automation: the browser's WebGL port against the reference renderer.

For each scene: open it in the running lab in headless Chromium through the automation
interface, take the drawing buffer with `snapshot()`, render the same scene with `reference`
(and `opengl` where the scene allows), compare by the lab's rule (docs/rasterization.md), and write an HTML report.
"""

from .run import CrossResult, CrossScene, crosscheck

__all__ = ["CrossResult", "CrossScene", "crosscheck"]
