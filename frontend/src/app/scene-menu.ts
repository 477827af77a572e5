/**
 * The scenes menu: a dialog with the gallery of the lessons shipped with the lab and the
 * instructors' presets (gallery.ts: thumbnails, tags, a search), plus opening a scene file from
 * this computer. Picking one closes the dialog; the page opens it. Escape or the backdrop close it
 * too, and the focus goes back to what opened it.
 */
import { button, h } from './dom';
import { gallery } from './gallery';
import { InstructorApi, type PresetRecord } from './instructor';

export interface SceneMenu {
  /** open the dialog (the list is fetched the first time, after a failure and after `refresh`) */
  show(): void;
  /** the presets, once listed */
  presets(): PresetRecord[];
  /** the presets changed (an instructor wrote one): list them again, at once if the dialog is open */
  refresh(): void;
}

export function sceneMenu(dialog: HTMLDialogElement, open: (slug: string) => void, openFile: () => void,
  api = new InstructorApi()): SceneMenu {
  let listed: PresetRecord[] = [];
  let unavailable: string | null = null;
  let state: 'none' | 'loading' | 'done' | 'failed' = 'none';
  let opener: HTMLElement | null = null;
  /** bumped by `refresh`: a list that was asked for before is out of date when it comes */
  let generation = 0;
  // on a touch screen a focused search box would bring the keyboard up over the gallery
  const focusSearch = (): void => {
    if (!window.matchMedia('(pointer: coarse)').matches) body.querySelector<HTMLInputElement>('#gallery-search')?.focus();
  };
  const body = h('div', { class: 'menu-body' });
  const close = button('Close', () => { dialog.close(); }, { class: 'close', 'data-role': 'close' });
  dialog.replaceChildren(
    h('div', { class: 'menu-head' }, h('h2', { id: 'scenes-title' }, 'Open a scene'), close),
    body,
    h('section', { class: 'menu-section' }, h('h3', {}, 'From this computer'),
      h('p', {}, button('Open a scene file (.json)…', () => { dialog.close(); openFile(); }, { 'data-role': 'open-file' }),
        ' or drop a scene file, or a mesh file, anywhere on the page.')));
  dialog.setAttribute('aria-labelledby', 'scenes-title');
  dialog.addEventListener('click', (event) => { if (event.target === dialog) dialog.close(); });  // the backdrop
  dialog.addEventListener('keydown', (event) => {
    // a search box takes Escape to clear itself: here it closes the dialog, as everywhere else in it
    if (event.key === 'Escape' && event.target instanceof HTMLInputElement && event.target.type === 'search') {
      event.preventDefault();
      dialog.close();
    }
  });
  dialog.addEventListener('close', () => {
    // each time the gallery opens it shows every scene: a search left over would hide the one looked for
    const search = body.querySelector<HTMLInputElement>('#gallery-search');
    if (search !== null && search.value !== '') {
      search.value = '';
      search.dispatchEvent(new Event('input'));
    }
    if (opener?.isConnected === true) opener.focus();
    opener = null;
  });

  const pick = (slug: string): void => {
    dialog.close();
    open(slug);
  };

  function render(): void {
    if (state === 'loading') {
      body.replaceChildren(h('p', { class: 'hint', role: 'status' }, 'Asking the lab for its lessons and presets…'));
      return;
    }
    if (state !== 'done') return;
    body.replaceChildren(gallery(listed, pick, unavailable).el);
    if (dialog.open) focusSearch();
  }

  async function load(): Promise<void> {
    state = 'loading';
    render();
    const asked = generation;
    try {
      ({ presets: listed, unavailable } = await api.listing());
      state = 'done';
      render();
      if (asked !== generation) void load();
    } catch (err) {
      state = 'failed';
      body.replaceChildren(h('p', { class: 'error', role: 'alert' }, 'The lessons and presets cannot be listed: ',
        err instanceof Error ? err.message : String(err), '. Close this and open Scenes… again to retry.'));
    }
  }

  return {
    show() {
      if (!dialog.open) {
        opener = document.activeElement instanceof HTMLElement ? document.activeElement : null;
        dialog.showModal();
      }
      if (state === 'none' || state === 'failed') void load();
      else focusSearch();
    },
    presets: () => listed,
    refresh() {
      generation++;
      if (state === 'loading') return;  // load() asks again when this answer comes
      state = 'none';
      if (dialog.open) void load();
    },
  };
}
