/**
 * "Make an exercise…", the instructor's dialog (opened from the Instructor dialog when signed in):
 * the start scene is the scene as it was opened, the target the scene as it is now. The paths whose
 * values differ between them are listed and ticked as unlocked; others can be added from a search of
 * every path of the scene (with its OpenGL name). Each unlocked path can have a hint; the tolerance
 * is the format's rule or a looser one; then a title, a slug and a text. Create shows the student's
 * link (to copy, or to embed) and the attempts made on it, with a CSV download. The list of the
 * exercises leads to the same view of each.
 *
 * Students get the target as an image only: the service sends the target scene with the token only,
 * and the student's view never asks for it.
 */
import type { FilledScene } from '../scene';
import { dialogViews } from './dialog-views';
import { button, getAt, glCode, h } from './dom';
import {
  differingPaths, exerciseLink, ExerciseApi, FORMAT_RULE, hintsOf, isUnlocked, parameterPaths, parsePath, parseTolerance,
  pathLabel, pathName, searchPaths, tidyUnlocked, TOLERANCE_LIMITS,
  type Attempt, type ExerciseSummary, type ParameterPath,
} from './exercise';
import {
  CredentialStore, DESCRIPTION_MAX, formatTime, formatValue, slugFromTitle, SLUG_MAX, SLUG_PATTERN, tabStorage, TITLE_MAX,
  type Credentials,
} from './instructor';
import { ServiceError } from './service';

/** What the page lends the dialog. */
export interface AuthorPage {
  /** the scene as it was opened: the exercise's start */
  opened(): FilledScene;
  /** the scene as it is now: the exercise's target */
  scene(): FilledScene;
  notices: { tell(text: string): void };
}

export interface ExerciseAuthor {
  /** open the dialog on a new exercise made of the page's two scenes */
  open(): void;
}

/** Not drawn: a difference there is no difference the student could see. */
const UNDRAWN = new Set(['title', 'description']);

const message = (err: unknown): string => (err instanceof Error ? err.message : String(err));

/** What is wrong with an exercise's slug, or null. */
export function exerciseSlugProblem(slug: string): string | null {
  if (slug === '') return 'Give a slug, such as shiny-sphere: it names the exercise in its link (?exercise=…).';
  if (slug.length > SLUG_MAX) return `The slug is ${slug.length} characters long: at most ${SLUG_MAX} are allowed.`;
  if (!SLUG_PATTERN.test(slug)) {
    return `The slug '${slug}' is not allowed: use lowercase letters, digits and single hyphens between them, such as `
      + `${slugFromTitle(slug) || 'shiny-sphere'}.`;
  }
  return null;
}

export function exerciseAuthor(page: AuthorPage, api = new ExerciseApi(),
  store = new CredentialStore(tabStorage())): ExerciseAuthor {
  const heading = h('h2', { id: 'exercise-dialog-title', tabindex: -1 }, 'Make an exercise');
  const body = h('div', { class: 'instructor-body exercise-author-body' });
  const dialog = h('dialog', { id: 'exercise-dialog', class: 'menu instructor exercise-author',
    'aria-labelledby': 'exercise-dialog-title' },
  h('div', { class: 'menu-head' }, heading, button('Close', () => { dialog.close(); }, { class: 'close' })), body);
  document.body.append(dialog);
  dialog.addEventListener('click', (event) => { if (event.target === dialog) dialog.close(); });
  /** object URLs of CSV downloads, given back when the dialog closes */
  const urls: string[] = [];
  dialog.addEventListener('close', () => {
    for (const u of urls.splice(0)) URL.revokeObjectURL(u);
    document.getElementById('instructor')?.focus();
  });

  const { show, errorLine, fail } = dialogViews(heading, body);

  function credentials(line: HTMLElement): Credentials | null {
    const who = store.get();
    if (who === null) fail(line, 'You are signed out (the tab forgot the token): sign in again with the Instructor button.');
    return who;
  }

  function refused(what: string, err: unknown): string {
    if (err instanceof ServiceError && (err.status === 401 || err.status === 403)) {
      return `${what}: ${message(err)}. Sign in again with the Instructor button (the service may have a new token).`;
    }
    if (err instanceof ServiceError && err.status === 404) {
      return `${what}: ${message(err)}. This lab's service has no exercises yet (it is older than this page): update it.`;
    }
    return `${what}: ${message(err)}.`;
  }

  // ---------------------------------------------------------------- the form

  function form(): void {
    const start = page.opened();
    const target = page.scene();
    const differing = differingPaths(start, target).filter((p) => !UNDRAWN.has(p));
    const all = parameterPaths(start);
    const rows = new Map<string, { box: HTMLInputElement; hint: HTMLInputElement; li: HTMLElement }>();
    const list = h('ul', { class: 'exercise-paths', id: 'exercise-paths', 'aria-label': 'parameters the student may change' });
    const none = h('p', { class: 'hint', id: 'exercise-paths-none' }, differing.length === 0
      ? 'The scene is as it was opened: change it first (the changed scene is the target), or add parameters below.'
      : '');
    none.hidden = differing.length > 0;

    const valueLine = (path: string): HTMLElement => {
      const before = getAt(start, parsePath(path));
      const after = getAt(target, parsePath(path));
      return h('span', { class: 'values' }, JSON.stringify(before) === JSON.stringify(after)
        ? `the same in both: ${formatValue(before, 48)}`
        : h('span', {}, 'start ', h('span', { class: 'before' }, formatValue(before, 48)), ' → target ',
          h('span', { class: 'after' }, formatValue(after, 48))));
    };

    function addRow(path: string, checked: boolean): void {
      const existing = rows.get(path);
      if (existing !== undefined) {
        existing.box.checked = true;
        existing.hint.disabled = false;
        existing.box.focus();
        return;
      }
      const id = `exercise-path-${rows.size}`;
      const box = h('input', { type: 'checkbox', id, 'data-path': path, checked });
      const hint = h('input', { type: 'text', class: 'exercise-hint-input', 'data-hint-for': path, maxlength: 1000,
        placeholder: 'hint for the student (optional)', 'aria-label': `Hint for ${path}`, disabled: !checked });
      box.addEventListener('change', () => { hint.disabled = !box.checked; });
      const li = h('li', { 'data-path': path },
        box, h('label', { for: id }, glCode(pathName(path)), ' ', h('code', { class: 'path' }, path),
          h('span', { class: 'what' }, ` ${pathLabel(path)}`), valueLine(path)),
        hint);
      rows.set(path, { box, hint, li });
      list.append(li);
      none.hidden = true;
    }
    for (const path of differing) addRow(path, true);

    // every path of the scene, searchable by path, OpenGL name and words
    const search = h('input', { type: 'search', id: 'exercise-path-search', autocomplete: 'off', spellcheck: 'false',
      'aria-describedby': 'exercise-path-search-hint', 'aria-controls': 'exercise-path-results' });
    const results = h('ul', { class: 'exercise-path-results', id: 'exercise-path-results', 'aria-label': 'matching parameters' });
    const showResults = (): void => {
      const q = search.value.trim();
      const hits: ParameterPath[] = q === '' ? [] : searchPaths(all, q, 30);
      results.replaceChildren(...hits.map((p) => h('li', {}, button(h('span', {}, 'Unlock ', glCode(p.gl), ' ',
        h('code', { class: 'path' }, p.path), h('span', { class: 'what' }, ` ${p.label}`)), () => {
        addRow(p.path, true);
        page.notices.tell(`${p.path} unlocked.`);
      }, { 'data-add-path': p.path }))));
      if (q !== '' && hits.length === 0) results.append(h('li', { class: 'hint' }, `No parameter matches “${q}”.`));
    };
    search.addEventListener('input', showResults);

    // tolerance: the format's rule, or looser
    const ruleRadio = h('input', { type: 'radio', name: 'exercise-tolerance', id: 'exercise-tolerance-rule', value: 'rule', checked: true });
    const looserRadio = h('input', { type: 'radio', name: 'exercise-tolerance', id: 'exercise-tolerance-looser', value: 'looser' });
    const maxDiff = h('input', { type: 'number', id: 'exercise-max-diff', min: TOLERANCE_LIMITS.max_channel_diff[0],
      max: TOLERANCE_LIMITS.max_channel_diff[1], step: 1, value: 8, disabled: true });
    const minMatching = h('input', { type: 'number', id: 'exercise-min-matching', min: TOLERANCE_LIMITS.min_matching[0],
      max: TOLERANCE_LIMITS.min_matching[1], step: 0.001, value: 0.99, disabled: true });
    const syncTolerance = (): void => { maxDiff.disabled = !looserRadio.checked; minMatching.disabled = !looserRadio.checked; };
    ruleRadio.addEventListener('change', syncTolerance);
    looserRadio.addEventListener('change', syncTolerance);

    const title = h('input', { type: 'text', id: 'exercise-title-input', maxlength: TITLE_MAX, required: true,
      value: target.title ? `Match: ${target.title}` : '' });
    const slug = h('input', { type: 'text', id: 'exercise-slug', maxlength: SLUG_MAX, spellcheck: 'false',
      'aria-describedby': 'exercise-slug-hint', value: slugFromTitle(title.value) });
    let slugTyped = false;
    slug.addEventListener('input', () => { slugTyped = true; });
    title.addEventListener('input', () => { if (!slugTyped) slug.value = slugFromTitle(title.value); });
    const description = h('textarea', { id: 'exercise-description', rows: 3, maxlength: DESCRIPTION_MAX,
      'aria-describedby': 'exercise-description-hint', 'data-native-undo': true });
    const error = errorLine();
    const submit = h('button', { type: 'submit', class: 'primary', 'data-action': 'create-exercise' }, 'Create');

    const f = h('form', { class: 'instructor-form exercise-form', novalidate: true },
      h('p', {}, 'The student starts from the scene as it was opened', start.title ? ` (“${start.title}”)` : '',
        ' and must make it look like the scene as it is now, the target. '),
      h('p', { class: 'hint', id: 'exercise-hidden-note' }, 'The target\'s values stay hidden: students see it as an image drawn '
        + 'by the reference renderer, and the service sends the target scene to instructors only.'),
      h('h3', {}, 'What the student may change'),
      h('p', { class: 'hint' }, 'The parameters whose values differ between the two scenes are ticked. Everything that is '
        + 'not ticked is locked at its start value; "camera" lets the student orbit.'),
      list, none,
      h('label', { for: 'exercise-path-search' }, 'Unlock another parameter'), search,
      h('p', { class: 'hint', id: 'exercise-path-search-hint' }, 'Search by path, OpenGL name or words: shininess, '
        + 'GL_LIGHT1, spot, camera.'),
      results,
      h('fieldset', { class: 'exercise-tolerance' }, h('legend', {}, 'Tolerance'),
        h('div', { class: 'radio-line' }, ruleRadio, h('label', { for: 'exercise-tolerance-rule' },
          `The format's rule: within ${FORMAT_RULE.max_channel_diff}/255, ${FORMAT_RULE.min_matching * 100}% of the pixels matching`)),
        h('div', { class: 'radio-line' }, looserRadio, h('label', { for: 'exercise-tolerance-looser' }, 'Looser:')),
        h('div', { class: 'tolerance-values' },
          h('label', { for: 'exercise-max-diff' }, 'largest channel difference (1/255)'), maxDiff,
          h('label', { for: 'exercise-min-matching' }, 'share of pixels that must match'), minMatching,
          h('p', { class: 'hint tolerance-note' }, 'Either way, no pixel inside a triangle may differ by more than '
            + 'the channel difference: the share loosens the edges and the background only.'))),
      h('label', { for: 'exercise-title-input' }, 'Title'), title,
      h('label', { for: 'exercise-slug' }, 'Slug'), slug,
      h('p', { class: 'hint', id: 'exercise-slug-hint' }, 'Names the exercise in its link (?exercise=…): lowercase letters, '
        + 'digits and hyphens, made from the title until you change it.'),
      h('label', { for: 'exercise-description' }, 'Task for the student'), description,
      h('p', { class: 'hint', id: 'exercise-description-hint' }, 'Shown beside the target: what to look for.'),
      error,
      h('div', { class: 'buttons' }, submit, button('Your exercises…', () => { void listView(); }, { 'data-action': 'list-exercises' }),
        button('Cancel', () => { dialog.close(); })));

    f.addEventListener('submit', (event) => {
      event.preventDefault();
      error.hidden = true;
      const unlocked = tidyUnlocked([...rows.entries()].filter(([, r]) => r.box.checked).map(([p]) => p));
      if (unlocked.length === 0) {
        fail(error, 'Tick at least one parameter the student may change: with everything locked there is nothing to do.');
        search.focus();
        return;
      }
      const stuck = differing.find((p) => !isUnlocked(p, unlocked));
      if (stuck !== undefined) {
        fail(error, `${stuck} differs between the start and the target but is locked: the student could never match the `
          + 'target. Tick it, or put it back as it was opened.');
        rows.get(stuck)?.box.focus();
        return;
      }
      const typed: Record<string, string> = {};
      for (const [p, r] of rows) typed[p] = r.hint.value;
      const tolerance = parseTolerance({ looser: looserRadio.checked, maxChannelDiff: maxDiff.value, minMatching: minMatching.value });
      if ('error' in tolerance) {
        fail(error, `${tolerance.error}.`);  // it starts with its path, which keeps its case
        (tolerance.field === 'max_channel_diff' ? maxDiff : minMatching).focus();
        return;
      }
      const t = title.value.trim();
      if (t === '') { fail(error, `Give a title: the student sees it above the task (at most ${TITLE_MAX} characters).`); title.focus(); return; }
      const s = slug.value.trim();
      const slugWrong = exerciseSlugProblem(s);
      if (slugWrong !== null) { fail(error, slugWrong); slug.focus(); return; }
      const who = credentials(error);
      if (who === null) return;
      submit.disabled = true;
      api.create(who, {
        slug: s, title: t, description: description.value, author: who.name, start_scene: start, target_scene: target,
        unlocked, hints: hintsOf(unlocked, typed), tolerance: tolerance.tolerance,
      }).then((made) => {
        page.notices.tell(`The exercise “${made.title}” is ready: give its link to the class.`);
        void attemptsView(made.slug, made.title, true);
      }, (err: unknown) => {
        fail(error, err instanceof ServiceError && err.status === 409
          ? `The slug '${s}' is taken by another exercise: choose another one.`
          : refused('The exercise was not created', err));
      }).finally(() => { submit.disabled = false; });
    });
    show('Make an exercise', 'exercise-form', [f], rows.values().next().value?.box ?? search);
  }

  // ---------------------------------------------------------------- the link and the attempts

  function attemptRow(a: Attempt): HTMLElement {
    return h('tr', { 'data-attempt': String(a.id), 'data-passed': String(a.passed) },
      h('td', {}, a.name), h('td', {}, formatTime(a.at)),
      h('td', { class: a.passed ? 'passed' : 'failed' }, a.passed ? 'passed' : 'not yet'),
      h('td', { class: 'message' }, a.message), h('td', {}, a.first_success ? 'yes' : ''));
  }

  async function attemptsView(slug: string, title: string, justMade: boolean): Promise<void> {
    const link = exerciseLink(slug, window.location.href);
    const embedLink = `${link}&embed=1`;
    const linkBox = h('input', { type: 'text', id: 'exercise-link', readonly: true, value: link, 'aria-label': 'the student\'s link' });
    const copy = button('Copy link', () => {
      linkBox.select();
      void navigator.clipboard.writeText(link).then(() => { page.notices.tell('Link copied.'); },
        () => { page.notices.tell('Select the link and copy it (the browser did not let the page copy).'); });
    }, { 'data-action': 'copy-link' });
    const error = errorLine();
    const status = h('p', { class: 'hint', role: 'status', id: 'exercise-attempts-status' });
    const tbody = h('tbody', {});
    const table = h('table', { class: 'versions exercise-attempts', id: 'exercise-attempts' },
      h('caption', { class: 'sr-only' }, `The attempts on ${slug}, newest first`),
      h('thead', {}, h('tr', {}, ...['Name', 'Time', 'Verdict', 'Message', 'First success'].map((c) => h('th', { scope: 'col' }, c)))),
      tbody);
    const download = h('a', { class: 'button-link', id: 'exercise-csv', download: `attempts-${slug}.csv`, href: '#',
      'data-action': 'download-csv' }, 'Download CSV');

    async function load(): Promise<void> {
      const who = credentials(error);
      if (who === null) return;
      status.textContent = 'Asking for the attempts…';
      try {
        const attempts = await api.attempts(who, slug);
        const newest = [...attempts].sort((a, b) => Date.parse(b.at) - Date.parse(a.at));
        tbody.replaceChildren(...newest.map(attemptRow));
        status.textContent = attempts.length === 0 ? 'No attempts yet: they appear here when students press Check.'
          : `${attempts.length} attempt${attempts.length === 1 ? '' : 's'}, `
            + `${new Set(attempts.filter((a) => a.passed).map((a) => a.name)).size} student(s) passed.`;
        table.dataset.count = String(attempts.length);
      } catch (err) {
        status.textContent = '';
        fail(error, refused('The attempts cannot be listed', err));
      }
    }
    download.addEventListener('click', (event) => {
      if (download.dataset.ready === 'true') return;  // the file is fetched: let the browser save it
      event.preventDefault();
      const who = credentials(error);
      if (who === null) return;
      api.attemptsCsv(who, slug).then((blob) => {
        const url = URL.createObjectURL(blob);
        urls.push(url);
        download.href = url;
        download.dataset.ready = 'true';
        download.click();
        // the next click asks again: there may be new attempts
        setTimeout(() => { download.dataset.ready = 'false'; }, 0);
      }, (err: unknown) => { fail(error, refused('The CSV cannot be downloaded', err)); });
    });

    show(justMade ? `“${title}” is ready` : `“${title}”`, 'exercise-attempts', [
      h('h3', {}, 'The student\'s link'),
      h('div', { class: 'link-line' }, linkBox, copy, h('a', { href: link, target: '_blank', rel: 'noopener' }, 'Open as a student')),
      h('p', { class: 'hint' }, 'To embed it in another page: ', h('code', { class: 'embed-code' },
        `<iframe src="${embedLink}" width="640" height="480" title="${title.replace(/"/g, '&quot;')}"></iframe>`)),
      h('h3', {}, 'Attempts'),
      h('div', { class: 'buttons' }, button('Refresh', () => { void load(); }, { 'data-action': 'refresh-attempts' }), download),
      status, h('div', { class: 'versions-wrap' }, table), error,
      h('div', { class: 'buttons' }, button('Your exercises…', () => { void listView(); }, { 'data-action': 'list-exercises' }),
        button('Close', () => { dialog.close(); })),
    ], linkBox);
    await load();
  }

  // ---------------------------------------------------------------- the list

  async function listView(): Promise<void> {
    const error = errorLine();
    const back = h('div', { class: 'buttons' }, button('Make an exercise…', form, { 'data-action': 'new-exercise' }),
      button('Close', () => { dialog.close(); }));
    show('Your exercises', 'exercise-list', [h('p', { class: 'hint', role: 'status' }, 'Asking for the exercises…')]);
    const who = credentials(error);
    let items: ExerciseSummary[] = [];
    if (who !== null) {
      try {
        items = await api.list(who);
      } catch (err) {
        fail(error, refused('The exercises cannot be listed', err));
      }
    }
    const table = h('table', { class: 'versions', id: 'exercise-list' },
      h('caption', { class: 'sr-only' }, 'The exercises'),
      h('thead', {}, h('tr', {}, ...['Exercise', 'Slug', 'Updated', ''].map((c) => h('th', { scope: 'col' }, c)))),
      h('tbody', {}, ...items.map((x) => h('tr', { 'data-slug': x.slug }, h('td', {}, x.title), h('td', {}, h('code', {}, x.slug)),
        h('td', {}, x.updated === '' ? '' : formatTime(x.updated)),
        h('td', {}, button('Link and attempts', () => { void attemptsView(x.slug, x.title, false); },
          { 'data-action': 'open-attempts', 'data-slug': x.slug }))))));
    show('Your exercises', 'exercise-list', [
      items.length === 0 && error.hidden ? h('p', {}, 'No exercises yet.') : h('div', { class: 'versions-wrap' }, table),
      error, back,
    ]);
  }

  return {
    open(): void {
      if (!dialog.open) dialog.showModal();
      form();
    },
  };
}
