/**
 * Matrices of the fixed-function pipeline, built exactly as the OpenGL calls build them
 * (backend: transforms.py), in float64 (gl-matrix over Float64Array; uploaded as float32 uniforms).
 *
 * gl-matrix stores matrices column-major: element (row r, column c) is m[c * 4 + r]. The column-vector
 * convention holds (p_eye = M p), so `glTranslate` and friends post-multiply: M = M x T.
 */
import { mat4 } from 'gl-matrix';
import type { FilledLight, FilledScene, TransformOp, Vec3 } from './scene';

export type Mat4 = Float64Array;
export type Mat3 = Float64Array;

export function identity(): Mat4 {
  return mat4.identity(new Float64Array(16)) as Mat4;
}

/** A x B. */
export function multiply(a: Mat4, b: Mat4): Mat4 {
  return mat4.multiply(new Float64Array(16), a, b) as Mat4;
}

/** A matrix from its rows (as transforms.py writes them). */
function fromRows(rows: readonly (readonly number[])[]): Mat4 {
  const m = new Float64Array(16);
  rows.forEach((row, r) => { row.forEach((v, c) => (m[c * 4 + r] = v)); });
  return m;
}

export function translate(x: number, y: number, z: number): Mat4 {
  return fromRows([[1, 0, 0, x], [0, 1, 0, y], [0, 0, 1, z], [0, 0, 0, 1]]);
}

/** glRotatef: rotation by `angleDegrees` counter-clockwise about the (normalized) axis. */
export function rotate(angleDegrees: number, x: number, y: number, z: number): Mat4 {
  const len = Math.sqrt(x * x + y * y + z * z);
  const [ux, uy, uz] = [x / len, y / len, z / len];
  const a = angleDegrees * (Math.PI / 180);
  const c = Math.cos(a), s = Math.sin(a);
  return fromRows([
    [ux * ux * (1 - c) + c, ux * uy * (1 - c) - uz * s, ux * uz * (1 - c) + uy * s, 0],
    [uy * ux * (1 - c) + uz * s, uy * uy * (1 - c) + c, uy * uz * (1 - c) - ux * s, 0],
    [ux * uz * (1 - c) - uy * s, uy * uz * (1 - c) + ux * s, uz * uz * (1 - c) + c, 0],
    [0, 0, 0, 1],
  ]);
}

export function scale(x: number, y: number, z: number): Mat4 {
  return fromRows([[x, 0, 0, 0], [0, y, 0, 0], [0, 0, z, 0], [0, 0, 0, 1]]);
}

/** T(transform): the ops applied in array order, each post-multiplying (the last acts first). */
export function compose(ops: readonly TransformOp[]): Mat4 {
  let m = identity();
  for (const op of ops) {
    if ('translate' in op) m = multiply(m, translate(...op.translate));
    else if ('rotate' in op) m = multiply(m, rotate(...op.rotate));
    else m = multiply(m, scale(...op.scale));
  }
  return m;
}

function sub(a: Vec3, b: Vec3): Vec3 {
  return [a[0] - b[0], a[1] - b[1], a[2] - b[2]];
}
function cross(a: Vec3, b: Vec3): Vec3 {
  return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]];
}
function normalized(v: Vec3): Vec3 {
  const len = Math.sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
  return [v[0] / len, v[1] / len, v[2] / len];
}

/** gluLookAt(eye, center, up). */
export function lookAt(eye: Vec3, center: Vec3, up: Vec3): Mat4 {
  const f = normalized(sub(center, eye));
  const s = normalized(cross(f, up));
  const u = cross(s, f);
  const m = fromRows([[...s, 0], [...u, 0], [-f[0], -f[1], -f[2], 0], [0, 0, 0, 1]]);
  return multiply(m, translate(-eye[0], -eye[1], -eye[2]));
}

/** gluPerspective. */
export function perspective(fovyDegrees: number, aspect: number, near: number, far: number): Mat4 {
  const f = 1 / Math.tan((fovyDegrees * (Math.PI / 180)) / 2);
  return fromRows([
    [f / aspect, 0, 0, 0],
    [0, f, 0, 0],
    [0, 0, (far + near) / (near - far), (2 * far * near) / (near - far)],
    [0, 0, -1, 0],
  ]);
}

/** glOrtho. */
export function ortho(left: number, right: number, bottom: number, top: number, near: number, far: number): Mat4 {
  return fromRows([
    [2 / (right - left), 0, 0, -(right + left) / (right - left)],
    [0, 2 / (top - bottom), 0, -(top + bottom) / (top - bottom)],
    [0, 0, -2 / (far - near), -(far + near) / (far - near)],
    [0, 0, 0, 1],
  ]);
}

export function projectionMatrix(scene: FilledScene): Mat4 {
  const cam = scene.camera;
  if (cam.projection === 'ortho') return ortho(cam.left, cam.right, cam.bottom, cam.top, cam.near, cam.far);
  return perspective(cam.fovy, scene.viewport.width / scene.viewport.height, cam.near, cam.far);
}

export function viewMatrix(scene: FilledScene): Mat4 {
  return lookAt(scene.camera.eye, scene.camera.center, scene.camera.up);
}

/** The inverse, or the identity for a singular matrix (what Mesa's matrix code falls back to). */
export function inverseOrIdentity(m: Mat4): Mat4 {
  const inv = mat4.invert(new Float64Array(16), m) as Mat4 | null;
  if (inv === null || !inv.every(Number.isFinite)) return identity();
  return inv;
}

/** (3x3, column-major) the inverse-transpose of the modelview's upper 3x3, which carries normals to eye space. */
export function normalMatrix(modelview: Mat4): Mat3 {
  const inv = inverseOrIdentity(modelview);
  const out = new Float64Array(9);
  // out(r, c) = inv(c, r) for r, c < 3
  for (let r = 0; r < 3; r++) for (let c = 0; c < 3; c++) out[c * 3 + r] = inv[r * 4 + c] as number;
  return out;
}

/** GL_RESCALE_NORMAL's f = 1 / sqrt(m31^2 + m32^2 + m33^2), m the inverse modelview (1-based: its third row). */
export function rescaleFactor(modelview: Mat4): number {
  const inv = inverseOrIdentity(modelview);
  const [a, b, c] = [inv[2] as number, inv[6] as number, inv[10] as number];
  return 1 / Math.sqrt(a * a + b * b + c * c);
}

/** The modelview current when glLightfv(GL_POSITION / GL_SPOT_DIRECTION) is called. */
export function lightFrameMatrix(light: FilledLight, view: Mat4): Mat4 {
  if (light.frame === 'eye') return identity();
  if (light.frame === 'world') return view;
  return multiply(view, compose(light.transform));
}

/** M x (x, y, z, w). */
export function transformPoint(m: Mat4, p: readonly [number, number, number, number]): [number, number, number, number] {
  const out: [number, number, number, number] = [0, 0, 0, 0];
  for (let r = 0; r < 4; r++) {
    out[r] = (m[r] as number) * p[0] + (m[4 + r] as number) * p[1] + (m[8 + r] as number) * p[2]
      + (m[12 + r] as number) * p[3];
  }
  return out;
}

/** The upper 3x3 of M times (x, y, z). */
export function transformDirection(m: Mat4, d: Vec3): Vec3 {
  const out: Vec3 = [0, 0, 0];
  for (let r = 0; r < 3; r++) {
    out[r] = (m[r] as number) * d[0] + (m[4 + r] as number) * d[1] + (m[8 + r] as number) * d[2];
  }
  return out;
}
