/**
 * The student's page, wired together: the image in the middle (orbit it, gizmos over it), the
 * lesson on the left, the controls on the right (lights first), undo and redo (session.ts),
 * scenes in and out (presets, files, links, mesh uploads), the comparison with the service's
 * render, and the automation interface (`window.lightlab`).
 */
import '../style.css';
import { Renderer } from '../gl/renderer';
import { AssetLoader } from '../meshes/build';
import { decodeSceneText, parseScene, type FilledScene } from '../scene';
import { benchmark, type LightlabApi } from './automation';
import { CallBar } from './call-bar';
import { codeView } from './code-view';
import { compareView } from './compare-view';
import { DEFAULT_SCENE } from './default-scene';
import { isEmbedded, startBridge } from './embed';
import { ExerciseLock, fitImages, guardEditor } from './exercise';
import { exerciseAuthor } from './exercise-author';
import { openExercise, type ExerciseView } from './exercise-view';
import { fileKind, MeshLibrary, readSceneFile, saveSceneFile } from './files';
import { instructorMode } from './instructor-view';
import { Lab } from './lab';
import { lessonView } from './lesson';
import { Notices } from './notices';
import { moved } from './dom';
import { lightName } from './gl-call';
import { decodeSceneLink, encodeSceneLink, sceneParam } from './links';
import { cameraFigure } from './observer';
import { ObserverView } from './observer-view';
import { attachOrbit, type OrbitTarget } from './orbit-input';
import { Overlay, OverlayMeshes } from './overlay';
import { ProbePanel } from './probe-panel';
import { Panels } from './panels';
import { addObject } from './panels/objects';
import { fetchCourse, fetchPreset, type Preset } from './presets';
import { sceneMenu } from './scene-menu';
import { Session } from './session';
import { thenAndNowView } from './then-and-now';
import { views, type MistakeFix } from './views';

// eslint-disable-next-line @typescript-eslint/no-unnecessary-type-parameters -- the caller names the element type
function byId<T extends HTMLElement = HTMLElement>(id: string): T {
  const el = document.getElementById(id);
  if (el === null) throw new Error(`the page has no #${id}`);
  return el as T;
}

// the page's mode first, before anything is laid out: embedded, an exercise (exercise-view.ts)
const exerciseSlug = new URLSearchParams(window.location.search).get('exercise');
document.documentElement.classList.toggle('embed', isEmbedded());
document.documentElement.classList.toggle('exercise-mode', exerciseSlug !== null && exerciseSlug !== '');

const canvas = byId<HTMLCanvasElement>('gl-canvas');
const overlayCanvas = byId<HTMLCanvasElement>('overlay');
const viewBox = byId('view');
const statsLine = byId<HTMLParagraphElement>('stats');
const jsonBox = byId<HTMLTextAreaElement>('scene-json');
const titleLine = byId('scene-title');
const undoButton = byId<HTMLButtonElement>('undo');
const redoButton = byId<HTMLButtonElement>('redo');

const notices = new Notices(byId('error'), byId('notice'), () => { layoutCanvas(); });
const tell = (text: string): void => { notices.tell(text); };

function fatal(message: string): never {
  notices.error('context', 'The lab cannot start', new Error(message));
  throw new Error(message);
}

// ---------------------------------------------------------------- the lab and its state

const assets = new AssetLoader();
let renderer: Renderer;
try {
  renderer = new Renderer(canvas, assets);
} catch (err) {
  fatal(err instanceof Error ? err.message : String(err));
}

canvas.addEventListener('webglcontextlost', (event) => {
  event.preventDefault();
  notices.error('context', 'The WebGL context was lost', new Error('the browser took the GPU away from this page '
    + '(a driver reset, or too many pages using WebGL): reload the page to go on'));
});

const lab = new Lab(renderer, parseScene(DEFAULT_SCENE));
lab.onFailure((err) => { notices.error('scene', 'This scene cannot be drawn', err); });
const overlayOptions = { gizmos: true, normals: false, wireframe: false };
const meshLibrary = new MeshLibrary();
void meshLibrary.refresh();

const jsonPanel = byId<HTMLDetailsElement>('scene-json-panel');
let jsonTimer = 0;
/** The scene JSON box, written out only while it is open (a large inline mesh takes a while), and not while typed in. */
function showJson(): void {
  window.clearTimeout(jsonTimer);
  if (!jsonPanel.open) return;
  jsonTimer = window.setTimeout(() => {
    if (document.activeElement !== jsonBox) jsonBox.value = JSON.stringify(lab.scene, null, 2);
  }, 150);
}
jsonPanel.addEventListener('toggle', showJson);

/** What the header and the lesson show, written only when it changes. */
let shownText = '';
let shownViewport = '';

const session = new Session(lab, {
  /** Everything that shows the scene, after any change of it: kept cheap, it runs for every step of a drag. */
  showScene(scene, external) {
    panels.show(scene, external);
    callBar.refresh();
    showJson();
    const preset = session.preset;
    const lessonText = scene.description || preset?.description || '';
    const text = JSON.stringify([scene.title, lessonText, preset?.slug]);
    if (text !== shownText) {
      shownText = text;
      titleLine.textContent = scene.title || 'Untitled scene';
      document.title = `${scene.title ? `${scene.title} · ` : ''}Lighting Lab`;
      // a lesson is headed by its own title; the header keeps the scene's (shorter) one
      lesson.show(preset?.source === 'lesson' ? preset.title : scene.title, lessonText, preset === null ? null
        : { place: preset.course, thingsToTry: preset.thingsToTry, fix: preset.fix });
    }
    const viewport = `${scene.viewport.width}x${scene.viewport.height}`;
    if (viewport !== shownViewport) {
      shownViewport = viewport;
      layoutCanvas();
    }
    scheduleOverlay();
  },
  showSelection() {
    panels.show(lab.scene, false);
    callBar.refresh();
    scheduleOverlay();
  },
  showHistory(back, forward) {
    undoButton.disabled = back === null;
    redoButton.disabled = forward === null;
    undoButton.title = back === null ? 'Nothing to undo' : `Undo: ${back} (Ctrl+Z)`;
    redoButton.title = forward === null ? 'Nothing to redo' : `Redo: ${forward} (Ctrl+Shift+Z)`;
  },
  showPreset(preset) {
    // the address names the preset the scene came from (a scene from elsewhere: no preset)
    const url = new URL(window.location.href);
    if (preset === null) {
      url.searchParams.delete('preset');
    } else {
      url.hash = '';
      url.searchParams.set('preset', preset.slug);
    }
    if (url.href !== window.location.href) window.history.replaceState(null, '', url);
    shownText = '';  // the lesson text may be another preset's now
    // a classic mistake opens beside its fix; another scene leaves that view (the menu offers it no more)
    if (preset?.fix != null) imageViews.setMode('mistake');
  },
  point(path, by) { callBar.point(path, by); },
});
// an exercise locks every path but its unlocked ones (exercise-view.ts); without one nothing is locked
const lock = new ExerciseLock();
let lastRefusal = 0;
const editor = guardEditor(session.editor, lock, (err) => {
  if (performance.now() - lastRefusal < 2500) return;  // an orbit is refused at every step
  lastRefusal = performance.now();
  tell(err.path === 'camera' || err.path.startsWith('camera.')
    ? 'The camera is fixed in this exercise: the target is drawn from this view.' : err.message);
});
const view = session.view;

const panels = new Panels(byId('panels'), editor, meshLibrary);
const callBar = new CallBar(byId('call'), () => lab.scene,
  () => (lab.scene.lights.length > 0 ? ['lights', view.light, 'frame'] : null));
const lesson = lessonView(byId('lesson'), (slug) => { void openPreset(slug); });
fetchCourse().then((course) => { lesson.setCourse(course); }, () => { lesson.setCourse(null); });
const overlayMeshes = new OverlayMeshes(assets, () => { scheduleOverlay(); probe.meshesArrived(); });
const overlay = new Overlay(overlayCanvas, overlayMeshes);

/**
 * The one way a whole scene is opened (links, presets, files, the JSON editor, the automation
 * interface): `session.open`, then an earlier scene's error goes; when it is bad, its error is
 * shown under `context`, the current scene stays, and it rejects.
 */
/** what else starts again when a scene is opened (the probe forgets the last scene's vertex) */
const whenOpened: (() => void)[] = [];
async function openScene(data: unknown, context: string, preset?: Preset | null, first = false): Promise<FilledScene> {
  try {
    const refused = lock.sceneRefusal(data);
    if (refused !== null) throw refused;
    const scene = await session.open(data, preset, first);
    for (const f of whenOpened) f();
    if (!first) notices.clear('scene');
    return scene;
  } catch (err) {
    notices.error('scene', context, err);
    throw err;
  }
}

function undo(): void {
  const step = session.undo();
  if (step === null) return;
  if (step.err !== null) notices.error('scene', 'This step cannot be restored', step.err);
  tell(`Undone: ${step.label}`);
}

function redo(): void {
  const step = session.redo();
  if (step === null) return;
  if (step.err !== null) notices.error('scene', 'This step cannot be restored', step.err);
  tell(`Redone: ${step.label}`);
}

undoButton.addEventListener('click', undo);
redoButton.addEventListener('click', redo);
window.addEventListener('keydown', (event) => {
  if (!(event.ctrlKey || event.metaKey) || event.altKey) return;
  const key = event.key.toLowerCase();
  if (key !== 'z' && key !== 'y') return;
  if (event.target instanceof HTMLElement && event.target.dataset.nativeUndo !== undefined) return;
  event.preventDefault();
  if (key === 'y' || event.shiftKey) redo();
  else undo();
}, { capture: true });

byId<HTMLButtonElement>('reset-scene').addEventListener('click', () => {
  tell(session.resetScene() ? 'The scene is as it was opened (undo brings your changes back).'
    : 'The scene is already as it was opened.');
});

// ---------------------------------------------------------------- the image: size, overlay, orbit

/**
 * Show the drawing buffer at its own size when it fits beside the bars under it, else scaled down
 * to fit (never stretched up): on a narrow screen, where it stays at the top while the controls
 * scroll under it, it takes at most 42% of the height.
 */
function layoutCanvas(): void {
  const { width, height } = lab.scene.viewport;
  const frame = viewBox.parentElement ?? viewBox;
  const stage = frame.parentElement ?? frame;
  const narrow = window.matchMedia('(max-width: 900px)').matches && !isEmbedded();
  const style = getComputedStyle(stage);
  const gap = parseFloat(style.rowGap) || 0;
  let below = parseFloat(style.paddingBottom) || 0;
  for (let el = frame.nextElementSibling; el !== null; el = el.nextElementSibling) {
    // the bars under the image count; the frame-time line may fall below the fold
    if (el instanceof HTMLElement && !el.hidden && !el.classList.contains('stats')) below += el.offsetHeight + gap;
  }
  const border = viewBox.offsetHeight - viewBox.clientHeight;
  const maxHeight = narrow ? window.innerHeight * 0.42
    : Math.max(120, window.innerHeight - frame.getBoundingClientRect().top - below - border);
  // an exercise's target shares the frame with the canvas, at its size: side by side or one above the other
  const images = frame.querySelector('.exercise-target') !== null ? 2 : 1;
  const fit = fitImages(images, width, height, Math.max(64 * images, frame.clientWidth - border * images),
    maxHeight - border * (images - 1), parseFloat(getComputedStyle(frame).columnGap) || 0, narrow);
  frame.dataset.across = String(fit.across);
  const zoom = fit.zoom;
  const css = zoom < 1 ? { w: `${Math.floor(width * zoom)}px`, h: `${Math.floor(height * zoom)}px` } : { w: '', h: '' };
  if (canvas.style.width === css.w && canvas.style.height === css.h) return;
  canvas.style.width = css.w;
  canvas.style.height = css.h;
  viewBox.dataset.zoom = zoom.toFixed(3);
  scheduleOverlay();
}
window.addEventListener('resize', () => { layoutCanvas(); scheduleOverlay(); });
// on a narrow screen the controls come right after the lesson: the help is one tap away instead
if (window.matchMedia('(max-width: 900px)').matches) byId<HTMLDetailsElement>('how').open = false;
// there the image stays at the top: what the keyboard or a selection scrolls to must land below it
new ResizeObserver(([entry]) => {
  document.documentElement.style.setProperty('--stage-h', `${Math.ceil(entry?.target.getBoundingClientRect().height ?? 0)}px`);
}).observe(viewBox.closest('.stage') ?? viewBox);

let overlayFrame = 0;
function scheduleOverlay(): void {
  if (overlayFrame !== 0) return;
  overlayFrame = requestAnimationFrame(() => {
    overlayFrame = 0;
    const rect = canvas.getBoundingClientRect();
    overlay.canvas.hidden = imageViews.mode() === 'mistake';  // four images at half size: the gizmos would sit wrong
    if (imageViews.mode() === 'observer') {
      // the observer's image: its gizmos and the scene's camera, each light named with its frame
      const observed = observer.observed();
      overlay.draw(observed, { ...overlayOptions, selected: view.light, probe: null, camera: cameraFigure(lab.scene, observed),
        lightLabel: (i) => `${lightName(i)} · ${lab.scene.lights[i]?.frame ?? ''}` }, rect.width, rect.height);
    } else {
      overlay.draw(lab.scene, { ...overlayOptions, selected: view.light, probe: probe.marks }, rect.width, rect.height);
    }
    byId('overlay-note').textContent = overlay.truncated.length > 0 ? `Shown: ${overlay.truncated.join('; ')}.` : '';
  });
}

for (const option of ['gizmos', 'normals', 'wireframe'] as const) {
  const box = byId<HTMLInputElement>(`show-${option}`);
  box.checked = overlayOptions[option];
  box.addEventListener('change', () => { overlayOptions[option] = box.checked; scheduleOverlay(); });
}

const imageScale = (): { imageHeight: number; cssHeight: number } =>
  ({ imageHeight: lab.scene.viewport.height, cssHeight: canvas.getBoundingClientRect().height });
/** The scene's camera, orbited from the image (or from the camera's image in the observer's view). */
const cameraTarget: OrbitTarget = {
  camera: () => lab.scene.camera,
  scale: imageScale,
  set: (camera, gesture) => { editor.set(['camera'], camera, gesture); },
  end: (gesture) => { editor.end(gesture); },
  home: () => { editor.set(['camera'], session.opened.camera, null); },
  click: () => undefined,
};
const imageTarget: OrbitTarget = {
  ...cameraTarget,
  click: (x, y) => {
    if (imageViews.mode() === 'mistake') {
      tell('The four images are at half size: choose "The image" above the lesson to click a light or a vertex.');
      return;
    }
    const zoom = canvas.getBoundingClientRect().width / lab.scene.viewport.width;
    const light = overlay.lightAt(x, y, zoom);
    if (light !== null) {
      editor.select({ light });
      if (side !== 'controls') showSide('controls');
      tell(`GL_LIGHT${light} selected: its controls are first on the right.`);
      return;
    }
    if (!probe.probeAt(x / zoom, y / zoom)) tell('Nothing is drawn there: click an object to see the equation at a vertex.');
  },
};
const observer = new ObserverView({
  scene: () => lab.scene,
  opened: () => session.opened,
  moved: () => { imageViews.update(); scheduleOverlay(); },
  scale: imageScale,
  lightAt: (x, y) => overlay.lightAt(x, y, canvas.getBoundingClientRect().width / lab.scene.viewport.width),
  selectLight: (light) => { editor.select({ light }); },
  setPosition: (light, position, gesture) => { editor.set(['lights', light, 'position'], position, gesture); },
  end: (gesture) => { editor.end(gesture); },
  tell,
});
attachOrbit(viewBox, () => (imageViews.mode() === 'observer' ? observer.target : imageTarget));
// the camera's image in the observer's view orbits the camera; the image around it must not see those events
const inset = byId('observer-inset');
const insetBox = byId('observer-inset-box');
attachOrbit(inset, cameraTarget);
for (const type of ['pointerdown', 'pointermove', 'pointerup', 'pointercancel', 'wheel', 'keydown', 'contextmenu']) {
  insetBox.addEventListener(type, (event) => { event.stopPropagation(); });
}
// the camera's image folds away, so that it never hides a light's dot the student wants to drag
const insetToggle = byId<HTMLButtonElement>('observer-inset-toggle');
insetToggle.addEventListener('click', () => {
  const open = inset.hidden;
  inset.hidden = !open;
  insetBox.classList.toggle('collapsed', !open);
  insetToggle.setAttribute('aria-expanded', String(open));
  insetToggle.textContent = open ? 'camera\'s image ▾' : 'camera\'s image ▸';
});
viewBox.addEventListener('keydown', (event) => {
  // 0-7 on the image: select GL_LIGHT0-7
  if (event.ctrlKey || event.metaKey || event.altKey || !/^[0-7]$/.test(event.key)) return;
  const light = Number(event.key);
  if (light >= lab.scene.lights.length) return;
  event.preventDefault();
  editor.select({ light });
  tell(`GL_LIGHT${light} selected.`);
});
byId<HTMLButtonElement>('reset-view').addEventListener('click', () => { editor.set(['camera'], session.opened.camera, null); });

/** The fix of the classic mistake `preset` is, parsed once per preset (null: it is none, or its fix is bad). */
const fixes = new WeakMap<Preset, MistakeFix | null>();
function mistakeFix(preset: Preset | null): MistakeFix | null {
  if (preset?.fix == null) return null;
  let fix = fixes.get(preset);
  if (fix === undefined) {
    try {
      fix = { scene: parseScene(preset.fix.scene), mistake: preset.fix.mistake, fix: preset.fix.fix, differs: preset.fix.differs };
    } catch (err) {
      notices.error('scene', 'The fix of this mistake cannot be drawn', err);
      fix = null;
    }
    fixes.set(preset, fix);
  }
  return fix;
}

const imageViews = views(renderer, {
  canvas, viewCanvas: byId<HTMLCanvasElement>('view-canvas'), menu: byId<HTMLSelectElement>('view-mode'),
  caption: byId('view-caption'), status: byId('view-status'), divider: byId('split-divider'),
  inset: byId<HTMLCanvasElement>('observer-inset'),
}, {
  scene: () => lab.scene,
  move: (k, to) => { editor.set(['objects'], moved(lab.scene.objects, k, to), null); },
  setDepthTest: (on) => { editor.set(['depth_test'], on, null); },
  observed: () => observer.observed(),
  resetObserver: () => { observer.reset(); },
  fix: () => mistakeFix(session.preset),
  openFix: () => {
    const preset = session.preset;
    if (preset?.fix == null) return;
    void openScene(preset.fix.scene, 'The fix cannot be opened', preset).then(() => {
      tell('The fix is the scene now (undo brings the mistake back): nothing differs.');
    }, () => undefined);
  },
});
byId('view-mode').addEventListener('change', () => { scheduleOverlay(); });
// each frame of the image: the view over it is drawn again at once
lab.onFrameDrawn(() => { imageViews.refresh(); });

// ---------------------------------------------------------------- links, presets, files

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
async function openLocation(first = false): Promise<boolean> {
  const context = 'The scene in this link cannot be opened';
  let linked: Awaited<ReturnType<typeof sceneFromLocation>>;
  try {
    linked = await sceneFromLocation();
  } catch (err) {
    notices.error('scene', context, err);  // the link itself is bad (not base64url, not JSON, no such preset)
    return false;
  }
  if (linked === null) return false;
  return openScene(linked.data, context, linked.preset, first).then(() => true, () => false);
}
window.addEventListener('hashchange', () => void openLocation());

async function openPreset(slug: string): Promise<void> {
  const context = `Preset '${slug}' cannot be opened`;
  let preset: Preset;
  try {
    preset = await fetchPreset(slug);
  } catch (err) {
    notices.error('scene', context, err);
    return;
  }
  await openScene(preset.scene, context, preset).catch(() => undefined);
}

const fileInput = byId<HTMLInputElement>('scene-file');
const menu = sceneMenu(byId<HTMLDialogElement>('scenes-dialog'), (slug) => { void openPreset(slug); },
  () => { fileInput.click(); });
byId<HTMLButtonElement>('scenes').addEventListener('click', () => { menu.show(); });
const author = exerciseAuthor({ opened: () => session.opened, scene: () => lab.scene, notices });
instructorMode(byId<HTMLButtonElement>('instructor'), { session, openScene, notices, gallery: menu,
  makeExercise: () => { author.open(); } });

async function openFile(file: File): Promise<void> {
  const context = `${file.name} cannot be opened`;
  let data: unknown;
  try {
    data = await readSceneFile(file);
  } catch (err) {
    notices.error('scene', context, err);
    return;
  }
  if (await openScene(data, context, null).then(() => true, () => false)) tell(`Opened ${file.name}.`);
}

async function addMeshFile(file: File): Promise<void> {
  tell(`Uploading ${file.name}…`);
  try {
    const info = await meshLibrary.upload(file);
    const err = addObject(editor, { asset: info.id }, file.name);
    if (err !== null) throw err;
    tell(`${file.name}: ${info.triangle_count.toLocaleString('en')} triangles, added as objects[${lab.scene.objects.length - 1}].`);
  } catch (err) {
    notices.error('scene', `${file.name} cannot be used as a mesh`, err);
  }
}

fileInput.addEventListener('change', () => {
  const file = fileInput.files?.[0];
  fileInput.value = '';
  if (file !== undefined) void openFile(file);
});
byId<HTMLButtonElement>('open-file').addEventListener('click', () => { fileInput.click(); });
byId<HTMLButtonElement>('save-file').addEventListener('click', () => {
  tell(`Saved as ${saveSceneFile(lab.scene)} (in your downloads).`);
});

const dropZone = byId('drop-zone');
const carriesFiles = (event: DragEvent): boolean => event.dataTransfer?.types.includes('Files') === true;
window.addEventListener('dragover', (event) => {
  if (!carriesFiles(event)) return;
  event.preventDefault();
  dropZone.hidden = false;
});
window.addEventListener('dragleave', (event) => { if (event.relatedTarget === null) dropZone.hidden = true; });
window.addEventListener('drop', (event) => {
  if (!carriesFiles(event)) return;
  event.preventDefault();
  dropZone.hidden = true;
  const file = event.dataTransfer?.files[0];
  if (file === undefined) return;
  const kind = fileKind(file.name);
  if (kind === 'scene') void openFile(file);
  else if (kind === 'mesh') void addMeshFile(file);
  else notices.error('scene', `${file.name} cannot be opened`, new Error('drop a scene file (.json) or a mesh file (.obj, .stl, .ply, .off, .glb)'));
});

byId<HTMLButtonElement>('share').addEventListener('click', () => {
  const url = new URL(window.location.href);
  url.search = '';
  url.hash = `scene=${encodeSceneLink(lab.scene)}`;
  window.history.replaceState(null, '', url);
  void navigator.clipboard.writeText(url.href).then(
    () => { tell('Link copied: it opens exactly this scene, this view included.'); },
    () => { tell('The link is in the address bar: copy it from there.'); },
  );
});

byId<HTMLButtonElement>('apply-json').addEventListener('click', () => {
  const context = 'The scene JSON is not valid';
  let data: unknown;
  try {
    data = decodeSceneText(jsonBox.value);
  } catch (err) {
    notices.error('scene', context, err);
    return;
  }
  openScene(data, context).catch(() => undefined);
});
byId<HTMLButtonElement>('reset-json').addEventListener('click', () => {
  jsonBox.value = JSON.stringify(lab.scene, null, 2);
});

// ---------------------------------------------------------------- the right column: controls or the OpenGL code

const code = codeView(byId('side-code'), editor, (scene) => openScene(scene, 'The program\'s scene cannot be opened', null));
lab.onSceneChanged(() => { code.sceneChanged(); });
type Side = 'controls' | 'code' | 'probe';
const SIDES: readonly Side[] = ['controls', 'code', 'probe'];
const sideTabs = SIDES.map((side) => byId<HTMLButtonElement>(`tab-${side}`));
let side: Side = 'controls';
function showSide(which: Side): void {
  side = which;
  sideTabs.forEach((tab, n) => {
    const on = SIDES[n] === which;
    tab.setAttribute('aria-selected', on ? 'true' : 'false');
    tab.tabIndex = on ? 0 : -1;
    byId(tab.getAttribute('aria-controls') ?? '').hidden = !on;
  });
  byId('panels').closest('main')?.classList.toggle('code-open', which === 'code');
  code.setShown(which === 'code');
  layoutCanvas();
  scheduleOverlay();
}
sideTabs.forEach((tab, n) => {
  tab.addEventListener('click', () => { showSide(SIDES[n] as Side); });
  tab.addEventListener('keydown', (event) => {
    const by = { ArrowRight: 1, ArrowLeft: -1 }[event.key];
    if (by === undefined) return;
    event.preventDefault();
    const next = (n + by + SIDES.length) % SIDES.length;
    showSide(SIDES[next] as Side);
    sideTabs[next]?.focus();
  });
});

// ---------------------------------------------------------------- the equation at a vertex

const probe = new ProbePanel(byId('probe'), byId('probe-empty'), {
  scene: () => lab.scene,
  objects: (scene) => overlayMeshes.objects(scene),
  shown: () => side === 'probe',
  show: () => {
    if (side === 'controls') {
      showSide('probe');
      // on a narrow screen the column is under the image: bring the table up to it
      if (window.matchMedia('(max-width: 900px)').matches) byId('side-probe').scrollIntoView({ block: 'start' });
    } else if (side === 'code') {
      tell('The equation at this vertex is in the "At a vertex" tab.');
    }
  },
  redraw: () => { scheduleOverlay(); },
  tell,
  observing: () => imageViews.mode() === 'observer' || imageViews.mode() === 'mistake',
});
probe.attachKeys(viewBox);
lab.onSceneChanged(() => { probe.refresh(); });
whenOpened.push(() => { probe.forget(); });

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

thenAndNowView(byId('then-and-now'), {
  scene: () => lab.scene,
  capture: async () => { await lab.idle(); const scene = lab.scene; return { scene, png: await lab.snapshot() }; },
  onSceneChanged: (listener) => { lab.onSceneChanged(listener); },
});

setInterval(() => {
  const s = renderer.stats;
  statsLine.textContent = `${renderer.triangleCount(lab.scene).toLocaleString('en')} triangles · `
    + `last frame ${s.lastFrameMs.toFixed(2)} ms CPU · ${s.frames} frames · ${s.shaderCompiles} shader compiles · `
    + `${s.bufferUploads} buffer uploads`;
}, 500);

// ---------------------------------------------------------------- the automation interface

const exercise = (async (): Promise<ExerciseView | null> => {
  if (exerciseSlug === null || exerciseSlug === '') return null;
  return openExercise(exerciseSlug, {
    lab, panels, lock, notices, relayout: layoutCanvas, select: (patch) => { editor.select(patch); },
    openScene: (data, context, first) => openScene(data, context, null, first),
  });
})();
const ready = (async () => {
  if ((await exercise) !== null) return;
  // the linked scene first: the default one is drawn only when there is none (or it is bad)
  if (!(await openLocation(true))) {
    await openScene(DEFAULT_SCENE, 'The default scene cannot be drawn', undefined, true).catch(() => undefined);
  }
})();
if (isEmbedded()) {
  startBridge({
    ready, scene: () => lab.scene, onSceneChanged: (listener) => { lab.onSceneChanged(listener); },
    setScene: (scene) => openScene(scene, 'The host page\'s scene cannot be opened', undefined), checks: exercise,
  });
}

const api: LightlabApi = {
  ready,
  loadScene: (scene: unknown) => openScene(scene, 'This scene cannot be drawn', null),
  getScene: () => JSON.parse(JSON.stringify(lab.scene)) as FilledScene,
  snapshot: () => lab.snapshot(),
  stats: renderer.stats,
  benchmark: (options) => benchmark(lab, options),
};
window.lightlab = api;
