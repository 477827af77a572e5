/** The mesh every renderer draws: vertices and `GL_TRIANGLES` in list order (backend: meshes/mesh.py). */

/**
 * A triangle mesh in object coordinates, as flat arrays.
 *
 * positions : (n * 3) float64, x y z per vertex
 * normals   : (n * 3) float64, not necessarily unit length
 * indices   : (m * 3) uint32, one triangle per three, counter-clockwise = front with front_face "ccw"
 * colors    : (n * 4) float64 or null; null means every vertex takes the object's `color`
 */
export interface Mesh {
  positions: Float64Array;
  normals: Float64Array;
  indices: Uint32Array;
  colors: Float64Array | null;
}

export function vertexCount(mesh: Mesh): number {
  return mesh.positions.length / 3;
}

export function triangleCount(mesh: Mesh): number {
  return mesh.indices.length / 3;
}

/** A mesh from nested arrays (`[[x,y,z], ...]`), as inline scene data and the mesh endpoint give it. */
export function meshFromArrays(
  positions: readonly (readonly number[])[],
  normals: readonly (readonly number[])[],
  indices: readonly (readonly number[])[],
  colors: readonly (readonly number[])[] | null,
): Mesh {
  return {
    positions: Float64Array.from(positions.flat()),
    normals: Float64Array.from(normals.flat()),
    indices: Uint32Array.from(indices.flat()),
    colors: colors === null ? null : Float64Array.from(colors.flat()),
  };
}
