/** Shared by every shader: the version line, precision, the lab's limits and `unit`. */
import { MAX_LIGHTS } from '../constants';

export const version = /* glsl */ `#version 300 es`;

export const common = /* glsl */ `
precision highp float;
precision highp int;

#define MAX_LIGHTS ${MAX_LIGHTS}

// v scaled to unit length; a zero vector stays zero (normalize(0) would be NaN). One inverse square
// root and a multiply, as Mesa's vertex programs normalize (RSQ), not a length and a division.
vec3 unit(vec3 v) {
  float vv = dot(v, v);
  return vv > 0.0 ? v * inversesqrt(vv) : vec3(0.0);
}
`;
