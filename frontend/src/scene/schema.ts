/**
 * The committed JSON Schema (generated from the pydantic models) as the one description of the
 * scene format in the browser: validation, defaults and the types all read it.
 *
 * The schema lists properties sorted by name; `field-order.gen.json` (generated from the same
 * models by scripts/gen_vectors.py) gives each model's fields in definition order, which is the
 * order pydantic checks them in and lists them in "allowed:" hints.
 */
import schemaJson from './scene.schema.json';
import fieldOrderJson from './field-order.gen.json';

/** The subset of JSON Schema (draft 2020-12) that `lightlab schema` emits. */
export interface SchemaNode {
  $ref?: string;
  type?: 'object' | 'array' | 'number' | 'integer' | 'boolean' | 'string' | 'null';
  properties?: Record<string, SchemaNode>;
  required?: string[];
  additionalProperties?: boolean;
  items?: SchemaNode;
  prefixItems?: SchemaNode[];
  minItems?: number;
  maxItems?: number;
  minLength?: number;
  maxLength?: number;
  minimum?: number;
  maximum?: number;
  exclusiveMinimum?: number;
  exclusiveMaximum?: number;
  enum?: unknown[];
  const?: unknown;
  default?: unknown;
  anyOf?: SchemaNode[];
  oneOf?: SchemaNode[];
  title?: string;
  description?: string;
}

interface RootSchema extends SchemaNode {
  $defs: Record<string, SchemaNode>;
}

export const SCHEMA = schemaJson as unknown as RootSchema;
/** The name the root model goes by in `field-order.gen.json` (the schema's title). */
export const ROOT_MODEL = 'LightlabScene';
const FIELD_ORDER = fieldOrderJson as Record<string, string[]>;

/** The object schema of a model: `ROOT_MODEL` or a name under `$defs`. */
export function modelSchema(name: string): SchemaNode {
  const node = name === ROOT_MODEL ? SCHEMA : SCHEMA.$defs[name];
  if (node === undefined) throw new Error(`scene schema: no model ${name}`);
  return node;
}

/** The model name a `$ref` points at (`#/$defs/Light` -> `Light`). */
export function refName(ref: string): string {
  const prefix = '#/$defs/';
  if (!ref.startsWith(prefix)) throw new Error(`scene schema: unsupported $ref ${ref}`);
  return ref.slice(prefix.length);
}

/** A model's fields in definition order. */
export function fieldsOf(name: string): string[] {
  const order = FIELD_ORDER[name];
  if (order === undefined) throw new Error(`scene schema: no field order for ${name}`);
  return order;
}

/** The schema of field `field` of model `name`. */
export function propertyOf(name: string, field: string): SchemaNode {
  const node = modelSchema(name).properties?.[field];
  if (node === undefined) throw new Error(`scene schema: ${name} has no field ${field}`);
  return node;
}

/**
 * GL_SPOT_CUTOFF's one value outside the cone (180: no spot cone), and the cone's widest (90), from the
 * schema's two members of Light.spot_cutoff; every module that treats "no cone" specially reads them.
 */
export const NO_CONE = ((): number => {
  const value = propertyOf('Light', 'spot_cutoff').anyOf?.find((member) => member.const !== undefined)?.const;
  if (typeof value !== 'number') throw new Error('scene schema: Light.spot_cutoff has no value for "no cone"');
  return value;
})();
export const CONE_MAX = ((): number => {
  const value = propertyOf('Light', 'spot_cutoff').anyOf?.find((member) => member.type === 'number')?.maximum;
  if (value === undefined) throw new Error('scene schema: Light.spot_cutoff has no widest cone');
  return value;
})();

/** Every model the field-order table names, for the test that it matches the schema. */
export function modelNames(): string[] {
  return Object.keys(FIELD_ORDER);
}
