/**
 * `window.lightlab`, the automation interface (docs/automation.md), for links, tests and benchmarks:
 * `ready`, `loadScene(scene)`, `getScene()`, `snapshot()`, plus `stats` (the GPU work counters) and
 * `benchmark(...)` (frame times).
 */
import type { RenderStats } from '../gl/stats';
import type { FilledScene } from '../scene';
import type { Lab } from './lab';

export interface FrameTimes {
  frames: number;
  triangles: number;
  /** per frame: CPU time issuing the frame plus the wait for the GPU to finish it (ms) */
  medianMs: number;
  p95Ms: number;
  meanMs: number;
  minMs: number;
  maxMs: number;
  shaderCompiles: number;
  bufferUploads: number;
}

export interface LightlabApi {
  /** resolves once the app has drawn its first frame */
  ready: Promise<void>;
  /** validate, draw, resolve once a frame of it is drawn; rejects with the validation error */
  loadScene(scene: unknown): Promise<FilledScene>;
  /** the current scene, every default filled in */
  getScene(): FilledScene;
  /** a PNG data URL of the drawing buffer */
  snapshot(): Promise<string>;
  /** counters of shader compiles, buffer uploads, frames */
  stats: RenderStats;
  /**
   * Draw `frames` frames back to back, each waited for (gl.readPixels of one pixel), and time
   * them; with `vary`, change the first light's diffuse color before each, as a dragged slider does.
   */
  benchmark(options?: { frames?: number; vary?: boolean }): FrameTimes;
}

declare global {
  interface Window {
    lightlab: LightlabApi;
  }
}

function percentile(sorted: number[], p: number): number {
  if (sorted.length === 0) return 0;
  return sorted[Math.min(sorted.length - 1, Math.floor(p * sorted.length))] as number;
}

export function benchmark(lab: Lab, options: { frames?: number; vary?: boolean } = {}): FrameTimes {
  const frames = options.frames ?? 60;
  const renderer = lab.renderer;
  const gl = renderer.gl;
  const pixel = new Uint8Array(4);
  const before = { ...renderer.stats };
  const times: number[] = [];
  let scene = lab.scene;
  for (let i = 0; i < frames; i++) {
    if (options.vary === true && scene.lights.length > 0) {
      const light = scene.lights[0];
      if (light !== undefined) {
        const v = 0.5 + 0.5 * Math.sin(i / 5);
        scene = { ...scene, lights: [{ ...light, diffuse: [v, 0.8, 1 - v, 1] }, ...scene.lights.slice(1)] };
      }
    }
    const t0 = performance.now();
    renderer.draw(scene);
    gl.readPixels(0, 0, 1, 1, gl.RGBA, gl.UNSIGNED_BYTE, pixel);
    times.push(performance.now() - t0);
  }
  const sorted = [...times].sort((a, b) => a - b);
  return {
    frames,
    triangles: renderer.triangleCount(scene),
    medianMs: percentile(sorted, 0.5),
    p95Ms: percentile(sorted, 0.95),
    meanMs: times.reduce((a, b) => a + b, 0) / Math.max(1, times.length),
    minMs: sorted[0] ?? 0,
    maxMs: sorted.at(-1) ?? 0,
    shaderCompiles: renderer.stats.shaderCompiles - before.shaderCompiles,
    bufferUploads: renderer.stats.bufferUploads - before.bufferUploads,
  };
}
