import { describe, expect, it } from 'vitest';
import { decodeSceneLink, encodeSceneLink, sceneParam } from '../src/app/links';

describe('#scene= links', () => {
  it('round-trip UTF-8 scene JSON through base64url', () => {
    const scene = { format: 'lightlab-scene/1', title: 'Lumière ☃ 😀', lights: [{}] };
    const encoded = encodeSceneLink(scene);
    expect(encoded).toMatch(/^[A-Za-z0-9_-]+$/);
    expect(JSON.parse(decodeSceneLink(encoded))).toEqual(scene);
  });

  it('accept padding and find the parameter in the hash', () => {
    expect(decodeSceneLink('eyJhIjoxfQ==')).toBe('{"a":1}');
    expect(sceneParam('#scene=abc&x=1')).toBe('abc');
    expect(sceneParam('#other')).toBeNull();
  });

  it('name what is wrong with a broken link', () => {
    expect(() => decodeSceneLink('%%%')).toThrow('not base64url');
    expect(() => decodeSceneLink('_w')).toThrow('not UTF-8');
  });
});
