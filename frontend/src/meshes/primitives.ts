/**
 * The four primitives, generated exactly as docs/primitives.md says (backend: meshes/primitives.py), so that
 * every renderer draws the same vertices in the same order; tests/vectors/primitives.json locks
 * them to the Python generators. The arithmetic is written in the same order as numpy evaluates it.
 */
import type { Mesh } from './mesh';

/**
 * The corners a, b, c, d of every cell of a (rows x cols) grid, row by row, for vertex index
 * v(i, j) = i*(cols+1) + j (Python: `_grid_quads`): a = v(i,j), b = v(i+1,j), c = v(i+1,j+1), d = v(i,j+1).
 */
function gridQuads(rows: number, cols: number, emit: (a: number, b: number, c: number, d: number, i: number) => void): void {
  for (let i = 0; i < rows; i++) {
    for (let j = 0; j < cols; j++) {
      const a = i * (cols + 1) + j, b = (i + 1) * (cols + 1) + j;
      emit(a, b, b + 1, a + 1, i);
    }
  }
}

/** Poles on the y axis; the pole rows emit one triangle per cell, the others two. */
export function sphere(radius = 1, slices = 32, stacks = 16): Mesh {
  const n = (stacks + 1) * (slices + 1);
  const positions = new Float64Array(n * 3);
  const normals = new Float64Array(n * 3);
  for (let i = 0; i <= stacks; i++) {
    const phi = (Math.PI * i) / stacks;
    for (let j = 0; j <= slices; j++) {
      const theta = (2 * Math.PI * j) / slices;
      const v = (i * (slices + 1) + j) * 3;
      normals[v] = Math.sin(phi) * Math.sin(theta);
      normals[v + 1] = Math.cos(phi);
      normals[v + 2] = Math.sin(phi) * Math.cos(theta);
      for (let k = 0; k < 3; k++) positions[v + k] = radius * (normals[v + k] as number);
    }
  }
  const indices: number[] = [];
  gridQuads(stacks, slices, (a, b, c, d, i) => {
    if (i !== 0) indices.push(a, b, d);
    if (i !== stacks - 1) indices.push(d, b, c);
  });
  return { positions, normals, indices: Uint32Array.from(indices), colors: null };
}

/** The cube's corners in units of h = size/2, 4 per face, faces +x, -x, +y, -y, +z, -z. */
const CUBE_FACES: readonly (readonly [number, number, number])[][] = [
  [[1, -1, 1], [1, -1, -1], [1, 1, -1], [1, 1, 1]],
  [[-1, -1, -1], [-1, -1, 1], [-1, 1, 1], [-1, 1, -1]],
  [[-1, 1, 1], [1, 1, 1], [1, 1, -1], [-1, 1, -1]],
  [[-1, -1, -1], [1, -1, -1], [1, -1, 1], [-1, -1, 1]],
  [[-1, -1, 1], [1, -1, 1], [1, 1, 1], [-1, 1, 1]],
  [[1, -1, -1], [-1, -1, -1], [-1, 1, -1], [1, 1, -1]],
];
const CUBE_NORMALS: readonly (readonly [number, number, number])[] = [
  [1, 0, 0], [-1, 0, 0], [0, 1, 0], [0, -1, 0], [0, 0, 1], [0, 0, -1],
];

/** 24 vertices, 4 per face in the order +x, -x, +y, -y, +z, -z. */
export function cube(size = 1): Mesh {
  const h = size / 2;
  const positions = Float64Array.from(CUBE_FACES.flat(2).map((c) => h * c));
  const normals = Float64Array.from(CUBE_NORMALS.flatMap((nrm) => [...nrm, ...nrm, ...nrm, ...nrm]));
  const indices: number[] = [];
  for (let face = 0; face < 6; face++) {
    const f = 4 * face;
    indices.push(f, f + 1, f + 2, f, f + 2, f + 3);
  }
  return { positions, normals, indices: Uint32Array.from(indices), colors: null };
}

/** In the xz plane at y = 0, facing +y; rows k along z, columns i along x. */
export function plane(width = 2, depth = 2, nx = 1, nz = 1): Mesh {
  const n = (nz + 1) * (nx + 1);
  const positions = new Float64Array(n * 3);
  const normals = new Float64Array(n * 3);
  for (let k = 0; k <= nz; k++) {
    for (let i = 0; i <= nx; i++) {
      const v = (k * (nx + 1) + i) * 3;
      positions[v] = -width / 2 + (width * i) / nx;
      positions[v + 2] = -depth / 2 + (depth * k) / nz;
      normals[v + 1] = 1;
    }
  }
  const indices: number[] = [];
  gridQuads(nz, nx, (a, b, c, d) => indices.push(a, b, c, a, c, d));
  return { positions, normals, indices: Uint32Array.from(indices), colors: null };
}

/** Around the y axis: rings i along the major circle, sides j around the tube. */
export function torus(majorRadius = 0.7, minorRadius = 0.3, sides = 16, rings = 32): Mesh {
  const n = (rings + 1) * (sides + 1);
  const positions = new Float64Array(n * 3);
  const normals = new Float64Array(n * 3);
  for (let i = 0; i <= rings; i++) {
    const u = (2 * Math.PI * i) / rings;
    for (let j = 0; j <= sides; j++) {
      const v = (2 * Math.PI * j) / sides;
      const at = (i * (sides + 1) + j) * 3;
      const nx = Math.cos(v) * Math.sin(u), ny = Math.sin(v), nz = Math.cos(v) * Math.cos(u);
      normals[at] = nx;
      normals[at + 1] = ny;
      normals[at + 2] = nz;
      positions[at] = majorRadius * Math.sin(u) + minorRadius * nx;
      positions[at + 1] = 0 + minorRadius * ny;
      positions[at + 2] = majorRadius * Math.cos(u) + minorRadius * nz;
    }
  }
  const indices: number[] = [];
  gridQuads(rings, sides, (a, b, c, d) => indices.push(a, b, c, a, c, d));
  return { positions, normals, indices: Uint32Array.from(indices), colors: null };
}
