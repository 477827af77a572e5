/**
 * The objects, in draw order (which matters with GL_DEPTH_TEST off): each can be shown or hidden,
 * moved earlier or later, removed; new ones are added at the end. The selected object's name,
 * glColor, mesh (a primitive with its tessellation, a shipped or uploaded mesh file, or typed
 * triangles) and transform follow.
 */
import { fillModel, formatPath, SceneError, type FilledScene, type InlineMesh, type MeshSpec } from '../../scene';
import { button, getAt, glCode, h, idOf, moved, pathKey, type Path } from '../dom';
import { boolControl, selectControl, textControl } from '../controls/choice';
import { rgbaControl } from '../controls/color';
import { messageLine, pointable, type Editor, type Form } from '../controls/form';
import { numberControl } from '../controls/number';
import { fieldInfo } from '../fields';
import { objectTitle } from './material';
import { transformEditor } from './transform';

/** The mesh files the page can offer, and uploading a new one to the service. */
export interface MeshCatalog {
  /** names (shipped) and ids (uploaded here) to choose from, with what to show for each */
  choices(): { name: string; label: string }[];
  /** upload a mesh file; resolves with its id, or rejects with the service's message */
  upload(file: File): Promise<{ id: string; triangle_count: number }>;
}

type MeshKind = 'sphere' | 'cube' | 'plane' | 'torus' | 'asset' | 'inline';
const MESH_KINDS: readonly MeshKind[] = ['sphere', 'cube', 'plane', 'torus', 'asset', 'inline'];
const MESH_KIND_NAMES: Record<MeshKind, string> = {
  sphere: 'sphere', cube: 'cube', plane: 'plane', torus: 'torus', asset: 'mesh file', inline: 'typed triangles',
};
const MESH_MODELS: Record<string, string> = { sphere: 'SphereMesh', cube: 'CubeMesh', plane: 'PlaneMesh', torus: 'TorusMesh' };
const PARAMETERS: Record<string, readonly string[]> = {
  sphere: ['radius', 'slices', 'stacks'], cube: ['size'], plane: ['width', 'depth', 'nx', 'nz'],
  torus: ['major_radius', 'minor_radius', 'sides', 'rings'],
};
const ARRAYS = ['positions', 'normals', 'indices', 'colors'] as const;
export const MESH_FILE_TYPES = '.obj,.stl,.ply,.off,.glb';

export function meshKindOf(mesh: MeshSpec): MeshKind {
  return 'primitive' in mesh ? mesh.primitive : 'asset' in mesh ? 'asset' : 'inline';
}

/** A mesh of `kind` with the format's defaults (a triangle for typed triangles, the teapot for a file). */
export function freshMesh(kind: MeshKind): MeshSpec {
  if (kind === 'inline') {
    return { positions: [[-1, -1, 0], [1, -1, 0], [0, 1, 0]], normals: [[0, 0, 1], [0, 0, 1], [0, 0, 1]],
      indices: [[0, 1, 2]], colors: null };
  }
  if (kind === 'asset') return { asset: 'teapot' };
  return fillModel(MESH_MODELS[kind] as string, { primitive: kind }) as MeshSpec;
}

/** Add an object drawing `mesh` at the end of the draw order, and select it. */
export function addObject(editor: Editor, mesh: MeshSpec, name: string): SceneError | null {
  const objects = editor.scene().objects;
  return editor.set(['objects'], [...objects, fillModel('SceneObject', { name, mesh })], null, { object: objects.length });
}

/**
 * The upload button of a mesh file: picks a file, uploads it, then `use`s its id; `use` returns
 * the error of using it (null: used), which the status line shows as the service's would be.
 */
export function uploadButton(catalog: MeshCatalog, label: string, key: string,
  use: (id: string) => SceneError | string | null, status: HTMLElement): HTMLElement {
  const input = h('input', { type: 'file', accept: MESH_FILE_TYPES, hidden: true, 'data-role': 'mesh-file' });
  const b = button(label, () => { input.click(); }, { 'data-role': 'upload-mesh', 'data-key': key });
  input.addEventListener('change', () => {
    const file = input.files?.[0];
    input.value = '';
    if (file === undefined) return;
    status.textContent = `Uploading ${file.name}…`;
    status.classList.remove('bad');
    b.disabled = true;
    catalog.upload(file).then((info) => {
      const refused = use(info.id);
      if (refused === null) {
        status.textContent = `${file.name}: ${info.triangle_count.toLocaleString('en')} triangles, uploaded.`;
      } else {
        status.textContent = `${file.name} was uploaded but not used: ${typeof refused === 'string' ? refused : refused.message}`;
        status.classList.add('bad');
      }
    }, (err: unknown) => {
      status.textContent = `${file.name} was not uploaded: ${err instanceof Error ? err.message : String(err)}`;
      status.classList.add('bad');
    }).finally(() => { b.disabled = false; });
  });
  return h('span', { class: 'upload' }, b, input);
}

/**
 * Typed triangles: the four arrays as JSON, behind a disclosure (a large mesh takes a while to
 * write out, so it is written only when opened). A change of any box applies all four together,
 * so that a vertex can be added to positions and normals alike; an error is shown under the box
 * it is about, and the boxes keep what was typed until it is valid.
 */
function inlineMeshEditor(form: Form, path: Path): HTMLElement {
  const editor = form.editor;
  const mesh = form.get(path) as InlineMesh;
  const boxes = ARRAYS.map((field) => {
    const at = [...path, field];
    const info = fieldInfo(at);
    const input = h('textarea', { 'data-path': pathKey(at), id: idOf(at, 'json'), rows: 3, spellcheck: 'false',
      class: 'json-array', 'aria-describedby': idOf(at, 'msg') });
    const line = h('div', { class: 'ctl json', 'data-field': pathKey(at) },
      h('label', { class: 'name', for: input.id }, glCode(info?.gl ?? field), h('span', { class: 'what' }, info?.label ?? '')),
      input);
    const message = messageLine(at, line);
    line.append(message.el);
    pointable(editor, line, at);
    return { field, at, input, line, report: message.report };
  });
  const summary = h('summary', {}, `Edit the arrays (${mesh.positions.length.toLocaleString('en')} vertices, `
    + `${mesh.indices.length.toLocaleString('en')} triangles${mesh.colors !== null ? ', with colors' : ''})`);
  const details = h('details', { class: 'inline-arrays' }, summary, ...boxes.map((b) => b.line));
  /** typed into since the arrays were last written out */
  const dirty = new Set<string>();
  /**
   * Write the arrays out (while open, or `opening`); `keepTyped`: leave alone a box typed into since,
   * or being typed into (it has the focus).
   */
  const write = (scene: FilledScene, keepTyped: boolean, opening = false): void => {
    if (!details.open && !opening) return;
    const m = getAt(scene, path) as InlineMesh | undefined;
    if (m === undefined || !('positions' in m)) return;
    for (const b of boxes) {
      if (keepTyped && (dirty.has(b.field) || b.input === document.activeElement)) continue;
      const v = m[b.field];
      b.input.value = v === null ? '' : JSON.stringify(v);
      if (!keepTyped) b.report(null);  // opening the box does not take back a message about what is typed
      dirty.delete(b.field);
    }
  };
  for (const b of boxes) b.input.addEventListener('input', () => { dirty.add(b.field); });
  // Written out as the disclosure opens: its summary's click (mouse, Enter or Space) comes before it
  // opens, so a box has its arrays before it can be typed into. `toggle` comes later, maybe after
  // typing has begun (a box written then would put the caret after its arrays, and what is typed
  // would be added to them), so it writes only the boxes not being typed into (another way of
  // opening it: a script's details.open).
  summary.addEventListener('click', () => { if (!details.open) write(editor.scene(), true, true); });
  details.addEventListener('toggle', () => { write(editor.scene(), true); });
  const apply = (): void => {
    // a box not typed into holds what the scene has (it may not even be written out yet)
    const now = getAt(editor.scene(), path) as InlineMesh;
    const next: Record<string, unknown> = {};
    for (const b of boxes) {
      const text = b.input.value.trim();
      if (!dirty.has(b.field)) {
        next[b.field] = now[b.field];
        continue;
      }
      if (text === '' && b.field === 'colors') {
        next[b.field] = null;
        continue;
      }
      try {
        next[b.field] = JSON.parse(text) as unknown;
      } catch (err) {
        for (const other of boxes) other.report(null);
        b.report(new SceneError(formatPath(b.at), `not valid JSON (${err instanceof Error ? err.message : String(err)})`));
        return;
      }
    }
    const err = editor.set(path, next, null);
    for (const b of boxes) {
      const mine = err !== null && (err.path === formatPath(b.at) || err.path.startsWith(`${formatPath(b.at)}[`));
      b.report(mine ? err : null);
    }
    if (err !== null && !boxes.some((b) => b.line.classList.contains('invalid'))) boxes[0]?.report(err);
  };
  for (const b of boxes) b.input.addEventListener('change', apply);
  let shown: unknown = null;
  form.bind((scene, external) => {
    const m = getAt(scene, path);
    if (m === shown) return;
    shown = m;
    if (external || !boxes.some((b) => b.input === document.activeElement)) write(scene, false);
  });
  return details;
}

function meshEditor(form: Form, scene: FilledScene, k: number, catalog: MeshCatalog): HTMLElement {
  const editor = form.editor;
  const path: Path = ['objects', k, 'mesh'];
  const mesh = scene.objects[k]?.mesh as MeshSpec;
  const kind = meshKindOf(mesh);
  const kindRow = selectControl(form, [...path, 'primitive'], MESH_KINDS, {
    labels: MESH_KINDS.map((kk) => MESH_KIND_NAMES[kk]),
    onPick: (picked) => { editor.set(path, freshMesh(picked as MeshKind), null); },
    attrs: { 'data-role': 'kind', 'data-path': pathKey(path) },
  });
  const select = kindRow.querySelector('select') as HTMLSelectElement;
  form.bind((s) => { const m = getAt(s, path) as MeshSpec | undefined; if (m !== undefined) select.value = meshKindOf(m); });
  const box = h('fieldset', { class: 'group mesh' }, h('legend', {}, 'Mesh'), kindRow);
  if (kind in PARAMETERS) {
    for (const field of PARAMETERS[kind] as readonly string[]) box.append(numberControl(form, [...path, field]));
  } else if (kind === 'asset') {
    const name = 'asset' in mesh ? mesh.asset : '';
    const choices = catalog.choices();
    if (!choices.some((c) => c.name === name)) choices.push({ name, label: name });
    const status = h('p', { class: 'hint upload-status', role: 'status' });
    box.append(
      selectControl(form, [...path, 'asset'], choices.map((c) => c.name), { labels: choices.map((c) => c.label) }),
      h('div', { class: 'add' }, uploadButton(catalog, 'Upload a mesh file (OBJ, STL, PLY, OFF, GLB)…', `upload-${k}`, (id) => {
        // the object may have moved, or changed its mesh, while the file was on its way
        const at = editor.scene().objects.findIndex((o) => o.mesh === mesh);
        if (at < 0) return 'its object changed while it was uploading: pick it from the menu above';
        return editor.set(['objects', at, 'mesh', 'asset'], id, null, { object: at });
      }, status)), status);
  } else {
    box.append(inlineMeshEditor(form, path));
  }
  return box;
}

function objectRow(form: Form, scene: FilledScene, k: number): HTMLElement {
  const editor = form.editor;
  const n = scene.objects.length;
  const selected = editor.view.object === k;
  const title = h('span', {});
  form.bind((s) => { title.textContent = `objects[${k}]: ${objectTitle(s, k)}`; });
  const move = (to: number): void => {
    const sel = editor.view.object;
    const follow = sel === k ? to : sel === to ? k : sel;  // the selection stays on the object it was on
    editor.set(['objects'], moved(editor.scene().objects, k, to), null, { object: follow });
  };
  const visible = boolControl(form, ['objects', k, 'visible'], { text: '' });
  visible.classList.add('compact');
  const li = h('li', { class: `object-row${selected ? ' selected' : ''}`, 'data-object': k },
    visible,
    button(title, () => { editor.select({ object: k }); }, { class: 'choose', 'data-role': 'select-object', 'data-object': k,
      'aria-pressed': selected ? 'true' : 'false', 'data-key': `select-object-${k}` }),
    h('span', { class: 'op-tools' },
      button('↑', () => { move(k - 1); }, { disabled: k === 0, 'aria-label': `draw objects[${k}] earlier`, title: 'draw earlier',
        'data-key': `object-${k}-up` }),
      button('↓', () => { move(k + 1); }, { disabled: k === n - 1, 'aria-label': `draw objects[${k}] later`, title: 'draw later',
        'data-key': `object-${k}-down` }),
      button('✕', () => {
        const sel = editor.view.object;
        const follow = sel > k ? sel - 1 : sel === k ? Math.min(k, n - 2) : sel;
        editor.set(['objects'], editor.scene().objects.filter((_, i) => i !== k), null, { object: Math.max(0, follow) });
      }, { 'aria-label': `remove objects[${k}]`, title: 'remove', 'data-key': `object-${k}-remove` })));
  return li;
}

function addButtons(form: Form, catalog: MeshCatalog): HTMLElement {
  const editor = form.editor;
  const status = h('p', { class: 'hint upload-status', role: 'status' });
  return h('div', {},
    h('div', { class: 'add' },
      ...(['sphere', 'cube', 'plane', 'torus'] as const).map((kind) =>
        button(`+ ${kind}`, () => { addObject(editor, freshMesh(kind), kind); }, { 'data-role': `add-${kind}`, 'data-key': `add-${kind}` })),
      button('+ teapot', () => { addObject(editor, { asset: 'teapot' }, 'teapot'); }, { 'data-role': 'add-teapot', 'data-key': 'add-teapot' }),
      uploadButton(catalog, '+ from a mesh file…', 'add-upload', (id) => addObject(editor, { asset: id }, 'uploaded mesh'), status)),
    status);
}

export function objectsPanel(form: Form, scene: FilledScene, catalog: MeshCatalog): HTMLElement {
  const k = form.editor.view.object;
  const obj = scene.objects[k];
  return h('section', { class: 'section objects', 'aria-labelledby': 'h-objects', 'data-section': 'objects' },
    h('h2', { id: 'h-objects', tabindex: -1 }, 'Objects', h('span', { class: 'count' }, 'in draw order')),
    scene.objects.length === 0 ? h('p', { class: 'hint' }, 'No objects: add one.')
      : h('ol', { class: 'object-list' }, ...scene.objects.map((_, n) => objectRow(form, scene, n))),
    addButtons(form, catalog),
    obj === undefined ? null : h('div', { class: 'object-editor', 'data-object': k },
      h('h3', {}, `objects[${k}]`),
      textControl(form, ['objects', k, 'name']),
      rgbaControl(form, ['objects', k, 'color']),
      meshEditor(form, scene, k, catalog),
      transformEditor(form, ['objects', k, 'transform'], `objects[${k}]'s transform (modelview = view × these)`)));
}
