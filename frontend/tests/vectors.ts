/** Reads the shared vectors that scripts/gen_vectors.py writes from the Python reference. */
import fs from 'node:fs';
import path from 'node:path';
import { fileURLToPath } from 'node:url';

export const REPO = path.resolve(path.dirname(fileURLToPath(import.meta.url)), '../..');

/** `{"$number": "NaN"}` and friends back to the numbers JSON cannot hold. */
function revive(_key: string, value: unknown): unknown {
  if (typeof value === 'object' && value !== null && !Array.isArray(value)) {
    const keys = Object.keys(value);
    const special = (value as Record<string, unknown>).$number;
    if (keys.length === 1 && typeof special === 'string') {
      return { NaN: NaN, Infinity: Infinity, '-Infinity': -Infinity }[special] ?? value;
    }
  }
  return value;
}

// eslint-disable-next-line @typescript-eslint/no-unnecessary-type-parameters -- the caller names the shape
export function readVectors<T>(name: string): T {
  return JSON.parse(fs.readFileSync(path.join(REPO, 'tests', 'vectors', name), 'utf8'), revive) as T;
}
