/**
 * The scenes menu: a dialog listing the lessons shipped with the lab and the instructors' presets
 * apart, each with its title and the start of its lesson text, plus opening a scene file from
 * this computer. Picking one closes the dialog; the page opens it.
 */
import { button, h } from './dom';
import { listPresets, type PresetSummary } from './presets';

export interface SceneMenu {
  /** open the dialog (the list is fetched the first time, and again after a failure) */
  show(): void;
  /** the presets, once listed */
  presets(): PresetSummary[];
}

/** The first sentence or so of a lesson text. */
function excerpt(text: string, max = 180): string {
  const flat = text.replace(/\s+/g, ' ').trim();
  return flat.length <= max ? flat : `${flat.slice(0, flat.lastIndexOf(' ', max)).trimEnd()}…`;
}

export function sceneMenu(dialog: HTMLDialogElement, open: (slug: string) => void, openFile: () => void): SceneMenu {
  let listed: PresetSummary[] = [];
  let state: 'none' | 'loading' | 'done' | 'failed' = 'none';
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

  const item = (p: PresetSummary): HTMLElement => h('li', {},
    button(h('span', { class: 'item' }, h('strong', {}, p.title),
      p.description !== '' ? h('span', { class: 'excerpt' }, excerpt(p.description)) : null), () => {
      dialog.close();
      open(p.slug);
    }, { 'data-slug': p.slug, 'data-source': p.source }));

  const section = (title: string, empty: string, items: PresetSummary[], source: string): HTMLElement =>
    h('section', { class: 'menu-section', 'data-source': source }, h('h3', {}, `${title} (${items.length})`),
      items.length === 0 ? h('p', { class: 'hint' }, empty) : h('ul', { class: 'menu-list' }, ...items.map(item)));

  function render(): void {
    if (state === 'loading') {
      body.replaceChildren(h('p', { class: 'hint', role: 'status' }, 'Asking the lab for its lessons and presets…'));
      return;
    }
    if (state === 'failed') return;
    body.replaceChildren(
      section('Lessons', 'The lab has no lessons.', listed.filter((p) => p.source === 'lesson'), 'lesson'),
      section('Instructor presets', 'No instructor has written a preset yet.',
        listed.filter((p) => p.source === 'instructor'), 'instructor'));
  }

  async function load(): Promise<void> {
    state = 'loading';
    render();
    try {
      listed = await listPresets();
      state = 'done';
      render();
    } catch (err) {
      state = 'failed';
      body.replaceChildren(h('p', { class: 'error', role: 'alert' }, 'The lessons and presets cannot be listed: ',
        err instanceof Error ? err.message : String(err)));
    }
  }

  return {
    show() {
      if (state === 'none' || state === 'failed') void load();
      if (!dialog.open) dialog.showModal();
    },
    presets: () => listed,
  };
}
