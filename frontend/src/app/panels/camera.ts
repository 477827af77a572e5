/**
 * The camera (gluLookAt and gluPerspective or glOrtho), the viewport and background, and what the
 * scene says about itself (title, lesson text, format). Orbiting on the image writes the same
 * eye, center and ortho box these controls show.
 */
import { fillModel, type FilledScene } from '../../scene';
import { glCode, h } from '../dom';
import { formatValues } from '../fields';
import { selectControl, textControl } from '../controls/choice';
import { rgbaControl } from '../controls/color';
import { pointable, type Form } from '../controls/form';
import { numberControl, vectorControl } from '../controls/number';

const XYZ = ['x', 'y', 'z'] as const;

export function cameraPanel(form: Form, scene: FilledScene): HTMLElement {
  const editor = form.editor;
  const projection = selectControl(form, ['camera', 'projection'], formatValues(scene, ['camera', 'projection']), {
    onPick: (picked) => {
      const now = editor.scene().camera;
      const keep = { eye: now.eye, center: now.center, up: now.up, projection: picked };
      editor.set(['camera'], fillModel(picked === 'ortho' ? 'OrthoCamera' : 'PerspectiveCamera', keep), null);
    },
  });
  const lens = scene.camera.projection === 'ortho'
    ? (['left', 'right', 'bottom', 'top', 'near', 'far'] as const).map((k) => numberControl(form, ['camera', k]))
    : (['fovy', 'near', 'far'] as const).map((k) => numberControl(form, ['camera', k]));
  const format = h('p', { class: 'ctl readonly', 'data-field': 'format' },
    h('span', { class: 'name' }, glCode('format'), h('span', { class: 'what' }, 'file format')),
    h('output', { 'data-path': 'format' }, scene.format));
  pointable(editor, format, ['format']);
  return h('section', { class: 'section camera', 'aria-labelledby': 'h-camera', 'data-section': 'camera' },
    h('h2', { id: 'h-camera', tabindex: -1 }, 'Camera and image'),
    h('fieldset', { class: 'group' }, h('legend', {}, 'gluLookAt: where the viewer is'),
      vectorControl(form, ['camera', 'eye'], XYZ),
      vectorControl(form, ['camera', 'center'], XYZ),
      vectorControl(form, ['camera', 'up'], XYZ)),
    h('fieldset', { class: 'group' }, h('legend', {}, 'Projection'), projection, ...lens),
    h('fieldset', { class: 'group' }, h('legend', {}, 'glViewport and glClearColor'),
      numberControl(form, ['viewport', 'width']),
      numberControl(form, ['viewport', 'height']),
      rgbaControl(form, ['clear_color'])),
    h('fieldset', { class: 'group' }, h('legend', {}, 'About this scene'),
      textControl(form, ['title']),
      textControl(form, ['description'], true),
      format));
}
