/**
 * The scene as live OpenGL code: the complete C program that draws it (written by the service,
 * `POST /api/code`, the same text `lightlab code` writes), refreshed after every change with the
 * lines that change highlighted. Every number that stands for a scene field can be edited in the
 * listing: click (or focus and press Enter) to type it, drag it sideways to scrub it, or step it
 * with the arrow keys; the scene follows, one undo step per gesture. A mesh's arrays are folded.
 * The whole program can also be edited as text and read back (`POST /api/code/read`), in the
 * lab's subset of C; what the reader cannot take is named by its line.
 */
import { SceneError, type FilledScene } from '../scene';
import { CONE_MAX, NO_CONE } from '../scene/schema';
import type { Editor } from './controls/form';
import { button, getAt, h, type Path } from './dom';
import { glName, sliderOf } from './fields';
import { request } from './service';

export interface CodeNumber {
  line: number;
  start: number;
  end: number;
  path: string;
}

export interface CodeFold {
  first: number;
  last: number;
  label: string;
}

export interface Program {
  code: string;
  numbers: CodeNumber[];
  folds: CodeFold[];
}

/**
 * The lines of `after` (0-based) that are not in `before`: the common head and tail are kept,
 * and in between, lines at the same place that are equal; anything else is new.
 */
export function changedLines(before: readonly string[], after: readonly string[]): Set<number> {
  let head = 0;
  while (head < before.length && head < after.length && before[head] === after[head]) head++;
  let tail = 0;
  while (tail < before.length - head && tail < after.length - head
    && before[before.length - 1 - tail] === after[after.length - 1 - tail]) tail++;
  const out = new Set<number>();
  const sameLength = before.length === after.length;
  for (let i = head; i < after.length - tail; i++) {
    if (!sameLength || before[i] !== after[i]) out.add(i);
  }
  return out;
}

/** A scene path of the service's dotted form, as a path (`lights.0.spot_cutoff` -> ['lights', 0, 'spot_cutoff']). */
export function pathOf(dotted: string): Path {
  return dotted.split('.').map((p) => (/^\d+$/.test(p) ? Number(p) : p));
}

/**
 * `value` moved by `delta` (one step is `step`). GL_SPOT_CUTOFF takes 0 to 90 or 180 and nothing
 * between, so a move across that gap lands on its far side instead of on a value the format refuses.
 */
export function stepped(path: Path, value: number, delta: number, step: number): number {
  if (path[path.length - 1] !== 'spot_cutoff') return value + delta;
  if (value === NO_CONE) return delta < 0 ? CONE_MAX + delta + step : NO_CONE;
  const next = value + delta;
  if (next <= CONE_MAX) return next;
  return value === CONE_MAX ? NO_CONE : CONE_MAX;
}

export async function fetchProgram(scene: FilledScene, base = 'api/'): Promise<Program> {
  const response = await request(`${base}code`, { method: 'POST', headers: { 'Content-Type': 'application/json' },
    body: JSON.stringify(scene) });
  return await response.json() as Program;
}

export async function readProgram(text: string, base = 'api/'): Promise<unknown> {
  const response = await request(`${base}code/read`, { method: 'POST', headers: { 'Content-Type': 'text/plain' },
    body: text });
  return ((await response.json()) as { scene: unknown }).scene;
}

let gestures = 0;

export interface CodeView {
  /** the scene changed: the listing follows (shortly, and only while it is shown) */
  sceneChanged(): void;
  /** whether the listing is on screen */
  setShown(shown: boolean): void;
  /** resolves once the listing shows the current scene */
  settled(): Promise<void>;
}

/**
 * The code view in `root`. `open` opens a whole scene (the program read back); `fail` shows an
 * error the way the page does.
 */
export function codeView(root: HTMLElement, editor: Editor, open: (scene: unknown) => Promise<unknown>,
  base = 'api/'): CodeView {
  const listing = h('ol', { class: 'listing', 'aria-label': 'the OpenGL program of this scene' });
  const status = h('p', { class: 'hint code-status', role: 'status' });
  const text = h('textarea', { class: 'code-text', spellcheck: 'false', 'aria-label': 'the program, to edit as text',
    'data-native-undo': true, hidden: true, rows: 30 });
  const error = h('p', { class: 'msg code-error', role: 'alert', hidden: true });
  const editButton = button('Edit as text', () => { toggleText(); }, { 'data-role': 'code-edit' });
  const readButton = button('Read it into the scene', () => { void readBack(); },
    { 'data-role': 'code-read', hidden: true, class: 'primary' });
  root.replaceChildren(
    h('div', { class: 'code-bar' },
      button('Copy', () => { void copy(); }, { 'data-role': 'code-copy' }),
      button('Download scene.c', () => { download(); }, { 'data-role': 'code-download' }),
      editButton, readButton, status),
    h('p', { class: 'hint' }, 'Build it: ', h('code', {}, 'cc scene.c -o scene -lglut -lGLU -lGL -lm'), ' (a window), or ',
      h('code', {}, 'cc -DLIGHTLAB_OFFSCREEN scene.c -o scene -lOSMesa -lGLU -lm && ./scene out.ppm'),
      '. Click a number to type it, drag it sideways, or use the arrow keys.'),
    error, text, listing);

  let program: Program | null = null;
  let lines: string[] = [];
  let shown = false;
  let stale = true;
  let timer = 0;
  let inFlight: Promise<void> = Promise.resolve();
  let waiting: (() => void)[] = [];
  const expanded = new Set<number>();
  /** a number being dragged or typed: the listing is not rebuilt under it (it is when that ends) */
  let busy: HTMLElement | null = null;
  /** what the status says once the listing shows the scene read from the text box */
  let readNote: { scene: FilledScene; text: string } | null = null;
  let pending: Set<number> | null = null;

  function setStatus(message: string): void {
    status.textContent = message;
  }

  function numberSpan(n: CodeNumber, literal: string): HTMLElement {
    const path = pathOf(n.path);
    const span = h('span', { class: 'num', tabindex: 0, role: 'spinbutton', 'data-path': n.path,
      'aria-label': `${glName(path)} (${n.path})`, 'aria-valuenow': literal, title: `${glName(path)}: click to type, drag to change` },
    literal);
    attachNumber(span, path, literal);
    return span;
  }

  /** Typing, dragging and stepping one number of the listing. */
  function attachNumber(span: HTMLElement, path: Path, literal: string): void {
    const step = sliderOf(path, editor.scene())?.step ?? (Number.isInteger(Number(literal)) ? 1 : 0.01);
    const integer = /^-?\d+$/.test(literal);
    /** the value in the scene now (the listing may be a moment behind) */
    const now = (): number => { const v = getAt(editor.scene(), path); return typeof v === 'number' ? v : Number(literal); };
    const set = (value: number, gesture: string | null): void => {
      const v = integer ? Math.round(value) : Number(value.toFixed(6));
      const err = editor.set(path, v, gesture);
      showError(err);
      if (err === null && busy === span) span.textContent = String(v);  // at once, while the listing waits
    };
    let drag: { x: number; start: number; token: string; moved: boolean } | null = null;
    span.addEventListener('pointerdown', (event) => {
      drag = { x: event.clientX, start: now(), token: `code#${++gestures}`, moved: false };
      busy = span;
      span.setPointerCapture(event.pointerId);
      event.preventDefault();
    });
    span.addEventListener('pointermove', (event) => {
      if (drag === null) return;
      const dx = event.clientX - drag.x;
      if (!drag.moved && Math.abs(dx) < 3) return;
      drag.moved = true;
      set(stepped(path, drag.start, Math.round(dx / 4) * step, step), drag.token);
    });
    span.addEventListener('pointerup', () => {
      if (drag === null) return;
      const { moved, token } = drag;
      drag = null;
      editor.end(token);
      if (moved) release();
      else typeInto(span, path, literal, set);
    });
    span.addEventListener('keydown', (event) => {
      const by = { ArrowUp: 1, ArrowRight: 1, ArrowDown: -1, ArrowLeft: -1, PageUp: 10, PageDown: -10 }[event.key];
      if (event.key === 'Enter') {
        event.preventDefault();
        typeInto(span, path, literal, set);
        return;
      }
      if (by === undefined) return;
      event.preventDefault();
      const token = `code-key#${++gestures}`;
      set(stepped(path, now(), by * step, step), token);
      editor.end(token);
    });
  }

  function typeInto(span: HTMLElement, path: Path, literal: string, set: (v: number, g: string | null) => void): void {
    const input = h('input', { type: 'text', inputmode: 'decimal', value: literal, class: 'num-input',
      'aria-label': `${glName(path)}: type a value`, size: Math.max(3, literal.length + 1) });
    busy = input;
    span.replaceWith(input);
    input.focus();
    input.select();
    let done = false;
    const finish = (commit: boolean): void => {
      if (done) return;
      done = true;
      const value = Number(input.value);
      if (commit && input.value.trim() !== '' && Number.isFinite(value) && String(value) !== literal) set(value, null);
      else if (commit && !Number.isFinite(value)) showError(new SceneError(path.join('.'), `${input.value} is not a number`));
      input.replaceWith(span);
      span.focus();
      release();
    };
    input.addEventListener('keydown', (event) => {
      if (event.key === 'Enter') { event.preventDefault(); finish(true); }
      if (event.key === 'Escape') { event.preventDefault(); finish(false); }
    });
    input.addEventListener('blur', () => { finish(true); });
  }

  function showError(err: SceneError | Error | null): void {
    error.hidden = err === null;
    error.textContent = err?.message ?? '';
  }

  /** One line of the listing: its text with its scene numbers as spans. */
  function lineItem(index: number, changed: boolean, numbers: CodeNumber[]): HTMLLIElement {
    const line = lines[index] ?? '';
    const li = h('li', { 'data-line': index + 1, class: changed ? 'changed' : undefined });
    let at = 0;
    for (const n of numbers) {
      if (n.start > at) li.append(line.slice(at, n.start));
      li.append(numberSpan(n, line.slice(n.start, n.end)));
      at = n.end;
    }
    li.append(line.slice(at) || '\u200b');
    return li;
  }

  /** A drag or a typing is over: the listing catches up. */
  function release(): void {
    busy = null;
    if (pending !== null) {
      const changed = pending;
      pending = null;
      render(changed);
    }
  }

  function render(changed: Set<number>): void {
    if (program === null) return;
    if (busy !== null) {
      pending = new Set([...(pending ?? []), ...changed]);
      return;
    }
    const byLine = new Map<number, CodeNumber[]>();
    for (const n of program.numbers) {
      const list = byLine.get(n.line) ?? [];
      list.push(n);
      byLine.set(n.line, list);
    }
    const items: HTMLElement[] = [];
    let i = 0;
    while (i < lines.length) {
      const fold = program.folds.find((f) => f.first === i + 1);
      if (fold !== undefined && !expanded.has(fold.first)) {
        const show = button(`▸ ${fold.label} (show)`, () => { expanded.add(fold.first); render(new Set()); },
          { class: 'fold', 'data-fold': fold.first });
        items.push(h('li', { class: 'folded', 'data-line': i + 1 }, show));
        i = fold.last;
        continue;
      }
      items.push(lineItem(i, changed.has(i), byLine.get(i + 1) ?? []));
      i++;
    }
    const focusedPath = document.activeElement instanceof HTMLElement && listing.contains(document.activeElement)
      ? document.activeElement.dataset.path ?? null : null;
    listing.replaceChildren(...items);
    if (focusedPath !== null) listing.querySelector<HTMLElement>(`[data-path="${CSS.escape(focusedPath)}"]`)?.focus();
    listing.querySelector('li.changed')?.scrollIntoView({ block: 'nearest' });
  }

  async function refresh(): Promise<void> {
    const scene = editor.scene();
    try {
      const next = await fetchProgram(scene, base);
      if (editor.scene() !== scene) return;  // changed again meanwhile: the next refresh shows it
      const nextLines = next.code.split('\n');
      const changed = program === null ? new Set<number>() : changedLines(lines, nextLines);
      program = next;
      lines = nextLines;
      stale = false;
      render(changed);
      setStatus(readNote?.scene === scene ? readNote.text
        : changed.size > 0 ? `${changed.size} line${changed.size === 1 ? '' : 's'} changed (highlighted).`
        : `${lines.length.toLocaleString('en')} lines.`);
    } catch (err) {
      setStatus(`The program cannot be written: ${err instanceof Error ? err.message : String(err)}`);
    } finally {
      if (!stale) {
        for (const w of waiting) w();
        waiting = [];
      }
    }
  }

  function schedule(): void {
    stale = true;
    if (!shown) return;
    window.clearTimeout(timer);
    timer = window.setTimeout(() => { inFlight = inFlight.then(refresh); }, 120);
  }

  async function copy(): Promise<void> {
    if (program === null) return;
    try {
      await navigator.clipboard.writeText(program.code);
      setStatus('Copied.');
    } catch {
      setStatus('The browser did not let the page copy: use Download instead.');
    }
  }

  function download(): void {
    if (program === null) return;
    const url = URL.createObjectURL(new Blob([program.code], { type: 'text/x-csrc' }));
    const a = h('a', { href: url, download: 'scene.c' });
    document.body.append(a);
    a.click();
    a.remove();
    setTimeout(() => { URL.revokeObjectURL(url); }, 10_000);
  }

  function toggleText(): void {
    const editing = text.hidden;
    text.hidden = !editing;
    listing.hidden = editing;
    readButton.hidden = !editing;
    editButton.textContent = editing ? 'Back to the listing' : 'Edit as text';
    if (editing && program !== null) text.value = program.code;
    showError(null);
  }

  async function readBack(): Promise<void> {
    showError(null);
    let scene: unknown;
    try {
      scene = await readProgram(text.value, base);
    } catch (err) {
      const message = err instanceof Error ? err.message : String(err);
      showError(new Error(message));
      const line = /^line (\d+):/.exec(message);
      if (line !== null) selectLine(Number(line[1]));
      return;
    }
    await open(scene).then(() => {
      toggleText();
      // the listing refreshed for the scene read in says so, not "N lines changed"
      readNote = { scene: editor.scene(), text: 'Read into the scene (undo takes it back).' };
      setStatus(readNote.text);
    },
      (err: unknown) => { showError(err instanceof Error ? err : new Error(String(err))); });
  }

  /** Put the text box's caret on line `n`, so the student sees what the reader refused. */
  function selectLine(n: number): void {
    const starts = [0];
    for (let i = 0; i < text.value.length; i++) if (text.value[i] === '\n') starts.push(i + 1);
    const start = starts[n - 1] ?? 0;
    const end = starts[n] !== undefined ? (starts[n]) - 1 : text.value.length;
    text.focus();
    text.setSelectionRange(start, end);
  }

  return {
    sceneChanged: schedule,
    setShown(now) {
      shown = now;
      if (now && stale) schedule();
    },
    settled() {
      if (!stale) return inFlight;
      return new Promise((resolve) => { waiting.push(resolve); });
    },
  };
}
