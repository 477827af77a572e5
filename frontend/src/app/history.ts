/**
 * Undo and redo over whole states (a scene and what came with it), one step per gesture.
 *
 * A gesture is whatever a student does in one go: a whole slider drag, the typing in one box until
 * it is left, one orbit drag, a burst of wheel turns, one click. Every change carries the token of
 * its gesture; changes with the token of the gesture still open fold into the step that gesture
 * began, so undo takes back the whole drag. Scenes are immutable values (a change copies only the
 * containers along its path), so keeping many of them is cheap.
 */

export interface Step<S> {
  /** what the step goes back (or forward) to */
  state: S;
  /** what the step did, in words ("GL_SPOT_CUTOFF", "orbit", "open a scene") */
  label: string;
}

export class History<S> {
  private past: Step<S>[] = [];
  private future: Step<S>[] = [];
  private open: string | null = null;

  constructor(private readonly limit = 500) {}

  /**
   * `before` is about to be replaced by a change of gesture `gesture` (null: a gesture of its
   * own). The first change of a gesture makes a step; the next ones of the same gesture fold into it.
   */
  record(before: S, label: string, gesture: string | null): void {
    if (gesture !== null && gesture === this.open) return;
    this.past.push({ state: before, label });
    if (this.past.length > this.limit) this.past.shift();
    this.future = [];
    this.open = gesture;
  }

  /** The gesture is over: its next change (if any) makes a new step. */
  end(gesture: string): void {
    if (this.open === gesture) this.open = null;
  }

  /** The state to go back to from `current`, or null when there is none. */
  undo(current: S): Step<S> | null {
    this.open = null;
    const step = this.past.pop();
    if (step === undefined) return null;
    this.future.push({ state: current, label: step.label });
    return step;
  }

  /** The state to go forward to from `current`, or null when there is none. */
  redo(current: S): Step<S> | null {
    this.open = null;
    const step = this.future.pop();
    if (step === undefined) return null;
    this.past.push({ state: current, label: step.label });
    return step;
  }

  /** What undo would take back, or null. */
  nextUndo(): string | null {
    return this.past.at(-1)?.label ?? null;
  }

  /** What redo would bring back, or null. */
  nextRedo(): string | null {
    return this.future.at(-1)?.label ?? null;
  }
}
