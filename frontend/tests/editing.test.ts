/** The page's editing logic without a browser: defaults by path, undo by gesture, light kinds, files, lesson text. */
import { describe, expect, it } from 'vitest';
import { rangeText } from '../src/app/call-bar';
import { describe as describeValue } from '../src/app/controls/form';
import { setAt } from '../src/app/dom';
import { fieldInfo } from '../src/app/fields';
import { fileKind, sceneFileName } from '../src/app/files';
import { History } from '../src/app/history';
import { lessonBlocks } from '../src/app/lesson';
import { lightKind, withKind } from '../src/app/panels/lights';
import { freshMesh } from '../src/app/panels/objects';
import { placeLight } from '../src/lighting';
import { defaultAt, defaultLight, fieldAt, parseScene, validateScene, type FilledScene } from '../src/scene';
import { viewMatrix } from '../src/transforms';

const scene = (extra: Record<string, unknown> = {}): FilledScene => parseScene({ format: 'lightlab-scene/1', ...extra });

describe('the format\'s default at a path', () => {
  const s = scene({
    lights: [{ diffuse: [0.1, 0.2, 0.3, 1] }, { diffuse: [0.5, 0.5, 0.5, 1] }],
    objects: [{ mesh: { primitive: 'torus' }, material: { back: { shininess: 3 } } }],
    color_material: {},
    camera: { projection: 'ortho' },
  });

  it('is the schema default of the innermost field, indexed', () => {
    expect(defaultAt(s, ['lights', 0, 'spot_cutoff'])).toBe(180);
    expect(defaultAt(s, ['lights', 1, 'position', 2])).toBe(1);
    expect(defaultAt(s, ['objects', 0, 'material', 'diffuse'])).toEqual([0.8, 0.8, 0.8, 1]);
    expect(defaultAt(s, ['objects', 0, 'mesh', 'rings'])).toBe(32);
    expect(defaultAt(s, ['camera', 'near'])).toBe(-10);  // the ortho camera's
    expect(defaultAt(s, ['color_material', 'mode'])).toBe('ambient_and_diffuse');
    expect(defaultAt(s, ['objects', 0, 'material', 'back', 'shininess'])).toBeNull();  // none: same as the front
  });

  it('knows GL_LIGHT0 is white and the others black', () => {
    expect(defaultAt(s, ['lights', 0, 'diffuse'])).toEqual([1, 1, 1, 1]);
    expect(defaultAt(s, ['lights', 1, 'diffuse'])).toEqual([0, 0, 0, 1]);
    expect(defaultAt(s, ['lights', 1, 'specular', 0])).toBe(0);
    expect(defaultLight(0).specular).toEqual([1, 1, 1, 1]);
    expect(defaultLight(3).diffuse).toEqual([0, 0, 0, 1]);
  });

  it('is undefined where the format has none', () => {
    expect(defaultAt(s, ['objects', 0])).toBeUndefined();
    expect(defaultAt(s, ['objects', 0, 'mesh', 'nothing'])).toBeUndefined();
    expect(defaultAt(s, ['format'])).toBeUndefined();
  });

  it('finds a union member by its field where the scene has no value', () => {
    expect(fieldAt(scene(), ['objects', 0, 'mesh', 'nx'])?.model).toBe('PlaneMesh');
  });
});

describe('undo and redo, one step per gesture', () => {
  it('folds the changes of one gesture into one step', () => {
    const h = new History<number>();
    h.record(0, 'drag', 'g1');
    h.record(1, 'drag', 'g1');
    h.record(2, 'drag', 'g1');
    h.end('g1');
    h.record(3, 'click', null);
    expect(h.undo(4)?.state).toBe(3);
    expect(h.undo(3)?.state).toBe(0);  // the whole drag
    expect(h.undo(0)).toBeNull();
    expect(h.redo(0)?.state).toBe(3);
    expect(h.redo(3)?.state).toBe(4);
    expect(h.redo(4)).toBeNull();
  });

  it('a new change drops what could be redone; a new gesture starts a new step', () => {
    const h = new History<string>();
    h.record('a', 'x', 'g1');
    h.record('b', 'x', 'g2');
    expect(h.nextUndo()).toBe('x');
    expect(h.undo('c')?.state).toBe('b');
    h.record('b', 'y', null);
    expect(h.nextRedo()).toBeNull();
    expect(h.undo('d')?.state).toBe('b');
    expect(h.undo('b')?.state).toBe('a');
  });

  it('an undo in the middle of a gesture ends it', () => {
    const h = new History<number>();
    h.record(0, 'drag', 'g');
    expect(h.undo(1)?.state).toBe(0);
    h.record(0, 'drag', 'g');  // the same token again: a step of its own
    expect(h.undo(2)?.state).toBe(0);
  });

  it('keeps a bounded number of steps', () => {
    const h = new History<number>(3);
    for (let n = 0; n < 10; n++) h.record(n, 'n', null);
    expect([h.undo(10)?.state, h.undo(9)?.state, h.undo(8)?.state, h.undo(7)]).toEqual([9, 8, 7, null]);
  });
});

describe('the point / directional / spot switch', () => {
  const s = scene({ camera: { eye: [0, 2, 6], center: [0, 0, 0] }, lights: [{ position: [2, 3, 3, 1] }] });
  const light = s.lights[0] as FilledScene['lights'][number];

  it('sets w and the cutoff', () => {
    expect(lightKind(light)).toBe('point');
    const directional = withKind(light, 'directional', s);
    expect(directional.position).toEqual([2, 3, 3, 0]);
    expect(lightKind(directional)).toBe('directional');
    const point = withKind(directional, 'point', s);
    expect(point.position).toEqual([2, 3, 3, 1]);
    expect(point.spot_cutoff).toBe(180);
    const spot = withKind(point, 'spot', s);
    expect(spot.spot_cutoff).toBe(30);
    expect(lightKind(spot)).toBe('spot');
    expect(withKind({ ...spot, spot_cutoff: 12 }, 'spot', s).spot_cutoff).toBe(12);
    expect(lightKind({ ...spot, position: [1, 1, 1, 0] })).toBe('directional');  // w = 0 wins: no position to have a cone at
  });

  it('a new spot points at what the camera looks at, in every frame', () => {
    for (const frame of ['world', 'eye', 'model'] as const) {
      const start = { ...light, frame, transform: frame === 'model' ? [{ rotate: [90, 0, 1, 0] as [number, number, number, number] }] : [] };
      const spot = withKind(start, 'spot', s);
      const placed = placeLight(spot, viewMatrix(s));
      const view = viewMatrix(s);
      const [px, py, pz] = placed.position;
      // the world origin (what the camera looks at) in eye space is the view's translation
      const to: [number, number, number] = [(view[12] as number) - px, (view[13] as number) - py, (view[14] as number) - pz];
      const [dx, dy, dz] = placed.spot_direction;
      const cos = (to[0] * dx + to[1] * dy + to[2] * dz) / Math.hypot(...to);
      expect(cos, frame).toBeGreaterThan(0.9999);
      expect(Math.hypot(...spot.spot_direction)).toBeCloseTo(1, 3);
      expect(() => { validateScene(setAt(s, ['lights', 0], spot)); }).not.toThrow();
    }
  });
});

describe('bits of the page', () => {
  it('fresh meshes are valid', () => {
    for (const kind of ['sphere', 'cube', 'plane', 'torus', 'asset', 'inline'] as const) {
      expect(() => { validateScene({ format: 'lightlab-scene/1', objects: [{ mesh: freshMesh(kind) }] }); }).not.toThrow();
    }
  });

  it('files by their names', () => {
    expect(fileKind('lesson.JSON')).toBe('scene');
    expect(fileKind('bunny.obj')).toBe('mesh');
    expect(fileKind('bunny.glb')).toBe('mesh');
    expect(fileKind('notes.txt')).toBeNull();
    expect(sceneFileName(scene({ title: 'Spot light: cutoff & exponent!' }))).toBe('spot-light-cutoff-exponent.json');
    expect(sceneFileName(scene())).toBe('scene.json');
  });

  it('ranges in words, from the schema', () => {
    const s = scene({ lights: [{}] });
    const range = (path: (string | number)[]): string => rangeText((fieldAt(s, path) as NonNullable<ReturnType<typeof fieldAt>>).node);
    expect(range(['lights', 0, 'spot_exponent'])).toBe('0 to 128');
    expect(range(['lights', 0, 'linear_attenuation'])).toBe('a number ≥ 0');
    expect(range(['viewport', 'width'])).toBe('1 to 2048');
    expect(range(['lights', 0, 'spot_cutoff'])).toBe('0 to 90, or exactly 180');
    expect(range(['camera', 'fovy'])).toBe('a number > 0 and < 180');
    expect(describeValue('flat', fieldInfo(['shade_model']))).toBe('GL_FLAT');
    expect(describeValue([1, 0.5], null)).toBe('[1, 0.5]');
  });

  it('lesson text: paragraphs and lists of things to try', () => {
    expect(lessonBlocks('One line\nand more.\n\nThings to try:\n- raise it\n- lower it\nThen look.')).toEqual([
      { kind: 'p', text: 'One line and more.' },
      { kind: 'p', text: 'Things to try:' },
      { kind: 'ul', items: ['raise it', 'lower it'] },
      { kind: 'p', text: 'Then look.' },
    ]);
    expect(lessonBlocks('')).toEqual([]);
  });
});

describe('color pickers never clamp behind the student\'s back', () => {
  it('show the hue of a color brighter than 1, and a pick keeps its brightness', async () => {
    const { brightness, hexOf, picked } = await import('../src/app/controls/color');
    expect(hexOf([0.5, 1, 0, 1])).toBe('#80ff00');
    expect(brightness([3, 1.5, 0, 1])).toBe(3);
    expect(hexOf([3, 1.5, 0, 1])).toBe('#ff8000');
    expect(picked('#ff0000', [3, 3, 3, 0.5])).toEqual([3, 0, 0, 0.5]);
    expect(picked('#336699', [0.1, 0.2, 0.3, 1])).toEqual([0.2, 0.4, 0.6, 1]);
    expect(hexOf([-1, 0.5, 2, 1])).toBe('#0040ff');  // over its brightness, 2; a negative channel shows as none
  });
});
