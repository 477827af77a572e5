/** Every leaf field of the scene format, from the committed schema, as patterns (`lights.*.spot_cutoff`). */
import { fieldsOf, modelSchema, refName, ROOT_MODEL, type SchemaNode } from '../src/scene/schema';

/** The models a node stands for: a `$ref`, every member of a `oneOf`, the object of a nullable `anyOf`. */
function models(node: SchemaNode): string[] {
  if (node.$ref !== undefined) return [refName(node.$ref)];
  if (node.oneOf !== undefined) return node.oneOf.flatMap(models);
  if (node.anyOf !== undefined) return node.anyOf.flatMap((a) => (a.$ref !== undefined ? models(a) : []));
  return [];
}

/**
 * Leaves under model `name` at `prefix`: a field is a leaf unless it holds a model (then its
 * fields are) or a list of models (then the fields of its items, at `*`). A nullable model
 * (`color_material`, `material.back`) is a leaf itself (its switch) and has leaves under it.
 */
export function leafPatterns(name = ROOT_MODEL, prefix = ''): string[] {
  const out: string[] = [];
  const props = modelSchema(name).properties ?? {};
  for (const field of fieldsOf(name)) {
    const node = props[field] as SchemaNode;
    const at = prefix ? `${prefix}.${field}` : field;
    const direct = models(node);
    const items = node.type === 'array' && node.items !== undefined ? models(node.items) : [];
    if (direct.length > 0) {
      if (node.anyOf?.some((a) => a.type === 'null') === true) out.push(at);
      for (const m of direct) out.push(...leafPatterns(m, at));
    } else if (items.length > 0) {
      for (const m of items) out.push(...leafPatterns(m, `${at}.*`));
    } else {
      out.push(at);
    }
  }
  return [...new Set(out)];
}
