/**
 * Numbers the shaders and the renderer must agree on, written once: the renderer sets uniforms
 * from these tables and the shader chunks get the same values as `#define`s.
 */
import type { FilledColorMaterial } from '../scene/filled';

export const MAX_LIGHTS = 8;

/** Which material property the vertex color replaces (`u_color_material_mode`); -1 for none. */
export const COLOR_MATERIAL = {
  none: -1, emission: 0, ambient: 1, diffuse: 2, specular: 3, ambient_and_diffuse: 4,
} as const satisfies Record<FilledColorMaterial['mode'] | 'none', number>;

/** What happens to the eye normal (`u_normal_mode`): as it is, GL_NORMALIZE or GL_RESCALE_NORMAL. */
export const NORMALS = { as_they_are: 0, normalize: 1, rescale: 2 } as const;

/** `#define PREFIX_KEY value` lines of a table, for the GLSL. */
export function defines(prefix: string, table: Readonly<Record<string, number>>): string {
  return Object.entries(table).map(([key, value]) => `#define ${prefix}_${key.toUpperCase()} ${value}`).join('\n');
}
