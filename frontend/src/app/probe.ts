/**
 * The lighting equation at one vertex, term by term: which vertex a click lands on (`pick`), and
 * every number of its color (`explain`), from the TypeScript mirror of the shaders
 * (lighting/equation.ts), which the tests hold to the Python reference.
 *
 * `pick` finds the triangle the image shows at a pixel as the pipeline would: the front-most
 * under GL_DEPTH_TEST (else the last drawn), with culled faces left out, and takes its vertex
 * nearest to the click; the triangle's facing (window-space winding and glFrontFace) says which
 * material lights it under GL_LIGHT_MODEL_TWO_SIDE.
 */
import {
  ambientTerm, attenuation, colorMaterialMode, diffuseTerm, dot, halfVector, lightPoint, materialOfSide,
  materialTerms, placeLight, specularTerm, spotEffect, unit, vertexToLight, type EyeLight, type MaterialTerms, type Side,
} from '../lighting';
import type { FilledScene, RGBA, Vec3 } from '../scene';
import { NO_CONE } from '../scene/schema';
import {
  compose, multiply, normalMatrix, projectionMatrix, rescaleFactor, transformPoint, viewMatrix, type Mat4,
} from '../transforms';
import { add, scale } from '../vectors';
import type { OverlayObject } from './gizmos';

export interface Picked {
  /** the object, the triangle of its mesh and the vertex (index into the mesh's vertices) */
  object: number;
  triangle: number;
  vertex: number;
  /** the triangle's facing on screen (its winding and glFrontFace) */
  facing: Side;
  /** where the vertex is on the image (pixels, y down), and the window depth under the click */
  at: [number, number];
  depth: number;
  /** the triangle's last vertex, whose color GL_FLAT gives the whole triangle */
  provoking: number;
}

interface Projected {
  /** image pixels, y down */
  x: Float64Array;
  y: Float64Array;
  /** window depth z_w */
  z: Float64Array;
  /** (n * 4) clip coordinates, for a triangle the near or far plane cuts */
  clip: Float64Array;
  /** whether the vertex is inside the near and far planes (-w <= z <= w) */
  inside: Uint8Array;
}

function modelviewOf(scene: FilledScene, object: OverlayObject): Mat4 {
  return multiply(viewMatrix(scene), compose(object.object.transform));
}

function project(scene: FilledScene, o: OverlayObject): Projected {
  const mvp = multiply(projectionMatrix(scene), modelviewOf(scene, o));
  const n = o.mesh.positions.length / 3;
  const { width, height } = scene.viewport;
  const out: Projected = { x: new Float64Array(n), y: new Float64Array(n), z: new Float64Array(n),
    clip: new Float64Array(4 * n), inside: new Uint8Array(n) };
  for (let v = 0; v < n; v++) {
    const p = o.mesh.positions;
    const c = transformPoint(mvp, [p[3 * v] as number, p[3 * v + 1] as number, p[3 * v + 2] as number, 1]);
    const [cx, cy, cz, cw] = c;
    out.clip.set(c, 4 * v);
    out.inside[v] = cz >= -cw && cz <= cw && cw > 0 ? 1 : 0;
    out.x[v] = ((cx / cw + 1) * width) / 2;
    out.y[v] = height - ((cy / cw + 1) * height) / 2;
    out.z[v] = (cz / cw + 1) / 2;
  }
  return out;
}

type Clip = [number, number, number, number];
type Window = [number, number, number];

/**
 * The part of a triangle (clip coordinates) between the near and far planes, in window coordinates
 * (x, y down, z_w): a polygon of up to 5 corners, empty when none of it is there.
 */
function clippedPolygon(corners: Clip[], width: number, height: number): Window[] {
  let poly = corners;
  // near: z + w >= 0; far: w - z >= 0 (as the reference's clip_near_far)
  for (const side of [1, -1]) {
    const next: Clip[] = [];
    poly.forEach((a, n) => {
      const b = poly[(n + 1) % poly.length] as Clip;
      const da = a[3] + side * a[2];
      const db = b[3] + side * b[2];
      if (da >= 0) next.push(a);
      if ((da >= 0) !== (db >= 0)) {
        const t = da / (da - db);
        next.push([0, 1, 2, 3].map((i) => (a[i] as number) + t * ((b[i] as number) - (a[i] as number))) as Clip);
      }
    });
    poly = next;
    if (poly.length === 0) return [];
  }
  return poly.map(([cx, cy, cz, cw]) => [((cx / cw + 1) * width) / 2, height - ((cy / cw + 1) * height) / 2, (cz / cw + 1) / 2]);
}

/** The window depth at (x, y) of triangle a, b, c (window coordinates), or null when (x, y) is outside it. */
function depthAt(a: Window, b: Window, c: Window, x: number, y: number): number | null {
  const d = (b[1] - c[1]) * (a[0] - c[0]) + (c[0] - b[0]) * (a[1] - c[1]);
  if (d === 0) return null;
  const wa = ((b[1] - c[1]) * (x - c[0]) + (c[0] - b[0]) * (y - c[1])) / d;
  const wb = ((c[1] - a[1]) * (x - c[0]) + (a[0] - c[0]) * (y - c[1])) / d;
  const wc = 1 - wa - wb;
  if (wa < 0 || wb < 0 || wc < 0) return null;
  return wa * a[2] + wb * b[2] + wc * c[2];
}

/** The triangle, vertex and facing the image shows at (x, y) (image pixels, y down), or null for none. */
export function pick(scene: FilledScene, objects: readonly OverlayObject[], x: number, y: number): Picked | null {
  let best: Picked | null = null;
  let bestOrder = -1;
  let order = 0;
  const { width, height } = scene.viewport;
  for (const o of objects) {
    const k = scene.objects.indexOf(o.object);
    if (!o.object.visible || k < 0) continue;
    const pr = project(scene, o);
    const idx = o.mesh.indices;
    const at = (v: number): Window => [pr.x[v] as number, pr.y[v] as number, pr.z[v] as number];
    const clipOf = (v: number): Clip => [...pr.clip.subarray(4 * v, 4 * v + 4)] as Clip;
    for (let t = 0; t < idx.length / 3; t++, order++) {
      const a = idx[3 * t] as number, b = idx[3 * t + 1] as number, c = idx[3 * t + 2] as number;
      const whole = pr.inside[a] === 1 && pr.inside[b] === 1 && pr.inside[c] === 1;
      // a triangle the near or far plane cuts: its visible part, fanned into triangles
      const polygon = whole ? [at(a), at(b), at(c)] : clippedPolygon([clipOf(a), clipOf(b), clipOf(c)], width, height);
      if (polygon.length < 3) continue;
      const [p0, p1, p2] = polygon as [Window, Window, Window];
      // signed area with y up (the window's): counter-clockwise is positive
      const area = (p1[0] - p0[0]) * (p0[1] - p2[1]) - (p2[0] - p0[0]) * (p0[1] - p1[1]);
      if (area === 0) continue;
      const facing: Side = (scene.front_face === 'ccw') === (area > 0) ? 'front' : 'back';
      if (scene.cull_face === 'front_and_back' || (scene.cull_face === 'back' && facing === 'back')
        || (scene.cull_face === 'front' && facing === 'front')) continue;
      let z: number | null = null;
      for (let f = 1; f + 1 < polygon.length && z === null; f++) {
        z = depthAt(p0, polygon[f] as Window, polygon[f + 1] as Window, x, y);
      }
      if (z === null) continue;
      const wins = best === null || (scene.depth_test ? z < best.depth : order > bestOrder);
      if (!wins) continue;
      // the nearest of its corners that are on the image (a corner behind the viewer has no place there)
      const corners = [a, b, c].filter((v) => pr.inside[v] === 1 || (pr.clip[4 * v + 3] as number) > 0);
      const nearest = (corners.length > 0 ? corners : [a, b, c]).reduce((m, v) => (Math.hypot((pr.x[v] as number) - x,
        (pr.y[v] as number) - y) < Math.hypot((pr.x[m] as number) - x, (pr.y[m] as number) - y) ? v : m));
      best = { object: k, triangle: t, vertex: nearest, facing, at: [pr.x[nearest] as number, pr.y[nearest] as number],
        depth: z, provoking: c };
      bestOrder = order;
    }
  }
  return best;
}

export interface LightShare {
  light: number;
  eye: EyeLight;
  /** unit vector to the light, and the distance (null: directional) */
  L: Vec3;
  d: number | null;
  attenuation: number;
  spot: { on: boolean; t: number | null; cosCutoff: number; inside: boolean; factor: number };
  h: Vec3;
  nDotL: number;
  nDotH: number;
  ambient: Vec3;
  diffuse: Vec3;
  specular: Vec3;
  /** att * spot * (ambient + diffuse + specular) */
  total: Vec3;
}

export interface Explanation {
  picked: Picked;
  /** the vertex's eye position and its normal as lit (after the normal mode; negated for a back face lit two-sided) */
  P: Vec3;
  n: Vec3;
  /** the unit vector to the viewer */
  V: Vec3;
  side: Side;
  /** why that side */
  sideWhy: string;
  material: MaterialTerms;
  /** the vertex color (its own, or the object's glColor) and what color material made of it */
  vertexColor: RGBA;
  colorMaterial: string | null;
  lighting: boolean;
  emission: Vec3;
  globalAmbient: Vec3;
  lights: LightShare[];
  /** the sum before clamping, the primary and secondary colors after, the final color and its 8-bit value */
  sum: Vec3;
  primary: RGBA;
  secondary: Vec3;
  color: Vec3;
  bytes: [number, number, number];
}

const clamp01 = (x: number): number => Math.min(Math.max(x, 0), 1);

/** round(clamp(c) * 255), ties to even, as the framebuffer stores a channel. */
export function to8bit(c: number): number {
  const x = clamp01(c) * 255;
  let k = Math.round(x);
  if (k - x === 0.5 && k % 2 === 1) k -= 1;
  return k;
}

/** Every number of the color of the picked vertex. */
export function explain(scene: FilledScene, o: OverlayObject, picked: Picked): Explanation {
  const obj = o.object;
  const mv = modelviewOf(scene, o);
  const v = picked.vertex;
  const p = o.mesh.positions;
  const e = transformPoint(mv, [p[3 * v] as number, p[3 * v + 1] as number, p[3 * v + 2] as number, 1]);
  const P: Vec3 = [e[0] / e[3], e[1] / e[3], e[2] / e[3]];
  const N = normalMatrix(mv);
  const on = o.mesh.normals;
  const nx = on[3 * v] as number, ny = on[3 * v + 1] as number, nz = on[3 * v + 2] as number;
  let n: Vec3 = [
    (N[0] as number) * nx + (N[3] as number) * ny + (N[6] as number) * nz,
    (N[1] as number) * nx + (N[4] as number) * ny + (N[7] as number) * nz,
    (N[2] as number) * nx + (N[5] as number) * ny + (N[8] as number) * nz,
  ];
  if (scene.normalize) n = unit(n);
  else if (scene.rescale_normal) n = scale(n, rescaleFactor(mv));
  const twoSided = scene.light_model.two_side && scene.lighting;
  const side: Side = twoSided && picked.facing === 'back' ? 'back' : 'front';
  const sideWhy = !scene.lighting ? 'GL_LIGHTING is off: the vertex color is used as it is'
    : twoSided ? `the triangle is ${picked.facing}-facing (its winding on screen and glFrontFace(${scene.front_face === 'ccw'
      ? 'GL_CCW' : 'GL_CW'})), and GL_LIGHT_MODEL_TWO_SIDE is on: the ${side === 'back'
      ? 'GL_BACK material and the negated normal' : 'front material'}`
      : `GL_LIGHT_MODEL_TWO_SIDE is off: the front material, whichever way the triangle faces (it faces ${picked.facing})`;
  if (side === 'back') n = [-n[0], -n[1], -n[2]];
  const c = o.mesh.colors;
  const vertexColor: RGBA = c !== null ? [c[4 * v] as number, c[4 * v + 1] as number, c[4 * v + 2] as number, c[4 * v + 3] as number]
    : [...obj.color];
  const mode = colorMaterialMode(scene.color_material, side);
  const material = materialTerms(materialOfSide(obj.material, side), mode, vertexColor);
  const view = viewMatrix(scene);
  const lights = scene.lights.flatMap((light, i) => (light.enabled ? [{ i, eye: placeLight(light, view) }] : []));
  const lm = scene.light_model;
  const emission: Vec3 = [material.emission[0], material.emission[1], material.emission[2]];
  const globalAmbient: Vec3 = [material.ambient[0] * lm.ambient[0], material.ambient[1] * lm.ambient[1],
    material.ambient[2] * lm.ambient[2]];
  const shares: LightShare[] = lights.map(({ i, eye }) => {
    const { L, d } = vertexToLight(eye, P);
    const att = attenuation(eye, d);
    const spotOn = eye.spot_cutoff !== NO_CONE;
    const t = spotOn ? dot([-L[0], -L[1], -L[2]], eye.spot_direction) : null;
    const factor = spotEffect(eye, L);
    const h = halfVector(L, P, lm.local_viewer);
    const nDotL = dot(n, L);
    const nDotH = dot(n, h);
    const ambient = ambientTerm(material, eye);
    const diffuse = diffuseTerm(nDotL, material, eye);
    const specular = specularTerm(nDotL, nDotH, material, eye);
    return { light: i, eye, L, d, attenuation: att,
      spot: { on: spotOn, t, cosCutoff: eye.spot_cos_cutoff, inside: t === null || t > eye.spot_cos_cutoff, factor },
      h, nDotL, nDotH, ambient, diffuse, specular, total: scale(add(add(ambient, diffuse), specular), att * factor) };
  });
  const lit = scene.lighting
    ? lightPoint(P, n, material, lights.map((l) => l.eye), lm)
    : { primary: vertexColor.map(clamp01) as RGBA, secondary: [0, 0, 0] as Vec3 };
  const sum = shares.reduce((acc, s) => add(acc, s.total), add(emission, globalAmbient));
  const color: Vec3 = [clamp01(lit.primary[0] + lit.secondary[0]), clamp01(lit.primary[1] + lit.secondary[1]),
    clamp01(lit.primary[2] + lit.secondary[2])];
  return {
    picked, P, n, V: scene.light_model.local_viewer ? unit([-P[0], -P[1], -P[2]]) : [0, 0, 1], side, sideWhy, material,
    vertexColor, colorMaterial: mode, lighting: scene.lighting, emission, globalAmbient, lights: shares, sum,
    primary: lit.primary, secondary: lit.secondary, color, bytes: [to8bit(color[0]), to8bit(color[1]), to8bit(color[2])],
  };
}
