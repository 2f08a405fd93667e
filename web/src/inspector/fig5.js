// Fig. 5: the learned periodic sources over one cycle of the oscillator, the ones of action 1
// (with the non-periodic s0, dashed) in panel a, the ones added for actions 2 and 3 in panel b.
import { reveal } from './dom.js';
import { axis, COLORS, draw, panelTitle } from './plot.js';

// The non-periodic source is sent as its formula in the phase; these are the ones the page can draw.
const NONPERIODIC = {
  'cos(phi / 2)': (phi) => Math.cos(phi / 2),
};

const PHASE_TICKS = {
  tickvals: [0, Math.PI / 2, Math.PI, (3 * Math.PI) / 2, 2 * Math.PI],
  ticktext: ['0', 'π/2', 'π', '3π/2', '2π'],
  range: [0, 2 * Math.PI],
};

// A periodic source sampled at phases 2πi/n, closed at 2π with its first sample.
function periodic(samples, j, xaxis, yaxis) {
  const n = samples.length;
  return {
    type: 'scatter',
    mode: 'lines',
    name: `s${j + 1}`,
    x: [...samples.map((_, i) => (2 * Math.PI * i) / n), 2 * Math.PI],
    y: [...samples, samples[0]],
    xaxis,
    yaxis,
    line: { color: COLORS.sources[j % COLORS.sources.length], width: 2 },
    hovertemplate: `s${j + 1}(φ = %{x:.2f} rad) = %{y:.3f}<extra></extra>`,
  };
}

function nonperiodic(formula) {
  const f = NONPERIODIC[formula];
  if (!f) return [];
  const x = Array.from({ length: 129 }, (_, i) => (2 * Math.PI * i) / 128);
  return [
    {
      type: 'scatter',
      mode: 'lines',
      name: `s0 = ${formula} (right axis)`,
      x,
      y: x.map(f),
      xaxis: 'x',
      yaxis: 'y2',
      line: { color: '#111', width: 2, dash: 'dash' },
      hovertemplate: `s0(φ = %{x:.2f} rad) = %{y:.3f}<extra></extra>`,
    },
  ];
}

export async function drawFig5(report) {
  const { sources, nonperiodic: formula } = report.figures.fig5;
  const first = report.chosen.action1.periodic;
  const drawable = formula in NONPERIODIC;
  reveal(
    'fig5',
    `${sources.length} periodic sources, ${sources[0]?.length ?? 0} samples over one cycle (unit norm over the ` +
      `samples), and the non-periodic s0 = ${formula}${drawable ? '' : ' (a formula this page cannot draw)'}; ` +
      `φ is the phase of the leading oscillator, one cycle lasting 2π/ω = ${((2 * Math.PI) / report.omega_rad_s).toFixed(3)} s.`,
  );
  const traces = [
    ...sources.slice(0, first).map((s, j) => periodic(s, j, 'x', 'y')),
    ...nonperiodic(formula),
    ...sources.slice(first).map((s, j) => periodic(s, j + first, 'x2', 'y3')),
  ];
  // Two stacked panels; s0 (amplitude 1) gets its own right axis so the unit-norm sources stay legible.
  const value = axis('source value', { zeroline: true, zerolinecolor: '#bbb' });
  const phase = axis('phase φ of the leading oscillator (rad)', { ...PHASE_TICKS, domain: [0, 0.82] });
  return draw(document.getElementById('fig5-plot'), traces, {
    xaxis: { ...phase, anchor: 'y' },
    yaxis: { ...value, domain: [0.58, 1], anchor: 'x' },
    yaxis2: axis('s0', {
      overlaying: 'y',
      side: 'right',
      anchor: 'x',
      range: [-1.05, 1.05],
      tickvals: [-1, -0.5, 0, 0.5, 1],
      showgrid: false,
    }),
    xaxis2: { ...phase, anchor: 'y3' },
    yaxis3: { ...value, domain: [0, 0.4], anchor: 'x2' },
    legend: { x: 0.9, xanchor: 'left', y: 1 },
    margin: { l: 70, r: 20, t: 40, b: 60 },
    annotations: [
      panelTitle(`a) the ${first} periodic sources of action 1 and the non-periodic s0 (dashed)`, 'x', 'y'),
      panelTitle('b) the periodic sources added for actions 2 and 3', 'x2', 'y3'),
    ],
  });
}
