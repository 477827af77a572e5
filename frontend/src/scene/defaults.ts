/**
 * The spec's defaults, in one place: the `default`s of the committed JSON Schema. A missing field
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
