/**
 * Colors: a picker for the hue and four typed boxes (r, g, b, a) that take any number, as the
 * format does (OpenGL clamps only at the end; a light brighter than 1, or a negative one, is a
 * lesson too). A picker can only show [0, 1]: for a color brighter than that it shows the hue
 * (the color divided by its largest channel) and a picked hue keeps that brightness, so nothing is
 * clamped behind the student's back. A picker dragged open and closed again is one undo step.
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

/** How much brighter than 1 a color is: its largest red, green or blue, or 1 when none is above 1. */
export function brightness(rgba: readonly number[]): number {
  return Math.max(1, ...rgba.slice(0, 3));
}

/** `#rrggbb` of the hue the picker shows: the first three channels over the brightness, clamped to [0, 1]. */
export function hexOf(rgba: readonly number[]): string {
  const k = brightness(rgba);
  return `#${rgba.slice(0, 3).map((c) => toHex(c / k)).join('')}`;
}

/**
 * The color a pick of `hex` makes of `now`: the picked hue at `now`'s brightness, alpha kept,
 * with 4 decimals (what a person would type).
 */
export function picked(hex: string, now: readonly number[]): [number, number, number, number] {
  const k = brightness(now);
  const c = (n: number): number => Number(((parseInt(hex.slice(1 + 2 * n, 3 + 2 * n), 16) / 255) * k).toFixed(4));
  return [c(0), c(1), c(2), now[3] ?? 1];
}

function colorPicker(form: Form, path: Path, label: string, role: string): HTMLInputElement {
  const editor = form.editor;
  const picker = h('input', { type: 'color', 'data-path': pathKey(path), 'data-role': role, 'aria-label': label,
    id: idOf(path, role) });
  const token = gestures(editor, path, picker);
  const show = (scene: FilledScene): void => {
    const v = getAt(scene, path);
    if (!Array.isArray(v)) return;
    picker.value = hexOf(v as number[]);
    const k = brightness(v as number[]);
    picker.title = k > 1 ? `${label}: ${k}× brighter than the picker can show; it shows the hue` : label;
  };
  picker.addEventListener('input', () => {
    const now = getAt(editor.scene(), path) as number[];
    if (editor.set(path, picked(picker.value, now), token()) !== null) show(editor.scene());
  });
  form.bind(show);
  return picker;
}

/** A small picker alone (a light card's swatches). */
export function swatch(form: Form, path: Path, label: string): HTMLElement {
  const picker = colorPicker(form, path, label, 'swatch');
  pointable(form.editor, picker, path);
  return h('span', { class: 'swatch' }, picker);
}

/** An RGBA color: the OpenGL name, a picker, four boxes, a reset, its own error. */
export function rgbaControl(form: Form, path: Path): HTMLElement {
  const editor = form.editor;
  const name = glName(path);
  const picker = colorPicker(form, path, `${name}: color picker`, 'picker');
  const boxes = CHANNELS.map((c, n) => h('input', {
    type: 'number', step: 'any', inputmode: 'decimal', 'data-path': pathKey([...path, n]), 'aria-label': `${name} ${CHANNEL_NAMES[c]}`,
    placeholder: c, id: idOf([...path, n], 'box'), 'aria-describedby': idOf(path, 'msg'),
  }));
  const r = row(form, path, 'rgba', picker.id, picker, h('span', { class: 'channels' }, ...boxes));
  const token = gestures(editor, path, ...boxes);
  boxes.forEach((box, n) => {
    box.addEventListener('input', () => {
      const text = box.value.trim();
      r.report(editor.set([...path, n], text === '' ? NaN : Number(text), token()));
    });
  });
  form.bind((scene: FilledScene, external: boolean) => {
    const v = getAt(scene, path);
    if (!Array.isArray(v)) return;
    boxes.forEach((box, n) => {
      const value = v[n] as number;
      if (!external && document.activeElement === box && box.value.trim() !== '' && Number(box.value) === value) return;
      if (box.value !== String(value)) {
        box.value = String(value);
        r.report(null);
      }
    });
  });
  return r.row;
}
