// The chosen model's cross-validation: one fold per held-out actor (report.cv), and one per
// held-out take (report.cv_take), the latter folded away as it runs to a row per take.
import { el, table } from './dom.js';
import { percent } from './format.js';

function median(values) {
  const sorted = [...values].sort((a, b) => a - b);
  const mid = sorted.length >> 1;
  return sorted.length % 2 ? sorted[mid] : (sorted[mid - 1] + sorted[mid]) / 2;
}

export function renderValidation(report) {
  const byActor = table(
    ['Held-out actor', 'Takes', 'Instances', 'Q', 'Q, action 1'],
    report.cv.map((f) => [f.held_out_actor, String(f.held_out.length), String(f.instances), percent(f.q), percent(f.q_action1)]),
  );
  const qs = report.cv_take.map((f) => f.q).filter((q) => q !== null);
  const byTake = table(
    ['Held-out take', 'Instances', 'Q', 'Q, action 1'],
    report.cv_take.map((f) => [f.held_out.join(', '), String(f.instances), percent(f.q), percent(f.q_action1)]),
  );
  return [
    el('h3', {}, `Cross-validation: ${report.cv_kind}`),
    byActor,
    el(
      'details',
      {},
      el(
        'summary',
        {},
        `Leave one take out: ${report.cv_take.length} folds, Q from ${percent(Math.min(...qs))} to ` +
          `${percent(Math.max(...qs))}, median ${percent(median(qs))}`,
      ),
      el('div', { class: 'scroll' }, byTake),
    ),
  ];
}
