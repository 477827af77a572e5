"""Generate the low-poly "gem" mesh asset (a faceted brilliant-cut diamond).

The gem is a small, closed, convex solid with flat facets, useful for seeing
how the lighting model treats sharp edges with normals that the loader has to
compute itself: the OBJ deliberately carries no ``vn`` lines.  It has a flat
octagonal table, 24 crown facets down to a 16-sided girdle band, and 16
pavilion facets meeting at the culet, for 80 triangles in all, every one
counter-clockwise seen from outside.

Regenerate the committed asset with::

    python scripts/gen_gem.py
"""

from __future__ import annotations

import argparse
from collections.abc import Sequence
from os import PathLike
from pathlib import Path

import numpy as np
import numpy.typing as npt

from lightlab.meshes.assets import SHIPPED_DIR

FloatArray = npt.NDArray[np.float64]
IntArray = npt.NDArray[np.int64]

GEM_PATH: Path = SHIPPED_DIR / "gem.obj"
"""The generated, committed gem mesh."""

COMMAND: str = "python scripts/gen_gem.py"
"""Command line that regenerates :data:`GEM_PATH`."""

# Proportions (girdle radius 1) loosely after a round brilliant cut.
_TABLE_RADIUS = 0.56
_TABLE_HEIGHT = 0.32
_GIRDLE_HALF_HEIGHT = 0.03
_CULET_DEPTH = 0.86


def _ring(count: int, radius: float, height: float, phase: float = 0.0) -> FloatArray:
    """Points evenly spaced on a horizontal circle (y-up).

    Parameters
    ----------
    count : int
        Number of points.
    radius : float
        Circle radius.
    height : float
        The circle's ``y``.
    phase : float, optional
        Angle of the first point, in radians.

    Returns
    -------
    numpy.ndarray
        Shape ``(count, 3)``, dtype ``float64``, counter-clockwise seen from
        ``+y``.
    """
    angle = phase + 2.0 * np.pi * np.arange(count) / count
    return np.stack(
        [radius * np.cos(angle), np.full(count, height), -radius * np.sin(angle)],
        axis=-1,
    )


def gem(sides: int = 8) -> tuple[FloatArray, IntArray]:
    """Build the faceted gem as an indexed, closed triangle mesh.

    Parameters
    ----------
    sides : int, optional
        Table polygon sides; the girdle has ``2 * sides`` vertices.  The
        triangle count is ``10 * sides`` (80 for the default).

    Returns
    -------
    positions : numpy.ndarray
        Shape ``(4 * sides + 2, 3)``, dtype ``float64``; y-up, centred on its
        bounding box and scaled so the largest extent is 2.
    indices : numpy.ndarray
        Zero-based triangles, shape ``(10 * sides, 3)``, dtype ``int64``,
        counter-clockwise seen from outside (outward normals).
    """
    if sides < 3:
        raise ValueError(f"sides must be >= 3, got {sides}")
    n, g = sides, 2 * sides
    table_center = np.array([[0.0, _TABLE_HEIGHT, 0.0]])
    table = _ring(n, _TABLE_RADIUS, _TABLE_HEIGHT)
    girdle_top = _ring(g, 1.0, _GIRDLE_HALF_HEIGHT)
    girdle_bottom = _ring(g, 1.0, -_GIRDLE_HALF_HEIGHT)
    culet = np.array([[0.0, -_CULET_DEPTH, 0.0]])
    positions = np.concatenate([table_center, table, girdle_top, girdle_bottom, culet])

    c0, t0, gt0, gb0, cu = 0, 1, 1 + n, 1 + n + g, 1 + n + 2 * g
    k = np.arange(n)
    m = np.arange(g)
    tk, tk1 = t0 + k, t0 + (k + 1) % n
    g2k, g2k1, g2k2 = gt0 + 2 * k, gt0 + 2 * k + 1, gt0 + (2 * k + 2) % g
    top, bottom = gt0 + m, gb0 + m
    top1, bottom1 = gt0 + (m + 1) % g, gb0 + (m + 1) % g
    faces = np.concatenate(
        [
            np.stack([np.full(n, c0), tk, tk1], axis=-1),  # table
            np.stack([tk, g2k, g2k1], axis=-1),  # crown: facets under table corners
            np.stack([tk, g2k1, tk1], axis=-1),  # crown: star facets
            np.stack([tk1, g2k1, g2k2], axis=-1),  # crown: facets under table corners
            np.stack([top, bottom, bottom1], axis=-1),  # girdle band
            np.stack([top, bottom1, top1], axis=-1),  # girdle band
            np.stack([bottom, np.full(g, cu), bottom1], axis=-1),  # pavilion
        ]
    ).astype(np.int64)

    lo, hi = positions.min(axis=0), positions.max(axis=0)
    positions = (positions - 0.5 * (lo + hi)) * (2.0 / float((hi - lo).max()))

    # The gem is convex, so "outward" means away from an interior point: make
    # every face's geometric normal agree with that (a no-op when the faces
    # above are wound correctly, which the tests also check independently).
    corners = positions[faces]
    normal = np.cross(corners[:, 1] - corners[:, 0], corners[:, 2] - corners[:, 0])
    inside = positions.mean(axis=0)
    inward = np.einsum("ij,ij->i", normal, corners.mean(axis=1) - inside) < 0.0
    faces[inward] = faces[inward][:, ::-1]
    return positions, faces


def write_obj(
    path: str | PathLike[str],
    positions: FloatArray,
    indices: IntArray,
    header: Sequence[str] = (),
) -> None:
    """Write a triangle mesh without normals as Wavefront OBJ.

    Parameters
    ----------
    path : str or os.PathLike
        Output file.
    positions : numpy.ndarray
        Shape ``(n, 3)``, dtype ``float64``; written with 9 significant digits.
    indices : numpy.ndarray
        Zero-based triangles, shape ``(m, 3)``, integer dtype; written 1-based
        as ``f a b c``.
    header : sequence of str, optional
        Comment lines (without ``#``) written at the top.
    """
    faces = np.asarray(indices, dtype=np.int64) + 1
    lines = [f"# {line}".rstrip() for line in header]
    # "+ 0.0" turns -0.0 into 0.0 so the file never says "-0".
    lines += [f"v {x:.9g} {y:.9g} {z:.9g}" for x, y, z in (positions + 0.0).tolist()]
    lines += [f"f {a} {b} {c}" for a, b, c in faces.tolist()]
    Path(path).write_text("\n".join(lines) + "\n", encoding="utf-8")


def main(argv: Sequence[str] | None = None) -> None:
    """Regenerate ``lightlab/assets/gem.obj``.

    Parameters
    ----------
    argv : sequence of str, optional
        Command-line arguments (defaults to ``sys.argv[1:]``).
    """
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--output", type=Path, default=GEM_PATH)
    args = parser.parse_args(argv)
    positions, indices = gem()
    write_obj(
        args.output,
        positions,
        indices,
        header=(
            "Low-poly brilliant-cut gem -- GENERATED FILE, do not edit.",
            f"Generated by `{COMMAND}` (original geometry, CC0 / public domain).",
            "y-up, centred, largest extent 2; closed, outward CCW triangles;",
            "no vertex normals on purpose (the loader computes them).",
            f"{len(positions)} vertices, {len(indices)} triangles.",
        ),
    )
    print(f"wrote {args.output} ({len(indices)} triangles)")


if __name__ == "__main__":
    main()
