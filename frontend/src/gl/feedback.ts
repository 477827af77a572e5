/**
 * Each vertex shaded once. An indexed mesh names most of its vertices in several triangles (a
 * sphere's, in six), and a GPU shades a vertex again whenever its post-transform cache has lost it:
 * SwiftShader's holds 64 vertices, direct-mapped by index, and on a miss shades the next four
 * entries of the index stream, so a 100k-triangle sphere is shaded about four times per vertex.
 * Here an object's vertices are shaded once per frame by the variant's own vertex stage, captured
 * by transform feedback (rasterization discarded), and its triangles are then drawn, in their
 * order, from the captured values by a vertex stage that only passes them on (shaders.ts
 * `feedbackSources`). The values are the same float32s either way, so the pixels are too.
 */
import type { Geometry } from './geometry';
import { passOnAttribute, type Varying } from './shaders';
import type { RenderStats } from './stats';

/** Where each captured value lies in a vertex of the feedback buffer (interleaved float32). */
export interface Layout {
  /** bytes per vertex */
  stride: number;
  /** the pass-on stage's attributes: `a_clip` (gl_Position), then `a_<name>` per varying */
  attributes: readonly { name: string; size: number; offset: number }[];
  /** the outputs captured, in buffer order: gl_Position and the varyings */
  captured: readonly string[];
  /** equal for two layouts exactly when they are the same */
  key: string;
}

export function layoutOf(varyings: readonly Varying[]): Layout {
  const attributes: { name: string; size: number; offset: number }[] = [];
  let offset = 0;
  for (const [name, size] of [['a_clip', 4] as const, ...varyings.map((v) => [passOnAttribute(v), v.type === 'vec4' ? 4 : 3] as const)]) {
    attributes.push({ name, size, offset });
    offset += size * 4;
  }
  return {
    stride: offset, attributes, captured: ['gl_Position', ...varyings.map((v) => v.name)],
    key: attributes.map((a) => `${a.name}:${a.size}`).join(','),
  };
}

/** The pass-on stage's attribute locations (bound before linking): in buffer order. */
export function passOnLocations(layout: Layout): Record<string, number> {
  return Object.fromEntries(layout.attributes.map((a, k) => [a.name, k]));
}

export class VertexFeedback {
  private readonly feedback: WebGLTransformFeedback;
  private readonly buffer: WebGLBuffer;
  /** bytes the buffer holds: grown to the largest object shaded so far, never shrunk */
  private capacity = 0;

  constructor(private readonly gl: WebGL2RenderingContext, private readonly stats: RenderStats) {
    this.feedback = gl.createTransformFeedback();
    this.buffer = gl.createBuffer();
  }

  /**
   * Shade every vertex of `geometry` with the program in use (a variant's `shade` program, its
   * uniforms set) into the feedback buffer, laid out as `layout`. The current constant attributes
   * (an object's color) are read as the triangles' draw would read them.
   */
  shade(geometry: Geometry, layout: Layout): void {
    const gl = this.gl;
    const bytes = geometry.vertexCount * layout.stride;
    if (bytes > this.capacity) {
      // a new object size or layout: no drag of a slider gets here (counted as an upload, which it is not quite)
      gl.bindBuffer(gl.TRANSFORM_FEEDBACK_BUFFER, this.buffer);
      gl.bufferData(gl.TRANSFORM_FEEDBACK_BUFFER, bytes, gl.DYNAMIC_COPY);
      gl.bindBuffer(gl.TRANSFORM_FEEDBACK_BUFFER, null);
      this.capacity = bytes;
      this.stats.bufferUploads++;
      this.stats.bufferBytes += bytes;
    }
    gl.bindVertexArray(geometry.vao);
    gl.enable(gl.RASTERIZER_DISCARD);
    gl.bindTransformFeedback(gl.TRANSFORM_FEEDBACK, this.feedback);
    gl.bindBufferBase(gl.TRANSFORM_FEEDBACK_BUFFER, 0, this.buffer);
    gl.beginTransformFeedback(gl.POINTS);
    gl.drawArrays(gl.POINTS, 0, geometry.vertexCount);
    gl.endTransformFeedback();
    // unbound before the buffer is read as vertex attributes (WebGL forbids both at once)
    gl.bindBufferBase(gl.TRANSFORM_FEEDBACK_BUFFER, 0, null);
    gl.bindTransformFeedback(gl.TRANSFORM_FEEDBACK, null);
    gl.disable(gl.RASTERIZER_DISCARD);
    this.stats.drawCalls++;
  }

  /**
   * Bind the vertex array that draws `geometry`'s triangles from the vertices `shade` wrote: made
   * once per geometry and layout, kept (and deleted) with the geometry.
   */
  bindShaded(geometry: Geometry, layout: Layout): void {
    const gl = this.gl;
    let vao = geometry.shadedArrays.get(layout.key);
    if (vao === undefined) {
      vao = gl.createVertexArray();
      gl.bindVertexArray(vao);
      gl.bindBuffer(gl.ARRAY_BUFFER, this.buffer);
      for (const [k, a] of layout.attributes.entries()) {
        gl.enableVertexAttribArray(k);
        gl.vertexAttribPointer(k, a.size, gl.FLOAT, false, layout.stride, a.offset);
      }
      gl.bindBuffer(gl.ELEMENT_ARRAY_BUFFER, geometry.indexBuffer);
      gl.bindBuffer(gl.ARRAY_BUFFER, null);
      geometry.shadedArrays.set(layout.key, vao);
    }
    gl.bindVertexArray(vao);
  }
}
