/**
 * Instructors at work in the page: the token and name they signed in with (kept in this tab's
 * sessionStorage only: never in a link, a cookie or localStorage, so that closing the tab forgets
 * it), the preset API's writes and history, and the pure parts the dialogs show: the slug of a
 * title, the tags typed in a box, what changed between two versions, who wrote the newer version.
 */
import { DEFAULT_TIMEOUT_MS, fetchAnswer, serviceMessage, ServiceError } from './service';
import { asPlace, type CoursePlace } from './presets';

// ---------------------------------------------------------------- the token, for this tab only

export interface Credentials {
  token: string;
  /** the instructor's name: the author of what they save */
  name: string;
}

export const CREDENTIALS_KEY = 'lightlab.instructor';

/** The storage the credentials live in: this tab's sessionStorage, or none (then memory only). */
export function tabStorage(): Storage | null {
  try {
    return window.sessionStorage;
  } catch {
    return null;  // storage refused (a sandboxed frame): memory only
  }
}

/** Credentials kept for the tab: in `storage` when there is one, else in memory until the page goes. */
export class CredentialStore {
  private memory: Credentials | null = null;

  constructor(private readonly storage: Pick<Storage, 'getItem' | 'setItem' | 'removeItem'> | null) {}

  get(): Credentials | null {
    if (this.storage === null) return this.memory;
    let raw: string | null;
    try {
      raw = this.storage.getItem(CREDENTIALS_KEY);
    } catch {
      return this.memory;
    }
    if (raw === null) return null;
    try {
      const o = JSON.parse(raw) as Record<string, unknown> | null;
      if (typeof o?.token === 'string' && o.token !== '' && typeof o.name === 'string') return { token: o.token, name: o.name };
    } catch {
      // not ours: forget it below
    }
    this.clear();
    return null;
  }

  set(credentials: Credentials): void {
    this.memory = credentials;
    try {
      this.storage?.setItem(CREDENTIALS_KEY, JSON.stringify(credentials));
    } catch {
      // storage full or refused: memory keeps it for this page
    }
  }

  clear(): void {
    this.memory = null;
    try {
      this.storage?.removeItem(CREDENTIALS_KEY);
    } catch {
      // nothing kept there
    }
  }
}

// ---------------------------------------------------------------- what is typed in the forms

export const SLUG_MAX = 64;
export const SLUG_PATTERN = /^[a-z0-9]+(?:-[a-z0-9]+)*$/;
export const TAG_MAX = 40;
export const TAGS_MAX = 20;
export const TITLE_MAX = 200;
export const DESCRIPTION_MAX = 4000;
export const NAME_MAX = 200;

/** A slug made from a title: lowercase ASCII letters and digits, single hyphens, at most `max` long. */
export function slugFromTitle(title: string, max = SLUG_MAX): string {
  const slug = title.normalize('NFKD').replace(/[\u0300-\u036f]/g, '').toLowerCase()
    .replace(/[^a-z0-9]+/g, '-').replace(/^-+|-+$/g, '');
  if (slug.length <= max) return slug;
  const cut = slug.slice(0, max + 1);
  const at = cut.lastIndexOf('-');
  return (at > 0 ? cut.slice(0, at) : slug.slice(0, max)).replace(/-+$/, '');
}

/** What is wrong with a slug, or null when the service takes it. */
export function slugProblem(slug: string): string | null {
  if (slug === '') return 'the slug is empty: give one, such as my-spotlight (it names the preset in links)';
  if (slug.length > SLUG_MAX) return `the slug is ${slug.length} characters long: at most ${SLUG_MAX} are allowed`;
  if (!SLUG_PATTERN.test(slug)) {
    return `the slug '${slug}' is not allowed: use lowercase letters, digits and single hyphens between them, `
      + `such as ${slugFromTitle(slug) || 'my-spotlight'}`;
  }
  return null;
}

/** The tags typed in a box (separated by commas or spaces), or what is wrong with them. */
export function parseTags(text: string): { tags: string[] } | { error: string } {
  const tags: string[] = [];
  for (const raw of text.split(/[,\s]+/)) {
    const tag = raw.trim().toLowerCase();
    if (tag === '' || tags.includes(tag)) continue;
    if (tag.length > TAG_MAX) return { error: `the tag '${tag}' is ${tag.length} characters long: at most ${TAG_MAX} are allowed` };
    if (!SLUG_PATTERN.test(tag)) {
      return { error: `the tag '${tag}' is not allowed: a tag is lowercase letters, digits and single hyphens, `
        + `such as ${slugFromTitle(tag) || 'spot'}; separate tags with commas` };
    }
    tags.push(tag);
  }
  if (tags.length > TAGS_MAX) return { error: `${tags.length} tags: at most ${TAGS_MAX} are allowed` };
  return { tags };
}

// ---------------------------------------------------------------- the service's records

export type Source = 'lesson' | 'instructor';

/** A preset as the list, a read or a write answers it. */
export interface PresetRecord {
  slug: string;
  title: string;
  description: string;
  author: string;
  tags: string[];
  /** ISO time */
  created: string;
  updated: string;
  version: number;
  source: Source;
  /** a lesson's place in the course (null: an instructor's preset, or a lesson on no path) */
  course: CoursePlace | null;
  /** absent in the list */
  scene?: unknown;
}

export type VersionAction = 'create' | 'update' | 'rollback' | 'delete';

export interface VersionSummary {
  version: number;
  action: VersionAction;
  rolled_back_to: number | null;
  written: string;
  title: string;
}

/** One version's whole content. */
export interface VersionRecord extends VersionSummary {
  slug: string;
  description: string;
  author: string;
  tags: string[];
  scene: unknown;
}

export interface VersionList {
  slug: string;
  current_version: number;
  deleted: string | null;
  /** newest first */
  data: VersionSummary[];
}

const str = (v: unknown, fallback = ''): string => (typeof v === 'string' ? v : fallback);
const strings = (v: unknown): string[] => (Array.isArray(v) ? v.filter((t): t is string => typeof t === 'string') : []);
const int = (v: unknown, fallback = 0): number => (typeof v === 'number' && Number.isInteger(v) ? v : fallback);

/** A PresetRecord of the service's JSON, or null when it is none. */
export function asRecord(item: unknown): PresetRecord | null {
  if (typeof item !== 'object' || item === null) return null;
  const o = item as Record<string, unknown>;
  if (typeof o.slug !== 'string') return null;
  const record: PresetRecord = {
    slug: o.slug, title: str(o.title, o.slug), description: str(o.description), author: str(o.author),
    tags: strings(o.tags), created: str(o.created), updated: str(o.updated), version: int(o.version, 1),
    source: o.source === 'instructor' ? 'instructor' : 'lesson', course: asPlace(o.course),
  };
  if (o.scene !== undefined) record.scene = o.scene;
  return record;
}

const ACTIONS: readonly VersionAction[] = ['create', 'update', 'rollback', 'delete'];

function asSummary(item: unknown): VersionSummary | null {
  if (typeof item !== 'object' || item === null) return null;
  const o = item as Record<string, unknown>;
  if (typeof o.version !== 'number') return null;
  const action = ACTIONS.find((a) => a === o.action) ?? 'update';
  return { version: o.version, action, rolled_back_to: typeof o.rolled_back_to === 'number' ? o.rolled_back_to : null,
    written: str(o.written), title: str(o.title) };
}

function asVersion(item: unknown): VersionRecord | null {
  const summary = asSummary(item);
  if (summary === null) return null;
  const o = item as Record<string, unknown>;
  return { ...summary, slug: str(o.slug), description: str(o.description), author: str(o.author), tags: strings(o.tags),
    scene: o.scene };
}

// ---------------------------------------------------------------- requests

/** A write refused because it started from an old version: `current` is the preset as it is now. */
export class StaleVersionError extends ServiceError {
  override name = 'StaleVersionError';

  constructor(message: string, readonly current: PresetRecord | null, readonly currentVersion: number | null) {
    super(message, 409);
  }
}

/**
 * fetch with the words of `request` (service.ts) for a service that cannot be reached or does not
 * answer in time; an answer that is not ok rejects with its message, a stale version's 409 with a
 * StaleVersionError carrying the current preset.
 */
export async function call(url: string, init: RequestInit = {}, timeoutMs = DEFAULT_TIMEOUT_MS): Promise<Response> {
  const response = await fetchAnswer(url, init, timeoutMs);
  if (response.ok) return response;
  const text = await response.text().catch(() => '');
  let body: unknown = null;
  try {
    body = JSON.parse(text) as unknown;
  } catch {
    // not JSON: a proxy's page, say
  }
  const message = serviceMessage(body)
    ?? `the service answered HTTP ${response.status}${response.statusText ? ` ${response.statusText}` : ''}`;
  if (response.status === 409 && (body as { error?: { path?: unknown } } | null)?.error?.path === 'version') {
    const current = asRecord((body as { error: { current?: unknown } }).error.current);
    const header = Number(response.headers.get('X-Current-Version'));
    throw new StaleVersionError(message, current, current?.version ?? (Number.isInteger(header) && header > 0 ? header : null));
  }
  throw new ServiceError(message, response.status);
}

const json = async (response: Response): Promise<unknown> => response.json().catch(() => null) as Promise<unknown>;

function must<T>(value: T | null, what: string): T {
  if (value === null) throw new ServiceError(`the service sent no ${what}`, null);
  return value;
}

/** The API's calls, under `base` (the page's `api/`). */
/** A request's headers (and JSON body) under the instructor's token. */
export function authorized(credentials: Pick<Credentials, 'token'>, body?: unknown): RequestInit {
  const headers: Record<string, string> = { Authorization: `Bearer ${credentials.token}` };
  if (body === undefined) return { headers };
  headers['Content-Type'] = 'application/json';
  return { headers, body: JSON.stringify(body) };
}

export class InstructorApi {
  constructor(private readonly base = 'api/') {}

  private url(...parts: (string | number)[]): string {
    return `${this.base}${parts.map((p) => encodeURIComponent(String(p))).join('/')}`;
  }

  /** Resolves when `token` is the instructor token; rejects with the service's 401/403 message otherwise. */
  async check(token: string): Promise<void> {
    await call(`${this.base}instructor/check`, authorized({ token }));
  }

  async list(): Promise<PresetRecord[]> {
    return (await this.listing()).presets;
  }

  /** The presets, and why the instructors' are missing when the service's database is unreachable. */
  async listing(): Promise<{ presets: PresetRecord[]; unavailable: string | null }> {
    const body = (await json(await call(this.url('presets')))) as { data?: unknown; unavailable?: unknown } | null;
    const items = body?.data;
    if (!Array.isArray(items)) throw new ServiceError('the service sent no list of presets', null);
    return { presets: items.map(asRecord).filter((p): p is PresetRecord => p !== null),
      unavailable: typeof body?.unavailable === 'string' ? body.unavailable : null };
  }

  async get(slug: string): Promise<PresetRecord> {
    return must(asRecord(await json(await call(this.url('presets', slug)))), `preset '${slug}'`);
  }

  async create(credentials: Credentials, fields: { slug: string; title: string; description: string; tags: string[];
    scene: unknown; }): Promise<PresetRecord> {
    const response = await call(this.url('presets'),
      { method: 'POST', ...authorized(credentials, { ...fields, author: credentials.name }) });
    return must(asRecord(await json(response)), 'preset');
  }

  /** An edit from `version`: a StaleVersionError when the preset is at another version now. */
  async update(credentials: Credentials, slug: string, version: number, fields: { title: string; description: string;
    tags: string[]; scene: unknown; }): Promise<PresetRecord> {
    const response = await call(this.url('presets', slug),
      { method: 'PATCH', ...authorized(credentials, { version, ...fields, author: credentials.name }) });
    return must(asRecord(await json(response)), 'preset');
  }

  async rollback(credentials: Credentials, slug: string, toVersion: number, version: number): Promise<PresetRecord> {
    const response = await call(this.url('presets', slug, 'rollback'),
      { method: 'POST', ...authorized(credentials, { to_version: toVersion, version }) });
    return must(asRecord(await json(response)), 'preset');
  }

  async remove(credentials: Credentials, slug: string, version: number): Promise<void> {
    await call(`${this.url('presets', slug)}?version=${version}`, { method: 'DELETE', ...authorized(credentials) });
  }

  async versions(slug: string): Promise<VersionList> {
    const o = (await json(await call(this.url('presets', slug, 'versions')))) as Record<string, unknown> | null;
    if (!Array.isArray(o?.data)) throw new ServiceError(`the service sent no history of preset '${slug}'`, null);
    return { slug, current_version: int(o.current_version), deleted: typeof o.deleted === 'string' ? o.deleted : null,
      data: o.data.map(asSummary).filter((v): v is VersionSummary => v !== null) };
  }

  async version(slug: string, version: number): Promise<VersionRecord> {
    return must(asVersion(await json(await call(this.url('presets', slug, 'versions', version)))),
      `version ${version} of preset '${slug}'`);
  }
}

// ---------------------------------------------------------------- which version the page has

/** Whether two decoded JSON values are equal (key order aside). */
export function sameJson(a: unknown, b: unknown): boolean {
  if (a === b) return true;
  if (typeof a !== 'object' || typeof b !== 'object' || a === null || b === null) return false;
  if (Array.isArray(a) !== Array.isArray(b)) return false;
  const ka = Object.keys(a);
  if (ka.length !== Object.keys(b).length) return false;
  return ka.every((k) => Object.hasOwn(b, k)
    && sameJson((a as Record<string, unknown>)[k], (b as Record<string, unknown>)[k]));
}

/** What the page keeps of a preset it opened: enough to tell which version it is. */
export interface OpenedContent {
  slug: string;
  title: string;
  description: string;
  scene: unknown;
}

export function sameContent(opened: OpenedContent, record: { title: string; description: string; scene?: unknown }): boolean {
  return opened.title === record.title && opened.description === record.description && sameJson(opened.scene, record.scene);
}

/**
 * The version of a preset whose content the page opened (its title, lesson text and scene): the
 * current one when it matches, else the newest of its history that does; null when none does.
 * An edit must name the version it started from, and the page knows only the content, so this
 * finds it; of versions alike in content, the newest is taken (their tags and author, which the
 * page does not show, are then that version's: nothing written by someone else is lost unseen).
 */
export async function versionOf(api: InstructorApi, opened: OpenedContent): Promise<PresetRecord | null> {
  const current = await api.get(opened.slug);
  if (current.source !== 'instructor') return null;
  if (sameContent(opened, current)) return current;
  const history = await api.versions(opened.slug);
  for (const v of history.data) {
    if (v.action === 'delete' || v.title !== opened.title) continue;
    const row = await api.version(opened.slug, v.version);
    if (sameContent(opened, row)) {
      return { ...current, title: row.title, description: row.description, author: row.author, tags: row.tags,
        scene: row.scene, version: v.version, updated: row.written };
    }
  }
  return null;
}

// ---------------------------------------------------------------- what changed between two versions

export interface Change {
  /** `preset`: a field of the preset (title, description, author, tags); `scene`: a path in its scene */
  scope: 'preset' | 'scene';
  /** `title`, or a scene path such as `lights[0].diffuse` */
  path: string;
  /** undefined: there was none (or there is none now) */
  before: unknown;
  after: unknown;
}

export interface VersionContent {
  title: string;
  description: string;
  author: string;
  tags: string[];
  scene: unknown;
}

const isObject = (v: unknown): v is Record<string, unknown> => typeof v === 'object' && v !== null && !Array.isArray(v);
const isLeafArray = (v: unknown): v is unknown[] => Array.isArray(v) && v.every((x) => typeof x !== 'object' || x === null);

/** `path` joined with a key: `lights[0]`, `lights[0].diffuse`. */
function join(path: string, key: string | number): string {
  if (typeof key === 'number') return `${path}[${key}]`;
  return path === '' ? key : `${path}.${key}`;
}

/**
 * The JSON paths where `b` differs from `a`, each with both values: objects are compared key by key
 * (keys of `a` first, then those only `b` has), lists of objects item by item, and a list of plain
 * values (a color, a vector) as one value, so that a color reads `[0.8,0.8,0.8,1] → [1,0,0,1]`.
 * At most `limit` changes are listed (a changed inline mesh can have thousands).
 */
export function jsonChanges(a: unknown, b: unknown, limit = 200, path = '', out: Change[] = []): Change[] {
  if (out.length >= limit || sameJson(a, b)) return out;
  if (isObject(a) && isObject(b)) {
    const keys = [...Object.keys(a), ...Object.keys(b).filter((k) => !Object.hasOwn(a, k))];
    for (const k of keys) jsonChanges(a[k], b[k], limit, join(path, k), out);
    return out;
  }
  if (Array.isArray(a) && Array.isArray(b) && !(isLeafArray(a) && isLeafArray(b))) {
    for (let i = 0; i < Math.max(a.length, b.length); i++) jsonChanges(a[i], b[i], limit, join(path, i), out);
    return out;
  }
  out.push({ scope: 'scene', path, before: a, after: b });
  return out;
}

/**
 * What changed from version `before` to version `after` (before null: `after` is the first, and
 * every field it has is listed as new): the preset's fields, then its scene's paths, at most
 * `limit` of those (`truncated` says there were more). `normalize` fills a scene's defaults first
 * (a scene written with some left out is the same scene).
 */
export function versionChanges(before: VersionContent | null, after: VersionContent, limit = 200,
  normalize: (scene: unknown) => unknown = (s) => s): { changes: Change[]; truncated: boolean } {
  const changes: Change[] = [];
  for (const field of ['title', 'description', 'author', 'tags'] as const) {
    const was = before === null ? undefined : before[field];
    if (!sameJson(was, after[field])) changes.push({ scope: 'preset', path: field, before: was, after: after[field] });
  }
  const scene = jsonChanges(before === null ? undefined : normalize(before.scene), normalize(after.scene), limit + 1);
  return { changes: [...changes, ...scene.slice(0, limit)], truncated: scene.length > limit };
}

/** A value as a change shows it: compact JSON, long ones cut, `(none)` for a missing one. */
export function formatValue(value: unknown, max = 80): string {
  if (value === undefined) return '(none)';
  const text = JSON.stringify(value);
  return text.length <= max ? text : `${text.slice(0, max - 1)}…`;
}

/** `lights[0].diffuse: [0.8,0.8,0.8,1] → [1,0,0,1]` */
export function formatChange(change: Change, max = 80): string {
  return `${change.path}: ${formatValue(change.before, max)} → ${formatValue(change.after, max)}`;
}

// ---------------------------------------------------------------- words

/** A time the way the page writes it: `12 Mar 2025, 14:05` in the reader's zone. */
export function formatTime(iso: string, locale?: string): string {
  const date = new Date(iso);
  if (Number.isNaN(date.getTime())) return iso || 'an unknown time';
  return date.toLocaleString(locale ?? 'en-GB', { dateStyle: 'medium', timeStyle: 'short' });
}

/** The name of whoever wrote a version, for a sentence. */
export function authorName(author: string): string {
  return author.trim() === '' ? 'An instructor who gave no name' : author.trim();
}

/** "<author> changed this preset at <time> (version N)" */
export function staleMessage(current: Pick<PresetRecord, 'author' | 'updated' | 'version'>, locale?: string): string {
  return `${authorName(current.author)} changed this preset at ${formatTime(current.updated, locale)} `
    + `(version ${current.version}).`;
}

export const LESSON_READ_ONLY = 'lessons ship with the lab and are read-only: save a copy as your own preset';
export const NOT_A_PRESET = 'this scene is not one of the instructors\' presets: save it as a preset first '
  + '(or open one from Scenes…)';

/** Why the current scene's preset cannot be edited, rolled back or deleted; null when it can. */
export function editRefusal(preset: { source: Source } | null): string | null {
  if (preset === null) return NOT_A_PRESET;
  return preset.source === 'lesson' ? LESSON_READ_ONLY : null;
}

/** How an action (`create`, …) of a version is said in the history. */
export function actionWords(v: Pick<VersionSummary, 'action' | 'rolled_back_to'>): string {
  switch (v.action) {
    case 'create': return 'created';
    case 'update': return 'edited';
    case 'rollback': return v.rolled_back_to === null ? 'rolled back' : `rolled back to version ${v.rolled_back_to}`;
    case 'delete': return 'deleted';
  }
}
