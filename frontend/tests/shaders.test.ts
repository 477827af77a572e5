import { describe, expect, it } from 'vitest';
import * as mirror from '../src/lighting';
import * as chunks from '../src/gl/chunks/lighting';
import { shaderSource, variantFor, VARIANTS } from '../src/gl/shaders';

/** The lighting terms, named as in docs/lighting.md, in the TypeScript mirror and in GLSL alike. */
const TERMS = ['vertexToLight', 'attenuation', 'spotEffect', 'halfVector', 'ambientTerm', 'diffuseTerm',
  'specularTerm', 'sceneColor', 'lightPoint'] as const;

describe('the shaders', () => {
  it('have one chunk or function per term of the equation, with the mirror\'s names', () => {
    const glsl = Object.values(chunks).join('\n');
    for (const term of TERMS) {
      expect(typeof mirror[term], term).toBe('function');
      expect(glsl, term).toMatch(new RegExp(`\\b(vec3|vec4|float|LitColor)\\s+${term}\\(`));
    }
  });

  it('assemble every variant with the version line first', () => {
    for (const v of VARIANTS) {
      const { vertex, fragment } = shaderSource(v);
      expect(vertex.startsWith('#version 300 es\n')).toBe(true);
      expect(fragment.startsWith('#version 300 es\n')).toBe(true);
    }
    expect(shaderSource('gouraud-flat').vertex).toContain('#define SHADE flat');
    expect(shaderSource('gouraud-smooth').fragment).toContain('#define SHADE smooth');
    expect(shaderSource('per-fragment').fragment).toContain('lightPoint(P, N,');
  });

  it('light per vertex unless per-fragment lighting can change something', () => {
    const scene = { per_fragment_lighting: true, lighting: true, shade_model: 'smooth' };
    expect(variantFor(scene)).toBe('per-fragment');
    expect(variantFor({ ...scene, shade_model: 'flat' })).toBe('gouraud-flat');
    expect(variantFor({ ...scene, lighting: false })).toBe('gouraud-smooth');
    expect(variantFor({ ...scene, per_fragment_lighting: false })).toBe('gouraud-smooth');
  });
});
