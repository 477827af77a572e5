/**
 * The shader programs, assembled from named chunks (gl/chunks) as three.js assembles its ShaderChunks.
 * Three variants cover every scene, so toggling state never needs a new shader source beyond them:
 * everything else (lights, materials, light model, normalize mode, lighting on/off, two-side, color
 * material) is a uniform.
 */
import { common, version } from './chunks/common';
import * as eq from './chunks/lighting';
import { gouraudFragment, gouraudVertex, phongFragment, phongVertex, pixelCenter } from './chunks/main';
import { lightModelPars, lightsPars, materialPars, outputPars, transformPars, viewPars } from './chunks/pars';

export type Variant = 'gouraud-smooth' | 'gouraud-flat' | 'per-fragment';

export const VARIANTS: readonly Variant[] = ['gouraud-smooth', 'gouraud-flat', 'per-fragment'];

export interface ShaderSource {
  vertex: string;
  fragment: string;
}

/** The lighting equation's chunks, in dependency order. */
const EQUATION = [
  lightsPars, materialPars, lightModelPars, viewPars,
  eq.vertexToLight, eq.attenuation, eq.spotEffect, eq.halfVector, eq.terms, eq.lightPoint,
];

function assemble(defines: Record<string, string>, chunks: readonly string[]): string {
  const lines = Object.entries(defines).map(([k, v]) => `#define ${k} ${v}`);
  return [version, ...lines, common, ...chunks].join('\n');
}

/** The vertex and fragment shader of a variant. */
export function shaderSource(variant: Variant): ShaderSource {
  if (variant === 'per-fragment') {
    return {
      vertex: assemble({}, [transformPars, phongVertex]),
      fragment: assemble({}, [...EQUATION, outputPars, pixelCenter, phongFragment]),
    };
  }
  const smooth = variant === 'gouraud-smooth';
  const shade = { SHADE: smooth ? 'smooth' : 'flat', SMOOTH: smooth ? '1' : '0' };
  return {
    vertex: assemble(shade, [transformPars, ...EQUATION, gouraudVertex]),
    fragment: assemble(shade, [outputPars, pixelCenter, gouraudFragment]),
  };
}

/** Which variant draws `scene`: per-fragment lighting only with lighting on and smooth shading (else it changes nothing). */
export function variantFor(scene: { per_fragment_lighting: boolean; lighting: boolean; shade_model: string }): Variant {
  if (scene.shade_model === 'flat') return 'gouraud-flat';
  return scene.per_fragment_lighting && scene.lighting ? 'per-fragment' : 'gouraud-smooth';
}
