/**
 * Numbers: a slider over the field's practical range with a typed box beside it that takes the
 * format's whole range (the validator is the judge: an out-of-range value shows its path-named
 * message under the row and changes nothing). Arrow keys step, Page Up/Down step ten times, and on
 * the slider Home/End go to its ends. Vectors (GL_POSITION, GL_SPOT_DIRECTION, the eye) are a group
 * of such rows with one reset.
 */
import type { FilledScene, SceneError } from '../../scene';
import { getAt, glCode, h, idOf, pathKey, type Path } from '../dom';
import { fieldInfo, glName, sliderOf, type Slider } from '../fields';
import { gestures, messageLine, pointable, resetButton, row, type Form } from './form';

const FALLBACK: Slider = { min: -10, max: 10, step: 0.01 };

/** The slider's range for value `v`: the practical range, stretched to include `v`. */
function rangeFor(slider: Slider, v: number): Slider {
  return { min: Math.min(slider.min, v), max: Math.max(slider.max, v), step: slider.step };
}

function parse(text: string): number {
  return text.trim() === '' ? NaN : Number(text);
}

/** How many decimals a step has, to write stepped values without binary noise (0.1 + 0.2). */
function decimals(step: number): number {
  const s = String(step);
  return s.includes('.') ? (s.split('.')[1] as string).length : 0;
}

/** Where a control's error goes: set once its row exists (the row is built around the inputs). */
interface Sink {
  report: (err: SceneError | null) => void;
}

/** The slider and the box of one number at `path`; `label` names the box (a component's x, y, z). */
function numberPair(form: Form, path: Path, boxLabel: string, sink: Sink): { slider: HTMLInputElement; box: HTMLInputElement } {
  const info = fieldInfo(path);
  const editor = form.editor;
  const practical = sliderOf(path, editor.scene()) ?? FALLBACK;
  const integer = info?.integer === true;
  const key = pathKey(path);
  const box = h('input', {
    type: 'number', step: integer ? 1 : 'any', inputmode: integer ? 'numeric' : 'decimal', id: idOf(path, 'box'),
    'data-path': key, 'aria-label': boxLabel, 'aria-describedby': idOf(path, 'msg'),
  });
  const slider = h('input', {
    type: 'range', 'data-path': key, 'data-role': 'slider', 'aria-label': `${boxLabel}: slider`,
    min: practical.min, max: practical.max, step: practical.step,
  });
  const token = gestures(editor, path, slider, box);
  const places = decimals(practical.step);

  const showSlider = (v: number): void => {
    const r = rangeFor(practical, v);
    const [min, max, value] = [String(r.min), String(r.max), String(v)];
    if (slider.min !== min) slider.min = min;
    if (slider.max !== max) slider.max = max;
    if (slider.value !== value) slider.value = value;
  };
  const commit = (v: number, from: HTMLInputElement): void => {
    const err = editor.set(path, v, token());
    sink.report(err);
    if (err === null) {
      if (from === slider) box.value = String(v);
      else showSlider(v);
    }
  };
  slider.addEventListener('input', () => { commit(Number(slider.value), slider); });
  box.addEventListener('input', () => { commit(parse(box.value), box); });
  box.addEventListener('keydown', (event) => {
    const by = { ArrowUp: 1, ArrowDown: -1, PageUp: 10, PageDown: -10 }[event.key];
    if (by === undefined) return;
    event.preventDefault();
    const now = parse(box.value);
    const base = Number.isFinite(now) ? now : (getAt(editor.scene(), path) as number);
    const next = Number((base + by * practical.step).toFixed(places));
    box.value = String(next);
    commit(next, box);
  });
  form.bind((scene: FilledScene, external: boolean) => {
    const v = getAt(scene, path);
    if (typeof v !== 'number') return;
    showSlider(v);
    if (!external && document.activeElement === box && parse(box.value) === v) return;  // being typed: "0." stays
    if (box.value !== String(v)) {
      box.value = String(v);
      sink.report(null);
    }
  });
  return { slider, box };
}

/** One number: the OpenGL name, a slider, the typed box, the unit, a reset. */
export function numberControl(form: Form, path: Path): HTMLElement {
  const info = fieldInfo(path);
  const name = glName(path);
  const sink: Sink = { report: () => undefined };
  const { slider, box } = numberPair(form, path, `${name}${info !== null ? ` (${info.label})` : ''}`, sink);
  const r = row(form, path, 'number', box.id, slider, box,
    info?.unit !== undefined ? h('span', { class: 'unit', 'aria-hidden': 'true' }, info.unit) : null);
  sink.report = r.report;
  return r.row;
}

/** A vector: one row per component (x, y, z, w…), one reset for the whole vector. */
export function vectorControl(form: Form, path: Path, names: readonly string[]): HTMLElement {
  const info = fieldInfo(path);
  const name = glName(path);
  const reports: ((err: SceneError | null) => void)[] = [];
  const reset = resetButton(form, path, name, (err) => { reports[0]?.(err); });  // shown under the first component
  const legend = h('legend', {}, glCode(name), info !== null ? h('span', { class: 'what' }, info.label) : null, reset);
  const group = h('fieldset', { class: 'vector', 'data-field': pathKey(path) }, legend);
  pointable(form.editor, group, path);
  names.forEach((component, n) => {
    const at = [...path, n];
    const sink: Sink = { report: () => undefined };
    const { slider, box } = numberPair(form, at, `${name} ${component}`, sink);
    const line = h('div', { class: 'ctl number component', 'data-field': pathKey(at) },
      h('label', { class: 'name', for: box.id }, component), slider, box);
    const message = messageLine(at, line);
    line.append(message.el);
    sink.report = message.report;
    reports.push(message.report);
    group.append(line);
  });
  return group;
}
