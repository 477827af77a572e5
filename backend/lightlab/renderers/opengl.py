"""The `opengl` renderer: the scene drawn by Mesa's real fixed-function pipeline.

It issues the very calls the scene format is named after (glLight, glMaterial, glLightModel,
glShadeModel, glFrontFace, glCullFace, glEnable) into a compatibility-profile context from
OSMesa (Debian's libosmesa6, llvmpipe), so the reference renderer can be checked against a real
implementation. Each light's position and spot direction are given while the modelview of its
`frame` is current: before the view matrix for `eye`, after it for `world`, and inside
glPushMatrix/glPopMatrix with the light's own transform for `model`.

gluPerspective and gluLookAt are issued as the matrices GLU builds (glFrustum and glMultMatrixd
of the same values), which keeps the renderer free of libGLU.
"""

from __future__ import annotations

import os
import threading
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ..meshes import DEFAULT_LIBRARY, AssetLibrary, Mesh, build_mesh
from ..scene.model import Light, OrthoCamera, Rotate, Scale, Scene, Translate
from ..transforms import frustum_bounds, view_matrix
from . import RendererUnavailable, refusal

_INSTALL_HINT = (
    "the opengl renderer needs Mesa's OSMesa and PyOpenGL >= 3.1.7: "
    "apt-get install libosmesa6, and pip install 'PyOpenGL>=3.1.7'"
)
_lock = threading.Lock()
_context: Any = None
# The color buffer OSMesa draws into stays alive while its context is current (measured: freed after a
# glReadPixels of the depth, it crashed the next OSMesaMakeCurrent of another context, pyrender's).
_buffer: NDArray[np.uint8] | None = None


def _gl() -> tuple[Any, Any]:
    """The GL and OSMesa modules, imported with the OSMesa platform selected."""
    os.environ.setdefault("PYOPENGL_PLATFORM", "osmesa")
    if os.environ["PYOPENGL_PLATFORM"] != "osmesa":
        raise RendererUnavailable(f"PYOPENGL_PLATFORM is {os.environ['PYOPENGL_PLATFORM']!r}; {_INSTALL_HINT}")
    try:
        from OpenGL import GL, osmesa
    except Exception as exc:  # ImportError, or PyOpenGL failing to load libOSMesa
        raise RendererUnavailable(f"{_INSTALL_HINT} ({exc})") from None
    return GL, osmesa


def _make_current(width: int, height: int) -> tuple[Any, NDArray[np.uint8]]:
    global _context, _buffer
    GL, osmesa = _gl()
    if _context is None:
        try:
            _context = osmesa.OSMesaCreateContextExt(osmesa.OSMESA_RGBA, 24, 0, 0, None)
        except Exception as exc:
            raise RendererUnavailable(f"{_INSTALL_HINT} ({exc})") from None
        if not _context:
            raise RendererUnavailable(f"OSMesaCreateContextExt failed; {_INSTALL_HINT}")
    buffer = np.zeros((height, width, 4), dtype=np.uint8)
    if not osmesa.OSMesaMakeCurrent(_context, buffer, GL.GL_UNSIGNED_BYTE, width, height):
        raise RendererUnavailable("OSMesaMakeCurrent failed")
    _buffer = buffer
    return GL, buffer


def _apply_ops(GL: Any, ops: list[Translate | Rotate | Scale]) -> None:
    for op in ops:
        if isinstance(op, Translate):
            GL.glTranslated(*op.translate)
        elif isinstance(op, Rotate):
            GL.glRotated(*op.rotate)
        else:
            GL.glScaled(*op.scale)


_FACE = {"front": "GL_FRONT", "back": "GL_BACK", "front_and_back": "GL_FRONT_AND_BACK"}
_MODE = {"emission": "GL_EMISSION", "ambient": "GL_AMBIENT", "diffuse": "GL_DIFFUSE",
         "specular": "GL_SPECULAR", "ambient_and_diffuse": "GL_AMBIENT_AND_DIFFUSE"}


def _light_colors(GL: Any, i: int, light: Light) -> None:
    gl_light = GL.GL_LIGHT0 + i
    GL.glLightfv(gl_light, GL.GL_AMBIENT, light.ambient)
    GL.glLightfv(gl_light, GL.GL_DIFFUSE, light.diffuse)
    GL.glLightfv(gl_light, GL.GL_SPECULAR, light.specular)
    GL.glLightf(gl_light, GL.GL_SPOT_EXPONENT, light.spot_exponent)
    GL.glLightf(gl_light, GL.GL_SPOT_CUTOFF, light.spot_cutoff)
    GL.glLightf(gl_light, GL.GL_CONSTANT_ATTENUATION, light.constant_attenuation)
    GL.glLightf(gl_light, GL.GL_LINEAR_ATTENUATION, light.linear_attenuation)
    GL.glLightf(gl_light, GL.GL_QUADRATIC_ATTENUATION, light.quadratic_attenuation)
    if light.enabled:
        GL.glEnable(gl_light)


def _light_position(GL: Any, i: int, light: Light) -> None:
    """glLightfv(GL_POSITION / GL_SPOT_DIRECTION): transformed by the modelview current now."""
    GL.glLightfv(GL.GL_LIGHT0 + i, GL.GL_POSITION, light.position)
    GL.glLightfv(GL.GL_LIGHT0 + i, GL.GL_SPOT_DIRECTION, light.spot_direction)


def _projection(GL: Any, scene: Scene) -> None:
    cam = scene.camera
    GL.glMatrixMode(GL.GL_PROJECTION)
    GL.glLoadIdentity()
    if isinstance(cam, OrthoCamera):
        GL.glOrtho(cam.left, cam.right, cam.bottom, cam.top, cam.near, cam.far)
    else:
        GL.glFrustum(*frustum_bounds(scene))  # gluPerspective, as GLU computes it


def _state(GL: Any, scene: Scene) -> None:
    GL.glShadeModel(GL.GL_FLAT if scene.shade_model == "flat" else GL.GL_SMOOTH)
    GL.glFrontFace(GL.GL_CW if scene.front_face == "cw" else GL.GL_CCW)
    if scene.cull_face != "none":
        GL.glEnable(GL.GL_CULL_FACE)
        GL.glCullFace(getattr(GL, _FACE[scene.cull_face]))
    if scene.depth_test:
        GL.glEnable(GL.GL_DEPTH_TEST)
        GL.glDepthFunc(GL.GL_LESS)
    if scene.normalize:
        GL.glEnable(GL.GL_NORMALIZE)
    if scene.rescale_normal:
        GL.glEnable(GL.GL_RESCALE_NORMAL)
    if scene.lighting:
        GL.glEnable(GL.GL_LIGHTING)
    lm = scene.light_model
    GL.glLightModelfv(GL.GL_LIGHT_MODEL_AMBIENT, lm.ambient)
    GL.glLightModeli(GL.GL_LIGHT_MODEL_LOCAL_VIEWER, int(lm.local_viewer))
    GL.glLightModeli(GL.GL_LIGHT_MODEL_TWO_SIDE, int(lm.two_side))
    GL.glLightModeli(GL.GL_LIGHT_MODEL_COLOR_CONTROL, GL.GL_SEPARATE_SPECULAR_COLOR
                     if lm.color_control == "separate_specular_color" else GL.GL_SINGLE_COLOR)


def _material(GL: Any, scene: Scene, k: int) -> None:
    obj = scene.objects[k]
    m = obj.material
    GL.glDisable(GL.GL_COLOR_MATERIAL)
    for face, mat in ((GL.GL_FRONT_AND_BACK, m), (GL.GL_BACK, m.back)):
        if mat is None:
            continue
        for name in ("ambient", "diffuse", "specular", "emission"):
            value = getattr(mat, name)
            if value is not None:
                GL.glMaterialfv(face, getattr(GL, f"GL_{name.upper()}"), value)
        if mat.shininess is not None:
            GL.glMaterialf(face, GL.GL_SHININESS, mat.shininess)
    GL.glColor4d(*obj.color)
    if scene.color_material is not None:
        cm = scene.color_material
        GL.glColorMaterial(getattr(GL, _FACE[cm.face]), getattr(GL, _MODE[cm.mode]))
        GL.glEnable(GL.GL_COLOR_MATERIAL)


def _back_only_color_material(scene: Scene) -> bool:
    """Whether to work around Mesa 22.3's glColorMaterial(GL_BACK, ...) (see `_draw`)."""
    cm = scene.color_material
    return (cm is not None and cm.face == "back" and cm.mode != "emission" and scene.lighting
            and scene.light_model.two_side and scene.depth_test and scene.cull_face == "none")


def _draw(GL: Any, scene: Scene, mesh: Mesh, color: tuple[float, float, float, float]) -> None:
    """glDrawElements(GL_TRIANGLES) of one mesh, with vertex, normal and color arrays.

    The color array is always given (the object's glColor repeated where the mesh has none):
    Mesa 22.3's color material ignores a constant glColor and keeps the old material, while a
    color array is tracked correctly. And Mesa's glColorMaterial(GL_BACK, mode) lights back faces
    wrongly (green and blue saturate); for it the mesh is drawn twice, front faces with the plain
    material and then back faces with the color tracking both sides, which is the same picture
    wherever the depth test decides (only the order of the two halves of the object changes).
    """
    colors = mesh.colors if mesh.colors is not None else np.tile(np.asarray(color), (mesh.vertex_count, 1))
    GL.glVertexPointer(3, GL.GL_DOUBLE, 0, np.ascontiguousarray(mesh.positions, dtype=np.float64))
    GL.glNormalPointer(GL.GL_DOUBLE, 0, np.ascontiguousarray(mesh.normals, dtype=np.float64))
    GL.glColorPointer(4, GL.GL_DOUBLE, 0, np.ascontiguousarray(colors, dtype=np.float64))
    indices = np.ascontiguousarray(mesh.indices, dtype=np.uint32)
    if not _back_only_color_material(scene):
        GL.glDrawElements(GL.GL_TRIANGLES, indices.size, GL.GL_UNSIGNED_INT, indices)
        return
    assert scene.color_material is not None
    GL.glEnable(GL.GL_CULL_FACE)
    GL.glCullFace(GL.GL_BACK)
    GL.glDisable(GL.GL_COLOR_MATERIAL)
    GL.glDrawElements(GL.GL_TRIANGLES, indices.size, GL.GL_UNSIGNED_INT, indices)
    GL.glCullFace(GL.GL_FRONT)
    GL.glColorMaterial(GL.GL_FRONT_AND_BACK, getattr(GL, _MODE[scene.color_material.mode]))
    GL.glEnable(GL.GL_COLOR_MATERIAL)
    GL.glDrawElements(GL.GL_TRIANGLES, indices.size, GL.GL_UNSIGNED_INT, indices)
    GL.glDisable(GL.GL_CULL_FACE)


def render_opengl(scene: Scene, assets: AssetLibrary = DEFAULT_LIBRARY) -> NDArray[np.uint8]:
    """Draw `scene` with Mesa's fixed-function OpenGL: (H, W, 3) uint8, row 0 at the top."""
    return _render(scene, assets, read_depth=False)[0]


def render_opengl_buffers(scene: Scene, assets: AssetLibrary = DEFAULT_LIBRARY) -> tuple[
        NDArray[np.uint8], NDArray[np.int64]]:
    """`render_opengl`'s image, and the depth buffer as Mesa stores it: (H, W) int64, the 24-bit value
    (0 .. 2^24 - 1) of each pixel, row 0 at the top."""
    image, depth = _render(scene, assets, read_depth=True)
    assert depth is not None
    return image, depth


def _render(scene: Scene, assets: AssetLibrary, read_depth: bool) -> tuple[NDArray[np.uint8], NDArray[np.int64] | None]:
    refused = refusal(scene, "opengl")
    if refused is not None:
        raise RendererUnavailable(f"{refused[0]}: {refused[1]}")
    meshes = [build_mesh(o.mesh, assets, f"objects[{k}].mesh") for k, o in enumerate(scene.objects)]
    width, height = scene.viewport.width, scene.viewport.height
    with _lock:
        GL, buffer = _make_current(width, height)
        GL.glPushAttrib(GL.GL_ALL_ATTRIB_BITS)
        GL.glPushClientAttrib(GL.GL_CLIENT_ALL_ATTRIB_BITS)
        try:
            GL.glViewport(0, 0, width, height)
            GL.glClearColor(*scene.clear_color)
            GL.glClearDepth(1.0)
            GL.glClear(GL.GL_COLOR_BUFFER_BIT | GL.GL_DEPTH_BUFFER_BIT)
            _projection(GL, scene)
            GL.glMatrixMode(GL.GL_MODELVIEW)
            GL.glLoadIdentity()
            for i, light in enumerate(scene.lights):
                _light_colors(GL, i, light)
                if light.frame == "eye":
                    _light_position(GL, i, light)
            GL.glMultMatrixd(view_matrix(scene).T)  # gluLookAt(eye, center, up)
            for i, light in enumerate(scene.lights):
                if light.frame == "world":
                    _light_position(GL, i, light)
                elif light.frame == "model":
                    GL.glPushMatrix()
                    _apply_ops(GL, light.transform)
                    _light_position(GL, i, light)
                    GL.glPopMatrix()
            _state(GL, scene)
            GL.glEnableClientState(GL.GL_VERTEX_ARRAY)
            GL.glEnableClientState(GL.GL_NORMAL_ARRAY)
            GL.glEnableClientState(GL.GL_COLOR_ARRAY)
            for k, (obj, mesh) in enumerate(zip(scene.objects, meshes, strict=True)):
                if not obj.visible or mesh.triangle_count == 0:
                    continue
                GL.glPushMatrix()
                _apply_ops(GL, obj.transform)
                _material(GL, scene, k)
                _draw(GL, scene, mesh, obj.color)
                GL.glPopMatrix()
            GL.glFinish()
            depth = None
            if read_depth:  # GL_UNSIGNED_INT holds the 24 bits in its high ones
                stored = GL.glReadPixels(0, 0, width, height, GL.GL_DEPTH_COMPONENT, GL.GL_UNSIGNED_INT)
                depth = (np.frombuffer(stored, dtype=np.uint32).reshape(height, width) >> 8).astype(np.int64)
        finally:
            GL.glPopClientAttrib()
            GL.glPopAttrib()
    image = np.ascontiguousarray(buffer[::-1, :, :3])  # OSMesa's row 0 is the bottom
    return image, None if depth is None else np.ascontiguousarray(depth[::-1])
