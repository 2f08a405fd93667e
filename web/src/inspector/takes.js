// The training takes: how many instances of each action were cut from each, and why a take gave
// none; folded away, as there is a row per take.
import { ACTION_NAMES, actionLabel } from './actions.js';
import { el, table } from './dom.js';

export function renderTakes(takes) {
  const noted = takes.filter((t) => t.note).length;
  return [
    el('h3', {}, 'Takes'),
    el(
      'details',
      {},
      el('summary', {}, `${takes.length} takes, ${noted} of them with a note`),
      el(
        'div',
        { class: 'scroll takes' },
        table(
          ['Take', 'Actor', ...ACTION_NAMES.map(actionLabel), 'Note'],
          takes.map((t) => [t.file, t.actor, ...ACTION_NAMES.map((a) => String(t.actions[a] ?? 0)), t.note ?? '']),
        ),
      ),
    ),
  ];
}
