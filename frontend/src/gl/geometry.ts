/**
 * A mesh on the GPU: one vertex array object with float32 positions, normals and (where the mesh has
 * them) colors, and uint32 indices, drawn as GL_TRIANGLES in list order. Uploaded once per mesh; every
 * upload is counted in the stats.
 */
import { triangleCount, vertexCount, type Mesh } from '../meshes/mesh';
import type { RenderStats } from './stats';

/** The attribute locations every program binds (bound before linking, so one VAO serves all variants). */
export const ATTRIBUTES = { a_position: 0, a_normal: 1, a_color: 2 } as const;

export interface Geometry {
  vao: WebGLVertexArrayObject;
  buffers: WebGLBuffer[];
  /** the uint32 indices (also bound by the vertex arrays that draw from shaded vertices, gl/feedback.ts) */
  indexBuffer: WebGLBuffer;
  /** by feedback layout key: the vertex arrays that draw these indices from shaded vertices (gl/feedback.ts) */
  shadedArrays: Map<string, WebGLVertexArrayObject>;
  indexCount: number;
  hasColors: boolean;
  vertexCount: number;
  triangleCount: number;
}

function upload(gl: WebGL2RenderingContext, target: number, data: ArrayBufferView, stats: RenderStats): WebGLBuffer {
  const buffer = gl.createBuffer();
  gl.bindBuffer(target, buffer);
  gl.bufferData(target, data, gl.STATIC_DRAW);
  stats.bufferUploads++;
  stats.bufferBytes += data.byteLength;
  return buffer;
}

export function createGeometry(gl: WebGL2RenderingContext, mesh: Mesh, stats: RenderStats): Geometry {
  const vao = gl.createVertexArray();
  gl.bindVertexArray(vao);
  const buffers: WebGLBuffer[] = [];
  const attribute = (loc: number, data: Float64Array, size: number): void => {
    buffers.push(upload(gl, gl.ARRAY_BUFFER, Float32Array.from(data), stats));
    gl.enableVertexAttribArray(loc);
    gl.vertexAttribPointer(loc, size, gl.FLOAT, false, 0, 0);
  };
  attribute(ATTRIBUTES.a_position, mesh.positions, 3);
  attribute(ATTRIBUTES.a_normal, mesh.normals, 3);
  if (mesh.colors !== null) attribute(ATTRIBUTES.a_color, mesh.colors, 4);
  else gl.disableVertexAttribArray(ATTRIBUTES.a_color); // the object's color, set per draw as a constant attribute
  const indexBuffer = upload(gl, gl.ELEMENT_ARRAY_BUFFER, mesh.indices, stats);
  buffers.push(indexBuffer);
  gl.bindVertexArray(null);
  return {
    vao, buffers, indexBuffer, shadedArrays: new Map(), indexCount: mesh.indices.length, hasColors: mesh.colors !== null,
    vertexCount: vertexCount(mesh), triangleCount: triangleCount(mesh),
  };
}

export function deleteGeometry(gl: WebGL2RenderingContext, g: Geometry): void {
  for (const vao of g.shadedArrays.values()) gl.deleteVertexArray(vao);
  gl.deleteVertexArray(g.vao);
  for (const b of g.buffers) gl.deleteBuffer(b);
}
