import fs from 'node:fs';
import path from 'node:path';
import { afterEach, describe, expect, it, vi } from 'vitest';
import { AssetError, AssetLoader, triangleCount } from '../src/meshes/build';
import { REPO } from './vectors';

const SRC = path.join(REPO, 'frontend', 'src');
/** The layers below the app (drawing, describing and fetching for scenes) must work without the page around them. */
const BELOW_APP = ['meshes', 'gl', 'scene', 'lighting', 'net'];

function sourcesUnder(dir: string): string[] {
  return fs.readdirSync(dir, { withFileTypes: true }).flatMap((entry) => {
    const at = path.join(dir, entry.name);
    if (entry.isDirectory()) return sourcesUnder(at);
    return /\.ts$/.test(entry.name) ? [at] : [];
  });
}

/** The modules a file imports from: `import … from`, `export … from`, `import '…'` and `import('…')`. */
function importsOf(text: string): string[] {
  const found: string[] = [];
  const patterns = [/\b(?:import|export)\s[^'"`;]*?\bfrom\s*['"]([^'"]+)['"]/g, /\bimport\s*['"]([^'"]+)['"]/g,
    /\bimport\s*\(\s*['"]([^'"]+)['"]\s*\)/g];
  for (const pattern of patterns) for (const match of text.matchAll(pattern)) found.push(match[1] as string);
  return found;
}

describe('the layers below the app', () => {
  it('find the import lines the check reads', () => {
    const text = "import { a } from '../app/x';\nexport { b } from \"./y\";\nimport type {\n  C,\n} from '../app/z';\n"
      + "import './side-effect';\nconst m = import('../app/lazy');";
    expect(importsOf(text)).toEqual(['../app/x', './y', '../app/z', './side-effect', '../app/lazy']);
  });

  it.each(BELOW_APP)('%s imports nothing from the app', (layer) => {
    const files = sourcesUnder(path.join(SRC, layer));
    expect(files.length).toBeGreaterThan(0);
    const app = path.join(SRC, 'app');
    const wrong = files.flatMap((file) => importsOf(fs.readFileSync(file, 'utf8'))
      .filter((spec) => spec.startsWith('.'))
      .map((spec) => path.resolve(path.dirname(file), spec))
      .filter((target) => target === app || target.startsWith(`${app}${path.sep}`))
      .map((target) => `${path.relative(SRC, file)} imports ${path.relative(SRC, target)}`));
    expect(wrong, 'the app is built on these layers, not the other way round: pass what they need in, '
      + 'or move it below both (net/ holds the requests to the service)').toEqual([]);
  });
});

const TRIANGLE = { id: 'tri', vertex_count: 3, triangle_count: 1, positions: [[0, 0, 0], [1, 0, 0], [0, 1, 0]],
  normals: [[0, 0, 1], [0, 0, 1], [0, 0, 1]], indices: [[0, 1, 2]], colors: null };

function answer(status: number, body: unknown, retryAfter: string | null = null): Response {
  const headers: Record<string, string> = { 'content-type': 'application/json' };
  if (retryAfter !== null) headers['Retry-After'] = retryAfter;
  return new Response(JSON.stringify(body), { status, headers });
}

describe('mesh files are fetched as every request to the service is', () => {
  afterEach(() => { vi.unstubAllGlobals(); });

  it('asked again after the Retry-After of a busy service', async () => {
    const fetched = vi.fn()
      .mockResolvedValueOnce(answer(503, { error: { status: 503, message: 'busy' } }, '0'))
      .mockResolvedValueOnce(answer(429, { error: { status: 429, message: 'slow down' } }, '0'))
      .mockResolvedValueOnce(answer(200, TRIANGLE));
    vi.stubGlobal('fetch', fetched);
    const mesh = await new AssetLoader().load('tri');
    expect(triangleCount(mesh)).toBe(1);
    expect(fetched).toHaveBeenCalledTimes(3);
    expect(fetched.mock.calls[0]?.[0]).toBe('api/meshes/tri');
  });

  it('failing with the service\'s own words', async () => {
    vi.stubGlobal('fetch', () => Promise.resolve(answer(404, { error: { status: 404, message: "no mesh 'nope'" } })));
    const err = await new AssetLoader().load('nope').catch((e: unknown) => e);
    expect(err).toBeInstanceOf(AssetError);
    expect((err as AssetError).message).toBe("no mesh 'nope'");
  });
});
