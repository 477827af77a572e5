import fs from 'node:fs';
import { describe, expect, it } from 'vitest';
import { generateTypes, TYPES_PATH } from '../scripts/gen-types.mjs';
import { modelNames, fieldsOf, modelSchema, SCHEMA, ROOT_MODEL } from '../src/scene/schema';
import { parseScene, parseSceneText, SceneError, formatPath } from '../src/scene';
import { fmt, pyFloatRepr, pyJsonDumps } from '../src/scene/pyformat';
import { readVectors } from './vectors';

interface BadScene { name: string; scene: unknown; path: string; message: string }
interface DefaultsVector { name: string; scene: unknown; filled: unknown }

describe('generated types', () => {
  it('types.gen.ts is what `npm run gen:types` makes from the committed schema', async () => {
    expect(fs.readFileSync(TYPES_PATH, 'utf8'), 'stale: run `npm run gen:types`').toBe(await generateTypes());
  });

  it('the field order table covers every model of the schema, field for field', () => {
    const models = [ROOT_MODEL, ...Object.keys(SCHEMA.$defs)].sort();
    expect([...modelNames()].sort()).toEqual(models);
    for (const name of models) {
      expect([...fieldsOf(name)].sort(), name).toEqual(Object.keys(modelSchema(name).properties ?? {}).sort());
    }
  });
});

describe('validation gives the backend\'s messages', () => {
  const vectors = readVectors<BadScene[]>('bad-scenes.json');

  it('has the shared bad scenes', () => {
    expect(vectors.length).toBeGreaterThan(150);
  });

  it.each(vectors.map((v) => [v.name, v] as const))('%s', (_name, v) => {
    let caught: unknown;
    try {
      parseScene(v.scene);
    } catch (err) {
      caught = err;
    }
    expect(caught).toBeInstanceOf(SceneError);
    const err = caught as SceneError;
    expect({ path: err.path, message: err.detail }).toEqual({ path: v.path, message: v.message });
    expect(err.message).toBe(v.path ? `${v.path}: ${v.message}` : v.message);
  });

  it('reports malformed JSON text at the document', () => {
    expect(() => parseSceneText('{"format": ')).toThrow(/^not valid JSON: /);
  });
});

describe('defaults', () => {
  const vectors = readVectors<DefaultsVector[]>('defaults.json');

  it.each(vectors.map((v) => [v.name, v] as const))('%s: filled in as pydantic fills it', (_name, v) => {
    expect(parseScene(v.scene)).toEqual(v.filled);
  });

  it('does not change its input', () => {
    const scene = { format: 'lightlab-scene/1', lights: [{}] };
    parseScene(scene);
    expect(scene).toEqual({ format: 'lightlab-scene/1', lights: [{}] });
  });

  it('gives GL_LIGHT0 white and the others black diffuse and specular', () => {
    const s = parseScene({ format: 'lightlab-scene/1', lights: [{}, { specular: [0.5, 0.5, 0.5, 1] }] });
    expect(s.lights[0]?.diffuse).toEqual([1, 1, 1, 1]);
    expect(s.lights[1]?.diffuse).toEqual([0, 0, 0, 1]);
    expect(s.lights[1]?.specular).toEqual([0.5, 0.5, 0.5, 1]);
    expect(s.camera).toMatchObject({ projection: 'perspective', fovy: 45, near: 0.1, far: 100 });
  });
});

describe('Python number formatting', () => {
  it.each([
    [0.1, '0.1'], [1e-5, '1e-05'], [2.5e-7, '2.5e-07'], [-123456.789, '-123456.789'], [1e-4, '0.0001'],
    [1.5, '1.5'], [1e22, '1e+22'], [123.0, '123.0'], [0, '0.0'], [-1e-300, '-1e-300'], [1.7976931348623157e308,
      '1.7976931348623157e+308'], [5e-324, '5e-324'], [0.000123, '0.000123'], [1234567890123456.8, '1234567890123456.8'],
  ])('repr(%d) = %s', (x, expected) => {
    expect(pyFloatRepr(x)).toBe(expected);
  });

  it('writes integral values without a fraction, exactly', () => {
    expect(fmt(1e20)).toBe('100000000000000000000');
    expect(fmt(-0)).toBe('0');
    expect(fmt(90.000001)).toBe('90.000001');
  });

  it('dumps JSON with Python\'s separators and ASCII escapes', () => {
    expect(pyJsonDumps({ a: [1, 2.5, 'é'], b: null })).toBe('{"a": [1, 2.5, "\\u00e9"], "b": null}');
  });

  it('formats paths without union tags', () => {
    expect(formatPath(['objects', 0, 'mesh', 'sphere', 'radius'])).toBe('objects[0].mesh.radius');
    expect(formatPath(['objects', 0, 'transform', 1, 'rotate', 'rotate'])).toBe('objects[0].transform[1].rotate');
  });
});
