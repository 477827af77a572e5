/**
 * The building blocks of the control panels: a slider with its number box, a color picker with its
 * four channel boxes, check boxes, menus. Each control is bound to a path in the scene; moving it
 * reports (path, value) to the panel's context, which applies the change (uniforms only, for values).
 */
import type { SceneError } from '../scene';

export type Path = readonly (string | number)[];

export interface Context {
  /** the value at `path` of the current scene */
  get(path: Path): unknown;
  /** a value changed: apply it (validated); returns the error when the new scene is not valid */
  change(path: Path, value: unknown): SceneError | null;
  /** a change of structure (add, remove, switch kind): apply and rebuild the panels */
  restructure(path: Path, value: unknown): void;
}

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

type Attrs = Record<string, string | number | boolean | undefined>;

/** A DOM element with attributes and children. */
export function h<K extends keyof HTMLElementTagNameMap>(tag: K, attrs: Attrs = {},
  ...children: (Node | string | null)[]): HTMLElementTagNameMap[K] {
  const el = document.createElement(tag);
  for (const [k, v] of Object.entries(attrs)) {
    if (v === undefined || v === false) continue;
    if (k === 'class') el.className = String(v);
    else el.setAttribute(k, v === true ? '' : String(v));
  }
  for (const c of children) if (c !== null) el.append(c);
  return el;
}

const pathAttr = (path: Path): string => path.join('.');

/** Show (or clear) a control's own error, under it. */
function reportOn(row: HTMLElement, err: SceneError | null): void {
  row.classList.toggle('invalid', err !== null);
  row.title = err === null ? '' : err.message;
}

export interface NumberOptions {
  min: number;
  max: number;
  step?: number;
  /** an integer field */
  integer?: boolean;
  /** with a slider (else a number box only) */
  slider?: boolean;
  hint?: string;
}

/** A number: a slider over [min, max] and a number box that takes any value (the validator decides). */
export function numberControl(ctx: Context, label: string, path: Path, o: NumberOptions): HTMLElement {
  const value = ctx.get(path) as number;
  const step = o.step ?? (o.integer === true ? 1 : 0.01);
  const box = h('input', { type: 'number', step, value, 'data-path': pathAttr(path), 'aria-label': label });
  const slider = o.slider === false ? null : h('input', {
    type: 'range', min: o.min, max: o.max, step, value, 'data-path': pathAttr(path), 'data-role': 'slider',
    'aria-label': `${label} slider`,
  });
  const row = h('div', { class: 'control number' }, h('label', {}, label), ...(slider ? [slider] : []), box,
    o.hint !== undefined ? h('span', { class: 'hint' }, o.hint) : null);
  const commit = (raw: string, from: HTMLInputElement): void => {
    const v = raw.trim() === '' ? NaN : Number(raw);
    if (from === slider) box.value = raw;
    else if (slider !== null && Number.isFinite(v)) slider.value = raw;
    reportOn(row, ctx.change(path, v));
  };
  slider?.addEventListener('input', () => { commit(slider.value, slider); });
  box.addEventListener('input', () => { commit(box.value, box); });
  return row;
}

/** A row of number boxes (a vector: position, direction, eye...), each with a slider when asked. */
export function vectorControl(ctx: Context, label: string, path: Path, names: readonly string[],
  o: NumberOptions): HTMLElement {
  const group = h('fieldset', { class: 'vector' }, h('legend', {}, label));
  names.forEach((name, i) => { group.append(numberControl(ctx, name, [...path, i], o)); });
  return group;
}

function toHex(c: number): string {
  return Math.round(Math.min(Math.max(c, 0), 1) * 255).toString(16).padStart(2, '0');
}

/** An RGBA color: a color picker for red, green and blue in [0, 1], and four boxes that take any number. */
export function rgbaControl(ctx: Context, label: string, path: Path): HTMLElement {
  const rgba = ctx.get(path) as number[];
  const picker = h('input', {
    type: 'color', value: `#${rgba.slice(0, 3).map(toHex).join('')}`, 'data-path': pathAttr(path),
    'aria-label': `${label} color`,
  });
  const boxes = ['r', 'g', 'b', 'a'].map((c, i) => h('input', {
    type: 'number', step: 0.01, value: rgba[i] ?? 0, 'data-path': pathAttr([...path, i]), 'aria-label': `${label} ${c}`,
    title: c,
  }));
  const row = h('div', { class: 'control rgba' }, h('label', {}, label), picker, ...boxes);
  const current = (): number[] => boxes.map((b) => (b.value.trim() === '' ? NaN : Number(b.value)));
  picker.addEventListener('input', () => {
    const hex = picker.value;
    const next = current();
    for (let i = 0; i < 3; i++) {
      next[i] = parseInt(hex.slice(1 + 2 * i, 3 + 2 * i), 16) / 255;
      (boxes[i] as HTMLInputElement).value = String(Number((next[i] as number).toFixed(4)));
    }
    reportOn(row, ctx.change(path, next));
  });
  boxes.forEach((b) => { b.addEventListener('input', () => {
    const next = current();
    if (next.slice(0, 3).every(Number.isFinite)) picker.value = `#${next.slice(0, 3).map(toHex).join('')}`;
    reportOn(row, ctx.change(path, next));
  }); });
  return row;
}

export function boolControl(ctx: Context, label: string, path: Path, restructure = false): HTMLElement {
  const box = h('input', { type: 'checkbox', checked: ctx.get(path) === true, 'data-path': pathAttr(path) });
  const row = h('label', { class: 'control bool' }, box, ` ${label}`);
  box.addEventListener('change', () => {
    if (restructure) ctx.restructure(path, box.checked);
    else reportOn(row, ctx.change(path, box.checked));
  });
  return row;
}

export function selectControl(ctx: Context, label: string, path: Path, options: readonly string[],
  onPick?: (value: string) => void): HTMLElement {
  const current = ctx.get(path);
  const select = h('select', { 'data-path': pathAttr(path), 'aria-label': label },
    ...options.map((o) => h('option', { value: o, selected: o === current }, o)));
  const row = h('div', { class: 'control select' }, h('label', {}, label), select);
  select.addEventListener('change', () => {
    if (onPick !== undefined) onPick(select.value);
    else reportOn(row, ctx.change(path, select.value));
  });
  return row;
}

export function textControl(ctx: Context, label: string, path: Path, restructure = false): HTMLElement {
  const input = h('input', { type: 'text', value: (ctx.get(path) as string | undefined) ?? '', 'data-path': pathAttr(path),
    'aria-label': label });
  const row = h('div', { class: 'control text' }, h('label', {}, label), input);
  input.addEventListener(restructure ? 'change' : 'input', () => {
    if (restructure) ctx.restructure(path, input.value);
    else reportOn(row, ctx.change(path, input.value));
  });
  return row;
}

export function button(label: string, onClick: () => void, attrs: Attrs = {}): HTMLButtonElement {
  const b = h('button', { type: 'button', ...attrs }, label);
  b.addEventListener('click', onClick);
  return b;
}

/** A collapsible group. */
export function panel(title: string, open: boolean, ...children: (Node | null)[]): HTMLDetailsElement {
  return h('details', { class: 'panel', open }, h('summary', {}, title), ...children);
}
