/**
 * Instructor mode in the page: the "Instructor" button opens a dialog to sign in (the token and a
 * name, checked with the service, kept for this tab only), then to save the scene as a new preset,
 * save changes to the instructor preset it came from (naming the version it was opened at, so that
 * another instructor's edit since is never overwritten unseen), see that preset's history with what
 * each version changed, roll back, or delete it. Lessons are read-only: those actions say so.
 *
 * The dialog shows one view at a time (sign in, the actions, a form, a conflict, the history, a
 * confirmation); Escape closes it and the focus goes back to the button.
 */
import { parseScene } from '../scene';
import { dialogViews } from './dialog-views';
import { button, h } from './dom';
import {
  actionWords, authorName, CredentialStore, DESCRIPTION_MAX, editRefusal, formatTime, formatValue, InstructorApi,
  NAME_MAX, parseTags, sameContent, slugFromTitle, slugProblem, StaleVersionError, staleMessage, tabStorage,
  TITLE_MAX, versionChanges, versionOf,
  type Change, type Credentials, type PresetRecord, type VersionList, type VersionRecord,
} from './instructor';
import { fetchPreset, type Preset } from './presets';
import { ServiceError } from './service';

/** What the page lends instructor mode. */
export interface InstructorPage {
  session: { readonly preset: Preset | null; readonly scene: unknown };
  /** open a scene as the page does (its errors shown by the page); `preset`: where it comes from */
  openScene(data: unknown, context: string, preset: Preset | null): Promise<unknown>;
  notices: { tell(text: string): void };
  /** the gallery lists the presets again (one was written) */
  gallery: { refresh(): void };
  /** open "Make an exercise…" (exercise-author.ts) on the scene as opened and as it is now */
  makeExercise?: () => void;
}

type Fields = { title: string; description: string; tags: string[]; scene: unknown };

const message = (err: unknown): string => (err instanceof Error ? err.message : String(err));

/** The scene with defaults filled in, for a diff that does not list a default left out as a change. */
function filled(scene: unknown): unknown {
  try {
    return parseScene(scene);
  } catch {
    return scene;
  }
}

/** The dialog and its views, behind `opener` (the top bar's Instructor button). */
export function instructorMode(opener: HTMLButtonElement, page: InstructorPage, api = new InstructorApi(),
  store = new CredentialStore(tabStorage())): void {
  /** the version (and tags, author) of each preset object the page opened, once known */
  const known = new WeakMap<Preset, PresetRecord>();
  const heading = h('h2', { id: 'instructor-title', tabindex: -1 }, 'Instructor');
  const body = h('div', { class: 'instructor-body' });
  const dialog = h('dialog', { id: 'instructor-dialog', class: 'menu instructor', 'aria-labelledby': 'instructor-title' },
    h('div', { class: 'menu-head' }, heading, button('Close', () => { dialog.close(); }, { class: 'close' })), body);
  document.body.append(dialog);
  dialog.addEventListener('click', (event) => { if (event.target === dialog) dialog.close(); });  // the backdrop
  dialog.addEventListener('close', () => { if (opener.isConnected) opener.focus(); });

  function showOpener(): void {
    const who = store.get();
    opener.textContent = who === null ? 'Instructor' : `Instructor: ${who.name}`;
    opener.dataset.signedIn = String(who !== null);
    opener.title = who === null ? 'Sign in as an instructor to save scenes as presets'
      : `Signed in as ${who.name} for this tab: save, edit, roll back or delete presets`;
  }
  showOpener();

  const { show, errorLine, fail } = dialogViews(heading, body);

  /** A refused write: the service's message, and a way to sign in again when the token is the trouble. */
  function writeFailed(line: HTMLElement, what: string, err: unknown): void {
    const tokenTrouble = err instanceof ServiceError && (err.status === 401 || (err.status === 403 && /token/.test(err.message)));
    if (!tokenTrouble) {
      fail(line, `${what}: ${message(err)}.`);
      return;
    }
    fail(line, `${what}: ${message(err)}. The lab's service may have been started again with another token. `,
      button('Sign in again', () => { store.clear(); showOpener(); signIn(); }));
  }

  function credentials(): Credentials | null {
    const who = store.get();
    if (who === null) {
      showOpener();
      signIn('You are signed out (the tab forgot the token): sign in again to go on.');
    }
    return who;
  }

  // ---------------------------------------------------------------- sign in and out

  function signIn(note?: string): void {
    // a text field masked by CSS, not type=password, and no username-like field beside it: a browser
    // offers to save a password, and a saved token would outlive the tab
    const token = h('input', { type: 'text', id: 'instructor-token', class: 'masked', autocomplete: 'off',
      autocapitalize: 'off', spellcheck: 'false', required: true, 'aria-describedby': 'instructor-token-hint' });
    const name = h('input', { type: 'text', id: 'instructor-name', autocomplete: 'off', maxlength: NAME_MAX, required: true,
      'aria-describedby': 'instructor-name-hint' });
    const error = errorLine();
    const submit = h('button', { type: 'submit', class: 'primary' }, 'Sign in');
    // no `name` on the inputs and no default submission: the token can never end up in an address
    const form = h('form', { class: 'instructor-form', novalidate: true },
      note === undefined ? null : h('p', { class: 'note' }, note),
      h('p', {}, 'Instructors save scenes as presets for the class, and edit, roll back or delete them. The token and '
        + 'your name are kept for this tab only: closing it, or signing out, forgets them.'),
      h('label', { for: 'instructor-token' }, 'Instructor token'), token,
      h('p', { class: 'hint', id: 'instructor-token-hint' }, 'The token the lab\'s service was started with '
        + '(LIGHTLAB_INSTRUCTOR_TOKEN or lightlab serve --token-file; without either, the file instructor-token in its data folder).'),
      h('label', { for: 'instructor-name' }, 'Your name'), name,
      h('p', { class: 'hint', id: 'instructor-name-hint' }, 'Shown as the author of what you save, and to another '
        + 'instructor whose edit meets yours.'),
      error,
      h('div', { class: 'buttons' }, submit, button('Cancel', () => { dialog.close(); })));
    form.addEventListener('submit', (event) => {
      event.preventDefault();
      error.hidden = true;
      const given = { token: token.value.trim(), name: name.value.trim() };
      if (given.token === '') { fail(error, 'Give the instructor token: it is empty.'); token.focus(); return; }
      if (given.name === '') { fail(error, 'Give your name: it is shown as the author of what you save.'); name.focus(); return; }
      submit.disabled = true;
      api.check(given.token).then(() => {
        store.set(given);
        showOpener();
        page.notices.tell(`Signed in as ${given.name} for this tab.`);
        showMain();
      }, (err: unknown) => {
        submit.disabled = false;
        const status = err instanceof ServiceError ? err.status : null;
        const why = status === 403 ? 'the instructor token is wrong: give the token the lab\'s service was started '
            + 'with (ask whoever runs it)'
          : status === 401 ? 'no token reached the service: give the token the lab\'s service was started with'
            : status === 404 ? 'this lab\'s service has no instructor check (it is older than this page): update it'
              : message(err);
        fail(error, `Not signed in: ${why}.`);
        token.select();
      });
    });
    show('Sign in as an instructor', 'sign-in', [form], token);
  }

  function signOut(): void {
    store.clear();
    showOpener();
    page.notices.tell('Signed out: this tab forgot the instructor token.');
    signIn();
  }

  // ---------------------------------------------------------------- the preset the scene came from

  /** The record (version included) of the preset object the page opened; null when it has none. */
  async function recordOf(preset: Preset): Promise<PresetRecord | null> {
    const cached = known.get(preset);
    if (cached !== undefined) return cached;
    const found = await versionOf(api, preset);
    if (found !== null) known.set(preset, found);
    return found;
  }

  /** Open `record`'s preset in the page (as the gallery does), remembering its version. */
  async function reopen(record: PresetRecord, context: string): Promise<void> {
    const preset = await fetchPreset(record.slug);
    // another write may have come between: then the version is the one whose content this is
    const found = sameContent(preset, record) ? record : await versionOf(api, preset);
    if (found !== null) known.set(preset, found);
    await page.openScene(preset.scene, context, preset);
  }

  // ---------------------------------------------------------------- the actions

  function showMain(): void {
    const who = store.get();
    if (who === null) { signIn(); return; }
    const preset = page.session.preset;
    const refusal = editRefusal(preset);
    const about = h('p', { class: 'instructor-scene', 'aria-live': 'polite' });
    const reason = h('p', { class: 'hint', id: 'instructor-refusal', hidden: refusal === null }, refusal === null ? ''
      : `${refusal.charAt(0).toUpperCase()}${refusal.slice(1)}.`);
    const needsPreset = { 'aria-describedby': refusal === null ? undefined : 'instructor-refusal', disabled: refusal !== null };
    const save = button('Save as preset…', () => { void saveForm('create'); }, { 'data-action': 'save-as', class: 'primary' });
    const change = button('Save changes…', () => { void saveForm('update'); }, { 'data-action': 'save-changes', ...needsPreset });
    const history = button('History…', () => { void showHistory(); }, { 'data-action': 'history', ...needsPreset });
    const remove = button('Delete…', () => { void confirmDelete(); }, { 'data-action': 'delete', class: 'danger', ...needsPreset });
    const makeExercise = page.makeExercise;
    const exercise = makeExercise === undefined ? null : button('Make an exercise…', () => { dialog.close(); makeExercise(); },
      { 'data-action': 'make-exercise', title: 'Start: the scene as it was opened; target: the scene as it is now' });
    show('Instructor', 'main', [
      h('p', { class: 'signed-in' }, 'Signed in as ', h('strong', {}, who.name), ' (this tab only). ',
        button('Sign out', signOut, { 'data-action': 'sign-out' })),
      h('h3', {}, 'This scene'), about,
      h('div', { class: 'instructor-actions' }, save, change, history, remove, exercise), reason,
    ], save);
    if (preset === null) {
      about.textContent = 'It comes from no preset (a file, a link, the default scene): save it as one.';
    } else if (preset.source === 'lesson') {
      about.textContent = `It comes from the lesson “${preset.title}” (${preset.slug}).`;
    } else {
      about.textContent = `From the preset “${preset.title}” (${preset.slug}): finding the version this page opened…`;
      recordOf(preset).then((record) => {
        about.textContent = record === null
          ? `From the preset “${preset.title}” (${preset.slug}), which has changed so much that no version of it `
            + 'is the one this page opened: save your scene as a new preset, or open the preset again from Scenes….'
          : `From the preset “${preset.title}” (${preset.slug}), version ${record.version}, written by `
            + `${authorName(record.author)} at ${formatTime(record.updated)}.`;
      }, (err: unknown) => { about.textContent = `From the preset “${preset.title}” (${preset.slug}): ${message(err)}.`; });
    }
  }

  async function saveForm(mode: 'create' | 'update'): Promise<void> {
    const preset = page.session.preset;
    const scene = page.session.scene as { title?: string; description?: string };
    let record: PresetRecord | null = null;
    if (preset !== null && preset.source === 'instructor') {
      try {
        record = await recordOf(preset);
      } catch (err) {
        if (mode === 'update') { showMain(); page.notices.tell(`The preset cannot be edited: ${message(err)}.`); return; }
      }
    }
    if (mode === 'update' && (preset === null || record === null)) {
      showMain();
      page.notices.tell(preset === null ? 'This scene comes from no preset: save it as a preset instead.'
        : 'No version of the preset is the one this page opened: open it again from Scenes…, or save a new preset.');
      return;
    }
    const copy = mode === 'create' && preset !== null;
    const baseTitle = (mode === 'update' ? record?.title : scene.title) || preset?.title || 'Untitled scene';
    const title = h('input', { type: 'text', id: 'preset-title', maxlength: TITLE_MAX, required: true,
      value: copy ? `${baseTitle} (copy)` : baseTitle });
    const slug = h('input', { type: 'text', id: 'preset-slug', maxlength: 64, spellcheck: 'false', autocomplete: 'off',
      'aria-describedby': 'preset-slug-hint', value: slugFromTitle(title.value) });
    let slugTouched = false;
    slug.addEventListener('input', () => { slugTouched = true; });
    title.addEventListener('input', () => { if (!slugTouched) slug.value = slugFromTitle(title.value); });
    const description = h('textarea', { id: 'preset-description', maxlength: DESCRIPTION_MAX, rows: 5,
      'aria-describedby': 'preset-description-hint' });
    description.value = (mode === 'update' ? record?.description : undefined) ?? (scene.description || preset?.description || '');
    const tags = h('input', { type: 'text', id: 'preset-tags', autocomplete: 'off', spellcheck: 'false',
      'aria-describedby': 'preset-tags-hint', value: (record?.tags ?? []).join(', ') });
    const error = errorLine();
    const submit = h('button', { type: 'submit', class: 'primary', 'data-action': mode === 'create' ? 'create' : 'update' },
      mode === 'create' ? 'Save preset' : 'Save changes');
    const form = h('form', { class: 'instructor-form', novalidate: true },
      mode === 'update' && record !== null
        ? h('p', {}, `Saves the scene as it is now as the next version of “${record.title}” (${record.slug}); `
          + `this page opened version ${record.version}.`)
        : h('p', {}, 'Saves the scene as it is now as a new preset, listed in Scenes… for everyone.'),
      h('label', { for: 'preset-title' }, 'Title'), title,
      mode === 'create' ? h('label', { for: 'preset-slug' }, 'Slug') : null, mode === 'create' ? slug : null,
      mode === 'create' ? h('p', { class: 'hint', id: 'preset-slug-hint' }, 'Names the preset in links (?preset=…): '
        + 'lowercase letters, digits and hyphens, made from the title until you change it.') : null,
      h('label', { for: 'preset-description' }, 'Description'), description,
      h('p', { class: 'hint', id: 'preset-description-hint' }, 'The lesson text beside the image: what to look at, '
        + 'what to try.'),
      h('label', { for: 'preset-tags' }, 'Tags'), tags,
      h('p', { class: 'hint', id: 'preset-tags-hint' }, 'Separated by commas, such as: spot, attenuation. The gallery '
        + 'searches them.'),
      error,
      h('div', { class: 'buttons' }, submit, button('Back', showMain)));
    form.addEventListener('submit', (event) => {
      event.preventDefault();
      error.hidden = true;
      const who = credentials();
      if (who === null) return;
      const t = title.value.trim();
      if (t === '') { fail(error, 'Give a title: the gallery shows it (at most 200 characters).'); title.focus(); return; }
      const parsed = parseTags(tags.value);
      if ('error' in parsed) { fail(error, `${parsed.error.charAt(0).toUpperCase()}${parsed.error.slice(1)}.`); tags.focus(); return; }
      // the scene carries the preset's title and text too: opened anywhere, it reads the same
      const fields: Fields = { title: t, description: description.value, tags: parsed.tags,
        scene: { ...(page.session.scene as object), title: t, description: description.value } };
      submit.disabled = true;
      if (mode === 'create') {
        const problem = slugProblem(slug.value.trim());
        if (problem !== null) { submit.disabled = false; fail(error, `${problem.charAt(0).toUpperCase()}${problem.slice(1)}.`); slug.focus(); return; }
        void create(who, slug.value.trim(), fields, error).finally(() => { submit.disabled = false; });
      } else if (record !== null) {
        void update(who, record, record.version, fields, error).finally(() => { submit.disabled = false; });
      }
    });
    show(mode === 'create' ? 'Save as preset' : 'Save changes', mode === 'create' ? 'save-as' : 'save-changes', [form], title);
  }

  async function create(who: Credentials, slug: string, fields: Fields, error: HTMLElement): Promise<void> {
    let record: PresetRecord;
    try {
      record = await api.create(who, { slug, ...fields });
    } catch (err) {
      if (err instanceof ServiceError && err.status === 409) {
        fail(error, `The slug '${slug}' is taken by another preset: choose another one (or open that preset and use `
          + '“Save changes” to edit it).');
      } else {
        writeFailed(error, 'The preset was not saved', err);
      }
      return;
    }
    page.gallery.refresh();
    page.notices.tell(`Saved as the preset “${record.title}” (${record.slug}), version ${record.version}.`);
    dialog.close();
    await reopen(record, `The preset '${record.slug}' was saved but cannot be opened`).catch(() => undefined);
  }

  async function update(who: Credentials, record: PresetRecord, from: number, fields: Fields, error: HTMLElement): Promise<void> {
    let saved: PresetRecord;
    try {
      saved = await api.update(who, record.slug, from, fields);
    } catch (err) {
      if (err instanceof StaleVersionError) {
        conflict(record.slug, err, 'Your changes are not saved yet.',
          (version, line) => update(who, record, version, fields, line));
      } else {
        writeFailed(error, 'The changes were not saved', err);
      }
      return;
    }
    page.gallery.refresh();
    page.notices.tell(`Saved: version ${saved.version} of “${saved.title}”.`);
    if (dialog.open) dialog.close();
    await reopen(saved, `The preset '${saved.slug}' was saved but cannot be opened`).catch(() => undefined);
  }

  /**
   * Another instructor wrote a newer version: who and when, and the two ways on: load their version,
   * or do it again over theirs (`retry` with the current version).
   */
  function conflict(slug: string, err: StaleVersionError, unsaved: string,
    retry: (version: number, error: HTMLElement) => Promise<void>): void {
    const current = err.current;
    const said = current !== null ? staleMessage(current)
      : `Someone changed this preset${err.currentVersion === null ? '' : ` (it is at version ${err.currentVersion} now)`}.`;
    const error = errorLine();
    const theirs = button('Load their version', () => {
      void (async () => {
        try {
          const latest = current ?? await api.get(slug);
          dialog.close();
          await reopen(latest, `Version ${latest.version} of '${latest.slug}' cannot be opened`);
          page.notices.tell(`Opened version ${latest.version}, by ${authorName(latest.author)}. Undo (Ctrl+Z) brings `
            + 'your scene back.');
        } catch (e) {
          fail(error, `Their version cannot be loaded: ${message(e)}.`);
        }
      })();
    }, { 'data-action': 'load-theirs' });
    const over = button('Write over it', () => {
      const version = current?.version ?? err.currentVersion;
      if (version === null) { fail(error, 'The service did not say which version is current: load their version instead.'); return; }
      over.disabled = true;
      error.hidden = true;
      void retry(version, error).finally(() => { over.disabled = false; });
    }, { 'data-action': 'write-over', class: 'danger' });
    show('Someone else changed this preset', 'conflict', [
      h('p', { class: 'stale-message', role: 'alert' }, said, ' ', unsaved),
      current === null ? null : h('p', {}, `Their version is titled “${current.title}”.`),
      h('div', { class: 'buttons' }, theirs, over, button('Back', showMain)),
      h('p', { class: 'hint' }, '“Load their version” opens it here (Undo brings your scene back); “Write over it” does '
        + 'what you asked over their version (theirs stays in the history, and a rollback brings it back).'),
      error,
    ], theirs);
  }

  // ---------------------------------------------------------------- history and rollback

  async function showHistory(): Promise<void> {
    const preset = page.session.preset;
    if (preset === null || preset.source !== 'instructor') { showMain(); return; }
    const slug = preset.slug;
    const error = errorLine();
    show(`History of “${preset.title}”`, 'history', [h('p', { class: 'hint', role: 'status' }, 'Asking for the versions…')]);
    let list: VersionList;
    try {
      list = await api.versions(slug);
    } catch (err) {
      show(`History of “${preset.title}”`, 'history', [error, h('div', { class: 'buttons' }, button('Back', showMain))]);
      fail(error, `The history cannot be listed: ${message(err)}.`);
      return;
    }
    const rows = new Map<number, VersionRecord>();
    const versionRow = async (v: number): Promise<VersionRecord> => {
      const cached = rows.get(v);
      if (cached !== undefined) return cached;
      const row = await api.version(slug, v);
      rows.set(v, row);
      return row;
    };
    const detail = h('section', { class: 'version-detail', 'aria-live': 'polite', 'aria-labelledby': 'version-detail-title' });
    const pickers: HTMLButtonElement[] = [];
    const table = h('table', { class: 'versions' },
      h('caption', { class: 'sr-only' }, `The versions of ${slug}, newest first`),
      h('thead', {}, h('tr', {}, ...['Version', 'Action', 'Written', 'Title'].map((c) => h('th', { scope: 'col' }, c)))),
      h('tbody', {}, ...list.data.map((v) => {
        const pick = button(`Version ${v.version}`, () => { void choose(v.version); },
          { 'data-version': v.version, 'aria-pressed': 'false', 'aria-controls': 'version-detail' });
        pickers.push(pick);
        return h('tr', { 'data-version': v.version }, h('th', { scope: 'row' }, pick), h('td', {}, actionWords(v)),
          h('td', {}, formatTime(v.written)), h('td', {}, v.title));
      })));
    detail.id = 'version-detail';

    async function choose(v: number): Promise<void> {
      for (const p of pickers) p.setAttribute('aria-pressed', String(p.dataset.version === String(v)));
      detail.replaceChildren(h('p', { class: 'hint' }, `Asking for version ${v}…`));
      let row: VersionRecord;
      let before: VersionRecord | null = null;
      try {
        row = await versionRow(v);
        if (v > 1) before = await versionRow(v - 1);
      } catch (err) {
        detail.replaceChildren(h('p', { class: 'error', role: 'alert' }, `Version ${v} cannot be shown: ${message(err)}.`));
        return;
      }
      const { changes, truncated } = versionChanges(before, row, 200, filled);
      const current = v === list.current_version && list.deleted === null;
      const roll = button('Roll back to this version', () => { void rollback(v, list.current_version, roll, error); },
        { 'data-action': 'rollback', disabled: current, 'aria-describedby': current ? 'rollback-why' : undefined });
      const nothing = `Nothing changed from version ${v - 1}`
        + (row.action === 'delete' ? ': the preset was deleted as it was.' : '.');
      detail.replaceChildren(...[
        h('h3', { id: 'version-detail-title' }, `Version ${v}: ${actionWords(row)} by ${authorName(row.author)}, `
          + formatTime(row.written)),
        before === null ? h('p', {}, 'The first version: nothing came before it.')
          : changes.length === 0 ? h('p', {}, nothing) : changeList(v - 1, changes, truncated),
        h('div', { class: 'buttons' }, roll),
        current ? h('p', { class: 'hint', id: 'rollback-why' }, 'This is the current version.') : null,
      ].filter((n): n is HTMLElement => n !== null));
    }

    async function rollback(to: number, from: number, roll: HTMLButtonElement, line: HTMLElement): Promise<void> {
      const who = credentials();
      if (who === null) return;
      line.hidden = true;
      roll.disabled = true;
      let record: PresetRecord;
      try {
        record = await api.rollback(who, slug, to, from);
      } catch (err) {
        roll.disabled = false;
        if (err instanceof StaleVersionError) {
          conflict(slug, err, 'Nothing was rolled back: the history you saw is out of date.',
            (version, again) => rollback(to, version, roll, again));
        } else {
          writeFailed(line, 'Nothing was rolled back', err);
        }
        return;
      }
      page.gallery.refresh();
      await reopen(record, `Version ${record.version} of '${slug}' cannot be opened`).catch(() => undefined);
      page.notices.tell(`Rolled back: version ${record.version} has the content of version ${to}.`);
      await showHistory();
    }

    show(`History of “${preset.title}”`, 'history', [
      h('p', { class: 'hint' }, 'Every save is a new version and none is ever rewritten: a rollback brings an old one '
        + 'back as the newest. Pick a version to see what it changed.'),
      h('div', { class: 'versions-wrap' }, table), error, detail,
      h('div', { class: 'buttons' }, button('Back', showMain)),
    ], pickers[0] ?? null);
  }

  function changeList(from: number, changes: Change[], truncated: boolean): HTMLElement {
    const item = (c: Change): HTMLElement => h('li', {}, h('code', { class: 'path' }, c.path), ': ',
      h('span', { class: 'before' }, formatValue(c.before)), ' → ', h('span', { class: 'after' }, formatValue(c.after)));
    const fields = changes.filter((c) => c.scope === 'preset');
    const scene = changes.filter((c) => c.scope === 'scene');
    return h('div', { class: 'changes' },
      h('p', {}, `What changed from version ${from}:`),
      fields.length === 0 ? null : h('ul', { class: 'change-list', 'aria-label': 'the preset\'s fields' }, ...fields.map(item)),
      scene.length === 0 ? h('p', { class: 'hint' }, 'The scene is the same.')
        : h('ul', { class: 'change-list scene', 'aria-label': 'the scene' }, ...scene.map((c) => item({ ...c, path: `scene ${c.path}` }))),
      truncated ? h('p', { class: 'hint' }, `…and more: only the first ${scene.length} of the scene's changes are listed.`) : null);
  }

  // ---------------------------------------------------------------- delete

  async function confirmDelete(): Promise<void> {
    const preset = page.session.preset;
    if (preset === null || preset.source !== 'instructor') { showMain(); return; }
    let record: PresetRecord | null;
    try {
      record = await recordOf(preset);
    } catch (err) {
      showMain();
      page.notices.tell(`The preset cannot be deleted: ${message(err)}.`);
      return;
    }
    if (record === null) {
      showMain();
      page.notices.tell('No version of the preset is the one this page opened: open it again from Scenes… first.');
      return;
    }
    const target = record;
    const error = errorLine();
    const yes = button('Delete the preset', () => {
      yes.disabled = true;
      void remove(target, target.version, error).finally(() => { yes.disabled = false; });
    }, { 'data-action': 'confirm-delete', class: 'danger' });
    const no = button('Cancel', showMain);
    show(`Delete “${target.title}”?`, 'delete', [
      h('p', {}, `Students will no longer find “${target.title}” (${target.slug}) in Scenes…, and its links will say it `
        + 'was deleted. Its history is kept: a rollback (through the service\'s API) can restore it. The scene stays '
        + 'open here.'),
      error, h('div', { class: 'buttons' }, yes, no),
    ], no);
  }

  async function remove(record: PresetRecord, from: number, error: HTMLElement): Promise<void> {
    const who = credentials();
    if (who === null) return;
    try {
      await api.remove(who, record.slug, from);
    } catch (err) {
      if (err instanceof StaleVersionError) {
        conflict(record.slug, err, 'Nothing was deleted.', (version, line) => remove(record, version, line));
      } else {
        writeFailed(error, 'The preset was not deleted', err);
      }
      return;
    }
    page.gallery.refresh();
    dialog.close();
    // the scene stays, no longer from a preset: the address drops ?preset=, which would now say "deleted"
    await page.openScene(page.session.scene, 'The scene cannot stay open', null).catch(() => undefined);
    page.notices.tell(`Deleted “${record.title}” (${record.slug}); its history is kept.`);
  }

  opener.addEventListener('click', () => {
    if (!dialog.open) dialog.showModal();
    if (store.get() === null) signIn();
    else showMain();
  });
}
