/**
 * Counters of the work the GPU is given, exposed as `window.lightlab.stats`: a slider that moves a
 * light or material value must leave `shaderCompiles` and `bufferUploads` where they were.
 */
export interface RenderStats {
  /** gl.compileShader calls */
  shaderCompiles: number;
  /** gl.linkProgram calls */
  programLinks: number;
  /** gl.bufferData / gl.bufferSubData calls */
  bufferUploads: number;
  /** bytes handed to those calls */
  bufferBytes: number;
  /** frames drawn */
  frames: number;
  /** draw calls issued, in all frames */
  drawCalls: number;
  /** gl.uniform* calls, in all frames */
  uniformUpdates: number;
  /** CPU time of the last frame's draw (ms): setting state and issuing the calls */
  lastFrameMs: number;
}

export function newStats(): RenderStats {
  return { shaderCompiles: 0, programLinks: 0, bufferUploads: 0, bufferBytes: 0, frames: 0, drawCalls: 0,
    uniformUpdates: 0, lastFrameMs: 0 };
}
