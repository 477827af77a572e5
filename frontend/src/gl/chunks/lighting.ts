/**
 * The lighting equation, one chunk per term, named as in docs/lighting.md. Each function corresponds line by
 * line to its namesake in src/lighting/equation.ts (the float64 mirror the unit tests check against
 * the Python reference).
 */

export const vertexToLight = /* glsl */ `
// L, the unit vector from the point to the light, and the distance d (directional: L along xyz).
// directional (position.w == 0) is the variant's constant, so the other case is compiled out.
vec3 vertexToLight(Light light, bool directional, vec3 P, out float d) {
  vec4 pos = light.position;
  if (directional) {
    d = 0.0;
    return unit(pos.xyz);
  }
  vec3 toLight = pos.xyz / pos.w - P;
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
// the float32 cosine, as Mesa), else t^exponent. Directional lights too. cone (cutoff != 180) is
// the variant's constant.
float spotEffect(Light light, bool cone, vec3 L) {
  if (!cone) return 1.0;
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

// One light's att * spot * (ambient + diffuse + specular), added to the sums. Called once per enabled
// light with constants (its slot, whether it is directional, whether it has a cone), so each variant
// holds only the arithmetic of the lights it has; a view of the lab's may leave terms or lights out.
void addLight(int i, Light light, bool directional, bool cone, vec3 P, vec3 n, Material mat,
              inout vec3 primary, inout vec3 secondary) {
  if (!counted(i)) return;
  float d;
  vec3 L = vertexToLight(light, directional, P, d);
  float attSpot = attenuation(light, d, directional) * spotEffect(light, cone, L);
  vec3 h = halfVector(L, P, LOCAL_VIEWER);
  float nDotL = dot(n, L);
  float nDotH = dot(n, h);
  vec3 ambientAndDiffuse = vec3(0.0);
  if (shown(TERM_AMBIENT)) ambientAndDiffuse += ambientTerm(mat, light);
  if (shown(TERM_DIFFUSE)) ambientAndDiffuse += diffuseTerm(nDotL, mat, light);
  primary += attSpot * ambientAndDiffuse;
  if (!shown(TERM_SPECULAR)) return;
  vec3 specular = specularTerm(nDotL, nDotH, mat, light);
#if SEPARATE_SPECULAR
  secondary += attSpot * specular;
#else
  primary += attSpot * specular;
#endif
}

// The lit color of one point: P its eye position, n its eye normal (as the normalize mode left it).
// color = e_cm + a_cm * a_cs + the sum over the enabled lights, in index order (ENABLED_LIGHTS: the
// variant's addLight calls).
LitColor lightPoint(vec3 P, vec3 n, Material mat) {
  vec3 primary = sceneColor(mat, u_light_model);
  vec3 secondary = vec3(0.0);
  ENABLED_LIGHTS
  return LitColor(vec4(clamp(primary, 0.0, 1.0), clamp(mat.diffuse.a, 0.0, 1.0)), clamp(secondary, 0.0, 1.0));
}
`;
