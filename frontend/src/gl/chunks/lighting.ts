/**
 * The lighting equation, one chunk per term, named as in docs/lighting.md. Each function corresponds line by
 * line to its namesake in src/lighting/equation.ts (the float64 mirror the unit tests check against
 * the Python reference).
 */

import { NO_CONE } from '../../scene/schema';

export const vertexToLight = /* glsl */ `
// L, the unit vector from the point to the light, and the distance d (directional: L along xyz).
vec3 vertexToLight(Light light, vec3 P, out float d, out bool directional) {
  vec4 pos = light.position;
  if (pos.w == 0.0) {
    directional = true;
    d = 0.0;
    return unit(pos.xyz);
  }
  vec3 toLight = pos.xyz / pos.w - P;
  directional = false;
  d = length(toLight);
  return unit(toLight);
}
`;

export const attenuation = /* glsl */ `
// att = 1 / (kc + kl*d + kq*d^2) for a positional light, 1 for a directional one.
float attenuation(Light light, float d, bool directional) {
  if (directional) return 1.0;
  return 1.0 / (light.constant_attenuation + light.linear_attenuation * d + light.quadratic_attenuation * d * d);
}
`;

export const spotEffect = /* glsl */ `
// spot = 1 for cutoff 180; else 0 unless t = dot(-L, spot_direction) > cos(cutoff) (strict, against
// the float32 cosine, as Mesa), else t^exponent. Directional lights too.
float spotEffect(Light light, vec3 L) {
  if (light.spot_cutoff == ${NO_CONE.toFixed(1)}) return 1.0;
  float t = dot(-L, light.spot_direction);
  if (!(t > light.spot_cos_cutoff)) return 0.0;
  return light.spot_exponent == 0.0 ? 1.0 : pow(max(t, 0.0), light.spot_exponent);
}
`;

export const halfVector = /* glsl */ `
// h = unit(L + (0,0,1)), or unit(L + unit(-P)) with a local viewer.
vec3 halfVector(vec3 L, vec3 P, bool localViewer) {
  vec3 toEye = localViewer ? unit(-P) : vec3(0.0, 0.0, 1.0);
  return unit(L + toEye);
}
`;

export const terms = /* glsl */ `
// a_cm * a_cl
vec3 ambientTerm(Material mat, Light light) {
  return mat.ambient.rgb * light.ambient.rgb;
}

// (n . L)+ * d_cm * d_cl
vec3 diffuseTerm(float nDotL, Material mat, Light light) {
  return max(nDotL, 0.0) * (mat.diffuse.rgb * light.diffuse.rgb);
}

// f * (n . h)+^s * s_cm * s_cl with f = (n . L > 0); for s = 0 the factor is f (never pow(0, 0)).
vec3 specularTerm(float nDotL, float nDotH, Material mat, Light light) {
  float f = nDotL > 0.0 ? 1.0 : 0.0;
  float factor;
  if (mat.shininess == 0.0) factor = f;
  else factor = f > 0.0 && nDotH > 0.0 ? pow(nDotH, mat.shininess) : 0.0;
  return factor * (mat.specular.rgb * light.specular.rgb);
}

// e_cm + a_cm * a_cs (a view of the lab's may leave either out)
vec3 sceneColor(Material mat, LightModel lightModel) {
  vec3 color = vec3(0.0);
  if (shown(TERM_EMISSION)) color += mat.emission.rgb;
  if (shown(TERM_GLOBAL_AMBIENT)) color += mat.ambient.rgb * lightModel.ambient.rgb;
  return color;
}
`;

export const lightPoint = /* glsl */ `
struct LitColor {
  vec4 primary;    // clamped; alpha = d_cm's
  vec3 secondary;  // the specular sum with separate_specular_color, else 0; clamped
};

// The lit color of one point: P its eye position, n its eye normal (as the normalize mode left it).
// color = e_cm + a_cm * a_cs + sum over lights of att * spot * (ambient + diffuse + specular); a view
// of the lab's may leave terms or lights out (shown, counted), the image never does.
LitColor lightPoint(vec3 P, vec3 n, Material mat) {
  bool separate = u_light_model.separate_specular;
  vec3 primary = sceneColor(mat, u_light_model);
  vec3 secondary = vec3(0.0);
  for (int i = 0; i < MAX_LIGHTS; i++) {
    if (!u_lights[i].enabled || !counted(i)) continue;
    Light light = u_lights[i];
    float d;
    bool directional;
    vec3 L = vertexToLight(light, P, d, directional);
    float attSpot = attenuation(light, d, directional) * spotEffect(light, L);
    vec3 h = halfVector(L, P, u_light_model.local_viewer);
    float nDotL = dot(n, L);
    float nDotH = dot(n, h);
    vec3 ambientAndDiffuse = vec3(0.0);
    if (shown(TERM_AMBIENT)) ambientAndDiffuse += ambientTerm(mat, light);
    if (shown(TERM_DIFFUSE)) ambientAndDiffuse += diffuseTerm(nDotL, mat, light);
    primary += attSpot * ambientAndDiffuse;
    if (!shown(TERM_SPECULAR)) continue;
    vec3 specular = specularTerm(nDotL, nDotH, mat, light);
    if (separate) secondary += attSpot * specular;
    else primary += attSpot * specular;
  }
  return LitColor(vec4(clamp(primary, 0.0, 1.0), clamp(mat.diffuse.a, 0.0, 1.0)), clamp(secondary, 0.0, 1.0));
}
`;
