import { describe, expect, it } from 'vitest';
import { callOf, fieldInfo, fieldPatterns, glName, patternOf, sliderOf, whereOf } from '../src/app/fields';
import { cFloat, cVector } from '../src/app/gl-call';
import { fieldAt, parseScene, type FilledScene, type SchemaNode } from '../src/scene';
import { leafPatterns } from './leaves';

const SCENE: FilledScene = parseScene({
  format: 'lightlab-scene/1',
  lights: [{ position: [2, 3, 3, 1], spot_cutoff: 30 }, { frame: 'model', transform: [{ rotate: [45, 0, 1, 0] }] }],
  objects: [
    { mesh: { primitive: 'sphere' }, material: { shininess: 40, back: { diffuse: [1, 0, 0, 1] } },
      transform: [{ translate: [1, 0, 0] }, { scale: [2, 2, 2] }] },
    { mesh: { asset: 'teapot' } },
  ],
  color_material: { face: 'front', mode: 'diffuse' },
  shade_model: 'flat',
  front_face: 'cw',
});

describe('every field of the format has its OpenGL name', () => {
  const leaves = leafPatterns();

  it('the schema has the leaves the course needs', () => {
    expect(leaves).toContain('lights.*.spot_cutoff');
    expect(leaves).toContain('objects.*.mesh.radius');
    expect(leaves).toContain('objects.*.material.back.shininess');
    expect(leaves).toContain('camera.left');
    expect(leaves.length).toBeGreaterThanOrEqual(82);
  });

  it.each(leafPatterns().map((p) => [p]))('%s', (pattern) => {
    const info = fieldInfo(pattern.split('.').map((p) => (p === '*' ? 0 : p)));
    expect(info, `no entry in app/fields.ts for ${pattern}`).not.toBeNull();
    expect(info?.gl).not.toBe('');
    expect(info?.help.length).toBeGreaterThan(10);
  });

  it('and the table has no entry the schema lacks', () => {
    const known = new Set(leafPatterns());
    expect(fieldPatterns().filter((p) => !known.has(p))).toEqual([]);
  });

  it('each enum value has a name, and the GL ones are OpenGL\'s', () => {
    const enums: [string, unknown[]][] = [['shade_model', ['smooth', 'flat']], ['front_face', ['ccw', 'cw']],
      ['cull_face', ['none', 'back', 'front', 'front_and_back']], ['light_model.color_control', ['single_color', 'separate_specular_color']],
      ['color_material.face', ['front', 'back', 'front_and_back']],
      ['color_material.mode', ['emission', 'ambient', 'diffuse', 'specular', 'ambient_and_diffuse']], ['lights.*.frame', ['world', 'eye', 'model']]];
    for (const [pattern, values] of enums) {
      const path = pattern.split('.').map((p) => (p === '*' ? 0 : p));
      const schemaValues = (fieldAt(SCENE, path)?.node.enum ?? []);
      expect(schemaValues, pattern).toEqual(values);
      for (const v of values) expect(fieldInfo(path)?.options?.[v as string], `${pattern} = ${String(v)}`).toBeTruthy();
    }
    expect(fieldInfo(['shade_model'])?.options).toEqual({ smooth: 'GL_SMOOTH', flat: 'GL_FLAT' });
    expect(fieldInfo(['front_face'])?.options).toEqual({ ccw: 'GL_CCW', cw: 'GL_CW' });
  });

  it('sliders stay inside the format\'s range', () => {
    const inside = (node: SchemaNode, v: number): boolean => {
      const alts = node.anyOf?.filter((a) => a.type !== 'null');
      if (alts !== undefined && alts.length > 0) return alts.some((a) => (a.const !== undefined ? a.const === v : inside(a, v)));
      return (node.minimum === undefined || v >= node.minimum) && (node.maximum === undefined || v <= node.maximum)
        && (node.exclusiveMinimum === undefined || v > node.exclusiveMinimum)
        && (node.exclusiveMaximum === undefined || v < node.exclusiveMaximum);
    };
    for (const pattern of leafPatterns()) {
      const path = pattern.split('.').map((p) => (p === '*' ? 0 : p));
      const slider = sliderOf(path, SCENE);
      const field = fieldAt(SCENE, path);
      if (slider === null || field === null || !['number', 'integer', undefined].includes(field.node.type)) continue;
      if (field.node.type === undefined && field.node.anyOf === undefined) continue;
      expect(inside(field.node, slider.min), `${pattern} slider min ${slider.min}`).toBe(true);
      expect(inside(field.node, slider.max), `${pattern} slider max ${slider.max}`).toBe(true);
      expect(slider.step).toBeGreaterThan(0);
    }
  });
});

describe('the call a control makes', () => {
  it('writes C with the scene\'s values', () => {
    expect(callOf(SCENE, ['lights', 0, 'spot_cutoff'])).toBe('glLightf(GL_LIGHT0, GL_SPOT_CUTOFF, 30.0);');
    expect(callOf(SCENE, ['lights', 0, 'position', 2])).toBe('glLightfv(GL_LIGHT0, GL_POSITION, (GLfloat[]){2.0, 3.0, 3.0, 1.0});');
    expect(callOf(SCENE, ['lights', 1, 'diffuse'])).toBe('glLightfv(GL_LIGHT1, GL_DIFFUSE, (GLfloat[]){0.0, 0.0, 0.0, 1.0});');
    expect(callOf(SCENE, ['lights', 1, 'enabled'])).toBe('glEnable(GL_LIGHT1);');
    expect(callOf(SCENE, ['objects', 0, 'material', 'shininess'])).toBe('glMaterialf(GL_FRONT_AND_BACK, GL_SHININESS, 40.0);');
    expect(callOf(SCENE, ['objects', 0, 'material', 'back', 'diffuse'])).toBe('glMaterialfv(GL_BACK, GL_DIFFUSE, (GLfloat[]){1.0, 0.0, 0.0, 1.0});');
    expect(callOf(SCENE, ['objects', 0, 'material', 'back', 'ambient'])).toContain('keeps the GL_FRONT_AND_BACK');
    expect(callOf(SCENE, ['shade_model'])).toBe('glShadeModel(GL_FLAT);');
    expect(callOf(SCENE, ['front_face'])).toBe('glFrontFace(GL_CW);');
    expect(callOf(SCENE, ['cull_face'])).toBe('glDisable(GL_CULL_FACE);');
    expect(callOf(SCENE, ['light_model', 'two_side'])).toBe('glLightModeli(GL_LIGHT_MODEL_TWO_SIDE, GL_FALSE);');
    expect(callOf(SCENE, ['color_material', 'mode'])).toBe('glColorMaterial(GL_FRONT, GL_DIFFUSE);');
    expect(callOf(SCENE, ['camera', 'fovy'])).toBe('gluPerspective(45.0, 512.0 / 512.0, 0.1, 100.0);');
    expect(callOf(SCENE, ['camera', 'eye', 1])).toBe('gluLookAt(0.0, 0.0, 5.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0);');
    expect(callOf(SCENE, ['objects', 0, 'transform', 1, 'scale'])).toContain('glScalef(2.0, 2.0, 2.0);');
  });

  it('places each light as its frame says', () => {
    expect(callOf(SCENE, ['lights', 0, 'frame'])).toMatch(/^gluLookAt\(…\); glLightfv\(GL_LIGHT0, GL_POSITION/);
    expect(callOf(SCENE, ['lights', 1, 'frame'])).toContain('glPushMatrix(); glRotatef(45.0, 0.0, 1.0, 0.0); glLightfv(GL_LIGHT1, GL_POSITION');
    const eye = parseScene({ format: 'lightlab-scene/1', lights: [{ frame: 'eye' }] });
    expect(callOf(eye, ['lights', 0, 'frame'])).toMatch(/^glLoadIdentity\(\); glLightfv\(GL_LIGHT0, GL_POSITION, .*\); gluLookAt/);
  });

  it('names the light of a switch and finds the indices of a path', () => {
    expect(glName(['lights', 3, 'enabled'])).toBe('GL_LIGHT3');
    expect(glName(['objects', 0, 'material', 'emission', 1])).toBe('GL_EMISSION');
    expect(patternOf(['lights', 2, 'transform', 0, 'rotate'])).toBe('lights.*.transform.*.rotate');
    expect(whereOf(['lights', 2, 'transform', 1, 'rotate', 0])).toEqual({ i: 2, k: 0, j: 1 });
    expect(callOf(SCENE, ['lights', 7, 'spot_cutoff'])).toBe('');  // no such light: nothing, no throw
  });

  it('C literals', () => {
    expect(cFloat(30)).toBe('30.0');
    expect(cFloat(-0.25)).toBe('-0.25');
    expect(cFloat(1e-7)).toBe('1e-7');
    expect(cFloat(1e21)).toBe('1e+21');
    expect(cVector([1, 0.5])).toBe('(GLfloat[]){1.0, 0.5}');
  });
});
