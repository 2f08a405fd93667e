// Fig. 6: for one take that has all three actions, the magnitude per joint of the weights of the
// non-periodic s0 and of the first periodic source s1, one bar colour per action in both panels.
import { actionLabel } from './actions.js';
import { reveal } from './dom.js';
import { axis, COLORS, draw, panelTitle } from './plot.js';

const PANELS = [
  ['w0', 's0 (non-periodic)', 'x', 'y'],
  ['w1', 's1 (first periodic source)', 'x2', 'y2'],
];

function bars(fig, [key, source, xaxis, yaxis], first) {
  return fig.actions.map((a) => ({
    type: 'bar',
    name: actionLabel(a.action),
    legendgroup: a.action,
    showlegend: first,
    x: fig.joints,
    y: a[key],
    xaxis,
    yaxis,
    marker: { color: COLORS[a.action] },
    hovertemplate: `${actionLabel(a.action)}<br>%{x}: |w| of ${source} = %{y:.3f} rad<extra></extra>`,
  }));
}

export async function drawFig6(report) {
  const fig = report.figures.fig6;
  reveal(
    'fig6',
    fig.take
      ? `Take ${fig.take}. |w| is the length of a joint's weight vector over its three exponential-map ` +
          'components (rad); each panel has its own scale.'
      : 'No take of the training data has all three actions, so there is no example to draw.',
  );
  const traces = PANELS.flatMap((panel, i) => bars(fig, panel, i === 0));
  const joints = axis('joint', { tickangle: -45 });
  return draw(document.getElementById('fig6-plot'), traces, {
    barmode: 'group',
    bargap: 0.2,
    xaxis: { ...joints, anchor: 'y' },
    yaxis: { ...axis('|w| of s0 (rad)', { rangemode: 'tozero' }), domain: [0.6, 1] },
    xaxis2: { ...joints, anchor: 'y2' },
    yaxis2: { ...axis('|w| of s1 (rad)', { rangemode: 'tozero' }), domain: [0, 0.38] },
    legend: { orientation: 'h', x: 0, y: 1.1, yanchor: 'bottom' },
    margin: { l: 70, r: 20, t: 70, b: 80 },
    annotations: PANELS.map(([, source, xaxis, yaxis]) => panelTitle(`weights of ${source}`, xaxis, yaxis)),
  });
}
