/**
 * The gallery of the Scenes… dialog: a card per preset (its thumbnail, drawn by the service's
 * reference renderer, its title, whether it is a lesson or an instructor's, the start of its text
 * and its tags), the lessons first, then the instructors' presets, and a search by title and tag.
 * Each card is a button (`data-slug`), so the keyboard goes through them with Tab and opens one
 * with Enter.
 */
import { button, h } from './dom';
import type { PresetRecord } from './instructor';

/** The words typed in the search box, lowercased. */
export function queryWords(query: string): string[] {
  return query.toLowerCase().split(/[\s,]+/).filter((w) => w !== '');
}

/**
 * Whether a preset answers the search: each word is the start of one of its tags or is found in
 * its title (so "spot" finds the presets tagged spot, and "Spotlights: cutoff and exponent").
 */
export function matchesQuery(p: Pick<PresetRecord, 'title' | 'tags'>, query: string): boolean {
  const title = p.title.toLowerCase();
  return queryWords(query).every((w) => p.tags.some((t) => t.startsWith(w)) || title.includes(w));
}

/** The first sentence or so of a lesson text. */
export function excerpt(text: string, max = 140): string {
  const flat = text.replace(/\s+/g, ' ').trim();
  if (flat.length <= max) return flat;
  const cut = flat.lastIndexOf(' ', max);
  return `${flat.slice(0, cut > 0 ? cut : max).trimEnd()}…`;
}

/** The thumbnail's address: the version in it, so that an edit is never shown an older picture. */
export function thumbnailUrl(p: Pick<PresetRecord, 'slug' | 'version'>, base = 'api/'): string {
  return `${base}presets/${encodeURIComponent(p.slug)}/thumbnail?v=${p.version}`;
}

const SOURCE_WORDS = { lesson: 'lesson', instructor: 'instructor' } as const;

/** A thumbnail that loads once it is near the view; a failed one is asked for again once, then says so. */
function thumbnail(p: PresetRecord): HTMLElement {
  // `loading` before `src`: an image given its source first is fetched at once, even far out of view
  const img = h('img', { loading: 'lazy', decoding: 'async', width: 192, height: 144,
    alt: `Picture of the scene “${p.title}”`, src: thumbnailUrl(p) });
  // the title beside it names the card: a screen reader need not hear the picture's alt text too
  const frame = h('span', { class: 'thumb', 'aria-hidden': 'true' }, img);
  let retried = false;
  img.addEventListener('error', () => {
    if (!retried) {
      // a busy render pool (503) passes: ask once more a little later
      retried = true;
      window.setTimeout(() => { img.src = `${thumbnailUrl(p)}&retry=1`; }, 2500);
      return;
    }
    frame.classList.add('failed');
    frame.replaceChildren(h('span', { class: 'thumb-note' }, 'no picture: the service could not draw it'));
  });
  return frame;
}

/** One preset's card: a button that opens it, named by what it shows (title, source, text, tags). */
export function presetCard(p: PresetRecord, open: (slug: string) => void): HTMLLIElement {
  const text = p.description === '' ? null : h('span', { class: 'excerpt' }, excerpt(p.description));
  const tags = p.tags.length === 0 ? null
    : h('span', { class: 'chips' }, h('span', { class: 'sr-only' }, 'tags: '),
      ...p.tags.map((t) => h('span', { class: 'chip' }, t)));
  const card = button(h('span', { class: 'card-inner' }, thumbnail(p),
    h('span', { class: 'card-text' },
      h('span', { class: 'card-title' }, h('strong', {}, p.title), h('span', { class: `badge ${p.source}` }, SOURCE_WORDS[p.source])),
      text, tags)), () => { open(p.slug); }, { class: 'gallery-card', 'data-slug': p.slug, 'data-source': p.source });
  return h('li', { 'data-slug': p.slug }, card);
}

/** A section of cards, with its title and how many it shows. */
export interface GallerySection {
  el: HTMLElement;
  /** show the cards that answer `query`; how many that is */
  filter(query: string): number;
}

/** Cards under a heading of their own (a chapter of the course); `title` null: no heading. */
interface Group {
  title: string | null;
  items: PresetRecord[];
}

function section(source: PresetRecord['source'], title: string, empty: string, groups: Group[],
  open: (slug: string) => void): GallerySection {
  const items = groups.flatMap((g) => g.items);
  const heading = h('h3', {}, `${title} (${items.length})`);
  const lists = groups.filter((g) => g.items.length > 0).map((g) => {
    const cards = g.items.map((p) => ({ p, li: presetCard(p, open) }));
    const sub = g.title === null ? null : h('h4', { class: 'gallery-group' }, g.title);
    return { cards, sub, list: h('ul', { class: 'gallery-list' }, ...cards.map((c) => c.li)) };
  });
  const none = h('p', { class: 'hint' }, empty);
  const el = h('section', { class: 'menu-section', 'data-source': source }, heading,
    ...(items.length === 0 ? [none] : lists.flatMap((l) => [l.sub, l.list])));
  return {
    el,
    filter(query) {
      let shown = 0;
      for (const { cards, sub } of lists) {
        let here = 0;
        for (const { p, li } of cards) {
          li.hidden = !matchesQuery(p, query);
          if (!li.hidden) here++;
        }
        if (sub !== null) sub.hidden = here === 0;
        shown += here;
      }
      heading.textContent = queryWords(query).length === 0 || items.length === 0 ? `${title} (${items.length})`
        : `${title} (${shown} of ${items.length})`;
      el.hidden = items.length > 0 && shown === 0;
      return shown;
    },
  };
}

/**
 * The lessons in the course's order, by chapter, then the classic mistakes, then any lesson on no
 * path (by title).
 */
export function lessonGroups(lessons: PresetRecord[]): Group[] {
  const groups = new Map<string, PresetRecord[]>();
  const placed = lessons.filter((p) => p.course !== null)
    .sort((a, b) => (a.course?.path === b.course?.path ? (a.course?.number ?? 0) - (b.course?.number ?? 0)
      : a.course?.path === 'course' ? -1 : 1));
  for (const p of placed) {
    const chapter = p.course?.chapter ?? '';
    groups.set(chapter, [...(groups.get(chapter) ?? []), p]);
  }
  const rest = lessons.filter((p) => p.course === null).sort((a, b) => a.title.localeCompare(b.title));
  return [...[...groups].map(([title, items]) => ({ title, items })),
    ...(rest.length === 0 ? [] : [{ title: placed.length === 0 ? null : 'More lessons', items: rest }])];
}

/** The lessons' cards, by the course's chapters. */
export function lessonSection(lessons: PresetRecord[], open: (slug: string) => void): GallerySection {
  return section('lesson', 'Lessons', 'The lab has no lessons.', lessonGroups(lessons), open);
}

/** The instructors' presets; `unavailable` says why they cannot be listed (the service's database is down). */
export function instructorSection(presets: PresetRecord[], open: (slug: string) => void,
  unavailable: string | null = null): GallerySection {
  const empty = unavailable === null ? 'No instructor has written a preset yet.'
    : `The instructors’ presets cannot be listed now: ${unavailable}`;
  return section('instructor', 'Instructor presets', empty, [{ title: null, items: presets }], open);
}

/** The search box, the tags to pick from, and the sections: the gallery's body. */
export function gallery(records: PresetRecord[], open: (slug: string) => void,
  unavailable: string | null = null): { el: HTMLElement; search: HTMLInputElement } {
  const sections = [lessonSection(records.filter((p) => p.source === 'lesson'), open),
    instructorSection(records.filter((p) => p.source === 'instructor'), open, unavailable)];
  const search = h('input', { type: 'search', id: 'gallery-search', class: 'gallery-search', autocomplete: 'off',
    spellcheck: 'false', placeholder: 'a title’s word or a tag: spot, materials…', 'aria-describedby': 'gallery-count' });
  const count = h('p', { id: 'gallery-count', class: 'hint', 'aria-live': 'polite' });
  const nothing = h('p', { class: 'hint gallery-none', hidden: true });
  const tags = [...new Set(records.flatMap((p) => p.tags))].sort();
  const tagButtons = tags.map((t) => button(t, () => {
    search.value = queryWords(search.value).join(' ') === t ? '' : t;
    apply();
    search.focus();
  }, { class: 'chip tag-pick', 'data-tag': t, 'aria-pressed': 'false' }));

  function apply(): void {
    const query = search.value;
    const shown = sections.reduce((n, s) => n + s.filter(query), 0);
    const words = queryWords(query);
    count.textContent = words.length === 0 ? `${records.length} scenes`
      : `${shown} of ${records.length} scenes match “${query.trim()}”`;
    nothing.hidden = shown > 0 || words.length === 0;
    nothing.textContent = `No scene has “${query.trim()}” in its title or tags: try one of the tags below the box, `
      + 'or clear the search.';
    for (const b of tagButtons) b.setAttribute('aria-pressed', String(words.length === 1 && words[0] === b.dataset.tag));
  }
  search.addEventListener('input', apply);
  apply();
  const el = h('div', { class: 'gallery' },
    h('div', { class: 'gallery-search-row' },
      h('label', { for: 'gallery-search' }, 'Search by title or tag'), search, count),
    tags.length === 0 ? null : h('div', { class: 'tag-picks', role: 'group', 'aria-label': 'show the scenes with a tag' },
      ...tagButtons),
    nothing, ...sections.map((s) => s.el));
  return { el, search };
}
