"""The four primitives, generated exactly as docs/primitives.md says so every renderer draws the same vertices.

Each generator is vectorized over the (i, j) grid; the vertex index formulas and the triangle
emission order are those of docs/primitives.md, line for line.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from .mesh import Mesh


def _grid_quads(rows: int, cols: int) -> tuple[NDArray[np.int64], ...]:
    """a, b, c, d of every grid cell, each `(rows, cols) int64`, for v(i, j) = i*(cols+1) + j."""
    i, j = np.meshgrid(np.arange(rows), np.arange(cols), indexing="ij")
    stride = cols + 1
    a = i * stride + j
    b = (i + 1) * stride + j
    c = (i + 1) * stride + j + 1
    d = i * stride + j + 1
    return a, b, c, d


def sphere(radius: float = 1.0, slices: int = 32, stacks: int = 16) -> Mesh:
    """Poles on the y axis; the pole rows emit one triangle per cell, the others two."""
    i, j = np.meshgrid(np.arange(stacks + 1), np.arange(slices + 1), indexing="ij")
    phi = np.pi * i / stacks
    theta = 2 * np.pi * j / slices
    normal = np.stack([np.sin(phi) * np.sin(theta), np.cos(phi), np.sin(phi) * np.cos(theta)], axis=-1)
    normals = normal.reshape(-1, 3)
    a, b, c, d = _grid_quads(stacks, slices)
    first = np.stack([a, b, d], axis=-1)  # (stacks, slices, 3): (a,b,d) unless i = 0
    second = np.stack([d, b, c], axis=-1)  # (d,b,c) unless i = stacks-1
    row = np.arange(stacks)[:, None, None]
    emit_first = np.broadcast_to(row != 0, (*first.shape[:2], 1))
    emit_second = np.broadcast_to(row != stacks - 1, (*second.shape[:2], 1))
    # Per cell, in the documented order: first then second; drop what a pole cell does not emit.
    both = np.stack([first, second], axis=2)  # (stacks, slices, 2, 3)
    keep = np.concatenate([emit_first, emit_second], axis=-1)  # (stacks, slices, 2)
    indices = both[keep].astype(np.int64)
    return Mesh(positions=radius * normals, normals=normals.copy(), indices=indices)


_CUBE_FACES = np.array(
    [
        # +x
        [(1, -1, 1), (1, -1, -1), (1, 1, -1), (1, 1, 1)],
        # -x
        [(-1, -1, -1), (-1, -1, 1), (-1, 1, 1), (-1, 1, -1)],
        # +y
        [(-1, 1, 1), (1, 1, 1), (1, 1, -1), (-1, 1, -1)],
        # -y
        [(-1, -1, -1), (1, -1, -1), (1, -1, 1), (-1, -1, 1)],
        # +z
        [(-1, -1, 1), (1, -1, 1), (1, 1, 1), (-1, 1, 1)],
        # -z
        [(1, -1, -1), (-1, -1, -1), (-1, 1, -1), (1, 1, -1)],
    ],
    dtype=np.float64,
)  # (6 faces, 4 corners, 3) in units of h = size/2
_CUBE_NORMALS = np.array(
    [(1, 0, 0), (-1, 0, 0), (0, 1, 0), (0, -1, 0), (0, 0, 1), (0, 0, -1)], dtype=np.float64
)


def cube(size: float = 1.0) -> Mesh:
    """24 vertices, 4 per face in the order +x, -x, +y, -y, +z, -z."""
    h = size / 2
    positions = (h * _CUBE_FACES).reshape(24, 3)
    normals = np.repeat(_CUBE_NORMALS, 4, axis=0)
    f = 4 * np.arange(6)[:, None]
    indices = np.concatenate([np.stack([f, f + 1, f + 2], -1), np.stack([f, f + 2, f + 3], -1)], axis=1)
    return Mesh(positions=positions, normals=normals, indices=indices.reshape(12, 3).astype(np.int64))


def plane(width: float = 2.0, depth: float = 2.0, nx: int = 1, nz: int = 1) -> Mesh:
    """In the xz plane at y = 0, facing +y; rows k along z, columns i along x."""
    k, i = np.meshgrid(np.arange(nz + 1), np.arange(nx + 1), indexing="ij")
    x = -width / 2 + width * i / nx
    z = -depth / 2 + depth * k / nz
    positions = np.stack([x, np.zeros_like(x, dtype=np.float64), z], axis=-1).reshape(-1, 3)
    normals = np.broadcast_to(np.array([0.0, 1.0, 0.0]), positions.shape).copy()
    a, b, c, d = _grid_quads(nz, nx)
    indices = np.stack([np.stack([a, b, c], -1), np.stack([a, c, d], -1)], axis=2).reshape(-1, 3)
    return Mesh(positions=positions, normals=normals, indices=indices.astype(np.int64))


def torus(major_radius: float = 0.7, minor_radius: float = 0.3, sides: int = 16, rings: int = 32) -> Mesh:
    """Around the y axis: rings i along the major circle, sides j around the tube."""
    i, j = np.meshgrid(np.arange(rings + 1), np.arange(sides + 1), indexing="ij")
    u = 2 * np.pi * i / rings
    v = 2 * np.pi * j / sides
    normal = np.stack([np.cos(v) * np.sin(u), np.sin(v), np.cos(v) * np.cos(u)], axis=-1)
    center = np.stack([major_radius * np.sin(u), np.zeros_like(u), major_radius * np.cos(u)], axis=-1)
    positions = (center + minor_radius * normal).reshape(-1, 3)
    a, b, c, d = _grid_quads(rings, sides)
    indices = np.stack([np.stack([a, b, c], -1), np.stack([a, c, d], -1)], axis=2).reshape(-1, 3)
    return Mesh(positions=positions, normals=normal.reshape(-1, 3), indices=indices.astype(np.int64))
