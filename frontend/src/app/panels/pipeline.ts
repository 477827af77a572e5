/**
 * The pipeline's state, grouped as a course meets it: hidden surfaces and faces (GL_DEPTH_TEST,
 * glShadeModel, GL_CULL_FACE, glFrontFace), lighting and normals (GL_LIGHTING, GL_NORMALIZE,
 * GL_RESCALE_NORMAL, the lab's per-pixel lighting), glLightModel, and glColorMaterial.
 */
import { fillModel, type FilledScene } from '../../scene';
import { h, type Path } from '../dom';
import { formatValues } from '../fields';
import { boolControl, radioControl, selectControl } from '../controls/choice';
import { rgbaControl } from '../controls/color';
import type { Form } from '../controls/form';

function group(title: string, ...children: (HTMLElement | null)[]): HTMLElement {
  return h('fieldset', { class: 'group' }, h('legend', {}, title), ...children);
}

function colorMaterial(form: Form, scene: FilledScene, values: (path: Path) => string[]): HTMLElement {
  const row = boolControl(form, ['color_material'], {
    text: 'glColor stands in for a material color',
    value: (on) => (on ? fillModel('ColorMaterial', {}) : null), ticked: (v) => v !== null,
  });
  return group('glColorMaterial', row,
    ...(scene.color_material === null ? [] : [
      selectControl(form, ['color_material', 'face'], values(['color_material', 'face'])),
      selectControl(form, ['color_material', 'mode'], values(['color_material', 'mode'])),
    ]));
}

export function pipelinePanel(form: Form, scene: FilledScene): HTMLElement {
  const values = (path: Path): string[] => formatValues(scene, path);
  return h('section', { class: 'section pipeline', 'aria-labelledby': 'h-pipeline', 'data-section': 'pipeline' },
    h('h2', { id: 'h-pipeline', tabindex: -1 }, 'Pipeline state'),
    group('Hidden surfaces and faces',
      boolControl(form, ['depth_test']),
      radioControl(form, ['shade_model'], values(['shade_model'])),
      selectControl(form, ['cull_face'], values(['cull_face'])),
      radioControl(form, ['front_face'], values(['front_face']))),
    group('Lighting and normals',
      boolControl(form, ['lighting']),
      boolControl(form, ['normalize']),
      boolControl(form, ['rescale_normal']),
      boolControl(form, ['per_fragment_lighting'])),
    group('glLightModel',
      rgbaControl(form, ['light_model', 'ambient']),
      boolControl(form, ['light_model', 'local_viewer']),
      boolControl(form, ['light_model', 'two_side']),
      selectControl(form, ['light_model', 'color_control'], values(['light_model', 'color_control']))),
    colorMaterial(form, scene, values));
}
