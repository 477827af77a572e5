/**
 * Presets from the service: `GET /api/presets` (the list) and `GET /api/presets/{slug}` (one, with
 * its lesson text, `description`, and its `scene`).
 */
import { request } from './service';

export interface PresetSummary {
  slug: string;
  title: string;
  /** the lesson text (what to look at and what to try) */
  description: string;
  /** `lesson`: shipped with the lab; `instructor`: written by an instructor */
  source: 'lesson' | 'instructor';
}

function asSummary(item: unknown): PresetSummary | null {
  if (typeof item === 'string') return { slug: item, title: item, description: '', source: 'lesson' };
  if (typeof item !== 'object' || item === null) return null;
  const o = item as Record<string, unknown>;
  if (typeof o.slug !== 'string') return null;
  const title = typeof o.title === 'string' && o.title ? o.title : typeof o.name === 'string' ? o.name : o.slug;
  return { slug: o.slug, title, description: typeof o.description === 'string' ? o.description : '',
    source: o.source === 'instructor' ? 'instructor' : 'lesson' };
}

/** The presets the service offers (`{"data": [...]}`, or a plain array). */
export async function listPresets(base = 'api/'): Promise<PresetSummary[]> {
  const response = await request(`${base}presets`);
  const body = (await response.json()) as unknown;
  const items = Array.isArray(body)
    ? body
    : ((body as Record<string, unknown> | null)?.data ?? (body as Record<string, unknown> | null)?.presets);
  if (!Array.isArray(items)) throw new Error('the service sent no list of presets');
  return items.map(asSummary).filter((p): p is PresetSummary => p !== null);
}

/** One preset: its title, its lesson text and its scene (not validated yet). */
export interface Preset extends PresetSummary {
  scene: unknown;
}

/** One preset, with its scene. */
export async function fetchPreset(slug: string, base = 'api/'): Promise<Preset> {
  const response = await request(`${base}presets/${encodeURIComponent(slug)}`);
  const body = await response.json().catch(() => null) as unknown;
  const o = (body ?? {}) as Record<string, unknown>;
  if (o.scene === undefined) throw new Error(`the service sent no scene for preset '${slug}'`);
  return {
    slug,
    title: typeof o.title === 'string' ? o.title : slug,
    description: typeof o.description === 'string' ? o.description : '',
    source: o.source === 'instructor' ? 'instructor' : 'lesson',
    scene: o.scene,
  };
}
