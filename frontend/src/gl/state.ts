/**
 * The fixed-function state as the shaders read it, derived on the CPU in float64, as Mesa derives its
 * lighting state before drawing (`_mesa_update_lighting`, and the light products and scene color its
 * fixed-function vertex program reads): what a light's placement alone decides, once per frame, and
 * each side's scene color and light products, once per object. A software GPU pays for every uniform
 * a shader reads at every vertex or pixel, so the shaders read these instead of working them out.
 */
import { mul3, rgb, sceneColor, unit, type EyeLight, type MaterialTerms } from '../lighting';
import type { FilledLightModel, Vec3 } from '../scene';
import { isDirectional } from './shaders';

/**
 * A placed light's position as the shaders read it: a positional light's point (x/w, y/w, z/w), a
 * directional light's L = unit(x, y, z).
 */
export function lightPosition(light: EyeLight): Vec3 {
  const [x, y, z, w] = light.position;
  return isDirectional(light) ? unit([x, y, z]) : [x / w, y / w, z / w];
}

/** One side's derived state: e_cm + a_cm * a_cs, and per light slot a_cm * a_cl, d_cm * d_cl, s_cm * s_cl. */
export interface SideState {
  sceneColor: Vec3;
  /** by slot, null where the light is disabled */
  products: ({ ambient: Vec3; diffuse: Vec3; specular: Vec3 } | null)[];
}

/** The scene color and light products of a side's material `mat` with the placed lights (`placed[i]`: slot i, or null). */
export function sideState(mat: MaterialTerms, placed: readonly (EyeLight | null)[], lightModel: FilledLightModel): SideState {
  return {
    sceneColor: sceneColor(mat, lightModel),
    products: placed.map((light) => (light === null ? null : {
      ambient: mul3(rgb(mat.ambient), rgb(light.ambient)),
      diffuse: mul3(rgb(mat.diffuse), rgb(light.diffuse)),
      specular: mul3(rgb(mat.specular), rgb(light.specular)),
    })),
  };
}
