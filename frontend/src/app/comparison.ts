/**
 * The lab's comparison (docs/rasterization.md) of the canvas with the service's render of the same scene: the requests
 * (`POST /api/render?renderer=...` for the service's image, `POST /api/compare` with the scene and
 * the canvas's PNG for the figures and the heatmap), the verdict rule and the figures as text.
 *
 * The rule ("Comparing two images of one scene"): a pixel matches when some pixel of its 3x3
 * neighborhood in the other image is within TOLERANCE/255 in every channel; two renders agree when at
 * least MIN_MATCHING of the pixels of each match the other and no non-matching pixel lies inside a triangle.
 */
import type { FilledScene } from '../scene';
import rule from './comparison-rule.gen.json';
import { request, ServiceError } from './service';

export const RENDERERS = ['reference', 'opengl'] as const;
export type ServerRenderer = (typeof RENDERERS)[number];

// The rule is lightlab.compare's, written out by scripts/gen_vectors.py: the page explains the service's verdict.
/** In 1/255 steps: a channel may differ this much and still match. */
export const TOLERANCE: number = rule.tolerance;
/** The fraction of each image's pixels that must match the other. */
export const MIN_MATCHING: number = rule.min_matching;

/** The figures of `POST /api/compare` (A is the service's render, B the canvas). */
export interface Figures {
  agree: boolean;
  width: number;
  height: number;
  /** the smaller of the two directions */
  matching_fraction: number;
  /** pixels of the service's render that match the canvas */
  matching_fraction_a: number;
  /** pixels of the canvas that match the service's render */
  matching_fraction_b: number;
  /** pixels that fail to match in either direction */
  non_matching: number;
  /** ... of which inside a triangle (must be 0) */
  non_matching_inside: number;
  /** at pixels both images cover, in 1/255 steps */
  max_channel_difference: number;
  /** over all pixels and channels, in 1/255 steps */
  mean_absolute_error: number;
  /** dB; null for identical images */
  psnr: number | null;
  /** pixels that are not bit-identical */
  differing_pixels: number;
}

export interface CompareResult extends Figures {
  renderer: string;
  /** the diff heatmap, a base64 PNG */
  heatmap_png_base64: string;
}

const NUMBER_FIELDS = ['width', 'height', 'matching_fraction', 'matching_fraction_a', 'matching_fraction_b',
  'non_matching', 'non_matching_inside', 'max_channel_difference', 'mean_absolute_error', 'differing_pixels'] as const;

/** The answer of `POST /api/compare`, checked; an Error naming the first field that is not as documented. */
export function parseCompareResult(body: unknown): CompareResult {
  if (typeof body !== 'object' || body === null) throw new Error('the comparison is not a JSON object');
  const o = body as Record<string, unknown>;
  const bad = (field: string): Error => new Error(`the comparison's ${field} is missing or not as documented`);
  if (typeof o.agree !== 'boolean') throw bad('agree');
  for (const f of NUMBER_FIELDS) if (typeof o[f] !== 'number') throw bad(f);
  if (o.psnr !== null && typeof o.psnr !== 'number') throw bad('psnr');
  if (typeof o.heatmap_png_base64 !== 'string') throw bad('heatmap_png_base64');
  if (typeof o.renderer !== 'string') throw bad('renderer');
  return o as unknown as CompareResult;
}

/** The comparison's verdict on the figures. */
export function agrees(f: Figures): boolean {
  return f.matching_fraction >= MIN_MATCHING && f.non_matching_inside === 0;
}

/**
 * The verdict in words: agree or disagree, with the reasons of a disagreement; and a note when the
 * service's own `agree` says otherwise (it should never).
 */
export function verdictText(f: Figures, against: string): { agree: boolean; headline: string; detail: string } {
  const agree = agrees(f);
  const reasons: string[] = [];
  if (f.matching_fraction < MIN_MATCHING) {
    reasons.push(`only ${formatPercent(f.matching_fraction)} of the pixels match (${formatPercent(MIN_MATCHING)} needed)`);
  }
  if (f.non_matching_inside > 0) {
    const n = f.non_matching_inside;
    reasons.push(`${n.toLocaleString('en')} non-matching pixel${n === 1 ? ' lies' : 's lie'} inside triangles`);
  }
  let detail = agree
    ? `The canvas and ${against} draw the same image, by the lab's rule.`
    : `The canvas and ${against} differ: ${reasons.join('; ')}.`;
  if (f.agree !== agree) detail += ` (The service's verdict was ${f.agree ? 'agree' : 'disagree'}.)`;
  return { agree, headline: agree ? 'agree' : 'disagree', detail };
}

/** A fraction as a percentage with three decimals, never rounded up to 100% when not all match. */
export function formatPercent(fraction: number): string {
  const text = (100 * fraction).toFixed(3);
  return text === '100.000' && fraction < 1 ? '99.999%' : `${text}%`;
}

export function formatPsnr(psnr: number | null): string {
  return psnr === null ? '∞ (identical images)' : `${psnr.toFixed(1)} dB`;
}

export interface FigureRow {
  /** a stable name, for the page's data-figure attribute and the tests */
  key: string;
  label: string;
  value: string;
  /** what the value is measured against, for a reader */
  note: string;
  /** whether this figure alone breaks the rule */
  failing: boolean;
}

/** The figures as the view shows them, in its order. */
export function figureRows(f: Figures): FigureRow[] {
  const pixels = f.width * f.height;
  const count = (n: number): string => n.toLocaleString('en');
  return [
    {
      key: 'matching', label: 'Matching pixels', value: formatPercent(f.matching_fraction),
      note: `at least ${formatPercent(MIN_MATCHING)} needed · canvas ${formatPercent(f.matching_fraction_b)}, `
        + `service ${formatPercent(f.matching_fraction_a)}`,
      failing: f.matching_fraction < MIN_MATCHING,
    },
    {
      key: 'inside', label: 'Non-matching inside triangles', value: count(f.non_matching_inside),
      note: `must be 0 · ${count(f.non_matching)} non-matching in all, `
        + `${count(f.non_matching - f.non_matching_inside)} on edges`,
      failing: f.non_matching_inside > 0,
    },
    {
      key: 'max', label: 'Largest channel difference', value: `${f.max_channel_difference} / 255`,
      note: `at pixels both images cover · a match allows ${TOLERANCE} / 255`, failing: false,
    },
    {
      key: 'mae', label: 'Mean absolute error', value: `${f.mean_absolute_error.toFixed(3)} / 255`,
      note: 'over all pixels and channels', failing: false,
    },
    { key: 'psnr', label: 'PSNR', value: formatPsnr(f.psnr), note: 'higher is closer', failing: false },
    {
      key: 'differing', label: 'Pixels not bit-identical', value: count(f.differing_pixels),
      note: `of ${count(pixels)} (${f.width} × ${f.height})`, failing: false,
    },
  ];
}

/** Why `renderer` cannot draw `scene`, as the service would refuse it; null when it can. */
export function rendererLimit(scene: FilledScene, renderer: ServerRenderer): string | null {
  if (renderer === 'opengl' && scene.per_fragment_lighting) {
    return 'this scene uses per_fragment_lighting, the lab\'s extension: the opengl renderer cannot draw it';
  }
  return null;
}

/** The bytes of a base64 `data:` URL as a Blob of its media type. */
export function blobOfDataUrl(url: string): Blob {
  const match = /^data:([^;,]*)(;base64)?,(.*)$/s.exec(url);
  if (match === null || match[2] === undefined) throw new Error('not a base64 data: URL');
  const binary = atob(match[3] ?? '');
  return new Blob([Uint8Array.from(binary, (c) => c.charCodeAt(0))], { type: match[1] ?? '' });
}

/**
 * The multipart body of `POST /api/compare`: `scene` as a text field (the service refuses it as a
 * file), `image` as a PNG file part, `renderer`.
 */
export function compareForm(scene: unknown, png: Blob, renderer: ServerRenderer): FormData {
  const form = new FormData();
  form.append('scene', JSON.stringify(scene));
  form.append('image', png.type === 'image/png' ? png : new Blob([png], { type: 'image/png' }), 'canvas.png');
  form.append('renderer', renderer);
  return form;
}

/** The service's render of `scene`, a PNG. */
export async function fetchRender(scene: unknown, renderer: ServerRenderer, base = 'api/'): Promise<Blob> {
  const response = await request(`${base}render?renderer=${renderer}`, {
    method: 'POST', headers: { 'Content-Type': 'application/json' }, body: JSON.stringify(scene),
  });
  return response.blob();
}

/** The figures and heatmap of `png` (the canvas) against the service's render of `scene`. */
export async function fetchComparison(scene: unknown, png: Blob, renderer: ServerRenderer,
  base = 'api/'): Promise<CompareResult> {
  const response = await request(`${base}compare`, { method: 'POST', body: compareForm(scene, png, renderer) });
  let body: unknown;
  try {
    body = await response.json();
  } catch {
    throw new ServiceError('the service\'s comparison is not JSON', response.status);
  }
  return parseCompareResult(body);
}

/** The zooms the view offers: whole magnifications, and whole fractions for scenes too wide for the page. */
export const ZOOM_STEPS = [4, 3, 2, 1, 1 / 2, 1 / 3, 1 / 4] as const;

/**
 * The largest of ZOOM_STEPS at which `count` images `width` pixels wide, `gap` apart, fit side by
 * side in `available` pixels (the smallest step when none does).
 */
export function fitZoom(width: number, available: number, count = 3, gap = 16): number {
  for (const zoom of ZOOM_STEPS) {
    if (count * Math.round(width * zoom) + (count - 1) * gap <= available) return zoom;
  }
  return ZOOM_STEPS[ZOOM_STEPS.length - 1] as number;
}

/** A zoom as the view names it: 2×, 1×, 1/2×. */
export function formatZoom(zoom: number): string {
  return zoom >= 1 ? `${zoom}×` : `1/${Math.round(1 / zoom)}×`;
}
