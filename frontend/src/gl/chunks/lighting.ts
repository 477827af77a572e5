/**
 * The lighting equation, one chunk per term, named as in docs/lighting.md. Each function corresponds
 * to its namesake in src/lighting/equation.ts (the float64 mirror the unit tests check against the
 * Python reference), with the work arranged as Mesa's fixed-function vertex program arranges it:
 *
 * - what the light's placement alone decides is set up on the CPU once per frame (a positional
 *   light's point (x/w, y/w, z/w), a directional light's unit L), and each light's products with the
 *   material, a_cm * a_cl, d_cm * d_cl, s_cm * s_cl, and the scene color e_cm + a_cm * a_cs, once per
 *   object (gl/state.ts);
 * - where glColorMaterial puts the vertex color in place of a material color, that color is the same
 *   for every light, so it is factored out of the sum over the lights (the distributive law) and
 *   multiplied in once per point.
 *
 * A light is named by its slot i and its fields read where they are used (`u_lights[i].position`),
 * never copied as a whole struct: a software GPU such as SwiftShader loads every field of a struct
 * that is copied, each with its own bounds check, used or not.
 */

export const vertexToLight = /* glsl */ `
// L, the unit vector from the point to the light, and the distance d (directional: L, unit on the
// CPU, and no distance). directional is the variant's constant, so the other case is compiled out.
// One inverse square root gives both L and d; a point at the light has L = 0, as unit(0).
vec3 vertexToLight(int i, bool directional, vec3 P, out float d) {
  if (directional) {
    d = 0.0;
    return u_lights[i].position;
  }
  vec3 toLight = u_lights[i].position - P;
  float dd = dot(toLight, toLight);
  float inverse = dd > 0.0 ? inversesqrt(dd) : 0.0;
  d = dd * inverse;
  return toLight * inverse;
}
`;

export const attenuation = /* glsl */ `
// att = 1 / (kc + kl*d + kq*d^2) for a positional light, 1 for a directional one.
float attenuation(int i, float d, bool directional) {
  if (directional) return 1.0;
  return 1.0 / (u_lights[i].constant_attenuation + u_lights[i].linear_attenuation * d + u_lights[i].quadratic_attenuation * d * d);
}
`;

export const spotEffect = /* glsl */ `
// spot = 1 for cutoff 180; else 0 unless t = dot(-L, spot_direction) > cos(cutoff) (strict, against
// the float32 cosine, as Mesa), else t^exponent (t > cos(cutoff) >= 0 there). Directional lights too.
// cone (cutoff != 180) is the variant's constant.
float spotEffect(int i, bool cone, vec3 L) {
  if (!cone) return 1.0;
  float t = dot(-L, u_lights[i].spot_direction);
  if (!(t > u_lights[i].spot_cos_cutoff)) return 0.0;
  return u_lights[i].spot_exponent == 0.0 ? 1.0 : pow(t, u_lights[i].spot_exponent);
}
`;

export const halfVector = /* glsl */ `
// h = unit(L + V), V = (0,0,1) or, with a local viewer, unit(-P) (lightPoint's toEye, once per point).
vec3 halfVector(vec3 L, vec3 toEye) {
  return unit(L + toEye);
}
`;

export const terms = /* glsl */ `
// Each term's sum over the lights: ambient = sum of att*spot*(a_cm*a_cl), diffuse = sum of
// att*spot*(n.L)+ (d_cm*d_cl), specular = sum of att*spot*f (n.h)+^s (s_cm*s_cl), with the light's own
// color in place of the product where the vertex color is the material's (ambientProduct, ...).
struct LightSums {
  vec3 ambient;
  vec3 diffuse;
  vec3 specular;
};

// (n . L)+, the diffuse term's factor
float diffuseFactor(float nDotL) {
  return max(nDotL, 0.0);
}

// f * (n . h)+^s, the specular term's factor, f = (n . L > 0); for s = 0 it is f (never pow(0, 0)).
float specularFactor(float nDotL, float nDotH, float shininess) {
  float f = nDotL > 0.0 ? 1.0 : 0.0;
  if (shininess == 0.0) return f;
  return f > 0.0 && nDotH > 0.0 ? pow(nDotH, shininess) : 0.0;
}

// a_cm * a_cl, over the lights (the vertex color multiplied in here where it is a_cm)
vec3 ambientTerm(bool back, vec4 vertexColor, LightSums sums) {
  return fromVertexColor(back, COLOR_MATERIAL_AMBIENT) ? vertexColor.rgb * sums.ambient : sums.ambient;
}

// (n . L)+ * d_cm * d_cl, over the lights
vec3 diffuseTerm(bool back, vec4 vertexColor, LightSums sums) {
  return fromVertexColor(back, COLOR_MATERIAL_DIFFUSE) ? vertexColor.rgb * sums.diffuse : sums.diffuse;
}

// f * (n . h)+^s * s_cm * s_cl, over the lights
vec3 specularTerm(bool back, vec4 vertexColor, LightSums sums) {
  return fromVertexColor(back, COLOR_MATERIAL_SPECULAR) ? vertexColor.rgb * sums.specular : sums.specular;
}

// e_cm + a_cm * a_cs: the CPU's scene color, unless the vertex color is e_cm or a_cm, or a view of
// the lab's leaves either term out
vec3 sceneColor(bool back, vec4 vertexColor) {
  bool computed = VIEW == 1 || fromVertexColor(back, COLOR_MATERIAL_EMISSION) || fromVertexColor(back, COLOR_MATERIAL_AMBIENT);
  if (!computed) return back ? u_material[1].scene_color : u_material[0].scene_color;
  vec3 color = vec3(0.0);
  if (shown(TERM_EMISSION)) color += materialEmission(back, vertexColor).rgb;
  if (shown(TERM_GLOBAL_AMBIENT)) color += materialAmbient(back, vertexColor).rgb * u_light_model.ambient.rgb;
  return color;
}
`;

export const lightPoint = /* glsl */ `
struct LitColor {
  vec4 primary;    // clamped; alpha = d_cm's
  vec3 secondary;  // the specular sum with separate_specular_color, else 0; clamped
};

// One light's att * spot * (a_cm a_cl, (n.L)+ d_cm d_cl, f (n.h)+^s s_cm s_cl), added to the sums.
// Called once per enabled light with constants (its slot, whether it is directional, whether it has a
// cone), so each variant holds only the arithmetic of the lights it has; a view of the lab's may leave
// lights out.
void addLight(int i, bool directional, bool cone, vec3 P, vec3 n, bool back, vec3 toEye, float shininess,
              inout LightSums sums) {
  if (!counted(i)) return;
  float d;
  vec3 L = vertexToLight(i, directional, P, d);
  float attSpot = attenuation(i, d, directional) * spotEffect(i, cone, L);
  vec3 h = halfVector(L, toEye);
  float nDotL = dot(n, L);
  float nDotH = dot(n, h);
  sums.ambient += attSpot * ambientProduct(i, back);
  sums.diffuse += (attSpot * diffuseFactor(nDotL)) * diffuseProduct(i, back);
  sums.specular += (attSpot * specularFactor(nDotL, nDotH, shininess)) * specularProduct(i, back);
}

// The lit color of one point of a side (back: the back side, its material and the normal n already
// negated): P its eye position, n its eye normal (as the normalize mode left it), vertexColor the
// glColor glColorMaterial may use. color = e_cm + a_cm * a_cs + the sum over the enabled lights, in
// index order (ENABLED_LIGHTS: the variant's addLight calls); a view of the lab's may leave terms out.
LitColor lightPoint(vec3 P, vec3 n, bool back, vec4 vertexColor) {
  vec3 toEye = LOCAL_VIEWER ? unit(-P) : vec3(0.0, 0.0, 1.0);
  float shininess = materialShininess(back);
  LightSums sums = LightSums(vec3(0.0), vec3(0.0), vec3(0.0));
  ENABLED_LIGHTS
  vec3 primary = sceneColor(back, vertexColor);
  if (shown(TERM_AMBIENT)) primary += ambientTerm(back, vertexColor, sums);
  if (shown(TERM_DIFFUSE)) primary += diffuseTerm(back, vertexColor, sums);
  vec3 secondary = vec3(0.0);
  if (shown(TERM_SPECULAR)) {
#if SEPARATE_SPECULAR
    secondary = specularTerm(back, vertexColor, sums);
#else
    primary += specularTerm(back, vertexColor, sums);
#endif
  }
  float alpha = materialDiffuse(back, vertexColor).a;
  return LitColor(vec4(clamp(primary, 0.0, 1.0), clamp(alpha, 0.0, 1.0)), clamp(secondary, 0.0, 1.0));
}
`;
