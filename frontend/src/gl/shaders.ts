/**
 * The shader programs, assembled from named chunks (gl/chunks) as three.js assembles its ShaderChunks.
 * A program is compiled for what changes the equation's shape: how it is shaded (per vertex, smooth
 * or flat, or per fragment), lighting on or off, which lights are enabled and their kinds
 * (directional or positional, with or without a cone), two-sided lighting, the local viewer,
 * separate specular color and each side's color material mode. A software GPU such as SwiftShader
 * runs both arms of a branch, so a light slot tested at run time costs as much as a lit one; here a
 * program holds the arithmetic of the enabled lights only. Everything a slider moves (colors,
 * positions, directions, attenuation, cutoffs within the cone, exponents, shininess, transforms) stays
 * a uniform; the normalize mode, a checkbox, is the variant's. The image's programs draw every term of every light in
 * color; the lab's views (a term, some lights, depth, ids) share programs that read those as
 * uniforms (u_terms, u_light_set, u_output), so choosing a view compiles at most once.
 */
import { colorMaterialMode, type EyeLight } from '../lighting';
import type { FilledColorMaterial, FilledScene } from '../scene';
import { NO_CONE } from '../scene/schema';
import { common, version } from './chunks/common';
import * as eq from './chunks/lighting';
import { gouraudFragment, gouraudVertex, phongFragment, phongVertex, pixelCenter, windowPosition } from './chunks/main';
import { lightModelPars, lightsPars, materialPars, outputPars, transformPars, viewPars } from './chunks/pars';
import { COLOR_MATERIAL, MAX_LIGHTS, NORMALS } from './constants';

export type Shading = 'gouraud-smooth' | 'gouraud-flat' | 'per-fragment';

export const SHADINGS: readonly Shading[] = ['gouraud-smooth', 'gouraud-flat', 'per-fragment'];

/** An enabled light as a program sees it: its slot (GL_LIGHTi) and its kind. */
export interface VariantLight {
  slot: number;
  /** position.w == 0 (in eye coordinates, as the GPU reads it) */
  directional: boolean;
  /** spot_cutoff is not 180 */
  cone: boolean;
}

type ColorMaterialMode = (typeof COLOR_MATERIAL)[FilledColorMaterial['mode'] | 'none'];

/** What one program is compiled for. */
export interface Variant {
  shading: Shading;
  /** GL_LIGHTING; off, the vertex color is drawn as it is (per vertex: per fragment changes nothing) */
  lighting: boolean;
  /** the enabled lights, in slot order (the order the equation sums them in) */
  lights: readonly VariantLight[];
  /** two_side with lighting on: back faces take the back material and the negated normal */
  twoSide: boolean;
  localViewer: boolean;
  separateSpecular: boolean;
  /** per side (front, back): which material property the vertex color replaces (COLOR_MATERIAL) */
  colorMaterial: readonly [ColorMaterialMode, ColorMaterialMode];
  /** what happens to the eye normal: as it is, GL_NORMALIZE or GL_RESCALE_NORMAL (NORMALS) */
  normals: keyof typeof NORMALS;
  /** a view's program (u_terms, u_light_set, u_output read); false: the image's (all of it, in color) */
  view: boolean;
}

/** One output of a variant's vertex stage besides gl_Position: what the fragment stage reads. */
export interface Varying {
  name: string;
  type: 'vec3' | 'vec4';
  /** flat: the provoking vertex's value for the whole triangle (glShadeModel(GL_FLAT)'s colors) */
  flat: boolean;
}

export interface ShaderSource {
  vertex: string;
  fragment: string;
  /** the vertex stage's outputs besides gl_Position, in the order `vertex` declares them */
  varyings: readonly Varying[];
}

/** The lighting equation's chunks, in dependency order. */
const EQUATION = [
  lightsPars, materialPars, lightModelPars, viewPars,
  eq.vertexToLight, eq.attenuation, eq.spotEffect, eq.halfVector, eq.terms, eq.lightPoint,
];

/** The cache key of a variant: equal for two variants exactly when their shaders are the same. */
export function variantKey(v: Variant): string {
  const lights = v.lights.map((l) => `${l.slot}${l.directional ? 'd' : 'p'}${l.cone ? 's' : ''}`).join(',');
  return [v.shading, v.lighting ? 'lit' : 'unlit', lights, v.twoSide ? 'two-side' : 'one-side',
    v.localViewer ? 'local' : 'infinite', v.separateSpecular ? 'separate' : 'single', v.colorMaterial.join('/'),
    v.normals, v.view ? 'view' : 'image'].join(' ');
}

function flag(b: boolean): string {
  return b ? '1' : '0';
}

/** The #defines of a variant's shape, shared by both stages. */
function variantDefines(v: Variant): Record<string, string> {
  const lit = v.lighting;
  const slots = v.lights.map((l) => l.slot);
  if (new Set(slots).size !== slots.length || slots.some((s, k) => !Number.isInteger(s) || s < 0 || s >= MAX_LIGHTS
    || (k > 0 && s <= (slots[k - 1] as number)))) {
    throw new RangeError(`shader variant: light slots ${slots.join(', ')}; they must be distinct, increasing, 0 to ${MAX_LIGHTS - 1}`);
  }
  const calls = v.lights.map((l) => `addLight(${l.slot}, ${String(l.directional)}, ${String(l.cone)}, `
    + 'P, n, back, toEye, shininess, sums);').join(' ');
  const [front, back] = v.colorMaterial;
  return {
    LIGHTING: flag(lit),
    TWO_SIDE: flag(lit && v.twoSide),
    LOCAL_VIEWER: String(v.localViewer),
    SEPARATE_SPECULAR: flag(lit && v.separateSpecular),
    COLOR_MATERIAL_FRONT: String(front),
    COLOR_MATERIAL_BACK: String(back),
    USES_COLOR: flag(front !== COLOR_MATERIAL.none || (v.twoSide && back !== COLOR_MATERIAL.none)),
    ENABLED_LIGHTS: calls,
    NORMAL_MODE: String(NORMALS[v.normals]),
    VIEW: flag(v.view),
  };
}

function assemble(defines: Record<string, string>, chunks: readonly string[]): string {
  const lines = Object.entries(defines).map(([k, v]) => `#define ${k} ${v}`);
  return [version, ...lines, common, ...chunks].join('\n');
}

/** The vertex and fragment shader of a variant. */
export function shaderSource(variant: Variant): ShaderSource {
  const shape = variantDefines(variant);
  const windowW: Varying = { name: 'v_window_w', type: 'vec3', flat: false };
  if (variant.shading === 'per-fragment') {
    return {
      vertex: assemble(shape, [transformPars, windowPosition, phongVertex]),
      fragment: assemble(shape, [...EQUATION, outputPars, pixelCenter, phongFragment]),
      varyings: [
        { name: 'v_eye_position', type: 'vec3', flat: false },
        { name: 'v_eye_normal', type: 'vec3', flat: false },
        ...(shape.USES_COLOR === '1' ? [{ name: 'v_color', type: 'vec4', flat: false } as const] : []),
        windowW,
      ],
    };
  }
  const flat = variant.shading === 'gouraud-flat';
  const defines = { ...shape, SHADE: flat ? 'flat' : 'smooth', SMOOTH: flat ? '0' : '1' };
  const separate = shape.SEPARATE_SPECULAR === '1';
  const colors = (side: 'front' | 'back'): Varying[] => [
    { name: `v_${side}_primary`, type: 'vec4', flat },
    ...(separate ? [{ name: `v_${side}_secondary`, type: 'vec3', flat } as const] : []),
  ];
  return {
    vertex: assemble(defines, [transformPars, windowPosition, ...EQUATION, gouraudVertex]),
    fragment: assemble(defines, [outputPars, pixelCenter, gouraudFragment]),
    varyings: [...colors('front'), ...(shape.TWO_SIDE === '1' ? colors('back') : []), windowW],
  };
}

/**
 * Whether a variant's vertices are shaded once into a buffer before its triangles are drawn
 * (gl/feedback.ts): where the vertex stage evaluates the lighting equation. Per fragment, the
 * vertex stage only transforms; capturing and reading back its outputs costs more than shading a
 * vertex again (measured: no faster at 16k or 100k triangles), so it is drawn directly.
 */
export function shadesOnce(variant: Variant): boolean {
  return variant.shading !== 'per-fragment' && variant.lighting;
}

/** The pass-on stage's attribute that brings back a captured varying: v_front_primary's is a_front_primary. */
export function passOnAttribute(varying: Varying): string {
  return `a_${varying.name.replace(/^v_/, '')}`;
}

/**
 * The programs that light each vertex once (gl/feedback.ts). `shade`: the variant's vertex stage,
 * its outputs captured by transform feedback (rasterization discarded, so its fragment stage never
 * runs). `draw`: the variant's fragment stage behind a vertex stage that only passes on what was
 * captured, per vertex of the mesh (`a_clip` for gl_Position, `a_<name>` for each varying).
 */
export function feedbackSources(source: ShaderSource): { shade: ShaderSource; draw: ShaderSource } {
  const ins = source.varyings.map((v) => `in ${v.type} ${passOnAttribute(v)};`);
  const outs = source.varyings.map((v) => `${v.flat ? 'flat ' : ''}out ${v.type} ${v.name};`);
  const copies = source.varyings.map((v) => `  ${v.name} = ${passOnAttribute(v)};`);
  const passOn = [version, 'in vec4 a_clip;', ...ins, ...outs, 'void main() {', '  gl_Position = a_clip;', ...copies, '}'].join('\n');
  const discarded = [version, 'precision highp float;', 'out vec4 fragColor;', 'void main() { fragColor = vec4(0.0); }'].join('\n');
  return {
    shade: { vertex: source.vertex, fragment: discarded, varyings: source.varyings },
    draw: { vertex: passOn, fragment: source.fragment, varyings: source.varyings },
  };
}

/**
 * Whether a placed light is directional as the GPU sees it: w == 0 once rounded to float32 (the
 * variant's choice and the uniforms the renderer sets up must make the same one).
 */
export function isDirectional(light: EyeLight): boolean {
  return Math.fround(light.position[3]) === 0;
}

/** Which shading draws `scene`: per-fragment lighting only with lighting on and smooth shading (else it changes nothing). */
export function shadingFor(scene: { per_fragment_lighting: boolean; lighting: boolean; shade_model: string }): Shading {
  if (scene.shade_model === 'flat') return 'gouraud-flat';
  return scene.per_fragment_lighting && scene.lighting ? 'per-fragment' : 'gouraud-smooth';
}

/**
 * The variant that draws `scene` with `shading`, its enabled lights placed in eye coordinates
 * (`placed[i]` for scene.lights[i], null where disabled), for the image or (`view`) for a view of
 * the lab's. What cannot change the pixels is left out (with lighting off: the lights and the light
 * model; one-sided: the back's color material), so that such a change compiles nothing.
 */
export function variantFor(scene: FilledScene, placed: readonly (EyeLight | null)[], shading: Shading,
  view = false): Variant {
  const lm = scene.light_model;
  // GL_NORMALIZE wins over GL_RESCALE_NORMAL; the normal is not lit with lighting off
  const normals = !scene.lighting ? 'as_they_are' : scene.normalize ? 'normalize' : scene.rescale_normal ? 'rescale' : 'as_they_are';
  const mode = (side: 'front' | 'back'): ColorMaterialMode => COLOR_MATERIAL[colorMaterialMode(scene.color_material, side) ?? 'none'];
  if (!scene.lighting) {
    return { shading, lighting: false, lights: [], twoSide: false, localViewer: false, separateSpecular: false,
      colorMaterial: [COLOR_MATERIAL.none, COLOR_MATERIAL.none], normals, view };
  }
  const lights: VariantLight[] = [];
  for (const [slot, light] of placed.entries()) {
    // decided on the float32 values the GPU gets
    if (light !== null) lights.push({ slot, directional: isDirectional(light), cone: Math.fround(light.spot_cutoff) !== NO_CONE });
  }
  return {
    shading, lighting: true, lights, twoSide: lm.two_side, localViewer: lm.local_viewer,
    separateSpecular: lm.color_control === 'separate_specular_color',
    colorMaterial: [mode('front'), lm.two_side ? mode('back') : COLOR_MATERIAL.none], normals, view,
  };
}
