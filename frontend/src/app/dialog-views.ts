/**
 * The views of a dialog that shows one thing at a time (the instructor's dialog, the exercise author):
 * each view has a title and content, and failures are said on an error line of its own.
 */
import { h } from './dom';

export interface DialogViews {
  /** Show one view: its title, its content; the focus on `focus` (else the title). */
  show: (title: string, view: string, children: (Node | null)[], focus?: HTMLElement | null) => void;
  /** A hidden error line (role alert) for a view to say what failed on. */
  errorLine: () => HTMLParagraphElement;
  /** Say `text` (and `extra`, a button to act on it) on `line`. */
  fail: (line: HTMLElement, text: string, ...extra: Node[]) => void;
}

export function dialogViews(heading: HTMLElement, body: HTMLElement): DialogViews {
  return {
    show: (title, view, children, focus) => {
      heading.textContent = title;
      body.dataset.view = view;
      body.replaceChildren(...children.filter((c): c is Node => c !== null));
      (focus ?? heading).focus();
    },
    errorLine: () => h('p', { class: 'error instructor-error', role: 'alert', hidden: true }),
    fail: (line, text, ...extra) => {
      line.replaceChildren(text, ...extra);
      line.hidden = false;
    },
  };
}
