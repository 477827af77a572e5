/**
 * Scenes in links: `/#scene=<base64url of the UTF-8 scene JSON>` and `/?preset=<slug>`.
 */
import { SceneError } from '../scene';

/** base64url (RFC 4648 section 5, padding optional) of the UTF-8 bytes of `text`. */
export function encodeSceneLink(scene: unknown): string {
  const bytes = new TextEncoder().encode(JSON.stringify(scene));
  let binary = '';
  for (const b of bytes) binary += String.fromCharCode(b);
  return btoa(binary).replace(/\+/g, '-').replace(/\//g, '_').replace(/=+$/, '');
}

/** The scene JSON text of a `#scene=` value; a SceneError at the document when it is not base64url UTF-8. */
export function decodeSceneLink(value: string): string {
  const cleaned = value.trim();
  if (!/^[A-Za-z0-9_-]*={0,2}$/.test(cleaned) || cleaned.replace(/=+$/, '').length % 4 === 1) {
    throw new SceneError('', 'the link\'s scene is not base64url text');
  }
  const base64 = cleaned.replace(/=+$/, '').replace(/-/g, '+').replace(/_/g, '/');
  const padded = base64 + '='.repeat((4 - (base64.length % 4)) % 4);
  let binary: string;
  try {
    binary = atob(padded);
  } catch {
    throw new SceneError('', 'the link\'s scene is not base64url text');
  }
  const bytes = Uint8Array.from(binary, (c) => c.charCodeAt(0));
  try {
    return new TextDecoder('utf-8', { fatal: true }).decode(bytes);
  } catch {
    throw new SceneError('', 'the link\'s scene is not UTF-8 text');
  }
}

/** The `scene=` value of a location hash, or null. */
export function sceneParam(hash: string): string | null {
  const h = hash.startsWith('#') ? hash.slice(1) : hash;
  for (const part of h.split('&')) {
    if (part.startsWith('scene=')) return part.slice('scene='.length);
  }
  return null;
}
