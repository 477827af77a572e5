/**
 * The stages' main functions: Gouraud (lighting per vertex, smooth or flat varyings) and the lab's
 * per-fragment extension (eye position and normal interpolated, the same equation per pixel).
 * SHADE is `flat` or `smooth`, defined by the variant.
 */

export const gouraudVertex = /* glsl */ `
in vec3 a_position;
in vec3 a_normal;
in vec4 a_color;   // glColor: the mesh's own colors or the object's color

SHADE out vec4 v_front_primary;
SHADE out vec3 v_front_secondary;
SHADE out vec4 v_back_primary;
SHADE out vec3 v_back_secondary;
out vec3 v_clip_xyw;  // for atPixelCenter

void main() {
  vec4 eye = u_modelview * vec4(a_position, 1.0);
  gl_Position = u_projection * eye;
  v_clip_xyw = gl_Position.xyw;
  if (!u_lighting) {
    // lighting off: the vertex color as it is (clamped)
    v_front_primary = clamp(a_color, 0.0, 1.0);
    v_front_secondary = vec3(0.0);
    v_back_primary = v_front_primary;
    v_back_secondary = v_front_secondary;
    return;
  }
  vec3 P = eye.xyz / eye.w;
  vec3 N = eyeNormal(a_normal);
  LitColor front = lightPoint(P, N, materialTerms(u_material[0], u_color_material_mode[0], a_color));
  LitColor back = front;
  if (u_light_model.two_side) {
    // the back side: the back material and the negated normal
    back = lightPoint(P, -N, materialTerms(u_material[1], u_color_material_mode[1], a_color));
  }
  v_front_primary = front.primary;
  v_front_secondary = front.secondary;
  v_back_primary = back.primary;
  v_back_secondary = back.secondary;
}
`;

export const gouraudFragment = /* glsl */ `
uniform bool u_two_side_lit;  // two_side and lighting: back-facing fragments take the back colors

SHADE in vec4 v_front_primary;
SHADE in vec3 v_front_secondary;
SHADE in vec4 v_back_primary;
SHADE in vec3 v_back_secondary;

out vec4 fragColor;

void main() {
  // gl_FrontFacing honors glFrontFace: the sign of the window-space area and front_face
  bool useBack = u_two_side_lit && !gl_FrontFacing;
  vec4 primary = useBack ? v_back_primary : v_front_primary;
  vec3 secondary = useBack ? v_back_secondary : v_front_secondary;
#if SMOOTH
  primary.rgb = atPixelCenter(primary.rgb);
  secondary = atPixelCenter(secondary);
#endif
  // the color sum: the secondary (separate specular) color is added after interpolation
  fragColor = fragmentOutput(clamp(primary.rgb + secondary, 0.0, 1.0));
}
`;

/**
 * The rasterizer interpolates from vertex positions snapped to its subpixel grid (SwiftShader: 1/16
 * pixel), the reference from the exact ones. The clip position, interpolated like every attribute, says
 * which point q of the exact triangle the interpolated values belong to; one step along the
 * attribute's screen-space gradient carries them from q to the pixel center p.
 */
export const pixelCenter = /* glsl */ `
uniform vec2 u_viewport;  // width, height
in vec3 v_clip_xyw;       // the clip position's x, y and w

vec3 atPixelCenter(vec3 a) {
  vec2 q = (v_clip_xyw.xy / v_clip_xyw.z + 1.0) * 0.5 * u_viewport;
  vec2 d = gl_FragCoord.xy - q;
  return a + dFdx(a) * d.x + dFdy(a) * d.y;
}
`;

export const phongVertex = /* glsl */ `
in vec3 a_position;
in vec3 a_normal;
in vec4 a_color;

out vec3 v_eye_position;
out vec3 v_eye_normal;
out vec4 v_color;
out vec3 v_clip_xyw;  // for atPixelCenter

void main() {
  vec4 eye = u_modelview * vec4(a_position, 1.0);
  gl_Position = u_projection * eye;
  v_clip_xyw = gl_Position.xyw;
  v_eye_position = eye.xyz / eye.w;
  v_eye_normal = eyeNormal(a_normal);
  v_color = a_color;
}
`;

export const phongFragment = /* glsl */ `
in vec3 v_eye_position;
in vec3 v_eye_normal;
in vec4 v_color;

out vec4 fragColor;

void main() {
  vec3 P = atPixelCenter(v_eye_position);
  vec3 N = unit(atPixelCenter(v_eye_normal));  // renormalized at each pixel
  vec4 color = vec4(atPixelCenter(v_color.rgb), atPixelCenter(vec3(v_color.a)).x);
  bool useBack = u_light_model.two_side && !gl_FrontFacing;
  LitColor lit;
  if (useBack) lit = lightPoint(P, -N, materialTerms(u_material[1], u_color_material_mode[1], color));
  else lit = lightPoint(P, N, materialTerms(u_material[0], u_color_material_mode[0], color));
  fragColor = fragmentOutput(clamp(lit.primary.rgb + lit.secondary, 0.0, 1.0));
}
`;
