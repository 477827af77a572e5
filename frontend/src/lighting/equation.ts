/**
 * The OpenGL 1.x lighting equation (section 2.14, as Mesa implements it) for one point, in float64:
 * the TypeScript mirror of the shader chunks in gl/chunks/lighting.ts (same function names; the GLSL
 * reads the light products and scene color gl/state.ts sets up, where this multiplies the material in
 * per light, as the equation is written), and of backend/lighting.py.
 *
 *     color = e_cm + a_cm * a_cs
 *           + sum over enabled lights of att * spot * (ambient + diffuse + specular)
 *     ambient  = a_cm * a_cl
 *     diffuse  = (n . L)+ * d_cm * d_cl
 *     specular = f * (n . h)+^s * s_cm * s_cl,   f = 1 where n . L > 0, else 0
 */
import type {
  FilledColorMaterial, FilledLight, FilledLightModel, FilledMaterial, FilledScene, RGBA, Vec3,
} from '../scene';
import { NO_CONE } from '../scene/schema';
import { lightFrameMatrix, transformDirection, transformPoint, type Mat4 } from '../transforms';

/**
 * One enabled GL_LIGHTi with its position and spot direction in eye coordinates (GLSL: struct Light;
 * the fields are the scene format's).
 */
export interface EyeLight {
  /** M x position at glLight time; w = 0 for a directional light */
  position: RGBA;
  /** unit(upper 3x3 of M x spot_direction) */
  spot_direction: Vec3;
  ambient: RGBA;
  diffuse: RGBA;
  specular: RGBA;
  constant_attenuation: number;
  linear_attenuation: number;
  quadratic_attenuation: number;
  spot_cutoff: number;
  spot_exponent: number;
  /** cos(spot_cutoff) rounded to float32, as Mesa compares against it */
  spot_cos_cutoff: number;
}

/** The material of one side (color material already applied); GLSL: struct MaterialTerms. */
export interface MaterialTerms {
  emission: RGBA;
  ambient: RGBA;
  diffuse: RGBA;
  specular: RGBA;
  shininess: number;
}

export type Side = 'front' | 'back';

// ---------------------------------------------------------------- vector helpers (GLSL built-ins)

export function dot(a: Vec3, b: Vec3): number {
  return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

/** `v` scaled to unit length; a zero vector stays zero (GLSL: `unit`, since normalize(0) is NaN). */
export function unit(v: Vec3): Vec3 {
  const length = Math.sqrt(dot(v, v));
  return length > 0 ? [v[0] / length, v[1] / length, v[2] / length] : [0, 0, 0];
}

function add3(a: Vec3, b: Vec3): Vec3 {
  return [a[0] + b[0], a[1] + b[1], a[2] + b[2]];
}

export function mul3(a: Vec3, b: Vec3): Vec3 {
  return [a[0] * b[0], a[1] * b[1], a[2] * b[2]];
}

function scale3(k: number, a: Vec3): Vec3 {
  return [k * a[0], k * a[1], k * a[2]];
}

export function rgb(c: RGBA): Vec3 {
  return [c[0], c[1], c[2]];
}

function clamp01(x: number): number {
  return Math.min(Math.max(x, 0), 1);
}

// ---------------------------------------------------------------- setting up (on the CPU, in the browser too)

/** GL_LIGHTi placed: position and spot direction transformed by the modelview of its `frame`. */
export function placeLight(light: FilledLight, view: Mat4): EyeLight {
  const m = lightFrameMatrix(light, view);
  const direction = transformDirection(m, light.spot_direction);
  const length = Math.sqrt(dot(direction, direction));
  return {
    position: transformPoint(m, light.position),
    spot_direction: [direction[0] / length, direction[1] / length, direction[2] / length],
    ambient: light.ambient,
    diffuse: light.diffuse,
    specular: light.specular,
    constant_attenuation: light.constant_attenuation,
    linear_attenuation: light.linear_attenuation,
    quadratic_attenuation: light.quadratic_attenuation,
    spot_cutoff: light.spot_cutoff,
    spot_exponent: light.spot_exponent,
    spot_cos_cutoff: Math.fround(Math.cos(light.spot_cutoff * (Math.PI / 180))),
  };
}

/** The enabled lights of `scene`, in index order, placed (lighting.py `place_lights`). */
export function placeLights(scene: FilledScene, view: Mat4): EyeLight[] {
  return scene.lights.filter((light) => light.enabled).map((light) => placeLight(light, view));
}

/** The material of one side: `back` merged in for the back side (model.py `Material.side`). */
export function materialOfSide(material: FilledMaterial, side: Side): MaterialTerms {
  const back = side === 'back' ? material.back : null;
  return {
    emission: back?.emission ?? material.emission,
    ambient: back?.ambient ?? material.ambient,
    diffuse: back?.diffuse ?? material.diffuse,
    specular: back?.specular ?? material.specular,
    shininess: back?.shininess ?? material.shininess,
  };
}

/** Which material property the vertex color replaces on `side`, or null (GLSL: the variant's COLOR_MATERIAL_FRONT / _BACK). */
export function colorMaterialMode(cm: FilledColorMaterial | null, side: Side): FilledColorMaterial['mode'] | null {
  return cm !== null && (cm.face === side || cm.face === 'front_and_back') ? cm.mode : null;
}

/** e_cm, a_cm, d_cm, s_cm, s of one side; glColorMaterial swaps in the vertex color (GLSL: `materialTerms`). */
export function materialTerms(
  side: MaterialTerms,
  mode: FilledColorMaterial['mode'] | null,
  vertexColor: RGBA,
): MaterialTerms {
  const mat = { ...side };
  if (mode === 'emission') mat.emission = vertexColor;
  if (mode === 'ambient' || mode === 'ambient_and_diffuse') mat.ambient = vertexColor;
  if (mode === 'diffuse' || mode === 'ambient_and_diffuse') mat.diffuse = vertexColor;
  if (mode === 'specular') mat.specular = vertexColor;
  return mat;
}

// ---------------------------------------------------------------- the terms, named as in docs/lighting.md

/**
 * L, the unit vector from the point to the light, and the distance d (null for a directional
 * light, whose L is the unit vector along its xyz).
 */
export function vertexToLight(light: EyeLight, P: Vec3): { L: Vec3; d: number | null } {
  const pos = light.position;
  if (pos[3] === 0) return { L: unit(rgb(pos)), d: null };
  const toLight: Vec3 = [pos[0] / pos[3] - P[0], pos[1] / pos[3] - P[1], pos[2] / pos[3] - P[2]];
  return { L: unit(toLight), d: Math.sqrt(dot(toLight, toLight)) };
}

/** att = 1 / (kc + kl*d + kq*d^2) for a positional light, 1 for a directional one. */
export function attenuation(light: EyeLight, d: number | null): number {
  if (d === null) return 1;
  return 1 / (light.constant_attenuation + light.linear_attenuation * d + light.quadratic_attenuation * d * d);
}

/**
 * spot = 1 for cutoff 180; else with t = dot(-L, spot_direction): 0 unless t > cos(cutoff) (strict,
 * against cos(cutoff) rounded to float32, as Mesa), else t^exponent. Directional lights too.
 */
export function spotEffect(light: EyeLight, L: Vec3): number {
  if (light.spot_cutoff === NO_CONE) return 1;
  const t = dot(scale3(-1, L), light.spot_direction);
  if (!(t > light.spot_cos_cutoff)) return 0;
  return light.spot_exponent === 0 ? 1 : Math.pow(Math.max(t, 0), light.spot_exponent);
}

/** h = unit(L + (0,0,1)), or unit(L + unit(-P)) with a local viewer. */
export function halfVector(L: Vec3, P: Vec3, localViewer: boolean): Vec3 {
  const toEye: Vec3 = localViewer ? unit(scale3(-1, P)) : [0, 0, 1];
  return unit(add3(L, toEye));
}

/** a_cm * a_cl */
export function ambientTerm(mat: MaterialTerms, light: EyeLight): Vec3 {
  return mul3(rgb(mat.ambient), rgb(light.ambient));
}

/** (n . L)+, the diffuse term's factor */
export function diffuseFactor(nDotL: number): number {
  return Math.max(nDotL, 0);
}

/** f * (n . h)+^s, the specular term's factor, f = (n . L > 0); for s = 0 it is f (never pow(0, 0)). */
export function specularFactor(nDotL: number, nDotH: number, shininess: number): number {
  const f = nDotL > 0 ? 1 : 0;
  if (shininess === 0) return f;
  return f > 0 && nDotH > 0 ? Math.pow(nDotH, shininess) : 0;
}

/** (n . L)+ * d_cm * d_cl */
export function diffuseTerm(nDotL: number, mat: MaterialTerms, light: EyeLight): Vec3 {
  return scale3(diffuseFactor(nDotL), mul3(rgb(mat.diffuse), rgb(light.diffuse)));
}

/** f * (n . h)+^s * s_cm * s_cl */
export function specularTerm(nDotL: number, nDotH: number, mat: MaterialTerms, light: EyeLight): Vec3 {
  return scale3(specularFactor(nDotL, nDotH, mat.shininess), mul3(rgb(mat.specular), rgb(light.specular)));
}

/** e_cm + a_cm * a_cs */
export function sceneColor(mat: MaterialTerms, lightModel: FilledLightModel): Vec3 {
  return add3(rgb(mat.emission), mul3(rgb(mat.ambient), rgb(lightModel.ambient)));
}

/** A lit point: the primary color (alpha = d_cm's) and the secondary (separate specular) color, clamped. */
export interface LitColor {
  primary: RGBA;
  secondary: Vec3;
}

/**
 * The lit color of one point: P its eye position, n its eye normal (as the normalize mode left it).
 * With `separate_specular_color` the specular sum is the secondary color; otherwise it is in the
 * primary color and the secondary is 0. Each channel is clamped to [0, 1].
 */
export function lightPoint(
  P: Vec3,
  n: Vec3,
  mat: MaterialTerms,
  lights: readonly EyeLight[],
  lightModel: FilledLightModel,
): LitColor {
  const separate = lightModel.color_control === 'separate_specular_color';
  let primary = sceneColor(mat, lightModel);
  let secondary: Vec3 = [0, 0, 0];
  for (const light of lights) {
    const { L, d } = vertexToLight(light, P);
    const attSpot = attenuation(light, d) * spotEffect(light, L);
    const h = halfVector(L, P, lightModel.local_viewer);
    const nDotL = dot(n, L);
    const nDotH = dot(n, h);
    const specular = specularTerm(nDotL, nDotH, mat, light);
    primary = add3(primary, scale3(attSpot, add3(ambientTerm(mat, light), diffuseTerm(nDotL, mat, light))));
    if (separate) secondary = add3(secondary, scale3(attSpot, specular));
    else primary = add3(primary, scale3(attSpot, specular));
  }
  return {
    primary: [clamp01(primary[0]), clamp01(primary[1]), clamp01(primary[2]), clamp01(mat.diffuse[3])],
    secondary: [clamp01(secondary[0]), clamp01(secondary[1]), clamp01(secondary[2])],
  };
}
