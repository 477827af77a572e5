/**
 * What the page tells the student besides the controls' own messages: an error above the image
 * (a scene that cannot be opened or drawn, the WebGL context lost), with the bad value's path and a
 * dismiss button, and a short notice of what just happened (saved, copied, undone).
 */
import { SceneError } from '../scene';
import { h } from './dom';

/**
 * Whose error is on show: `scene`, a scene that could not be opened or drawn (gone once one
 * opens); `context`, the WebGL context itself (stays: only a reload helps).
 */
export type ErrorOwner = 'scene' | 'context';

export class Notices {
  private owner: ErrorOwner | null = null;
  private timer = 0;

  /** `resized`: the error box took or gave back room (the image may need to refit). */
  constructor(private readonly errorBox: HTMLElement, private readonly notice: HTMLElement,
    private readonly resized: () => void) {}

  error(owner: ErrorOwner, context: string, err: unknown): void {
    const path = err instanceof SceneError ? err.path : '';
    const message = err instanceof SceneError ? err.detail : err instanceof Error ? err.message : String(err);
    const close = h('button', { type: 'button', class: 'dismiss', 'aria-label': 'dismiss this message' }, '✕');
    close.addEventListener('click', () => { this.clear(); });
    this.errorBox.replaceChildren(h('strong', {}, context),
      h('p', {}, ...(path ? [h('code', { class: 'path' }, path), ': '] : []), message), close);
    this.errorBox.hidden = false;
    this.owner = owner;
    requestAnimationFrame(this.resized);
  }

  /** Take the error away: any (none named), or only one that belongs to one of `owners`. */
  clear(...owners: ErrorOwner[]): void {
    if (this.owner === null || (owners.length > 0 && !owners.includes(this.owner))) return;
    this.errorBox.hidden = true;
    this.errorBox.replaceChildren();
    this.owner = null;
    requestAnimationFrame(this.resized);
  }

  /** A short word of what just happened, gone after a while. */
  tell(text: string): void {
    this.notice.textContent = text;
    this.notice.hidden = false;
    window.clearTimeout(this.timer);
    this.timer = window.setTimeout(() => { this.notice.hidden = true; }, 4000);
  }
}
