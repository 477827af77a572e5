/**
 * Mouse, touch and keyboard on the image, turned into orbit.ts's camera moves:
 * drag to turn around the point looked at, shift-drag (or the right button, or two fingers) to
 * pan, wheel or pinch to zoom; with the image focused, the arrow keys turn, shift + arrows pan,
 * + / - (or Page Up / Page Down) zoom and Home goes back to the scene's own view. Each drag, each
 * burst of wheel turns and each key press is one undo step. A press without a drag is a click
 * (on a light's gizmo, it selects that light). A target may `grab` what is under a press (a light's
 * gizmo in the observer's view): that drag is then the grabbed thing's, not the orbit's.
 */
import type { FilledCamera } from '../scene';
import { dolly, orbit, pan } from './orbit';

export interface OrbitTarget {
  camera(): FilledCamera;
  /** image height in pixels and its height on screen in CSS pixels */
  scale(): { imageHeight: number; cssHeight: number };
  /** set the camera, as part of `gesture` */
  set(camera: FilledCamera, gesture: string): void;
  end(gesture: string): void;
  /** Home: the camera of the scene as it was opened */
  home(): void;
  /** a click (a press and release without a drag) at (x, y) CSS pixels from the image's top left */
  click(x: number, y: number): void;
  /** what a one-finger (or left-button) press at (x, y) CSS pixels takes hold of, if anything */
  grab?(x: number, y: number): Grab | null;
}

/** Something held by a press: it follows the pointer (CSS pixels from the image's top left) until release. */
export interface Grab {
  move(x: number, y: number): void;
  end(): void;
}

const DEGREES_PER_PIXEL = 0.4;
const KEY_DEGREES = 5;
const KEY_PAN_PIXELS = 20;
const WHEEL_IDLE_MS = 300;
/** a press that moves less than this (CSS pixels) is a click, not a drag */
const CLICK_SLOP = 4;

let gestures = 0;

/** `source`: the target, or a function giving the one in charge at the start of each gesture. */
export function attachOrbit(el: HTMLElement, source: OrbitTarget | (() => OrbitTarget)): void {
  const current = (): OrbitTarget => (typeof source === 'function' ? source() : source);
  /** the target of the gesture going on (chosen when it starts) */
  let target: OrbitTarget | null = null;
  const held = (): OrbitTarget => (target ??= current());
  let grabbed: Grab | null = null;
  const pointers = new Map<number, { x: number; y: number }>();
  let gesture: string | null = null;
  let mode: 'orbit' | 'pan' = 'orbit';
  let pinch: { distance: number; mid: { x: number; y: number } } | null = null;
  let press: { x: number; y: number; moved: number } | null = null;

  const begin = (): string => {
    if (gesture === null) gesture = `orbit#${++gestures}`;
    return gesture;
  };
  const finish = (): void => {
    if (gesture !== null) held().end(gesture);
    gesture = null;
  };
  /** CSS pixels to image pixels */
  const toImage = (d: number): number => {
    const { imageHeight, cssHeight } = held().scale();
    return cssHeight > 0 ? (d * imageHeight) / cssHeight : d;
  };
  const twoFingers = (): { distance: number; mid: { x: number; y: number } } | null => {
    const [a, b] = [...pointers.values()];
    if (a === undefined || b === undefined) return null;
    return { distance: Math.hypot(a.x - b.x, a.y - b.y), mid: { x: (a.x + b.x) / 2, y: (a.y + b.y) / 2 } };
  };

  el.addEventListener('contextmenu', (event) => { event.preventDefault(); });
  el.addEventListener('pointerdown', (event) => {
    if (event.pointerType === 'mouse' && event.button !== 0 && event.button !== 2) return;
    el.setPointerCapture(event.pointerId);
    if (pointers.size === 0 && gesture === null) target = current();
    pointers.set(event.pointerId, { x: event.clientX, y: event.clientY });
    mode = event.shiftKey || event.button === 2 ? 'pan' : 'orbit';
    pinch = pointers.size === 2 ? twoFingers() : null;
    press = pointers.size === 1 ? { x: event.clientX, y: event.clientY, moved: 0 } : null;
    if (grabbed !== null && pointers.size > 1) {  // a second finger: the held thing is let go, the pinch goes on
      grabbed.end();
      grabbed = null;
    }
    if (press !== null && mode === 'orbit') {
      const r = el.getBoundingClientRect();
      grabbed = held().grab?.(event.clientX - r.left, event.clientY - r.top) ?? null;
    }
    el.focus({ preventScroll: true });
    event.preventDefault();
  });
  el.addEventListener('pointermove', (event) => {
    const last = pointers.get(event.pointerId);
    if (last === undefined) return;
    const dx = event.clientX - last.x;
    const dy = event.clientY - last.y;
    pointers.set(event.pointerId, { x: event.clientX, y: event.clientY });
    if (dx === 0 && dy === 0) return;
    if (press !== null) {
      press.moved = Math.max(press.moved, Math.hypot(event.clientX - press.x, event.clientY - press.y));
      if (press.moved < CLICK_SLOP) return;  // not a drag yet
    }
    if (grabbed !== null) {
      const r = el.getBoundingClientRect();
      grabbed.move(event.clientX - r.left, event.clientY - r.top);
      return;
    }
    const token = begin();
    if (pointers.size >= 2) {
      const now = twoFingers();
      if (now === null || pinch === null) return;
      let camera = held().camera();
      if (now.distance > 0 && pinch.distance > 0) camera = dolly(camera, pinch.distance / now.distance);
      const { imageHeight } = held().scale();
      camera = pan(camera, toImage(now.mid.x - pinch.mid.x), toImage(now.mid.y - pinch.mid.y), imageHeight);
      pinch = now;
      held().set(camera, token);
      return;
    }
    const camera = held().camera();
    if (mode === 'pan') held().set(pan(camera, toImage(dx), toImage(dy), held().scale().imageHeight), token);
    else held().set(orbit(camera, -dx * DEGREES_PER_PIXEL, dy * DEGREES_PER_PIXEL), token);
  });
  const release = (event: PointerEvent): void => {
    if (!pointers.delete(event.pointerId)) return;
    pinch = pointers.size === 2 ? twoFingers() : null;
    if (pointers.size === 0) {
      if (press !== null && press.moved < CLICK_SLOP && event.type === 'pointerup') {
        const r = el.getBoundingClientRect();
        held().click(event.clientX - r.left, event.clientY - r.top);
      }
      press = null;
      if (grabbed !== null) grabbed.end();
      grabbed = null;
      finish();
    }
  };
  el.addEventListener('pointerup', release);
  el.addEventListener('pointercancel', release);

  let wheelTimer = 0;
  el.addEventListener('wheel', (event) => {
    event.preventDefault();
    if (gesture === null) target = current();
    const token = begin();
    const lines = event.deltaMode === 1 ? 16 : event.deltaMode === 2 ? 400 : 1;
    held().set(dolly(held().camera(), Math.exp(event.deltaY * lines * 0.0015)), token);
    window.clearTimeout(wheelTimer);
    wheelTimer = window.setTimeout(finish, WHEEL_IDLE_MS);
  }, { passive: false });

  el.addEventListener('keydown', (event) => {
    if (event.ctrlKey || event.metaKey || event.altKey) return;
    if (gesture === null) target = current();
    const camera = held().camera();
    const { imageHeight } = held().scale();
    const arrows: Record<string, [number, number]> = { ArrowLeft: [-1, 0], ArrowRight: [1, 0], ArrowUp: [0, -1], ArrowDown: [0, 1] };
    const arrow = arrows[event.key];
    let next: FilledCamera | null = null;
    if (arrow !== undefined) {
      next = event.shiftKey
        ? pan(camera, arrow[0] * KEY_PAN_PIXELS, arrow[1] * KEY_PAN_PIXELS, imageHeight)
        : orbit(camera, -arrow[0] * KEY_DEGREES, arrow[1] * KEY_DEGREES);
    } else if (event.key === '+' || event.key === '=' || event.key === 'PageUp') {
      next = dolly(camera, 1 / 1.15);
    } else if (event.key === '-' || event.key === '_' || event.key === 'PageDown') {
      next = dolly(camera, 1.15);
    } else if (event.key === 'Home') {
      event.preventDefault();
      held().home();
      return;
    }
    if (next === null) return;
    event.preventDefault();
    const token = `key#${++gestures}`;
    held().set(next, token);
    held().end(token);
  });
}
