/**
 * Small helpers the page is built with: elements with attributes (`h`), buttons, and reading or
 * replacing the value at a path of a scene (only the containers along the path are copied, so a
 * changed scene shares everything else with the one before: cheap to keep for undo).
 */

export type Path = readonly (string | number)[];

/** The value at `path` of `obj`. */
export function getAt(obj: unknown, path: Path): unknown {
  let v = obj;
  for (const p of path) v = (v as Record<string | number, unknown> | null)?.[p];
  return v;
}

/** A copy of `obj` with `value` at `path`: only the containers along the path are copied. */
export function setAt<T>(obj: T, path: Path, value: unknown): T {
  if (path.length === 0) return value as T;
  const [head, ...rest] = path as [string | number, ...(string | number)[]];
  const container = obj as unknown;
  const child = (container as Record<string | number, unknown>)[head];
  const updated = setAt(child, rest, value);
  if (Array.isArray(container)) {
    const copy = [...(container as unknown[])];
    copy[head as number] = updated;
    return copy as T;
  }
  return { ...(container as Record<string, unknown>), [head]: updated } as T;
}

export type Attrs = Record<string, string | number | boolean | undefined>;

/** A DOM element with attributes and children. */
export function h<K extends keyof HTMLElementTagNameMap>(tag: K, attrs: Attrs = {},
  ...children: (Node | string | null | undefined)[]): HTMLElementTagNameMap[K] {
  const el = document.createElement(tag);
  for (const [k, v] of Object.entries(attrs)) {
    if (v === undefined || v === false) continue;
    if (k === 'class') el.className = String(v);
    // through the CSSOM: the service's Content-Security-Policy refuses style attributes written as markup
    else if (k === 'style') el.style.cssText = String(v);
    else el.setAttribute(k, v === true ? '' : String(v));
  }
  for (const c of children) if (c !== null && c !== undefined) el.append(c);
  return el;
}

/** `list` with the item at `from` moved to `to` (a draw order, a transform's call order). */
export function moved<T>(list: readonly T[], from: number, to: number): T[] {
  const out = [...list];
  const [item] = out.splice(from, 1);
  if (item !== undefined) out.splice(to, 0, item);
  return out;
}

export function button(label: string | Node, onClick: () => void, attrs: Attrs = {}): HTMLButtonElement {
  const b = h('button', { type: 'button', ...attrs }, label);
  b.addEventListener('click', onClick);
  return b;
}

/** `data-path` of a path: `lights.0.spot_cutoff`. */
export function pathKey(path: Path): string {
  return path.join('.');
}

/** An id safe for `for=` / `aria-describedby`, made from a path and a role. */
export function idOf(path: Path, role: string): string {
  return `f-${pathKey(path).replace(/[^A-Za-z0-9_-]/g, '-')}-${role}`;
}

/**
 * An OpenGL name as code, free to break after its underscores (GL_QUADRATIC_<wbr>ATTENUATION)
 * so that a long name wraps in a narrow label instead of overflowing it.
 */
export function glCode(name: string): HTMLElement {
  const code = h('code', { class: 'gl' });
  name.split(/(?<=_)/).forEach((part, n) => {
    if (n > 0) code.append(document.createElement('wbr'));
    code.append(part);
  });
  return code;
}
