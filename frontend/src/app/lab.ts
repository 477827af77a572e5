/**
 * The lab's state: the current scene (validated, defaults filled in) and the renderer that draws it.
 * Scenes come in whole (`load`: a link, a preset, the automation interface, the JSON editor) or as one
 * changed value (`apply`, from a control): a changed value that keeps every mesh draws with new
 * uniforms only. Frames are drawn on the next animation frame, at most one per frame.
 */
import { parseScene, SceneError, validateScene, type FilledScene } from '../scene';
import { Renderer } from '../gl/renderer';

type Listener = (scene: FilledScene) => void;

export class Lab {
  private current: FilledScene;
  private pendingFrame = 0;
  private frameWaiters: (() => void)[] = [];
  private loads: Promise<unknown> = Promise.resolve();
  private readonly listeners: Listener[] = [];
  private readonly changeListeners: Listener[] = [];

  constructor(readonly renderer: Renderer, initial: FilledScene) {
    this.current = initial;
  }

  get scene(): FilledScene {
    return this.current;
  }

  /** Call `listener` with each new whole scene (not for single changed values). */
  onSceneLoaded(listener: Listener): void {
    this.listeners.push(listener);
  }

  /** Call `listener` with every new current scene: whole scenes and single changed values alike. */
  onSceneChanged(listener: Listener): void {
    this.changeListeners.push(listener);
  }

  /**
   * Validate `data`, fetch and upload its meshes, make it current and resolve once a frame of it is
   * drawn. A bad scene rejects with its SceneError and leaves the current scene as it was.
   * Loads run one after another, in call order.
   */
  load(data: unknown): Promise<FilledScene> {
    const run = async (): Promise<FilledScene> => {
      const scene = parseScene(data);
      await this.renderer.prepare(scene);
      this.current = scene;
      for (const l of this.listeners) l(scene);
      for (const l of this.changeListeners) l(scene);
      await this.frame();
      return scene;
    };
    const result = this.loads.then(run, run);
    this.loads = result.catch(() => undefined);
    return result;
  }

  /**
   * Make `next` (the current scene with some values changed, defaults still filled in) current:
   * validated, then drawn on the next frame. Returns the SceneError instead of throwing when it is
   * not valid (a control mid-edit), leaving the current scene on screen.
   */
  apply(next: FilledScene): SceneError | null {
    try {
      validateScene(next);
    } catch (err) {
      if (err instanceof SceneError) return err;
      throw err;
    }
    this.current = next;
    for (const l of this.changeListeners) l(next);
    if (this.renderer.isPrepared(next)) {
      void this.frame();
    } else {
      // a changed mesh: upload it first (uniform-only changes never get here)
      this.loads = this.loads.then(async () => {
        if (this.current !== next) return;
        await this.renderer.prepare(next);
        await this.frame();
      }).catch(() => undefined);
    }
    return null;
  }

  /** A promise of the next frame drawn (of whatever scene is current then). */
  frame(): Promise<void> {
    return new Promise((resolve) => {
      this.frameWaiters.push(resolve);
      if (this.pendingFrame === 0) this.pendingFrame = requestAnimationFrame(() => { this.drawNow(); });
    });
  }

  private drawNow(): void {
    this.pendingFrame = 0;
    const waiters = this.frameWaiters;
    this.frameWaiters = [];
    if (this.renderer.isPrepared(this.current)) this.renderer.draw(this.current);
    for (const w of waiters) w();
  }

  /** Resolves once the loads and mesh uploads asked for so far are done (and their frames drawn). */
  async idle(): Promise<void> {
    await this.loads;
  }

  /** The drawing buffer as a PNG data URL, after any frame that is due. */
  async snapshot(): Promise<string> {
    if (this.pendingFrame !== 0) await this.frame();
    return this.renderer.snapshot();
  }
}
