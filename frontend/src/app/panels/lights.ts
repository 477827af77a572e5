/**
 * The lights, first on the page: a card per light (GL_LIGHT0…7) with its switch, a point /
 * directional / spot switch (it sets GL_POSITION's w and GL_SPOT_CUTOFF), its three color swatches
 * and its frame; the selected light's card opens on all of its glLight parameters.
 */
import { MAX_LIGHTS } from '../../gl/constants';
import { defaultLight, type FilledLight, type FilledScene, type Vec3 } from '../../scene';
import { inverseOrIdentity, lightFrameMatrix, transformDirection, transformPoint, viewMatrix } from '../../transforms';
import { button, glCode, h, idOf } from '../dom';
import { formatValues, NO_CONE } from '../fields';
import { lightName } from '../gl-call';
import { boolControl, radioControl, selectControl } from '../controls/choice';
import { rgbaControl, swatch } from '../controls/color';
import type { Form } from '../controls/form';
import { numberControl, vectorControl } from '../controls/number';
import { transformEditor } from './transform';

export type LightKind = 'point' | 'directional' | 'spot';
const KIND_LABELS: Record<LightKind, { name: string; sets: string }> = {
  point: { name: 'Point', sets: `w = 1, GL_SPOT_CUTOFF ${NO_CONE}` },
  directional: { name: 'Directional', sets: 'w = 0' },
  spot: { name: 'Spot', sets: `w = 1, GL_SPOT_CUTOFF < ${NO_CONE}` },
};

/** What kind of light `light` is: w = 0 is directional, whatever its cutoff; else a cutoff below 180 is a spot. */
export function lightKind(light: FilledLight): LightKind {
  if (light.position[3] === 0) return 'directional';
  return light.spot_cutoff === NO_CONE ? 'point' : 'spot';
}

const round4 = (x: number): number => Math.round(x * 1e4) / 1e4 || 0;

/**
 * `light` (GL_LIGHTi of `scene`) made a `kind`: directional sets w = 0 and no cone; point sets
 * w = 1 (if it was 0) and no cone; spot sets w = 1 (if it was 0), a 30 degree cone if it had
 * none, and, coming from another kind, aims GL_SPOT_DIRECTION at the point the camera looks at
 * (a unit vector in the coordinates of the light's own frame, so that it lands there after the transform).
 */
export function withKind(light: FilledLight, kind: LightKind, scene: FilledScene): FilledLight {
  const [x, y, z, w] = light.position;
  if (kind === 'directional') return { ...light, position: [x, y, z, 0], spot_cutoff: NO_CONE };
  const position: FilledLight['position'] = [x, y, z, w === 0 ? 1 : w];
  if (kind === 'point') return { ...light, position, spot_cutoff: NO_CONE };
  if (lightKind(light) === 'spot') return { ...light, position };
  const view = viewMatrix(scene);
  const M = lightFrameMatrix(light, view);
  const p = transformPoint(M, position);
  const c = transformPoint(view, [...scene.camera.center, 1]);
  const toCenter: Vec3 = [c[0] - p[0] / p[3], c[1] - p[1] / p[3], c[2] - p[2] / p[3]];
  const d = transformDirection(inverseOrIdentity(M), toCenter);
  const length = Math.hypot(...d);
  const direction = length > 0 ? d.map((c) => round4(c / length)) as Vec3 : light.spot_direction;
  return { ...light, position, spot_cutoff: 30, spot_direction: direction };
}

function describeLight(light: FilledLight): string {
  const [x, y, z, w] = light.position;
  const xyz = (v: readonly number[]): string => `(${v.map((c) => round4(c)).join(', ')})`;
  const frame = light.frame;
  switch (lightKind(light)) {
    case 'directional': return `from direction ${xyz([x, y, z])} · ${frame}`;
    case 'point': return `at ${xyz([x / w, y / w, z / w])} · ${frame}`;
    case 'spot': return `at ${xyz([x / w, y / w, z / w])}, ${round4(light.spot_cutoff)}° cone · ${frame}`;
  }
}

/** The point / directional / spot switch of GL_LIGHTi. */
function kindSwitch(form: Form, i: number): HTMLElement {
  const editor = form.editor;
  const kinds = Object.keys(KIND_LABELS) as LightKind[];
  return radioControl(form, ['lights', i, 'kind'], kinds, {
    bare: true,
    label: `${lightName(i)}: kind of light`,
    labels: kinds.map((k) => KIND_LABELS[k].name),
    titles: kinds.map((k) => `${KIND_LABELS[k].name}: ${KIND_LABELS[k].sets}`),
    current: (scene) => { const light = scene.lights[i]; return light === undefined ? undefined : lightKind(light); },
    pointAt: ['lights', i, 'position'],
    onPick: (kind) => {
      const scene = editor.scene();
      const light = scene.lights[i];
      if (light !== undefined) editor.set(['lights', i], withKind(light, kind as LightKind, scene), null);
    },
  });
}

/** The frame menu of a card: moving a light out of the model frame drops its transform. */
function frameMenu(form: Form, i: number): HTMLElement {
  const editor = form.editor;
  return selectControl(form, ['lights', i, 'frame'], formatValues(editor.scene(), ['lights', i, 'frame']), {
    onPick: (picked) => {
      const light = editor.scene().lights[i];
      if (light === undefined) return;
      editor.set(['lights', i], { ...light, frame: picked as FilledLight['frame'],
        transform: picked === 'model' ? light.transform : [] }, null);
    },
    attrs: { 'aria-label': `${lightName(i)}: the frame glLightfv(GL_POSITION) is called in` },
  });
}

/**
 * Shown only for some lights (the cone where there is one, attenuation for a positional light); what has
 * the focus stays until the focus leaves it (typing 180 into GL_SPOT_CUTOFF makes a point light,
 * and the box being typed in must not vanish).
 */
function onlyFor(form: Form, i: number, when: (light: FilledLight) => boolean, el: HTMLElement): HTMLElement {
  const show = (): void => {
    const light = form.editor.scene().lights[i];
    const wanted = light !== undefined && when(light);
    if (!wanted && el.contains(document.activeElement)) return;
    el.hidden = !wanted;
  };
  form.bind(show);
  el.addEventListener('focusout', () => { setTimeout(show, 0); });
  return el;
}

function lightBody(form: Form, scene: FilledScene, i: number): HTMLElement {
  const light = scene.lights[i] as FilledLight;
  const p = (field: string): (string | number)[] => ['lights', i, field];
  const note = (when: (light: FilledLight) => boolean, text: string): HTMLElement =>
    onlyFor(form, i, when, h('p', { class: 'hint' }, text));
  const directional = (l: FilledLight): boolean => l.position[3] === 0;
  const cone = (l: FilledLight): boolean => l.spot_cutoff !== NO_CONE;
  return h('div', { class: 'card-body', id: idOf(['lights', i], 'body') },
    rgbaControl(form, p('ambient')),
    rgbaControl(form, p('diffuse')),
    rgbaControl(form, p('specular')),
    vectorControl(form, p('position'), ['x', 'y', 'z', 'w']),
    note(directional, 'w = 0: a directional light, shining from direction (x, y, z) everywhere alike; attenuation does not apply.'),
    note((l) => directional(l) && cone(l), 'A cone on a directional light: the spot test sees the same direction at '
      + 'every vertex, so it lights everything or nothing.'),
    onlyFor(form, i, cone, h('fieldset', { class: 'group spot' }, h('legend', {}, 'Spot cone'),
      vectorControl(form, p('spot_direction'), ['x', 'y', 'z']),
      numberControl(form, p('spot_cutoff')),
      numberControl(form, p('spot_exponent')))),
    note((l) => !cone(l), `No cone: GL_SPOT_CUTOFF is ${NO_CONE}. Switch to Spot to give it one.`),
    onlyFor(form, i, (l) => !directional(l), h('fieldset', { class: 'group attenuation' },
      h('legend', {}, 'Attenuation: 1 / (kc + kl·d + kq·d²)'),
      numberControl(form, p('constant_attenuation')),
      numberControl(form, p('linear_attenuation')),
      numberControl(form, p('quadratic_attenuation')))),
    light.frame === 'model'
      ? transformEditor(form, p('transform'), `${lightName(i)}'s transform (glPushMatrix … glLightfv … glPopMatrix)`)
      : null);
}

/** Reset and remove, at the head of the selected light's card. */
function cardTools(form: Form, scene: FilledScene, i: number): HTMLElement {
  const editor = form.editor;
  const later = i < scene.lights.length - 1 ? ': the lights after it move up one number' : '';
  return h('span', { class: 'card-tools' },
    button('↺', () => { editor.set(['lights', i], defaultLight(i), null); }, {
      'data-role': 'reset-light', 'data-key': `reset-light-${i}`, title: `Reset ${lightName(i)}: every glLight parameter back to OpenGL's defaults`,
      'aria-label': `Reset ${lightName(i)} to OpenGL's defaults` }),
    button('✕', () => {
      const lights = editor.scene().lights.filter((_, n) => n !== i);
      editor.set(['lights'], lights, null, { light: Math.max(0, Math.min(i, lights.length - 1)) });
    }, { 'data-role': 'remove-light', 'data-key': `remove-light-${i}`, title: `Remove ${lightName(i)}${later}`,
      'aria-label': `Remove ${lightName(i)}` }));
}

function lightCard(form: Form, scene: FilledScene, i: number): HTMLElement {
  const editor = form.editor;
  const selected = editor.view.light === i;
  const summary = h('span', { class: 'summary' });
  const choose = button(h('span', {}, glCode(lightName(i))), () => { editor.select({ light: i }); }, {
    class: 'choose', 'aria-expanded': selected ? 'true' : 'false',
    'aria-controls': selected ? idOf(['lights', i], 'body') : undefined,
    'data-role': 'select-light', 'data-light': i, 'data-key': `select-light-${i}`,
  });
  const card = h('article', { class: `light-card${selected ? ' selected' : ''}`, 'data-light': i,
    'aria-label': lightName(i) },
  h('div', { class: 'card-head' },
    boolControl(form, ['lights', i, 'enabled'], { text: 'on' }),
    choose, summary, selected ? cardTools(form, scene, i) : null),
  h('div', { class: 'card-line' },
    kindSwitch(form, i),
    h('span', { class: 'swatches' },
      swatch(form, ['lights', i, 'ambient'], `${lightName(i)} GL_AMBIENT`),
      swatch(form, ['lights', i, 'diffuse'], `${lightName(i)} GL_DIFFUSE`),
      swatch(form, ['lights', i, 'specular'], `${lightName(i)} GL_SPECULAR`)),
    frameMenu(form, i)),
  selected ? lightBody(form, scene, i) : null);
  form.bind((s) => {
    const light = s.lights[i];
    if (light === undefined) return;
    summary.textContent = describeLight(light);
    card.classList.toggle('off', !light.enabled);
  });
  return card;
}

/** A new light for slot `n`: white and positional, so that adding one shows at once. */
function newLight(n: number): FilledLight {
  const base = defaultLight(n) as unknown as FilledLight;
  if (n === 0) return base;
  const around: [number, number, number, number][] = [[-2, 2, 2, 1], [2, -1, 2, 1], [0, 3, -2, 1], [-3, 0, 1, 1]];
  return { ...base, position: around[(n - 1) % around.length] as FilledLight['position'],
    diffuse: [0.6, 0.6, 0.6, 1], specular: [0.6, 0.6, 0.6, 1] };
}

export function lightsPanel(form: Form, scene: FilledScene): HTMLElement {
  const editor = form.editor;
  const n = scene.lights.length;
  const add = button(n < MAX_LIGHTS ? `+ Add ${lightName(n)}` : `All ${MAX_LIGHTS} lights are in use`, () => {
    editor.set(['lights'], [...editor.scene().lights, newLight(n)], null, { light: n });
  }, { disabled: n >= MAX_LIGHTS, 'data-role': 'add-light', 'data-key': 'add-light' });
  return h('section', { class: 'section lights', 'aria-labelledby': 'h-lights', 'data-section': 'lights' },
    h('h2', { id: 'h-lights', tabindex: -1 }, 'Lights', h('span', { class: 'count' }, `${n} of ${MAX_LIGHTS}`)),
    n === 0 ? h('p', { class: 'hint' }, 'No lights: with GL_LIGHTING on, only emission and the global ambient remain.') : null,
    ...scene.lights.map((_, i) => lightCard(form, scene, i)),
    h('div', { class: 'add' }, add));
}
