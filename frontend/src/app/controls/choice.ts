/**
 * Switches, choices and text: a check box (glEnable / glDisable, or an optional part of the
 * scene switched on and off), a menu or a row of radio buttons whose values are shown by their
 * OpenGL names (GL_SMOOTH, GL_CW), and a text field.
 */
import type { FilledScene } from '../../scene';
import { getAt, glCode, h, idOf, pathKey, type Path } from '../dom';
import { fieldInfo, glName } from '../fields';
import { gestures, messageLine, pointable, row, type Form } from './form';

/** The OpenGL name of each value of the field at `path` (its own value where it has none). */
function optionNames(path: Path, values: readonly string[]): string[] {
  const names = fieldInfo(path)?.options;
  return values.map((v) => names?.[v] ?? v);
}

export interface BoolOptions {
  /** the plain label (default: the field's) */
  text?: string;
  /** the OpenGL name shown (default: the field's) */
  gl?: string;
  /** the value a state of the box sets (default: the state itself) */
  value?: (checked: boolean) => unknown;
  /** whether a value shows as ticked (default: it is `true`) */
  ticked?: (value: unknown) => boolean;
  /** data-role of the box, where the path has another control too */
  role?: string;
}

/**
 * A check box: on is glEnable (or true), or, with `value` and `ticked`, an optional part of the
 * scene (glColorMaterial, a back material of its own) switched on and off.
 */
export function boolControl(form: Form, path: Path, o: BoolOptions = {}): HTMLElement {
  const editor = form.editor;
  const info = fieldInfo(path);
  const ticked = o.ticked ?? ((v: unknown) => v === true);
  const key = o.role !== undefined ? [...path, o.role] : path;
  const box = h('input', { type: 'checkbox', 'data-path': pathKey(path), 'data-role': o.role, id: idOf(key, 'check'),
    'aria-describedby': idOf(key, 'msg') });
  const label = h('label', { class: 'name', for: box.id }, glCode(o.gl ?? glName(path)),
    h('span', { class: 'what' }, o.text ?? info?.label ?? ''));
  const el = h('div', { class: 'ctl bool', 'data-field': pathKey(key) }, box, label);
  const message = messageLine(key, el);
  el.append(message.el);
  pointable(editor, el, path);
  const show = (scene: FilledScene): void => { box.checked = ticked(getAt(scene, path)); };
  box.addEventListener('change', () => {
    const err = editor.set(path, o.value !== undefined ? o.value(box.checked) : box.checked, null);
    message.report(err);
    if (err !== null) show(editor.scene());
  });
  form.bind(show);
  return el;
}

export interface ChoiceOptions {
  /** what each value is called (default: its OpenGL name from fields.ts) */
  labels?: readonly string[];
  /** replaces the plain change when a pick changes more than the one value (a kind of mesh, a projection) */
  onPick?: (value: string) => void;
  /** more attributes of the `<select>` */
  attrs?: Record<string, string>;
}

/** A menu of `values`, shown by their OpenGL names. */
export function selectControl(form: Form, path: Path, values: readonly string[], o: ChoiceOptions = {}): HTMLElement {
  const editor = form.editor;
  const names = o.labels ?? optionNames(path, values);
  const select = h('select', { 'data-path': pathKey(path), id: idOf(path, 'select'), ...o.attrs },
    ...values.map((v, n) => h('option', { value: v }, names[n] ?? v)));
  const r = row(form, path, 'select', select.id, select);
  const show = (scene: FilledScene): void => {
    const v = getAt(scene, path);
    if (typeof v === 'string') select.value = v;
  };
  select.addEventListener('change', () => {
    if (o.onPick !== undefined) {
      o.onPick(select.value);
      show(editor.scene());  // a pick that was refused shows the scene's value again
    } else {
      r.report(editor.set(path, select.value, null));
      show(editor.scene());
    }
  });
  form.bind(show);
  return r.row;
}

export interface RadioOptions {
  labels?: readonly string[];
  /** a tooltip per value */
  titles?: readonly string[];
  /** the value shown as checked (default: the value at `path`) */
  current?: (scene: FilledScene) => string | undefined;
  onPick?: (value: string) => void;
  /** the segments alone, without the row (a light card's kind switch) */
  bare?: boolean;
  /** the group's accessible name (default: the OpenGL name) */
  label?: string;
  /** the field whose call pointing at it shows (default: `path`) */
  pointAt?: Path;
}

/** A row of radio buttons (a segmented switch) for a few values, shown by their OpenGL names. */
export function radioControl(form: Form, path: Path, values: readonly string[], o: RadioOptions = {}): HTMLElement {
  const editor = form.editor;
  const names = o.labels ?? optionNames(path, values);
  const group = idOf(path, 'radio');
  const inputs = values.map((v) => h('input', { type: 'radio', name: group, value: v, 'data-path': pathKey(path),
    id: `${group}-${v}` }));
  const segments = h('span', { class: 'segments', role: 'radiogroup', 'aria-label': o.label ?? glName(path) },
    ...inputs.map((input, n) => h('label', { for: input.id, title: o.titles?.[n] }, input, h('span', {}, names[n] ?? ''))));
  const current = o.current ?? ((scene: FilledScene) => getAt(scene, path) as string | undefined);
  const show = (scene: FilledScene): void => {
    const v = current(scene);
    for (const input of inputs) input.checked = input.value === v;
  };
  const r = o.bare === true ? null : row(form, path, 'radio', null, segments);
  inputs.forEach((input) => {
    input.addEventListener('change', () => {
      if (!input.checked) return;
      if (o.onPick !== undefined) o.onPick(input.value);
      else r?.report(editor.set(path, input.value, null));
      show(editor.scene());
    });
  });
  form.bind(show);
  if (r === null) pointable(editor, segments, o.pointAt ?? path);
  return r?.row ?? segments;
}

/** A text field (a title, a name) or, with `multiline`, a text area (the lesson text). */
export function textControl(form: Form, path: Path, multiline = false): HTMLElement {
  const editor = form.editor;
  const input = multiline
    ? h('textarea', { 'data-path': pathKey(path), id: idOf(path, 'text'), rows: 4 })
    : h('input', { type: 'text', 'data-path': pathKey(path), id: idOf(path, 'text') });
  const r = row(form, path, 'text', input.id, input);
  const token = gestures(editor, path, input);
  input.addEventListener('input', () => { r.report(editor.set(path, input.value, token())); });
  form.bind((scene: FilledScene, external: boolean) => {
    const v = getAt(scene, path);
    if (typeof v === 'string' && (external || document.activeElement !== input) && input.value !== v) input.value = v;
  });
  return r.row;
}
