/**
 * Mesh assets (shipped files and uploads) come from the service, as the arrays the backend draws:
 * `GET /api/meshes/{name}` -> {"id", "vertex_count", "triangle_count", "positions": [[x,y,z]...],
 * "normals": [...], "indices": [[i,j,k]...], "colors": [[r,g,b,a]...] | null}.
 */
import { request, ServiceError } from '../net/http';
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
    let body: unknown;
    try {
      // A time limit, and the service's own words when it refuses (`request` turns both into messages).
      const response = await request(`${this.baseUrl}${encodeURIComponent(name)}`);
      body = await response.json().catch(() => null) as unknown;
    } catch (err) {
      if (err instanceof ServiceError && err.status !== null) throw new AssetError(err.message); // its own words
      throw new AssetError(`asset '${name}': ${err instanceof Error ? err.message : String(err)}`);
    }
    const m = body as MeshResponse | null;
    if (m === null || !Array.isArray(m.positions) || !Array.isArray(m.normals) || !Array.isArray(m.indices)) {
      throw new AssetError(`the service sent no mesh for asset '${name}'`);
    }
    return meshFromArrays(m.positions, m.normals, m.indices, m.colors ?? null);
  }
}
