/**
 * The student's page: the canvas, the controls, presets, links, readable errors, and the
 * automation interface (`window.lightlab`).
 */
import '../style.css';
import { Renderer } from '../gl/renderer';
import { parseScene, parseSceneText, SceneError, type FilledScene } from '../scene';
import { benchmark, type LightlabApi } from './automation';
import { getAt, h, setAt, type Context } from './controls';
import { DEFAULT_SCENE } from './default-scene';
import { Lab } from './lab';
import { decodeSceneLink, encodeSceneLink, sceneParam } from './links';
import { buildPanels } from './panels';
import { fetchPreset, listPresets } from './presets';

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

function showScene(scene: FilledScene): void {
  buildPanels(panels, ctx, scene);
  jsonBox.value = JSON.stringify(scene, null, 2);
  titleLine.textContent = scene.title || 'Untitled scene';
  document.title = `${scene.title ? `${scene.title} · ` : ''}Lighting Lab`;
  canvas.style.width = `${scene.viewport.width}px`;
  canvas.style.height = `${scene.viewport.height}px`;
}
lab.onSceneLoaded(showScene);

/** Load a scene, showing its error (and keeping the current scene) when it is bad. */
async function loadAndShow(data: unknown, context: string): Promise<FilledScene | null> {
  try {
    const scene = await lab.load(data);
    if (errorBox.dataset.source !== 'link') clearError();
    delete errorBox.dataset.source;
    return scene;
  } catch (err) {
    showError(context, err);
    return null;
  }
}

// ---------------------------------------------------------------- links and presets

async function sceneFromLocation(): Promise<unknown> {
  const encoded = sceneParam(window.location.hash);
  if (encoded !== null) return parseSceneText(decodeSceneLink(encoded));
  const slug = new URLSearchParams(window.location.search).get('preset');
  if (slug !== null && slug !== '') return fetchPreset(slug);
  return null;
}

async function openLocation(): Promise<void> {
  let linked: unknown;
  try {
    linked = await sceneFromLocation();
  } catch (err) {
    showError('The scene in this link cannot be opened', err);
    errorBox.dataset.source = 'link';
    return;
  }
  if (linked === null) return;
  if ((await loadAndShow(linked, 'The scene in this link cannot be opened')) === null) {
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
      const scene = await fetchPreset(slug);
      if ((await loadAndShow(scene, `Preset '${slug}' cannot be opened`)) !== null) {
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
      return await lab.load(scene);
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
