import { describe, expect, it } from 'vitest';
import { MIN_MATCHING, TOLERANCE } from '../src/app/comparison';
import { FORMAT_RULE, parseTolerance, TOLERANCE_LIMITS } from '../src/app/exercise';
import { CONE, fieldInfo, formatValues, NO_CONE, sliderOf } from '../src/app/fields';
import { ALL_LIGHTS, MAX_LIGHTS } from '../src/gl/constants';
import { parseScene } from '../src/scene';
import { SCHEMA } from '../src/scene/schema';
import rule from '../src/app/comparison-rule.gen.json';

const SCENE = parseScene({ format: 'lightlab-scene/1', lights: [{}], objects: [{ mesh: { primitive: 'sphere' } }],
  color_material: {} });

describe('the comparison\'s rule is lightlab.compare\'s', () => {
  it('read from the generated file', () => {
    expect([TOLERANCE, MIN_MATCHING]).toEqual([rule.tolerance, rule.min_matching]);
    expect(FORMAT_RULE).toEqual({ max_channel_diff: rule.tolerance, min_matching: rule.min_matching });
    expect(TOLERANCE_LIMITS).toEqual(rule.exercise_limits);
  });

  it('and is the strict end of what an exercise may loosen it to', () => {
    expect(TOLERANCE_LIMITS.max_channel_diff[0]).toBe(FORMAT_RULE.max_channel_diff);
    expect(TOLERANCE_LIMITS.min_matching[1]).toBe(FORMAT_RULE.min_matching);
    const [, dMax] = TOLERANCE_LIMITS.max_channel_diff;
    expect(parseTolerance({ looser: true, maxChannelDiff: String(dMax), minMatching: String(MIN_MATCHING) }))
      .toEqual({ tolerance: { max_channel_diff: dMax, min_matching: MIN_MATCHING } });
    expect(parseTolerance({ looser: true, maxChannelDiff: String(dMax + 1), minMatching: String(MIN_MATCHING) }))
      .toMatchObject({ field: 'max_channel_diff',
        error: expect.stringContaining(`from ${TOLERANCE} (the format's rule) to ${dMax}`) as unknown });
  });
});

describe('the panels take the format\'s facts from its schema', () => {
  it('its enumerations, in its order', () => {
    expect(formatValues(SCENE, ['shade_model'])).toEqual(['smooth', 'flat']);
    expect(formatValues(SCENE, ['front_face'])).toEqual(['ccw', 'cw']);
    expect(formatValues(SCENE, ['cull_face'])).toEqual(['none', 'back', 'front', 'front_and_back']);
    expect(formatValues(SCENE, ['light_model', 'color_control'])).toEqual(['single_color', 'separate_specular_color']);
    expect(formatValues(SCENE, ['color_material', 'face'])).toEqual(['front', 'back', 'front_and_back']);
    expect(formatValues(SCENE, ['color_material', 'mode']))
      .toEqual(['emission', 'ambient', 'diffuse', 'specular', 'ambient_and_diffuse']);
    expect(formatValues(SCENE, ['lights', 0, 'frame'])).toEqual(['world', 'eye', 'model']);
    // a union's members: the projection of either camera
    expect(formatValues(SCENE, ['camera', 'projection'])).toEqual(['perspective', 'ortho']);
    const ortho = parseScene({ format: 'lightlab-scene/1', camera: { projection: 'ortho' } });
    expect(formatValues(ortho, ['camera', 'projection'])).toEqual(['perspective', 'ortho']);
    expect(() => formatValues(SCENE, ['lights', 0, 'spot_cutoff'])).toThrow(/no values for lights\.0\.spot_cutoff/);
    expect(() => formatValues(SCENE, ['nonsense'])).toThrow(/nonsense is not a field/);
  });

  it('its bounds, where a slider runs to them', () => {
    const light = SCHEMA.$defs.Light?.properties;
    const cutoff = light?.spot_cutoff?.anyOf;
    expect(CONE).toEqual({ min: cutoff?.[0]?.minimum, max: cutoff?.[0]?.maximum, step: 0.5 });
    expect(NO_CONE).toBe(cutoff?.[1]?.const);
    expect(sliderOf(['lights', 0, 'spot_cutoff'], SCENE)).toEqual({ min: 0, max: 90, step: 0.5 });
    expect(fieldInfo(['lights', 0, 'spot_cutoff'])?.range).toBe('0 to 90, or 180 (no cone)');
    expect(sliderOf(['lights', 0, 'spot_exponent'], SCENE)).toEqual({ min: 0, max: 128, step: 1 });
    expect(sliderOf(['lights', 0, 'constant_attenuation'], SCENE)).toEqual({ min: 0, max: 4, step: 0.01 });
    expect(sliderOf(['objects', 0, 'material', 'shininess'], SCENE)).toEqual({ min: 0, max: 128, step: 1 });
    expect(sliderOf(['objects', 0, 'material', 'back', 'shininess'], SCENE)).toEqual({ min: 0, max: 128, step: 1 });
    // a tessellation starts where the format does and stops well short of its 512
    expect(sliderOf(['objects', 0, 'mesh', 'slices'], SCENE)).toEqual({ min: 3, max: 128, step: 1 });
    expect(sliderOf(['objects', 0, 'mesh', 'stacks'], SCENE)).toEqual({ min: 2, max: 128, step: 1 });
  });

  it('and its number of lights', () => {
    expect(MAX_LIGHTS).toBe(SCHEMA.properties?.lights?.maxItems);
    expect(MAX_LIGHTS).toBe(8);
    expect(ALL_LIGHTS).toBe(0xff);
  });
});
