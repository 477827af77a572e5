/**
 * The equation at a vertex, for a student: a real table (a screen reader reads it row by row) of
 * every term of the picked vertex's color, each with its formula and numbers, then the sum, the
 * clamped color and the 8-bit value; and the vectors at the vertex (n, the view vector, each
 * light's L and h, a spot's direction) for the overlay to draw.
 */
import type { FilledScene, Vec3 } from '../scene';
import { NO_CONE } from '../scene/schema';
import { h } from './dom';
import { eyeProjector, type Point2 } from './gizmos';
import { lightName } from './gl-call';
import type { Explanation, LightShare } from './probe';

export interface ProbeMark {
  from: Point2;
  to: Point2;
  color: string;
  label: string;
}

const f = (x: number): string => (Number.isFinite(x) ? x.toFixed(4) : String(x));
const vec = (v: readonly number[]): string => `(${v.map(f).join(', ')})`;

function rgbCells(v: readonly number[]): HTMLTableCellElement[] {
  return [0, 1, 2].map((i) => h('td', { class: 'value' }, f(v[i] as number)));
}

function row(term: string, formula: string | Node, value: readonly number[] | null, cls = ''): HTMLTableRowElement {
  return h('tr', { class: cls || undefined }, h('th', { scope: 'row' }, term), h('td', { class: 'formula' }, formula),
    ...(value === null ? [h('td', { colspan: 3 })] : rgbCells(value)));
}

function spotText(s: LightShare): string {
  if (!s.spot.on) return `GL_SPOT_CUTOFF ${NO_CONE}: no cone, spot = 1`;
  const t = s.spot.t ?? 0;
  return s.spot.inside
    ? `t = −L · direction = ${f(t)} > cos(cutoff) = ${f(s.spot.cosCutoff)}: inside; spot = t^${s.eye.spot_exponent} = ${f(s.spot.factor)}`
    : `t = −L · direction = ${f(t)} ≤ cos(cutoff) = ${f(s.spot.cosCutoff)}: outside the cone, spot = 0`;
}

function lightRows(s: LightShare): HTMLTableRowElement[] {
  const name = lightName(s.light);
  const where = s.d === null ? `directional: L = ${vec(s.L)}` : `L = ${vec(s.L)}, d = ${f(s.d)}`;
  const att = s.d === null ? 'directional: att = 1'
    : `1 / (${s.eye.constant_attenuation} + ${s.eye.linear_attenuation}·d + ${s.eye.quadratic_attenuation}·d²) = ${f(s.attenuation)}`;
  return [
    h('tr', { class: 'light-head' }, h('th', { scope: 'rowgroup', colspan: 5 }, `${name}: ${where}`)),
    row('attenuation', att, null),
    row('spot', spotText(s), null),
    row('ambient', 'a_cm · a_cl', s.ambient),
    row('diffuse', `(n · L)+ · d_cm · d_cl, n · L = ${f(s.nDotL)}`, s.diffuse),
    row('specular', `f · (n · h)+^s · s_cm · s_cl, h = ${vec(s.h)}, n · h = ${f(s.nDotH)}${s.nDotL > 0 ? '' : ' (f = 0: n · L ≤ 0)'}`,
      s.specular),
    row(`${name}'s share`, `att · spot · (ambient + diffuse + specular) = ${f(s.attenuation)} · ${f(s.spot.factor)} · (…)`,
      s.total, 'share'),
  ];
}

/** The table of an explanation. */
export function probeTable(e: Explanation, scene: FilledScene): HTMLElement {
  const obj = scene.objects[e.picked.object];
  const who = `objects[${e.picked.object}]${obj?.name ? ` “${obj.name}”` : ''}, vertex ${e.picked.vertex} `
    + `(of triangle ${e.picked.triangle})`;
  const flat = scene.shade_model === 'flat' && e.picked.provoking !== e.picked.vertex
    ? h('p', { class: 'hint' }, `GL_FLAT: this triangle is drawn in the color of its last vertex, ${e.picked.provoking}, `
      + 'not this one.') : null;
  const rows: HTMLTableRowElement[] = [];
  if (!e.lighting) {
    rows.push(row('vertex color', 'GL_LIGHTING off: glColor (or the mesh\'s color) as it is', e.vertexColor));
  } else {
    rows.push(row('emission', 'e_cm', e.emission), row('global ambient', 'a_cm · a_cs', e.globalAmbient));
    for (const s of e.lights) rows.push(...lightRows(s));
    rows.push(row('sum', 'e_cm + a_cm · a_cs + Σ shares', e.sum, 'sum'));
  }
  rows.push(row('clamped', e.secondary.some((x) => x > 0)
    ? 'primary clamped + secondary (separate specular) clamped, then clamped' : 'each channel clamped to [0, 1]',
  e.color, 'sum'));
  rows.push(h('tr', { class: 'sum' }, h('th', { scope: 'row' }, '8-bit'), h('td', { class: 'formula' }, 'round(c · 255)'),
    ...e.bytes.map((b) => h('td', { class: 'value' }, String(b)))));
  return h('div', { class: 'probe' },
    h('p', {}, h('strong', {}, who), h('br'), `P = ${vec(e.P)} (eye), n = ${vec(e.n)}`),
    h('p', {}, h('strong', {}, e.side === 'back' ? 'Back material: ' : 'Front material: '), e.sideWhy,
      e.colorMaterial !== null ? `; glColorMaterial: the vertex color ${vec(e.vertexColor)} stands in for ${e.colorMaterial}` : ''),
    flat,
    h('table', { class: 'probe-table', 'data-object': e.picked.object, 'data-vertex': e.picked.vertex,
      'data-at': e.picked.at.join(','), 'data-bytes': e.bytes.join(',') },
      h('caption', {}, 'The lighting equation at this vertex'),
      h('thead', {}, h('tr', {}, h('th', { scope: 'col' }, 'term'), h('th', { scope: 'col' }, 'how'),
        h('th', { scope: 'col' }, 'r'), h('th', { scope: 'col' }, 'g'), h('th', { scope: 'col' }, 'b'))),
      h('tbody', {}, ...rows)),
    h('p', { class: 'swatch-line' }, 'The vertex\'s color: ',
      h('span', { class: 'swatch', style: `background: rgb(${e.bytes.join(', ')})`, 'aria-hidden': 'true' }),
      ` rgb(${e.bytes.join(', ')})`));
}

/** The vectors at the vertex, projected onto the image, each a few tenths of the view's scale long. */
export function probeVectors(e: Explanation, scene: FilledScene): ProbeMark[] {
  const pr = eyeProjector(scene);
  const d = Math.hypot(scene.camera.eye[0] - scene.camera.center[0], scene.camera.eye[1] - scene.camera.center[1],
    scene.camera.eye[2] - scene.camera.center[2]) || 1;
  const len = 0.18 * d;
  const out: ProbeMark[] = [];
  const push = (dir: Vec3, color: string, label: string, k = 1): void => {
    const to: Vec3 = [e.P[0] + dir[0] * len * k, e.P[1] + dir[1] * len * k, e.P[2] + dir[2] * len * k];
    const seg = pr.segment(e.P, to);
    if (seg !== null) out.push({ from: seg[0], to: seg[1], color, label });
  };
  const nl = Math.hypot(...e.n) || 1;
  push([e.n[0] / nl, e.n[1] / nl, e.n[2] / nl], '#ffffff', 'n');
  if (!e.lighting) return out;  // no equation: no viewer, no light vectors
  push(e.V, '#b8c0c8', 'V');
  for (const s of e.lights) {
    const [r, g, b] = s.eye.diffuse.map((c) => Math.round(Math.min(Math.max(c, 0), 1) * 200 + 55));
    const color = `rgb(${r ?? 255}, ${g ?? 255}, ${b ?? 255})`;
    push(s.L, color, `L${s.light}`);
    push(s.h, color, `h${s.light}`, 0.7);
    if (s.spot.on) push(s.eye.spot_direction, color, `spot${s.light}`, 0.8);
  }
  return out;
}
