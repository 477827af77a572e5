"""What a renderer returns: the image, and for the reference also its depth and id buffers."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from ..scene.model import Scene


def to_8bit(color: NDArray[np.float64]) -> NDArray[np.uint8]:
    """value = round(clamp(c, 0, 1) * 255), ties to even as llvmpipe's conversion does."""
    return np.rint(np.clip(color, 0.0, 1.0) * 255.0).astype(np.uint8)


@dataclass
class RenderResult:
    """One frame.

    image       : (H, W, 3) uint8, row 0 at the top
    depth       : (H, W) float64 window depth of the visible fragment, 1 where none
    object_id   : (H, W) int32 index into `scene.objects` of the visible fragment, -1 where none
    triangle_id : (H, W) int32 index of the visible triangle within its object's mesh, -1 where none
    """

    image: NDArray[np.uint8]
    depth: NDArray[np.float64]
    object_id: NDArray[np.int32]
    triangle_id: NDArray[np.int32]

    @classmethod
    def cleared(cls, scene: Scene) -> RenderResult:
        """The frame after glClear: the clear color, depth 1, no triangle."""
        h, w = scene.viewport.height, scene.viewport.width
        image = np.empty((h, w, 3), dtype=np.uint8)
        for channel, value in enumerate(to_8bit(np.asarray(scene.clear_color[:3], dtype=np.float64))):
            image[..., channel] = value  # a channel at a time: numpy broadcasts a (3,) row slowly
        return cls(
            image=image,
            depth=np.ones((h, w)),
            object_id=np.full((h, w), -1, dtype=np.int32),
            triangle_id=np.full((h, w), -1, dtype=np.int32),
        )

    def coverage_id(self) -> NDArray[np.int64]:
        """(H, W) int64: one number per (object, triangle), -1 where no triangle covers the pixel."""
        ids = self.object_id.astype(np.int64) * (1 << 32) + self.triangle_id.astype(np.int64)
        return np.where(self.object_id < 0, -1, ids)


@dataclass(frozen=True)
class Frame:
    """What every renderer returns through `renderers.render`: the image, and the depth and which
    triangle covers each pixel where the renderer knows them.

    renderer : the renderer's name
    image    : (H, W, 3) uint8, row 0 at the top
    depth    : (H, W) float64 the stored depth of each pixel (24 bits, as a fraction; 1 where nothing
               is drawn), from the reference and from Mesa; None from pyrender
    coverage : (H, W) int64 one number per (object, triangle), -1 where none (`RenderResult.coverage_id`),
               from the reference only (the comparison's edge rule is judged with the reference's)
    """

    renderer: str
    image: NDArray[np.uint8]
    depth: NDArray[np.float64] | None
    coverage: NDArray[np.int64] | None
