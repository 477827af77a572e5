/**
 * The "Compare with reference" view: the canvas as drawn (its drawing buffer, through the lab's
 * snapshot), the service's render of the same scene (the reference renderer, or Mesa's opengl where
 * the scene allows) and the diff heatmap, side by side at the same pixel size, with the lab's
 * verdict, the figures and a legend of the heatmap's colors.
 *
 * It compares on demand only (Refresh): a scene change after a comparison marks it stale, and
 * nothing is sent while sliders move. The view's state is on `data-state` of its root: `empty`,
 * `busy`, `done`, `stale` or `error`.
 */
import type { FilledScene } from '../scene';
import {
  blobOfDataUrl, fetchComparison, fetchRender, figureRows, fitZoom, formatZoom, RENDERERS, rendererLimit, TOLERANCE,
  verdictText, ZOOM_STEPS,
  type CompareResult, type ServerRenderer,
} from './comparison';
import { button, h } from './dom';
import { ServiceError } from './service';

export interface CompareSource {
  /** the current scene */
  scene(): FilledScene;
  /** the current scene and a PNG data URL of the canvas drawing it, once every frame due is drawn */
  capture(): Promise<{ scene: FilledScene; png: string }>;
}

export interface CompareView {
  /** to be called on every change of the scene: a comparison of an earlier scene turns stale */
  sceneChanged(): void;
  /** compare the canvas with the service's render now */
  refresh(): Promise<void>;
}

const RENDERER_NAMES: Record<ServerRenderer, string> = {
  reference: 'the reference renderer',
  opengl: 'the opengl renderer (Mesa)',
};
const RENDERER_OPTIONS: Record<ServerRenderer, string> = {
  reference: 'reference (the lab\'s renderer)',
  opengl: 'opengl (Mesa\'s fixed-function pipeline)',
};
const GAP_PX = 16;

interface Shown {
  scene: FilledScene;
  renderer: ServerRenderer;
}

function legend(): HTMLElement {
  const swatch = (cls: string): HTMLElement => h('span', { class: `swatch ${cls}`, 'aria-hidden': 'true' });
  return h('div', { class: 'legend', 'aria-label': 'heatmap colors' },
    h('strong', {}, 'Heatmap'),
    h('span', { class: 'item' }, swatch('same'), 'identical (the service\'s image, dimmed)'),
    h('span', { class: 'item' }, swatch('within'), `differs, but matches: dark blue (1/255) to cyan (${TOLERANCE}/255 or more)`),
    h('span', { class: 'item' }, swatch('edge'), 'does not match, on an edge (allowed)'),
    h('span', { class: 'item' }, swatch('inside'), 'does not match, inside a triangle (never allowed)'));
}

interface Figure {
  box: HTMLElement;
  img: HTMLImageElement;
  label: HTMLElement;
  size: HTMLElement;
}

function figure(key: string, label: string): Figure {
  const img = h('img', { alt: label, 'data-image': key });
  const labelLine = h('span', { class: 'label' }, label);
  const size = h('span', { class: 'size' });
  return { box: h('figure', { class: 'compare-image' }, h('figcaption', {}, labelLine, size), img),
    img, label: labelLine, size };
}

/** Build the view into `root` (emptied) and return its handle. */
export function compareView(root: HTMLElement, source: CompareSource, base = 'api/'): CompareView {
  let shown: Shown | null = null;
  let serverUrl: string | null = null;
  let busy = false;

  const refreshButton = button('Refresh', () => { void refresh(); }, { class: 'primary', id: 'compare-refresh' });
  const rendererMenu = h('select', { id: 'compare-renderer', 'aria-label': 'compare with' },
    ...RENDERERS.map((r) => h('option', { value: r }, RENDERER_OPTIONS[r])));
  const zoomMenu = h('select', { id: 'compare-zoom', 'aria-label': 'zoom' },
    h('option', { value: 'auto' }, 'fit the page'),
    ...[...ZOOM_STEPS].reverse().map((z) => h('option', { value: String(z) }, formatZoom(z))));
  const status = h('span', { class: 'compare-status', role: 'status' });
  const zoomNote = h('span', { class: 'compare-zoom-note' });
  const limit = h('p', { class: 'hint compare-limit' });
  const errorBox = h('div', { class: 'error compare-error', role: 'alert' });
  const verdict = h('p', { class: 'verdict', id: 'compare-verdict' });
  const canvasFig = figure('canvas', 'Canvas: WebGL2 in this browser');
  const serverFig = figure('server', 'Service: the reference renderer');
  const heatFig = figure('heatmap', 'Differences: heatmap');
  const figures = h('table', { class: 'figures', id: 'compare-figures' });
  const result = h('div', { class: 'compare-result' },
    verdict,
    h('div', { class: 'compare-images' }, canvasFig.box, serverFig.box, heatFig.box),
    h('div', { class: 'compare-facts' }, figures, legend()));
  errorBox.hidden = true;
  result.hidden = true;
  limit.hidden = true;

  root.replaceChildren(
    h('summary', {}, 'Compare with reference'),
    h('div', { class: 'compare-bar' },
      refreshButton,
      h('label', {}, 'compare with ', rendererMenu),
      h('label', {}, 'zoom ', zoomMenu),
      zoomNote,
      status),
    limit, errorBox, result);

  const selected = (): ServerRenderer => rendererMenu.value as ServerRenderer;

  function setState(state: 'empty' | 'busy' | 'done' | 'stale' | 'error', text: string): void {
    root.dataset.state = state;
    status.textContent = text;
    status.classList.toggle('stale', state === 'stale');
    result.classList.toggle('stale', state === 'stale');
  }

  function zoomFor(width: number): number {
    const picked = zoomMenu.value;
    if (picked !== 'auto') return Number(picked);
    return fitZoom(width, result.clientWidth || root.clientWidth - 24, 3, GAP_PX);
  }

  function resize(): void {
    if (shown === null) return;
    const { width, height } = shown.scene.viewport;
    const zoom = zoomFor(width);
    for (const img of [canvasFig.img, serverFig.img, heatFig.img]) {
      img.width = Math.max(1, Math.round(width * zoom));
      img.height = Math.max(1, Math.round(height * zoom));
    }
    const size = `${width} × ${height} pixels${zoom !== 1 ? ` · at ${formatZoom(zoom)}` : ''}`;
    zoomNote.textContent = zoom < 1 ? `shrunk to ${formatZoom(zoom)} to fit: pick 1× to see every pixel` : '';
    for (const f of [canvasFig, serverFig, heatFig]) f.size.textContent = size;
  }

  function showLimit(): void {
    const why = rendererLimit(source.scene(), selected());
    limit.hidden = why === null;
    limit.textContent = why === null ? '' : `Note: ${why}; the service will refuse it. Compare with reference instead.`;
  }

  function showError(context: string, err: unknown): void {
    const message = err instanceof Error ? err.message : String(err);
    const status = err instanceof ServiceError && err.status !== null ? `HTTP ${err.status}` : null;
    errorBox.replaceChildren(h('strong', {}, context), h('p', {}, message),
      ...(status !== null ? [h('p', { class: 'hint' }, `The service answered ${status}.`)] : []));
    errorBox.hidden = false;
  }

  function showResult(scene: FilledScene, renderer: ServerRenderer, png: string, server: Blob,
    compared: CompareResult): void {
    if (serverUrl !== null) URL.revokeObjectURL(serverUrl);
    serverUrl = URL.createObjectURL(server);
    canvasFig.img.src = png;
    serverFig.img.src = serverUrl;
    heatFig.img.src = `data:image/png;base64,${compared.heatmap_png_base64}`;
    serverFig.label.textContent = `Service: ${RENDERER_NAMES[renderer]}`;
    serverFig.img.alt = serverFig.label.textContent;
    const v = verdictText(compared, RENDERER_NAMES[renderer]);
    verdict.className = `verdict ${v.agree ? 'agree' : 'disagree'}`;
    verdict.replaceChildren(h('span', { class: 'badge', 'data-verdict': v.headline }, v.headline), ' ', v.detail);
    figures.replaceChildren(...figureRows(compared).map((row) => h('tr', { 'data-figure': row.key,
      class: row.failing ? 'failing' : undefined },
    h('th', { scope: 'row' }, row.label), h('td', { class: 'value' }, row.value), h('td', { class: 'note' }, row.note))));
    shown = { scene, renderer };
    result.hidden = false;
    resize();
  }

  function sceneChanged(): void {
    showLimit();
    if (shown === null || busy) return;
    if (source.scene() !== shown.scene || selected() !== shown.renderer) {
      setState('stale', 'The scene changed since this comparison: press Refresh to compare again.');
    } else if (root.dataset.state === 'stale') {
      setState('done', 'Up to date.');
    }
  }

  async function refresh(): Promise<void> {
    if (busy) return;
    busy = true;
    refreshButton.disabled = true;
    errorBox.hidden = true;
    const renderer = selected();
    setState('busy', `Comparing with ${RENDERER_NAMES[renderer]}…`);
    let context = 'The canvas cannot be read';
    try {
      const { scene, png } = await source.capture();
      context = `The service cannot compare this scene with ${RENDERER_NAMES[renderer]}`;
      const image = blobOfDataUrl(png);
      const [server, compared] = await Promise.all([
        fetchRender(scene, renderer, base), fetchComparison(scene, image, renderer, base)]);
      showResult(scene, renderer, png, server, compared);
      setState('done', 'Up to date.');
    } catch (err) {
      shown = null;
      result.hidden = true;
      zoomNote.textContent = '';
      showError(err instanceof ServiceError && err.status === null ? 'No answer from the lab\'s service' : context, err);
      setState('error', 'No comparison.');
    } finally {
      busy = false;
      refreshButton.disabled = false;
    }
    sceneChanged();
  }

  rendererMenu.addEventListener('change', sceneChanged);
  zoomMenu.addEventListener('change', resize);
  root.addEventListener('toggle', resize);
  window.addEventListener('resize', () => { if (zoomMenu.value === 'auto') resize(); });
  setState('empty', 'Press Refresh to compare the canvas with the service\'s render of this scene.');
  showLimit();
  return { sceneChanged, refresh };
}
