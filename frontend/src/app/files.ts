/**
 * Files in and out of the page: a scene saved as a JSON file and opened again (by the file
 * picker or by dropping it on the page), and mesh files uploaded to the service
 * (`POST /api/meshes`) to draw as `{"asset": id}`. The meshes offered are the shipped ones
 * (`GET /api/meshes`) and those uploaded from this browser (kept in its local storage).
 */
import { decodeSceneText, SceneError, type FilledScene } from '../scene';
import type { MeshCatalog } from './panels';
import { request } from './service';

export const SCENE_FILE_TYPES = '.json,application/json';
export const MESH_EXTENSIONS = ['obj', 'stl', 'ply', 'off', 'glb'] as const;
const MAX_SCENE_FILE_BYTES = 16 * 1024 * 1024;
const UPLOADS_KEY = 'lightlab.uploads';

/** The extension of a file name, lower case, without the dot ('' for none). */
export function extensionOf(name: string): string {
  const dot = name.lastIndexOf('.');
  return dot < 0 ? '' : name.slice(dot + 1).toLowerCase();
}

/** What a dropped or picked file is, by its name. */
export function fileKind(name: string): 'scene' | 'mesh' | null {
  const ext = extensionOf(name);
  if (ext === 'json') return 'scene';
  return (MESH_EXTENSIONS as readonly string[]).includes(ext) ? 'mesh' : null;
}

/** A file name for a scene: its title in lower case with dashes, or `scene`. */
export function sceneFileName(scene: FilledScene): string {
  const slug = scene.title.toLowerCase().normalize('NFKD').replace(/[^a-z0-9]+/g, '-').replace(/^-+|-+$/g, '').slice(0, 60);
  return `${slug || 'scene'}.json`;
}

/** Offer the scene as a JSON file download (every default filled in: it opens exactly as it is). */
export function saveSceneFile(scene: FilledScene): string {
  const name = sceneFileName(scene);
  const blob = new Blob([`${JSON.stringify(scene, null, 2)}\n`], { type: 'application/json' });
  const url = URL.createObjectURL(blob);
  const a = document.createElement('a');
  a.href = url;
  a.download = name;
  document.body.append(a);
  a.click();
  a.remove();
  setTimeout(() => { URL.revokeObjectURL(url); }, 10_000);
  return name;
}

/** The scene data of a file (decoded JSON, not validated yet); a SceneError when it is not a JSON document. */
export async function readSceneFile(file: File): Promise<unknown> {
  if (file.size > MAX_SCENE_FILE_BYTES) {
    throw new SceneError('', `${file.name} is ${(file.size / 1048576).toFixed(1)} MiB; a scene file may be at most 16 MiB`);
  }
  const bytes = new Uint8Array(await file.arrayBuffer());
  let text: string;
  try {
    text = new TextDecoder('utf-8', { fatal: true }).decode(bytes);
  } catch {
    throw new SceneError('', `${file.name} is not UTF-8 text (a scene file is JSON)`);
  }
  return decodeSceneText(text);
}

interface Uploaded {
  id: string;
  name: string;
  triangle_count: number;
}

interface Shipped {
  name: string;
  triangle_count: number;
}

function uploadsRemembered(): Uploaded[] {
  try {
    const v = JSON.parse(localStorage.getItem(UPLOADS_KEY) ?? '[]') as unknown;
    return Array.isArray(v) ? v.filter((u): u is Uploaded => typeof (u as Uploaded).id === 'string') : [];
  } catch {
    return [];
  }
}

/** The meshes the page offers: shipped ones and this browser's uploads; uploading adds to them. */
export class MeshLibrary implements MeshCatalog {
  private shipped: Shipped[] = [{ name: 'teapot', triangle_count: 4096 }, { name: 'gem', triangle_count: 80 }];
  private uploaded: Uploaded[] = uploadsRemembered();

  constructor(private readonly base = 'api/') {}

  /** Ask the service which meshes it ships (the built-in list stays when it cannot say). */
  async refresh(): Promise<void> {
    try {
      const body = await (await request(`${this.base}meshes`)).json() as { data?: Shipped[] };
      if (Array.isArray(body.data)) this.shipped = body.data;
    } catch {
      // the shipped list above
    }
  }

  choices(): { name: string; label: string }[] {
    return [
      ...this.shipped.map((m) => ({ name: m.name, label: `${m.name} (shipped, ${m.triangle_count.toLocaleString('en')} triangles)` })),
      ...this.uploaded.map((u) => ({ name: u.id, label: `${u.name} (uploaded, ${u.triangle_count.toLocaleString('en')} triangles)` })),
    ];
  }

  async upload(file: File): Promise<{ id: string; triangle_count: number }> {
    const form = new FormData();
    form.append('file', file, file.name);
    const response = await request(`${this.base}meshes`, { method: 'POST', body: form });
    const info = await response.json() as Uploaded;
    if (typeof info.id !== 'string') throw new Error('the service sent no mesh id');
    this.uploaded = [{ id: info.id, name: file.name, triangle_count: info.triangle_count },
      ...this.uploaded.filter((u) => u.id !== info.id)].slice(0, 50);
    try {
      localStorage.setItem(UPLOADS_KEY, JSON.stringify(this.uploaded));
    } catch {
      // private mode: remembered for this page only
    }
    return info;
  }
}
