/**
 * Where a scene enters the browser: validate it once and name the first bad value by its path,
 * with exactly the messages of backend/lightlab/scene/validate.py (the shared vectors in
 * tests/vectors/bad-scenes.json prove it).
 *
 * Types, ranges, lengths, enums and required fields come from the committed JSON Schema; what the
 * schema cannot say (pydantic's discriminators and the models' cross-field validators) is ported
 * from backend/lightlab/scene/model.py below, function for function. The first error is the one
 * pydantic reports first: fields in definition order, depth first; a model's unknown fields after
 * its declared ones; a model's own checks only once all its fields are valid.
 */
import { fillModel, present } from './defaults';
import { pyJsonDumps, pyStrRepr, fmt } from './pyformat';
import { fieldsOf, modelSchema, refName, ROOT_MODEL, type SchemaNode } from './schema';
import type { FilledScene } from './filled';

export const FORMAT = 'lightlab-scene/1';

/** A scene that is not valid: `path` names the bad value (`""` for the document itself). */
export class SceneError extends Error {
  readonly path: string;
  readonly detail: string;

  constructor(path: string, message: string) {
    super(path ? `${path}: ${message}` : message);
    this.name = 'SceneError';
    this.path = path;
    this.detail = message;
  }
}

/** A location as pydantic reports it: field names, list indices and union tags. */
type Loc = readonly (string | number)[];
interface Failure {
  loc: Loc;
  message: string;
  /** a fixed-length array that is too short reports its first missing item (see `toSceneError`) */
  missingItem?: boolean;
}

type JsonObject = Record<string, unknown>;

function isObject(v: unknown): v is JsonObject {
  return typeof v === 'object' && v !== null && !Array.isArray(v);
}

// ---------------------------------------------------------------- paths (validate.py: format_path)

/** Discriminator tags pydantic puts into error locations; they are not part of the JSON path. */
const UNION_TAGS = new Set(['sphere', 'cube', 'plane', 'torus', 'asset', 'inline', 'translate', 'rotate', 'scale',
  'perspective', 'ortho']);

/** Whether loc[i] is a discriminator tag pydantic inserted, not a field name (validate.py `_is_union_tag`). */
function isUnionTag(loc: Loc, i: number): boolean {
  const part = loc[i];
  const parent = i > 0 ? loc[i - 1] : undefined;
  const grandparent = i > 1 ? loc[i - 2] : undefined;
  return typeof part === 'string' && UNION_TAGS.has(part)
    && (parent === 'mesh' || parent === 'camera' || (typeof parent === 'number' && grandparent === 'transform'));
}

/** `['lights', 2, 'spot_cutoff']` -> `lights[2].spot_cutoff`, without the union tags. */
export function formatPath(loc: Loc): string {
  let out = '';
  loc.forEach((part, i) => {
    if (typeof part === 'number') out += `[${part}]`;
    else if (!isUnionTag(loc, i)) out += out ? `.${part}` : part;
  });
  return out;
}

// ---------------------------------------------------------------- "unknown field" hints (validate.py: _allowed_fields)

/** Union tags and the model each names (validate.py's table). */
const TAG_MODELS: Record<string, string> = {
  sphere: 'SphereMesh', cube: 'CubeMesh', plane: 'PlaneMesh', torus: 'TorusMesh', asset: 'AssetMesh',
  inline: 'InlineMesh', perspective: 'PerspectiveCamera', ortho: 'OrthoCamera', translate: 'Translate',
  rotate: 'Rotate', scale: 'Scale',
};

/** The first model inside a field's schema (`X`, `X | None`, `list[X]`, a union's first member): `_model_of`. */
function modelOf(node: SchemaNode): string | null {
  if (node.$ref !== undefined) return refName(node.$ref);
  for (const alt of [...(node.anyOf ?? []), ...(node.oneOf ?? [])]) {
    const found = modelOf(alt);
    if (found !== null) return found;
  }
  return node.items !== undefined ? modelOf(node.items) : null;
}

/**
 * The fields of the model that holds `loc[-1]`, walked as validate.py's `_allowed_fields` walks it:
 * a union tag names its member, a field name follows that field into its model; anything else, or a
 * walk that reaches a value that is not a model, has no hint.
 */
function allowedFields(loc: Loc): string[] | null {
  let model: string | null = ROOT_MODEL;
  for (let i = 0; i < loc.length - 1; i++) {
    const part = loc[i];
    if (typeof part === 'number' || part === undefined || model === null) continue;
    const props: Record<string, SchemaNode> = modelSchema(model).properties ?? {};
    if (isUnionTag(loc, i)) model = TAG_MODELS[part] ?? null;
    else if (Object.prototype.hasOwnProperty.call(props, part)) model = modelOf(props[part] as SchemaNode);
    else return null;
  }
  return model === null ? null : fieldsOf(model);
}

// ---------------------------------------------------------------- discriminators (model.py)

const PRIMITIVES = ['sphere', 'cube', 'plane', 'torus'];

/** model.py `_mesh_kind`. */
function meshKind(v: unknown): string | null {
  if (!isObject(v)) return null;
  if (present(v, 'primitive')) {
    const p = v.primitive;
    return typeof p === 'string' && PRIMITIVES.includes(p) ? p : null;
  }
  if (present(v, 'asset')) return 'asset';
  if (present(v, 'positions')) return 'inline';
  return null;
}

/** model.py `_projection_kind`. */
function projectionKind(v: unknown): string {
  if (isObject(v)) {
    if (!Object.prototype.hasOwnProperty.call(v, 'projection') || v.projection === undefined) return 'perspective';
    return typeof v.projection === 'string' ? v.projection : 'invalid';
  }
  return 'perspective';
}

/** model.py `_op_kind`. */
function opKind(v: unknown): string | null {
  if (isObject(v)) {
    for (const key of ['translate', 'rotate', 'scale']) if (present(v, key)) return key;
  }
  return null;
}

interface Discriminated {
  kind: (v: unknown) => string | null;
  models: Record<string, string>;
  message: string;
}

/** The three discriminated unions of the format, keyed by their first member, with model.py's messages. */
const UNIONS: Record<string, Discriminated> = {
  SphereMesh: {
    kind: meshKind,
    models: { sphere: 'SphereMesh', cube: 'CubeMesh', plane: 'PlaneMesh', torus: 'TorusMesh', asset: 'AssetMesh',
      inline: 'InlineMesh' },
    message: 'must be {"primitive": "sphere" | "cube" | "plane" | "torus", ...}, {"asset": name} '
      + 'or inline {"positions", "normals", "indices"}',
  },
  PerspectiveCamera: {
    kind: projectionKind,
    models: { perspective: 'PerspectiveCamera', ortho: 'OrthoCamera' },
    message: 'projection must be "perspective" or "ortho"',
  },
  Translate: {
    kind: opKind,
    models: { translate: 'Translate', rotate: 'Rotate', scale: 'Scale' },
    message: 'must be {"translate": [x,y,z]}, {"rotate": [angle,x,y,z]} or {"scale": [x,y,z]}',
  },
};

// ---------------------------------------------------------------- checks the schema cannot express (model.py)

type Vec3 = [number, number, number];
/** A model validator's complaint: the sub-path of the bad value and what is wrong with it. */
type Semantic = [subpath: Loc, message: string] | null;

/** Field validators (pydantic AfterValidator), run right after the field's own type check. */
const FIELD_CHECKS: Record<string, Record<string, (v: unknown) => string | null>> = {
  Light: {
    // NonZeroVec3
    spot_direction: (v) => ((v as number[]).every((c) => c === 0) ? 'the direction must not be all 0' : null),
  },
  Rotate: {
    // _check_axis
    rotate: (v) => {
      const r = v as number[];
      return r[1] === 0 && r[2] === 0 && r[3] === 0 ? 'the axis (items 1..3) must not be all 0' : null;
    },
  },
};

/** _CameraBase._check_look_at */
function checkLookAt(cam: JsonObject): Semantic {
  const eye = cam.eye as Vec3;
  const center = cam.center as Vec3;
  const u = cam.up as Vec3;
  const f = [center[0] - eye[0], center[1] - eye[1], center[2] - eye[2]] as Vec3;
  if (f.every((x) => x === 0)) return [['center'], 'must differ from eye'];
  const cross = [u[1] * f[2] - u[2] * f[1], u[2] * f[0] - u[0] * f[2], u[0] * f[1] - u[1] * f[0]] as Vec3;
  const scale = Math.hypot(...u) * Math.hypot(...f);
  if (scale === 0 || Math.hypot(...cross) <= 1e-12 * scale) {
    return [['up'], 'must not be 0 or parallel to the view direction (center - eye)'];
  }
  return null;
}

/** Model validators (pydantic `model_validator(mode="after")`), run on the model with its defaults. */
const MODEL_CHECKS: Record<string, (m: JsonObject) => Semantic> = {
  PerspectiveCamera: (cam) => {
    const lookAt = checkLookAt(cam);
    if (lookAt !== null) return lookAt;
    // _check_depth_range
    const near = cam.near as number;
    return near < (cam.far as number) ? null : [['far'], `must be greater than near (${fmt(near)})`];
  },
  OrthoCamera: (cam) => {
    const lookAt = checkLookAt(cam);
    if (lookAt !== null) return lookAt;
    // _check_extent
    for (const [a, b] of [['left', 'right'], ['bottom', 'top'], ['near', 'far']] as const) {
      if (cam[a] === cam[b]) return [[b], `must differ from ${a}`];
    }
    return null;
  },
  Light: (light) => {
    // Light._check
    if (light.constant_attenuation === 0 && light.linear_attenuation === 0 && light.quadratic_attenuation === 0) {
      return [['quadratic_attenuation'], 'the three attenuation coefficients may not all be 0'];
    }
    if ((light.transform as unknown[]).length > 0 && light.frame !== 'model') {
      return [['transform'], `is only allowed with frame "model" (frame is "${String(light.frame)}")`];
    }
    return null;
  },
  InlineMesh: (mesh) => {
    // InlineMesh._check_counts
    const n = (mesh.positions as unknown[]).length;
    const normals = mesh.normals as unknown[];
    if (normals.length !== n) return [['normals'], `must have one normal per position (${n}), got ${normals.length}`];
    const colors = mesh.colors as unknown[] | null;
    if (colors !== null && colors.length !== n) {
      return [['colors'], `must have one color per position (${n}), got ${colors.length}`];
    }
    const indices = mesh.indices as number[][];
    for (let t = 0; t < indices.length; t++) {
      const tri = indices[t] as number[];
      for (let k = 0; k < tri.length; k++) {
        const i = tri[k] as number;
        if (!(i >= 0 && i < n)) return [['indices', t, k], `must be in [0, ${n - 1}] (got ${i}): ${n} positions`];
      }
    }
    return null;
  },
};

// ---------------------------------------------------------------- the walk (pydantic's strict JSON mode)

const FINITE = 'must be a finite number (NaN and Infinity are not allowed)';

/** model.py `_range`'s wording for the bounds of a number schema, or null when it has none. */
function rangeText(node: SchemaNode): string | null {
  const lo = node.minimum ?? node.exclusiveMinimum;
  const hi = node.maximum ?? node.exclusiveMaximum;
  const loOpen = node.exclusiveMinimum !== undefined;
  const hiOpen = node.exclusiveMaximum !== undefined;
  if (lo !== undefined && hi !== undefined) {
    return `must be in ${loOpen ? '(' : '['}${fmt(lo)}, ${fmt(hi)}${hiOpen ? ')' : ']'}`;
  }
  if (lo !== undefined) return `must be ${loOpen ? '>' : '>='} ${fmt(lo)}`;
  if (hi !== undefined) return `must be ${hiOpen ? '<' : '<='} ${fmt(hi)}`;
  return null;
}

function inRange(node: SchemaNode, v: number): boolean {
  if (node.minimum !== undefined && v < node.minimum) return false;
  if (node.exclusiveMinimum !== undefined && v <= node.exclusiveMinimum) return false;
  if (node.maximum !== undefined && v > node.maximum) return false;
  if (node.exclusiveMaximum !== undefined && v >= node.exclusiveMaximum) return false;
  return true;
}

/** pydantic's wording for a Literal: `'a'`, `'a' or 'b'`, `'a', 'b' or 'c'`. */
function literalText(values: unknown[]): string {
  const shown = values.map((v) => (typeof v === 'string' ? pyStrRepr(v) : pyJsonDumps(v)));
  return shown.length === 1 ? `must be ${shown[0]}` : `must be ${shown.slice(0, -1).join(', ')} or ${shown.at(-1)}`;
}

/** Python's len(str): code points, not UTF-16 units. */
function codePoints(s: string): number {
  let n = 0;
  for (const ch of s) n += ch.length > 0 ? 1 : 0;
  return n;
}

function checkNumber(v: unknown, loc: Loc): Failure | null {
  if (typeof v !== 'number') return { loc, message: 'must be a number' };
  if (!Number.isFinite(v)) return { loc, message: FINITE };
  return null;
}

/**
 * `known`: the value at the same location of a scene already valid (undefined: none). A container
 * that is that very object was checked then and is not walked again (a control's change copies only
 * the containers along its path, so the rest, inline meshes included, is shared).
 */
function validateNode(v: unknown, node: SchemaNode, loc: Loc, known?: unknown): Failure | null {
  if (known !== undefined && v === known && typeof v === 'object' && v !== null) return null;
  if (node.$ref !== undefined) return validateModel(v, refName(node.$ref), loc, known);
  if (node.oneOf !== undefined) return validateUnion(v, node.oneOf, loc, known);
  if (node.anyOf !== undefined) return validateAnyOf(v, node.anyOf, loc, known);
  if (node.enum !== undefined || node.const !== undefined) {
    const allowed = node.enum ?? [node.const];
    return allowed.includes(v) ? null : { loc, message: literalText(allowed) };
  }
  switch (node.type) {
    case 'number': {
      const bad = checkNumber(v, loc);
      if (bad !== null) return bad;
      const text = rangeText(node);
      return text !== null && !inRange(node, v as number) ? { loc, message: `${text} (got ${fmt(v as number)})` } : null;
    }
    case 'integer': {
      if (typeof v !== 'number' || !Number.isInteger(v)) return { loc, message: 'must be an integer' };
      const text = rangeText(node);
      return text !== null && !inRange(node, v) ? { loc, message: `${text} (got ${fmt(v)})` } : null;
    }
    case 'boolean':
      return typeof v === 'boolean' ? null : { loc, message: 'must be true or false' };
    case 'string': {
      if (typeof v !== 'string') return { loc, message: 'must be a string' };
      const n = codePoints(v);
      if (node.maxLength !== undefined && n > node.maxLength) {
        return { loc, message: `must have at most ${node.maxLength} characters` };
      }
      if (node.minLength !== undefined && n < node.minLength) {
        return { loc, message: `must have at least ${node.minLength} characters` };
      }
      return null;
    }
    case 'array':
      return node.prefixItems !== undefined ? validateTuple(v, node, loc, known) : validateList(v, node, loc, known);
    default:
      throw new Error(`scene schema: unsupported node at ${formatPath(loc)}`);
  }
}

/** A fixed-length array (a Python tuple): too long first, then each item, then the first missing item. */
function validateTuple(v: unknown, node: SchemaNode, loc: Loc, known?: unknown): Failure | null {
  if (!Array.isArray(v)) return { loc, message: 'must be an array' };
  const items = node.prefixItems as SchemaNode[];
  const max = node.maxItems ?? items.length;
  if (v.length > max) return { loc, message: `must have at most ${max} items` };
  for (let i = 0; i < v.length; i++) {
    const bad = validateNode(v[i], items[i] as SchemaNode, [...loc, i], itemOf(known, i));
    if (bad !== null) return bad;
  }
  if (v.length < items.length) return { loc: [...loc, v.length], message: 'is required', missingItem: true };
  return null;
}

/** A list: too long first, then each item, then too short. */
function validateList(v: unknown, node: SchemaNode, loc: Loc, known?: unknown): Failure | null {
  if (!Array.isArray(v)) return { loc, message: 'must be an array' };
  if (node.maxItems !== undefined && v.length > node.maxItems) {
    return { loc, message: `must have at most ${node.maxItems} items` };
  }
  if (node.items !== undefined) {
    for (let i = 0; i < v.length; i++) {
      const bad = validateNode(v[i], node.items, [...loc, i], itemOf(known, i));
      if (bad !== null) return bad;
    }
  }
  if (node.minItems !== undefined && v.length < node.minItems) {
    return { loc, message: `must have at least ${node.minItems} items` };
  }
  return null;
}

/** `X | None`, or the spot cutoff's "a range or exactly one value". */
function validateAnyOf(v: unknown, alternatives: SchemaNode[], loc: Loc, known?: unknown): Failure | null {
  const nonNull = alternatives.filter((a) => a.type !== 'null');
  if (nonNull.length < alternatives.length) {
    if (v === null) return null;
    if (nonNull.length === 1) return validateNode(v, nonNull[0] as SchemaNode, loc, known);
  }
  const range = nonNull.find((a) => a.type === 'number');
  const exact = nonNull.find((a) => a.const !== undefined);
  if (nonNull.length === 2 && range !== undefined && exact !== undefined) {
    const bad = checkNumber(v, loc);
    if (bad !== null) return bad;
    if (v === exact.const || inRange(range, v as number)) return null;
    return { loc, message: `${rangeText(range)} or exactly ${fmt(exact.const as number)} (got ${fmt(v as number)})` };
  }
  throw new Error(`scene schema: unsupported anyOf at ${formatPath(loc)}`);
}

/** A discriminated union: the tag picks the model, and the tag joins the location. */
function validateUnion(v: unknown, alternatives: SchemaNode[], loc: Loc, known?: unknown): Failure | null {
  const first = alternatives[0]?.$ref;
  const union = first === undefined ? undefined : UNIONS[refName(first)];
  if (union === undefined) throw new Error(`scene schema: unsupported oneOf at ${formatPath(loc)}`);
  const tag = union.kind(v);
  const model = tag === null ? undefined : union.models[tag];
  if (tag === null || model === undefined) return { loc, message: union.message };
  return validateModel(v, model, [...loc, tag], union.kind(known) === tag ? known : undefined);
}

function validateModel(v: unknown, name: string, loc: Loc, known?: unknown): Failure | null {
  if (!isObject(v)) return { loc, message: 'must be an object' };
  const schema = modelSchema(name);
  const props = schema.properties ?? {};
  const required = schema.required ?? [];
  for (const field of fieldsOf(name)) {
    if (present(v, field)) {
      const bad = validateNode(v[field], props[field] as SchemaNode, [...loc, field], itemOf(known, field));
      if (bad !== null) return bad;
      const check = FIELD_CHECKS[name]?.[field]?.(v[field]);
      if (check !== undefined && check !== null) return { loc: [...loc, field], message: check };
    } else if (required.includes(field)) {
      return { loc: [...loc, field], message: 'is required' };
    }
  }
  for (const key of Object.keys(v)) {
    if (v[key] === undefined || Object.prototype.hasOwnProperty.call(props, key)) continue;
    const at = [...loc, key];
    const allowed = allowedFields(at);
    return { loc: at, message: `unknown field${allowed !== null ? ` (allowed: ${allowed.join(', ')})` : ''}` };
  }
  const check = MODEL_CHECKS[name];
  if (check !== undefined) {
    const bad = check(fillModel(name, v));
    if (bad !== null) return { loc: [...loc, ...bad[0]], message: bad[1] };
  }
  return null;
}

/** `known[key]`, where `known` is a container (undefined otherwise). */
function itemOf(known: unknown, key: string | number): unknown {
  return typeof known === 'object' && known !== null ? (known as Record<string | number, unknown>)[key] : undefined;
}

function toSceneError(f: Failure): SceneError {
  if (f.missingItem === true) {
    return new SceneError(formatPath(f.loc.slice(0, -1)), `is too short: item ${String(f.loc.at(-1))} is missing`);
  }
  return new SceneError(formatPath(f.loc), f.message);
}

/**
 * Check already-decoded JSON data as validate.py `parse_scene` does, without filling anything in.
 * Throws `SceneError` naming the first bad value. `validated`: a scene already valid of which `data`
 * is a changed copy; the containers they share (the very same objects) are not checked again.
 */
export function validateScene(data: unknown, validated?: unknown): void {
  if (!isObject(data)) throw new SceneError('', 'a scene must be a JSON object');
  if (data.format !== FORMAT) {
    const got = data.format;
    if (got === undefined || got === null) throw new SceneError('format', `is required and must be "${FORMAT}"`);
    throw new SceneError('format', `must be "${FORMAT}" (got ${pyJsonDumps(got)})`);
  }
  const bad = validateModel(data, ROOT_MODEL, [], validated);
  if (bad !== null) throw toSceneError(bad);
}

/** Validate already-decoded JSON data and return a copy with every default filled in. */
export function parseScene(data: unknown): FilledScene {
  validateScene(data);
  return fillModel(ROOT_MODEL, data as JsonObject) as unknown as FilledScene;
}

/** Decode a scene's JSON text, not validating it. Malformed JSON is a `SceneError` at the document's path `""`. */
export function decodeSceneText(text: string): unknown {
  try {
    return JSON.parse(text) as unknown;
  } catch (err) {
    throw new SceneError('', `not valid JSON: ${err instanceof Error ? err.message : String(err)}`);
  }
}

/** Validate a scene given as JSON text. Malformed JSON is a `SceneError` at the document's path `""`. */
export function parseSceneText(text: string): FilledScene {
  return parseScene(decodeSceneText(text));
}
