// The header: which model primd has loaded, what it was trained from and under which licences,
// and the few numbers the planner and the oscillator run on.
import { el, list, reveal } from './dom.js';
import { fixed } from './format.js';

// Counts of items by key, most frequent first.
function countBy(items, key) {
  const counts = new Map();
  for (const item of items) counts.set(key(item), (counts.get(key(item)) ?? 0) + 1);
  return [...counts].sort((a, b) => b[1] - a[1]);
}

function counted(pairs, label) {
  return el('ul', {}, pairs.map(([name, n]) => el('li', {}, `${n} ${n === 1 ? label : `${label}s`}: ${name}`)));
}

function provenancePairs(provenance, report) {
  if (!provenance) return [['Training data', 'primd did not send the provenance of this model.']];
  const takes = provenance.takes;
  const noted = report.takes.filter((take) => take.note).length;
  return [
    ['Trained by', el('code', {}, `${provenance.tool} ${provenance.arguments}`)],
    ['Seed, samples', `seed ${provenance.seed}, ${provenance.samples} samples a cycle`],
    [
      'Takes',
      `${takes.length} takes of ${countBy(takes, (t) => t.actor).length} actors` +
        (noted ? `; ${noted} gave no action (see “Takes” below)` : ''),
    ],
    ['Data sets', counted(countBy(takes, (t) => t.file.split('/')[0]), 'take')],
    ['Licences', counted(countBy(takes, (t) => t.licence), 'take')],
  ];
}

export function renderSummary(model, report) {
  const omega = report.omega_rad_s;
  const reach = model.reach_height_m;
  document.getElementById('summary-list').append(
    ...list([
      ['Model', el('span', {}, el('code', {}, model.path), ` (${model.format}, version ${model.version})`)],
      ...provenancePairs(model.provenance, report),
      ['Comfort distance', `${fixed(model.comfort_m, 3, ' m')} from the hips to the target when the reach begins`],
      [
        'Reach heights',
        `typical ${fixed(reach.typical, 2, ' m')}, trained from ${fixed(reach.min, 2)} to ${fixed(reach.max, 2, ' m')} above the floor`,
      ],
      [
        'Oscillator',
        `ω = ${fixed(omega, 3, ' rad/s')} (${fixed(omega / (2 * Math.PI), 3, ' Hz')}, one cycle in ` +
          `${fixed((2 * Math.PI) / omega, 3, ' s')})`,
      ],
    ]),
  );
  reveal('summary');
}
