/**
 * What the overlay draws over the image, as 2D geometry in image pixels (x right, y down, the
 * viewport's size): for every enabled light a gizmo (a point for a positional light, an arrow for
 * a directional one, the cone of GL_SPOT_CUTOFF around GL_SPOT_DIRECTION for a spot), and, when
 * asked, the vertex normals and the wireframe.
 *
 * Everything is placed with exactly the transforms the lighting uses: each light by `placeLight`
 * (the modelview of its frame at the glLight call), vertices by view x T(transform), normals by
 * the normal matrix with GL_NORMALIZE / GL_RESCALE_NORMAL applied, then the projection and the
 * viewport transform (docs/rasterization.md). Segments are clipped against the near plane in eye space, so a
 * light behind the viewer draws nothing rather than something mirrored.
 */
import { placeLight } from '../lighting';
import type { Mesh } from '../meshes/build';
import type { FilledObject, FilledScene, Vec3 } from '../scene';
import { NO_CONE } from '../scene/schema';
import { add, cross, length, scale, sub, unit } from '../vectors';
import { compose, multiply, normalMatrix, projectionMatrix, rescaleFactor, transformPoint, viewMatrix, type Mat4 } from '../transforms';

export type Point2 = [number, number];

export interface LightGizmo {
  /** the light's index (GL_LIGHTi) */
  light: number;
  kind: 'point' | 'directional' | 'spot';
  /** the light's diffuse color, clamped to [0, 1] */
  color: [number, number, number];
  /** point and spot: where the light is; directional: the arrow's tail. Null when behind the viewer. */
  anchor: Point2 | null;
  /** polylines: the arrow (directional), the cone's rim and sides and its axis (spot) */
  lines: Point2[][];
  /** directional: the arrow's head (on the point looked at), to draw the head at */
  head: Point2 | null;
  /**
   * Where a light outside the image is to be pointed at: a point just inside the image's edge in
   * its direction (null when the anchor is in the image). `behind`: the light is behind the viewer.
   */
  edge: { at: Point2; behind: boolean } | null;
}

const EDGE_INSET = 14;
/**
 * A directional light's arrow: from the point looked at towards the light, this many view distances
 * long (its tail stays on the image down to a fovy of 34 degrees).
 */
export const ARROW_LENGTH = 0.3;

/**
 * The point just inside an image `width` x `height` on the way from its centre towards `toward`
 * (image pixels), or null when `toward` is inside already.
 */
export function edgePoint(toward: Point2, width: number, height: number): Point2 | null {
  const [x, y] = toward;
  if (x >= 0 && x <= width && y >= 0 && y <= height) return null;
  const cx = width / 2, cy = height / 2;
  const dx = x - cx, dy = y - cy;
  const sx = dx === 0 ? Infinity : (cx - EDGE_INSET) / Math.abs(dx);
  const sy = dy === 0 ? Infinity : (cy - EDGE_INSET) / Math.abs(dy);
  const t = Math.max(0, Math.min(sx, sy));
  return [cx + dx * t, cy + dy * t];
}

/** The edge marker of a light at eye-space `p`: its projection off the image, or the side it is on when behind the viewer. */
function edgeOf(p: Vec3, anchor: Point2 | null, scene: FilledScene): LightGizmo['edge'] {
  const { width, height } = scene.viewport;
  if (anchor !== null) {
    const at = edgePoint(anchor, width, height);
    return at === null ? null : { at, behind: false };
  }
  // behind: the side of the view axis it is on (eye x right, eye y up), pushed far out of the image
  const far = 1e6 / Math.max(1e-9, Math.hypot(p[0], p[1]));
  const toward: Point2 = [width / 2 + p[0] * far, height / 2 - p[1] * far];
  const at = edgePoint(p[0] === 0 && p[1] === 0 ? [width / 2, height + 1] : toward, width, height);
  return at === null ? null : { at, behind: true };
}

/** How an image pixel is reached from eye space: the projection, the viewport, and the near plane. */
interface Projector {
  project(p: Vec3): Point2;
  /** eye-space z beyond which (towards the viewer) points are not drawn; +Infinity: none (ortho) */
  nearZ: number;
}

function projector(scene: FilledScene): Projector {
  const P = projectionMatrix(scene);
  const { width, height } = scene.viewport;
  const nearZ = scene.camera.projection === 'ortho' ? Infinity : -scene.camera.near;
  return {
    nearZ,
    project(p) {
      const [x, y, , w] = transformPoint(P, [p[0], p[1], p[2], 1]);
      return [((x / w + 1) * width) / 2, ((1 - y / w) * height) / 2];
    },
  };
}

/** Where eye-space points land on the image (pixels, y down), and their segments clipped at the near plane. */
export function eyeProjector(scene: FilledScene): { segment(a: Vec3, b: Vec3): [Point2, Point2] | null } {
  const pr = projector(scene);
  return {
    segment(a, b) {
      const seg = clipNear(a, b, pr.nearZ);
      return seg === null ? null : [pr.project(seg[0]), pr.project(seg[1])];
    },
  };
}

/** The part of segment a-b in front of the near plane (z <= nearZ), or null. */
function clipNear(a: Vec3, b: Vec3, nearZ: number): [Vec3, Vec3] | null {
  const aIn = a[2] <= nearZ;
  const bIn = b[2] <= nearZ;
  if (aIn && bIn) return [a, b];
  if (!aIn && !bIn) return null;
  const t = (nearZ - a[2]) / (b[2] - a[2]);
  const m: Vec3 = [a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1]), nearZ];
  return aIn ? [a, m] : [m, b];
}

/** A 3D polyline in eye space, clipped and projected: possibly several 2D pieces. */
function projectPolyline(points: Vec3[], pr: Projector): Point2[][] {
  const pieces: Point2[][] = [];
  let current: Point2[] = [];
  for (let n = 0; n + 1 < points.length; n++) {
    const seg = clipNear(points[n] as Vec3, points[n + 1] as Vec3, pr.nearZ);
    if (seg === null) {
      if (current.length > 1) pieces.push(current);
      current = [];
      continue;
    }
    const a = pr.project(seg[0]);
    const b = pr.project(seg[1]);
    if (current.length === 0) current.push(a);
    current.push(b);
    if (seg[1] !== points[n + 1]) {  // clipped at its end: the piece stops here
      pieces.push(current);
      current = [];
    }
  }
  if (current.length > 1) pieces.push(current);
  return pieces;
}


/** Two unit vectors perpendicular to unit `a` and to each other. */
function basis(a: Vec3): [Vec3, Vec3] {
  const helper: Vec3 = Math.abs(a[0]) < 0.9 ? [1, 0, 0] : [0, 1, 0];
  const b1 = unit(cross(a, helper));
  return [b1, cross(a, b1)];
}

/**
 * The cone of a spot light in eye space: apex at the light, axis along its eye-space spot
 * direction, half-angle GL_SPOT_CUTOFF, sides `slant` long. Returns the rim (a closed loop of
 * `segments` points) and the four sides from the apex.
 */
export function spotCone(apex: Vec3, axis: Vec3, cutoffDegrees: number, slant: number, segments = 48):
{ rim: Vec3[]; sides: Vec3[][] } {
  const a = unit(axis);
  const [b1, b2] = basis(a);
  const c = (cutoffDegrees * Math.PI) / 180;
  const centre = add(apex, scale(a, slant * Math.cos(c)));
  const r = slant * Math.sin(c);
  const rim: Vec3[] = [];
  for (let n = 0; n <= segments; n++) {
    const t = (2 * Math.PI * n) / segments;
    rim.push(add(centre, add(scale(b1, r * Math.cos(t)), scale(b2, r * Math.sin(t)))));
  }
  const sides = [0, 1, 2, 3].map((q) => [apex, rim[(q * segments) / 4] as Vec3]);
  return { rim, sides };
}

function rgb01(c: readonly number[]): [number, number, number] {
  const f = (x: number | undefined): number => Math.min(1, Math.max(0, x ?? 0));
  return [f(c[0]), f(c[1]), f(c[2])];
}

/** The distance from eye to center: the scale of the scene as the viewer sees it. */
function viewDistance(scene: FilledScene): number {
  return length(sub(scene.camera.eye, scene.camera.center)) || 1;
}

/** The gizmo of every enabled light of `scene`. */
export function lightGizmos(scene: FilledScene): LightGizmo[] {
  const view = viewMatrix(scene);
  const pr = projector(scene);
  const d = viewDistance(scene);
  const target: Vec3 = [0, 0, -d];  // the point looked at, in eye space
  const out: LightGizmo[] = [];
  scene.lights.forEach((light, i) => {
    if (!light.enabled) return;
    const placed = placeLight(light, view);
    const [x, y, z, w] = placed.position;
    const color = rgb01(light.diffuse);
    if (w === 0) {
      const toLight = length([x, y, z]) > 0 ? unit([x, y, z]) : ([0, 0, 1] as Vec3);
      const tail = add(target, scale(toLight, ARROW_LENGTH * d));
      const pieces = projectPolyline([tail, target], pr);
      const anchor = tail[2] <= pr.nearZ ? pr.project(tail) : null;
      out.push({ light: i, kind: 'directional', color, anchor, lines: pieces,
        head: target[2] <= pr.nearZ ? pr.project(target) : null, edge: edgeOf(tail, anchor, scene) });
      return;
    }
    const p: Vec3 = [x / w, y / w, z / w];
    const anchor = p[2] <= pr.nearZ ? pr.project(p) : null;
    if (light.spot_cutoff === NO_CONE) {
      out.push({ light: i, kind: 'point', color, anchor, lines: [], head: null, edge: edgeOf(p, anchor, scene) });
      return;
    }
    const slant = Math.min(Math.max(0.6 * length(sub(target, p)), 0.2 * d), 1.2 * d);
    const cone = spotCone(p, placed.spot_direction, light.spot_cutoff, slant);
    const axisEnd = add(p, scale(unit(placed.spot_direction), slant));
    const lines = [
      ...projectPolyline(cone.rim, pr),
      ...cone.sides.flatMap((side) => projectPolyline(side, pr)),
      ...projectPolyline([p, axisEnd], pr),
    ];
    out.push({ light: i, kind: 'spot', color, anchor, lines, head: null, edge: edgeOf(p, anchor, scene) });
  });
  return out;
}

/** Eye-space positions of a mesh under `modelview`: (n * 3) float64. */
function eyePositions(mesh: Mesh, modelview: Mat4): Float64Array {
  const out = new Float64Array(mesh.positions.length);
  const m = modelview;
  for (let v = 0; v < mesh.positions.length; v += 3) {
    const px = mesh.positions[v] as number, py = mesh.positions[v + 1] as number, pz = mesh.positions[v + 2] as number;
    out[v] = (m[0] as number) * px + (m[4] as number) * py + (m[8] as number) * pz + (m[12] as number);
    out[v + 1] = (m[1] as number) * px + (m[5] as number) * py + (m[9] as number) * pz + (m[13] as number);
    out[v + 2] = (m[2] as number) * px + (m[6] as number) * py + (m[10] as number) * pz + (m[14] as number);
  }
  return out;
}

/** Segments as a flat list of image pixels: (s * 4) float32, x0 y0 x1 y1 per segment. */
export type Segments = Float32Array;

class SegmentList {
  private data = new Float32Array(1024);
  private n = 0;
  constructor(private readonly pr: Projector) {}

  add(a: Vec3, b: Vec3): void {
    const seg = clipNear(a, b, this.pr.nearZ);
    if (seg === null) return;
    const p = this.pr.project(seg[0]);
    const q = this.pr.project(seg[1]);
    if (this.n + 4 > this.data.length) {
      const grown = new Float32Array(this.data.length * 2);
      grown.set(this.data);
      this.data = grown;
    }
    this.data.set([p[0], p[1], q[0], q[1]], this.n);
    this.n += 4;
  }

  result(): Segments {
    return this.data.slice(0, this.n);
  }
}

function vertex(e: Float64Array, v: number): Vec3 {
  return [e[3 * v] as number, e[3 * v + 1] as number, e[3 * v + 2] as number];
}

/** The objects to draw overlays for, with their mesh and modelview. */
export interface OverlayObject {
  object: FilledObject;
  mesh: Mesh;
}

/**
 * The edges of every triangle of the visible objects (shared edges twice), at most
 * `maxTriangles` triangles in all; `truncated` says whether some were left out.
 */
export function wireframe(scene: FilledScene, objects: OverlayObject[], maxTriangles: number):
{ segments: Segments; truncated: boolean } {
  const view = viewMatrix(scene);
  const list = new SegmentList(projector(scene));
  let budget = maxTriangles;
  let truncated = false;
  for (const { object, mesh } of objects) {
    if (!object.visible) continue;
    const e = eyePositions(mesh, multiply(view, compose(object.transform)));
    const triangles = mesh.indices.length / 3;
    const take = Math.min(triangles, budget);
    if (take < triangles) truncated = true;
    for (let t = 0; t < take; t++) {
      const a = vertex(e, mesh.indices[3 * t] as number);
      const b = vertex(e, mesh.indices[3 * t + 1] as number);
      const c = vertex(e, mesh.indices[3 * t + 2] as number);
      list.add(a, b);
      list.add(b, c);
      list.add(c, a);
    }
    budget -= take;
  }
  return { segments: list.result(), truncated };
}

/**
 * The normal at every vertex of the visible objects as the lighting sees it: the object normal
 * times the normal matrix, then GL_NORMALIZE (unit length) or GL_RESCALE_NORMAL (times f) as the
 * scene says, drawn `size` x its length from the eye-space vertex. At most `maxVertices` in all.
 */
export function vertexNormals(scene: FilledScene, objects: OverlayObject[], maxVertices: number):
{ segments: Segments; truncated: boolean } {
  const view = viewMatrix(scene);
  const list = new SegmentList(projector(scene));
  const size = 0.06 * viewDistance(scene);
  let budget = maxVertices;
  let truncated = false;
  for (const { object, mesh } of objects) {
    if (!object.visible) continue;
    const modelview = multiply(view, compose(object.transform));
    const N = normalMatrix(modelview);
    const f = scene.rescale_normal && !scene.normalize ? rescaleFactor(modelview) : 1;
    const e = eyePositions(mesh, modelview);
    const vertices = mesh.positions.length / 3;
    const take = Math.min(vertices, budget);
    if (take < vertices) truncated = true;
    for (let v = 0; v < take; v++) {
      const nx = mesh.normals[3 * v] as number, ny = mesh.normals[3 * v + 1] as number, nz = mesh.normals[3 * v + 2] as number;
      let n: Vec3 = [
        (N[0] as number) * nx + (N[3] as number) * ny + (N[6] as number) * nz,
        (N[1] as number) * nx + (N[4] as number) * ny + (N[7] as number) * nz,
        (N[2] as number) * nx + (N[5] as number) * ny + (N[8] as number) * nz,
      ];
      if (scene.normalize) n = length(n) > 0 ? unit(n) : n;
      else n = scale(n, f);
      const p = vertex(e, v);
      list.add(p, add(p, scale(n, size)));
    }
    budget -= take;
  }
  return { segments: list.result(), truncated };
}
