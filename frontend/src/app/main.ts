/**
 * The student's page: the canvas, the controls, presets with their lesson text, links, readable
 * errors, the comparison with the service's render, and the automation interface (`window.lightlab`).
 */
import '../style.css';
import { Renderer } from '../gl/renderer';
import { parseScene, parseSceneText, SceneError, type FilledScene } from '../scene';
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

/** Show an error where the student sees it; the app stays usable. */
function showError(context: string, err: unknown): void {
  const path = err instanceof SceneError ? err.path : '';
  const message = err instanceof SceneError ? err.detail : err instanceof Error ? err.message : String(err);
  errorBox.replaceChildren(
    h('strong', {}, context),
    h('p', {}, ...(path ? [h('code', { class: 'path' }, path), ': '] : []), message),
    (() => {
      const close = h('button', { type: 'button', class: 'dismiss', 'aria-label': 'dismiss' }, '✕');
      close.addEventListener('click', clearError);
      return close;
    })(),
  );
  errorBox.hidden = false;
}

function clearError(): void {
  errorBox.hidden = true;
  errorBox.replaceChildren();
}

function fatal(message: string): never {
  showError('The lab cannot start', new Error(message));
  throw new Error(message);
}

let renderer: Renderer;
try {
  renderer = new Renderer(canvas);
  renderer.warmUp();
} catch (err) {
  fatal(err instanceof Error ? err.message : String(err));
}

const lab = new Lab(renderer, parseScene(DEFAULT_SCENE));

const ctx: Context = {
  get: (path) => getAt(lab.scene, path),
  change: (path, value) => {
    const err = lab.apply(setAt(lab.scene, path, value));
    if (err === null) {
      if (!errorBox.hidden && errorBox.dataset.source === 'control') clearError();
    } else {
      showError('This value is not allowed; the last valid scene stays on screen', err);
      errorBox.dataset.source = 'control';
    }
    return err;
  },
  restructure: (path, value) => {
    void loadAndShow(setAt(lab.scene, path, value), 'This change is not allowed');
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
  canvas.style.width = `${scene.viewport.width}px`;
  canvas.style.height = `${scene.viewport.height}px`;
  showLesson();
}
lab.onSceneLoaded(showScene);

/**
 * Load a scene, showing its error (and keeping the current scene) when it is bad. `preset`: the
 * preset it comes from (null: none); left out, the current one stays (the same scene, changed).
 */
async function loadAndShow(data: unknown, context: string, preset?: Preset | null): Promise<FilledScene | null> {
  try {
    const scene = await lab.load(data);
    if (preset !== undefined) currentPreset = preset;
    showLesson();
    if (errorBox.dataset.source !== 'link') clearError();
    delete errorBox.dataset.source;
    return scene;
  } catch (err) {
    showError(context, err);
    return null;
  }
}

// ---------------------------------------------------------------- links and presets

async function sceneFromLocation(): Promise<{ data: unknown; preset: Preset | null } | null> {
  const encoded = sceneParam(window.location.hash);
  if (encoded !== null) return { data: parseSceneText(decodeSceneLink(encoded)), preset: null };
  const slug = new URLSearchParams(window.location.search).get('preset');
  if (slug !== null && slug !== '') {
    const preset = await fetchPreset(slug);
    return { data: preset.scene, preset };
  }
  return null;
}

async function openLocation(): Promise<void> {
  let linked: Awaited<ReturnType<typeof sceneFromLocation>>;
  try {
    linked = await sceneFromLocation();
  } catch (err) {
    showError('The scene in this link cannot be opened', err);
    errorBox.dataset.source = 'link';
    return;
  }
  if (linked === null) return;
  if ((await loadAndShow(linked.data, 'The scene in this link cannot be opened', linked.preset)) === null) {
    errorBox.dataset.source = 'link';
  }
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
    try {
      const preset = await fetchPreset(slug);
      if ((await loadAndShow(preset.scene, `Preset '${slug}' cannot be opened`, preset)) !== null) {
        const url = new URL(window.location.href);
        url.hash = '';
        url.searchParams.set('preset', slug);
        history.replaceState(null, '', url);
      }
    } catch (err) {
      showError(`Preset '${slug}' cannot be opened`, err);
    }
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
  let data: unknown;
  try {
    data = parseSceneText(jsonBox.value);
  } catch (err) {
    showError('The scene JSON is not valid', err);
    return;
  }
  void loadAndShow(data, 'The scene JSON is not valid');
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
  await loadAndShow(DEFAULT_SCENE, 'The default scene cannot be drawn');
  await openLocation();
  void fillPresets();
})();

const api: LightlabApi = {
  ready,
  loadScene: async (scene: unknown) => {
    try {
      const loaded = await lab.load(scene);
      currentPreset = null;
      showLesson();
      return loaded;
    } catch (err) {
      showError('This scene cannot be drawn', err);
      throw err;
    }
  },
  getScene: () => JSON.parse(JSON.stringify(lab.scene)) as FilledScene,
  snapshot: () => lab.snapshot(),
  stats: renderer.stats,
  benchmark: (options) => benchmark(lab, options),
};
window.lightlab = api;
