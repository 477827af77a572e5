"""The matrices as Mesa computes them: float32, in the order of its C code.

`transforms` builds the pipeline's matrices in float64, which is what the lighting needs. Where a
result sits exactly on a threshold (a vertex on a spot cone, a depth one step from another, a
vertex on the edge of a 1/256-pixel cell) the float32 arithmetic of a real implementation decides
it, so the reference computes those decisions from the matrices Mesa itself holds: every GL matrix
is GLfloat[16] (src/mesa/math/m_matrix.c), the GLdouble entry points (glFrustum, glOrtho,
glMultMatrixd, glTranslated, glRotated, glScaled) convert their arguments to GLfloat first, and
each product is computed in C float, left to right, without fused multiply-adds (Debian builds for
the x86-64 baseline). The call sequence is `renderers/opengl.py`'s.

All matrices are `(4, 4) float32`, column-vector convention (`p_eye = M @ p`), as in `transforms`.
Checked bit for bit against Mesa 22.3 (glGetFloatv and the light state read back), see
tests/test_exactness.py.
"""

from __future__ import annotations

import ctypes
import ctypes.util
import math
from collections.abc import Sequence

import numpy as np
from numpy.typing import NDArray

from .scene.model import Light, OrthoCamera, Rotate, Scene, Translate
from .transforms import frustum_bounds, view_matrix

F32 = np.float32
Mat32 = NDArray[np.float32]
Vec32 = NDArray[np.float32]

# glRotate's sine and cosine come from the C library's sinf/cosf (numpy's float32 sin is its own,
# and differs in the last bit); cos for GL_SPOT_CUTOFF likewise.
_libm = ctypes.CDLL(ctypes.util.find_library("m") or "libm.so.6")
for _name in ("sinf", "cosf", "sqrtf"):
    getattr(_libm, _name).restype = ctypes.c_float
    getattr(_libm, _name).argtypes = [ctypes.c_float]


def fma32(a: NDArray[np.float32], b: NDArray[np.float32] | np.float32,
          c: NDArray[np.float32] | np.float32) -> NDArray[np.float32]:
    """a * b + c rounded once to float32, as llvmpipe's fused multiply-add (`llvm.fmuladd` on a CPU with
    FMA). numpy has none: the float64 product of two float32 values is exact, and the float64 sum is
    then rounded to float32, which differs from one rounding only where the sum lies within a float64
    ulp of a float32 halfway point (about 2^-29 of random cases)."""
    r = a.astype(np.float64)
    r *= b
    r += c
    return r.astype(F32)


def _float(x: float) -> float:
    """x rounded to C float, as a Python float (what a GLfloat argument holds)."""
    return float(F32(x))


def matmul32(a: Mat32, b: Mat32) -> Mat32:
    """m_matrix.c matmul4, a x b: P[i, j] = ((a[i,0] b[0,j] + a[i,1] b[1,j]) + a[i,2] b[2,j]) + a[i,3] b[3,j]."""
    p: Mat32 = a[:, 0:1] * b[0:1, :]
    for k in range(1, 4):
        p = p + a[:, k:k + 1] * b[k:k + 1, :]
    return p


def translate32(m: Mat32, x: float, y: float, z: float) -> Mat32:
    """glTranslate: _math_matrix_translate, column 3 = ((c0 x + c1 y) + c2 z) + c3."""
    out = m.copy()
    out[:, 3] = ((m[:, 0] * F32(x) + m[:, 1] * F32(y)) + m[:, 2] * F32(z)) + m[:, 3]
    return out


def scale32(m: Mat32, x: float, y: float, z: float) -> Mat32:
    """glScale: _math_matrix_scale, columns 0..2 scaled."""
    out = m.copy()
    out[:, 0] *= F32(x)
    out[:, 1] *= F32(y)
    out[:, 2] *= F32(z)
    return out


def rotation32(angle: float, x: float, y: float, z: float) -> Mat32 | None:
    """The matrix _math_matrix_rotate builds for glRotate (None where Mesa leaves the matrix alone:
    angle 0, or an axis shorter than 1e-4). Rotations about a coordinate axis are special cases in
    Mesa (exact zeros and ones off the plane of rotation); any other axis is normalized in float."""
    angle32, x32, y32, z32 = F32(angle), F32(x), F32(y), F32(z)
    if angle32 == 0:
        return None
    radians = _float(float(angle32) * math.pi / 180.0)
    s, c = F32(_libm.sinf(radians)), F32(_libm.cosf(radians))
    m = np.eye(4, dtype=F32)
    axes = (x32 != 0, y32 != 0, z32 != 0)
    if axes == (False, False, True):
        m[0, 0] = m[1, 1] = c
        m[0, 1], m[1, 0] = (s, -s) if z32 < 0 else (-s, s)
        return m
    if axes == (False, True, False):
        m[0, 0] = m[2, 2] = c
        m[0, 2], m[2, 0] = (-s, s) if y32 < 0 else (s, -s)
        return m
    if axes == (True, False, False):
        m[1, 1] = m[2, 2] = c
        m[1, 2], m[2, 1] = (s, -s) if x32 < 0 else (-s, s)
        return m
    magnitude = F32(_libm.sqrtf(float((x32 * x32 + y32 * y32) + z32 * z32)))
    if magnitude <= F32(1.0e-4):
        return None
    x32, y32, z32 = x32 / magnitude, y32 / magnitude, z32 / magnitude
    one_c = F32(1) - c
    xx, yy, zz = x32 * x32, y32 * y32, z32 * z32
    xy, yz, zx = x32 * y32, y32 * z32, z32 * x32
    xs, ys, zs = x32 * s, y32 * s, z32 * s
    m[0, 0], m[0, 1], m[0, 2] = one_c * xx + c, one_c * xy - zs, one_c * zx + ys
    m[1, 0], m[1, 1], m[1, 2] = one_c * xy + zs, one_c * yy + c, one_c * yz - xs
    m[2, 0], m[2, 1], m[2, 2] = one_c * zx - ys, one_c * yz + xs, one_c * zz + c
    return m


def rotate32(m: Mat32, angle: float, x: float, y: float, z: float) -> Mat32:
    """glRotate: the rotation post-multiplied (matmul4), or `m` unchanged where Mesa skips it."""
    r = rotation32(angle, x, y, z)
    return m.copy() if r is None else matmul32(m, r)


def frustum32(left: float, right: float, bottom: float, top: float, near: float, far: float) -> Mat32:
    """The matrix _math_matrix_frustum builds from the GLfloat arguments."""
    lo, r, b, t, n, f = (F32(v) for v in (left, right, bottom, top, near, far))
    two = F32(2)
    m = np.zeros((4, 4), dtype=F32)
    m[0, 0] = (two * n) / (r - lo)
    m[1, 1] = (two * n) / (t - b)
    m[0, 2] = (r + lo) / (r - lo)
    m[1, 2] = (t + b) / (t - b)
    m[2, 2] = -(f + n) / (f - n)
    m[2, 3] = -((two * f) * n) / (f - n)
    m[3, 2] = F32(-1)
    return m


def ortho32(left: float, right: float, bottom: float, top: float, near: float, far: float) -> Mat32:
    """The matrix _math_float_ortho builds from the GLfloat arguments."""
    lo, r, b, t, n, f = (F32(v) for v in (left, right, bottom, top, near, far))
    two = F32(2)
    m = np.eye(4, dtype=F32)
    m[0, 0] = two / (r - lo)
    m[0, 3] = -(r + lo) / (r - lo)
    m[1, 1] = two / (t - b)
    m[1, 3] = -(t + b) / (t - b)
    m[2, 2] = -two / (f - n)
    m[2, 3] = -(f + n) / (f - n)
    return m


def projection32(scene: Scene) -> Mat32:
    """GL_PROJECTION after glLoadIdentity and glFrustum (gluPerspective's bounds) or glOrtho."""
    cam = scene.camera
    if isinstance(cam, OrthoCamera):
        m = ortho32(cam.left, cam.right, cam.bottom, cam.top, cam.near, cam.far)
    else:
        m = frustum32(*frustum_bounds(scene))
    return matmul32(np.eye(4, dtype=F32), m)


def view32(scene: Scene) -> Mat32:
    """GL_MODELVIEW after glLoadIdentity and glMultMatrixd of the gluLookAt matrix."""
    return matmul32(np.eye(4, dtype=F32), view_matrix(scene).astype(F32))


def apply_ops32(m: Mat32, ops: Sequence[object]) -> Mat32:
    """glTranslated / glRotated / glScaled of transform `ops`, in order (each post-multiplies)."""
    for op in ops:
        if isinstance(op, Translate):
            m = translate32(m, *op.translate)
        elif isinstance(op, Rotate):
            m = rotate32(m, *op.rotate)
        else:
            m = scale32(m, *op.scale)  # type: ignore[attr-defined]
    return m


def modelview32(scene: Scene, ops: Sequence[object] = ()) -> Mat32:
    """The modelview an object (or a `model`-frame light) with transform `ops` is drawn with."""
    return apply_ops32(view32(scene), ops)


def mvp32(scene: Scene, modelview: Mat32) -> Mat32:
    """STATE_MVP_MATRIX of an object drawn with `modelview` (`modelview32`): projection x modelview,
    multiplied by Mesa in float."""
    return matmul32(projection32(scene), modelview)


def transform_points32(m: Mat32, positions: NDArray[np.float64]) -> NDArray[np.float32]:
    """m x (p, 1) for object positions (n, 3) float64 as llvmpipe's vertex program computes it (the
    GL_DOUBLE array fetched as float32, then the matrix's columns as one multiply and three adds, none
    fused, measured): ((x c0 + y c1) + z c2) + c3, (n, 4) float32. With the MVP matrix this is the clip
    position; with the modelview the eye position V of the lighting."""
    p = positions.astype(F32)
    out: NDArray[np.float32] = p[:, 0:1] * m[:, 0]
    out += p[:, 1:2] * m[:, 1]
    out += p[:, 2:3] * m[:, 2]
    out += m[:, 3]
    return out


def dot3_32(a: NDArray[np.float32], b: NDArray[np.float32]) -> NDArray[np.float32]:
    """The vertex program's DP3 of (..., 3) float32 rows: (a.z b.z + a.y b.y) + a.x b.x, unfused (NIR's
    reduction starts at the last component; measured)."""
    dot: NDArray[np.float32] = (a[..., 2] * b[..., 2] + a[..., 1] * b[..., 1]) + a[..., 0] * b[..., 0]
    return dot


def light_frame32(scene: Scene, light: Light) -> Mat32:
    """The modelview current when glLightfv(GL_POSITION / GL_SPOT_DIRECTION) is called."""
    if light.frame == "eye":
        return np.eye(4, dtype=F32)
    if light.frame == "world":
        return view32(scene)
    return modelview32(scene, light.transform)


def normalize32(v: Vec32) -> Vec32:
    """macros.h NORMALIZE_3FV: len = sqrtf((x x + y y) + z z); if len, v *= 1.0f / len."""
    length = np.sqrt((v[0] * v[0] + v[1] * v[1]) + v[2] * v[2])
    return v.copy() if length == 0 else v * (F32(1) / length)


def cos_cutoff32(cutoff: float) -> np.float32:
    """_CosCutoff of GL_SPOT_CUTOFF `cutoff`: cosf of (cutoff * M_PI / 180) as a float; below 0, 0."""
    c = F32(_libm.cosf(_float(_float(cutoff) * math.pi / 180.0)))
    return F32(0) if c < 0 else c


def light_position32(scene: Scene, light: Light) -> Vec32:
    """STATE_LIGHT_POSITION: the position through TRANSFORM_POINT, ((m0 p0 + m1 p1) + m2 p2) + m3 p3, by
    the modelview of its frame, then xyz *= 1.0f / w where w != 0 (light.c compute_light_positions)."""
    m = light_frame32(scene, light)
    p = np.asarray(light.position, dtype=np.float64).astype(F32)
    eye = ((m[:, 0] * p[0] + m[:, 1] * p[1]) + m[:, 2] * p[2]) + m[:, 3] * p[3]
    if eye[3] != 0:
        eye[:3] = eye[:3] * (F32(1) / eye[3])
    position: Vec32 = eye
    return position


def light_spot_direction32(scene: Scene, light: Light) -> Vec32:
    """STATE_LIGHT_SPOT_DIR_NORMALIZED's xyz: the direction through TRANSFORM_DIRECTION,
    (d0 m0 + d1 m1) + d2 m2, then normalized twice (compute_light_positions does, in eye coordinates)."""
    m = light_frame32(scene, light)
    d = np.asarray(light.spot_direction, dtype=np.float64).astype(F32)
    eye = (d[0] * m[:3, 0] + d[1] * m[:3, 1]) + d[2] * m[:3, 2]
    return normalize32(normalize32(eye))


def light_direction32(scene: Scene, light: Light) -> Vec32:
    """STATE_LIGHT_POSITION_NORMALIZED's xyz: a directional light's unit vector toward it."""
    return normalize32(light_position32(scene, light)[:3])
