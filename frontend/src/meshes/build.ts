/** From a scene's mesh description to the `Mesh` the renderer draws (backend: meshes/build.py). */
import type { MeshSpec } from '../scene';
import { meshFromArrays, type Mesh } from './mesh';
import { cube, plane, sphere, torus } from './primitives';

/** The mesh of a primitive or inline description; null for an asset (fetched from the service). */
export function buildMesh(spec: MeshSpec): Mesh | null {
  if ('primitive' in spec) {
    switch (spec.primitive) {
      case 'sphere':
        return sphere(spec.radius, spec.slices, spec.stacks);
      case 'cube':
        return cube(spec.size);
      case 'plane':
        return plane(spec.width, spec.depth, spec.nx, spec.nz);
      case 'torus':
        return torus(spec.major_radius, spec.minor_radius, spec.sides, spec.rings);
    }
  }
  if ('asset' in spec) return null;
  return meshFromArrays(spec.positions, spec.normals, spec.indices, spec.colors);
}

/** A key that is equal for two descriptions exactly when they give the same mesh. */
export function meshKey(spec: MeshSpec): string {
  return 'asset' in spec ? `asset:${spec.asset}` : JSON.stringify(spec);
}

export { type Mesh, vertexCount, triangleCount } from './mesh';
export { AssetLoader, AssetError } from './assets';
