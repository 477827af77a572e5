/**
 * Mesh assets (shipped files and uploads) come from the service, as the arrays the backend draws:
 * `GET /api/meshes/{name}` -> {"id", "vertex_count", "triangle_count", "positions": [[x,y,z]...],
 * "normals": [...], "indices": [[i,j,k]...], "colors": [[r,g,b,a]...] | null}.
 */
import { meshFromArrays, type Mesh } from './mesh';

export interface MeshResponse {
  id: string;
  vertex_count: number;
  triangle_count: number;
  positions: number[][];
  normals: number[][];
  indices: number[][];
  colors: number[][] | null;
}

/** An asset that cannot be had; the message says why (the service's own words where it gave some). */
export class AssetError extends Error {
  override name = 'AssetError';
}

/** The service's own words: `{"error": {"status", "message", "path"?}}`. */
function describeFailure(status: number, body: unknown): string {
  const message = (body as { error?: { message?: unknown } } | null)?.error?.message;
  return typeof message === 'string' ? message : `the service answered HTTP ${status}`;
}

/** Fetches assets once each; a failed fetch is not cached, so it can be retried. */
export class AssetLoader {
  private readonly cache = new Map<string, Promise<Mesh>>();

  constructor(private readonly baseUrl = 'api/meshes/') {}

  load(name: string): Promise<Mesh> {
    let pending = this.cache.get(name);
    if (pending === undefined) {
      pending = this.fetchMesh(name);
      this.cache.set(name, pending);
      pending.catch(() => this.cache.delete(name));
    }
    return pending;
  }

  private async fetchMesh(name: string): Promise<Mesh> {
    let response: Response;
    try {
      response = await fetch(`${this.baseUrl}${encodeURIComponent(name)}`);
    } catch (err) {
      throw new AssetError(`cannot reach the service for asset '${name}': ${String(err)}`);
    }
    const body = await response.json().catch(() => null) as unknown;
    if (!response.ok) throw new AssetError(describeFailure(response.status, body));
    const m = body as MeshResponse | null;
    if (m === null || !Array.isArray(m.positions) || !Array.isArray(m.normals) || !Array.isArray(m.indices)) {
      throw new AssetError(`the service sent no mesh for asset '${name}'`);
    }
    return meshFromArrays(m.positions, m.normals, m.indices, m.colors ?? null);
  }
}
