// The support vector regressions that map the oscillator's state (x, y) onto each periodic source.
import { el, table } from './dom.js';
import { precise } from './format.js';

export function renderSvr(svr) {
  return [
    el('h3', {}, 'Sources as SVR maps of the oscillator state (RBF kernel)'),
    table(
      ['Source', 'C', 'γ', 'ε', 'CV RMSE', 'RMSE on the cycle', 'RMSE off the cycle', 'Support vectors'],
      svr.map((s, j) => [
        `s${j + 1}`,
        precise(s.c),
        precise(s.gamma),
        precise(s.epsilon),
        precise(s.cv_rmse),
        precise(s.rmse_on_cycle),
        precise(s.rmse_off_cycle),
        String(s.support_vectors),
      ]),
    ),
  ];
}
