/**
 * The student's editing session: the current scene (the lab's), every change of it as an undo
 * step, the scene as it was opened ("Reset scene", Home), the preset it came from, and what is
 * selected. Every change goes through `editor.set` (a control, an orbit) or `open` (a whole scene),
 * so that each is validated, drawn, shown and undoable; the page is told through `SessionView`.
 */
import type { FilledScene, SceneError } from '../scene';
import { sameValue, type Editor, type ViewState } from './controls/form';
import { getAt, setAt, type Path } from './dom';
import { glName } from './fields';
import { History } from './history';
import type { Lab } from './lab';
import type { Preset } from './presets';

/** What the page does for the session. */
export interface SessionView {
  /**
   * Show `scene` everywhere. `external`: it did not come from a control, so even a box being
   * typed in shows it.
   */
  showScene(scene: FilledScene, external: boolean): void;
  /** the selection changed (the scene did not) */
  showSelection(): void;
  /** what undo and redo would do now (null: nothing) */
  showHistory(undo: string | null, redo: string | null): void;
  /** the preset the scene comes from changed (its lesson text, the address's `?preset=`) */
  showPreset(preset: Preset | null): void;
  /** the student points at the control of `path` (or leaves it) */
  point(path: Path | null, by: 'hover' | 'focus'): void;
}

/**
 * What an undo step brings back: the scene, and what came with it when it was opened: the preset
 * it came from and the scene "Reset scene" and Home go back to.
 */
interface Snapshot {
  scene: FilledScene;
  preset: Preset | null;
  opened: FilledScene;
}

export class Session {
  readonly view: ViewState = { light: 0, object: 0, side: 'front' };
  readonly editor: Editor;
  /** the scene as it was last opened: what "Reset scene" and the Home key go back to */
  private openedScene: FilledScene;
  /** the preset the scene came from: kept while the student changes it, dropped when another opens */
  private currentPreset: Preset | null = null;
  private readonly history = new History<Snapshot>();
  /** whether the change being shown came from a control (which keeps what is typed in it) */
  private fromControl = false;

  constructor(readonly lab: Lab, private readonly page: SessionView) {
    this.openedScene = lab.scene;
    lab.onSceneLoaded(() => { Object.assign(this.view, { light: 0, object: 0, side: 'front' }); });
    lab.onSceneChanged((scene) => {
      this.clampView(scene);
      page.showScene(scene, !this.fromControl);
    });
    this.editor = {
      scene: () => lab.scene,
      set: (path, value, gesture, select) => this.set(path, value, gesture, select),
      end: (gesture) => { this.history.end(gesture); },
      point: (path, by) => { page.point(path, by); },
      view: this.view,
      select: (patch) => {
        Object.assign(this.view, patch);
        this.clampView(lab.scene);
        page.showSelection();
      },
    };
  }

  get scene(): FilledScene {
    return this.lab.scene;
  }

  get opened(): FilledScene {
    return this.openedScene;
  }

  get preset(): Preset | null {
    return this.currentPreset;
  }

  private snapshot(): Snapshot {
    return { scene: this.lab.scene, preset: this.currentPreset, opened: this.openedScene };
  }

  /** Keep the selection on something that exists. */
  private clampView(scene: FilledScene): void {
    this.view.light = Math.max(0, Math.min(this.view.light, scene.lights.length - 1));
    this.view.object = Math.max(0, Math.min(this.view.object, scene.objects.length - 1));
  }

  private showHistory(): void {
    this.page.showHistory(this.history.nextUndo(), this.history.nextRedo());
  }

  /** See `Editor.set`. */
  private set(path: Path, value: unknown, gesture: string | null, select?: Partial<ViewState>): SceneError | null {
    const before = this.lab.scene;
    if (sameValue(getAt(before, path), value)) {  // nothing changes: no frame, no undo step
      if (select !== undefined) this.editor.select(select);
      return null;
    }
    if (select !== undefined) Object.assign(this.view, select);
    const at = this.snapshot();
    this.fromControl = true;
    let err: SceneError | null;
    try {
      err = this.lab.apply(setAt(before, path, value));
    } finally {
      this.fromControl = false;
    }
    if (err !== null) return err;
    this.history.record(at, path.length > 0 ? glName(path) : 'scene', gesture);
    this.showHistory();
    return null;
  }

  /**
   * Open a whole scene (`data`, decoded JSON): validated, its meshes fetched, drawn; it becomes
   * one undo step and the scene "Reset scene" goes back to. `preset`: the preset it comes from
   * (null: none; left out: the current one stays). `first`: the page's first scene (nothing to
   * undo to). Rejects with the scene's error, changing nothing.
   */
  async open(data: unknown, preset?: Preset | null, first = false): Promise<FilledScene> {
    const at = this.snapshot();
    const scene = await this.lab.load(data);
    if (preset !== undefined && preset !== this.currentPreset) {
      this.currentPreset = preset;
      this.page.showPreset(preset);
    }
    if (!first) this.history.record(at, 'open a scene', null);
    this.openedScene = scene;
    this.showHistory();
    this.page.showScene(scene, true);
    return scene;
  }

  /** Go back (or forward) to a step: its scene, and the preset and opened scene that came with it. */
  private restore(step: Snapshot): SceneError | null {
    const presetChanged = step.preset !== this.currentPreset;
    this.currentPreset = step.preset;
    this.openedScene = step.opened;
    const err = this.lab.apply(step.scene);
    if (presetChanged) this.page.showPreset(this.currentPreset);
    this.showHistory();
    return err;
  }

  /** Undo the last step; what it was, or null when there was none. */
  undo(): { label: string; err: SceneError | null } | null {
    const step = this.history.undo(this.snapshot());
    return step === null ? null : { label: step.label, err: this.restore(step.state) };
  }

  redo(): { label: string; err: SceneError | null } | null {
    const step = this.history.redo(this.snapshot());
    return step === null ? null : { label: step.label, err: this.restore(step.state) };
  }

  /** Back to the scene as it was opened, as one undo step; false when it is that already. */
  resetScene(): boolean {
    if (sameValue(this.lab.scene, this.openedScene)) return false;
    const at = this.snapshot();
    if (this.lab.apply(this.openedScene) !== null) return false;
    this.history.record(at, 'reset the scene', null);
    this.showHistory();
    return true;
  }
}
