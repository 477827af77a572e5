/**
 * Colors: a picker for red, green and blue in [0, 1] and four typed boxes (r, g, b, a) that take
 * any number, as the format does (OpenGL clamps only at the end; a negative light is a lesson too).
 * A picker dragged open and closed again is one undo step.
 */
import type { FilledScene } from '../../scene';
import { getAt, h, idOf, pathKey, type Path } from '../dom';
import { glName } from '../fields';
import { gestures, pointable, row, type Form } from './form';

const CHANNELS = ['r', 'g', 'b', 'a'] as const;
const CHANNEL_NAMES = { r: 'red', g: 'green', b: 'blue', a: 'alpha' } as const;

function toHex(c: number): string {
  return Math.round(Math.min(Math.max(c, 0), 1) * 255).toString(16).padStart(2, '0');
}

/** `#rrggbb` of the first three channels, clamped to [0, 1]. */
export function hexOf(rgba: readonly number[]): string {
  return `#${rgba.slice(0, 3).map(toHex).join('')}`;
}

/** The channels of `#rrggbb`, in [0, 1], with 4 decimals (what a person would type). */
function channelsOf(hex: string): [number, number, number] {
  const c = (n: number): number => Number((parseInt(hex.slice(1 + 2 * n, 3 + 2 * n), 16) / 255).toFixed(4));
  return [c(0), c(1), c(2)];
}

function colorPicker(form: Form, path: Path, label: string, role: string): HTMLInputElement {
  const editor = form.editor;
  const picker = h('input', { type: 'color', 'data-path': pathKey(path), 'data-role': role, 'aria-label': label,
    id: idOf(path, role) });
  const token = gestures(editor, path, picker);
  picker.addEventListener('input', () => {
    const now = getAt(editor.scene(), path) as number[];
    const [r, g, b] = channelsOf(picker.value);
    editor.set(path, [r, g, b, now[3] ?? 1], token());
  });
  form.bind((scene: FilledScene) => {
    const v = getAt(scene, path);
    if (Array.isArray(v)) picker.value = hexOf(v as number[]);
  });
  return picker;
}

/** A small picker alone (a light card's swatches). */
export function swatch(form: Form, path: Path, label: string): HTMLElement {
  const picker = colorPicker(form, path, label, 'swatch');
  pointable(form.editor, picker, path);
  return h('span', { class: 'swatch', title: label }, picker);
}

/** An RGBA color: the OpenGL name, a picker, four boxes, a reset, its own error. */
export function rgbaControl(form: Form, path: Path): HTMLElement {
  const editor = form.editor;
  const name = glName(path);
  const picker = colorPicker(form, path, `${name}: color picker`, 'picker');
  const boxes = CHANNELS.map((c, n) => {
    const box = h('input', {
      type: 'number', step: 'any', inputmode: 'decimal', 'data-path': pathKey([...path, n]), 'aria-label': `${name} ${CHANNEL_NAMES[c]}`,
      placeholder: c, id: idOf([...path, n], 'box'), 'aria-describedby': idOf(path, 'msg'),
    });
    return box;
  });
  const r = row(form, path, 'rgba', picker.id, picker, h('span', { class: 'channels' }, ...boxes));
  const token = gestures(editor, path, ...boxes);
  boxes.forEach((box, n) => {
    box.addEventListener('input', () => {
      const text = box.value.trim();
      r.report(editor.set([...path, n], text === '' ? NaN : Number(text), token()));
    });
  });
  form.bind((scene: FilledScene) => {
    const v = getAt(scene, path);
    if (!Array.isArray(v)) return;
    boxes.forEach((box, n) => {
      const value = v[n] as number;
      if (document.activeElement === box && Number(box.value) === value && box.value.trim() !== '') return;
      if (box.value !== String(value)) {
        box.value = String(value);
        r.report(null);
      }
    });
  });
  return r.row;
}
