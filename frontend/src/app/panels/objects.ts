/**
 * The objects, in draw order (which matters with GL_DEPTH_TEST off): each can be shown or hidden,
 * moved earlier or later, removed; new ones are added at the end. The selected object's name,
 * glColor, mesh (a primitive with its tessellation, a shipped or uploaded mesh file, or typed
 * triangles) and transform follow.
 */
import { fillModel, type FilledScene, type MeshSpec } from '../../scene';
import { button, getAt, h, idOf, pathKey, type Path } from '../dom';
import { jsonControl, selectControl, textControl } from '../controls/choice';
import { rgbaControl } from '../controls/color';
import { pointable, type Form } from '../controls/form';
import { numberControl } from '../controls/number';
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

/** The upload button of a mesh file: picks a file, uploads it, then `use`s its id. */
export function uploadButton(catalog: MeshCatalog, label: string, use: (id: string) => void, status: HTMLElement): HTMLElement {
  const input = h('input', { type: 'file', accept: MESH_FILE_TYPES, hidden: true, 'data-role': 'mesh-file' });
  const b = button(label, () => { input.click(); }, { 'data-role': 'upload-mesh' });
  input.addEventListener('change', () => {
    const file = input.files?.[0];
    input.value = '';
    if (file === undefined) return;
    status.textContent = `Uploading ${file.name}…`;
    status.classList.remove('bad');
    b.disabled = true;
    catalog.upload(file).then((info) => {
      status.textContent = `${file.name}: ${info.triangle_count.toLocaleString('en')} triangles, uploaded.`;
      use(info.id);
    }, (err: unknown) => {
      status.textContent = `${file.name} was not uploaded: ${err instanceof Error ? err.message : String(err)}`;
      status.classList.add('bad');
    }).finally(() => { b.disabled = false; });
  });
  return h('span', { class: 'upload' }, b, input);
}

function meshEditor(form: Form, scene: FilledScene, k: number, catalog: MeshCatalog): HTMLElement {
  const editor = form.editor;
  const path: Path = ['objects', k, 'mesh'];
  const mesh = scene.objects[k]?.mesh as MeshSpec;
  const kind = meshKindOf(mesh);
  const kindRow = selectControl(form, [...path, 'primitive'], MESH_KINDS, (picked) => {
    editor.set(path, freshMesh(picked as MeshKind), null);
  }, { 'data-role': 'kind', 'data-path': pathKey(path) });
  const select = kindRow.querySelector('select') as HTMLSelectElement;
  MESH_KINDS.forEach((kk, n) => { (select.options[n] as HTMLOptionElement).textContent = MESH_KIND_NAMES[kk]; });
  form.bind((s) => { const m = getAt(s, path) as MeshSpec | undefined; if (m !== undefined) select.value = meshKindOf(m); });
  const box = h('fieldset', { class: 'group mesh' }, h('legend', {}, 'Mesh'), kindRow);
  if (kind in PARAMETERS) {
    for (const field of PARAMETERS[kind] as readonly string[]) box.append(numberControl(form, [...path, field]));
  } else if (kind === 'asset') {
    const name = 'asset' in mesh ? mesh.asset : '';
    const choices = catalog.choices();
    if (!choices.some((c) => c.name === name)) choices.push({ name, label: name });
    const assetRow = selectControl(form, [...path, 'asset'], choices.map((c) => c.name));
    const assetSelect = assetRow.querySelector('select') as HTMLSelectElement;
    choices.forEach((c, n) => { (assetSelect.options[n] as HTMLOptionElement).textContent = c.label; });
    const status = h('p', { class: 'hint upload-status', role: 'status' });
    box.append(assetRow, h('div', { class: 'add' },
      uploadButton(catalog, 'Upload a mesh file (OBJ, STL, PLY, OFF, GLB)…', (id) => {
        editor.set([...path, 'asset'], id, null);
      }, status)), status);
  } else {
    box.append(
      jsonControl(form, [...path, 'positions'], false),
      jsonControl(form, [...path, 'normals'], false),
      jsonControl(form, [...path, 'indices'], false),
      jsonControl(form, [...path, 'colors'], true));
  }
  return box;
}

function objectRow(form: Form, scene: FilledScene, k: number): HTMLElement {
  const editor = form.editor;
  const n = scene.objects.length;
  const selected = editor.view.object === k;
  const visible = h('input', { type: 'checkbox', 'data-path': pathKey(['objects', k, 'visible']),
    'aria-label': `draw objects[${k}]`, id: idOf(['objects', k, 'visible'], 'check') });
  visible.addEventListener('change', () => { editor.set(['objects', k, 'visible'], visible.checked, null); });
  const title = h('span', {});
  form.bind((s) => {
    visible.checked = s.objects[k]?.visible === true;
    title.textContent = `objects[${k}]: ${objectTitle(s, k)}`;
  });
  const move = (to: number): void => {
    const objects = [...editor.scene().objects];
    const [moved] = objects.splice(k, 1);
    if (moved === undefined) return;
    objects.splice(to, 0, moved);
    editor.set(['objects'], objects, null);
    editor.select({ object: to });
  };
  const li = h('li', { class: `object-row${selected ? ' selected' : ''}`, 'data-object': k },
    visible,
    button(title, () => { editor.select({ object: k }); }, { class: 'choose', 'data-role': 'select-object', 'data-object': k,
      'aria-pressed': selected ? 'true' : 'false' }),
    h('span', { class: 'op-tools' },
      button('↑', () => { move(k - 1); }, { disabled: k === 0, 'aria-label': `draw objects[${k}] earlier`, title: 'draw earlier' }),
      button('↓', () => { move(k + 1); }, { disabled: k === n - 1, 'aria-label': `draw objects[${k}] later`, title: 'draw later' }),
      button('✕', () => {
        editor.set(['objects'], editor.scene().objects.filter((_, i) => i !== k), null);
        editor.select({ object: Math.max(0, Math.min(k, n - 2)) });
      }, { 'aria-label': `remove objects[${k}]`, title: 'remove' })));
  pointable(editor, li, ['objects', k, 'visible']);
  return li;
}

function addButtons(form: Form, catalog: MeshCatalog): HTMLElement {
  const editor = form.editor;
  const add = (mesh: MeshSpec, name: string): void => {
    const objects = editor.scene().objects;
    editor.set(['objects'], [...objects, fillModel('SceneObject', { name, mesh })], null);
    editor.select({ object: objects.length });
  };
  const status = h('p', { class: 'hint upload-status', role: 'status' });
  return h('div', {},
    h('div', { class: 'add' },
      ...(['sphere', 'cube', 'plane', 'torus'] as const).map((kind) =>
        button(`+ ${kind}`, () => { add(freshMesh(kind), kind); }, { 'data-role': `add-${kind}` })),
      button('+ teapot', () => { add({ asset: 'teapot' }, 'teapot'); }, { 'data-role': 'add-teapot' }),
      uploadButton(catalog, '+ from a mesh file…', (id) => { add({ asset: id }, 'uploaded mesh'); }, status)),
    status);
}

export function objectsPanel(form: Form, scene: FilledScene, catalog: MeshCatalog): HTMLElement {
  const k = form.editor.view.object;
  const obj = scene.objects[k];
  return h('section', { class: 'section objects', 'aria-labelledby': 'h-objects', 'data-section': 'objects' },
    h('h2', { id: 'h-objects' }, 'Objects', h('span', { class: 'count' }, 'in draw order')),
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
