/**
 * The control panels, lights first: lights, the selected object's material, the pipeline state,
 * objects, camera and image. Built from the scene's structure (how many lights and objects, which
 * mesh kinds and transform ops, which optional parts exist, what is selected); any other change
 * (a value moved, undone, orbited) only updates the controls in place, so a slider being dragged
 * is never rebuilt under the pointer.
 */
import type { FilledScene } from '../../scene';
import { Form, type Editor } from '../controls/form';
import { kindOf } from './transform';
import { cameraPanel } from './camera';
import { lightsPanel } from './lights';
import { materialPanel } from './material';
import { meshKindOf, objectsPanel, type MeshCatalog } from './objects';
import { pipelinePanel } from './pipeline';

export type { MeshCatalog } from './objects';

/** What the panels are built from: a change of it rebuilds them. */
export function structureKey(scene: FilledScene, editor: Editor): string {
  return JSON.stringify({
    view: editor.view,
    lights: scene.lights.map((l) => [l.frame, l.transform.map(kindOf)]),
    objects: scene.objects.map((o) => [meshKindOf(o.mesh), 'asset' in o.mesh ? o.mesh.asset : null,
      o.transform.map(kindOf), o.material.back === null ? null : Object.values(o.material.back).map((v) => v === null)]),
    projection: scene.camera.projection,
    colorMaterial: scene.color_material === null,
  });
}

interface Focus {
  path: string;
  role: string | null;
  type: string | null;
  selection: [number, number] | null;
}

function focusIn(root: HTMLElement): Focus | null {
  const el = document.activeElement;
  if (!(el instanceof HTMLElement) || !root.contains(el)) return null;
  const path = el.dataset.path;
  if (path === undefined) return null;
  const input = el instanceof HTMLInputElement || el instanceof HTMLTextAreaElement ? el : null;
  let selection: [number, number] | null = null;
  try {
    if (input?.selectionStart != null) selection = [input.selectionStart, input.selectionEnd ?? input.selectionStart];
  } catch {
    // number inputs have no selection
  }
  return { path, role: el.dataset.role ?? null, type: el.getAttribute('type'), selection };
}

function restoreFocus(root: HTMLElement, focus: Focus): void {
  const candidates = root.querySelectorAll<HTMLElement>(`[data-path="${CSS.escape(focus.path)}"]`);
  for (const el of candidates) {
    if ((el.dataset.role ?? null) !== focus.role || el.getAttribute('type') !== focus.type) continue;
    el.focus({ preventScroll: true });
    if (focus.selection !== null && (el instanceof HTMLInputElement || el instanceof HTMLTextAreaElement)) {
      try { el.setSelectionRange(...focus.selection); } catch { /* not a text field */ }
    }
    return;
  }
}

export class Panels {
  private form: Form | null = null;
  private key = '';

  constructor(private readonly root: HTMLElement, private readonly editor: Editor,
    private readonly catalog: MeshCatalog) {}

  /** Show `scene`: rebuilt when its structure (or the selection) changed, else updated in place. */
  show(scene: FilledScene, rebuild = false): void {
    const key = structureKey(scene, this.editor);
    if (!rebuild && this.form !== null && key === this.key) {
      this.form.sync(scene);
      return;
    }
    const focus = focusIn(this.root);
    const scroll = this.root.scrollTop;
    const form = new Form(this.editor);
    this.root.replaceChildren(
      lightsPanel(form, scene),
      materialPanel(form, scene),
      pipelinePanel(form, scene),
      objectsPanel(form, scene, this.catalog),
      cameraPanel(form, scene));
    this.form = form;
    this.key = key;
    this.root.scrollTop = scroll;
    if (focus !== null) restoreFocus(this.root, focus);
  }
}
