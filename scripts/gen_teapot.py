"""Generate the Utah (Newell) teapot mesh asset from its Bezier patch data.

The teapot is defined by the classic public-domain data set of Martin Newell
(1975): 32 bicubic Bezier patches over 306 control points (290 of them
distinct), stored in ``lightlab/assets/teapot.bpt`` in the common ``.bpt``
text format.  This module reads that file, tessellates every patch on a
regular parameter grid with analytic normals, orients all patches outward,
converts the z-up data to lightlab's y-up convention, normalises it into the
cube ``[-1, 1]^3`` and writes ``lightlab/assets/teapot.obj``.

Regenerate the committed asset with::

    python scripts/gen_teapot.py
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

BPT_PATH: Path = SHIPPED_DIR / "teapot.bpt"
"""The Newell teapot Bezier patch data (public domain)."""

OBJ_PATH: Path = SHIPPED_DIR / "teapot.obj"
"""The generated, committed teapot mesh."""

DEFAULT_SEGMENTS: int = 8
"""Subdivisions per patch side used for the committed asset."""

COMMAND: str = "python scripts/gen_teapot.py"
"""Command line that regenerates :data:`OBJ_PATH`."""

# z-up (x, y, z) -> y-up (x, z, -y).  A proper rotation (det = +1), so it
# keeps triangle winding and transforms normals like positions.
_Z_UP_TO_Y_UP: FloatArray = np.array(
    [[1.0, 0.0, 0.0], [0.0, 0.0, 1.0], [0.0, -1.0, 0.0]], dtype=np.float64
)

# Parameter offset used to re-evaluate normals at collapsed patch edges.
_DEGENERATE_OFFSET: float = 1e-5

# Fixed, irrational-looking ray directions for the inside/outside votes.
_VOTE_DIRECTIONS: FloatArray = np.array(
    [
        [0.5371, 0.7219, 0.4363],
        [-0.6127, 0.3413, 0.7129],
        [0.2311, -0.8527, 0.4683],
        [-0.3347, -0.4171, -0.8451],
        [0.8833, -0.2239, -0.4121],
        [-0.7963, 0.5487, -0.2551],
        [0.1093, 0.9631, -0.2459],
        [-0.0731, -0.1517, 0.9857],
        [0.6691, 0.1303, -0.7317],
        [-0.9103, -0.3911, 0.1357],
        [0.3719, -0.5981, -0.7099],
    ],
    dtype=np.float64,
)


def read_bpt(path: str | PathLike[str]) -> FloatArray:
    """Read bicubic Bezier patches from a ``.bpt`` text file.

    The format is: the number of patches, then for every patch a degree line
    ``"3 3"`` followed by 16 control-point lines ``"x y z"`` (row-major, four
    rows of four points).

    Parameters
    ----------
    path : str or os.PathLike
        File to read.

    Returns
    -------
    numpy.ndarray
        Control points, shape ``(n_patches, 4, 4, 3)``, dtype ``float64``;
        ``patches[p, i, j]`` is the control point of row ``i`` (the ``u``
        direction) and column ``j`` (the ``v`` direction) of patch ``p``.

    Raises
    ------
    ValueError
        If the file is truncated, has trailing data or a patch is not bicubic.
    """
    tokens = Path(path).read_text(encoding="utf-8").split()
    if not tokens:
        raise ValueError(f"{path}: empty .bpt file")
    n_patches = int(tokens[0])
    per_patch = 2 + 16 * 3
    if len(tokens) != 1 + n_patches * per_patch:
        raise ValueError(
            f"{path}: expected {1 + n_patches * per_patch} numbers for "
            f"{n_patches} bicubic patches, found {len(tokens)}"
        )
    body = np.asarray(tokens[1:], dtype=np.float64).reshape(n_patches, per_patch)
    if not np.all(body[:, :2] == 3.0):
        raise ValueError(f"{path}: only bicubic (degree 3 3) patches are supported")
    return np.ascontiguousarray(body[:, 2:].reshape(n_patches, 4, 4, 3))


def _bernstein(t: FloatArray) -> tuple[FloatArray, FloatArray]:
    """Cubic Bernstein basis and its derivative.

    Parameters
    ----------
    t : numpy.ndarray
        Parameters, shape ``(k,)``, dtype ``float64``.

    Returns
    -------
    basis : numpy.ndarray
        ``B_i(t)``, shape ``(k, 4)``, dtype ``float64``.
    derivative : numpy.ndarray
        ``dB_i/dt``, shape ``(k, 4)``, dtype ``float64``.
    """
    s = 1.0 - t
    basis = np.stack([s**3, 3.0 * t * s**2, 3.0 * t**2 * s, t**3], axis=-1)
    derivative = np.stack(
        [-3.0 * s**2, 3.0 * s**2 - 6.0 * t * s, 6.0 * t * s - 3.0 * t**2, 3.0 * t**2],
        axis=-1,
    )
    return basis, derivative


def _normalize(vectors: FloatArray) -> tuple[FloatArray, npt.NDArray[np.bool_]]:
    """Normalise vectors, reporting which ones were (near) zero.

    Parameters
    ----------
    vectors : numpy.ndarray
        Shape ``(..., 3)``, dtype ``float64``.

    Returns
    -------
    unit : numpy.ndarray
        Unit vectors, shape ``(..., 3)``, dtype ``float64``; zero where the
        input was degenerate.
    degenerate : numpy.ndarray
        Shape ``(...)``, dtype ``bool``; true where the length was below
        ``1e-12`` times the largest length in the batch.
    """
    length = np.linalg.norm(vectors, axis=-1)
    scale = float(length.max()) if length.size else 0.0
    degenerate = length <= 1e-12 * max(scale, 1e-300)
    safe = np.where(degenerate, 1.0, length)
    unit = np.where(degenerate[..., None], 0.0, vectors / safe[..., None])
    return unit, degenerate


def _surface_normals(patches: FloatArray, t: FloatArray) -> FloatArray:
    """Unit normals ``dP/du x dP/dv`` on the grid ``t x t`` of every patch.

    Where a patch edge collapses to a point (the lid top and the bottom
    centre of the teapot) the cross product vanishes; there the normal is
    evaluated at parameters nudged slightly into the patch, which converges
    to the limit normal.  Any point that is still degenerate takes the
    average of its grid neighbours, and finally the patch's mean normal, so
    the result never contains NaN.

    Parameters
    ----------
    patches : numpy.ndarray
        Control points, shape ``(n_patches, 4, 4, 3)``, dtype ``float64``.
    t : numpy.ndarray
        Grid parameters, shape ``(k,)``, dtype ``float64``.

    Returns
    -------
    numpy.ndarray
        Shape ``(n_patches, k, k, 3)``, dtype ``float64``, unit length.
    """
    basis, deriv = _bernstein(t)
    d_u = np.einsum("ui,vj,pijc->puvc", deriv, basis, patches)
    d_v = np.einsum("ui,vj,pijc->puvc", basis, deriv, patches)
    normals, bad = _normalize(np.cross(d_u, d_v))
    if not bad.any():
        return normals

    # 1) Re-evaluate at parameters offset towards the patch interior.
    p_idx, u_idx, v_idx = np.nonzero(bad)
    u = t[u_idx] + np.where(t[u_idx] < 0.5, _DEGENERATE_OFFSET, -_DEGENERATE_OFFSET)
    v = t[v_idx] + np.where(t[v_idx] < 0.5, _DEGENERATE_OFFSET, -_DEGENERATE_OFFSET)
    bu, du = _bernstein(u)
    bv, dv = _bernstein(v)
    ctrl = patches[p_idx]
    cross = np.cross(
        np.einsum("ki,kj,kijc->kc", du, bv, ctrl),
        np.einsum("ki,kj,kijc->kc", bu, dv, ctrl),
    )
    length = np.linalg.norm(cross, axis=-1)
    ok = length > 1e-12 * float(np.linalg.norm(np.cross(d_u, d_v), axis=-1).max())
    normals[p_idx[ok], u_idx[ok], v_idx[ok]] = cross[ok] / length[ok, None]
    bad[p_idx[ok], u_idx[ok], v_idx[ok]] = False
    if not bad.any():
        return normals

    # 2) Average of the valid 4-neighbours on the patch grid.
    padded = np.pad(normals * ~bad[..., None], ((0, 0), (1, 1), (1, 1), (0, 0)))
    neighbours = (
        padded[:, :-2, 1:-1]
        + padded[:, 2:, 1:-1]
        + padded[:, 1:-1, :-2]
        + padded[:, 1:-1, 2:]
    )
    averaged, still_bad = _normalize(neighbours)
    fix = bad & ~still_bad
    normals[fix] = averaged[fix]
    bad &= still_bad
    if not bad.any():
        return normals

    # 3) Mean normal of the patch, then a fixed axis as a last resort.
    mean, mean_bad = _normalize(normals.sum(axis=(1, 2)))
    mean[mean_bad] = (0.0, 0.0, 1.0)
    normals[bad] = mean[np.nonzero(bad)[0]]
    return normals


def _grid_triangles(n_patches: int, segments: int) -> IntArray:
    """Triangle indices of ``n_patches`` separate ``(segments+1)^2`` grids.

    Each parameter cell ``(i, j)`` (``i`` along ``u``, ``j`` along ``v``) is
    split into ``(a, b, c)`` and ``(a, c, d)`` with ``a=(i, j)``,
    ``b=(i+1, j)``, ``c=(i+1, j+1)``, ``d=(i, j+1)``, which is
    counter-clockwise about ``dP/du x dP/dv``.

    Parameters
    ----------
    n_patches : int
        Number of patches.
    segments : int
        Cells per grid side.

    Returns
    -------
    numpy.ndarray
        Shape ``(n_patches * segments**2 * 2, 3)``, dtype ``int64``.
    """
    k = segments + 1
    i, j = np.meshgrid(np.arange(segments), np.arange(segments), indexing="ij")
    a = (i * k + j).ravel()
    b = a + k
    c = b + 1
    d = a + 1
    cell = np.stack([np.stack([a, b, c], -1), np.stack([a, c, d], -1)], axis=1).reshape(
        -1, 3
    )
    offsets = (np.arange(n_patches, dtype=np.int64) * k * k)[:, None, None]
    return (cell[None].astype(np.int64) + offsets).reshape(-1, 3)


def _evaluate(
    patches: FloatArray, segments: int
) -> tuple[FloatArray, FloatArray, IntArray]:
    """Tessellate patches as given (no orientation fix, no transform).

    Parameters
    ----------
    patches : numpy.ndarray
        Shape ``(n_patches, 4, 4, 3)``, dtype ``float64``.
    segments : int
        Cells per patch side.

    Returns
    -------
    positions : numpy.ndarray
        Shape ``(n_patches * (segments+1)**2, 3)``, dtype ``float64``.
    normals : numpy.ndarray
        Same shape and dtype, unit length, along ``dP/du x dP/dv``.
    indices : numpy.ndarray
        Shape ``(n_patches * segments**2 * 2, 3)``, dtype ``int64``.
    """
    t = np.linspace(0.0, 1.0, segments + 1)
    basis, _ = _bernstein(t)
    positions = np.einsum("ui,vj,pijc->puvc", basis, basis, patches).reshape(-1, 3)
    normals = _surface_normals(patches, t).reshape(-1, 3)
    return positions, normals, _grid_triangles(len(patches), segments)


def _crossing_counts(
    origins: FloatArray, directions: FloatArray, triangles: FloatArray
) -> npt.NDArray[np.int64]:
    """Count ray/triangle crossings (Moller-Trumbore, orientation-free).

    Parameters
    ----------
    origins : numpy.ndarray
        Ray origins, shape ``(r, 3)``, dtype ``float64``.
    directions : numpy.ndarray
        Ray directions, shape ``(r, 3)``, dtype ``float64``.
    triangles : numpy.ndarray
        Triangle corners, shape ``(m, 3, 3)``, dtype ``float64``.

    Returns
    -------
    numpy.ndarray
        Number of triangles hit in front of each origin, shape ``(r,)``,
        dtype ``int64``.
    """
    v0 = triangles[:, 0]
    e1 = triangles[:, 1] - v0
    e2 = triangles[:, 2] - v0
    pvec = np.cross(directions[:, None, :], e2[None, :, :])
    det = np.einsum("rmc,mc->rm", pvec, e1)
    valid = np.abs(det) > 1e-14
    inv = np.where(valid, 1.0, 0.0) / np.where(valid, det, 1.0)
    tvec = origins[:, None, :] - v0[None, :, :]
    u = np.einsum("rmc,rmc->rm", tvec, pvec) * inv
    qvec = np.cross(tvec, e1[None, :, :])
    v = np.einsum("rc,rmc->rm", directions, qvec) * inv
    dist = np.einsum("rmc,mc->rm", qvec, e2) * inv
    hit = valid & (u >= 0.0) & (v >= 0.0) & (u + v <= 1.0) & (dist > 0.0)
    counts: npt.NDArray[np.int64] = hit.sum(axis=1, dtype=np.int64)
    return counts


def outward_patch_signs(
    patches: FloatArray, segments: int = 8
) -> npt.NDArray[np.int64]:
    """Decide for each patch whether ``dP/du x dP/dv`` points outward.

    The data set mixes patch orientations, and the teapot is not a closed
    surface (open spout, gap between lid and rim, handle and spout pierce the
    body), so no single centre point tells "outside".  Instead, for a 3 x 3
    set of interior sample points of every patch, a point is stepped a
    little along ``+dP/du x dP/dv`` and rays are shot in several fixed
    directions; an even number of surface crossings means that side is
    outside.  The majority over all samples and rays decides the patch.

    Parameters
    ----------
    patches : numpy.ndarray
        Control points, shape ``(n_patches, 4, 4, 3)``, dtype ``float64``.
    segments : int, optional
        Tessellation used for the ray tests.

    Returns
    -------
    numpy.ndarray
        Shape ``(n_patches,)``, dtype ``int64``: ``+1`` where the patch is
        already outward-facing, ``-1`` where it must be flipped.
    """
    positions, _, indices = _evaluate(patches, segments)
    triangles = positions[indices]
    extent = float(np.ptp(positions, axis=0).max())

    t = np.array([0.25, 0.5, 0.75])
    basis, _ = _bernstein(t)
    samples = np.einsum("ui,vj,pijc->puvc", basis, basis, patches)
    sample_normals = _surface_normals(patches, t)
    start = (samples + 1e-3 * extent * sample_normals).reshape(len(patches), -1, 3)

    directions = _VOTE_DIRECTIONS / np.linalg.norm(
        _VOTE_DIRECTIONS, axis=1, keepdims=True
    )
    n_dir = len(directions)
    signs = np.empty(len(patches), dtype=np.int64)
    for p in range(len(patches)):
        origins = np.repeat(start[p], n_dir, axis=0)
        rays = np.tile(directions, (start.shape[1], 1))
        outside = _crossing_counts(origins, rays, triangles) % 2 == 0
        signs[p] = 1 if 2 * int(outside.sum()) >= outside.size else -1
    return signs


def tessellate(
    patches: FloatArray, segments: int = DEFAULT_SEGMENTS
) -> tuple[FloatArray, FloatArray, IntArray]:
    """Triangulate Bezier patches into an outward-facing, normalised mesh.

    Every patch is evaluated on a ``(segments+1) x (segments+1)`` parameter
    grid with analytic partial derivatives; vertices are kept per patch (no
    merging), so patch seams stay sharp.  Patches whose parametrisation faces
    inward (see :func:`outward_patch_signs`) are flipped, giving
    counter-clockwise triangles seen from outside and outward normals.  The
    z-up input is mapped to y-up via ``(x, y, z) -> (x, z, -y)``, centred on
    its bounding box and scaled so its largest extent is 2 (it fits in
    ``[-1, 1]^3``).  Collapsed patch edges produce one zero-area triangle per
    grid cell along them; they are kept so the counts stay regular.

    Parameters
    ----------
    patches : numpy.ndarray
        Control points, shape ``(n_patches, 4, 4, 3)``, dtype ``float64``
        (as returned by :func:`read_bpt`), z-up.
    segments : int, optional
        Cells per patch side, at least 1.

    Returns
    -------
    positions : numpy.ndarray
        Shape ``(n_patches * (segments+1)**2, 3)``, dtype ``float64``.
    normals : numpy.ndarray
        Unit vertex normals, same shape, dtype ``float64``.
    indices : numpy.ndarray
        Zero-based triangle corners, shape ``(n_patches * segments**2 * 2, 3)``,
        dtype ``int64``.
    """
    if segments < 1:
        raise ValueError(f"segments must be >= 1, got {segments}")
    patches = np.asarray(patches, dtype=np.float64)
    if patches.ndim != 4 or patches.shape[1:] != (4, 4, 3):
        raise ValueError(f"patches must have shape (n, 4, 4, 3), got {patches.shape}")

    signs = outward_patch_signs(patches)
    # Reversing the v direction of a patch flips dP/du x dP/dv and the winding.
    oriented = np.where((signs < 0)[:, None, None, None], patches[:, :, ::-1], patches)
    positions, normals, indices = _evaluate(oriented, segments)

    positions = positions @ _Z_UP_TO_Y_UP.T
    normals = normals @ _Z_UP_TO_Y_UP.T
    lo = positions.min(axis=0)
    hi = positions.max(axis=0)
    positions = (positions - 0.5 * (lo + hi)) * (2.0 / float((hi - lo).max()))
    normals, _ = _normalize(normals)
    return positions, normals, indices


def write_obj(
    path: str | PathLike[str],
    positions: FloatArray,
    normals: FloatArray,
    indices: IntArray,
    header: Sequence[str] = (),
) -> None:
    """Write a triangle mesh with per-vertex normals as Wavefront OBJ.

    Writes ``v`` and ``vn`` lines with 9 significant digits and
    ``f a//a b//b c//c`` faces (1-based, position and normal share indices).

    Parameters
    ----------
    path : str or os.PathLike
        Output file.
    positions : numpy.ndarray
        Shape ``(n, 3)``, dtype ``float64``.
    normals : numpy.ndarray
        Shape ``(n, 3)``, dtype ``float64``.
    indices : numpy.ndarray
        Zero-based triangles, shape ``(m, 3)``, integer dtype.
    header : sequence of str, optional
        Comment lines (without ``#``) written at the top.
    """
    faces = np.asarray(indices, dtype=np.int64) + 1
    lines = [f"# {line}".rstrip() for line in header]
    # "+ 0.0" turns -0.0 into 0.0 so the file never says "-0".
    lines += [f"v {x:.9g} {y:.9g} {z:.9g}" for x, y, z in (positions + 0.0).tolist()]
    lines += [f"vn {x:.9g} {y:.9g} {z:.9g}" for x, y, z in (normals + 0.0).tolist()]
    lines += [f"f {a}//{a} {b}//{b} {c}//{c}" for a, b, c in faces.tolist()]
    Path(path).write_text("\n".join(lines) + "\n", encoding="utf-8")


def generate(
    segments: int = DEFAULT_SEGMENTS,
) -> tuple[FloatArray, FloatArray, IntArray]:
    """Tessellate the bundled teapot data.

    Parameters
    ----------
    segments : int, optional
        Cells per patch side.

    Returns
    -------
    tuple of numpy.ndarray
        ``(positions (n, 3) float64, normals (n, 3) float64,
        indices (m, 3) int64)``, see :func:`tessellate`.
    """
    return tessellate(read_bpt(BPT_PATH), segments)


def main(argv: Sequence[str] | None = None) -> None:
    """Regenerate ``lightlab/assets/teapot.obj`` from ``teapot.bpt``.

    Parameters
    ----------
    argv : sequence of str, optional
        Command-line arguments (defaults to ``sys.argv[1:]``).
    """
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--segments", type=int, default=DEFAULT_SEGMENTS)
    parser.add_argument("--output", type=Path, default=OBJ_PATH)
    args = parser.parse_args(argv)
    positions, normals, indices = generate(args.segments)
    write_obj(
        args.output,
        positions,
        normals,
        indices,
        header=(
            "Utah (Newell) teapot -- GENERATED FILE, do not edit.",
            (
                f"Generated by `{COMMAND}` from teapot.bpt "
                f"(public-domain Newell patch data), segments={args.segments}."
            ),
            "y-up, centred, largest extent 2; outward CCW triangles.",
            f"{len(positions)} vertices, {len(indices)} triangles.",
        ),
    )
    print(f"wrote {args.output} ({len(indices)} triangles)")


if __name__ == "__main__":
    main()
