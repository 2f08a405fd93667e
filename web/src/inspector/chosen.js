// The chosen model's table: how many sources each action uses and how well they reconstruct it,
// beside the paper's figures where it gives them.
import { NUMBERED } from './actions.js';
import { table, reveal } from './dom.js';
import { percent } from './format.js';
import { PAPER_Q } from './paper.js';

export function renderChosen(chosen) {
  const rows = Object.entries(NUMBERED)
    .filter(([key]) => chosen[key])
    .map(([key, label]) => {
      const c = chosen[key];
      return [
        label,
        `${c.periodic} + ${c.nonperiodic}`,
        String(c.instances),
        percent(c.q),
        percent(c.q_take),
        percent(c.q_train),
        PAPER_Q[key] ? `${percent(PAPER_Q[key].q)} at ${PAPER_Q[key].periodic} + 1` : '—',
      ];
    });
  document
    .getElementById('chosen-table')
    .append(
      table(
        ['Action', 'Sources', 'Instances', 'Q, actor held out', 'Q, take held out', 'Q, in-sample', 'Paper'],
        rows,
      ),
    );
  reveal('chosen');
}
