import { describe, expect, it } from 'vitest';
import { buildMesh } from '../src/meshes/build';
import type { MeshSpec } from '../src/scene';
import { fillModel } from '../src/scene';
import { readVectors } from './vectors';

interface PrimitiveVector { mesh: Record<string, unknown>; positions: number[][]; normals: number[][]; indices: number[][] }

const MODELS: Record<string, string> = { sphere: 'SphereMesh', cube: 'CubeMesh', plane: 'PlaneMesh', torus: 'TorusMesh' };

function maxAbsDiff(a: Float64Array, b: number[]): number {
  let worst = 0;
  for (let i = 0; i < a.length; i++) worst = Math.max(worst, Math.abs((a[i] as number) - (b[i] as number)));
  return worst;
}

describe('primitives are the Python generators\' vertices and triangles', () => {
  const vectors = readVectors<PrimitiveVector[]>('primitives.json');

  it.each(vectors.map((v) => [JSON.stringify(v.mesh), v] as const))('%s', (_name, v) => {
    const spec = fillModel(MODELS[v.mesh.primitive as string] as string, v.mesh) as unknown as MeshSpec;
    const mesh = buildMesh(spec);
    expect(mesh).not.toBeNull();
    if (mesh === null) return;
    expect(mesh.positions.length).toBe(v.positions.length * 3);
    expect(mesh.normals.length).toBe(v.normals.length * 3);
    expect(maxAbsDiff(mesh.positions, v.positions.flat())).toBeLessThanOrEqual(1e-12);
    expect(maxAbsDiff(mesh.normals, v.normals.flat())).toBeLessThanOrEqual(1e-12);
    expect(Array.from(mesh.indices)).toEqual(v.indices.flat());
    expect(mesh.colors).toBeNull();
  });

  it('covers every primitive', () => {
    expect(new Set(vectors.map((v) => v.mesh.primitive))).toEqual(new Set(Object.keys(MODELS)));
  });
});

describe('inline meshes', () => {
  it('keep their data and colors', () => {
    const mesh = buildMesh({
      positions: [[0, 0, 0], [1, 0, 0], [0, 1, 0]], normals: [[0, 0, 1], [0, 0, 1], [0, 0, 1]],
      indices: [[0, 1, 2]], colors: [[1, 0, 0, 1], [0, 1, 0, 1], [0, 0, 1, 0.5]],
    } as unknown as MeshSpec);
    expect(Array.from(mesh?.positions ?? [])).toEqual([0, 0, 0, 1, 0, 0, 0, 1, 0]);
    expect(Array.from(mesh?.indices ?? [])).toEqual([0, 1, 2]);
    expect(Array.from(mesh?.colors ?? []).slice(8)).toEqual([0, 0, 1, 0.5]);
  });

  it('an asset is fetched, not built', () => {
    expect(buildMesh({ asset: 'teapot' })).toBeNull();
  });
});
