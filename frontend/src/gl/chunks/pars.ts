/**
 * The uniforms of the fixed-function state, as structs whose fields are the scene format's
 * (lights[i], material, light_model), placed in eye coordinates on the CPU, with what Mesa derives
 * from them before drawing (gl/state.ts). Each chunk reads a field where it uses it, never a whole
 * struct.
 */
import { COLOR_MATERIAL, defines, NORMALS, OUTPUT, TERMS } from '../constants';

/**
 * GL_LIGHT0..7: u_lights[i] is scene.lights[i]; only the enabled ones are set, and read (the variant's).
 * What the light's placement alone decides is set up on the CPU once per frame (gl/state.ts
 * `lightPosition`), as Mesa keeps it in its light state: a positional light's point, a directional
 * light's unit L.
 */
export const lightsPars = /* glsl */ `
struct Light {
  vec3 position;                 // positional: the point M x position divided by w; directional: L, unit length
  vec3 spot_direction;           // eye coordinates, unit length
  float spot_exponent;           // (cutoff 180, no cone, is the variant's: no uniform)
  float spot_cos_cutoff;         // cos(spot_cutoff) rounded to float32 on the CPU, as Mesa
  float constant_attenuation;    // kc
  float linear_attenuation;      // kl
  float quadratic_attenuation;   // kq
  vec3 ambient;                  // a_cl, d_cl, s_cl: read only where glColorMaterial puts the vertex
  vec3 diffuse;                  //   color in place of the material's (else the light products are)
  vec3 specular;
};
uniform Light u_lights[MAX_LIGHTS];
`;

/**
 * The two sides' materials (back overrides merged in on the CPU) and glColorMaterial. Besides the
 * material itself each side has what Mesa's fixed-function vertex program reads instead of it, set up
 * on the CPU per object (gl/state.ts `sideState`): the scene color e_cm + a_cm * a_cs and, for each
 * light, the light products a_cm * a_cl, d_cm * d_cl, s_cm * s_cl (so s_cm itself is never read). A
 * software GPU such as SwiftShader pays for every uniform it reads at every point (each read is
 * bounds-checked), and the products spare the equation the material's colors at every point.
 */
export const materialPars = /* glsl */ `
struct Material {
  vec4 emission;   // e_cm
  vec4 ambient;    // a_cm
  vec4 diffuse;    // d_cm (its alpha is the lit alpha)
  float shininess; // s
  vec3 scene_color;                    // e_cm + a_cm * a_cs
  vec3 ambient_product[MAX_LIGHTS];    // a_cm * a_cl of each light
  vec3 diffuse_product[MAX_LIGHTS];    // d_cm * d_cl
  vec3 specular_product[MAX_LIGHTS];   // s_cm * s_cl
};
uniform Material u_material[2];  // [0] front, [1] back
// per side, which property the vertex color replaces is the variant's: COLOR_MATERIAL_FRONT, _BACK

${defines('COLOR_MATERIAL', COLOR_MATERIAL)}

// Whether glColorMaterial puts the vertex color in place of the material's property (a
// COLOR_MATERIAL_* of one property) on the back or the front side: the variant's constants.
bool fromVertexColor(bool back, int property) {
  int mode = back ? COLOR_MATERIAL_BACK : COLOR_MATERIAL_FRONT;
  return mode == property || (mode == COLOR_MATERIAL_AMBIENT_AND_DIFFUSE
    && (property == COLOR_MATERIAL_AMBIENT || property == COLOR_MATERIAL_DIFFUSE));
}

// e_cm, a_cm, d_cm of a side, or the vertex color where glColorMaterial puts it. Each field is
// read where it is used: a copy of the whole uniform struct would load every field.
vec4 materialEmission(bool back, vec4 vertexColor) {
  if (fromVertexColor(back, COLOR_MATERIAL_EMISSION)) return vertexColor;
  return back ? u_material[1].emission : u_material[0].emission;
}

vec4 materialAmbient(bool back, vec4 vertexColor) {
  if (fromVertexColor(back, COLOR_MATERIAL_AMBIENT)) return vertexColor;
  return back ? u_material[1].ambient : u_material[0].ambient;
}

vec4 materialDiffuse(bool back, vec4 vertexColor) {
  if (fromVertexColor(back, COLOR_MATERIAL_DIFFUSE)) return vertexColor;
  return back ? u_material[1].diffuse : u_material[0].diffuse;
}

float materialShininess(bool back) {
  return back ? u_material[1].shininess : u_material[0].shininess;
}

// a_cm * a_cl, d_cm * d_cl, s_cm * s_cl of light i on a side: the CPU's light product, or, where the
// vertex color replaces the material's property, the light's own color (the vertex color multiplies
// the sum over the lights, once: ambientTerm, diffuseTerm, specularTerm).
vec3 ambientProduct(int i, bool back) {
  if (fromVertexColor(back, COLOR_MATERIAL_AMBIENT)) return u_lights[i].ambient;
  return back ? u_material[1].ambient_product[i] : u_material[0].ambient_product[i];
}

vec3 diffuseProduct(int i, bool back) {
  if (fromVertexColor(back, COLOR_MATERIAL_DIFFUSE)) return u_lights[i].diffuse;
  return back ? u_material[1].diffuse_product[i] : u_material[0].diffuse_product[i];
}

vec3 specularProduct(int i, bool back) {
  if (fromVertexColor(back, COLOR_MATERIAL_SPECULAR)) return u_lights[i].specular;
  return back ? u_material[1].specular_product[i] : u_material[0].specular_product[i];
}
`;

/**
 * glLightModel: its ambient; local_viewer, two_side and separate_specular_color change the equation's
 * shape, so they are the variant's (LOCAL_VIEWER, TWO_SIDE, SEPARATE_SPECULAR), not uniforms.
 */
export const lightModelPars = /* glsl */ `
struct LightModel {
  vec4 ambient;  // a_cs
};
uniform LightModel u_light_model;
`;

/**
 * The transforms of one object: the modelview (affine, as every modelview the scene format can
 * make: its last row is exactly (0, 0, 0, 1), so it is passed as its first three rows and the eye
 * position needs no division by w), the projection, the normal matrix; the normalize mode is the
 * variant's (NORMAL_MODE).
 */
export const transformPars = /* glsl */ `
uniform mat4x3 u_modelview;     // rows 0-2 of the modelview (row 3 is (0, 0, 0, 1))
uniform mat4 u_projection;
uniform mat3 u_normal_matrix;   // inverse-transpose of the modelview's upper 3x3
uniform float u_rescale_factor; // 1 / sqrt(m31^2 + m32^2 + m33^2) of the inverse modelview (GL_RESCALE_NORMAL)

${defines('NORMALS', NORMALS)}

// The eye position of an object-space point: M p (w stays 1).
vec3 eyePosition(vec3 position) {
  return u_modelview * vec4(position, 1.0);
}

// n = inverse-transpose(MV) n, then GL_NORMALIZE, GL_RESCALE_NORMAL or neither.
vec3 eyeNormal(vec3 normal) {
  vec3 n = u_normal_matrix * normal;
  if (NORMAL_MODE == NORMALS_NORMALIZE) return unit(n);
  if (NORMAL_MODE == NORMALS_RESCALE) return n * u_rescale_factor;
  return n;
}
`;

/**
 * What is drawn: the lab's views draw one part of the equation (`u_terms`), some lights
 * (`u_light_set`), or the depth or the object of each fragment (`u_output`); the image itself draws
 * every term of every light, in color. VIEW (the variant's) is 0 for the image, whose programs test
 * none of these, and 1 for the views', which read them as uniforms (one program for every view).
 */
export const viewPars = /* glsl */ `
${defines('TERM', TERMS)}

#if VIEW
uniform int u_terms;      // TERM_* bits
uniform int u_light_set;  // bit i: GL_LIGHTi

bool shown(int term) {
  return (u_terms & term) != 0;
}

bool counted(int light) {
  return (u_light_set & (1 << light)) != 0;
}
#else
bool shown(int term) {
  return true;
}

bool counted(int light) {
  return true;
}
#endif
`;

/** The fragment's output: its color, or its depth or object for the buffer views. */
export const outputPars = /* glsl */ `
${defines('OUTPUT', OUTPUT)}

#if VIEW
uniform int u_output;    // OUTPUT_*
uniform float u_object;  // the object's index + 1 (the ids view)

// depth: z_w in 24 bits, high byte in red; ids: the object in red
vec4 fragmentOutput(vec3 color) {
  if (u_output == OUTPUT_DEPTH) {
    uint z = uint(clamp(gl_FragCoord.z, 0.0, 1.0) * 16777215.0 + 0.5);
    return vec4(float(z >> 16u) / 255.0, float((z >> 8u) & 255u) / 255.0, float(z & 255u) / 255.0, 1.0);
  }
  if (u_output == OUTPUT_IDS) return vec4(u_object / 255.0, 0.0, 0.0, 1.0);
  return vec4(color, 1.0);
}
#else
vec4 fragmentOutput(vec3 color) {
  return vec4(color, 1.0);
}
#endif
`;
