/**
 * The scene format's defaults (docs/scene-format.md), in one place: the `default`s of the committed JSON Schema. A missing field
 * takes its schema default; a missing object takes its model's defaults (`{}` filled in); a missing
 * list is empty; a union takes the member an empty object selects (the perspective camera). The one
 * default the schema cannot state is by index: GL_LIGHT0 is white, the others black
 * (model.py `Scene._fill_light_defaults`).
 */
import { fieldsOf, modelSchema, refName, ROOT_MODEL, type SchemaNode } from './schema';
import type { RGBA } from './filled';

type JsonObject = Record<string, unknown>;

const WHITE: RGBA = [1, 1, 1, 1];
const BLACK: RGBA = [0, 0, 0, 1];

/** Whether `obj` has `key` with a value (a key set to undefined counts as missing, like JSON). */
export function present(obj: JsonObject, key: string): boolean {
  return Object.prototype.hasOwnProperty.call(obj, key) && obj[key] !== undefined;
}

function clone<T>(v: T): T {
  return v === null || typeof v !== 'object' ? v : (JSON.parse(JSON.stringify(v)) as T);
}

/** The member of a union (`oneOf`) that `value` belongs to: its required fields are there and its constants match. */
function member(value: JsonObject, alternatives: SchemaNode[]): string {
  for (const alt of alternatives) {
    const name = refName(alt.$ref ?? '');
    const schema = modelSchema(name);
    const props = schema.properties ?? {};
    const requiredHere = (schema.required ?? []).every((k) => present(value, k));
    const constantsMatch = Object.entries(props).every(([k, p]) => {
      if (p.const === undefined) return true;
      return present(value, k) ? value[k] === p.const : p.default === p.const;
    });
    if (requiredHere && constantsMatch) return name;
  }
  throw new Error('scene defaults: a value that belongs to no member of its union (validate it first)');
}

function fillNode(v: unknown, node: SchemaNode): unknown {
  if (node.$ref !== undefined) return fillModel(refName(node.$ref), v as JsonObject);
  if (node.oneOf !== undefined) return fillModel(member(v as JsonObject, node.oneOf), v as JsonObject);
  if (node.anyOf !== undefined) {
    if (v === null) return null;
    const nonNull = node.anyOf.filter((a) => a.type !== 'null');
    return nonNull.length === 1 ? fillNode(v, nonNull[0] as SchemaNode) : v;
  }
  if (node.type === 'array' && Array.isArray(v)) {
    const items = node.items;
    return items !== undefined ? v.map((x: unknown) => fillNode(x, items)) : clone(v);
  }
  return v;
}

/** The value a missing field takes. */
function missing(node: SchemaNode): unknown {
  if (Object.prototype.hasOwnProperty.call(node, 'default')) return clone(node.default);
  if (node.$ref !== undefined || node.oneOf !== undefined) return fillNode({}, node);
  if (node.type === 'array') return [];
  throw new Error('scene defaults: an optional field with no default');
}

/**
 * A copy of `obj`, a valid instance of model `name`, with every missing field filled in
 * (recursively), fields in definition order.
 */
export function fillModel(name: string, obj: JsonObject): JsonObject {
  const props = modelSchema(name).properties ?? {};
  const out: JsonObject = {};
  for (const field of fieldsOf(name)) {
    const node = props[field] as SchemaNode;
    out[field] = present(obj, field) ? fillNode(obj[field], node) : missing(node);
  }
  if (name === ROOT_MODEL) {
    (out.lights as JsonObject[]).forEach((light, i) => {
      const byIndex = i === 0 ? WHITE : BLACK;
      if (light.diffuse === null) light.diffuse = [...byIndex];
      if (light.specular === null) light.specular = [...byIndex];
    });
  }
  return out;
}

/** A path into a scene: field names and list indices (`['lights', 0, 'diffuse', 2]`). */
export type ScenePath = readonly (string | number)[];

/**
 * The object schema and model name `node` stands for at `value`, following $ref, oneOf and a
 * nullable anyOf. A union with no value to decide by takes its first member that has `field`.
 */
function resolveModel(node: SchemaNode, value: unknown, field: string): { name: string; schema: SchemaNode } | null {
  let n = node;
  for (;;) {
    if (n.$ref !== undefined) {
      const name = refName(n.$ref);
      return { name, schema: modelSchema(name) };
    }
    if (n.oneOf !== undefined) {
      const name = typeof value === 'object' && value !== null ? member(value as JsonObject, n.oneOf)
        : n.oneOf.map((alt) => refName(alt.$ref ?? '')).find((m) => modelSchema(m).properties?.[field] !== undefined);
      return name === undefined ? null : { name, schema: modelSchema(name) };
    }
    const nonNull = n.anyOf?.filter((a) => a.type !== 'null');
    if (nonNull?.length === 1) {
      n = nonNull[0] as SchemaNode;
      continue;
    }
    return null;
  }
}

/** The innermost field of a model on a path: its model, name, schema, and where it is in the path. */
export interface FieldAt {
  model: string;
  name: string;
  node: SchemaNode;
  at: number;
}

/**
 * The innermost field on `path` in `scene` (a filled scene, whose values decide the union members
 * on the path; where it has none, the member with the field is taken): `['lights', 1, 'diffuse', 0]`
 * -> Light's `diffuse`, at 2. Null where the path leaves the format.
 */
export function fieldAt(scene: unknown, path: ScenePath): FieldAt | null {
  let node: SchemaNode = modelSchema(ROOT_MODEL);
  let model = ROOT_MODEL;
  let value: unknown = scene;
  let field: FieldAt | null = null;
  for (let n = 0; n < path.length; n++) {
    const seg = path[n] as string | number;
    if (typeof seg === 'string') {
      if (node.properties === undefined) {
        const resolved = resolveModel(node, value, seg);
        if (resolved === null) return null;
        node = resolved.schema;
        model = resolved.name;
      }
      const child = node.properties?.[seg];
      if (child === undefined) return null;
      field = { model, name: seg, node: child, at: n };
      node = child;
    } else {
      const list = node.anyOf?.find((a) => a.type === 'array') ?? node;
      const item = list.prefixItems?.[seg] ?? list.items;
      if (item === undefined) return null;
      node = item;
    }
    value = (value as Record<string | number, unknown> | null | undefined)?.[seg];
  }
  return field;
}

/**
 * The format's default of the value at `path` in `scene`: the schema default of the innermost
 * field on the path, indexed by what follows it (`['lights', 1, 'diffuse', 0]` -> 0, GL_LIGHT1
 * being black). Undefined where the format gives none (a required field, an element of a list).
 */
export function defaultAt(scene: unknown, path: ScenePath): unknown {
  const field = fieldAt(scene, path);
  if (field === null) return undefined;
  let d: unknown;
  if (field.model === 'Light' && (field.name === 'diffuse' || field.name === 'specular')) {
    d = [...(path[field.at - 1] === 0 ? WHITE : BLACK)];
  } else if (Object.prototype.hasOwnProperty.call(field.node, 'default')) {
    d = clone(field.node.default);
  } else {
    return undefined;
  }
  for (const seg of path.slice(field.at + 1)) d = (d as Record<string | number, unknown> | null | undefined)?.[seg];
  return d;
}

/** GL_LIGHTi with every field at the format's default (white diffuse and specular for GL_LIGHT0 only). */
export function defaultLight(i: number): JsonObject {
  const light = fillModel('Light', {});
  light.diffuse = [...(i === 0 ? WHITE : BLACK)];
  light.specular = [...(i === 0 ? WHITE : BLACK)];
  return light;
}
