/**
 * The lesson beside the image: the scene's title and its text (the scene's own description, or
 * its preset's), written as paragraphs; lines that start with "- " or "* " become a list, so a
 * lesson's "things to try" read as one.
 */
import { h } from './dom';

export interface LessonView {
  show(title: string, text: string): void;
}

/** Paragraphs and lists of a lesson text (plain text: nothing in it is taken as markup). */
export function lessonBlocks(text: string): ({ kind: 'p'; text: string } | { kind: 'ul'; items: string[] })[] {
  const blocks: ({ kind: 'p'; text: string } | { kind: 'ul'; items: string[] })[] = [];
  for (const chunk of text.split(/\n\s*\n/)) {
    const lines = chunk.split('\n').map((l) => l.trim()).filter((l) => l !== '');
    let paragraph: string[] = [];
    let items: string[] = [];
    const flush = (): void => {
      if (paragraph.length > 0) blocks.push({ kind: 'p', text: paragraph.join(' ') });
      if (items.length > 0) blocks.push({ kind: 'ul', items });
      paragraph = [];
      items = [];
    };
    for (const line of lines) {
      const item = /^[-*•]\s+(.*)$/.exec(line);
      if (item !== null) {
        if (paragraph.length > 0) { blocks.push({ kind: 'p', text: paragraph.join(' ') }); paragraph = []; }
        items.push(item[1] as string);
      } else {
        if (items.length > 0) { blocks.push({ kind: 'ul', items }); items = []; }
        paragraph.push(line);
      }
    }
    flush();
  }
  return blocks;
}

export function lessonView(root: HTMLElement): LessonView {
  const heading = h('h2', { id: 'lesson-title' });
  const body = h('div', { id: 'scene-description', class: 'lesson-text' });
  const empty = h('p', { class: 'hint' }, 'This scene has no lesson text. Open a lesson from Scenes…, or write one under '
    + 'Camera and image → About this scene.');
  root.replaceChildren(heading, body, empty);
  return {
    show(title, text) {
      heading.textContent = title || 'Untitled scene';
      body.replaceChildren(...lessonBlocks(text).map((b) => (b.kind === 'p'
        ? h('p', {}, b.text) : h('ul', {}, ...b.items.map((i) => h('li', {}, i))))));
      body.hidden = text === '';
      empty.hidden = text !== '';
    },
  };
}
