/**
 * What every field of the scene format stands for in OpenGL: the name a control shows
 * (GL_SPOT_CUTOFF), its unit, a slider's practical range (always inside the format's own range,
 * which the validator enforces), a sentence of help, the names of its values (GL_FLAT, GL_CW) and
 * the call it makes in a program (`glLightf(GL_LIGHT0, GL_SPOT_CUTOFF, 30.0);`).
 *
 * Fields are found by pattern: the dotted path with every index written `*`
 * (`lights.*.spot_cutoff`). A Vitest test walks the committed schema and fails for a leaf field
 * with no entry here, so a new field of the format cannot appear in the page without its name.
 */
import { fieldAt, type FilledColorMaterial, type FilledLight, type FilledObject, type FilledScene, type SchemaNode,
  type TransformOp } from '../scene';
import { modelSchema, NO_CONE, propertyOf, refName } from '../scene/schema';
import type { Path } from './dom';
import { cBool, cFloat, cVector, enableCall, lightName } from './gl-call';

export interface Slider {
  min: number;
  max: number;
  step: number;
}

/** The indices a path goes through: light `i`, object `k`, transform op `j`. */
export interface Where {
  i: number;
  k: number;
  j: number;
}

export interface FieldInfo {
  /** the OpenGL name (GL_SPOT_CUTOFF), or the lab's own name where OpenGL has none */
  gl: string;
  /** what it is, in a few plain words */
  label: string;
  unit?: string;
  /** the format's range in words, where the schema's bounds need saying better */
  range?: string;
  /** a slider's range: inside the format's range; the typed box takes the whole format range */
  slider?: Slider | ((s: FilledScene) => Slider);
  /** a vector's sliders where its components differ (GL_POSITION's w, glRotatef's angle) */
  components?: readonly (Slider | undefined)[];
  integer?: boolean;
  /** one sentence a student reads on hover or focus */
  help: string;
  /** the OpenGL name of each value of an enum field (`smooth` -> `GL_SMOOTH`) */
  options?: Readonly<Record<string, string>>;
  /** the call (or calls) the field makes in an OpenGL 1.x program, with the scene's values */
  call(s: FilledScene, at: Where): string;
}

// ---------------------------------------------------------------- helpers over the scene

function light(s: FilledScene, at: Where): FilledLight {
  const l = s.lights[at.i];
  if (l === undefined) throw new Error(`fields: no light ${at.i}`);
  return l;
}

function object(s: FilledScene, at: Where): FilledObject {
  const o = s.objects[at.k];
  if (o === undefined) throw new Error(`fields: no object ${at.k}`);
  return o;
}

/** `glTranslatef(x, y, z);`, `glRotatef(angle, x, y, z);` or `glScalef(x, y, z);`. */
export function transformCall(op: TransformOp): string {
  if ('translate' in op) return `glTranslatef(${op.translate.map(cFloat).join(', ')});`;
  if ('rotate' in op) return `glRotatef(${op.rotate.map(cFloat).join(', ')});`;
  return `glScalef(${op.scale.map(cFloat).join(', ')});`;
}

function lookAtCall(s: FilledScene): string {
  const c = s.camera;
  return `gluLookAt(${[...c.eye, ...c.center, ...c.up].map(cFloat).join(', ')});`;
}

function projectionCall(s: FilledScene): string {
  const c = s.camera;
  if (c.projection === 'ortho') {
    return `glOrtho(${[c.left, c.right, c.bottom, c.top, c.near, c.far].map(cFloat).join(', ')});`;
  }
  const { width, height } = s.viewport;
  return `gluPerspective(${cFloat(c.fovy)}, ${cFloat(width)} / ${cFloat(height)}, ${cFloat(c.near)}, ${cFloat(c.far)});`;
}

/** Where glLightfv(GL_POSITION) is called, as the lines around it. */
export function frameCalls(l: FilledLight, i: number): string {
  const position = `glLightfv(${lightName(i)}, GL_POSITION, ${cVector(l.position)});`;
  if (l.frame === 'eye') return `glLoadIdentity(); ${position} gluLookAt(…);  /* moves with the viewer */`;
  if (l.frame === 'world') return `gluLookAt(…); ${position}  /* fixed in the world */`;
  const ops = l.transform.map(transformCall).join(' ');
  return `gluLookAt(…); glPushMatrix(); ${ops ? `${ops} ` : ''}${position} glPopMatrix();  /* moves with its transform */`;
}

const lightf = (pname: string, key: 'spot_exponent' | 'spot_cutoff' | 'constant_attenuation'
  | 'linear_attenuation' | 'quadratic_attenuation') =>
  (s: FilledScene, at: Where): string => `glLightf(${lightName(at.i)}, ${pname}, ${cFloat(light(s, at)[key])});`;

const lightfv = (pname: string, key: 'ambient' | 'diffuse' | 'specular' | 'position' | 'spot_direction') =>
  (s: FilledScene, at: Where): string => `glLightfv(${lightName(at.i)}, ${pname}, ${cVector(light(s, at)[key])});`;

type MaterialColor = 'ambient' | 'diffuse' | 'specular' | 'emission';

const materialfv = (pname: string, key: MaterialColor) =>
  (s: FilledScene, at: Where): string =>
    `glMaterialfv(GL_FRONT_AND_BACK, ${pname}, ${cVector(object(s, at).material[key])});`;

const backfv = (pname: string, key: MaterialColor) => (s: FilledScene, at: Where): string => {
  const value = object(s, at).material.back?.[key] ?? null;
  return value === null
    ? `/* GL_BACK keeps the GL_FRONT_AND_BACK ${pname} */`
    : `glMaterialfv(GL_BACK, ${pname}, ${cVector(value)});`;
};

const meshCall = (what: string) => (s: FilledScene, at: Where): string => {
  const mesh = object(s, at).mesh;
  if ('positions' in mesh) {
    return `/* ${what}: ${mesh.positions.length} vertices, ${mesh.indices.length} triangles, drawn as glBegin(GL_TRIANGLES) … glEnd() */`;
  }
  // a primitive's few numbers, or a mesh file's name: never a whole array into the call bar
  const args = Object.entries(mesh).filter(([key, v]) => key !== 'primitive' && typeof v !== 'object').map(([key, v]) => `${key} ${String(v)}`);
  return `/* ${what}: the lab's ${'primitive' in mesh ? mesh.primitive : 'mesh file'} (${args.join(', ')}), `
    + 'drawn as glBegin(GL_TRIANGLES) … glEnd() */';
};

const inlineCall = (what: string) => (): string =>
  `glBegin(GL_TRIANGLES); /* per index: */ glNormal3f(…); glColor4f(…); glVertex3f(…); glEnd();  /* ${what} */`;

const transformOp = (owner: 'light' | 'object') => (s: FilledScene, at: Where): string => {
  const ops = owner === 'light' ? light(s, at).transform : object(s, at).transform;
  const op = ops[at.j];
  if (op === undefined) return '';
  return owner === 'light'
    ? `glPushMatrix(); … ${transformCall(op)} … glLightfv(${lightName(at.i)}, GL_POSITION, …); glPopMatrix();`
    : `gluLookAt(…); glPushMatrix(); … ${transformCall(op)} … /* draw the mesh */ glPopMatrix();`;
};

// ---------------------------------------------------------------- the format's own facts, from its schema

/**
 * The values the format allows at `path` in `scene`, in the schema's order: the field's enum, or,
 * for the field that picks a member of a union (a camera's projection), each member's const.
 */
export function formatValues(scene: FilledScene, path: Path): string[] {
  const field = fieldAt(scene, path);
  if (field === null) throw new Error(`fields: ${path.join('.')} is not a field of the scene format`);
  const strings = (values: readonly unknown[]): string[] => values.filter((v): v is string => typeof v === 'string');
  if (field.node.enum !== undefined) return strings(field.node.enum);
  const union = field.node.const !== undefined ? fieldAt(scene, path.slice(0, -1))?.node.oneOf : undefined;
  const values = strings((union ?? []).map((member) =>
    member.$ref === undefined ? undefined : modelSchema(refName(member.$ref)).properties?.[field.name]?.const));
  if (values.length === 0) throw new Error(`fields: the schema lists no values for ${path.join('.')}`);
  return values;
}

/** The number member of a field's schema: spot_cutoff's cone (its other member is 180), a back shininess (not null). */
function numberNode(model: string, field: string): SchemaNode {
  const node = propertyOf(model, field);
  return node.anyOf?.find((member) => member.type === 'number' || member.type === 'integer') ?? node;
}

/**
 * A slider whose ends are the format's own bounds of `model.field`; `ends` replaces an end where the
 * format has none or where its bound is more than a slider can pick well (a tessellation's 512).
 */
function formatSlider(model: string, field: string, step: number,
  ends: Partial<Pick<Slider, 'min' | 'max'>> = {}): Slider {
  const node = numberNode(model, field);
  const min = ends.min ?? node.minimum;
  const max = ends.max ?? node.maximum;
  if (min === undefined || max === undefined) {
    const end = min === undefined ? 'minimum' : 'maximum';
    throw new Error(`fields: the schema gives ${model}.${field} no ${end} for a slider's end`);
  }
  return { min, max, step };
}

/** GL_SPOT_CUTOFF's cone, in degrees (0 to 90), and the one value outside it: no cone (180). */
export const CONE = formatSlider('Light', 'spot_cutoff', 0.5);
export { NO_CONE };

/** A tessellation slider's far end: fine enough for smooth Gouraud shading, well inside the format's bound. */
const DIVISIONS_MAX = 128;

// ---------------------------------------------------------------- value names

export const FACES = {
  front: 'GL_FRONT', back: 'GL_BACK', front_and_back: 'GL_FRONT_AND_BACK',
} as const satisfies Record<FilledColorMaterial['face'], string>;
export const COLOR_MATERIAL_MODES = {
  emission: 'GL_EMISSION', ambient: 'GL_AMBIENT', diffuse: 'GL_DIFFUSE', specular: 'GL_SPECULAR',
  ambient_and_diffuse: 'GL_AMBIENT_AND_DIFFUSE',
} as const satisfies Record<FilledColorMaterial['mode'], string>;
export const FRAMES = {
  world: 'world frame (fixed)',
  eye: 'eye frame (moves with you)',
  model: 'model frame (own transform)',
} as const satisfies Record<FilledLight['frame'], string>;

const ANY = 'any finite number';
const RGBA_RANGE = 'any numbers (clamped only at the end)';
const POSITION = { min: -10, max: 10, step: 0.05 };
const UNIT_VECTOR = { min: -1, max: 1, step: 0.01 };
const COLOR_CHANNEL = { min: 0, max: 1, step: 0.01 };

// ---------------------------------------------------------------- the table

const FIELDS: Record<string, FieldInfo> = {
  format: {
    gl: 'format', label: 'format version', help: 'Which version of the lab\'s scene format this file is written in.',
    call: () => '/* lightlab-scene/1: the lab\'s file format, not an OpenGL call */',
  },
  title: {
    gl: 'title', label: 'scene title', help: 'The scene\'s name, shown in the header and in preset lists.',
    call: () => '/* the scene\'s title: not an OpenGL call */',
  },
  description: {
    gl: 'description', label: 'lesson text', help: 'What the student reads beside the scene: what to look at and what to try.',
    call: () => '/* the scene\'s description: not an OpenGL call */',
  },
  'viewport.width': {
    gl: 'glViewport width', label: 'image width', unit: 'px', integer: true, slider: { min: 16, max: 1024, step: 1 },
    help: 'The width of the image in pixels: the drawing buffer is exactly this wide.',
    call: (s) => `glViewport(0, 0, ${s.viewport.width}, ${s.viewport.height});`,
  },
  'viewport.height': {
    gl: 'glViewport height', label: 'image height', unit: 'px', integer: true, slider: { min: 16, max: 1024, step: 1 },
    help: 'The height of the image in pixels.',
    call: (s) => `glViewport(0, 0, ${s.viewport.width}, ${s.viewport.height});`,
  },
  clear_color: {
    gl: 'glClearColor', label: 'background', range: RGBA_RANGE, slider: COLOR_CHANNEL,
    help: 'The color every pixel gets from glClear before anything is drawn.',
    call: (s) => `glClearColor(${s.clear_color.map(cFloat).join(', ')});`,
  },
  'camera.projection': {
    gl: 'gluPerspective or glOrtho', label: 'projection', options: { perspective: 'gluPerspective', ortho: 'glOrtho' },
    help: 'Perspective (far things look smaller) or orthographic (parallel projection).',
    call: projectionCall,
  },
  'camera.eye': {
    gl: 'gluLookAt eye', label: 'eye position', range: ANY, slider: { min: -20, max: 20, step: 0.05 },
    help: 'Where the viewer stands, in world coordinates. Drag on the image to orbit.', call: lookAtCall,
  },
  'camera.center': {
    gl: 'gluLookAt center', label: 'point looked at', range: ANY, slider: { min: -10, max: 10, step: 0.05 },
    help: 'The point the viewer looks at, the centre of orbiting.', call: lookAtCall,
  },
  'camera.up': {
    gl: 'gluLookAt up', label: 'up direction', range: 'any direction not along the view', slider: UNIT_VECTOR,
    help: 'Which way is up on the screen.', call: lookAtCall,
  },
  'camera.fovy': {
    gl: 'gluPerspective fovy', label: 'field of view', unit: '°', slider: { min: 5, max: 150, step: 0.5 },
    help: 'The vertical angle the camera sees.', call: projectionCall,
  },
  'camera.near': {
    gl: 'zNear', label: 'near plane', range: 'perspective: > 0 and < far; ortho: < far',
    slider: (s) => (s.camera.projection === 'ortho' ? { min: -50, max: 50, step: 0.1 } : { min: 0.01, max: 10, step: 0.01 }),
    help: 'Anything closer than this is clipped away.', call: projectionCall,
  },
  'camera.far': {
    gl: 'zFar', label: 'far plane', range: 'greater than near',
    slider: (s) => (s.camera.projection === 'ortho' ? { min: -50, max: 50, step: 0.1 } : { min: 0.5, max: 200, step: 0.5 }),
    help: 'Anything farther than this is clipped away.', call: projectionCall,
  },
  'camera.left': { gl: 'glOrtho left', label: 'left', slider: { min: -20, max: 20, step: 0.05 }, help: 'The left edge of the orthographic view volume.', call: projectionCall },
  'camera.right': { gl: 'glOrtho right', label: 'right', slider: { min: -20, max: 20, step: 0.05 }, help: 'The right edge of the orthographic view volume.', call: projectionCall },
  'camera.bottom': { gl: 'glOrtho bottom', label: 'bottom', slider: { min: -20, max: 20, step: 0.05 }, help: 'The bottom edge of the orthographic view volume.', call: projectionCall },
  'camera.top': { gl: 'glOrtho top', label: 'top', slider: { min: -20, max: 20, step: 0.05 }, help: 'The top edge of the orthographic view volume.', call: projectionCall },
  depth_test: {
    gl: 'GL_DEPTH_TEST', label: 'z-buffer', help: 'Keep the nearest surface at each pixel (GL_LESS against a depth buffer cleared to 1); off, later triangles paint over earlier ones.',
    call: (s) => (s.depth_test ? 'glEnable(GL_DEPTH_TEST); glDepthFunc(GL_LESS); glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);'
      : 'glDisable(GL_DEPTH_TEST);'),
  },
  lighting: {
    gl: 'GL_LIGHTING', label: 'lighting', help: 'On: the lighting equation colors each vertex; off: each vertex keeps its glColor.',
    call: (s) => enableCall('GL_LIGHTING', s.lighting),
  },
  shade_model: {
    gl: 'glShadeModel', label: 'shading', options: { smooth: 'GL_SMOOTH', flat: 'GL_FLAT' },
    help: 'GL_SMOOTH interpolates the vertex colors across a triangle; GL_FLAT gives it the color of its last vertex.',
    call: (s) => `glShadeModel(${s.shade_model === 'smooth' ? 'GL_SMOOTH' : 'GL_FLAT'});`,
  },
  front_face: {
    gl: 'glFrontFace', label: 'front face winding', options: { ccw: 'GL_CCW', cw: 'GL_CW' },
    help: 'Which winding on screen makes a triangle front-facing: counter-clockwise (GL_CCW) or clockwise (GL_CW).',
    call: (s) => `glFrontFace(${s.front_face === 'ccw' ? 'GL_CCW' : 'GL_CW'});`,
  },
  cull_face: {
    gl: 'GL_CULL_FACE', label: 'face culling',
    options: { none: 'off', back: 'GL_BACK', front: 'GL_FRONT', front_and_back: 'GL_FRONT_AND_BACK' },
    help: 'Throw away back-facing (or front-facing) triangles before they are drawn.',
    call: (s) => (s.cull_face === 'none' ? 'glDisable(GL_CULL_FACE);'
      : `glEnable(GL_CULL_FACE); glCullFace(${FACES[s.cull_face]});`),
  },
  normalize: {
    gl: 'GL_NORMALIZE', label: 'normalize normals', help: 'Rescale every eye-space normal to unit length, so scaled objects light correctly.',
    call: (s) => enableCall('GL_NORMALIZE', s.normalize),
  },
  rescale_normal: {
    gl: 'GL_RESCALE_NORMAL', label: 'rescale normals', help: 'Undo a uniform scale of the modelview on the normals (cheaper than GL_NORMALIZE, right only for uniform scaling).',
    call: (s) => enableCall('GL_RESCALE_NORMAL', s.rescale_normal),
  },
  per_fragment_lighting: {
    gl: 'per-pixel lighting', label: 'lab extension, not OpenGL 1.x',
    help: 'Evaluate the same equation at every pixel (Phong shading) instead of at the vertices, to compare with Gouraud shading.',
    call: (s) => `/* lab extension: lighting per ${s.per_fragment_lighting ? 'pixel (Phong shading)' : 'vertex, as OpenGL 1.x does'} */`,
  },
  'light_model.ambient': {
    gl: 'GL_LIGHT_MODEL_AMBIENT', label: 'global ambient', range: RGBA_RANGE, slider: COLOR_CHANNEL,
    help: 'Ambient light that comes from no light at all: a_cs, multiplied by each material\'s ambient.',
    call: (s) => `glLightModelfv(GL_LIGHT_MODEL_AMBIENT, ${cVector(s.light_model.ambient)});`,
  },
  'light_model.local_viewer': {
    gl: 'GL_LIGHT_MODEL_LOCAL_VIEWER', label: 'local viewer', help: 'Compute highlights from the true direction to the eye at each vertex, not from a viewer infinitely far along z.',
    call: (s) => `glLightModeli(GL_LIGHT_MODEL_LOCAL_VIEWER, ${cBool(s.light_model.local_viewer)});`,
  },
  'light_model.two_side': {
    gl: 'GL_LIGHT_MODEL_TWO_SIDE', label: 'two-sided lighting', help: 'Light back faces with the GL_BACK material and the negated normal.',
    call: (s) => `glLightModeli(GL_LIGHT_MODEL_TWO_SIDE, ${cBool(s.light_model.two_side)});`,
  },
  'light_model.color_control': {
    gl: 'GL_LIGHT_MODEL_COLOR_CONTROL', label: 'specular color',
    options: { single_color: 'GL_SINGLE_COLOR', separate_specular_color: 'GL_SEPARATE_SPECULAR_COLOR' },
    help: 'GL_SEPARATE_SPECULAR_COLOR adds the specular term after interpolation (and after texturing, in a full pipeline).',
    call: (s) => `glLightModeli(GL_LIGHT_MODEL_COLOR_CONTROL, ${s.light_model.color_control === 'single_color'
      ? 'GL_SINGLE_COLOR' : 'GL_SEPARATE_SPECULAR_COLOR'});`,
  },
  color_material: {
    gl: 'GL_COLOR_MATERIAL', label: 'color material', help: 'Let glColor (or the vertex colors) stand in for one material color.',
    call: (s) => (s.color_material === null ? 'glDisable(GL_COLOR_MATERIAL);'
      : `glColorMaterial(${FACES[s.color_material.face]}, ${COLOR_MATERIAL_MODES[s.color_material.mode]}); glEnable(GL_COLOR_MATERIAL);`),
  },
  'color_material.face': {
    gl: 'glColorMaterial face', label: 'faces', options: FACES, help: 'Which material (front, back or both) the color replaces.',
    call: (s) => (s.color_material === null ? '' : `glColorMaterial(${FACES[s.color_material.face]}, ${COLOR_MATERIAL_MODES[s.color_material.mode]});`),
  },
  'color_material.mode': {
    gl: 'glColorMaterial mode', label: 'property', options: COLOR_MATERIAL_MODES, help: 'Which material property the color replaces.',
    call: (s) => (s.color_material === null ? '' : `glColorMaterial(${FACES[s.color_material.face]}, ${COLOR_MATERIAL_MODES[s.color_material.mode]});`),
  },

  // ---------------------------------------------------------------- glLight
  'lights.*.enabled': {
    gl: 'GL_LIGHTi', label: 'light on', help: 'Whether this light adds its term to the sum.',
    call: (s, at) => enableCall(lightName(at.i), light(s, at).enabled),
  },
  'lights.*.ambient': {
    gl: 'GL_AMBIENT', label: 'ambient', range: RGBA_RANGE, slider: COLOR_CHANNEL,
    help: 'a_cl: light that reaches every surface whatever its normal, multiplied by the material\'s GL_AMBIENT.',
    call: lightfv('GL_AMBIENT', 'ambient'),
  },
  'lights.*.diffuse': {
    gl: 'GL_DIFFUSE', label: 'diffuse', range: RGBA_RANGE, slider: COLOR_CHANNEL,
    help: 'd_cl: the light\'s color, times (n · L) and the material\'s GL_DIFFUSE. GL_LIGHT0 defaults to white, the others to black.',
    call: lightfv('GL_DIFFUSE', 'diffuse'),
  },
  'lights.*.specular': {
    gl: 'GL_SPECULAR', label: 'specular', range: RGBA_RANGE, slider: COLOR_CHANNEL,
    help: 's_cl: the highlight\'s color, times (n · h)^shininess and the material\'s GL_SPECULAR.',
    call: lightfv('GL_SPECULAR', 'specular'),
  },
  'lights.*.position': {
    gl: 'GL_POSITION', label: 'position', range: ANY, slider: POSITION,
    components: [undefined, undefined, undefined, { min: 0, max: 2, step: 0.05 }],
    help: 'x, y, z, w, transformed by the modelview current at the call. w = 0: a directional light shining from direction (x, y, z).',
    call: lightfv('GL_POSITION', 'position'),
  },
  'lights.*.spot_direction': {
    gl: 'GL_SPOT_DIRECTION', label: 'spot direction', range: 'any direction (not 0, 0, 0)', slider: UNIT_VECTOR,
    help: 'The axis of the cone, transformed by the modelview\'s upper 3×3 at the call.',
    call: lightfv('GL_SPOT_DIRECTION', 'spot_direction'),
  },
  'lights.*.spot_exponent': {
    gl: 'GL_SPOT_EXPONENT', label: 'spot exponent', slider: formatSlider('Light', 'spot_exponent', 1),
    help: 'How fast the light falls off from the cone\'s axis: spot = (-L · direction)^exponent.',
    call: lightf('GL_SPOT_EXPONENT', 'spot_exponent'),
  },
  'lights.*.spot_cutoff': {
    gl: 'GL_SPOT_CUTOFF', label: 'spot cutoff', unit: '°', range: `${CONE.min} to ${CONE.max}, or ${NO_CONE} (no cone)`,
    slider: CONE,
    help: `The cone's half-angle: outside it the light gives nothing. ${NO_CONE} means no cone (a point or directional light).`,
    call: lightf('GL_SPOT_CUTOFF', 'spot_cutoff'),
  },
  'lights.*.constant_attenuation': {
    gl: 'GL_CONSTANT_ATTENUATION', label: 'constant (kc)', slider: formatSlider('Light', 'constant_attenuation', 0.01, { max: 4 }),
    help: 'kc in att = 1 / (kc + kl·d + kq·d²); for positional lights only.',
    call: lightf('GL_CONSTANT_ATTENUATION', 'constant_attenuation'),
  },
  'lights.*.linear_attenuation': {
    gl: 'GL_LINEAR_ATTENUATION', label: 'linear (kl)', slider: formatSlider('Light', 'linear_attenuation', 0.01, { max: 2 }),
    help: 'kl in att = 1 / (kc + kl·d + kq·d²): falls off with distance d.',
    call: lightf('GL_LINEAR_ATTENUATION', 'linear_attenuation'),
  },
  'lights.*.quadratic_attenuation': {
    gl: 'GL_QUADRATIC_ATTENUATION', label: 'quadratic (kq)', slider: formatSlider('Light', 'quadratic_attenuation', 0.01, { max: 2 }),
    help: 'kq in att = 1 / (kc + kl·d + kq·d²): falls off with the distance squared, as real light does.',
    call: lightf('GL_QUADRATIC_ATTENUATION', 'quadratic_attenuation'),
  },
  'lights.*.frame': {
    gl: 'where glLight(GL_POSITION) is called', label: 'frame', options: FRAMES,
    help: 'The modelview at glLightfv(GL_POSITION) decides where the light lives: after gluLookAt it stays in the scene; before it, it moves with you; inside glPushMatrix with its own glRotate, it circles the object.',
    call: (s, at) => frameCalls(light(s, at), at.i),
  },
  'lights.*.transform.*.translate': {
    gl: 'glTranslatef', label: 'translate', range: ANY, slider: POSITION, help: 'Moves the light (inside its glPushMatrix).',
    call: transformOp('light'),
  },
  'lights.*.transform.*.rotate': {
    gl: 'glRotatef', label: 'rotate (angle°, axis)', range: 'angle: any; axis: not 0, 0, 0', slider: { min: -1, max: 1, step: 0.01 },
    components: [{ min: -360, max: 360, step: 1 }],
    help: 'Turns the light about an axis through the origin: turn the angle to make it circle the object.',
    call: transformOp('light'),
  },
  'lights.*.transform.*.scale': {
    gl: 'glScalef', label: 'scale', range: ANY, slider: { min: -4, max: 4, step: 0.05 }, help: 'Scales the light\'s frame.',
    call: transformOp('light'),
  },

  // ---------------------------------------------------------------- objects and glMaterial
  'objects.*.name': {
    gl: 'name', label: 'object name', help: 'A name to tell the objects apart; not an OpenGL call.',
    call: () => '/* the object\'s name: not an OpenGL call */',
  },
  'objects.*.visible': {
    gl: 'drawn', label: 'draw this object', help: 'Off: the object is skipped (its glBegin/glEnd is not issued).',
    call: (s, at) => `/* ${object(s, at).visible ? 'drawn' : 'not drawn'} */`,
  },
  'objects.*.color': {
    gl: 'glColor4f', label: 'vertex color', range: RGBA_RANGE, slider: COLOR_CHANNEL,
    help: 'The color of every vertex without its own: what you see with GL_LIGHTING off, or with GL_COLOR_MATERIAL.',
    call: (s, at) => `glColor4f(${object(s, at).color.map(cFloat).join(', ')});`,
  },
  'objects.*.transform.*.translate': {
    gl: 'glTranslatef', label: 'translate', range: ANY, slider: POSITION, help: 'Moves the object.', call: transformOp('object'),
  },
  'objects.*.transform.*.rotate': {
    gl: 'glRotatef', label: 'rotate (angle°, axis)', range: 'angle: any; axis: not 0, 0, 0', slider: { min: -1, max: 1, step: 0.01 },
    components: [{ min: -360, max: 360, step: 1 }],
    help: 'Turns the object about an axis through its origin.', call: transformOp('object'),
  },
  'objects.*.transform.*.scale': {
    gl: 'glScalef', label: 'scale', range: ANY, slider: { min: -4, max: 4, step: 0.05 },
    help: 'Scales the object, and its normals with it: a reason for GL_NORMALIZE.', call: transformOp('object'),
  },
  'objects.*.mesh.primitive': {
    gl: 'mesh', label: 'shape', help: 'The lab\'s exact tessellations (sphere, cube, plane, torus), a mesh file, or triangles typed in.',
    call: meshCall('geometry'),
  },
  'objects.*.mesh.radius': { gl: 'radius', label: 'sphere radius', range: '> 0', slider: { min: 0.05, max: 5, step: 0.05 }, help: 'The sphere\'s radius.', call: meshCall('radius') },
  'objects.*.mesh.slices': { gl: 'slices', label: 'slices (around)', integer: true, slider: formatSlider('SphereMesh', 'slices', 1, { max: DIVISIONS_MAX }), help: 'Divisions around the y axis: more slices, smoother Gouraud shading.', call: meshCall('slices') },
  'objects.*.mesh.stacks': { gl: 'stacks', label: 'stacks (pole to pole)', integer: true, slider: formatSlider('SphereMesh', 'stacks', 1, { max: DIVISIONS_MAX }), help: 'Divisions from pole to pole.', call: meshCall('stacks') },
  'objects.*.mesh.size': { gl: 'size', label: 'cube edge', range: '> 0', slider: { min: 0.05, max: 5, step: 0.05 }, help: 'The length of the cube\'s edges.', call: meshCall('size') },
  'objects.*.mesh.width': { gl: 'width', label: 'plane width (x)', range: '> 0', slider: { min: 0.1, max: 20, step: 0.1 }, help: 'The plane\'s extent along x.', call: meshCall('width') },
  'objects.*.mesh.depth': { gl: 'depth', label: 'plane depth (z)', range: '> 0', slider: { min: 0.1, max: 20, step: 0.1 }, help: 'The plane\'s extent along z.', call: meshCall('depth') },
  'objects.*.mesh.nx': { gl: 'nx', label: 'columns', integer: true, slider: formatSlider('PlaneMesh', 'nx', 1, { max: DIVISIONS_MAX }), help: 'Quads along x: a finer grid shows a spotlight\'s cone under Gouraud shading.', call: meshCall('nx') },
  'objects.*.mesh.nz': { gl: 'nz', label: 'rows', integer: true, slider: formatSlider('PlaneMesh', 'nz', 1, { max: DIVISIONS_MAX }), help: 'Quads along z.', call: meshCall('nz') },
  'objects.*.mesh.major_radius': { gl: 'major_radius', label: 'ring radius', range: '> 0', slider: { min: 0.05, max: 5, step: 0.05 }, help: 'From the torus\'s centre to the middle of its tube.', call: meshCall('major radius') },
  'objects.*.mesh.minor_radius': { gl: 'minor_radius', label: 'tube radius', range: '> 0', slider: { min: 0.01, max: 3, step: 0.01 }, help: 'The radius of the tube.', call: meshCall('minor radius') },
  'objects.*.mesh.sides': { gl: 'sides', label: 'sides (around the tube)', integer: true, slider: formatSlider('TorusMesh', 'sides', 1, { max: DIVISIONS_MAX }), help: 'Divisions around the tube.', call: meshCall('sides') },
  'objects.*.mesh.rings': { gl: 'rings', label: 'rings (around the hole)', integer: true, slider: formatSlider('TorusMesh', 'rings', 1, { max: DIVISIONS_MAX }), help: 'Divisions around the ring.', call: meshCall('rings') },
  'objects.*.mesh.asset': {
    gl: 'mesh file', label: 'asset', range: 'a shipped name or an upload\'s id',
    help: 'A mesh shipped with the lab (teapot, gem) or one you uploaded (OBJ, STL, PLY, OFF, GLB).',
    call: (s, at) => { const m = object(s, at).mesh; return `/* the mesh file '${'asset' in m ? m.asset : ''}', drawn as GL_TRIANGLES */`; },
  },
  'objects.*.mesh.positions': { gl: 'glVertex3f', label: 'positions [[x, y, z], …]', help: 'One position per vertex, in object coordinates.', call: inlineCall('positions') },
  'objects.*.mesh.normals': { gl: 'glNormal3f', label: 'normals [[x, y, z], …]', help: 'One normal per vertex: what the lighting equation calls n.', call: inlineCall('normals') },
  'objects.*.mesh.indices': { gl: 'GL_TRIANGLES', label: 'triangles [[i, j, k], …]', help: 'Three vertex indices per triangle, counter-clockwise for the front with GL_CCW.', call: inlineCall('indices') },
  'objects.*.mesh.colors': { gl: 'glColor4f per vertex', label: 'colors [[r, g, b, a], …] (optional)', help: 'One color per vertex, or none (every vertex takes the object\'s glColor).', call: inlineCall('colors') },
  'objects.*.material.ambient': {
    gl: 'GL_AMBIENT', label: 'ambient', range: RGBA_RANGE, slider: COLOR_CHANNEL,
    help: 'a_cm: multiplies the global ambient and each light\'s GL_AMBIENT.', call: materialfv('GL_AMBIENT', 'ambient'),
  },
  'objects.*.material.diffuse': {
    gl: 'GL_DIFFUSE', label: 'diffuse', range: RGBA_RANGE, slider: COLOR_CHANNEL,
    help: 'd_cm: the surface\'s own color under a light, times (n · L). Its alpha is the vertex alpha.', call: materialfv('GL_DIFFUSE', 'diffuse'),
  },
  'objects.*.material.specular': {
    gl: 'GL_SPECULAR', label: 'specular', range: RGBA_RANGE, slider: COLOR_CHANNEL,
    help: 's_cm: the color of the highlight; black (the default) means no highlight at all.', call: materialfv('GL_SPECULAR', 'specular'),
  },
  'objects.*.material.emission': {
    gl: 'GL_EMISSION', label: 'emission', range: RGBA_RANGE, slider: COLOR_CHANNEL,
    help: 'e_cm: light the surface gives off by itself, added whatever the lights do.', call: materialfv('GL_EMISSION', 'emission'),
  },
  'objects.*.material.shininess': {
    gl: 'GL_SHININESS', label: 'shininess', slider: formatSlider('Material', 'shininess', 1),
    help: 'The exponent s of (n · h)^s: higher is a smaller, sharper highlight.',
    call: (s, at) => `glMaterialf(GL_FRONT_AND_BACK, GL_SHININESS, ${cFloat(object(s, at).material.shininess)});`,
  },
  'objects.*.material.back': {
    gl: 'GL_BACK', label: 'a back material of its own', help: 'Back faces (seen with GL_LIGHT_MODEL_TWO_SIDE) get their own values for the fields you set.',
    call: (s, at) => (object(s, at).material.back === null ? '/* GL_BACK = GL_FRONT_AND_BACK */' : 'glMaterialfv(GL_BACK, …);'),
  },
  'objects.*.material.back.ambient': { gl: 'GL_AMBIENT', label: 'back ambient', range: RGBA_RANGE, slider: COLOR_CHANNEL, help: 'GL_BACK\'s ambient.', call: backfv('GL_AMBIENT', 'ambient') },
  'objects.*.material.back.diffuse': { gl: 'GL_DIFFUSE', label: 'back diffuse', range: RGBA_RANGE, slider: COLOR_CHANNEL, help: 'GL_BACK\'s diffuse.', call: backfv('GL_DIFFUSE', 'diffuse') },
  'objects.*.material.back.specular': { gl: 'GL_SPECULAR', label: 'back specular', range: RGBA_RANGE, slider: COLOR_CHANNEL, help: 'GL_BACK\'s specular.', call: backfv('GL_SPECULAR', 'specular') },
  'objects.*.material.back.emission': { gl: 'GL_EMISSION', label: 'back emission', range: RGBA_RANGE, slider: COLOR_CHANNEL, help: 'GL_BACK\'s emission.', call: backfv('GL_EMISSION', 'emission') },
  'objects.*.material.back.shininess': {
    gl: 'GL_SHININESS', label: 'back shininess', slider: formatSlider('MaterialBack', 'shininess', 1), help: 'GL_BACK\'s shininess.',
    call: (s, at) => { const v = object(s, at).material.back?.shininess ?? null;
      return v === null ? '/* GL_BACK keeps the GL_FRONT_AND_BACK GL_SHININESS */' : `glMaterialf(GL_BACK, GL_SHININESS, ${cFloat(v)});`; },
  },
};

/** The pattern of a path: indices become `*` (`['lights', 0, 'spot_cutoff']` -> `lights.*.spot_cutoff`). */
export function patternOf(path: Path): string {
  return path.map((p) => (typeof p === 'number' ? '*' : p)).join('.');
}

/** The indices a path goes through. */
export function whereOf(path: Path): Where {
  const at: Where = { i: 0, k: 0, j: 0 };
  path.forEach((p, n) => {
    const next = path[n + 1];
    if (typeof next !== 'number') return;
    if (p === 'lights') at.i = next;
    else if (p === 'objects') at.k = next;
    else if (p === 'transform') at.j = next;
  });
  return at;
}

/** The field a path names (a vector's component names its vector), or null for none. */
export function fieldInfo(path: Path): FieldInfo | null {
  let p = path;
  while (p.length > 0) {
    const info = FIELDS[patternOf(p)];
    if (info !== undefined) return info;
    if (typeof p[p.length - 1] !== 'number') return null;
    p = p.slice(0, -1);
  }
  return null;
}

/** Every pattern of the table, for the test that it covers the schema. */
export function fieldPatterns(): string[] {
  return Object.keys(FIELDS);
}

/** The OpenGL name a field shows, with `GL_LIGHTi` filled in for a light's switch. */
export function glName(path: Path): string {
  const info = fieldInfo(path);
  if (info === null) return path.join('.');
  return info.gl === 'GL_LIGHTi' ? lightName(whereOf(path).i) : info.gl;
}

/** The call a field makes with the scene's current values ('' when the path is not in the scene). */
export function callOf(scene: FilledScene, path: Path): string {
  const info = fieldInfo(path);
  if (info === null) return '';
  try {
    return info.call(scene, whereOf(path));
  } catch {
    return '';  // a path the scene no longer has (a light just removed)
  }
}

/** The slider range of the number at `path` (a field, or a component of a vector field) in `scene`. */
export function sliderOf(path: Path, scene: FilledScene): Slider | null {
  const info = fieldInfo(path);
  if (info === null) return null;
  const last = path[path.length - 1];
  const component = typeof last === 'number' ? info.components?.[last] : undefined;
  if (component !== undefined) return component;
  if (info.slider === undefined) return null;
  return typeof info.slider === 'function' ? info.slider(scene) : info.slider;
}
