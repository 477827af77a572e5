import { describe, expect, it } from 'vitest';
import { setAt } from '../src/app/dom';
import { decodeSceneText, parseScene, SceneError, validateScene } from '../src/scene';

const INLINE = {
  positions: [[-1, -1, 0], [1, -1, 0], [0, 1, 0]], normals: [[0, 0, 1], [0, 0, 1], [0, 0, 1]],
  indices: [[0, 1, 2]], colors: null,
};

function scene(): ReturnType<typeof parseScene> {
  return parseScene({ format: 'lightlab-scene/1', lights: [{}], objects: [{ mesh: INLINE }, { mesh: { primitive: 'cube' } }] });
}

/** `obj` with its `positions` counted each time they are read. */
function counted<T extends object>(obj: T): { value: T; reads: () => number } {
  let n = 0;
  const value = new Proxy(obj, { get: (target, key, receiver) => {
    if (key === 'positions') n++;
    return Reflect.get(target, key, receiver) as unknown;
  } });
  return { value, reads: () => n };
}

describe('validating a changed value (a control)', () => {
  it('does not walk the containers the change shares with the valid scene, inline meshes included', () => {
    const base = scene();
    const mesh = counted(base.objects[0]?.mesh as object);
    const valid = setAt(base, ['objects', 0, 'mesh'], mesh.value);
    validateScene(valid);
    const before = mesh.reads();
    expect(before).toBeGreaterThan(0);
    const next = setAt(valid, ['lights', 0, 'constant_attenuation'], 2);
    validateScene(next, valid);
    expect(mesh.reads()).toBe(before);
  });

  it('still finds a bad value in the changed subtree, with the same message as a whole check', () => {
    const valid = scene();
    for (const [path, value] of [
      [['lights', 0, 'constant_attenuation'], -1],
      [['objects', 0, 'mesh', 'indices', 0, 2], 7],
      [['camera', 'far'], 0.01],
      [['objects', 1, 'transform'], [{ rotate: [10, 0, 0, 0] }]],
    ] as const) {
      const next = setAt(valid, path, value);
      let whole: unknown = null;
      try { validateScene(next); } catch (err) { whole = err; }
      expect(whole, String(path)).toBeInstanceOf(SceneError);
      expect(() => { validateScene(next, valid); }).toThrow((whole as SceneError).message);
    }
  });
});

describe('decodeSceneText', () => {
  it('decodes without validating, and names malformed JSON at the document', () => {
    expect(decodeSceneText('{"format": 1}')).toEqual({ format: 1 });
    expect(() => decodeSceneText('{"format": ')).toThrow(/not valid JSON/);
  });
});
