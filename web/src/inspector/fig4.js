// Fig. 4: Q against the number of periodic sources for PCA and for anechoic demixing with free
// and with shared delays, for the normal steps (action 1) and for all actions, every method
// learning from the same trials and scored on the same held-out trials (the free-delay model
// fitting a held-out trial's delays as well as its weights, as its name says). The top row is
// the paper's kind (held out, on what is left after the means and s0), with the chosen model and
// the paper's values marked; the bottom row is the same on the whole centred trajectories. Solid
// lines hold whole actors out (q, q_centred), dashed ones whole takes (q_take, q_centred_take;
// reports written before take folds have none, and then only the solid lines are drawn).
import { NUMBERED } from './actions.js';
import { reveal } from './dom.js';
import { percent } from './format.js';
import { PAPER_Q } from './paper.js';
import { axis, COLORS, draw, panelTitle } from './plot.js';

const METHODS = [
  ['anechoic', 'anechoic, free delays (fitted on each held-out trial)'],
  ['constrained', 'anechoic, delays shared across trials'],
  ['pca', 'PCA'],
];
const PANELS = [
  ['action1', 'x', 'y'],
  ['all', 'x2', 'y2'],
];

const GROUPINGS = {
  actor: { suffix: '', held: 'actors held out', dash: 'solid' },
  take: { suffix: ', takes held out', held: 'takes held out', dash: 'dash' },
};

function curves(q, set, xaxis, yaxis, first, grouping = 'actor') {
  if (!q) return [];
  const g = GROUPINGS[grouping];
  return METHODS.map(([method, name]) => ({
    type: 'scatter',
    mode: 'lines+markers',
    name: name + g.suffix,
    legendgroup: method + g.suffix,
    showlegend: first,
    x: q[method][set].map((_, i) => i + 1),
    y: q[method][set],
    xaxis,
    yaxis,
    line: { color: COLORS[method], width: 2, dash: g.dash },
    marker: { size: 6 },
    hovertemplate: `${name}, ${g.held}<br>%{x} + 1 sources: Q = %{y:.1%}<extra></extra>`,
  }));
}

function chosenMarker(c, xaxis, yaxis, first) {
  return {
    type: 'scatter',
    mode: 'markers+text',
    name: 'chosen model (actor held out)',
    legendgroup: 'chosen',
    showlegend: first,
    x: [c.periodic],
    y: [c.q],
    text: [`chosen ${percent(c.q)}`],
    textposition: 'bottom right',
    textfont: { color: COLORS.chosen },
    xaxis,
    yaxis,
    marker: { symbol: 'circle-open', size: 16, color: COLORS.chosen, line: { width: 2.5 } },
    hovertemplate:
      `chosen: ${c.periodic} + ${c.nonperiodic} sources<br>actor held out ${percent(c.q)}` +
      `<br>take held out ${percent(c.q_take)}<br>in-sample ${percent(c.q_train)}<extra></extra>`,
  };
}

function paperMarker(set, xaxis, yaxis, first) {
  const { periodic, q } = PAPER_Q[set];
  return {
    type: 'scatter',
    mode: 'markers+text',
    name: 'paper (Fig. 4 circles)',
    legendgroup: 'paper',
    showlegend: first,
    x: [periodic],
    y: [q],
    text: [`paper ${percent(q)}`],
    textposition: 'top left',
    xaxis,
    yaxis,
    marker: { symbol: 'diamond-open', size: 13, color: COLORS.paper, line: { width: 2 } },
    hovertemplate: `paper: ${periodic} + 1 sources, Q = ${percent(q)}<extra></extra>`,
  };
}

// The lower end of the Q axis, shared by both panels of a row so that they compare at a glance.
function floorOf(traces) {
  const ys = traces.flatMap((t) => t.y).filter((y) => y !== null);
  return Math.floor(Math.min(...ys) * 20) / 20;
}

function layout(traces, title) {
  const q = axis('Q (approximation quality)', { tickformat: '.0%', hoverformat: '.1%', range: [floorOf(traces), 1.005] });
  const k = axis('periodic sources (+ 1 non-periodic s0)', { dtick: 1, range: [0.5, 8.5] });
  return {
    grid: { rows: 1, columns: 2, pattern: 'independent', xgap: 0.1 },
    xaxis: k,
    xaxis2: k,
    yaxis: q,
    yaxis2: { ...q, matches: 'y' },
    legend: { orientation: 'h', x: 0, y: -0.25 },
    margin: { l: 70, r: 20, t: 70, b: 40 },
    title: { text: title, x: 0, xanchor: 'left', font: { size: 14 } },
    annotations: PANELS.map(([set, xaxis, yaxis]) => panelTitle(NUMBERED[set], xaxis, yaxis)),
  };
}

export async function drawFig4(report) {
  reveal('fig4', `Curves: ${report.q_kind}.`);
  const held = PANELS.flatMap(([set, xaxis, yaxis], i) => [
    ...curves(report.q, set, xaxis, yaxis, i === 0),
    ...curves(report.q_take, set, xaxis, yaxis, i === 0, 'take'),
    paperMarker(set, xaxis, yaxis, i === 0),
    chosenMarker(report.chosen[set], xaxis, yaxis, i === 0),
  ]);
  const centred = PANELS.flatMap(([set, xaxis, yaxis], i) => [
    ...curves(report.q_centred, set, xaxis, yaxis, i === 0),
    ...curves(report.q_centred_take, set, xaxis, yaxis, i === 0, 'take'),
  ]);
  const drawn = await Promise.all([
    draw(document.getElementById('fig4-plot'), held, layout(held, 'Held out, residual after the means and s0 (the paper’s kind)')),
    draw(
      document.getElementById('fig4-centred-plot'),
      centred,
      layout(centred, 'Held out, whole centred trajectories (q_centred): nothing but the means removed'),
    ),
  ]);
  return drawn[0] + drawn[1];
}
