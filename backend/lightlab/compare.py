"""The lab's comparison of two images of one scene (docs/rasterization.md), with its figures and a diff heatmap.

A pixel p of A *matches* B when some pixel q in the 3x3 neighborhood of p in B differs from A(p)
by at most 3/255 in every channel. Two renders **agree** when at least 99.9% of the pixels of
each match the other, and no non-matching pixel lies inside a triangle: its whole 3x3
neighborhood (clipped to the image) is covered by one and the same triangle in the reference
renderer's triangle-id buffer. (A neighborhood touching another triangle or no triangle is an
edge, where rasterizers may legitimately differ.) The tests, the CLI and the service all use this
module.
"""

from __future__ import annotations

import io
import math
from dataclasses import asdict, dataclass
from typing import Any, TypeVar

import numpy as np
from numpy.typing import NDArray
from PIL import Image

TOLERANCE = 3  # in 1/255 steps
MIN_MATCHING = 0.999
_Int = TypeVar("_Int", np.int16, np.int64)
_SHIFTS = [(dy, dx) for dy in (-1, 0, 1) for dx in (-1, 0, 1)]


def _shifted(a: NDArray[_Int], dy: int, dx: int, fill: int) -> NDArray[_Int]:
    """`a` (H, W, ...) moved so out[y, x] = a[y + dy, x + dx]; outside the image is `fill`."""
    h, w = a.shape[:2]
    out = np.full_like(a, fill)
    ys, yd = slice(max(dy, 0), h + min(dy, 0)), slice(max(-dy, 0), h + min(-dy, 0))
    xs, xd = slice(max(dx, 0), w + min(dx, 0)), slice(max(-dx, 0), w + min(-dx, 0))
    out[yd, xd] = a[ys, xs]
    return out


def matches(a: NDArray[np.uint8], b: NDArray[np.uint8], tolerance: int = TOLERANCE) -> NDArray[np.bool_]:
    """(H, W) bool: where a pixel of `a` has a pixel within `tolerance` in its 3x3 neighborhood in `b`.

    `b` is padded once (a pixel outside the image never matches) and each neighbour is a view of it;
    the channels are compared one by one, since a reduction over a last axis of 3 is slow in numpy.
    """
    h, w = a.shape[:2]
    a16 = a.astype(np.int16)
    padded = np.full((h + 2, w + 2, a.shape[2]), -1000, dtype=np.int16)
    padded[1:-1, 1:-1] = b
    found = np.zeros((h, w), dtype=bool)
    for dy, dx in _SHIFTS:
        q = padded[1 + dy:1 + dy + h, 1 + dx:1 + dx + w]
        here = np.abs(a16[..., 0] - q[..., 0]) <= tolerance
        for c in range(1, a.shape[2]):
            here &= np.abs(a16[..., c] - q[..., c]) <= tolerance
        found |= here
    return found


def interior(coverage_id: NDArray[np.int64]) -> NDArray[np.bool_]:
    """(H, W) bool: pixels whose whole 3x3 neighborhood is covered by the same one triangle."""
    same = coverage_id >= 0
    for dy, dx in _SHIFTS:
        q = _shifted(coverage_id, dy, dx, fill=-2)
        same &= (q == coverage_id) | (q == -2)  # -2: outside the image, which does not count
    return same


@dataclass(frozen=True)
class Comparison:
    """The figures of one comparison; `agree` is the verdict."""

    agree: bool
    width: int
    height: int
    matching_fraction: float  # the smaller of the two directions
    matching_fraction_a: float  # pixels of A that match B
    matching_fraction_b: float  # pixels of B that match A
    non_matching: int  # pixels that fail to match in either direction
    non_matching_inside: int  # ... of which inside a triangle (must be 0)
    max_channel_difference: int  # at pixels the reference covers (every pixel without ids), in 1/255 steps
    mean_absolute_error: float  # over all pixels and channels (in 1/255 steps)
    psnr: float  # dB; inf for identical images
    differing_pixels: int  # pixels not bit-identical

    def to_dict(self) -> dict[str, Any]:
        d = asdict(self)
        d["psnr"] = None if math.isinf(self.psnr) else self.psnr
        return d

    def summary(self) -> str:
        verdict = "agree" if self.agree else "DISAGREE"
        psnr = "inf" if math.isinf(self.psnr) else f"{self.psnr:.1f}"
        return (f"{verdict}: matching {100 * self.matching_fraction:.3f}% ({self.non_matching} non-matching, "
                f"{self.non_matching_inside} inside triangles), max diff {self.max_channel_difference}/255, "
                f"MAE {self.mean_absolute_error:.3f}, PSNR {psnr} dB, {self.differing_pixels} pixels differ")


@dataclass(frozen=True)
class ComparisonMaps:
    """Per-pixel results behind the figures, each (H, W).

    difference   : int16 largest channel difference
    non_matching : bool, fails to match in either direction
    inside       : bool, inside one triangle of the reference
    """

    difference: NDArray[np.int16]
    non_matching: NDArray[np.bool_]
    inside: NDArray[np.bool_]


class ImageSizeMismatchError(ValueError):
    """The two images do not have the same width and height."""


def compare_maps(
    reference: NDArray[np.uint8],
    other: NDArray[np.uint8],
    coverage_id: NDArray[np.int64] | None = None,
    *,
    tolerance: int = TOLERANCE,
    min_matching: float = MIN_MATCHING,
) -> tuple[Comparison, ComparisonMaps]:
    """Compare `other` with `reference` (both (H, W, 3) uint8, row 0 at the top).

    coverage_id : (H, W) int64 the reference renderer's triangle-id buffer (-1 = no triangle).
                  Without it every pixel counts as inside a triangle, the strictest reading.
    tolerance, min_matching : the rule's 3/255 and 99.9% unless an exercise loosens them (the
                  interior rule, no non-matching pixel inside a triangle, holds whatever they are).
    """
    if reference.shape != other.shape:
        raise ImageSizeMismatchError(f"the images differ in size: {reference.shape[1]}x{reference.shape[0]} "
                                f"and {other.shape[1]}x{other.shape[0]}")
    h, w = reference.shape[:2]
    match_a, match_b = matches(reference, other, tolerance), matches(other, reference, tolerance)
    non_matching = ~(match_a & match_b)
    if coverage_id is None:
        inside = np.ones((h, w), dtype=bool)
        covered = np.ones((h, w), dtype=bool)
    else:
        inside = interior(coverage_id)
        covered = coverage_id >= 0
    diff = np.abs(reference.astype(np.int16) - other.astype(np.int16)).max(axis=2)
    err = reference.astype(np.float64) - other.astype(np.float64)
    mse = float(np.mean(err * err))
    result = Comparison(
        agree=bool(min(match_a.mean(), match_b.mean()) >= min_matching and not (non_matching & inside).any()),
        width=w,
        height=h,
        matching_fraction=float(min(match_a.mean(), match_b.mean())),
        matching_fraction_a=float(match_a.mean()),
        matching_fraction_b=float(match_b.mean()),
        non_matching=int(non_matching.sum()),
        non_matching_inside=int((non_matching & inside).sum()),
        max_channel_difference=int(diff[covered].max()) if covered.any() else 0,
        mean_absolute_error=float(np.mean(np.abs(err))),
        psnr=math.inf if mse == 0 else 10.0 * math.log10(255.0 ** 2 / mse),
        differing_pixels=int((diff > 0).sum()),
    )
    return result, ComparisonMaps(diff, non_matching, inside)


def compare_images(
    reference: NDArray[np.uint8], other: NDArray[np.uint8], coverage_id: NDArray[np.int64] | None = None
) -> Comparison:
    return compare_maps(reference, other, coverage_id)[0]


def heatmap(reference: NDArray[np.uint8], maps: ComparisonMaps, tolerance: int = TOLERANCE) -> NDArray[np.uint8]:
    """(H, W, 3) uint8 picture of the differences over a dimmed copy of the reference.

    Matching pixels that differ at all shade from dark blue to cyan with the difference (cyan at
    `tolerance`, the comparison's); pixels that do not match are yellow on an edge and red inside a
    triangle.
    """
    gray = reference.astype(np.float64).mean(axis=2, keepdims=True) * 0.25
    out = np.repeat(gray, 3, axis=2)
    d = np.clip(maps.difference.astype(np.float64) / tolerance, 0.0, 1.0)
    differing = maps.difference > 0
    out[differing] = np.stack([np.zeros_like(d), 80 + 175 * d, 120 + 135 * d], axis=-1)[differing]
    out[maps.non_matching & ~maps.inside] = (255, 220, 0)
    out[maps.non_matching & maps.inside] = (255, 0, 40)
    return out.astype(np.uint8)


def png_bytes(image: NDArray[np.uint8]) -> bytes:
    buf = io.BytesIO()
    Image.fromarray(image).save(buf, format="PNG")
    return buf.getvalue()


def read_png(data: bytes) -> NDArray[np.uint8]:
    """An 8-bit RGB image (H, W, 3) from PNG bytes; alpha is dropped (the framebuffer is opaque)."""
    with Image.open(io.BytesIO(data)) as im:
        return np.asarray(im.convert("RGB"), dtype=np.uint8)
