/** Shared by every shader: the version line, precision, the lab's limits and `unit`. */
import { MAX_LIGHTS } from '../constants';

export const version = /* glsl */ `#version 300 es`;

export const common = /* glsl */ `
precision highp float;
precision highp int;

#define MAX_LIGHTS ${MAX_LIGHTS}

// v scaled to unit length; a zero vector stays zero (normalize(0) would be NaN).
vec3 unit(vec3 v) {
  float len = length(v);
  return len > 0.0 ? v / len : vec3(0.0);
}
`;
