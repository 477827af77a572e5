import { describe, expect, it } from 'vitest';
import {
  ambientTerm, attenuation, colorMaterialMode, diffuseTerm, halfVector, lightPoint, materialOfSide, materialTerms,
  placeLights, sceneColor, specularTerm, spotEffect, vertexToLight, dot, type EyeLight, type MaterialTerms,
} from '../src/lighting';
import { parseScene, type FilledLightModel, type RGBA, type Vec3 } from '../src/scene';
import {
  compose, normalMatrix, projectionMatrix, rescaleFactor, viewMatrix, multiply, type Mat4,
} from '../src/transforms';
import { readVectors } from './vectors';

const EPS = 1e-12;

/** max |a - b| / max(1, |b|) over nested arrays of numbers (null matches null). */
function diff(a: unknown, b: unknown): number {
  if (a === null || b === null) return a === b ? 0 : Infinity;
  if (typeof a === 'number' && typeof b === 'number') return a === b ? 0 : Math.abs(a - b) / Math.max(1, Math.abs(b));
  const xs = Array.from(a as ArrayLike<unknown>);
  const ys = Array.from(b as ArrayLike<unknown>);
  if (xs.length !== ys.length) return Infinity;
  return xs.reduce<number>((worst, x, i) => Math.max(worst, diff(x, ys[i])), 0);
}

/** A 4x4 matrix as rows (the vectors hold numpy's row-major matrices). */
function rows(m: Mat4 | Float64Array, n = 4): number[][] {
  return Array.from({ length: n }, (_, r) => Array.from({ length: n }, (_, c) => m[c * n + r] as number));
}

const LIGHT: EyeLight = {
  position: [0, 0, 1, 0], spot_direction: [0, 0, -1], ambient: [0, 0, 0, 1], diffuse: [1, 1, 1, 1],
  specular: [1, 1, 1, 1], constant_attenuation: 1, linear_attenuation: 0, quadratic_attenuation: 0,
  spot_cutoff: 180, spot_exponent: 0, spot_cos_cutoff: -1,
};
const MATERIAL: MaterialTerms = {
  emission: [0, 0, 0, 1], ambient: [0.2, 0.2, 0.2, 1], diffuse: [0.8, 0.8, 0.8, 1], specular: [0, 0, 0, 1],
  shininess: 0,
};
const LIGHT_MODEL: FilledLightModel = {
  ambient: [0.2, 0.2, 0.2, 1], local_viewer: false, two_side: false, color_control: 'single_color',
};

describe('the terms, worked by hand', () => {
  it('vertexToLight: directional and positional (with w != 1)', () => {
    expect(vertexToLight({ ...LIGHT, position: [0, 3, 4, 0] }, [9, 9, 9])).toEqual({ L: [0, 0.6, 0.8], d: null });
    const { L, d } = vertexToLight({ ...LIGHT, position: [2, 0, 0, 2] }, [1, 0, -2]);
    expect(L).toEqual([0, 0, 1]);
    expect(d).toBe(2);
  });

  it('attenuation: 1 / (kc + kl d + kq d^2), 1 when directional', () => {
    const light = { ...LIGHT, constant_attenuation: 1, linear_attenuation: 0.5, quadratic_attenuation: 0.25 };
    expect(attenuation(light, 2)).toBeCloseTo(1 / 3, 15);
    expect(attenuation(light, null)).toBe(1);
  });

  it('spotEffect: inside the cone t^exponent, outside 0, on the float32 cosine edge 0', () => {
    const spot = { ...LIGHT, spot_cutoff: 60, spot_exponent: 2, spot_cos_cutoff: Math.fround(0.5) };
    expect(spotEffect(spot, [0, 0, 1])).toBe(1);
    expect(spotEffect(spot, [-Math.SQRT1_2, 0, Math.SQRT1_2])).toBeCloseTo(0.5, 15);
    expect(spotEffect(spot, [-1, 0, 0])).toBe(0);
    expect(spotEffect({ ...spot, spot_cos_cutoff: 1 }, [0, 0, 1])).toBe(0); // cutoff 0 lights nothing
    expect(spotEffect({ ...spot, spot_exponent: 0 }, [-0.6, 0, 0.8])).toBe(1);
    expect(spotEffect(LIGHT, [1, 0, 0])).toBe(1); // cutoff 180: no spot
  });

  it('halfVector: toward +z, or toward the eye with a local viewer', () => {
    const h = halfVector([1, 0, 0], [0, 0, -5], false);
    expect(h[0]).toBeCloseTo(Math.SQRT1_2, 15);
    expect(h[1]).toBe(0);
    expect(h[2]).toBe(h[0]);
    expect(halfVector([0, 0, 1], [0, 0, -5], true)).toEqual([0, 0, 1]);
    expect(halfVector([0, 0, -1], [0, 0, -5], false)).toEqual([0, 0, 0]); // zero stays zero, no NaN
  });

  it('ambient, diffuse and specular terms', () => {
    const light = { ...LIGHT, ambient: [0.5, 0.25, 1, 1] as RGBA };
    expect(ambientTerm(MATERIAL, light)).toEqual([0.1, 0.05, 0.2]);
    expect(diffuseTerm(0.5, MATERIAL, LIGHT)).toEqual([0.4, 0.4, 0.4]);
    expect(diffuseTerm(-0.5, MATERIAL, LIGHT)).toEqual([0, 0, 0]);
    const shiny = { ...MATERIAL, specular: [1, 0.5, 0, 1] as RGBA };
    expect(specularTerm(0.3, 0.1, shiny, LIGHT)).toEqual([1, 0.5, 0]); // s = 0: the factor is f
    expect(specularTerm(0, 1, shiny, LIGHT)).toEqual([0, 0, 0]); // f = 0 where n . L <= 0
    const s10 = specularTerm(0.3, 0.5, { ...shiny, shininess: 10 }, LIGHT);
    expect(s10[0]).toBeCloseTo(Math.pow(0.5, 10), 15);
    expect(specularTerm(0.3, -0.5, { ...shiny, shininess: 10 }, LIGHT)).toEqual([0, 0, 0]);
  });

  it('sceneColor: e_cm + a_cm * a_cs', () => {
    expect(sceneColor({ ...MATERIAL, emission: [0.1, 0, 0, 1] }, LIGHT_MODEL)).toEqual([0.1 + 0.04000000000000001, 0.04000000000000001, 0.04000000000000001]);
  });

  it('lightPoint: the default light on the default material, head on: 0.04 + 0.8', () => {
    const { primary, secondary } = lightPoint([0, 0, -5], [0, 0, 1], MATERIAL, [LIGHT], LIGHT_MODEL);
    expect(primary[0]).toBeCloseTo(0.84, 15);
    expect(primary[3]).toBe(1);
    expect(secondary).toEqual([0, 0, 0]);
  });

  it('lightPoint: separate specular goes to the secondary color; everything is clamped', () => {
    const mat = { ...MATERIAL, specular: [1, 1, 1, 1] as RGBA, diffuse: [2, 0.5, -1, 3] as RGBA };
    const lm = { ...LIGHT_MODEL, color_control: 'separate_specular_color' as const };
    const { primary, secondary } = lightPoint([0, 0, -5], [0, 0, 1], mat, [LIGHT], lm);
    // red 0.04 + 2, green 0.04 + 0.5, blue 0.04 - 1, alpha 3: clamped to [0, 1]
    expect(primary).toEqual([1, 0.54, 0, 1]);
    expect(secondary).toEqual([1, 1, 1]);
  });

  it('materialTerms: color material replaces the named property of the named face', () => {
    const c: RGBA = [0.1, 0.2, 0.3, 0.4];
    expect(materialTerms(MATERIAL, 'ambient_and_diffuse', c)).toMatchObject({ ambient: c, diffuse: c });
    expect(materialTerms(MATERIAL, 'specular', c).specular).toEqual(c);
    expect(colorMaterialMode({ face: 'back', mode: 'emission' }, 'front')).toBeNull();
    expect(colorMaterialMode({ face: 'front_and_back', mode: 'emission' }, 'back')).toBe('emission');
  });
});

interface LightingCase {
  name: string;
  scene: unknown;
  view: number[][];
  lights: { position: number[]; spot_direction: number[] }[];
  P: number[][];
  N: number[][];
  colors: number[][];
  sides: {
    side: 'front' | 'back';
    material: Record<'emission' | 'ambient' | 'diffuse' | 'specular', number[][]> & { shininess: number };
    scene_color: number[][];
    terms: { L: number[][]; d: number[] | null; attenuation: number[]; spot: number[]; h: number[][];
      ambient: number[][]; diffuse: number[][]; specular: number[][] }[];
    primary: number[][];
    secondary: number[][];
  }[];
}
interface TransformCase {
  scene: unknown;
  view: number[][];
  projection: number[][];
  objects: { modelview: number[][]; normal_matrix: number[][]; rescale_factor: number }[];
}

describe('the mirror agrees with lightlab.lighting on the same points', () => {
  const { cases } = readVectors<{ cases: LightingCase[] }>('lighting.json');

  it.each(cases.map((c) => [c.name, c] as const))('%s', (_name, c) => {
    const scene = parseScene(c.scene);
    const view = viewMatrix(scene);
    expect(diff(rows(view), c.view)).toBeLessThanOrEqual(EPS);
    const lights = placeLights(scene, view);
    expect(lights.length).toBe(c.lights.length);
    lights.forEach((l, k) => {
      expect(diff(l.position, c.lights[k]?.position)).toBeLessThanOrEqual(EPS);
      expect(diff(l.spot_direction, c.lights[k]?.spot_direction)).toBeLessThanOrEqual(EPS);
    });
    const material = scene.objects[0]?.material;
    if (material === undefined) throw new Error('no object');
    for (const side of c.sides) {
      const sign = side.side === 'front' ? 1 : -1;
      c.P.forEach((p, i) => {
        const P = p as Vec3;
        const n = (c.N[i] as Vec3).map((x) => sign * x) as Vec3;
        const mat = materialTerms(materialOfSide(material, side.side),
          colorMaterialMode(scene.color_material, side.side), c.colors[i] as RGBA);
        for (const key of ['emission', 'ambient', 'diffuse', 'specular'] as const) {
          expect(diff(mat[key], side.material[key][i])).toBe(0);
        }
        expect(diff(sceneColor(mat, scene.light_model), side.scene_color[i])).toBeLessThanOrEqual(EPS);
        lights.forEach((light, k) => {
          const t = side.terms[k];
          if (t === undefined) throw new Error('missing terms');
          const { L, d } = vertexToLight(light, P);
          expect(diff(L, t.L[i]), `L of light ${k} at point ${i}`).toBeLessThanOrEqual(EPS);
          expect(diff(d, t.d === null ? null : t.d[i])).toBeLessThanOrEqual(EPS);
          expect(diff(attenuation(light, d), t.attenuation[i])).toBeLessThanOrEqual(EPS);
          expect(diff(spotEffect(light, L), t.spot[i])).toBeLessThanOrEqual(EPS);
          const h = halfVector(L, P, scene.light_model.local_viewer);
          expect(diff(h, t.h[i])).toBeLessThanOrEqual(EPS);
          expect(diff(ambientTerm(mat, light), t.ambient[i])).toBeLessThanOrEqual(EPS);
          expect(diff(diffuseTerm(dot(n, L), mat, light), t.diffuse[i])).toBeLessThanOrEqual(EPS);
          expect(diff(specularTerm(dot(n, L), dot(n, h), mat, light), t.specular[i])).toBeLessThanOrEqual(EPS);
        });
        const lit = lightPoint(P, n, mat, lights, scene.light_model);
        expect(diff(lit.primary, side.primary[i]), `primary at point ${i}`).toBeLessThanOrEqual(EPS);
        expect(diff(lit.secondary, side.secondary[i]), `secondary at point ${i}`).toBeLessThanOrEqual(EPS);
      });
    }
  });
});

describe('the matrices agree with lightlab.transforms', () => {
  const { transforms } = readVectors<{ transforms: TransformCase[] }>('lighting.json');

  it.each(transforms.map((t, i) => [i, t] as const))('case %d', (_i, t) => {
    const scene = parseScene(t.scene);
    const view = viewMatrix(scene);
    expect(diff(rows(view), t.view)).toBeLessThanOrEqual(EPS);
    expect(diff(rows(projectionMatrix(scene)), t.projection)).toBeLessThanOrEqual(EPS);
    scene.objects.forEach((o, k) => {
      const expected = t.objects[k];
      if (expected === undefined) throw new Error('missing object');
      const mv = multiply(view, compose(o.transform));
      expect(diff(rows(mv), expected.modelview)).toBeLessThanOrEqual(EPS);
      expect(diff(rows(normalMatrix(mv), 3), expected.normal_matrix)).toBeLessThanOrEqual(1e-9);
      expect(Math.abs(rescaleFactor(mv) - expected.rescale_factor)).toBeLessThanOrEqual(1e-9);
    });
  });
});
