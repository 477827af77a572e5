/**
 * Programs as plain data (twgl.js's programInfo): the program, its attribute locations and a setter
 * per active uniform, found once at link time. `setUniforms(info, {name: value})` sets by name.
 */
import type { RenderStats } from './stats';

export type UniformValue = number | boolean | ArrayLike<number>;

export interface ProgramInfo {
  program: WebGLProgram;
  attributes: Record<string, number>;
  uniforms: Map<string, (value: UniformValue) => void>;
}

export class ShaderError extends Error {
  override name = 'ShaderError';
}

function compile(gl: WebGL2RenderingContext, type: number, source: string, stats: RenderStats): WebGLShader {
  const shader = gl.createShader(type);
  if (shader === null) throw new ShaderError('cannot create a shader (the WebGL context may be lost)');
  gl.shaderSource(shader, source);
  gl.compileShader(shader);
  stats.shaderCompiles++;
  if (gl.getShaderParameter(shader, gl.COMPILE_STATUS) !== true) {
    const log = gl.getShaderInfoLog(shader) ?? '';
    gl.deleteShader(shader);
    throw new ShaderError(`${type === gl.VERTEX_SHADER ? 'vertex' : 'fragment'} shader: ${log}`);
  }
  return shader;
}

function setterFor(gl: WebGL2RenderingContext, type: number, loc: WebGLUniformLocation, stats: RenderStats):
(value: UniformValue) => void {
  const f32 = (v: UniformValue): Float32Array => Float32Array.from(v as ArrayLike<number>);
  const count = (): void => {
    stats.uniformUpdates++;
  };
  switch (type) {
    case gl.FLOAT:
      return (v) => { count(); gl.uniform1f(loc, v as number); };
    case gl.FLOAT_VEC2:
      return (v) => { count(); gl.uniform2fv(loc, f32(v)); };
    case gl.FLOAT_VEC3:
      return (v) => { count(); gl.uniform3fv(loc, f32(v)); };
    case gl.FLOAT_VEC4:
      return (v) => { count(); gl.uniform4fv(loc, f32(v)); };
    case gl.INT:
      return (v) => { count(); gl.uniform1i(loc, v as number); };
    case gl.BOOL:
      return (v) => { count(); gl.uniform1i(loc, v === true || v === 1 ? 1 : 0); };
    case gl.FLOAT_MAT3:
      return (v) => { count(); gl.uniformMatrix3fv(loc, false, f32(v)); };
    case gl.FLOAT_MAT4x3:
      return (v) => { count(); gl.uniformMatrix4x3fv(loc, false, f32(v)); };
    case gl.FLOAT_MAT4:
      return (v) => { count(); gl.uniformMatrix4fv(loc, false, f32(v)); };
    default:
      throw new ShaderError(`unsupported uniform type 0x${type.toString(16)}`);
  }
}

/**
 * Compile and link a program (counted in `stats`), attributes at fixed locations, and find its uniforms.
 * `captured`: the vertex outputs transform feedback writes, interleaved in this order.
 */
export function createProgramInfo(gl: WebGL2RenderingContext, vertex: string, fragment: string,
  attributeLocations: Record<string, number>, stats: RenderStats, captured: readonly string[] = []): ProgramInfo {
  const vs = compile(gl, gl.VERTEX_SHADER, vertex, stats);
  const fs = compile(gl, gl.FRAGMENT_SHADER, fragment, stats);
  const program = gl.createProgram();
  gl.attachShader(program, vs);
  gl.attachShader(program, fs);
  for (const [name, loc] of Object.entries(attributeLocations)) gl.bindAttribLocation(program, loc, name);
  if (captured.length > 0) gl.transformFeedbackVaryings(program, captured, gl.INTERLEAVED_ATTRIBS);
  gl.linkProgram(program);
  stats.programLinks++;
  gl.deleteShader(vs);
  gl.deleteShader(fs);
  if (gl.getProgramParameter(program, gl.LINK_STATUS) !== true) {
    const log = gl.getProgramInfoLog(program) ?? '';
    gl.deleteProgram(program);
    throw new ShaderError(`link: ${log}`);
  }
  const attributes: Record<string, number> = {};
  const nAttributes = gl.getProgramParameter(program, gl.ACTIVE_ATTRIBUTES) as number;
  for (let i = 0; i < nAttributes; i++) {
    const info = gl.getActiveAttrib(program, i);
    if (info !== null) attributes[info.name] = gl.getAttribLocation(program, info.name);
  }
  const uniforms = new Map<string, (value: UniformValue) => void>();
  const nUniforms = gl.getProgramParameter(program, gl.ACTIVE_UNIFORMS) as number;
  for (let i = 0; i < nUniforms; i++) {
    const info = gl.getActiveUniform(program, i);
    if (info === null) continue;
    // an array of basic type is reported as "name[0]" with its size; set its items as "name[i]"
    const base = info.name.endsWith('[0]') ? info.name.slice(0, -3) : info.name;
    for (let k = 0; k < info.size; k++) {
      const name = info.size > 1 || info.name.endsWith('[0]') ? `${base}[${k}]` : info.name;
      const loc = gl.getUniformLocation(program, name);
      if (loc !== null) uniforms.set(name, setterFor(gl, info.type, loc, stats));
    }
  }
  return { program, attributes, uniforms };
}

/** Set uniforms by name; a uniform the program does not use (optimized out) is skipped. */
export function setUniforms(info: ProgramInfo, values: Record<string, UniformValue>): void {
  for (const [name, value] of Object.entries(values)) info.uniforms.get(name)?.(value);
}
