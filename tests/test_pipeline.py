"""One entry point for every renderer (`renderers.render`, a `Frame`), one rule of what a renderer
cannot draw (`renderers.refusal`), and one "draw this scene and compare an image with it"
(`renderers.compare_to_scene`), which the CLI, the service and the cross-check use."""

from __future__ import annotations

import numpy as np
import pytest

from lightlab.raster.depth import DEPTH_MAX
from lightlab.renderers import RendererUnavailable, compare_to_scene, refusal, render
from lightlab.scene import parse_scene

SCENE = parse_scene({"format": "lightlab-scene/1", "viewport": {"width": 48, "height": 32}, "lights": [{}],
                     "objects": [{"mesh": {"primitive": "sphere", "slices": 16, "stacks": 8}}]})


def test_every_renderer_returns_a_frame() -> None:
    reference = render(SCENE)
    assert reference.renderer == "reference" and reference.image.shape == (32, 48, 3)
    assert reference.coverage is not None and (reference.coverage >= 0).any()
    assert reference.depth is not None and reference.depth.shape == (32, 48)
    try:
        opengl = render(SCENE, "opengl")
    except RendererUnavailable as exc:
        pytest.skip(f"the opengl renderer is unavailable here: {exc}")
    assert opengl.coverage is None  # the edge rule is judged with the reference's ids
    assert opengl.depth is not None
    assert np.array_equal(np.rint(opengl.depth * DEPTH_MAX), np.rint(reference.depth * DEPTH_MAX))


def test_the_refusal_is_one_rule() -> None:
    per_fragment = SCENE.model_copy(update={"per_fragment_lighting": True})
    assert refusal(SCENE, "opengl") is None and refusal(per_fragment, "reference") is None
    path, reason = refusal(per_fragment, "opengl") or ("", "")
    assert path == "per_fragment_lighting" and "not OpenGL" in reason
    with pytest.raises(RendererUnavailable, match=r"^per_fragment_lighting: is the lab's extension, not OpenGL"):
        render(per_fragment, "opengl")
    assert render(per_fragment).image.shape == (32, 48, 3)  # the reference draws it


def test_compare_to_scene_draws_once_and_judges_edges_with_the_reference() -> None:
    reference = render(SCENE)
    same = compare_to_scene(SCENE, reference.image.copy(), reference=reference)
    assert same.comparison.agree and same.comparison.non_matching == 0 and same.drawn is reference
    changed = reference.image.copy()
    changed[10:14, 20:24] = 255 - changed[10:14, 20:24]  # 16 pixels of the sphere: 1% of the image
    other = compare_to_scene(SCENE, changed)
    assert not other.comparison.agree and other.comparison.non_matching == 16
