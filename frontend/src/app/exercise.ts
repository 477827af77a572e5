/**
 * Exercises (issue 12): an instructor's start scene, a target drawn by the reference renderer, and
 * the few parameters the student may change to make the one look like the other. This module is
 * the page's side of the exercises (README.md, "Exercises in the page") without the DOM: the API calls,
 * the lock on every other path of the scene (the service refuses a locked change too, with the same
 * words), the paths that differ between two scenes and the paths a scene has, the feedback and the
 * figures in words, the student's name for the tab, and how the target and the canvas share the frame.
 */
import { parseScene, SceneError, type FilledScene } from '../scene';
import { sameValue, type Editor } from './controls/form';
import { getAt, setAt, type Path } from './dom';
import { fieldInfo, glName } from './fields';
import { lightName } from './gl-call';
import { formatPercent, MIN_MATCHING, TOLERANCE } from './comparison';
import rule from './comparison-rule.gen.json';
import { authorized, call, type Credentials } from './instructor';
import { ServiceError } from './service';

// ---------------------------------------------------------------- paths

/** `"lights.0.diffuse"` as a path: `['lights', 0, 'diffuse']` (digits are indices). */
export function parsePath(key: string): Path {
  if (key === '') return [];
  return key.split('.').map((p) => (/^\d+$/.test(p) ? Number(p) : p));
}

/** Whether `path` is one of `unlocked` or lies under one ("lights.1" unlocks "lights.1.diffuse.0"). */
export function isUnlocked(path: string, unlocked: readonly string[]): boolean {
  return unlocked.some((u) => u !== '' && (path === u || path.startsWith(`${u}.`)));
}

const isRecord = (v: unknown): v is Record<string, unknown> => typeof v === 'object' && v !== null && !Array.isArray(v);

/**
 * Where `a` and `b` differ, field by field: a record with the same fields and a list of records of
 * the same length are looked into; anything else that differs (a color, a vector, a list grown or
 * shrunk, a mesh of another kind, null against a value) is one path. `skip`: paths not looked into.
 */
function differences(a: unknown, b: unknown, at: string, out: string[], limit: number,
  skip: (path: string) => boolean): void {
  if (out.length >= limit || (at !== '' && skip(at)) || sameValue(a, b)) return;
  const join = (k: string | number): string => (at === '' ? String(k) : `${at}.${k}`);
  if (isRecord(a) && isRecord(b)) {
    const ka = Object.keys(a);
    const kb = Object.keys(b);
    if (ka.length === kb.length && ka.every((k) => Object.hasOwn(b, k))) {
      for (const k of ka) differences(a[k], b[k], join(k), out, limit, skip);
      return;
    }
  } else if (Array.isArray(a) && Array.isArray(b) && a.length === b.length && a.some(isRecord)) {
    a.forEach((item, n) => { differences(item, b[n], join(n), out, limit, skip); });
    return;
  }
  out.push(at);
}

/** The paths whose values differ between `start` and `target` (filled scenes): what the student must find. */
export function differingPaths(start: unknown, target: unknown, limit = 200): string[] {
  const out: string[] = [];
  differences(start, target, '', out, limit, () => false);
  return out;
}

/** The paths of `value` (a change at `at`) that differ from `start` outside the unlocked paths. */
export function lockedChanges(start: unknown, value: unknown, at: string, unlocked: readonly string[],
  limit = 5): string[] {
  const out: string[] = [];
  if (at !== '' && isUnlocked(at, unlocked)) return out;
  differences(start, value, at, out, limit, (path) => isUnlocked(path, unlocked));
  return out;
}

/** One path the instructor can unlock, with what the page calls it. */
export interface ParameterPath {
  path: string;
  /** the OpenGL name (GL_SHININESS), or what the group is */
  gl: string;
  /** where it is and what it is: "objects[0] (sphere): shininess" */
  label: string;
}

/** "objects[0]", "GL_LIGHT1", "" for a path on the scene itself. */
function owner(path: Path): string {
  if (path[0] === 'lights' && typeof path[1] === 'number') return lightName(path[1]);
  if (path[0] === 'objects' && typeof path[1] === 'number') return `objects[${path[1]}]`;
  return '';
}

/** The OpenGL name of a path as the author's list shows it (a group: what it holds). */
export function pathName(key: string): string {
  const path = parsePath(key);
  if (key === 'camera') return 'gluLookAt + projection';
  if (key === 'lights') return 'every light';
  if (key === 'objects') return 'every object';
  if (path.length === 2 && path[0] === 'lights') return lightName(path[1] as number);
  if (path.length === 2 && path[0] === 'objects') return `objects[${String(path[1])}]`;
  if (key.endsWith('.material') && path.length === 3) return 'glMaterial';
  const name = glName(path);
  return name === key ? key.split('.').slice(-1)[0] ?? key : name;
}

/** What a path is, in words, with its owner: "GL_LIGHT0: diffuse color", "objects[0]: shininess". */
export function pathLabel(key: string): string {
  const path = parsePath(key);
  const who = owner(path);
  let what: string;
  if (key === 'camera') what = 'the whole camera: orbiting the image is allowed';
  else if (key === 'lights' || key === 'objects') what = 'adding, removing and changing them';
  else if (path.length === 2) what = 'everything about it';
  else if (key.endsWith('.material') && path.length === 3) what = 'the whole material';
  else what = fieldInfo(path)?.label ?? key;
  return who === '' ? what : `${who}: ${what}`;
}

/** Every path of `scene` an exercise can unlock: each field (a color or vector whole), and the groups. */
export function parameterPaths(scene: FilledScene): ParameterPath[] {
  const out: string[] = ['camera'];
  const walk = (v: unknown, at: string): void => {
    if (isRecord(v)) {
      for (const [k, child] of Object.entries(v)) walk(child, at === '' ? k : `${at}.${k}`);
      return;
    }
    if (Array.isArray(v) && v.some(isRecord)) {
      v.forEach((item, n) => { walk(item, `${at}.${n}`); });
      return;
    }
    if (at !== 'format') out.push(at);
  };
  scene.lights.forEach((_, i) => { out.push(`lights.${i}`); });
  scene.objects.forEach((_, k) => { out.push(`objects.${k}.material`); });
  walk(scene, '');
  return [...new Set(out)].map((path) => ({ path, gl: pathName(path), label: pathLabel(path) }));
}

/** The entries of `paths` that every word of `query` matches (path, OpenGL name or label), at most `max`. */
export function searchPaths(paths: readonly ParameterPath[], query: string, max = 40): ParameterPath[] {
  const words = query.toLowerCase().split(/\s+/).filter((w) => w !== '');
  const hits = paths.filter((p) => {
    const text = `${p.path} ${p.gl} ${p.label}`.toLowerCase();
    return words.every((w) => text.includes(w));
  });
  return hits.slice(0, max);
}

// ---------------------------------------------------------------- the lock

/** What a locked change is told: the path, and what may change instead. */
export function lockMessage(path: string, unlocked: readonly string[]): SceneError {
  const allowed = unlocked.length === 0 ? 'nothing can change' : `you may change ${unlocked.join(', ')}`;
  return new SceneError(path, `locked in this exercise (${allowed})`);
}

/**
 * The exercise's lock on the scene: every path but the unlocked ones keeps its start value. Open
 * (no exercise) until `set`.
 */
export class ExerciseLock {
  private state: { start: FilledScene; unlocked: readonly string[] } | null = null;

  set(start: FilledScene, unlocked: readonly string[]): void {
    this.state = { start, unlocked: [...unlocked] };
  }

  clear(): void {
    this.state = null;
  }

  get active(): boolean {
    return this.state !== null;
  }

  get unlocked(): readonly string[] {
    return this.state?.unlocked ?? [];
  }

  /** Whether the control of `path` may change it (always, without an exercise). */
  editable(path: string): boolean {
    return this.state === null || isUnlocked(path, this.state.unlocked);
  }

  /** Whether the camera may move (orbit, Home): only with "camera" (or all of it under it) unlocked. */
  get cameraFree(): boolean {
    return this.editable('camera');
  }

  /** The error of setting `value` at `path`, or null when only unlocked paths change. */
  refusal(path: Path, value: unknown): SceneError | null {
    if (this.state === null) return null;
    const key = path.join('.');
    const [first] = lockedChanges(getAt(this.state.start, path), value, key, this.state.unlocked, 1);
    return first === undefined ? null : lockMessage(first === '' ? 'scene' : first, this.state.unlocked);
  }

  /** The error of opening the whole scene `data` (validated first), or null when it may be opened. */
  sceneRefusal(data: unknown): SceneError | null {
    if (this.state === null) return null;
    const scene = parseScene(data);
    const [first] = lockedChanges(this.state.start, scene, '', this.state.unlocked, 1);
    return first === undefined ? null : lockMessage(first, this.state.unlocked);
  }
}

/**
 * `editor` behind the exercise's lock: a change of a locked path changes nothing and returns its
 * error (a control shows it under itself); `refused` hears of it too (an orbit has no line of its own).
 */
export function guardEditor(editor: Editor, lock: ExerciseLock, refused: (err: SceneError) => void): Editor {
  return {
    scene: () => editor.scene(),
    set: (path, value, gesture, select) => {
      if (lock.active && !sameValue(getAt(editor.scene(), path), value)) {
        const err = lock.refusal(path, value);
        if (err !== null) {
          refused(err);
          return err;
        }
      }
      return editor.set(path, value, gesture, select);
    },
    end: (gesture) => { editor.end(gesture); },
    point: (path, by) => { editor.point(path, by); },
    view: editor.view,
    select: (patch) => { editor.select(patch); },
  };
}

/** The light and object to select first: those of the first unlocked path that names one. */
export function firstSelection(unlocked: readonly string[]): { light?: number; object?: number } {
  const out: { light?: number; object?: number } = {};
  for (const key of unlocked) {
    const path = parsePath(key);
    if (path[0] === 'lights' && typeof path[1] === 'number' && out.light === undefined) out.light = path[1];
    if (path[0] === 'objects' && typeof path[1] === 'number' && out.object === undefined) out.object = path[1];
  }
  return out;
}

/** A copy of `scene` with `value` at the dotted `key` (for tests and the author's preview). */
export function withValue(scene: FilledScene, key: string, value: unknown): FilledScene {
  return setAt(scene, parsePath(key), value);
}

// ---------------------------------------------------------------- the service's records

export interface Tolerance {
  /** 1/255 steps a channel may differ by and still match: within TOLERANCE_LIMITS.max_channel_diff */
  max_channel_diff: number;
  /** the share of each image's pixels that must match: within TOLERANCE_LIMITS.min_matching */
  min_matching: number;
}

/** The format's own rule ("Comparing two images of one scene"). */
export const FORMAT_RULE: Tolerance = { max_channel_diff: TOLERANCE, min_matching: MIN_MATCHING };

type Limits = readonly [lo: number, hi: number];

function limits(name: string, range: readonly number[]): Limits {
  const [lo, hi] = range;
  if (range.length !== 2 || lo === undefined || hi === undefined || !(lo <= hi)) {
    throw new Error(`comparison-rule.gen.json: exercise_limits.${name} is ${JSON.stringify(range)}, not [lo, hi]`);
  }
  return [lo, hi];
}

/** How far an exercise may loosen the rule (lightlab.exercises, written out by scripts/gen_vectors.py): [lo, hi]. */
export const TOLERANCE_LIMITS: Readonly<Record<keyof Tolerance, Limits>> = {
  max_channel_diff: limits('max_channel_diff', rule.exercise_limits.max_channel_diff),
  min_matching: limits('min_matching', rule.exercise_limits.min_matching),
};

/** What a student gets: no target scene. */
export interface ExercisePublic {
  slug: string;
  title: string;
  description: string;
  version: number;
  start_scene: unknown;
  unlocked: string[];
  hints: Record<string, string>;
  tolerance: Tolerance | null;
  /** the reference render of the target, an address under the service's root */
  target_image: string;
}

export interface ExerciseFull extends ExercisePublic {
  target_scene: unknown;
  author: string;
  created: string;
  updated: string;
}

export interface ExerciseSummary {
  slug: string;
  title: string;
  version: number;
  updated: string;
  author: string;
}

export interface TermFinding {
  term: 'emission' | 'global_ambient' | 'ambient' | 'diffuse' | 'specular';
  light: number | null;
  share: number;
  box: [number, number, number, number];
  where: string;
  message: string;
  parameters: string[];
}

export interface MistakeFinding {
  kind: string;
  light: number | null;
  message: string;
}

export interface Feedback {
  message: string;
  terms: TermFinding[];
  mistake: MistakeFinding | null;
}

/** The figures of a check (the comparison as /api/compare answers it, heatmap aside). */
export interface CheckFigures {
  width: number;
  height: number;
  matching_fraction: number;
  non_matching: number;
  non_matching_inside: number;
  max_channel_difference: number;
  mean_absolute_error: number;
  differing_pixels: number;
  psnr: number | null;
}

export interface CheckResult {
  passed: boolean;
  comparison: CheckFigures;
  /** a data: URL */
  heatmap: string;
  feedback: Feedback | null;
  message: string;
  attempt: { id: number | string; at: string; first_success: boolean };
}

export interface Attempt {
  id: number | string;
  name: string;
  at: string;
  passed: boolean;
  message: string;
  /** from the service when it says; else worked out from the list (see `withFirstSuccess`) */
  first_success: boolean;
}

const str = (v: unknown): string => (typeof v === 'string' ? v : '');
const num = (v: unknown): number => (typeof v === 'number' && Number.isFinite(v) ? v : 0);
const TERMS = ['emission', 'global_ambient', 'ambient', 'diffuse', 'specular'] as const;

function bad(what: string, field: string): never {
  throw new ServiceError(`the service's ${what} has no valid ${field}`, null);
}

function asTolerance(v: unknown): Tolerance | null {
  if (!isRecord(v)) return null;
  if (typeof v.max_channel_diff !== 'number' || typeof v.min_matching !== 'number') return null;
  return { max_channel_diff: v.max_channel_diff, min_matching: v.min_matching };
}

/** An exercise as GET /api/exercises/{slug} answers it; a ServiceError naming the first field that is not as documented. */
export function parseExercise(body: unknown): ExercisePublic & Partial<ExerciseFull> {
  if (!isRecord(body)) bad('exercise', 'body');
  if (typeof body.slug !== 'string' || body.slug === '') bad('exercise', 'slug');
  if (!Array.isArray(body.unlocked) || !body.unlocked.every((u) => typeof u === 'string')) bad('exercise', 'unlocked');
  if (!isRecord(body.start_scene)) bad('exercise', 'start_scene');
  if (typeof body.target_image !== 'string') bad('exercise', 'target_image');
  const hints: Record<string, string> = {};
  if (isRecord(body.hints)) for (const [k, v] of Object.entries(body.hints)) if (typeof v === 'string' && v !== '') hints[k] = v;
  return {
    slug: body.slug, title: str(body.title) || body.slug, description: str(body.description), version: num(body.version),
    start_scene: body.start_scene, unlocked: body.unlocked, hints, tolerance: asTolerance(body.tolerance),
    target_image: body.target_image,
    ...(body.target_scene !== undefined ? { target_scene: body.target_scene } : {}),
    ...(typeof body.author === 'string' ? { author: body.author } : {}),
    ...(typeof body.created === 'string' ? { created: body.created } : {}),
    ...(typeof body.updated === 'string' ? { updated: body.updated } : {}),
  };
}

function asTerm(v: unknown): TermFinding | null {
  if (!isRecord(v) || !TERMS.includes(v.term as TermFinding['term'])) return null;
  const box = Array.isArray(v.box) && v.box.length === 4 && v.box.every((n) => typeof n === 'number')
    ? v.box as [number, number, number, number] : [0, 0, 0, 0] as [number, number, number, number];
  return {
    term: v.term as TermFinding['term'], light: typeof v.light === 'number' ? v.light : null, share: num(v.share), box,
    where: str(v.where), message: str(v.message),
    parameters: Array.isArray(v.parameters) ? v.parameters.filter((p): p is string => typeof p === 'string') : [],
  };
}

export function parseFeedback(v: unknown): Feedback | null {
  if (!isRecord(v)) return null;
  const terms = Array.isArray(v.terms) ? v.terms.map(asTerm).filter((t): t is TermFinding => t !== null) : [];
  const m = v.mistake;
  const mistake = isRecord(m) && typeof m.message === 'string'
    ? { kind: str(m.kind), light: typeof m.light === 'number' ? m.light : null, message: m.message } : null;
  return { message: str(v.message), terms, mistake };
}

/** The answer of POST /api/exercises/{slug}/check, checked. */
export function parseCheckResult(body: unknown): CheckResult {
  if (!isRecord(body)) bad('check', 'body');
  if (typeof body.passed !== 'boolean') bad('check', 'passed');
  const c = body.comparison;
  if (!isRecord(c) || typeof c.matching_fraction !== 'number') bad('check', 'comparison');
  const heatmap = typeof body.heatmap === 'string' && body.heatmap !== '' ? body.heatmap
    : typeof c.heatmap_png_base64 === 'string' ? `data:image/png;base64,${c.heatmap_png_base64}` : '';
  const a = isRecord(body.attempt) ? body.attempt : {};
  return {
    passed: body.passed,
    comparison: {
      width: num(c.width), height: num(c.height), matching_fraction: c.matching_fraction, non_matching: num(c.non_matching),
      non_matching_inside: num(c.non_matching_inside), max_channel_difference: num(c.max_channel_difference),
      mean_absolute_error: num(c.mean_absolute_error), differing_pixels: num(c.differing_pixels),
      psnr: typeof c.psnr === 'number' ? c.psnr : null,
    },
    heatmap, feedback: parseFeedback(body.feedback), message: str(body.message),
    attempt: { id: typeof a.id === 'number' || typeof a.id === 'string' ? a.id : '', at: str(a.at), first_success: a.first_success === true },
  };
}

/**
 * `attempts` (oldest or newest first) each with `first_success`: as the service says, else true for
 * each name's earliest passing attempt.
 */
export function withFirstSuccess(attempts: readonly (Omit<Attempt, 'first_success'> & { first_success?: boolean })[]): Attempt[] {
  const earliest = new Map<string, { at: number; id: Attempt['id'] }>();
  for (const a of attempts) {
    if (!a.passed) continue;
    const at = Date.parse(a.at);
    const seen = earliest.get(a.name);
    if (seen === undefined || at < seen.at) earliest.set(a.name, { at, id: a.id });
  }
  return attempts.map((a) => ({ ...a, first_success: typeof a.first_success === 'boolean' ? a.first_success
    : a.passed && earliest.get(a.name)?.id === a.id }));
}

export function parseAttempts(body: unknown): Attempt[] {
  const items = isRecord(body) ? body.data : null;
  if (!Array.isArray(items)) bad('list of attempts', 'data');
  return withFirstSuccess(items.filter(isRecord).map((o) => ({
    id: typeof o.id === 'number' || typeof o.id === 'string' ? o.id : '', name: str(o.name), at: str(o.at),
    passed: o.passed === true, message: str(o.message),
    ...(typeof o.first_success === 'boolean' ? { first_success: o.first_success } : {}),
  })));
}

export function parseSummaries(body: unknown): ExerciseSummary[] {
  const items = isRecord(body) ? body.data : null;
  if (!Array.isArray(items)) bad('list of exercises', 'data');
  return items.filter(isRecord).filter((o) => typeof o.slug === 'string').map((o) => ({
    slug: o.slug as string, title: str(o.title) || (o.slug as string), version: num(o.version), updated: str(o.updated),
    author: str(o.author),
  }));
}

/** What POST /api/exercises takes. */
export interface NewExercise {
  slug: string;
  /** the instructor's name */
  author: string;
  title: string;
  description: string;
  start_scene: unknown;
  target_scene: unknown;
  unlocked: string[];
  hints: Record<string, string>;
  tolerance: Tolerance | null;
}

export const STUDENT_NAME_MAX = 80;

/** The multipart body of a check: the scene as a text field, the snapshot as a PNG file, the name. */
export function checkForm(scene: unknown, png: Blob, name: string): FormData {
  const form = new FormData();
  form.append('scene', JSON.stringify(scene));
  form.append('image', png.type === 'image/png' ? png : new Blob([png], { type: 'image/png' }), 'snapshot.png');
  form.append('name', name);
  return form;
}

/** The exercise API's calls, under `base` (the page's `api/`). */
export class ExerciseApi {
  constructor(private readonly base = 'api/') {}

  private url(...parts: (string | number)[]): string {
    return `${this.base}${['exercises', ...parts].map((p) => encodeURIComponent(String(p))).join('/')}`;
  }

  /** What a student gets (never with a token: the target scene stays with the service). */
  async get(slug: string): Promise<ExercisePublic> {
    return parseExercise(await (await call(this.url(slug))).json().catch(() => null));
  }

  /** The whole exercise, target scene included (the token's). */
  async getFull(credentials: Credentials, slug: string): Promise<ExercisePublic & Partial<ExerciseFull>> {
    const response = await call(`${this.url(slug)}?full=1`, authorized(credentials));
    return parseExercise(await response.json().catch(() => null));
  }

  async list(credentials: Credentials): Promise<ExerciseSummary[]> {
    const response = await call(`${this.base}exercises`, authorized(credentials));
    return parseSummaries(await response.json().catch(() => null));
  }

  async create(credentials: Credentials, exercise: NewExercise): Promise<ExercisePublic> {
    const response = await call(`${this.base}exercises`, { method: 'POST', ...authorized(credentials, exercise) });
    return parseExercise(await response.json().catch(() => null));
  }

  async check(slug: string, scene: unknown, png: Blob, name: string): Promise<CheckResult> {
    const response = await call(this.url(slug, 'check'), { method: 'POST', body: checkForm(scene, png, name) });
    return parseCheckResult(await response.json().catch(() => null));
  }

  async attempts(credentials: Credentials, slug: string): Promise<Attempt[]> {
    const response = await call(this.url(slug, 'attempts'), authorized(credentials));
    return parseAttempts(await response.json().catch(() => null));
  }

  async attemptsCsv(credentials: Credentials, slug: string): Promise<Blob> {
    const response = await call(`${this.url(slug, 'attempts')}?format=csv`, authorized(credentials));
    return response.blob();
  }
}

/** The target image's address relative to the page (the service names it from its root). */
export function targetImageUrl(targetImage: string): string {
  return targetImage.startsWith('/') ? targetImage.slice(1) : targetImage;
}

/** The student's link of exercise `slug`, on the page at `href` (its other parameters and hash dropped). */
export function exerciseLink(slug: string, href: string): string {
  const url = new URL(href);
  url.search = '';
  url.hash = '';
  url.searchParams.set('exercise', slug);
  return url.href;
}

// ---------------------------------------------------------------- what the instructor types

export interface ToleranceInput {
  looser: boolean;
  maxChannelDiff: string;
  minMatching: string;
}

/** The tolerance typed in the form (null: the format's rule), or what is wrong with it. */
export function parseTolerance(input: ToleranceInput): { tolerance: Tolerance | null } | { error: string; field: string } {
  if (!input.looser) return { tolerance: null };
  const diff = Number(input.maxChannelDiff);
  const [dMin, dMax] = TOLERANCE_LIMITS.max_channel_diff;
  if (input.maxChannelDiff.trim() === '' || !Number.isInteger(diff) || diff < dMin || diff > dMax) {
    return { field: 'max_channel_diff', error: `tolerance.max_channel_diff is '${input.maxChannelDiff}': give a whole `
      + `number of 1/255 steps from ${dMin} (the format's rule) to ${dMax}` };
  }
  const share = Number(input.minMatching);
  const [sMin, sMax] = TOLERANCE_LIMITS.min_matching;
  if (input.minMatching.trim() === '' || !Number.isFinite(share) || share < sMin || share > sMax) {
    return { field: 'min_matching', error: `tolerance.min_matching is '${input.minMatching}': give a share of the `
      + `pixels from ${sMin} to ${sMax} (the format's rule)` };
  }
  return { tolerance: { max_channel_diff: diff, min_matching: share } };
}

/** The hints of the unlocked paths that have one (trimmed). */
export function hintsOf(unlocked: readonly string[], typed: Readonly<Record<string, string>>): Record<string, string> {
  const out: Record<string, string> = {};
  for (const path of unlocked) {
    const text = typed[path]?.trim() ?? '';
    if (text !== '') out[path] = text;
  }
  return out;
}

/** Unlocked paths without one that lies under another (["lights.0", "lights.0.diffuse"] → ["lights.0"]). */
export function tidyUnlocked(paths: readonly string[]): string[] {
  const unique = [...new Set(paths)];
  return unique.filter((p) => !unique.some((q) => q !== p && isUnlocked(p, [q])));
}

// ---------------------------------------------------------------- the student's side

export const STUDENT_NAME_KEY = 'lightlab.student-name';

/** The name the student typed in this tab ('' when none, or no storage). */
export function savedName(storage: Pick<Storage, 'getItem'> | null): string {
  try {
    return storage?.getItem(STUDENT_NAME_KEY) ?? '';
  } catch {
    return '';
  }
}

export function saveName(storage: Pick<Storage, 'setItem'> | null, name: string): void {
  try {
    storage?.setItem(STUDENT_NAME_KEY, name);
  } catch {
    // storage refused (a sandboxed frame): the box keeps it for this page
  }
}

/** What is wrong with the name typed, or null. */
export function nameProblem(name: string): string | null {
  const n = name.trim();
  if (n === '') return 'Give your name before checking: your instructor sees it with each attempt.';
  if (n.length > STUDENT_NAME_MAX) return `Your name is ${n.length} characters long: at most ${STUDENT_NAME_MAX} are allowed.`;
  return null;
}

/** A term of the lighting equation as the feedback names it. */
export function termName(term: TermFinding['term'], light: number | null): string {
  switch (term) {
    case 'emission': return 'The emission (GL_EMISSION)';
    case 'global_ambient': return 'The global ambient (GL_LIGHT_MODEL_AMBIENT)';
    default: return light === null ? `The ${term} term` : `${lightName(light)}'s ${term} term`;
  }
}

/** A term of the feedback as one item: what, where and how much, the message, the parameters to look at. */
export interface FeedbackItem {
  term: TermFinding['term'];
  light: number | null;
  title: string;
  /** "62% of the difference, around the highlight" */
  where: string;
  message: string;
  /** "Look at GL_SHININESS." ('' when none) */
  look: string;
}

export function feedbackItems(feedback: Feedback): FeedbackItem[] {
  return feedback.terms.map((t) => {
    const share = `${Math.round(t.share * 100)}% of the difference`;
    return {
      term: t.term, light: t.light, title: termName(t.term, t.light),
      where: t.where === '' ? share : `${share}, ${t.where}`,
      message: t.message,
      // said once: a message that names every parameter already says where to look
      look: t.parameters.length === 0 || t.parameters.every((p) => t.message.includes(p)) ? ''
        : `Look at ${t.parameters.join(', ')}.`,
    };
  });
}

/** The verdict of a check in a few words. */
export function checkHeadline(result: CheckResult): { headline: string; detail: string } {
  if (result.passed) {
    return { headline: 'Matches', detail: result.message || 'Your image matches the target.' };
  }
  // the badge says "Not yet": the service's sentence need not say it again
  const rest = result.message.replace(/^not yet[:,.]?\s*/i, '');
  return { headline: 'Not yet', detail: rest === '' ? 'Your image does not match the target yet.'
    : `${rest.charAt(0).toUpperCase()}${rest.slice(1)}` };
}

export interface FigureLine {
  key: string;
  label: string;
  value: string;
  note: string;
  failing: boolean;
}

/** The figures of a check, measured against the exercise's tolerance (null: the format's rule). */
export function checkFigures(f: CheckFigures, tolerance: Tolerance | null): FigureLine[] {
  const rule = tolerance ?? FORMAT_RULE;
  const count = (n: number): string => n.toLocaleString('en');
  // a looser tolerance loosens the two figures; no non-matching pixel inside a triangle stays the rule
  return [
    { key: 'matching', label: 'Pixels matching the target', value: formatPercent(f.matching_fraction),
      note: `at least ${formatPercent(rule.min_matching)} needed`, failing: f.matching_fraction < rule.min_matching },
    { key: 'inside', label: 'Non-matching inside triangles', value: count(f.non_matching_inside),
      note: 'must be 0', failing: f.non_matching_inside > 0 },
    { key: 'max', label: 'Largest channel difference', value: `${f.max_channel_difference} / 255`,
      note: `a pixel matches within ${rule.max_channel_diff} / 255`, failing: false },
    { key: 'mae', label: 'Mean absolute error', value: `${f.mean_absolute_error.toFixed(3)} / 255`,
      note: 'over all pixels and channels', failing: false },
    { key: 'differing', label: 'Pixels not identical', value: count(f.differing_pixels),
      note: `of ${count(f.width * f.height)} (${f.width} × ${f.height})`, failing: false },
  ];
}

/** The unlocked paths in words, for the task line: "GL_SHININESS (objects[0]: shininess)". */
export function unlockedWords(unlocked: readonly string[]): string[] {
  return unlocked.map((p) => `${pathName(p)} (${pathLabel(p)})`);
}

// ---------------------------------------------------------------- the target beside the canvas

/**
 * How `count` images `width` × `height` share a frame `availableWidth` × `availableHeight` with
 * `gap` between them: side by side (`across` = count) or one above the other (`across` = 1),
 * whichever shows them larger (`sideBySide`: side by side, where height is what is short), never
 * larger than their own size.
 */
export function fitImages(count: number, width: number, height: number, availableWidth: number, availableHeight: number,
  gap = 8, sideBySide = false): { zoom: number; across: number } {
  const zoomFor = (across: number): number => {
    const down = Math.ceil(count / across);
    return Math.min(1, Math.max(0, availableWidth - gap * (across - 1)) / (across * width),
      Math.max(0, availableHeight - gap * (down - 1)) / (down * height));
  };
  if (count <= 1) return { zoom: zoomFor(1), across: 1 };
  const side = zoomFor(count);
  if (sideBySide) return { zoom: side, across: count };
  const stacked = zoomFor(1);
  return stacked > side ? { zoom: stacked, across: 1 } : { zoom: side, across: count };
}

// ---------------------------------------------------------------- which control changes what

/** What a control of the panels says about itself (its data attributes). */
export interface ControlAttrs {
  /** data-path: the scene path the control sets */
  path?: string | undefined;
  /** data-key: a button or menu of no scene path */
  key?: string | undefined;
  /** data-role */
  role?: string | undefined;
  /** data-light, data-object of a navigation button */
  light?: string | undefined;
  object?: string | undefined;
  /** data-field of the nearest row around it */
  field?: string | undefined;
}

/**
 * What a control does: `edit` a path (shown only when that path is unlocked), `navigate` (select a
 * light, an object or a tab: shown when something under `scope` is unlocked, `*` for any index), or
 * nothing the lock knows (hidden in an exercise).
 */
export type ControlScope = { kind: 'edit'; path: string } | { kind: 'navigate'; scope: string } | { kind: 'unknown' };

/** An object's row selects what the Objects section shows of it: its material is shown (and picked) in Material. */
const MATERIAL_PATH = /^objects\.\d+\.material(?:\.|$)/;

export function controlScope(c: ControlAttrs, view: { object: number }): ControlScope {
  if (c.role === 'select-light' && c.light !== undefined) return { kind: 'navigate', scope: `lights.${c.light}` };
  if (c.role === 'select-object' && c.object !== undefined) return { kind: 'navigate', scope: `objects.${c.object}.!material` };
  if (c.key === 'material-object') return { kind: 'navigate', scope: 'objects.*.material' };
  if (c.key?.startsWith('material-tab-') === true) return { kind: 'navigate', scope: `objects.${view.object}.material` };
  if (c.path !== undefined && c.path !== '') {
    // the point / directional / spot switch sets GL_POSITION's w (and the cone): the lock judges each change
    const kind = /^(lights\.\d+)\.kind$/.exec(c.path);
    return { kind: 'edit', path: kind === null ? c.path : `${kind[1]}.position` };
  }
  const key = c.key ?? '';
  const light = /^(?:reset|remove)-light-(\d+)$/.exec(key);
  if (light !== null) return { kind: 'edit', path: key.startsWith('reset') ? `lights.${light[1]}` : 'lights' };
  if (key === 'add-light') return { kind: 'edit', path: 'lights' };
  if (key === 'reset-material' || key === 'material-library') return { kind: 'edit', path: `objects.${view.object}.material` };
  if (/^object-\d+-(?:up|down|remove)$/.test(key) || /^add-[a-z]+$/.test(key)) return { kind: 'edit', path: 'objects' };
  if (c.field !== undefined && c.field !== '') return { kind: 'edit', path: c.field };
  return { kind: 'unknown' };
}

/** Whether something under `scope` (a path, `*` for any index) is unlocked, or `scope` lies under an unlocked path. */
export function scopeOpen(scope: string, unlocked: readonly string[]): boolean {
  // `.!material`: the scope without its material (an object's row in Objects)
  const besides = scope.endsWith('.!material');
  const s = (besides ? scope.slice(0, -'.!material'.length) : scope).split('.');
  return unlocked.filter((u) => !besides || !MATERIAL_PATH.test(u)).some((u) => {
    const p = u.split('.');
    const n = Math.min(s.length, p.length);
    for (let i = 0; i < n; i++) {
      if (s[i] === '*' ? !/^\d+$/.test(p[i] ?? '') : s[i] !== p[i]) return false;
    }
    return true;
  });
}
