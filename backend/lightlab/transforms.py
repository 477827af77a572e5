"""Matrices of the fixed-function pipeline, built exactly as the OpenGL calls build them.

All matrices are `(4, 4) float64`, column-vector convention (`p_eye = M @ p`), so `glTranslate`
and friends post-multiply: `M = M @ T`. The light frames (`eye`, `world`, `model`) say which
modelview matrix is current when `glLightfv(GL_POSITION)` is called.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
from numpy.typing import NDArray

from .scene.model import Light, OrthoCamera, PerspectiveCamera, Rotate, Scale, Scene, Translate

Mat4 = NDArray[np.float64]


def translate(x: float, y: float, z: float) -> Mat4:
    m = np.eye(4)
    m[:3, 3] = (x, y, z)
    return m


def rotate(angle_degrees: float, x: float, y: float, z: float) -> Mat4:
    """glRotatef: rotation by `angle_degrees` counter-clockwise about the (normalized) axis."""
    axis = np.array([x, y, z], dtype=np.float64)
    axis /= np.linalg.norm(axis)
    a = math.radians(angle_degrees)
    c, s = math.cos(a), math.sin(a)
    ux, uy, uz = axis
    m = np.eye(4)
    m[:3, :3] = [
        [ux * ux * (1 - c) + c, ux * uy * (1 - c) - uz * s, ux * uz * (1 - c) + uy * s],
        [uy * ux * (1 - c) + uz * s, uy * uy * (1 - c) + c, uy * uz * (1 - c) - ux * s],
        [ux * uz * (1 - c) - uy * s, uy * uz * (1 - c) + ux * s, uz * uz * (1 - c) + c],
    ]
    return m


def scale(x: float, y: float, z: float) -> Mat4:
    return np.diag([x, y, z, 1.0])


def compose(ops: Sequence[Translate | Rotate | Scale]) -> Mat4:
    """T(transform): the ops applied in array order, each post-multiplying (the last acts first)."""
    m = np.eye(4)
    for op in ops:
        if isinstance(op, Translate):
            m = m @ translate(*op.translate)
        elif isinstance(op, Rotate):
            m = m @ rotate(*op.rotate)
        else:
            m = m @ scale(*op.scale)
    return m


def look_at(eye: Sequence[float], center: Sequence[float], up: Sequence[float]) -> Mat4:
    """gluLookAt(eye, center, up)."""
    e = np.asarray(eye, dtype=np.float64)
    f = np.asarray(center, dtype=np.float64) - e
    f /= np.linalg.norm(f)
    s = np.cross(f, np.asarray(up, dtype=np.float64))
    s /= np.linalg.norm(s)
    u = np.cross(s, f)
    m = np.eye(4)
    m[0, :3], m[1, :3], m[2, :3] = s, u, -f
    return m @ translate(*(-e))


def perspective(fovy_degrees: float, aspect: float, near: float, far: float) -> Mat4:
    """gluPerspective."""
    f = 1.0 / math.tan(math.radians(fovy_degrees) / 2.0)
    m = np.zeros((4, 4))
    m[0, 0] = f / aspect
    m[1, 1] = f
    m[2, 2] = (far + near) / (near - far)
    m[2, 3] = 2.0 * far * near / (near - far)
    m[3, 2] = -1.0
    return m


def ortho(left: float, right: float, bottom: float, top: float, near: float, far: float) -> Mat4:
    """glOrtho."""
    m = np.eye(4)
    m[0, 0] = 2.0 / (right - left)
    m[1, 1] = 2.0 / (top - bottom)
    m[2, 2] = -2.0 / (far - near)
    m[:3, 3] = (-(right + left) / (right - left), -(top + bottom) / (top - bottom), -(far + near) / (far - near))
    return m


def projection_matrix(scene: Scene) -> Mat4:
    cam = scene.camera
    if isinstance(cam, OrthoCamera):
        return ortho(cam.left, cam.right, cam.bottom, cam.top, cam.near, cam.far)
    assert isinstance(cam, PerspectiveCamera)
    return perspective(cam.fovy, scene.viewport.width / scene.viewport.height, cam.near, cam.far)


def frustum_bounds(scene: Scene) -> tuple[float, float, float, float, float, float]:
    """gluPerspective(fovy, width / height, near, far) as the glFrustum(left, right, bottom, top, near,
    far) it issues, with GLU's own arithmetic (double)."""
    cam = scene.camera
    assert isinstance(cam, PerspectiveCamera)
    top = cam.near * math.tan(math.radians(cam.fovy) / 2.0)
    right = top * scene.viewport.width / scene.viewport.height
    return -right, right, -top, top, cam.near, cam.far


def view_matrix(scene: Scene) -> Mat4:
    cam = scene.camera
    return look_at(cam.eye, cam.center, cam.up)


def inverse_or_identity(m: Mat4) -> Mat4:
    """The inverse, or the identity for a singular matrix (what Mesa's matrix code falls back to)."""
    try:
        inv = np.asarray(np.linalg.inv(m), dtype=np.float64)
    except np.linalg.LinAlgError:
        return np.eye(m.shape[0])
    return inv if np.all(np.isfinite(inv)) else np.eye(m.shape[0])


def normal_matrix(modelview: Mat4) -> NDArray[np.float64]:
    """(3, 3): the inverse-transpose of the modelview's upper 3x3, which carries normals to eye space."""
    return inverse_or_identity(modelview)[:3, :3].T


def rescale_factor(modelview: Mat4) -> float:
    """GL_RESCALE_NORMAL's f = 1 / sqrt(m31^2 + m32^2 + m33^2), m the inverse modelview."""
    inv = inverse_or_identity(modelview)
    return float(1.0 / math.sqrt(inv[2, 0] ** 2 + inv[2, 1] ** 2 + inv[2, 2] ** 2))


def light_frame_matrix(light: Light, view: Mat4) -> Mat4:
    """The modelview current when glLightfv(GL_POSITION / GL_SPOT_DIRECTION) is called."""
    if light.frame == "eye":
        return np.eye(4)
    if light.frame == "world":
        return view
    return view @ compose(light.transform)
