/**
 * What every control shares: the editor it reports to, the sync that keeps it showing the scene
 * after an undo, an orbit or a load, the gesture tokens that make a whole drag one undo step, and
 * the row it sits in: the OpenGL name, a plain label, its own path-named error, and a reset to the
 * format's default.
 */
import { defaultAt, type FilledScene, type SceneError } from '../../scene';
import { button, getAt, glCode, h, idOf, pathKey, type Path } from '../dom';
import { fieldInfo, glName, type FieldInfo } from '../fields';

/** The page's state besides the scene: what is selected, which tab is open. Not undone. */
export interface ViewState {
  light: number;
  object: number;
  side: 'front' | 'back';
}

export interface Editor {
  scene(): FilledScene;
  /**
   * Change the value at `path`: validated, drawn, and recorded as part of `gesture` (null: a
   * step of its own); `select`, what to select with it (the panels are built once, for both).
   * Returns the error, and changes nothing, when the result is not valid. Setting the value a
   * path already has changes nothing and makes no step.
   */
  set(path: Path, value: unknown, gesture: string | null, select?: Partial<ViewState>): SceneError | null;
  /** the gesture is over: the next change starts a new undo step */
  end(gesture: string): void;
  /** the student hovers over (or leaves: null) or focuses (or leaves) the control of `path`: show its call */
  point(path: Path | null, by: 'hover' | 'focus'): void;
  readonly view: ViewState;
  /** change what is selected: the panels are rebuilt */
  select(patch: Partial<ViewState>): void;
}

/**
 * How a control shows a scene. `external`: the change came from elsewhere (an undo, an orbit, a
 * scene opened), so even the box being typed in shows the scene's value; otherwise the control
 * that made the change keeps what the student is typing ("0." stays "0.").
 */
export type Show = (scene: FilledScene, external: boolean) => void;

/** The controls of one build of the panels: each registers how it shows a scene. */
export class Form {
  private readonly shows: Show[] = [];

  constructor(readonly editor: Editor) {}

  /** `show` is called with every new scene (and once now). */
  bind(show: Show): void {
    this.shows.push(show);
    show(this.editor.scene(), true);
  }

  sync(scene: FilledScene, external: boolean): void {
    for (const show of this.shows) show(scene, external);
  }

  get(path: Path): unknown {
    return getAt(this.editor.scene(), path);
  }
}

let gestureCount = 0;

/**
 * The gesture token of changes made through `elements` (a slider, a box): the same until a
 * `change` or `blur` of one of them ends it (a slider's release, Enter or leaving a box, a
 * picker closed).
 */
export function gestures(editor: Editor, path: Path, ...elements: HTMLElement[]): () => string {
  let token = '';
  const next = (): void => { token = `${pathKey(path)}#${++gestureCount}`; };
  next();
  const end = (): void => { editor.end(token); next(); };
  for (const el of elements) {
    el.addEventListener('change', end);
    el.addEventListener('blur', end);
  }
  return () => token;
}

/** Equal as JSON values (numbers, strings, booleans, null, arrays, objects), without writing them out. */
export function sameValue(a: unknown, b: unknown): boolean {
  if (a === b) return true;
  if (typeof a !== 'object' || typeof b !== 'object' || a === null || b === null) return false;
  if (Array.isArray(a) !== Array.isArray(b)) return false;
  const ka = Object.keys(a);
  const kb = Object.keys(b);
  if (ka.length !== kb.length) return false;
  return ka.every((k) => sameValue((a as Record<string, unknown>)[k], (b as Record<string, unknown>)[k]));
}

/** How a value is written in a hint: `180`, `[1, 1, 1, 1]`, `GL_SMOOTH`. */
export function describe(value: unknown, info: FieldInfo | null): string {
  if (typeof value === 'string' && info?.options?.[value] !== undefined) return info.options[value];
  if (Array.isArray(value)) return `[${value.map((v) => describe(v, null)).join(', ')}]`;
  if (value === null) return 'none';
  return typeof value === 'string' ? value : JSON.stringify(value);
}

/** The line under a control for its own error, and how to show (or clear) one there. */
export function messageLine(path: Path, marked: HTMLElement): { el: HTMLElement; report: (err: SceneError | null) => void } {
  const el = h('p', { class: 'msg', id: idOf(path, 'msg'), role: 'alert', hidden: true });
  return {
    el,
    report(err) {
      marked.classList.toggle('invalid', err !== null);
      el.hidden = err === null;
      el.textContent = err === null ? '' : err.message;
    },
  };
}

export interface Row {
  row: HTMLElement;
  /** show (or clear) the control's own error under it */
  report: (err: SceneError | null) => void;
}

/**
 * The row of a control at `path`: the OpenGL name and a plain label (a `<label>` for `forId`),
 * the control's elements, a reset to the format's default (disabled while the value is the
 * default), and a line for its error. Hovering or focusing anything in it shows its call.
 */
export function row(form: Form, path: Path, kind: string, forId: string | null, ...controls: (HTMLElement | null)[]): Row {
  const info = fieldInfo(path);
  const name = glName(path);
  const labelChildren = [glCode(name), info !== null ? h('span', { class: 'what' }, info.label) : null];
  const label = forId === null ? h('span', { class: 'name' }, ...labelChildren)
    : h('label', { class: 'name', for: forId }, ...labelChildren);
  const el = h('div', { class: `ctl ${kind}`, 'data-field': pathKey(path) }, label, ...controls);
  const message = messageLine(path, el);
  el.append(...[resetButton(form, path, name, message.report), message.el].filter((e): e is HTMLElement => e !== null));
  pointable(form.editor, el, path);
  return { row: el, report: message.report };
}

/** Hovering over or focusing inside `el` shows the call of `path`, until the pointer or the focus leaves. */
export function pointable(editor: Editor, el: HTMLElement, path: Path): void {
  el.addEventListener('pointerenter', () => { editor.point(path, 'hover'); });
  el.addEventListener('pointerleave', () => { editor.point(null, 'hover'); });
  el.addEventListener('focusin', () => { editor.point(path, 'focus'); });
  el.addEventListener('focusout', () => { editor.point(null, 'focus'); });
}

/**
 * A reset of the value at `path` to the format's default; disabled while it is the default.
 * `report` shows why a default is refused (a far plane's default nearer than the near plane).
 */
export function resetButton(form: Form, path: Path, name: string,
  report: (err: SceneError | null) => void): HTMLButtonElement | null {
  const scene = form.editor.scene();
  const fallback = defaultAt(scene, path);
  if (fallback === undefined) return null;
  const info = fieldInfo(path);
  const shown = describe(fallback, info);
  const b = button('↺', () => {
    report(form.editor.set(path, defaultAt(form.editor.scene(), path), null));
    // at the default now, the button is disabled: the focus goes on to the value it reset
    if (b.disabled) b.closest('.ctl, .vector')?.querySelector<HTMLElement>('input, select, textarea')?.focus();
  }, { class: 'reset', 'data-path': pathKey(path), 'data-role': 'reset', title: `Reset to the default, ${shown}`,
    'aria-label': `Reset ${name} to its default, ${shown}` });
  form.bind((s) => {
    const at = defaultAt(s, path);
    b.disabled = at === undefined || sameValue(getAt(s, path), at);
  });
  return b;
}
