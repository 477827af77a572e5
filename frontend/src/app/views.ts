/**
 * What the image shows besides the image itself: one part of the equation, one light's share,
 * the z-buffer or which object each pixel is, per vertex against per pixel side by side, and the
 * world seen from outside (an observer's view of the camera and the lights, observer.ts).
 * Each is drawn offscreen by the renderer (`drawView`) and shown on a canvas laid over the image,
 * so the image itself (the canvas `snapshot()` reads, the comparison, the cross-check) never
 * changes; the scene does not either.
 */
import { TERMS } from '../gl/constants';
import type { Renderer, View } from '../gl/renderer';
import type { FilledScene } from '../scene';
import { button, h } from './dom';
import { lightName } from './gl-call';

export type ViewMode = 'image' | 'split' | 'emission' | 'global_ambient' | 'ambient' | 'diffuse' | 'specular'
  | `light${number}` | 'depth' | 'ids' | 'observer';

interface ModeInfo {
  label: string;
  /** what the student sees, in one sentence */
  caption: string;
  view: View;
}

const TERM_MODES: Record<'emission' | 'global_ambient' | 'ambient' | 'diffuse' | 'specular', ModeInfo> = {
  emission: { label: 'Only the emission, e_cm', view: { terms: TERMS.emission },
    caption: 'e_cm alone: what each surface gives off by itself (GL_EMISSION), whatever the lights do.' },
  global_ambient: { label: 'Only the global ambient, a_cm · a_cs', view: { terms: TERMS.global_ambient },
    caption: 'a_cm · a_cs alone: GL_LIGHT_MODEL_AMBIENT times each material\'s GL_AMBIENT, lighting every side alike.' },
  ambient: { label: 'Only the lights\' ambient terms', view: { terms: TERMS.ambient },
    caption: 'Σ att · spot · a_cm · a_cl: each light\'s GL_AMBIENT, the same whichever way a surface faces.' },
  diffuse: { label: 'Only the diffuse terms', view: { terms: TERMS.diffuse },
    caption: 'Σ att · spot · (n · L)+ · d_cm · d_cl: bright where a surface faces a light, whatever the viewer.' },
  specular: { label: 'Only the specular terms', view: { terms: TERMS.specular },
    caption: 'Σ att · spot · (n · h)+^s · s_cm · s_cl: the highlights, which move with the viewer.' },
};

const ALL_PER_LIGHT = TERMS.ambient | TERMS.diffuse | TERMS.specular;

/** The modes a scene offers: the image, the split, each term, each enabled light's share, the buffers. */
export function modesOf(scene: FilledScene): { mode: ViewMode; label: string }[] {
  return [
    { mode: 'image', label: 'The image' },
    { mode: 'split', label: 'Per vertex | per pixel' },
    ...(Object.keys(TERM_MODES) as (keyof typeof TERM_MODES)[]).map((m) => ({ mode: m, label: TERM_MODES[m].label })),
    ...scene.lights.flatMap((light, i) => (light.enabled
      ? [{ mode: `light${i}` as ViewMode, label: `Only ${lightName(i)}'s share: att · spot · (ambient + diffuse + specular)` }] : [])),
    { mode: 'depth', label: 'The depth buffer (z-buffer)' },
    { mode: 'ids', label: 'Which object each pixel shows' },
    { mode: 'observer', label: 'The world from outside (an observer)' },
  ];
}

/** The renderer's view of a mode (null: the image itself). */
export function viewOf(mode: ViewMode): ModeInfo | null {
  if (mode in TERM_MODES) return TERM_MODES[mode as keyof typeof TERM_MODES];
  const light = /^light(\d)$/.exec(mode);
  if (light !== null) {
    const i = Number(light[1]);
    return { label: `${lightName(i)}'s share`, view: { terms: ALL_PER_LIGHT, lights: 1 << i },
      caption: `${lightName(i)} alone: att · spot · (a_cm · a_cl + (n · L)+ · d_cm · d_cl + (n · h)+^s · s_cm · s_cl), `
        + 'without the emission and the global ambient.' };
  }
  return null;
}

/** 24-bit depths of a depth view (packed in RGB), and their range over the pixels drawn. */
export function depths(pixels: Uint8Array): { z: Float64Array; near: number; far: number; drawn: number } {
  const n = pixels.length / 4;
  const z = new Float64Array(n);
  let near = 1;
  let far = 0;
  let drawn = 0;
  for (let i = 0; i < n; i++) {
    const v = ((pixels[4 * i] as number) * 65536 + (pixels[4 * i + 1] as number) * 256 + (pixels[4 * i + 2] as number)) / 16777215;
    z[i] = v;
    if (v < 1) {
      drawn++;
      if (v < near) near = v;
      if (v > far) far = v;
    }
  }
  return { z, near, far, drawn };
}

/** The depth view as gray: near dark, far light (the range stretched over what is drawn), nothing drawn in blue. */
export function depthImage(pixels: Uint8Array): { image: Uint8ClampedArray; near: number; far: number; drawn: number } {
  const { z, near, far, drawn } = depths(pixels);
  const image = new Uint8ClampedArray(pixels.length);
  const span = far - near;
  for (let i = 0; i < z.length; i++) {
    const v = z[i] as number;
    if (v >= 1) {
      image.set([24, 40, 86, 255], 4 * i);  // cleared to 1: nothing drawn here
      continue;
    }
    const g = span > 0 ? 20 + Math.round(((v - near) / span) * 215) : 120;
    image.set([g, g, g, 255], 4 * i);
  }
  return { image, near, far, drawn };
}

/** A color per object, far apart in hue (the ids view and its legend). */
export function objectColor(k: number): [number, number, number] {
  const hue = (k * 137.508) % 360;
  const c = 0.75;
  const x = c * (1 - Math.abs(((hue / 60) % 2) - 1));
  const [r, g, b] = hue < 60 ? [c, x, 0] : hue < 120 ? [x, c, 0] : hue < 180 ? [0, c, x] : hue < 240 ? [0, x, c]
    : hue < 300 ? [x, 0, c] : [c, 0, x];
  return [Math.round((r + 0.2) * 255), Math.round((g + 0.2) * 255), Math.round((b + 0.2) * 255)];
}

export interface Views {
  /** the scene (or the mode) changed: draw the view again, on the next frame */
  update(): void;
  mode(): ViewMode;
  setMode(mode: ViewMode): void;
}

export interface ViewHost {
  scene(): FilledScene;
  /** the objects' order changed from the view's own list (draw earlier or later) */
  move(k: number, to: number): void;
  /** GL_DEPTH_TEST switched from beside the buffers */
  setDepthTest(on: boolean): void;
  /** the scene as the observer sees it */
  observed(): FilledScene;
  /** the observer back where it started */
  resetObserver(): void;
}

const FRAME_SAYS: Record<FilledScene['lights'][number]['frame'], string> = {
  eye: 'eye frame: it travels with the camera',
  world: 'world frame: it stays put whatever the camera does',
  model: 'model frame: it stays with its own transform, whatever the camera does',
};

/**
 * The views over `canvas` (the image's canvas): `viewCanvas` shows them, `menu` picks one,
 * `caption` says what is shown (with the draw order beside the buffers), `divider` is the split's handle.
 */
export function views(renderer: Renderer, canvas: HTMLCanvasElement, viewCanvas: HTMLCanvasElement,
  menu: HTMLSelectElement, caption: HTMLElement, divider: HTMLElement, inset: HTMLCanvasElement, host: ViewHost): Views {
  let mode: ViewMode = 'image';
  let frame = 0;
  let split = 0.5;
  let halves: { vertex: Uint8Array; pixel: Uint8Array; width: number; height: number } | null = null;
  const ctx = viewCanvas.getContext('2d');
  const insetCtx = inset.getContext('2d');
  if (ctx === null || insetCtx === null) throw new Error('the browser gives no 2D canvas for the views');

  function fillMenu(scene: FilledScene): void {
    const modes = modesOf(scene);
    const key = modes.map((m) => m.mode).join();
    if (menu.dataset.modes !== key) {
      menu.replaceChildren(...modes.map((m) => h('option', { value: m.mode }, m.label)));
      menu.dataset.modes = key;
    }
    if (!modes.some((m) => m.mode === mode)) mode = 'image';
    menu.value = mode;
  }

  function show(pixels: Uint8Array | Uint8ClampedArray, width: number, height: number): void {
    viewCanvas.width = width;
    viewCanvas.height = height;
    const rect = canvas.getBoundingClientRect();
    viewCanvas.style.width = `${rect.width}px`;
    viewCanvas.style.height = `${rect.height}px`;
    (ctx as CanvasRenderingContext2D).putImageData(new ImageData(new Uint8ClampedArray(pixels), width, height), 0, 0);
  }

  function composeSplit(): void {
    if (halves === null) return;
    const { vertex, pixel, width, height } = halves;
    const at = Math.round(split * width);
    const out = new Uint8ClampedArray(vertex.length);
    for (let y = 0; y < height; y++) {
      const row = y * width * 4;
      out.set(vertex.subarray(row, row + at * 4), row);
      out.set(pixel.subarray(row + at * 4, row + width * 4), row + at * 4);
    }
    show(out, width, height);
    const rect = canvas.getBoundingClientRect();
    divider.style.left = `${split * rect.width}px`;
    divider.setAttribute('aria-valuenow', String(Math.round(split * 100)));
  }

  function orderList(scene: FilledScene): HTMLElement {
    const items = scene.objects.map((o, k) => {
      const [r, g, b] = objectColor(k);
      return h('li', {},
        h('span', { class: 'swatch', style: `background: rgb(${r}, ${g}, ${b})`, 'aria-hidden': 'true' }),
        ` ${k + 1}. objects[${k}]${o.name ? ` “${o.name}”` : ''} `,
        button('↑', () => { host.move(k, k - 1); }, { disabled: k === 0, 'aria-label': `draw objects[${k}] earlier`,
          'data-key': `view-order-${k}-up` }),
        button('↓', () => { host.move(k, k + 1); }, { disabled: k === scene.objects.length - 1,
          'aria-label': `draw objects[${k}] later`, 'data-key': `view-order-${k}-down` }));
    });
    const depthTest = h('input', { type: 'checkbox', id: 'view-depth-test', checked: scene.depth_test });
    depthTest.addEventListener('change', () => { host.setDepthTest(depthTest.checked); });
    return h('div', { class: 'view-order' },
      h('label', { for: 'view-depth-test' }, depthTest, ' ', h('code', {}, 'GL_DEPTH_TEST'),
        scene.depth_test ? ' on: the nearest fragment wins, whatever the order'
          : ' off: the last one drawn wins (painter\'s order). The right order, far to near, depends on where you '
            + 'look from: orbit and see.'),
      h('p', { class: 'hint' }, 'Draw order (glBegin … glEnd one after the other):'),
      h('ol', { class: 'view-order-list' }, ...items));
  }

  let drawn = 0;
  function draw(): void {
    frame = 0;
    const scene = host.scene();
    const started = performance.now();
    drawView(scene);
    // what was drawn last, for tests and benchmarks: the mode, a count of frames, the time it took
    // (the views' own draws and read-backs: scripts/bench_views.py), the observer's camera
    viewCanvas.dataset.mode = mode;
    viewCanvas.dataset.drawn = String(++drawn);
    viewCanvas.dataset.ms = (performance.now() - started).toFixed(2);
    if (mode === 'observer') viewCanvas.dataset.observer = JSON.stringify(host.observed().camera);
    else delete viewCanvas.dataset.observer;
  }

  function drawView(scene: FilledScene): void {
    fillMenu(scene);
    const { width, height } = scene.viewport;
    viewCanvas.hidden = mode === 'image' || !renderer.isPrepared(scene);
    divider.hidden = mode !== 'split';
    (inset.parentElement ?? inset).hidden = mode !== 'observer' || !renderer.isPrepared(scene);
    if (mode === 'image' || !renderer.isPrepared(scene)) {
      caption.replaceChildren();
      caption.hidden = true;
      halves = null;
      return;
    }
    caption.hidden = false;
    if (mode === 'split') {
      halves = { vertex: renderer.drawView(scene, { lighting: 'per-vertex' }),
        pixel: renderer.drawView(scene, { lighting: 'per-fragment' }), width, height };
      composeSplit();
      caption.replaceChildren(h('p', {}, h('strong', {}, 'Left: '), 'the equation at the vertices, colors interpolated '
        + '(Gouraud, OpenGL 1.x). ', h('strong', {}, 'Right: '), 'the same equation at every pixel (Phong, the lab\'s '
        + 'extension). A coarse mesh loses the highlight on the left.'));
      return;
    }
    halves = null;
    if (mode === 'observer') {
      show(renderer.drawView(host.observed(), {}), width, height);
      inset.width = width;
      inset.height = height;
      (insetCtx as CanvasRenderingContext2D).putImageData(new ImageData(new Uint8ClampedArray(renderer.drawView(scene, {})), width, height), 0, 0);
      caption.replaceChildren(observerCaption(scene));
      return;
    }
    if (mode === 'depth') {
      const { image, near, far, drawn } = depthImage(renderer.drawView(scene, { output: 'depth' }));
      show(image, width, height);
      caption.replaceChildren(
        h('p', {}, drawn === 0 ? 'Nothing is drawn: every pixel keeps the cleared depth, 1 (blue).'
          : `Window depth z_w of the fragment each pixel keeps: dark is near (${near.toFixed(5)}), light is far `
            + `(${far.toFixed(5)}), stretched over what is drawn; blue is nothing drawn (cleared to 1). `
            + (scene.depth_test ? 'With GL_DEPTH_TEST, each pixel keeps the nearest.' : 'GL_DEPTH_TEST is off: '
              + 'each pixel keeps the last fragment drawn, near or not.')),
        orderList(scene));
      return;
    }
    if (mode === 'ids') {
      const ids = renderer.drawView(scene, { output: 'ids' });
      const image = new Uint8ClampedArray(ids.length);
      for (let i = 0; i < ids.length; i += 4) {
        const k = (ids[i] as number) - 1;
        image.set(k < 0 ? [16, 18, 22, 255] : [...objectColor(k), 255], i);
      }
      show(image, width, height);
      caption.replaceChildren(h('p', {}, 'The object each pixel shows (dark: none).'), orderList(scene));
      return;
    }
    const info = viewOf(mode);
    if (info === null) return;
    show(renderer.drawView(scene, info.view), width, height);
    caption.replaceChildren(h('p', {}, h('strong', {}, `${info.label}. `), info.caption, ' Each part is clamped at the '
      + 'vertices, as the whole is; they add up to the image where nothing is clamped.'));
  }

  function observerCaption(scene: FilledScene): HTMLElement {
    const lights = scene.lights.flatMap((light, i) => (light.enabled
      ? [h('li', {}, h('code', {}, lightName(i)), `: ${FRAME_SAYS[light.frame]}`)] : []));
    return h('div', {},
      h('p', {}, 'The same scene from an observer\'s place: the camera (white) with its view volume, the lights where '
        + 'their frames put them (the highlights are the observer\'s own: specular depends on the viewer). ',
      h('strong', {}, 'Drag the image'), ' to walk around it; ', h('strong', {}, 'drag the camera\'s image'),
      ' (bottom right) or use the Camera controls to move the camera; drag a light\'s dot to move that light.'),
      lights.length > 0 ? h('ul', { class: 'observer-lights' }, ...lights) : h('p', { class: 'hint' }, 'No light is on.'),
      button('Observer back to its start', () => { host.resetObserver(); }, { 'data-key': 'observer-reset' }));
  }

  function update(): void {
    if (frame === 0) frame = requestAnimationFrame(draw);
  }

  menu.addEventListener('change', () => { mode = menu.value as ViewMode; update(); });
  divider.addEventListener('pointerdown', (event) => {
    event.stopPropagation();
    event.preventDefault();
    divider.setPointerCapture(event.pointerId);
  });
  divider.addEventListener('pointermove', (event) => {
    if (!divider.hasPointerCapture(event.pointerId)) return;
    const rect = canvas.getBoundingClientRect();
    split = Math.min(1, Math.max(0, (event.clientX - rect.left) / rect.width));
    composeSplit();
  });
  divider.addEventListener('keydown', (event) => {
    const by = { ArrowLeft: -0.05, ArrowRight: 0.05 }[event.key];
    if (by === undefined) return;
    event.preventDefault();
    event.stopPropagation();
    split = Math.min(1, Math.max(0, split + by));
    composeSplit();
  });
  return { update, mode: () => mode, setMode(m) { mode = m; update(); } };
}
