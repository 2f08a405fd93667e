// The locally weighted linear regressions from step parameters to each action's means and weights.
import { actionLabel } from './actions.js';
import { el, table } from './dom.js';
import { precise } from './format.js';

export function renderLwlr(lwlr) {
  return [
    el('h3', {}, 'LWLR maps from step parameters to means and weights'),
    table(
      ['Action', 'Instances', 'Left out (other hand)', 'Bandwidth', 'Leave-one-out RMSE'],
      Object.entries(lwlr).map(([name, a]) => [
        actionLabel(name),
        String(a.instances),
        String(a.other_hand),
        precise(a.bandwidth),
        precise(a.loo_rmse),
      ]),
    ),
  ];
}
