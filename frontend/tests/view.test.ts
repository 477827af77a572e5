/** The orbit camera and the overlay's geometry, checked against the transforms the lighting uses. */
import { describe, expect, it } from 'vitest';
import { edgePoint, lightGizmos, spotCone, vertexNormals, wireframe } from '../src/app/gizmos';
import { dolly, orbit, pan } from '../src/app/orbit';
import { placeLight } from '../src/lighting';
import { cube } from '../src/meshes/primitives';
import { parseScene, type FilledScene, type Vec3 } from '../src/scene';
import { projectionMatrix, transformPoint, viewMatrix } from '../src/transforms';

const scene = (extra: Record<string, unknown> = {}): FilledScene => parseScene({ format: 'lightlab-scene/1', ...extra });
const sub = (a: Vec3, b: Vec3): Vec3 => [a[0] - b[0], a[1] - b[1], a[2] - b[2]];
const len = (a: readonly number[]): number => Math.hypot(...a);
const dot = (a: Vec3, b: Vec3): number => a[0] * b[0] + a[1] * b[1] + a[2] * b[2];

/** Where eye-space `p` lands on the image, by the formulas of docs/rasterization.md (row 0 at the top). */
function windowOf(s: FilledScene, p: Vec3): [number, number] {
  const [x, y, , w] = transformPoint(projectionMatrix(s), [p[0], p[1], p[2], 1]);
  return [((x / w + 1) * s.viewport.width) / 2, s.viewport.height - ((y / w + 1) * s.viewport.height) / 2];
}

describe('the orbit camera', () => {
  const s = scene({ camera: { eye: [0, 1, 5], center: [0, 0.5, 0] } });

  it('turns the eye around the centre, keeping the distance and up', () => {
    const turned = orbit(s.camera, 30, 10);
    expect(len(sub(turned.eye, turned.center))).toBeCloseTo(len(sub(s.camera.eye, s.camera.center)), 5);
    expect(turned.center).toEqual(s.camera.center);
    expect(turned.up).toEqual(s.camera.up);
    expect(turned.eye[1]).toBeGreaterThan(s.camera.eye[1]);  // elevation raised it
    const back = orbit(orbit(turned, -30, 0), 0, -10);
    back.eye.forEach((v, n) => { expect(v).toBeCloseTo(s.camera.eye[n] as number, 5); });
  });

  it('stops short of the up axis, so gluLookAt stays defined', () => {
    const top = orbit(s.camera, 0, 500);
    const offset = sub(top.eye, top.center);
    expect(Math.acos(dot(offset, [0, 1, 0]) / len(offset)) * 180 / Math.PI).toBeGreaterThan(0.9);
    expect(() => parseScene({ format: 'lightlab-scene/1', camera: top })).not.toThrow();
  });

  it('zooms: the eye along its line of sight (perspective), the box (ortho)', () => {
    const near = dolly(s.camera, 0.5);
    expect(len(sub(near.eye, near.center))).toBeCloseTo(len(sub(s.camera.eye, s.camera.center)) / 2, 5);
    const o = scene({ camera: { projection: 'ortho', left: -2, right: 4, bottom: -1, top: 1 } }).camera;
    expect(dolly(o, 0.5)).toMatchObject({ left: -0.5, right: 2.5, bottom: -0.5, top: 0.5, eye: o.eye });
  });

  it('pans eye and centre together by the pixels dragged', () => {
    const moved = pan(s.camera, 100, 0, 512);
    const shift = sub(moved.center, s.camera.center);
    expect(sub(moved.eye, s.camera.eye).map((v, n) => v - (shift[n] as number)).every((v) => Math.abs(v) < 1e-5)).toBe(true);
    expect(shift[0]).toBeLessThan(0);  // the scene follows the pointer to the right: the camera goes left
    // the centre moved by 100 pixels' worth at its depth
    const d = len(sub(s.camera.center, s.camera.eye));
    expect(len(shift)).toBeCloseTo((100 * 2 * d * Math.tan((45 * Math.PI) / 360)) / 512, 4);
  });

  it('never moves an eye-frame light relative to the viewer, and keeps a world light in the world', () => {
    const lights = [{ frame: 'eye', position: [1, 1, 1, 1] }, { frame: 'world', position: [1, 1, 1, 1] }];
    const before = scene({ camera: s.camera, lights });
    const after = scene({ camera: orbit(pan(dolly(s.camera, 0.7), 40, -20, 512), 50, 20), lights });
    const eye0 = placeLight(before.lights[0] as FilledScene['lights'][number], viewMatrix(before)).position;
    const eye1 = placeLight(after.lights[0] as FilledScene['lights'][number], viewMatrix(after)).position;
    expect(eye1).toEqual(eye0);
    const world0 = placeLight(before.lights[1] as FilledScene['lights'][number], viewMatrix(before)).position;
    const world1 = placeLight(after.lights[1] as FilledScene['lights'][number], viewMatrix(after)).position;
    expect(len(sub(world1.slice(0, 3) as Vec3, world0.slice(0, 3) as Vec3))).toBeGreaterThan(0.1);
  });
});

describe('the light gizmos', () => {
  it('put a point light where the lighting puts it, in every frame', () => {
    for (const frame of ['world', 'eye', 'model'] as const) {
      const s = scene({ camera: { eye: [1, 2, 6] }, lights: [{ frame, position: [0.1, 0.2, -1, 1],
        transform: frame === 'model' ? [{ rotate: [40, 0, 1, 0] }, { translate: [0.2, 0, 0] }] : [] }] });
      const [g] = lightGizmos(s);
      const p = placeLight(s.lights[0] as FilledScene['lights'][number], viewMatrix(s)).position;
      const expected = windowOf(s, [p[0], p[1], p[2]]);
      expect(g?.kind).toBe('point');
      expect(g?.anchor?.[0]).toBeCloseTo(expected[0], 6);
      expect(g?.anchor?.[1]).toBeCloseTo(expected[1], 6);
      expect(g?.edge).toBeNull();
    }
  });

  it('divide by w and skip disabled lights', () => {
    const s = scene({ lights: [{ position: [1, 1, 1, 2] }, { enabled: false, position: [0, 0, 1, 1] }] });
    const gizmos = lightGizmos(s);
    expect(gizmos).toHaveLength(1);
    const p = placeLight(s.lights[0] as FilledScene['lights'][number], viewMatrix(s)).position;
    const expected = windowOf(s, [p[0] / 2, p[1] / 2, p[2] / 2]);
    expect(gizmos[0]?.anchor?.[0]).toBeCloseTo(expected[0], 6);
  });

  it('draw a directional light as an arrow onto the point looked at', () => {
    const s = scene({ lights: [{ position: [1, 0, 0, 0] }] });
    const [g] = lightGizmos(s);
    expect(g?.kind).toBe('directional');
    expect(g?.head?.[0]).toBeCloseTo(256, 6);  // the centre of the image
    expect(g?.head?.[1]).toBeCloseTo(256, 6);
    expect(g?.anchor?.[0]).toBeGreaterThan(256);  // it comes from +x
    expect(g?.edge).toBeNull();
    // a narrow view: the arrow's tail is off the image, and a marker at the edge points at it
    const narrow = scene({ camera: { fovy: 15 }, lights: [{ position: [1, 0, 0, 0] }] });
    const [off] = lightGizmos(narrow);
    expect(off?.anchor?.[0]).toBeGreaterThan(512);
    expect(off?.edge?.behind).toBe(false);
    expect(off?.edge?.at[0]).toBeLessThan(512);
  });

  it('draw a spot light\'s cone of the real cutoff around the real direction', () => {
    const apex: Vec3 = [0, 1, -3];
    const axis: Vec3 = [0, -1, 0];
    for (const cutoff of [5, 30, 60, 90]) {
      const { rim, sides } = spotCone(apex, axis, cutoff, 2);
      for (const q of rim) {
        const v = sub(q, apex);
        expect(len(v)).toBeCloseTo(2, 9);
        expect(Math.acos(dot(v, axis) / len(v)) * 180 / Math.PI).toBeCloseTo(cutoff, 6);
      }
      expect(sides).toHaveLength(4);
    }
    const s = scene({ lights: [{ position: [0, 2, 0, 1], spot_cutoff: 25, spot_direction: [0, -1, 0] }] });
    const [g] = lightGizmos(s);
    expect(g?.kind).toBe('spot');
    expect(g?.lines.length).toBeGreaterThanOrEqual(6);  // rim, four sides, the axis
  });

  it('point at a light off the image, or behind the viewer, from the edge', () => {
    expect(edgePoint([100, 100], 512, 512)).toBeNull();
    const e = edgePoint([1000, 256], 512, 512);
    expect(e?.[0]).toBeCloseTo(512 - 14, 6);
    expect(e?.[1]).toBeCloseTo(256, 6);
    const behind = lightGizmos(scene({ lights: [{ frame: 'eye', position: [0, 1, 2, 1] }] }))[0];
    expect(behind?.anchor).toBeNull();
    expect(behind?.edge?.behind).toBe(true);
    expect(behind?.edge?.at[1]).toBeLessThan(256);  // above the view axis: the top edge
  });
});

describe('normals and wireframe', () => {
  const mesh = cube(1);
  const s = (extra: Record<string, unknown>): FilledScene => scene({ objects: [{ mesh: { primitive: 'cube' }, transform: [{ scale: [2, 2, 2] }] }], ...extra });

  it('the wireframe is every triangle\'s three edges, at most so many triangles', () => {
    const obj = s({}).objects[0] as FilledScene['objects'][number];
    expect(wireframe(s({}), [{ object: obj, mesh }], 1000).segments.length).toBe(12 * 3 * 4);
    const few = wireframe(s({}), [{ object: obj, mesh }], 5);
    expect(few.truncated).toBe(true);
    expect(few.segments.length).toBe(5 * 3 * 4);
  });

  it('normals are drawn as the lighting uses them: scaled by the modelview unless GL_NORMALIZE', () => {
    const lengths = (sc: FilledScene): number[] => {
      const seg = vertexNormals(sc, [{ object: sc.objects[0] as FilledScene['objects'][number], mesh }], 1000).segments;
      const out: number[] = [];
      for (let n = 0; n < seg.length; n += 4) out.push(Math.hypot((seg[n + 2] as number) - (seg[n] as number), (seg[n + 3] as number) - (seg[n + 1] as number)));
      return out;
    };
    const plain = lengths(s({}));
    const normalized = lengths(s({ normalize: true }));
    // a scale of 2 makes the inverse-transpose shrink normals to 1/2: GL_NORMALIZE doubles them back
    const ratio = normalized.reduce((a, b) => a + b, 0) / plain.reduce((a, b) => a + b, 0);
    expect(ratio).toBeGreaterThan(1.8);
    expect(ratio).toBeLessThan(2.2);
  });
});
