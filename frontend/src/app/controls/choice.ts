/**
 * Switches, choices and text: a check box (glEnable / glDisable), a menu or a row of radio
 * buttons whose values are shown by their OpenGL names (GL_SMOOTH, GL_CW), a text field, and a
 * JSON box for an inline mesh's arrays.
 */
import { formatPath, SceneError, type FilledScene } from '../../scene';
import { getAt, glCode, h, idOf, pathKey, type Path } from '../dom';
import { fieldInfo, glName } from '../fields';
import { gestures, pointable, row, type Form } from './form';

/** The OpenGL name of each value of the field at `path` (its own value where it has none). */
function optionNames(path: Path, values: readonly string[]): string[] {
  const names = fieldInfo(path)?.options;
  return values.map((v) => names?.[v] ?? v);
}

/** A check box: on is glEnable (or true). */
export function boolControl(form: Form, path: Path, text?: string): HTMLElement {
  const editor = form.editor;
  const info = fieldInfo(path);
  const name = glName(path);
  const box = h('input', { type: 'checkbox', 'data-path': pathKey(path), id: idOf(path, 'check'),
    'aria-describedby': idOf(path, 'msg') });
  const label = h('label', { class: 'name', for: box.id }, glCode(name),
    h('span', { class: 'what' }, text ?? info?.label ?? ''));
  const msg = h('p', { class: 'msg', id: idOf(path, 'msg'), role: 'alert', hidden: true });
  const el = h('div', { class: 'ctl bool', 'data-field': pathKey(path) }, box, label, msg);
  pointable(editor, el, path);
  box.addEventListener('change', () => {
    const err = editor.set(path, box.checked, null);
    msg.hidden = err === null;
    msg.textContent = err?.message ?? '';
    if (err !== null) box.checked = !box.checked;
  });
  form.bind((scene: FilledScene) => { box.checked = getAt(scene, path) === true; });
  return el;
}

/**
 * A menu of `values` (shown by their OpenGL names). `onPick` replaces the plain change when a
 * pick changes more than the one value (a kind of mesh, a projection).
 */
export function selectControl(form: Form, path: Path, values: readonly string[],
  onPick?: (value: string) => void, attrs: Record<string, string> = {}): HTMLElement {
  const editor = form.editor;
  const names = optionNames(path, values);
  const select = h('select', { 'data-path': pathKey(path), id: idOf(path, 'select'), ...attrs },
    ...values.map((v, n) => h('option', { value: v }, names[n] ?? v)));
  const r = row(form, path, 'select', select.id, select);
  select.addEventListener('change', () => {
    if (onPick !== undefined) onPick(select.value);
    else r.report(editor.set(path, select.value, null));
  });
  form.bind((scene: FilledScene) => {
    const v = getAt(scene, path);
    if (typeof v === 'string') select.value = v;
  });
  return r.row;
}

/** A row of radio buttons (a segmented switch) for a few values, shown by their OpenGL names. */
export function radioControl(form: Form, path: Path, values: readonly string[]): HTMLElement {
  const editor = form.editor;
  const names = optionNames(path, values);
  const group = idOf(path, 'radio');
  const inputs = values.map((v) => h('input', { type: 'radio', name: group, value: v, 'data-path': pathKey(path),
    id: `${group}-${v}` }));
  const segments = h('span', { class: 'segments', role: 'radiogroup', 'aria-label': glName(path) },
    ...inputs.map((input, n) => h('label', { for: input.id }, input, h('span', {}, names[n] ?? ''))));
  const r = row(form, path, 'radio', null, segments);
  inputs.forEach((input) => {
    input.addEventListener('change', () => { if (input.checked) r.report(editor.set(path, input.value, null)); });
  });
  form.bind((scene: FilledScene) => {
    const v = getAt(scene, path);
    for (const input of inputs) input.checked = input.value === v;
  });
  return r.row;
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
  form.bind((scene: FilledScene) => {
    const v = getAt(scene, path);
    if (typeof v === 'string' && document.activeElement !== input) input.value = v;
  });
  return r.row;
}

/** An array of an inline mesh as JSON text, applied when the box is left; empty means none (null). */
export function jsonControl(form: Form, path: Path, nullable: boolean): HTMLElement {
  const editor = form.editor;
  const input = h('textarea', { 'data-path': pathKey(path), id: idOf(path, 'json'), rows: 3, spellcheck: 'false',
    class: 'json-array' });
  const r = row(form, path, 'json', input.id, input);
  input.addEventListener('change', () => {
    const text = input.value.trim();
    let value: unknown = null;
    if (text !== '' || !nullable) {
      try {
        value = JSON.parse(text) as unknown;
      } catch (err) {
        r.report(new SceneError(formatPath(path), `not valid JSON (${err instanceof Error ? err.message : String(err)})`));
        return;
      }
    }
    r.report(editor.set(path, value, null));
  });
  let shown: unknown = Symbol('none');
  form.bind((scene: FilledScene) => {
    const v = getAt(scene, path);
    if (v === shown || document.activeElement === input) return;  // the same array: no need to write it out again
    shown = v;
    input.value = v === null || v === undefined ? '' : JSON.stringify(v);
  });
  return r.row;
}
