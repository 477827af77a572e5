"""The mesh every renderer draws: vertices and `GL_TRIANGLES` in list order."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray


@dataclass(frozen=True)
class Mesh:
    """Triangle mesh in object coordinates.

    positions : (n, 3) float64
    normals   : (n, 3) float64, not necessarily unit length (GL_NORMALIZE is the scene's choice)
    indices   : (m, 3) int64, each row one triangle, counter-clockwise = front with `front_face: "ccw"`
    colors    : (n, 4) float64 or None; None means every vertex takes the object's `color`
    """

    positions: NDArray[np.float64]
    normals: NDArray[np.float64]
    indices: NDArray[np.int64]
    colors: NDArray[np.float64] | None = None

    def __post_init__(self) -> None:
        n = len(self.positions)
        assert self.positions.shape == (n, 3) and self.normals.shape == (n, 3)
        assert self.indices.ndim == 2 and self.indices.shape[1] == 3
        assert self.colors is None or self.colors.shape == (n, 4)

    @property
    def vertex_count(self) -> int:
        return len(self.positions)

    @property
    def triangle_count(self) -> int:
        return len(self.indices)

    @property
    def nbytes(self) -> int:
        """The bytes its arrays hold (what a cache of meshes counts)."""
        extra = 0 if self.colors is None else self.colors.nbytes
        return self.positions.nbytes + self.normals.nbytes + self.indices.nbytes + extra
