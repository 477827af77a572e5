/**
 * Numbers the shaders and the renderer must agree on, written once: the renderer sets uniforms
 * from these tables and the shader chunks get the same values as `#define`s.
 */
import type { FilledColorMaterial } from '../scene/filled';
import { SCHEMA } from '../scene/schema';

/**
 * GL_LIGHT0 to GL_LIGHTn-1: as many as the format allows a scene (its schema's `lights.maxItems`).
 * At most 31, since `u_light_set` is a GLSL int with a bit per light.
 */
export const MAX_LIGHTS = ((): number => {
  const n = SCHEMA.properties?.lights?.maxItems;
  if (n === undefined || !Number.isInteger(n) || n < 1 || n > 31) {
    throw new Error(`scene schema: lights.maxItems is ${String(n)}; the renderer takes a whole number from 1 to 31`);
  }
  return n;
})();

/** Which material property the vertex color replaces (a variant's COLOR_MATERIAL_FRONT / _BACK); -1 for none. */
export const COLOR_MATERIAL = {
  none: -1, emission: 0, ambient: 1, diffuse: 2, specular: 3, ambient_and_diffuse: 4,
} as const satisfies Record<FilledColorMaterial['mode'] | 'none', number>;

/** What happens to the eye normal (a variant's NORMAL_MODE): as it is, GL_NORMALIZE or GL_RESCALE_NORMAL. */
export const NORMALS = { as_they_are: 0, normalize: 1, rescale: 2 } as const;

/** `#define PREFIX_KEY value` lines of a table, for the GLSL. */
export function defines(prefix: string, table: Readonly<Record<string, number>>): string {
  return Object.entries(table).map(([key, value]) => `#define ${prefix}_${key.toUpperCase()} ${value}`).join('\n');
}

/** The parts of the equation a view draws (`u_terms`): the image itself draws them all. */
export const TERMS = { emission: 1, global_ambient: 2, ambient: 4, diffuse: 8, specular: 16 } as const;
export const ALL_TERMS = 31;
/** Every light counted (`u_light_set`, bit i: GL_LIGHTi). */
export const ALL_LIGHTS = 2 ** MAX_LIGHTS - 1;

/** What a fragment writes (`u_output`): its color, its depth packed in 24 bits, or its object's index + 1. */
export const OUTPUT = { color: 0, depth: 1, ids: 2 } as const;
