/**
 * The scene with every default filled in (what `getScene()` returns and the renderer draws), as
 * types derived from the generated ones: every optional field becomes required.
 */
import type * as G from './types.gen';

/** `T` with every optional property required, recursively (tuples stay tuples; `null` stays allowed). */
export type Filled<T> = T extends readonly unknown[]
  ? { [K in keyof T]: Filled<T[K]> }
  : T extends object
    ? { [K in keyof T]-?: Filled<T[K]> }
    : T;

export type Vec3 = [number, number, number];
export type Vec4 = [number, number, number, number];
export type RGBA = Vec4;

/** A light after the index defaults: diffuse and specular are always set. */
export type FilledLight = Omit<Filled<G.Light>, 'diffuse' | 'specular'> & { diffuse: RGBA; specular: RGBA };
export type FilledScene = Omit<Filled<G.LightlabScene>, 'lights'> & { lights: FilledLight[] };
export type FilledObject = FilledScene['objects'][number];
export type FilledMaterial = FilledObject['material'];
export type FilledMaterialBack = Filled<G.MaterialBack>;
export type FilledCamera = FilledScene['camera'];
export type FilledLightModel = FilledScene['light_model'];
export type FilledColorMaterial = Filled<G.ColorMaterial>;
export type MeshSpec = FilledObject['mesh'];
export type TransformOp = FilledObject['transform'][number];
export type InlineMesh = Filled<G.InlineMesh>;
export type PrimitiveMesh = Filled<G.SphereMesh> | Filled<G.CubeMesh> | Filled<G.PlaneMesh> | Filled<G.TorusMesh>;
