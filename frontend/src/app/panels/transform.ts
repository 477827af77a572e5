/**
 * A list of transform ops (glTranslatef / glRotatef / glScalef), in call order: the last one acts
 * on the vertex first. Each op can change kind, move earlier or later, or go; new ones are added
 * at the end. Used by objects and by lights in the `model` frame.
 */
import type { TransformOp } from '../../scene';
import { button, getAt, h, idOf, moved, pathKey, type Path } from '../dom';
import { transformCall } from '../fields';
import { pointable, type Form } from '../controls/form';
import { vectorControl } from '../controls/number';

type Kind = 'translate' | 'rotate' | 'scale';
const KINDS: readonly Kind[] = ['translate', 'rotate', 'scale'];
const CALLS: Record<Kind, string> = { translate: 'glTranslatef', rotate: 'glRotatef', scale: 'glScalef' };
const FRESH: Record<Kind, () => TransformOp> = {
  translate: () => ({ translate: [0, 0, 0] }),
  rotate: () => ({ rotate: [0, 0, 1, 0] }),
  scale: () => ({ scale: [1, 1, 1] }),
};
const COMPONENTS: Record<Kind, readonly string[]> = {
  translate: ['x', 'y', 'z'], rotate: ['angle°', 'axis x', 'axis y', 'axis z'], scale: ['x', 'y', 'z'],
};

export function kindOf(op: TransformOp): Kind {
  return 'translate' in op ? 'translate' : 'rotate' in op ? 'rotate' : 'scale';
}

export function transformEditor(form: Form, path: Path, title: string): HTMLElement {
  const editor = form.editor;
  const now = (): TransformOp[] => form.get(path) as TransformOp[];
  const ops = now();
  const list = h('ol', { class: 'ops' });
  ops.forEach((op, j) => {
    const kind = kindOf(op);
    const at = [...path, j];
    const select = h('select', { 'data-path': pathKey(at), 'data-role': 'kind', id: idOf(at, 'kind'),
      'aria-label': `operation ${j + 1}` },
    ...KINDS.map((k) => h('option', { value: k, selected: k === kind }, CALLS[k])));
    select.addEventListener('change', () => { editor.set(at, FRESH[select.value as Kind](), null); });
    const key = `${pathKey(at)}-`;
    const tools = h('span', { class: 'op-tools' },
      button('↑', () => { editor.set(path, moved(now(), j, j - 1), null); }, { disabled: j === 0,
        'aria-label': `move ${CALLS[kind]} ${j + 1} earlier`, title: 'earlier', 'data-key': `${key}up` }),
      button('↓', () => { editor.set(path, moved(now(), j, j + 1), null); }, { disabled: j === ops.length - 1,
        'aria-label': `move ${CALLS[kind]} ${j + 1} later`, title: 'later', 'data-key': `${key}down` }),
      button('✕', () => { editor.set(path, now().filter((_, n) => n !== j), null); },
        { 'aria-label': `remove ${CALLS[kind]} ${j + 1}`, title: 'remove', 'data-key': `${key}remove` }));
    const call = h('code', { class: 'op-call' });
    form.bind((scene) => {
      const current = getAt(scene, at) as TransformOp | undefined;
      call.textContent = current !== undefined ? transformCall(current) : '';
    });
    const item = h('li', { class: 'op' }, h('div', { class: 'op-head' }, select, call, tools),
      vectorControl(form, [...at, kind], COMPONENTS[kind]));
    pointable(editor, item, [...at, kind]);
    list.append(item);
  });
  const add = h('div', { class: 'add' }, ...KINDS.map((k) => button(`+ ${CALLS[k]}`, () => {
    editor.set(path, [...now(), FRESH[k]()], null);
  }, { 'aria-label': `add ${CALLS[k]} to ${title}`, 'data-key': `${pathKey(path)}-add-${k}` })));
  return h('fieldset', { class: 'transform', 'data-field': pathKey(path) },
    h('legend', {}, title), ops.length === 0 ? h('p', { class: 'hint' }, 'No transform: the identity.') : list, add);
}
