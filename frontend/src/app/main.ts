/**
 * The student's page: the canvas, the controls, presets with their lesson text, links, readable
 * errors, the comparison with the service's render, and the automation interface (`window.lightlab`).
 */
import '../style.css';
import { Renderer } from '../gl/renderer';
import { decodeSceneText, parseScene, SceneError, type FilledScene } from '../scene';
import { benchmark, type LightlabApi } from './automation';
import { compareView } from './compare-view';
import { getAt, h, setAt, type Context } from './controls';
import { DEFAULT_SCENE } from './default-scene';
import { Lab } from './lab';
import { decodeSceneLink, encodeSceneLink, sceneParam } from './links';
import { buildPanels } from './panels';
import { fetchPreset, listPresets, type Preset } from './presets';

// eslint-disable-next-line @typescript-eslint/no-unnecessary-type-parameters -- the caller names the element type
function byId<T extends HTMLElement = HTMLElement>(id: string): T {
  const el = document.getElementById(id);
  if (el === null) throw new Error(`the page has no #${id}`);
  return el as T;
}

const canvas = byId<HTMLCanvasElement>('gl-canvas');
const errorBox = byId<HTMLDivElement>('error');
const panels = byId<HTMLDivElement>('panels');
const statsLine = byId<HTMLParagraphElement>('stats');
const jsonBox = byId<HTMLTextAreaElement>('scene-json');
const presetMenu = byId<HTMLSelectElement>('presets');
const titleLine = byId('scene-title');
const lessonBox = byId('lesson');
const descriptionLine = byId('scene-description');

/**
 * Whose error is on show: `control`, a value a control was given (gone once a control's value is
 * good again, or a scene opens); `scene`, a scene that could not be opened or drawn (gone once one
 * opens); `context`, the WebGL context itself (stays: only a reload helps). The student can dismiss any.
 */
type ErrorOwner = 'control' | 'scene' | 'context';
let errorOwner: ErrorOwner | null = null;

/** Show an error where the student sees it; the app stays usable. */
function showError(owner: ErrorOwner, context: string, err: unknown): void {
  const path = err instanceof SceneError ? err.path : '';
  const message = err instanceof SceneError ? err.detail : err instanceof Error ? err.message : String(err);
  errorBox.replaceChildren(
    h('strong', {}, context),
    h('p', {}, ...(path ? [h('code', { class: 'path' }, path), ': '] : []), message),
    (() => {
      const close = h('button', { type: 'button', class: 'dismiss', 'aria-label': 'dismiss' }, '✕');
      close.addEventListener('click', () => { clearError(); });
      return close;
    })(),
  );
  errorBox.hidden = false;
  errorOwner = owner;
}

/** Take the error away: any (left out), or only one that belongs to one of `owners`. */
function clearError(...owners: ErrorOwner[]): void {
  if (errorOwner === null || (owners.length > 0 && !owners.includes(errorOwner))) return;
  errorBox.hidden = true;
  errorBox.replaceChildren();
  errorOwner = null;
}

function fatal(message: string): never {
  showError('context', 'The lab cannot start', new Error(message));
  throw new Error(message);
}

let renderer: Renderer;
try {
  renderer = new Renderer(canvas);
  renderer.warmUp();
} catch (err) {
  fatal(err instanceof Error ? err.message : String(err));
}

canvas.addEventListener('webglcontextlost', (event) => {
  event.preventDefault();
  showError('context', 'The WebGL context was lost', new Error('the browser took the GPU away from this page '
    + '(a driver reset, or too many pages using WebGL): reload the page to go on'));
});

const lab = new Lab(renderer, parseScene(DEFAULT_SCENE));
lab.onFailure((err) => { showError('scene', 'This scene cannot be drawn', err); });

const ctx: Context = {
  get: (path) => getAt(lab.scene, path),
  change: (path, value) => {
    const err = lab.apply(setAt(lab.scene, path, value));
    if (err === null) clearError('control');
    else showError('control', 'This value is not allowed; the last valid scene stays on screen', err);
    return err;
  },
  restructure: (path, value) => {
    openScene(setAt(lab.scene, path, value), 'This change is not allowed').catch(() => undefined);
  },
};

/**
 * The preset the current scene came from, for its lesson text: kept while the student changes the
 * scene (controls, the JSON editor), dropped when a link or the automation interface loads another.
 */
let currentPreset: Preset | null = null;

/** The lesson text: the scene's own description, else that of the preset it came from. */
function showLesson(): void {
  const text = lab.scene.description || currentPreset?.description || '';
  descriptionLine.textContent = text;
  lessonBox.hidden = text === '';
}

function showScene(scene: FilledScene): void {
  buildPanels(panels, ctx, scene);
  jsonBox.value = JSON.stringify(scene, null, 2);
  titleLine.textContent = scene.title || 'Untitled scene';
  document.title = `${scene.title ? `${scene.title} · ` : ''}Lighting Lab`;
  showLesson();
}
lab.onSceneLoaded(showScene);

/**
 * The one way a whole scene is opened (links, presets, the JSON editor, a change of structure, the
 * automation interface): load it, and on success take away the error of a control or of an earlier
 * scene; when it is bad, show its error under `context`, keep the current scene and reject.
 * `preset`: the preset it comes from (null: none); left out, the current one stays (the same scene,
 * changed). `data`: decoded JSON. `keepError`: leave the error on show as it is (the default scene
 * drawn behind a bad link's error).
 */
async function openScene(data: unknown, context: string, preset?: Preset | null,
  keepError = false): Promise<FilledScene> {
  try {
    const scene = await lab.load(data);
    if (preset !== undefined) currentPreset = preset;
    showLesson();
    if (!keepError) clearError('control', 'scene');
    return scene;
  } catch (err) {
    showError('scene', context, err);
    throw err;
  }
}

// ---------------------------------------------------------------- links and presets

async function sceneFromLocation(): Promise<{ data: unknown; preset: Preset | null } | null> {
  const encoded = sceneParam(window.location.hash);
  if (encoded !== null) return { data: decodeSceneText(decodeSceneLink(encoded)), preset: null };
  const slug = new URLSearchParams(window.location.search).get('preset');
  if (slug !== null && slug !== '') {
    const preset = await fetchPreset(slug);
    return { data: preset.scene, preset };
  }
  return null;
}

/** Open the scene the address names; false when it names none or it cannot be opened. */
async function openLocation(): Promise<boolean> {
  const context = 'The scene in this link cannot be opened';
  let linked: Awaited<ReturnType<typeof sceneFromLocation>>;
  try {
    linked = await sceneFromLocation();
  } catch (err) {
    showError('scene', context, err);  // the link itself is bad (not base64url, not JSON, no such preset)
    return false;
  }
  if (linked === null) return false;
  return openScene(linked.data, context, linked.preset).then(() => true, () => false);
}

window.addEventListener('hashchange', () => void openLocation());

async function fillPresets(): Promise<void> {
  try {
    const presets = await listPresets();
    presetMenu.replaceChildren(h('option', { value: '' }, `Presets (${presets.length})…`),
      ...presets.map((p) => h('option', { value: p.slug }, p.title)));
    presetMenu.disabled = presets.length === 0;
    const current = new URLSearchParams(window.location.search).get('preset');
    if (current !== null) presetMenu.value = current;
  } catch (err) {
    presetMenu.replaceChildren(h('option', { value: '' }, 'Presets unavailable'));
    presetMenu.disabled = true;
    presetMenu.title = err instanceof Error ? err.message : String(err);
  }
}

presetMenu.addEventListener('change', () => {
  const slug = presetMenu.value;
  if (slug === '') return;
  void (async () => {
    const context = `Preset '${slug}' cannot be opened`;
    let preset: Preset;
    try {
      preset = await fetchPreset(slug);
    } catch (err) {
      showError('scene', context, err);
      return;
    }
    if (!(await openScene(preset.scene, context, preset).then(() => true, () => false))) return;
    const url = new URL(window.location.href);
    url.hash = '';
    url.searchParams.set('preset', slug);
    history.replaceState(null, '', url);
  })();
});

byId<HTMLButtonElement>('share').addEventListener('click', () => {
  const url = new URL(window.location.href);
  url.search = '';
  url.hash = `scene=${encodeSceneLink(lab.scene)}`;
  history.replaceState(null, '', url);
  void navigator.clipboard.writeText(url.href).then(
    () => { byId('share').textContent = 'Link copied'; },
    () => { byId('share').textContent = 'Link in the address bar'; },
  );
  setTimeout(() => { byId('share').textContent = 'Share link'; }, 2000);
});

byId<HTMLButtonElement>('apply-json').addEventListener('click', () => {
  const context = 'The scene JSON is not valid';
  let data: unknown;
  try {
    data = decodeSceneText(jsonBox.value);
  } catch (err) {
    showError('scene', context, err);
    return;
  }
  openScene(data, context).catch(() => undefined);
});
byId<HTMLButtonElement>('reset-json').addEventListener('click', () => {
  jsonBox.value = JSON.stringify(lab.scene, null, 2);
});

// ---------------------------------------------------------------- the comparison with the service

const compareBox = byId<HTMLDetailsElement>('compare');
const comparison = compareView(compareBox, {
  scene: () => lab.scene,
  capture: async () => {
    await lab.idle();
    const scene = lab.scene;
    return { scene, png: await lab.snapshot() };
  },
});
lab.onSceneChanged(() => { comparison.sceneChanged(); });

byId<HTMLButtonElement>('open-compare').addEventListener('click', () => {
  compareBox.open = true;
  compareBox.scrollIntoView({ behavior: 'smooth', block: 'start' });
});

setInterval(() => {
  const s = renderer.stats;
  statsLine.textContent = `${renderer.triangleCount(lab.scene).toLocaleString('en')} triangles · ${s.frames} frames · `
    + `last frame ${s.lastFrameMs.toFixed(2)} ms CPU · ${s.shaderCompiles} shader compiles · `
    + `${s.bufferUploads} buffer uploads`;
}, 250);

// ---------------------------------------------------------------- the automation interface

const ready = (async () => {
  // the linked scene first: the default one is drawn only when there is none (or it is bad)
  if (!(await openLocation())) {
    await openScene(DEFAULT_SCENE, 'The default scene cannot be drawn', undefined, true).catch(() => undefined);
  }
  void fillPresets();
})();

const api: LightlabApi = {
  ready,
  loadScene: (scene: unknown) => openScene(scene, 'This scene cannot be drawn', null),
  getScene: () => JSON.parse(JSON.stringify(lab.scene)) as FilledScene,
  snapshot: () => lab.snapshot(),
  stats: renderer.stats,
  benchmark: (options) => benchmark(lab, options),
};
window.lightlab = api;
