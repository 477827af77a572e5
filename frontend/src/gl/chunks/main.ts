/**
 * The stages' main functions: Gouraud (lighting per vertex, smooth or flat varyings) and the lab's
 * per-fragment extension (eye position and normal interpolated, the same equation per pixel).
 * The variant defines SHADE (flat or smooth), SMOOTH, LIGHTING, TWO_SIDE (two_side with
 * lighting on), SEPARATE_SPECULAR and COLOR_MATERIAL_FRONT / _BACK (gl/shaders.ts). Each point is lit
 * once per side it can show: the side's material and normal are chosen before the equation.
 */

export const gouraudVertex = /* glsl */ `
in vec3 a_position;
in vec3 a_normal;
in vec4 a_color;   // glColor: the mesh's own colors or the object's color

SHADE out vec4 v_front_primary;
#if SEPARATE_SPECULAR
SHADE out vec3 v_front_secondary;
#endif
#if TWO_SIDE
SHADE out vec4 v_back_primary;
#if SEPARATE_SPECULAR
SHADE out vec3 v_back_secondary;
#endif
#endif
out vec3 v_window_w;  // for atPixelCenter

void main() {
  vec3 P = eyePosition(a_position);
  gl_Position = u_projection * vec4(P, 1.0);
  v_window_w = windowTimesW(gl_Position);
#if LIGHTING
  vec3 N = eyeNormal(a_normal);
  LitColor front = lightPoint(P, N, false, a_color);
  v_front_primary = front.primary;
#if SEPARATE_SPECULAR
  v_front_secondary = front.secondary;
#endif
#if TWO_SIDE
  // the back side: the back material and the negated normal (which side shows is known per fragment)
  LitColor back = lightPoint(P, -N, true, a_color);
  v_back_primary = back.primary;
#if SEPARATE_SPECULAR
  v_back_secondary = back.secondary;
#endif
#endif
#else
  // lighting off: the vertex color as it is (clamped)
  v_front_primary = clamp(a_color, 0.0, 1.0);
#endif
}
`;

export const gouraudFragment = /* glsl */ `
SHADE in vec4 v_front_primary;
#if SEPARATE_SPECULAR
SHADE in vec3 v_front_secondary;
#endif
#if TWO_SIDE
SHADE in vec4 v_back_primary;
#if SEPARATE_SPECULAR
SHADE in vec3 v_back_secondary;
#endif
#endif

out vec4 fragColor;

void main() {
#if TWO_SIDE
  // gl_FrontFacing honors glFrontFace: the sign of the window-space area and front_face
  vec4 primary = gl_FrontFacing ? v_front_primary : v_back_primary;
#else
  vec4 primary = v_front_primary;
#endif
#if SMOOTH
  vec2 offset = toPixelCenter();
  primary.rgb = atPixelCenter(primary.rgb, offset);
#endif
#if SEPARATE_SPECULAR
#if TWO_SIDE
  vec3 secondary = gl_FrontFacing ? v_front_secondary : v_back_secondary;
#else
  vec3 secondary = v_front_secondary;
#endif
#if SMOOTH
  secondary = atPixelCenter(secondary, offset);
#endif
  // the color sum: the secondary (separate specular) color is added after interpolation
  fragColor = fragmentOutput(clamp(primary.rgb + secondary, 0.0, 1.0));
#else
  fragColor = fragmentOutput(clamp(primary.rgb, 0.0, 1.0));
#endif
}
`;

/**
 * The rasterizer interpolates from vertex positions snapped to its subpixel grid (SwiftShader: 1/16
 * pixel), the reference from the exact ones. The window position of the exact vertex, interpolated
 * like every attribute, says which point q of the exact triangle the interpolated values belong to;
 * one step along the attribute's screen-space gradient carries them from q to the pixel center p.
 * The vertex passes its window position times its clip w, (x_w w, y_w w, w): a linear function of the
 * clip position, so that clipping and perspective-correct interpolation carry it exactly, and q is
 * one division away.
 */
export const windowPosition = /* glsl */ `
uniform vec2 u_viewport;  // width, height

// (x_w * w, y_w * w, w) of a clip position: x_w = (x / w + 1) * width / 2, and y_w alike
vec3 windowTimesW(vec4 clip) {
  return vec3((clip.xy + clip.w) * (0.5 * u_viewport), clip.w);
}
`;

export const pixelCenter = /* glsl */ `
in vec3 v_window_w;  // windowTimesW of the exact vertices, interpolated

// From the point q of the exact triangle that this fragment's values belong to, to the pixel center;
// once per fragment.
vec2 toPixelCenter() {
  return gl_FragCoord.xy - v_window_w.xy / v_window_w.z;
}

vec3 atPixelCenter(vec3 a, vec2 offset) {
  return a + dFdx(a) * offset.x + dFdy(a) * offset.y;
}

vec4 atPixelCenter(vec4 a, vec2 offset) {
  return a + dFdx(a) * offset.x + dFdy(a) * offset.y;
}
`;

export const phongVertex = /* glsl */ `
in vec3 a_position;
in vec3 a_normal;
in vec4 a_color;

out vec3 v_eye_position;
out vec3 v_eye_normal;
#if USES_COLOR
out vec4 v_color;
#endif
out vec3 v_window_w;  // for atPixelCenter

void main() {
  vec3 P = eyePosition(a_position);
  gl_Position = u_projection * vec4(P, 1.0);
  v_window_w = windowTimesW(gl_Position);
  v_eye_position = P;
  v_eye_normal = eyeNormal(a_normal);
#if USES_COLOR
  v_color = a_color;
#endif
}
`;

export const phongFragment = /* glsl */ `
in vec3 v_eye_position;
in vec3 v_eye_normal;
#if USES_COLOR
in vec4 v_color;
#endif

out vec4 fragColor;

void main() {
  vec2 offset = toPixelCenter();
  vec3 P = atPixelCenter(v_eye_position, offset);
  vec3 N = unit(atPixelCenter(v_eye_normal, offset));  // renormalized at each pixel
#if USES_COLOR
  vec4 color = atPixelCenter(v_color, offset);
#else
  vec4 color = vec4(0.0);  // no glColorMaterial: the material keeps its own colors
#endif
  // the side this fragment shows, chosen before the equation: the back material and the negated normal
#if TWO_SIDE
  bool back = !gl_FrontFacing;
#else
  bool back = false;
#endif
  LitColor lit = lightPoint(P, back ? -N : N, back, color);
  fragColor = fragmentOutput(clamp(lit.primary.rgb + lit.secondary, 0.0, 1.0));
}
`;
