"""The reference renderer: the whole fixed-function pipeline in numpy.

meshes -> transforms (modelview, normal matrix, light frames) -> lighting per vertex -> clipping
-> rasterization (coverage, depth, interpolation) -> image. Besides the image it returns the depth
buffer (the 24-bit values, as fractions) and which triangle of which object covers each pixel, for
the comparison's edge rule and the lab's depth view.

The lighting is float64; every decision Mesa makes in float32 is made in Mesa's float32 arithmetic
(docs/real-opengl.md): the clip and window positions and the snap (raster/viewport), the clipper
(raster/clipping), facing and culling (raster/primitives), the depth of each fragment
(raster/depth) and the spot cone (lighting.spot_cosine32), from Mesa's own matrices (transforms32).

Like the page's term views (`u_terms`, `u_light_set`), it can draw a part of the equation alone:
`render(scene, terms={"specular"}, lights={1})` is GL_LIGHT1's specular term, clamped as the
whole is. Without them it draws the image.
"""

from __future__ import annotations

from collections.abc import Callable, Collection
from dataclasses import dataclass
from typing import Literal

import numpy as np
from numpy.typing import NDArray

from ..lighting import ALL_TERMS, EyeLight, Term, light_points, material_terms, place_lights, unit
from ..meshes import DEFAULT_LIBRARY, AssetLibrary, Mesh, build_mesh
from ..raster.depth import DEPTH_MAX, DepthBuffer, depth_at, depth_planes, nearest_depth
from ..raster.primitives import assemble, draw_module_culled, facing
from ..raster.rasterize import Fragments, barycentric_planes, cover_chunks, perspective_weights, pixel_box
from ..raster.viewport import up_xy
from ..scene.model import Scene, SceneObject
from ..transforms import compose, normal_matrix, rescale_factor, view_matrix
from ..transforms32 import modelview32, mvp32, transform_points32
from .result import RenderResult, to_8bit

F64 = NDArray[np.float64]


@dataclass(frozen=True)
class LitObject:
    """One object's vertices after the vertex stage.

    index     : the object's place in `scene.objects`
    mesh      : the object's mesh (indices select its triangles)
    P         : (n, 3) float64 eye positions
    N         : (n, 3) float64 eye normals, after GL_NORMALIZE / GL_RESCALE_NORMAL
    clip      : (n, 4) float32 clip positions, as Mesa's vertex program computes them
    colors    : (n, 4) float64 vertex colors (glColor or the mesh's own)
    front     : (primary (n, 4), secondary (n, 3)) lit with the front material and normal
    back      : the same with the back material and the negated normal (= front unless two_side)
    """

    index: int
    source: SceneObject
    mesh: Mesh
    P: F64
    N: F64
    clip: NDArray[np.float32]
    colors: F64
    front: tuple[F64, F64]
    back: tuple[F64, F64]


def eye_normals(normals: F64, modelview: F64, scene: Scene) -> F64:
    """n = inverse-transpose(MV) n, then GL_NORMALIZE, GL_RESCALE_NORMAL or neither: (n, 3)."""
    n = normals @ np.ascontiguousarray(normal_matrix(modelview).T)
    if scene.normalize:
        return unit(n)
    if scene.rescale_normal:
        return n * rescale_factor(modelview)
    return n


def vertex_stage(scene: Scene, index: int, mesh: Mesh, view: F64,
                 lights: list[EyeLight], terms: Collection[Term] = ALL_TERMS) -> LitObject:
    """Transform and light one object's vertices (Gouraud: the equation, or its `terms`, once per vertex)."""
    obj = scene.objects[index]
    modelview = view @ compose(obj.transform)
    # The modelview is affine (gluLookAt and glTranslate / glRotate / glScale), so w stays 1. (A
    # contiguous 3x3 keeps numpy's matmul on its fast path.)
    P = mesh.positions @ np.ascontiguousarray(modelview[:3, :3].T) + modelview[:3, 3]
    N = eye_normals(mesh.normals, modelview, scene)
    colors = mesh.colors if mesh.colors is not None else np.tile(np.asarray(obj.color), (mesh.vertex_count, 1))
    modelview_f32 = modelview32(scene, obj.transform)
    # A vertex inside or outside a spot cone is decided by Mesa's float32 arithmetic (lighting.spot_effect)
    eye32 = (transform_points32(modelview_f32, mesh.positions)[:, :3]
             if any(light.cone32 is not None for light in lights) else None)
    if not scene.lighting:
        unlit = (np.clip(colors, 0.0, 1.0), np.zeros((mesh.vertex_count, 3)))
        front = back = unlit
    else:
        front = light_points(P, N, material_terms(obj.material, "front", scene.color_material, colors),
                             lights, scene.light_model, terms, eye32)
        back = front
        if scene.light_model.two_side:
            back = light_points(P, -N, material_terms(obj.material, "back", scene.color_material, colors),
                                lights, scene.light_model, terms, eye32)
    return LitObject(index, obj, mesh, P, N, transform_points32(mvp32(scene, modelview_f32), mesh.positions),
                     colors, front, back)


def render(scene: Scene, assets: AssetLibrary = DEFAULT_LIBRARY, *, terms: Collection[Term] = ALL_TERMS,
           lights: Collection[int] | None = None) -> RenderResult:
    """Draw `scene` as OpenGL 1.x would; see the module docstring.

    terms  : the parts of the equation drawn (lighting.TERMS); all of them draw the image
    lights : the GL_LIGHTi counted, by index i; None counts every enabled light
    With lighting off, objects show their vertex colors whatever `terms` and `lights` say, as on the page.
    """
    width, height = scene.viewport.width, scene.viewport.height
    view = view_matrix(scene)
    placed = place_lights(scene, view, lights)
    meshes = [build_mesh(obj.mesh, assets, f"objects[{k}].mesh") for k, obj in enumerate(scene.objects)]
    drawn = [
        vertex_stage(scene, k, mesh, view, placed, terms)
        for k, mesh in enumerate(meshes)
        if scene.objects[k].visible and mesh.triangle_count > 0
    ]
    result = RenderResult.cleared(scene)
    if not drawn:
        return result

    # Triangles of all objects in draw order; `tri_object` / `tri_index` name each for the id buffer.
    tri_object = np.concatenate([np.full(o.mesh.triangle_count, o.index) for o in drawn])
    tri_index = np.concatenate([np.arange(o.mesh.triangle_count) for o in drawn])
    tri_group = np.concatenate([np.full(o.mesh.triangle_count, g) for g, o in enumerate(drawn)])
    offsets = np.cumsum([0] + [o.mesh.vertex_count for o in drawn[:-1]])
    corners = np.concatenate([o.mesh.indices + off for o, off in zip(drawn, offsets, strict=True)])  # (m, 3)
    prims = assemble(np.concatenate([o.clip for o in drawn]), corners, tri_group, width, height)
    front_facing = facing(prims.fixed, scene.front_face)
    culled = {"none": None, "back": ~front_facing, "front": front_facing,
              "front_and_back": np.ones_like(front_facing)}[scene.cull_face]
    culled_before = draw_module_culled(prims, scene.front_face, scene.cull_face)
    if culled is not None and culled_before is not None:
        culled = culled | culled_before

    # Depth (GL_LESS, 24 bits) or painter's order, resolved chunk by chunk into one buffer. With the
    # depth test the winner does not depend on the order fragments arrive in, so the triangles that
    # face the viewer go first and then those of the rest that are not hidden behind them.
    buffer = DepthBuffer(width, height, scene.depth_test)
    z_planes = depth_planes(prims.down, prims.fixed)

    def draw(skipped: NDArray[np.bool_] | None) -> None:
        for frags in cover_chunks(prims.fixed, width, height, skipped):
            depth = depth_at(z_planes, frags.triangle, frags.x, height - 1 - frags.y) if scene.depth_test else None
            buffer.draw(frags.y * width + frags.x, frags.triangle, depth)

    if scene.depth_test:
        skip = np.zeros(len(front_facing), dtype=np.bool_) if culled is None else culled
        draw(skip | ~front_facing)
        later = skip | front_facing
        rest = np.flatnonzero(~later)
        hidden = buffer.hidden(nearest_depth(z_planes, prims.down, rest), pixel_box(prims.fixed[rest], width, height))
        later[rest[hidden]] = True
        draw(later)
    else:
        draw(culled)
    visible = buffer.visible()
    if not len(visible.pixel):
        return result

    # The triangles that show somewhere (`shown`, (u,) draw orders) and each fragment's among them.
    shown, local = _compact(visible.triangle, len(prims.source))
    y, x = np.divmod(visible.pixel, width)
    frags = Fragments(visible.triangle, x, y)
    src = prims.source[shown]
    use_back = (~front_facing[shown]) & scene.light_model.two_side & scene.lighting
    mu = perspective_weights(barycentric_planes(up_xy(prims.down[shown], height)),
                             prims.w[shown].astype(np.float64), local, frags.x, frags.y)  # (3, f)
    omega = mu if prims.weights is None else np.einsum("if,fik->kf", mu, prims.weights[shown][local])
    color = _fragment_colors(scene, drawn, placed, terms, corners[src], tri_group[src], use_back, local, omega)

    image_pixel = (height - 1 - frags.y) * width + frags.x  # image row 0 is the top
    # Without the depth test the buffer keeps no depth; the depth view still shows the visible one's.
    depth = visible.depth if visible.depth is not None else depth_at(z_planes, frags.triangle, frags.x,
                                                                     height - 1 - frags.y)
    rgb = to_8bit(color)  # (3, f), a channel at a time (numpy writes (f, 3) rows slowly)
    image = result.image.reshape(-1)
    for channel in range(3):
        image[3 * image_pixel + channel] = rgb[channel]
    result.depth.reshape(-1)[image_pixel] = depth / DEPTH_MAX
    result.object_id.reshape(-1)[image_pixel] = tri_object[src][local]
    result.triangle_id.reshape(-1)[image_pixel] = tri_index[src][local]
    return result


def _compact(triangle: NDArray[np.int64], count: int) -> tuple[NDArray[np.int64], NDArray[np.int64]]:
    """The distinct values `shown` (u,) int64 of `triangle` (f,) int64 (each below `count`), ascending,
    and `local` (f,) int64 with shown[local] == triangle, in O(count + f) without a sort."""
    seen = np.zeros(count, dtype=np.bool_)
    seen[triangle] = True
    shown = np.flatnonzero(seen)
    rank = np.cumsum(seen) - 1
    return shown, rank[triangle]


def _fragment_colors(scene: Scene, drawn: list[LitObject], lights: list[EyeLight], terms: Collection[Term],
                     corners: NDArray[np.int64], group: NDArray[np.int64], use_back: NDArray[np.bool_],
                     local: NDArray[np.int64], omega: F64) -> F64:
    """The final RGB (3, f) of the visible fragments.

    corners  : (u, 3) int64 the vertices (into the objects' concatenated arrays) of each shown
               triangle's original triangle
    group    : (u,) int64 which of `drawn` each shown triangle belongs to
    use_back : (u,) bool whether it shows its back side
    local    : (f,) int64 each fragment's shown triangle
    omega    : (3, f) float64 perspective-correct weights over the original triangle's vertices
    """
    flat = scene.shade_model == "flat"
    if scene.per_fragment_lighting and scene.lighting and not flat:
        rows = corners[local]
        weights = np.ascontiguousarray(omega.T)

        def at_fragments(per_vertex: list[F64]) -> F64:
            return _interpolate(np.concatenate(per_vertex), rows, weights)

        primary, secondary = _light_fragments(scene, drawn, lights, terms, group[local], use_back[local], at_fragments)
        return np.ascontiguousarray(np.clip(primary[:, :3] + secondary, 0.0, 1.0).T)

    # Per vertex, the front and the back: rows 2v and 2v + 1 of (2n, k), the primary RGB and, with a
    # separate specular color, the secondary RGB (k = 6; otherwise the secondary is 0 and k = 3). Each
    # triangle takes the side it shows.
    separate = scene.lighting and scene.light_model.color_control == "separate_specular_color"

    def lit(side: tuple[F64, F64]) -> F64:
        return np.concatenate([side[0][:, :3], side[1]], axis=1) if separate else side[0][:, :3]

    sides = np.concatenate([np.stack([lit(o.front), lit(o.back)], axis=1) for o in drawn])
    sides = sides.reshape(2 * len(sides), -1)
    rows = 2 * corners + use_back[:, None]  # (u, 3)
    if flat:
        provoking = np.ascontiguousarray(np.take(sides, rows[:, 2], axis=0).T)  # (k, u): the last vertex
        color = np.take(provoking, local, axis=1)
    else:
        # v0 + omega_1 (v_1 - v0) + omega_2 (v_2 - v0), the plane-equation form of llvmpipe's setup:
        # an attribute equal at the three vertices stays exactly that value (sum_k omega_k v_k is off
        # by an ulp, which flips round(c * 255) for colors such as 0.9 or 0.5 that sit on a .5 tie).
        # The differences are taken once per triangle; each fragment gathers its triangle's column
        # of them (component-major (3k, f), so each product is one contiguous pass).
        k = sides.shape[1]
        base = np.take(sides, rows[:, 0], axis=0)
        table = np.concatenate([base, np.take(sides, rows[:, 1], axis=0) - base,
                                np.take(sides, rows[:, 2], axis=0) - base], axis=1).T  # (3k, u)
        at = np.take(np.ascontiguousarray(table), local, axis=1)
        color = at[k:2 * k] * omega[1]
        color += at[0:k]
        color += at[2 * k:3 * k] * omega[2]
    # The color sum: the secondary (separate specular) color is added after interpolation.
    rgb: F64 = np.clip(color[:3] + color[3:] if separate else color, 0.0, 1.0)
    return rgb


def _interpolate(per_vertex: F64, rows: NDArray[np.int64], omega: F64) -> F64:
    """(f, k) values at the fragments from values (n, k) per vertex, `rows` (f, 3) int64 picking each
    fragment's three vertices: v0 + omega_1 (v_1 - v0) + omega_2 (v_2 - v0), as above."""
    base = np.take(per_vertex, rows[:, 0], axis=0)
    value = np.take(per_vertex, rows[:, 1], axis=0)
    value -= base
    value *= omega[:, 1:2]
    value += base
    term = np.take(per_vertex, rows[:, 2], axis=0)
    term -= base
    term *= omega[:, 2:3]
    value += term
    return value


def _light_fragments(scene: Scene, drawn: list[LitObject], lights: list[EyeLight], terms: Collection[Term],
                     group: NDArray[np.int64], use_back: NDArray[np.bool_],
                     interpolate: Callable[[list[F64]], F64]) -> tuple[F64, F64]:
    """The `per_fragment_lighting` extension: the equation at each pixel, with the eye position
    and normal interpolated perspective-correctly and the normal renormalized."""
    P = interpolate([o.P for o in drawn])
    N = unit(interpolate([o.N for o in drawn]))
    colors = interpolate([o.colors for o in drawn])
    primary = np.zeros((len(P), 4))
    secondary = np.zeros((len(P), 3))
    for g, o in enumerate(drawn):
        sides: tuple[tuple[Literal["front", "back"], float, NDArray[np.bool_]], ...] = (
            ("front", 1.0, ~use_back), ("back", -1.0, use_back))
        for side, sign, on_side in sides:
            sel = (group == g) & on_side
            if not sel.any():
                continue
            mat = material_terms(o.source.material, side, scene.color_material, colors[sel])
            primary[sel], secondary[sel] = light_points(P[sel], sign * N[sel], mat, lights, scene.light_model, terms)
    return primary, secondary
