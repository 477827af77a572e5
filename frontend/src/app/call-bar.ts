/**
 * The line under the image that says what the control being pointed at (hovered or focused) does
 * in OpenGL: the call with the scene's current values (`glLightf(GL_LIGHT0, GL_SPOT_CUTOFF, 30.0);`),
 * then its name, unit, range and default, and a sentence of help. It follows the value live while
 * a slider moves.
 */
import { defaultAt, fieldAt, type FilledScene, type SchemaNode } from '../scene';
import { h, type Path } from './dom';
import { callOf, fieldInfo, glName } from './fields';
import { describe } from './controls/form';

const fmt = (x: number): string => String(x);

/** The format's range of a field in words, from its schema. */
export function rangeText(node: SchemaNode): string {
  const alternatives = node.anyOf?.filter((a) => a.type !== 'null');
  if (alternatives !== undefined && alternatives.length > 0) {
    const nullable = alternatives.length < (node.anyOf?.length ?? 0);
    const parts = alternatives.map((a) => (a.const !== undefined ? `exactly ${JSON.stringify(a.const)}` : rangeText(a)))
      .filter((p) => p !== '');
    if (parts.length === 0) return nullable ? 'on, or off (none)' : '';
    return parts.join(', or ') + (nullable ? ', or none' : '');
  }
  if (node.type === 'number' || node.type === 'integer') {
    const low = node.minimum !== undefined ? { v: node.minimum, strict: false }
      : node.exclusiveMinimum !== undefined ? { v: node.exclusiveMinimum, strict: true } : null;
    const high = node.maximum !== undefined ? { v: node.maximum, strict: false }
      : node.exclusiveMaximum !== undefined ? { v: node.exclusiveMaximum, strict: true } : null;
    const kind = node.type === 'integer' ? 'a whole number' : 'a number';
    if (low !== null && high !== null) {
      return low.strict || high.strict ? `${kind} > ${fmt(low.v)} and < ${fmt(high.v)}` : `${fmt(low.v)} to ${fmt(high.v)}`;
    }
    if (low !== null) return `${kind} ${low.strict ? '>' : '≥'} ${fmt(low.v)}`;
    if (high !== null) return `${kind} ${high.strict ? '<' : '≤'} ${fmt(high.v)}`;
    return `any finite ${node.type === 'integer' ? 'whole number' : 'number'}`;
  }
  if (node.type === 'boolean') return 'on or off';
  if (node.type === 'string') {
    if (node.enum !== undefined) return `one of ${node.enum.map(String).join(', ')}`;
    return node.maxLength !== undefined ? `up to ${node.maxLength} characters` : 'text';
  }
  if (node.type === 'array') return 'a list';
  return '';
}

export class CallBar {
  /** what the pointer is over, and what has the focus: the first is shown, else the second */
  private hovered: Path | null = null;
  private focused: Path | null = null;
  private readonly call = h('code', { class: 'call', id: 'gl-call' });
  private readonly meta = h('p', { class: 'meta' });
  private readonly help = h('p', { class: 'help' });
  /** the path whose call, meta and help are on show */
  private shownPath = '';

  /** `fallback`: what to show while nothing is pointed at (the selected light's placement), or null */
  constructor(readonly root: HTMLElement, private readonly scene: () => FilledScene,
    private readonly fallback: () => Path | null = () => null) {
    root.replaceChildren(this.call, this.meta, this.help);
    this.show();
  }

  /** The pointer is over (or focus is in) the control of `path`; null: it left. */
  point(path: Path | null, by: 'hover' | 'focus'): void {
    if (by === 'hover') this.hovered = path;
    else this.focused = path;
    this.show();
  }

  /** The scene (or the selection) changed: the call shows the new values. */
  refresh(): void {
    this.show();
  }

  private show(): void {
    const path = this.hovered ?? this.focused ?? this.fallback();
    const info = path === null ? null : fieldInfo(path);
    if (path === null || info === null) {
      this.shownPath = '';
      this.call.textContent = 'Point at a control to see the OpenGL call it makes.';
      this.root.classList.add('idle');
      this.meta.textContent = '';
      this.help.textContent = '';
      return;
    }
    const scene = this.scene();
    this.root.classList.remove('idle');
    const call = callOf(scene, path) || glName(path);
    const key = JSON.stringify(path);
    if (call === this.call.textContent && key === this.shownPath) return;  // a drag elsewhere: nothing to write
    this.shownPath = key;
    this.call.textContent = call;
    const field = fieldAt(scene, path);
    const range = info.range ?? (field !== null ? rangeText(field.node) : '');
    const fallback = defaultAt(scene, path);
    this.meta.replaceChildren(
      h('strong', {}, glName(path)), ` ${info.label}`,
      ...(info.unit !== undefined ? [` · in ${info.unit === '°' ? 'degrees' : info.unit}`] : []),
      ...(range !== '' ? [` · ${range}`] : []),
      ...(fallback !== undefined ? [` · default ${describe(fallback, info)}`] : []));
    this.help.textContent = info.help;
  }
}
