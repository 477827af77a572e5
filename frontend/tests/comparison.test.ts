import { afterEach, describe, expect, it, vi } from 'vitest';
import {
  agrees, blobOfDataUrl, compareForm, fetchComparison, fetchRender, figureRows, fitZoom, formatPercent, formatPsnr,
  formatZoom, parseCompareResult, rendererLimit, verdictText, type CompareResult, type Figures,
} from '../src/app/comparison';
import { parseScene } from '../src/scene';

/** The figures of a comparison that agrees, as `POST /api/compare` answers them. */
const AGREEING: Figures = {
  agree: true, width: 160, height: 160, matching_fraction: 0.99992, matching_fraction_a: 1,
  matching_fraction_b: 0.99992, non_matching: 2, non_matching_inside: 0, max_channel_difference: 1,
  mean_absolute_error: 0.0041, psnr: 53.41, differing_pixels: 20,
};
const ANSWER: CompareResult = { ...AGREEING, renderer: 'reference', heatmap_png_base64: 'iVBORw0KGgo=' };
const SCENE = { format: 'lightlab-scene/1', viewport: { width: 8, height: 4 }, lights: [{}],
  objects: [{ mesh: { primitive: 'sphere' } }] };

afterEach(() => { vi.unstubAllGlobals(); });

describe('the verdict', () => {
  it('follows the rule: at least 99.9% matching and none inside a triangle', () => {
    expect(agrees(AGREEING)).toBe(true);
    expect(agrees({ ...AGREEING, matching_fraction: 0.999 })).toBe(true);
    expect(agrees({ ...AGREEING, matching_fraction: 0.99899 })).toBe(false);
    expect(agrees({ ...AGREEING, non_matching_inside: 1 })).toBe(false);
  });

  it('says why two renders disagree', () => {
    expect(verdictText(AGREEING, 'the reference renderer')).toEqual({ agree: true, headline: 'agree',
      detail: 'The canvas and the reference renderer draw the same image, by the lab\'s rule.' });
    const bad = verdictText({ ...AGREEING, agree: false, matching_fraction: 0.95, non_matching_inside: 1 }, 'X');
    expect(bad.headline).toBe('disagree');
    expect(bad.detail).toBe('The canvas and X differ: only 95.000% of the pixels match (99.900% needed); '
      + '1 non-matching pixel lies inside triangles.');
    expect(verdictText({ ...AGREEING, non_matching_inside: 3, agree: false }, 'X').detail)
      .toContain('3 non-matching pixels lie inside triangles');
  });

  it('notes a service verdict that contradicts the rule', () => {
    expect(verdictText({ ...AGREEING, agree: false }, 'X').detail).toContain('(The service\'s verdict was disagree.)');
  });
});

describe('the figures as text', () => {
  it('never round a fraction below 1 up to 100%', () => {
    expect(formatPercent(1)).toBe('100.000%');
    expect(formatPercent(0.999999)).toBe('99.999%');
    expect(formatPercent(0.999)).toBe('99.900%');
    expect(formatPercent(0.5)).toBe('50.000%');
  });

  it('give PSNR in dB, infinite for identical images', () => {
    expect(formatPsnr(53.41)).toBe('53.4 dB');
    expect(formatPsnr(null)).toBe('∞ (identical images)');
  });

  it('list the figures in order, flagging the ones that break the rule', () => {
    const rows = figureRows(AGREEING);
    expect(rows.map((r) => [r.key, r.value])).toEqual([
      ['matching', '99.992%'], ['inside', '0'], ['max', '1 / 255'], ['mae', '0.004 / 255'], ['psnr', '53.4 dB'],
      ['differing', '20'],
    ]);
    expect(rows.some((r) => r.failing)).toBe(false);
    expect(rows[1]?.note).toBe('must be 0 · 2 non-matching in all, 2 on edges');
    expect(rows[5]?.note).toBe('of 25,600 (160 × 160)');
    const failing = figureRows({ ...AGREEING, matching_fraction: 0.9, non_matching_inside: 4 });
    expect(failing.filter((r) => r.failing).map((r) => r.key)).toEqual(['matching', 'inside']);
  });
});

describe('the answer of POST /api/compare', () => {
  it('is checked field by field', () => {
    expect(parseCompareResult(JSON.parse(JSON.stringify(ANSWER)))).toEqual(ANSWER);
    expect(parseCompareResult({ ...ANSWER, psnr: null }).psnr).toBeNull();
    const missing: Partial<CompareResult> = { ...ANSWER };
    delete missing.non_matching_inside;
    expect(() => parseCompareResult(missing)).toThrow('non_matching_inside');
    expect(() => parseCompareResult({ ...ANSWER, psnr: 'inf' })).toThrow('psnr');
    expect(() => parseCompareResult(null)).toThrow('not a JSON object');
  });
});

describe('the requests', () => {
  it('send the scene as a text field and the canvas as a PNG file part', async () => {
    const png = new Blob([new Uint8Array([137, 80, 78, 71])]);
    const form = compareForm(SCENE, png, 'opengl');
    expect(form.get('scene')).toBe(JSON.stringify(SCENE));
    expect(form.get('renderer')).toBe('opengl');
    const image = form.get('image');
    expect(image).toBeInstanceOf(File);
    expect((image as File).name).toBe('canvas.png');
    expect((image as File).type).toBe('image/png');
    expect([...new Uint8Array(await (image as File).arrayBuffer())]).toEqual([137, 80, 78, 71]);
  });

  it('turn the snapshot\'s data URL into the PNG\'s bytes', async () => {
    const blob = blobOfDataUrl('data:image/png;base64,iVBORw0KGgo=');
    expect(blob.type).toBe('image/png');
    expect([...new Uint8Array(await blob.arrayBuffer())]).toEqual([137, 80, 78, 71, 13, 10, 26, 10]);
    expect(() => blobOfDataUrl('data:image/png,rawtext')).toThrow('not a base64 data: URL');
    expect(() => blobOfDataUrl('https://example.com/x.png')).toThrow('not a base64 data: URL');
  });

  it('ask the service for its render and its comparison', async () => {
    const calls: [string, RequestInit][] = [];
    vi.stubGlobal('fetch', (url: string, init: RequestInit) => {
      calls.push([url, init]);
      return Promise.resolve(url.endsWith('compare')
        ? new Response(JSON.stringify(ANSWER), { headers: { 'Content-Type': 'application/json' } })
        : new Response(new Uint8Array([1, 2, 3]), { headers: { 'Content-Type': 'image/png' } }));
    });
    const png = await fetchRender(SCENE, 'opengl');
    expect(png.type).toBe('image/png');
    expect(calls[0]?.[0]).toBe('api/render?renderer=opengl');
    expect(calls[0]?.[1].method).toBe('POST');
    expect(calls[0]?.[1].body).toBe(JSON.stringify(SCENE));
    expect(await fetchComparison(SCENE, png, 'reference')).toEqual(ANSWER);
    expect(calls[1]?.[0]).toBe('api/compare');
    expect((calls[1]?.[1].body as FormData).get('renderer')).toBe('reference');
  });

  it('fail with the service\'s own message', async () => {
    const message = 'scene.per_fragment_lighting: is the lab\'s extension, not OpenGL: the opengl renderer '
      + 'cannot draw it (use the reference renderer)';
    vi.stubGlobal('fetch', () => Promise.resolve(new Response(
      JSON.stringify({ error: { status: 422, message, path: 'scene.per_fragment_lighting' } }), { status: 422 })));
    await expect(fetchComparison(SCENE, new Blob([]), 'opengl')).rejects.toMatchObject({ message, status: 422 });
  });
});

describe('the renderers a scene allows', () => {
  it('keep per_fragment_lighting scenes from the opengl renderer', () => {
    const pf = parseScene({ ...SCENE, per_fragment_lighting: true });
    expect(rendererLimit(pf, 'opengl')).toContain('per_fragment_lighting');
    expect(rendererLimit(pf, 'reference')).toBeNull();
    expect(rendererLimit(parseScene(SCENE), 'opengl')).toBeNull();
  });
});

describe('the zoom that fits three images side by side', () => {
  it('magnifies small scenes and shrinks wide ones by whole fractions', () => {
    expect(fitZoom(96, 1340)).toBe(4);
    expect(fitZoom(160, 1340)).toBe(2);
    expect(fitZoom(400, 1340)).toBe(1);
    expect(fitZoom(512, 1340)).toBe(1 / 2);
    expect(fitZoom(768, 1340)).toBe(1 / 2);
    expect(fitZoom(2048, 1340)).toBe(1 / 4);
    expect(fitZoom(2048, 100)).toBe(1 / 4);
    expect(fitZoom(432, 1328, 3, 16)).toBe(1);
    expect(fitZoom(433, 1328, 3, 16)).toBe(1 / 2);
  });

  it('is named as the menu names it', () => {
    expect([4, 1, 1 / 2, 1 / 3].map(formatZoom)).toEqual(['4×', '1×', '1/2×', '1/3×']);
  });
});
