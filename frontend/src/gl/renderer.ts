/**
 * The WebGL2 renderer: a scene is data, and drawing it is a function of it. Geometry is uploaded
 * once per distinct mesh and programs are compiled once per variant (gl/shaders.ts: the lights enabled
 * and the state that shapes the equation) and kept; drawing a frame sets uniforms
 * and issues one draw call per visible object, in array order (painter's order without the depth test),
 * after a pass that lights the object's vertices once where the equation is evaluated per vertex
 * (gl/feedback.ts).
 *
 * Per frame, on the CPU in float64: the view and projection matrices, each light placed in eye
 * coordinates by the modelview of its frame, each object's modelview, normal matrix and rescale
 * factor (src/transforms.ts, src/lighting). The GPU does the rest exactly as the fixed-function
 * pipeline: lighting per vertex (or per fragment), clipping against near and far, rasterization,
 * GL_LESS depth test, face culling with glFrontFace.
 */
import { materialOfSide, placeLight, type EyeLight, type MaterialTerms, type Side } from '../lighting';
import { AssetLoader, buildMesh, meshKey, type Mesh } from '../meshes/build';
import type { FilledLightModel, FilledScene, MeshSpec } from '../scene';
import { SceneError } from '../scene';
import { compose, multiply, normalMatrix, projectionMatrix, rescaleFactor, viewMatrix } from '../transforms';
import { ALL_LIGHTS, ALL_TERMS, MAX_LIGHTS, OUTPUT } from './constants';
import { layoutOf, passOnLocations, VertexFeedback, type Layout } from './feedback';
import { ATTRIBUTES, createGeometry, deleteGeometry, type Geometry } from './geometry';
import { createProgramInfo, setUniforms, type ProgramInfo, type UniformValue } from './program';
import { feedbackSources, shaderSource, shadesOnce, shadingFor, variantFor, variantKey, type Variant } from './shaders';
import { lightPosition, sideState } from './state';
import { newStats, type RenderStats } from './stats';


/** The WebGL context the lab needs: an opaque RGB framebuffer, no multisampling, kept for snapshots. */
export const CONTEXT_ATTRIBUTES: WebGLContextAttributes = {
  alpha: false,
  antialias: false,
  depth: true,
  stencil: false,
  premultipliedAlpha: false,
  preserveDrawingBuffer: true,
  powerPreference: 'high-performance',
};

/**
 * Size the canvas's drawing buffer to the viewport. Its size on screen is the page's to choose
 * (the buffer's own size in CSS pixels unless the page scales it down to fit).
 */
export function fitCanvas(canvas: HTMLCanvasElement, width: number, height: number): void {
  if (canvas.width !== width) canvas.width = width;
  if (canvas.height !== height) canvas.height = height;
}

/**
 * What a frame draws. The image is the scene as it is (every term, every light, in color); the
 * lab's views draw it per vertex or per fragment whatever the scene says, one part of the equation
 * (`terms`, TERMS bits), some lights (`lights`, bit i: GL_LIGHTi), or each fragment's depth (24 bits
 * in RGB) or object (its index + 1 in red).
 */
export interface View {
  lighting?: 'scene' | 'per-vertex' | 'per-fragment';
  terms?: number;
  lights?: number;
  output?: keyof typeof OUTPUT;
}

/**
 * A variant's programs. Where its vertices are shaded once (shaders.ts `shadesOnce`), `shade` lights
 * each vertex into the feedback buffer, laid out as `layout`, and `draw` rasterizes the triangles
 * from it (gl/feedback.ts); otherwise `draw` is the variant's program, drawn from the mesh directly.
 */
interface VariantPrograms {
  draw: ProgramInfo;
  shaded: { shade: ProgramInfo; layout: Layout } | null;
}

export class WebGLUnavailable extends Error {
  override name = 'WebGLUnavailable';
}

/** A cache key per mesh description object: inline meshes can be large, so their key is computed once. */
const keys = new WeakMap<object, string>();
function keyOf(spec: MeshSpec): string {
  let key = keys.get(spec);
  if (key === undefined) {
    key = meshKey(spec);
    keys.set(spec, key);
  }
  return key;
}

export class Renderer {
  readonly gl: WebGL2RenderingContext;
  readonly stats: RenderStats = newStats();
  /** by variantKey: each variant is compiled once, the first time a frame needs it */
  private readonly programs = new Map<string, VariantPrograms>();
  private readonly geometry = new Map<string, Geometry>();
  /** meshes kept whatever the image needs (`keepMeshesOf`) */
  private kept = new Set<string>();
  private readonly assets: AssetLoader;
  /** where each object's vertices are shaded, once per frame */
  private readonly feedback: VertexFeedback;
  /** the offscreen framebuffer the views are drawn into (never the canvas's) */
  private offscreen: { fbo: WebGLFramebuffer; color: WebGLRenderbuffer; depth: WebGLRenderbuffer; width: number; height: number } | null = null;

  constructor(readonly canvas: HTMLCanvasElement, assets = new AssetLoader()) {
    const gl = canvas.getContext('webgl2', CONTEXT_ATTRIBUTES);
    if (gl === null) throw new WebGLUnavailable('this browser gives no WebGL2 context');
    this.gl = gl;
    this.assets = assets;
    this.feedback = new VertexFeedback(gl, this.stats);
  }

  private program(variant: Variant): VariantPrograms {
    const key = variantKey(variant);
    let programs = this.programs.get(key);
    if (programs === undefined) {
      const source = shaderSource(variant);
      if (shadesOnce(variant)) {
        const { shade, draw } = feedbackSources(source);
        const layout = layoutOf(source.varyings);
        programs = {
          draw: createProgramInfo(this.gl, draw.vertex, draw.fragment, passOnLocations(layout), this.stats),
          shaded: { shade: createProgramInfo(this.gl, shade.vertex, shade.fragment, ATTRIBUTES, this.stats, layout.captured), layout },
        };
      } else {
        programs = { draw: createProgramInfo(this.gl, source.vertex, source.fragment, ATTRIBUTES, this.stats), shaded: null };
      }
      this.programs.set(key, programs);
    }
    return programs;
  }

  /**
   * Compile now the programs `scene` is drawn with: its image's, and its views' (as the scene says,
   * per vertex and per fragment), so that opening a view never waits for a compile (`prepare` compiles the image's
   * only). Without a scene (before the first) there is nothing to compile yet.
   */
  warmUp(scene?: FilledScene): void {
    if (scene === undefined) return;
    const placed = placedLights(scene, viewMatrix(scene));
    this.program(variantFor(scene, placed, this.shading(scene, 'scene')));
    for (const lighting of ['scene', 'per-vertex', 'per-fragment'] as const) {
      this.program(variantFor(scene, placed, this.shading(scene, lighting), true));
    }
  }

  private shading(scene: FilledScene, lighting: NonNullable<View['lighting']>): ReturnType<typeof shadingFor> {
    return shadingFor(lighting === 'scene' ? scene : { ...scene, per_fragment_lighting: lighting === 'per-fragment' });
  }

  /**
   * Keep the meshes of `scene` on the GPU whatever the image's scene becomes (null: none kept): a
   * second scene drawn beside the image (a mistake's fix) must not be uploaded again each time the
   * image's own meshes change.
   */
  keepMeshesOf(scene: FilledScene | null): void {
    this.kept = new Set(scene?.objects.map((o) => keyOf(o.mesh)) ?? []);
  }

  /**
   * Make sure the GPU has every mesh of `scene` (fetching assets from the service), and release
   * the meshes no object uses any more (unless `release` is false: a second scene drawn beside the
   * image, whose meshes must not take the image's away; nor those `keepMeshesOf` keeps). Rejects
   * with a SceneError naming an asset that cannot be had.
   */
  async prepare(scene: FilledScene, release = true): Promise<void> {
    const wanted = new Set<string>();
    await Promise.all(scene.objects.map(async (obj, k) => {
      const key = keyOf(obj.mesh);
      wanted.add(key);
      if (this.geometry.has(key)) return;
      let mesh: Mesh | null = buildMesh(obj.mesh);
      if (mesh === null && 'asset' in obj.mesh) {
        try {
          mesh = await this.assets.load(obj.mesh.asset);
        } catch (err) {
          throw new SceneError(`objects[${k}].mesh.asset`, err instanceof Error ? err.message : String(err));
        }
      }
      if (mesh !== null && !this.geometry.has(key)) this.geometry.set(key, createGeometry(this.gl, mesh, this.stats));
    }));
    for (const [key, g] of release ? this.geometry : []) {
      if (!wanted.has(key) && !this.kept.has(key)) {
        deleteGeometry(this.gl, g);
        this.geometry.delete(key);
      }
    }
    // the image's program, here rather than in the next frame's draw
    this.program(variantFor(scene, placedLights(scene, viewMatrix(scene)), shadingFor(scene)));
  }

  /** Whether `draw(scene)` can run now, without uploading or fetching anything. */
  isPrepared(scene: FilledScene): boolean {
    return scene.objects.every((obj) => this.geometry.has(keyOf(obj.mesh)));
  }

  /** Triangles the scene's visible objects draw (before culling and clipping). */
  triangleCount(scene: FilledScene): number {
    return scene.objects.reduce((n, o) => n + (o.visible ? this.geometry.get(keyOf(o.mesh))?.triangleCount ?? 0 : 0), 0);
  }

  /** Draw one frame of `scene` (prepared) into the canvas: the image. */
  draw(scene: FilledScene): void {
    const started = performance.now();
    fitCanvas(this.canvas, scene.viewport.width, scene.viewport.height);
    this.render(scene, {});
    this.stats.frames++;
    this.stats.lastFrameMs = performance.now() - started;
  }

  /**
   * Draw a view of `scene` (prepared) offscreen, never into the canvas, and read it back:
   * (height * width * 4) RGBA bytes, row 0 at the top.
   */
  drawView(scene: FilledScene, view: View): Uint8Array {
    const gl = this.gl;
    const { width, height } = scene.viewport;
    const target = this.framebuffer(width, height);
    gl.bindFramebuffer(gl.FRAMEBUFFER, target);
    try {
      this.render(scene, view);
      const pixels = new Uint8Array(width * height * 4);
      gl.readPixels(0, 0, width, height, gl.RGBA, gl.UNSIGNED_BYTE, pixels);
      const flipped = new Uint8Array(pixels.length);
      const row = width * 4;
      for (let y = 0; y < height; y++) flipped.set(pixels.subarray((height - 1 - y) * row, (height - y) * row), y * row);
      return flipped;
    } finally {
      gl.bindFramebuffer(gl.FRAMEBUFFER, null);
    }
  }

  private framebuffer(width: number, height: number): WebGLFramebuffer {
    const gl = this.gl;
    const o = this.offscreen;
    if (o !== null && o.width === width && o.height === height) return o.fbo;
    if (o !== null) {
      gl.deleteFramebuffer(o.fbo);
      gl.deleteRenderbuffer(o.color);
      gl.deleteRenderbuffer(o.depth);
    }
    const fbo = gl.createFramebuffer();
    const color = gl.createRenderbuffer();
    const depth = gl.createRenderbuffer();
    gl.bindRenderbuffer(gl.RENDERBUFFER, color);
    gl.renderbufferStorage(gl.RENDERBUFFER, gl.RGBA8, width, height);
    gl.bindRenderbuffer(gl.RENDERBUFFER, depth);
    gl.renderbufferStorage(gl.RENDERBUFFER, gl.DEPTH_COMPONENT24, width, height);
    gl.bindFramebuffer(gl.FRAMEBUFFER, fbo);
    gl.framebufferRenderbuffer(gl.FRAMEBUFFER, gl.COLOR_ATTACHMENT0, gl.RENDERBUFFER, color);
    gl.framebufferRenderbuffer(gl.FRAMEBUFFER, gl.DEPTH_ATTACHMENT, gl.RENDERBUFFER, depth);
    gl.bindFramebuffer(gl.FRAMEBUFFER, null);
    this.offscreen = { fbo, color, depth, width, height };
    return fbo;
  }

  /** The frame itself, into whatever framebuffer is bound. */
  private render(scene: FilledScene, view: View): void {
    const gl = this.gl;
    const { width, height } = scene.viewport;
    const output = OUTPUT[view.output ?? 'color'];
    gl.viewport(0, 0, width, height);
    const [r, g, b] = output === OUTPUT.depth ? [1, 1, 1] : output === OUTPUT.ids ? [0, 0, 0]
      : scene.clear_color.map(to8bitLevel) as [number, number, number];
    gl.clearColor(r, g, b, 1);
    gl.clearDepth(1);
    gl.depthFunc(gl.LESS);
    gl.depthMask(true);
    gl.disable(gl.BLEND);
    gl.disable(gl.DITHER);
    if (scene.depth_test) gl.enable(gl.DEPTH_TEST);
    else gl.disable(gl.DEPTH_TEST);
    if (scene.cull_face === 'none') {
      gl.disable(gl.CULL_FACE);
    } else {
      gl.enable(gl.CULL_FACE);
      gl.cullFace({ back: gl.BACK, front: gl.FRONT, front_and_back: gl.FRONT_AND_BACK }[scene.cull_face]);
    }
    gl.frontFace(scene.front_face === 'ccw' ? gl.CCW : gl.CW);
    gl.clear(gl.COLOR_BUFFER_BIT | gl.DEPTH_BUFFER_BIT);

    const viewMatrixNow = viewMatrix(scene);
    const placed = placedLights(scene, viewMatrixNow);
    const terms = view.terms ?? ALL_TERMS;
    const lights = view.lights ?? ALL_LIGHTS;
    // all of the equation in color, as the image: the image's program (it tests none of them)
    const isView = terms !== ALL_TERMS || lights !== ALL_LIGHTS || output !== OUTPUT.color;
    const variant = variantFor(scene, placed, this.shading(scene, view.lighting ?? 'scene'), isView);
    const { draw, shaded } = this.program(variant);
    const twoSided = variant.lighting && variant.twoSide;
    const frameUniforms = { ...sceneUniforms(scene, placed), u_terms: terms, u_light_set: lights, u_output: output };
    for (const info of shaded === null ? [draw] : [shaded.shade, draw]) {
      gl.useProgram(info.program);
      setUniforms(info, frameUniforms);
    }

    for (const [k, obj] of scene.objects.entries()) {
      if (!obj.visible) continue;
      const geometry = this.geometry.get(keyOf(obj.mesh));
      if (geometry === undefined) throw new Error('draw: the scene is not prepared');
      if (geometry.indexCount === 0) continue;
      const modelview = multiply(viewMatrixNow, compose(obj.transform));
      const objectUniforms = {
        u_object: k + 1,
        u_modelview: affineRows(modelview),
        u_normal_matrix: normalMatrix(modelview),
        u_rescale_factor: rescaleFactor(modelview),
        ...materialUniforms('front', materialOfSide(obj.material, 'front'), placed, scene.light_model),
        // the back side is read only by two-sided lighting's programs
        ...(twoSided ? materialUniforms('back', materialOfSide(obj.material, 'back'), placed, scene.light_model) : {}),
      };
      if (!geometry.hasColors) gl.vertexAttrib4f(ATTRIBUTES.a_color, ...obj.color);
      if (shaded !== null) {
        // each vertex shaded once, then the triangles drawn from the shaded vertices (gl/feedback.ts)
        gl.useProgram(shaded.shade.program);
        setUniforms(shaded.shade, objectUniforms);
        this.feedback.shade(geometry, shaded.layout);
        gl.useProgram(draw.program);
        setUniforms(draw, objectUniforms);
        this.feedback.bindShaded(geometry, shaded.layout);
      } else {
        setUniforms(draw, objectUniforms);
        gl.bindVertexArray(geometry.vao);
      }
      gl.drawElements(gl.TRIANGLES, geometry.indexCount, gl.UNSIGNED_INT, 0);
      this.stats.drawCalls++;
    }
    gl.bindVertexArray(null);
  }

  /** The drawing buffer as a PNG data URL. */
  snapshot(): string {
    return this.canvas.toDataURL('image/png');
  }
}

/**
 * Rows 0-2 of an affine modelview as the shaders' mat4x3 (column-major, 3 per column). Every
 * modelview the scene format can make (gluLookAt, glTranslate, glRotate, glScale) has the last row
 * exactly (0, 0, 0, 1), so the eye position's w is exactly 1 and is left out.
 */
function affineRows(m: Float64Array): number[] {
  if (m[3] !== 0 || m[7] !== 0 || m[11] !== 0 || m[15] !== 1) {
    throw new Error(`draw: the modelview's last row is (${String(m[3])}, ${String(m[7])}, ${String(m[11])}, ${String(m[15])}), not (0, 0, 0, 1)`);
  }
  return [0, 1, 2, 4, 5, 6, 8, 9, 10, 12, 13, 14].map((k) => m[k] as number);
}

/**
 * The clear color as the framebuffer will hold it, k / 255 with k = round(clamp(c, 0, 1) * 255)
 * rounding ties to even (as the reference's to_8bit), so the GPU's own conversion cannot differ.
 */
function to8bitLevel(c: number): number {
  const x = Math.min(Math.max(c, 0), 1) * 255;
  let k = Math.round(x);
  if (k - x === 0.5 && k % 2 === 1) k -= 1; // Math.round rounds halves up; ties go to even
  return k / 255;
}

/** GL_LIGHTi placed in eye coordinates by `view` where enabled, null where disabled or absent; one per slot. */
function placedLights(scene: FilledScene, view: Float64Array): (EyeLight | null)[] {
  return Array.from({ length: MAX_LIGHTS }, (_, i) => {
    const light = scene.lights[i];
    return light?.enabled === true ? placeLight(light, view) : null;
  });
}

/**
 * The uniforms that are the same for every object of the frame. A disabled light's slot is left
 * as it was: no variant that reads it draws this frame.
 */
function sceneUniforms(scene: FilledScene, placed: readonly (EyeLight | null)[]): Record<string, UniformValue> {
  const u: Record<string, UniformValue> = {
    u_projection: projectionMatrix(scene),
    u_viewport: [scene.viewport.width, scene.viewport.height],
    'u_light_model.ambient': scene.light_model.ambient,
  };
  for (const [i, light] of placed.entries()) {
    if (light === null) continue;
    const slot = `u_lights[${i}]`;
    u[`${slot}.ambient`] = light.ambient.slice(0, 3);
    u[`${slot}.diffuse`] = light.diffuse.slice(0, 3);
    u[`${slot}.specular`] = light.specular.slice(0, 3);
    u[`${slot}.position`] = lightPosition(light);
    u[`${slot}.spot_direction`] = light.spot_direction;
    u[`${slot}.spot_exponent`] = light.spot_exponent;
    u[`${slot}.spot_cos_cutoff`] = light.spot_cos_cutoff;
    u[`${slot}.constant_attenuation`] = light.constant_attenuation;
    u[`${slot}.linear_attenuation`] = light.linear_attenuation;
    u[`${slot}.quadratic_attenuation`] = light.quadratic_attenuation;
  }
  return u;
}

function materialUniforms(side: Side, m: MaterialTerms, placed: readonly (EyeLight | null)[],
  lightModel: FilledLightModel): Record<string, UniformValue> {
  const slot = `u_material[${side === 'front' ? 0 : 1}]`;
  const state = sideState(m, placed, lightModel);
  const u: Record<string, UniformValue> = {
    [`${slot}.emission`]: m.emission,
    [`${slot}.ambient`]: m.ambient,
    [`${slot}.diffuse`]: m.diffuse,
    [`${slot}.shininess`]: m.shininess,
    [`${slot}.scene_color`]: state.sceneColor,
  };
  for (const [i, p] of state.products.entries()) {
    if (p === null) continue;
    u[`${slot}.ambient_product[${i}]`] = p.ambient;
    u[`${slot}.diffuse_product[${i}]`] = p.diffuse;
    u[`${slot}.specular_product[${i}]`] = p.specular;
  }
  return u;
}
