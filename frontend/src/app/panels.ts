/**
 * The control panels: one control for every glLight, glMaterial, glLightModel and scene parameter,
 * grouped as scene & camera, light model, lights 0..7, objects with their front and back materials.
 * They are rebuilt from the scene whenever its structure changes (a light or object added, a kind
 * switched, a scene loaded); a value that moves only updates the scene and so the uniforms.
 */
import { fillModel, type FilledScene } from '../scene';
import {
  boolControl, button, h, numberControl, panel, rgbaControl, selectControl, textControl, vectorControl,
  type Context, type Path,
} from './controls';

const XYZ = ['x', 'y', 'z'] as const;
const XYZW = ['x', 'y', 'z', 'w'] as const;
const WIDE = { min: -10, max: 10, step: 0.05 };

/** Which panels are open, kept across rebuilds. */
const openState = new Map<string, boolean>();

function remembered(key: string, fallback: boolean, el: HTMLDetailsElement): HTMLDetailsElement {
  el.open = openState.get(key) ?? fallback;
  el.dataset.key = key;
  el.addEventListener('toggle', () => openState.set(key, el.open));
  return el;
}

function transformEditor(ctx: Context, label: string, path: Path): HTMLElement {
  /** the operations as they are now (not as they were when the panels were built) */
  const current = (): Record<string, number[]>[] => ctx.get(path) as Record<string, number[]>[];
  const ops = current();
  const box = h('fieldset', { class: 'control transform' }, h('legend', {}, label));
  ops.forEach((op, i) => {
    const kind = Object.keys(op)[0] as 'translate' | 'rotate' | 'scale';
    const names = kind === 'rotate' ? ['angle', 'x', 'y', 'z'] : [...XYZ];
    const opPath = [...path, i, kind];
    const row = h('div', { class: 'op' },
      selectControl(ctx, `${i + 1}.`, [...path, i, '__kind'], ['translate', 'rotate', 'scale'], (picked) => {
        const fresh = picked === 'rotate' ? { rotate: [0, 0, 1, 0] } : picked === 'scale' ? { scale: [1, 1, 1] }
          : { translate: [0, 0, 0] };
        ctx.restructure([...path, i], fresh);
      }));
    (row.querySelector('select') as HTMLSelectElement).value = kind;
    names.forEach((n, k) => { row.append(numberControl(ctx, n, [...opPath, k], kind === 'rotate' && k === 0
      ? { min: -360, max: 360, step: 1 } : { ...WIDE, slider: false })); });
    row.append(
      button('↑', () => {
        if (i === 0) return;
        const next = [...current()];
        [next[i - 1], next[i]] = [next[i] as Record<string, number[]>, next[i - 1] as Record<string, number[]>];
        ctx.restructure(path, next);
      }, { title: 'apply earlier', 'aria-label': 'move up' }),
      button('✕', () => { ctx.restructure(path, current().filter((_, k) => k !== i)); }, { title: 'remove', 'aria-label': 'remove' }),
    );
    box.append(row);
  });
  box.append(h('div', { class: 'add' },
    button('+ translate', () => { ctx.restructure(path, [...current(), { translate: [0, 0, 0] }]); }),
    button('+ rotate', () => { ctx.restructure(path, [...current(), { rotate: [0, 0, 1, 0] }]); }),
    button('+ scale', () => { ctx.restructure(path, [...current(), { scale: [1, 1, 1] }]); })));
  return box;
}

function scenePanel(ctx: Context, scene: FilledScene): HTMLElement {
  const cam = scene.camera;
  const camera: HTMLElement[] = [
    selectControl(ctx, 'projection', ['camera', 'projection'], ['perspective', 'ortho'], (picked) => {
      const now = ctx.get(['camera']) as FilledScene['camera'];
      const keep = { eye: now.eye, center: now.center, up: now.up, projection: picked };
      ctx.restructure(['camera'], fillModel(picked === 'ortho' ? 'OrthoCamera' : 'PerspectiveCamera', keep));
    }),
    vectorControl(ctx, 'eye', ['camera', 'eye'], XYZ, WIDE),
    vectorControl(ctx, 'center', ['camera', 'center'], XYZ, WIDE),
    vectorControl(ctx, 'up', ['camera', 'up'], XYZ, { min: -1, max: 1, step: 0.01 }),
  ];
  if (cam.projection === 'ortho') {
    for (const k of ['left', 'right', 'bottom', 'top', 'near', 'far'] as const) {
      camera.push(numberControl(ctx, k, ['camera', k], { min: -20, max: 20, step: 0.1 }));
    }
  } else {
    camera.push(numberControl(ctx, 'fovy', ['camera', 'fovy'], { min: 1, max: 179, step: 0.5, hint: '°' }),
      numberControl(ctx, 'near', ['camera', 'near'], { min: 0.01, max: 10, step: 0.01 }),
      numberControl(ctx, 'far', ['camera', 'far'], { min: 1, max: 200, step: 0.5 }));
  }
  const cm = scene.color_material;
  return remembered('scene', true, panel('Scene & camera', true,
    textControl(ctx, 'title', ['title']),
    numberControl(ctx, 'width', ['viewport', 'width'], { min: 1, max: 2048, integer: true, slider: false }),
    numberControl(ctx, 'height', ['viewport', 'height'], { min: 1, max: 2048, integer: true, slider: false }),
    rgbaControl(ctx, 'clear_color', ['clear_color']),
    h('fieldset', { class: 'group' }, h('legend', {}, 'camera'), ...camera),
    h('fieldset', { class: 'group' }, h('legend', {}, 'state'),
      boolControl(ctx, 'lighting', ['lighting']),
      boolControl(ctx, 'depth_test', ['depth_test']),
      selectControl(ctx, 'shade_model', ['shade_model'], ['smooth', 'flat']),
      boolControl(ctx, 'per_fragment_lighting (lab extension)', ['per_fragment_lighting']),
      selectControl(ctx, 'front_face', ['front_face'], ['ccw', 'cw']),
      selectControl(ctx, 'cull_face', ['cull_face'], ['none', 'back', 'front', 'front_and_back']),
      boolControl(ctx, 'normalize', ['normalize']),
      boolControl(ctx, 'rescale_normal', ['rescale_normal'])),
    h('fieldset', { class: 'group' }, h('legend', {}, 'color_material'),
      (() => {
        const box = h('input', { type: 'checkbox', checked: cm !== null, 'data-path': 'color_material' });
        box.addEventListener('change', () => { ctx.restructure(['color_material'],
          box.checked ? fillModel('ColorMaterial', {}) : null); });
        return h('label', { class: 'control bool' }, box, ' glEnable(GL_COLOR_MATERIAL)');
      })(),
      ...(cm === null ? [] : [
        selectControl(ctx, 'face', ['color_material', 'face'], ['front', 'back', 'front_and_back']),
        selectControl(ctx, 'mode', ['color_material', 'mode'],
          ['emission', 'ambient', 'diffuse', 'specular', 'ambient_and_diffuse']),
      ]))));
}

function lightModelPanel(ctx: Context): HTMLElement {
  return remembered('light_model', true, panel('Light model', true,
    rgbaControl(ctx, 'ambient', ['light_model', 'ambient']),
    boolControl(ctx, 'local_viewer', ['light_model', 'local_viewer']),
    boolControl(ctx, 'two_side', ['light_model', 'two_side']),
    selectControl(ctx, 'color_control', ['light_model', 'color_control'], ['single_color', 'separate_specular_color'])));
}

function lightKind(light: FilledScene['lights'][number]): string {
  const kind = light.position[3] === 0 ? 'directional' : 'point';
  return light.spot_cutoff !== 180 ? `${kind}, spot` : kind;
}

function lightPanel(ctx: Context, scene: FilledScene, i: number): HTMLElement {
  const light = scene.lights[i];
  if (light === undefined) throw new Error('no such light');
  const p = (field: string): Path => ['lights', i, field];
  const spotOn = light.spot_cutoff !== 180;
  const cutoff = spotOn
    ? numberControl(ctx, 'spot_cutoff', p('spot_cutoff'), { min: 0, max: 90, step: 0.5, hint: '°' })
    : h('div', { class: 'control' }, h('label', {}, 'spot_cutoff'), h('span', {}, '180 (no cone)'));
  const spotBox = h('input', { type: 'checkbox', checked: spotOn, 'data-path': `lights.${i}.spot` });
  spotBox.addEventListener('change', () => { ctx.restructure(p('spot_cutoff'), spotBox.checked ? 45 : 180); });
  const body = h('div', {},
    boolControl(ctx, 'enabled', p('enabled')),
    rgbaControl(ctx, 'ambient', p('ambient')),
    rgbaControl(ctx, 'diffuse', p('diffuse')),
    rgbaControl(ctx, 'specular', p('specular')),
    vectorControl(ctx, 'position (w = 0: directional)', p('position'), XYZW, WIDE),
    vectorControl(ctx, 'spot_direction', p('spot_direction'), XYZ, { min: -1, max: 1, step: 0.01 }),
    h('label', { class: 'control bool' }, spotBox, ' spot light (cutoff below 180)'),
    cutoff,
    numberControl(ctx, 'spot_exponent', p('spot_exponent'), { min: 0, max: 128, step: 0.5 }),
    numberControl(ctx, 'constant_attenuation', p('constant_attenuation'), { min: 0, max: 4, step: 0.01 }),
    numberControl(ctx, 'linear_attenuation', p('linear_attenuation'), { min: 0, max: 2, step: 0.01 }),
    numberControl(ctx, 'quadratic_attenuation', p('quadratic_attenuation'), { min: 0, max: 2, step: 0.01 }),
    selectControl(ctx, 'frame', p('frame'), ['world', 'eye', 'model'], (picked) => {
      const now = ctx.get(['lights', i]) as FilledScene['lights'][number];
      ctx.restructure(['lights', i], { ...now, frame: picked, transform: picked === 'model' ? now.transform : [] });
    }),
    light.frame === 'model' ? transformEditor(ctx, 'transform (glTranslate / glRotate before glLight)', p('transform'))
      : null);
  return remembered(`light${i}`, i === 0, panel(`GL_LIGHT${i}: ${light.enabled ? lightKind(light) : 'off'}`, i === 0, body));
}

/** The lights as they are now: handlers build on these, never on the scene the panels were built from. */
function lightsNow(ctx: Context): FilledScene['lights'] {
  return ctx.get(['lights']) as FilledScene['lights'];
}

function lightsPanel(ctx: Context, scene: FilledScene): HTMLElement {
  const n = scene.lights.length;
  const add = button(`+ GL_LIGHT${n}`, () => {
    const white = n === 0 ? [1, 1, 1, 1] : [0, 0, 0, 1];
    ctx.restructure(['lights'], [...lightsNow(ctx), { ...fillModel('Light', {}), diffuse: white, specular: white }]);
  }, { disabled: n >= 8 });
  const remove = button(`− GL_LIGHT${n - 1}`, () => { ctx.restructure(['lights'], lightsNow(ctx).slice(0, -1)); },
    { disabled: n === 0 });
  return remembered('lights', true, panel(`Lights (${n} of 8)`, true,
    ...scene.lights.map((_, i) => lightPanel(ctx, scene, i)), h('div', { class: 'add' }, add, remove)));
}

const MESH_KINDS = ['sphere', 'cube', 'plane', 'torus', 'asset', 'inline'] as const;
const MESH_MODELS: Record<string, string> = { sphere: 'SphereMesh', cube: 'CubeMesh', plane: 'PlaneMesh',
  torus: 'TorusMesh' };

function meshEditor(ctx: Context, scene: FilledScene, k: number): HTMLElement {
  const mesh = scene.objects[k]?.mesh;
  if (mesh === undefined) throw new Error('no such object');
  const kind = 'primitive' in mesh ? mesh.primitive : 'asset' in mesh ? 'asset' : 'inline';
  const path: Path = ['objects', k, 'mesh'];
  const box = h('fieldset', { class: 'group' }, h('legend', {}, 'mesh'),
    selectControl(ctx, 'kind', [...path, '__kind'], MESH_KINDS, (picked) => {
      if (picked === 'inline') {
        ctx.restructure(path, { positions: [[-1, -1, 0], [1, -1, 0], [0, 1, 0]], normals: [[0, 0, 1], [0, 0, 1], [0, 0, 1]],
          indices: [[0, 1, 2]], colors: null });
      } else if (picked === 'asset') {
        ctx.restructure(path, { asset: 'teapot' });
      } else {
        ctx.restructure(path, fillModel(MESH_MODELS[picked] as string, { primitive: picked }));
      }
    }));
  (box.querySelector('select') as HTMLSelectElement).value = kind;
  const n = (label: string, field: string, o: { integer?: boolean; min: number; max: number }): HTMLElement =>
    numberControl(ctx, label, [...path, field], { ...o, slider: false, step: o.integer === true ? 1 : 0.05 });
  if (kind === 'sphere') {
    box.append(n('radius', 'radius', { min: 0, max: 10 }), n('slices', 'slices', { integer: true, min: 3, max: 512 }),
      n('stacks', 'stacks', { integer: true, min: 2, max: 512 }));
  } else if (kind === 'cube') {
    box.append(n('size', 'size', { min: 0, max: 10 }));
  } else if (kind === 'plane') {
    box.append(n('width', 'width', { min: 0, max: 20 }), n('depth', 'depth', { min: 0, max: 20 }),
      n('nx', 'nx', { integer: true, min: 1, max: 1024 }), n('nz', 'nz', { integer: true, min: 1, max: 1024 }));
  } else if (kind === 'torus') {
    box.append(n('major_radius', 'major_radius', { min: 0, max: 10 }), n('minor_radius', 'minor_radius', { min: 0, max: 10 }),
      n('sides', 'sides', { integer: true, min: 3, max: 512 }), n('rings', 'rings', { integer: true, min: 3, max: 512 }));
  } else if (kind === 'asset') {
    box.append(textControl(ctx, 'asset', [...path, 'asset'], true));
  } else if ('positions' in mesh) {
    box.append(h('p', { class: 'hint' }, `inline: ${mesh.positions.length} vertices, ${mesh.indices.length} triangles`
      + `${mesh.colors !== null ? ', vertex colors' : ''} (edit them in the scene JSON)`));
  }
  return box;
}

function materialEditor(ctx: Context, scene: FilledScene, k: number): HTMLElement {
  const material = scene.objects[k]?.material;
  if (material === undefined) throw new Error('no such object');
  const path: Path = ['objects', k, 'material'];
  const back = material.back;
  const backBox = h('input', { type: 'checkbox', checked: back !== null, 'data-path': `objects.${k}.material.back` });
  backBox.addEventListener('change', () => { ctx.restructure([...path, 'back'],
    backBox.checked ? fillModel('MaterialBack', {}) : null); });
  const backFields: HTMLElement[] = [];
  if (back !== null) {
    for (const field of ['ambient', 'diffuse', 'specular', 'emission', 'shininess'] as const) {
      const value = back[field];
      const override = h('input', { type: 'checkbox', checked: value !== null, 'data-path': `objects.${k}.material.back.${field}.override` });
      override.addEventListener('change', () => { ctx.restructure([...path, 'back', field],
        override.checked ? ctx.get([...path, field]) : null); });
      const fieldPath = [...path, 'back', field];
      backFields.push(h('div', { class: 'override' }, h('label', { class: 'control bool' }, override, ` back ${field}`),
        value === null ? null : field === 'shininess'
          ? numberControl(ctx, 'shininess', fieldPath, { min: 0, max: 128, step: 0.5 })
          : rgbaControl(ctx, field, fieldPath)));
    }
  }
  return h('fieldset', { class: 'group' }, h('legend', {}, 'material (GL_FRONT_AND_BACK)'),
    rgbaControl(ctx, 'ambient', [...path, 'ambient']),
    rgbaControl(ctx, 'diffuse', [...path, 'diffuse']),
    rgbaControl(ctx, 'specular', [...path, 'specular']),
    rgbaControl(ctx, 'emission', [...path, 'emission']),
    numberControl(ctx, 'shininess', [...path, 'shininess'], { min: 0, max: 128, step: 0.5 }),
    h('label', { class: 'control bool' }, backBox, ' a different back material (GL_BACK)'),
    ...backFields);
}

function objectPanel(ctx: Context, scene: FilledScene, k: number): HTMLElement {
  const obj = scene.objects[k];
  if (obj === undefined) throw new Error('no such object');
  const title = obj.name || ('primitive' in obj.mesh ? obj.mesh.primitive : 'asset' in obj.mesh ? obj.mesh.asset : 'inline mesh');
  return remembered(`object${k}`, k === 0, panel(`objects[${k}]: ${title}`, k === 0,
    textControl(ctx, 'name', ['objects', k, 'name'], true),
    boolControl(ctx, 'visible', ['objects', k, 'visible']),
    rgbaControl(ctx, 'color (glColor)', ['objects', k, 'color']),
    meshEditor(ctx, scene, k),
    transformEditor(ctx, 'transform', ['objects', k, 'transform']),
    materialEditor(ctx, scene, k),
    h('div', { class: 'add' },
      button('remove object', () => { ctx.restructure(['objects'], objectsNow(ctx).filter((_, i) => i !== k)); }))));
}

/** The objects as they are now (see lightsNow). */
function objectsNow(ctx: Context): FilledScene['objects'] {
  return ctx.get(['objects']) as FilledScene['objects'];
}

function objectsPanel(ctx: Context, scene: FilledScene): HTMLElement {
  const add = button('+ object', () => { ctx.restructure(['objects'], [...objectsNow(ctx),
    fillModel('SceneObject', { mesh: { primitive: 'sphere' } })]); });
  return remembered('objects', true, panel(`Objects (${scene.objects.length})`, true,
    ...scene.objects.map((_, k) => objectPanel(ctx, scene, k)), h('div', { class: 'add' }, add)));
}

/** All panels for `scene`, replacing what `root` held. */
export function buildPanels(root: HTMLElement, ctx: Context, scene: FilledScene): void {
  root.replaceChildren(scenePanel(ctx, scene), lightModelPanel(ctx), lightsPanel(ctx, scene), objectsPanel(ctx, scene));
}
