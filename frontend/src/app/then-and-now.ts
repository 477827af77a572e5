/**
 * "Then and now": the fixed-function image (the canvas: WebGL2 drawing the OpenGL 1.x model) beside
 * the same scene drawn by pyrender's physically based pipeline (`POST /api/render?renderer=pyrender`),
 * at one pixel size, with the mapping from the GL parameters to the metallic-roughness ones in a
 * table that shows the numbers of the chosen object and of every light.
 *
 * The formulas are those of backend/lightlab/renderers/pyrender_pbr.py (its docstring says why each
 * one); they are repeated here only to show the numbers, the service applies its own. It refreshes
 * on demand (Refresh), and, while "follow changes" is on and the panel is open, once the scene has
 * not changed for SETTLE_MS. The view's state is on `data-state` of its root: `empty`, `busy`,
 * `done`, `stale` or `error`.
 */
import type { FilledLight, FilledObject, FilledScene, RGBA, Vec3 } from '../scene';
import { NO_CONE } from '../scene/schema';
import { colorMaterialMode, materialOfSide, placeLights, spotEffect, unit, type EyeLight } from '../lighting';
import { transformPoint, viewMatrix } from '../transforms';
import { fitZoom, formatZoom } from './comparison';
import { button, glCode, h } from './dom';
import { request, ServiceError } from './service';

export interface ThenAndNowSource {
  /** the current scene */
  scene(): FilledScene;
  /** the current scene and a PNG data URL of the canvas drawing it, once every frame due is drawn */
  capture(): Promise<{ scene: FilledScene; png: string }>;
  /** call `listener` on every change of the scene */
  onSceneChanged(listener: () => void): void;
}

export interface ThenAndNowView {
  /** to be called on every change of the scene (the source's onSceneChanged does it) */
  sceneChanged(): void;
  /** draw both images now */
  refresh(): Promise<void>;
}

/** A refresh follows a change once the scene has stayed the same this long. */
export const SETTLE_MS = 700;
const GAP_PX = 16;

// ---------------------------------------------------------------- the mapping (pyrender_pbr.py)

export const GAMMA = 2.2;
/** A white light of this intensity facing a Lambertian surface gives it its base colour. */
export const K = Math.PI;

const rgb = (c: RGBA): Vec3 => [c[0], c[1], c[2]];
const mean3 = (c: Vec3): number => (c[0] + c[1] + c[2]) / 3;

/** c ^ 2.2 per channel (negative values count as 0). */
export function toLinear(c: Vec3): Vec3 {
  return c.map((x) => Math.pow(Math.max(x, 0), GAMMA)) as Vec3;
}

/** roughness = (2 / (s + 2)) ^ (1/4): its square, pyrender's alpha, is Walter et al.'s sqrt(2 / (s + 2)). */
export function roughnessOf(shininess: number): number {
  return Math.pow(2 / (shininess + 2), 0.25);
}

/** metallic = clamp(t(s) . t(d) / t(d) . t(d), 0, 1), t(c) = c - mean(c): how much of the diffuse's tint the highlight carries. */
export function metallicOf(diffuse: Vec3, specular: Vec3): number {
  const md = mean3(diffuse);
  const ms = mean3(specular);
  const td = diffuse.map((x) => x - md);
  const ts = specular.map((x) => x - ms);
  const norm = td.reduce((sum, x) => sum + x * x, 0);
  if (norm < 1e-9) return 0;
  const along = ts.reduce((sum, x, i) => sum + x * (td[i] ?? 0), 0) / norm;
  return Math.min(Math.max(along, 0), 1);
}

/** emissive = e ^ 1.1: pyrender adds the square of its emissive factor (e ^ 2.2, linear for e). */
export function emissiveOf(emission: Vec3): Vec3 {
  return emission.map((x) => Math.pow(Math.max(x, 0), GAMMA / 2)) as Vec3;
}

/** [inner, outer] in degrees: outer = the cutoff, inner = acos(0.5 ^ (1 / exponent)) at most outer. */
export function spotCones(cutoff: number, exponent: number): [number, number] {
  if (exponent <= 0) return [cutoff, cutoff];
  return [Math.min(Math.acos(Math.pow(0.5, 1 / exponent)) * (180 / Math.PI), cutoff), cutoff];
}

/** K * m^2.2 * d^2 * att(d): pyrender's inverse-square falloff meets GL's attenuation at d = d_ref. */
export function pointIntensity(strength: number, kc: number, kl: number, kq: number, dRef: number): number {
  const d = Math.max(dRef, 1e-3);
  return K * Math.pow(strength, GAMMA) * d * d / (kc + kl * d + kq * d * d);
}

export interface LightMapping {
  /** GL_LIGHTi */
  index: number;
  kind: 'directional' | 'point' | 'spot' | 'none';
  /** linear, largest channel 1 */
  color: Vec3;
  intensity: number;
  /** the distance the intensity is matched at (point and spot lights) */
  dRef: number | null;
  /** degrees */
  cones: [number, number] | null;
}

/** pyrender's light for each enabled GL light (pyrender_pbr.py `pbr_light`). */
export function lightMappings(scene: FilledScene): LightMapping[] {
  const view = viewMatrix(scene);
  const center = transformPoint(view, [...scene.camera.center, 1]);
  const indices = scene.lights.flatMap((light, i) => (light.enabled ? [i] : []));
  return placeLights(scene, view).map((light: EyeLight, n): LightMapping => {
    const index = indices[n] ?? n;
    const c = rgb(light.diffuse).map((x) => Math.max(x, 0)) as Vec3;
    const strength = Math.max(...c);
    const none = { index, kind: 'none' as const, color: [0, 0, 0] as Vec3, intensity: 0, dRef: null, cones: null };
    if (strength <= 0) return none;
    const color = toLinear(c.map((x) => x / strength) as Vec3);
    const [x, y, z, w] = light.position;
    if (w === 0) {
      const spot = spotEffect(light, unit([x, y, z]));
      return { index, kind: 'directional', color, intensity: K * Math.pow(strength, GAMMA) * spot, dRef: null,
        cones: null };
    }
    const dRef = Math.hypot(x / w - center[0], y / w - center[1], z / w - center[2]);
    const intensity = pointIntensity(strength, light.constant_attenuation, light.linear_attenuation,
      light.quadratic_attenuation, dRef);
    if (light.spot_cutoff === NO_CONE) return { index, kind: 'point', color, intensity, dRef, cones: null };
    return { index, kind: 'spot', color, intensity, dRef, cones: spotCones(light.spot_cutoff, light.spot_exponent) };
  });
}

/** (a_cs + the enabled lights' a_cl) ^ 2.2: pyrender's scene ambient light. */
export function ambientLight(scene: FilledScene): Vec3 {
  const total = rgb(scene.light_model.ambient);
  for (const light of scene.lights) {
    if (!light.enabled) continue;
    for (let i = 0; i < 3; i++) total[i] = (total[i] ?? 0) + (light.ambient[i] ?? 0);
  }
  return toLinear(total);
}

// ---------------------------------------------------------------- the table

/** A number as the table shows it: whole numbers as they are, small ones with two significant digits. */
export function fmt(x: number): string {
  if (Number.isInteger(x) || Math.abs(x) >= 100) return x.toFixed(0);
  if (Math.abs(x) < 0.01) return x.toPrecision(2);
  return x.toFixed(2);
}
const fmtVec = (v: readonly number[]): string => v.map(fmt).join(' ');

interface Row {
  key: string;
  gl: Node | string;
  glValue: string;
  pbr: string;
  formula: string;
  pbrValue: string;
}

/** The front material's rows for one object. */
export function materialRows(scene: FilledScene, obj: FilledObject): Row[] {
  const mat = materialOfSide(obj.material, 'front');
  const mode = scene.lighting ? colorMaterialMode(scene.color_material, 'front') : null;
  const tracks = (what: string): boolean => mode === what || (mode === 'ambient_and_diffuse' && what === 'diffuse');
  const diffuse = tracks('diffuse') ? rgb(obj.color) : rgb(mat.diffuse);
  const specular = tracks('specular') ? rgb(obj.color) : rgb(mat.specular);
  const emission = tracks('emission') ? rgb(obj.color) : rgb(mat.emission);
  const tracked = (what: string): string => (tracks(what) ? ' (glColor, GL_COLOR_MATERIAL)' : '');
  if (!scene.lighting) {
    return [{ key: 'unlit', gl: glCode('GL_LIGHTING off'), glValue: fmtVec(rgb(obj.color)), pbr: 'flat (unlit) pass',
      formula: 'the glColor as is', pbrValue: fmtVec(rgb(obj.color)) }];
  }
  return [
    { key: 'base', gl: glCode('GL_DIFFUSE'), glValue: fmtVec(diffuse) + tracked('diffuse'), pbr: 'baseColorFactor',
      formula: 'd ^ 2.2 (display value to linear)', pbrValue: fmtVec(toLinear(diffuse)) },
    { key: 'roughness', gl: glCode('GL_SHININESS'), glValue: fmt(mat.shininess), pbr: 'roughnessFactor',
      formula: '(2 / (s + 2)) ^ ¼, so α = roughness² = √(2 / (s + 2)) (Walter et al. 2007)',
      pbrValue: fmt(roughnessOf(mat.shininess)) },
    { key: 'metallic', gl: glCode('GL_SPECULAR'), glValue: fmtVec(specular) + tracked('specular'),
      pbr: 'metallicFactor', formula: 'clamp(t(s)·t(d) / t(d)·t(d), 0, 1), t(c) = c − mean(c): a white highlight is 0',
      pbrValue: fmt(metallicOf(diffuse, specular)) },
    { key: 'emissive', gl: glCode('GL_EMISSION'), glValue: fmtVec(emission) + tracked('emission'),
      pbr: 'emissiveFactor', formula: 'e ^ 1.1 (pyrender adds its square)', pbrValue: fmtVec(emissiveOf(emission)) },
    { key: 'ambient', gl: glCode('GL_AMBIENT'), glValue: fmtVec(rgb(mat.ambient)), pbr: '—',
      formula: 'dropped: the base colour takes the ambient light', pbrValue: '—' },
  ];
}

function lightLabel(light: FilledLight): string {
  if (light.position[3] === 0) return 'w = 0';
  return light.spot_cutoff === NO_CONE ? 'w ≠ 0' : `w ≠ 0, cutoff ${fmt(light.spot_cutoff)}°, exponent ${fmt(light.spot_exponent)}`;
}

/** The lights' rows and the ambient light's. */
export function lightRows(scene: FilledScene): Row[] {
  if (!scene.lighting) return [];
  const rows: Row[] = lightMappings(scene).map((m) => {
    const light = scene.lights[m.index] as FilledLight;
    const gl = h('span', {}, glCode(`GL_LIGHT${m.index}`), ` ${lightLabel(light)}`);
    const glValue = `diffuse ${fmtVec(rgb(light.diffuse))}`;
    const key = `light-${m.index}`;
    if (m.kind === 'none') {
      return { key, gl, glValue, pbr: '—', formula: 'a black diffuse adds nothing', pbrValue: '—' };
    }
    const color = `colour ${fmtVec(m.color)}, intensity ${fmt(m.intensity)}`;
    if (m.kind === 'directional') {
      return { key, gl, glValue, pbr: 'DirectionalLight', formula: 'along −position; intensity π · m^2.2 · spot',
        pbrValue: color };
    }
    const atD = `π · m^2.2 · d² · att(d) at d = ${fmt(m.dRef ?? 0)} (the look-at point); inverse-square beyond`;
    if (m.kind === 'point') return { key, gl, glValue, pbr: 'PointLight', formula: atD, pbrValue: color };
    const [inner, outer] = m.cones ?? [0, 0];
    return { key, gl, glValue, pbr: 'SpotLight',
      formula: `outer = cutoff; inner = acos(0.5^(1/exponent)) ≤ outer; ${atD}`,
      pbrValue: `outer ${fmt(outer)}°, inner ${fmt(inner)}°, ${color}` };
  });
  const ambient = rgb(scene.light_model.ambient);
  rows.push({ key: 'ambient-light', gl: h('span', {}, glCode('GL_LIGHT_MODEL_AMBIENT'), ' + each light\'s ambient'),
    glValue: fmtVec(ambient), pbr: 'ambient_light', formula: '(a_cs + Σ a_cl) ^ 2.2, times the base colour',
    pbrValue: fmtVec(ambientLight(scene)) });
  return rows;
}

const DROPPED = 'Not carried over: the light\'s specular colour (a PBR light has one colour), GL_NORMALIZE and '
  + 'GL_RESCALE_NORMAL (pyrender normalizes every normal), a disabled depth test, the local viewer setting and the '
  + 'separate specular colour; pyrender draws at most 4 lights of each kind. Every surface has a 4 % highlight '
  + '(Fresnel), even with GL_SPECULAR black, and light falls off as 1/d² from the distance where the two agree.';

// ---------------------------------------------------------------- the view

interface Figure {
  box: HTMLElement;
  img: HTMLImageElement;
  size: HTMLElement;
}

function figure(key: string, label: string): Figure {
  const img = h('img', { alt: label, 'data-image': key });
  const size = h('span', { class: 'size' });
  return { box: h('figure', { class: 'compare-image' }, h('figcaption', {}, h('span', { class: 'label' }, label), size),
    img), img, size };
}

/** Build the view into `root` (a <details>, emptied) and return its handle. */
export function thenAndNowView(root: HTMLElement, source: ThenAndNowSource, base = 'api/'): ThenAndNowView {
  let shown: FilledScene | null = null;
  let pbrUrl: string | null = null;
  let busy = false;
  let timer: number | undefined;

  const refreshButton = button('Refresh', () => { void refresh(); }, { class: 'primary', id: 'then-refresh' });
  const follow = h('input', { type: 'checkbox', id: 'then-follow', checked: true });
  const objectMenu = h('select', { id: 'then-object', 'aria-label': 'object whose material the table maps' });
  const status = h('span', { class: 'compare-status', role: 'status' });
  const errorBox = h('div', { class: 'error then-error', role: 'alert' });
  const thenFig = figure('then', 'Then: the fixed-function pipeline (this canvas, WebGL2)');
  const nowFig = figure('now', 'Now: pyrender, physically based (the service)');
  const table = h('table', { class: 'then-table', id: 'then-mapping' });
  const result = h('div', { class: 'then-result' }, h('div', { class: 'compare-images' }, thenFig.box, nowFig.box));
  errorBox.hidden = true;
  result.hidden = true;

  root.replaceChildren(
    h('summary', {}, 'Then and now: the same scene by pyrender (physically based)'),
    h('div', { class: 'compare-bar' },
      refreshButton,
      h('label', {}, follow, ' follow changes'),
      status),
    errorBox, result,
    h('div', { class: 'then-mapping' },
      h('p', { class: 'hint' }, 'How the scene becomes metallic-roughness (the service\'s formulas, ',
        h('code', {}, 'renderers/pyrender_pbr.py'), '), with the numbers of ',
        h('label', {}, 'the object ', objectMenu), ' and of each light:'),
      table,
      h('p', { class: 'hint then-dropped' }, DROPPED)));

  function setState(state: 'empty' | 'busy' | 'done' | 'stale' | 'error', text: string): void {
    root.dataset.state = state;
    status.textContent = text;
    status.classList.toggle('stale', state === 'stale');
    result.classList.toggle('stale', state === 'stale');
  }

  function resize(): void {
    if (shown === null) return;
    const { width, height } = shown.viewport;
    const zoom = fitZoom(width, result.clientWidth || root.clientWidth - 24, 2, GAP_PX);
    for (const f of [thenFig, nowFig]) {
      f.img.width = Math.max(1, Math.round(width * zoom));
      f.img.height = Math.max(1, Math.round(height * zoom));
      f.size.textContent = `${width} × ${height} pixels${zoom !== 1 ? ` · at ${formatZoom(zoom)}` : ''}`;
    }
  }

  function showTable(): void {
    const scene = source.scene();
    const picked = Number(objectMenu.value);
    const names = scene.objects.map((o, k) => o.name || `object ${k}`);
    if (objectMenu.options.length !== names.length || names.some((n, k) => objectMenu.options[k]?.text !== n)) {
      objectMenu.replaceChildren(...names.map((n, k) => h('option', { value: String(k) }, n)));
      objectMenu.value = String(Number.isInteger(picked) && picked < names.length ? picked : 0);
    }
    const obj = scene.objects[Number(objectMenu.value)];
    objectMenu.disabled = obj === undefined;
    const rows = [...(obj !== undefined ? materialRows(scene, obj) : []), ...lightRows(scene)];
    table.replaceChildren(
      h('thead', {}, h('tr', {}, ...['OpenGL 1.x (then)', 'value', 'pyrender (now)', 'formula', 'value']
        .map((t) => h('th', { scope: 'col' }, t)))),
      h('tbody', {}, ...rows.map((r) => h('tr', { 'data-row': r.key },
        h('th', { scope: 'row' }, r.gl), h('td', { class: 'value' }, r.glValue), h('td', {}, r.pbr),
        h('td', { class: 'formula' }, r.formula), h('td', { class: 'value' }, r.pbrValue)))));
  }

  function showError(err: unknown): void {
    const message = err instanceof Error ? err.message : String(err);
    const code = err instanceof ServiceError && err.status !== null ? `The service answered HTTP ${err.status}.` : null;
    const context = err instanceof ServiceError && err.status === null ? 'No answer from the lab\'s service'
      : 'pyrender cannot draw this scene';
    errorBox.replaceChildren(h('strong', {}, context), h('p', {}, message),
      ...(code !== null ? [h('p', { class: 'hint' }, code)] : []));
    errorBox.hidden = false;
  }

  function schedule(): void {
    window.clearTimeout(timer);
    if (!follow.checked || !(root as HTMLDetailsElement).open) return;
    timer = window.setTimeout(() => { void refresh(); }, SETTLE_MS);
  }

  function sceneChanged(): void {
    showTable();
    if (busy) return; // looked at again when the drawing in flight is shown
    if (shown !== null && source.scene() !== shown) {
      setState('stale', follow.checked && (root as HTMLDetailsElement).open
        ? 'The scene changed: drawing again once it settles…' : 'The scene changed: press Refresh to draw both again.');
    }
    schedule();
  }

  async function refresh(): Promise<void> {
    window.clearTimeout(timer);
    if (busy) return;
    busy = true;
    refreshButton.disabled = true;
    errorBox.hidden = true;
    setState('busy', 'Drawing with pyrender…');
    try {
      const { scene, png } = await source.capture();
      const response = await request(`${base}render?renderer=pyrender`, {
        method: 'POST', headers: { 'Content-Type': 'application/json' }, body: JSON.stringify(scene),
      });
      const blob = await response.blob();
      if (pbrUrl !== null) URL.revokeObjectURL(pbrUrl);
      pbrUrl = URL.createObjectURL(blob);
      thenFig.img.src = png;
      nowFig.img.src = pbrUrl;
      shown = scene;
      result.hidden = false;
      resize();
      setState('done', 'Up to date.');
    } catch (err) {
      shown = null;
      result.hidden = true;
      showError(err);
      setState('error', 'No image.');
    } finally {
      busy = false;
      refreshButton.disabled = false;
    }
    if (shown !== null && source.scene() !== shown) sceneChanged();
  }

  objectMenu.addEventListener('change', showTable);
  follow.addEventListener('change', () => { if (follow.checked && shown !== source.scene()) schedule(); });
  root.addEventListener('toggle', () => {
    resize();
    if ((root as HTMLDetailsElement).open && follow.checked && (shown === null || shown !== source.scene())) {
      void refresh();
    }
  });
  window.addEventListener('resize', resize);
  source.onSceneChanged(sceneChanged);
  setState('empty', 'Open the panel or press Refresh to draw the scene with pyrender.');
  showTable();
  return { sceneChanged, refresh };
}
