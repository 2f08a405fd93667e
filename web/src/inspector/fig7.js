// Fig. 7: the LWLR maps from the step's length and duration to one mixing weight, as a filled
// contour over the training range of each action whose map the report holds.
import { NUMBERED } from './actions.js';
import { el, reveal } from './dom.js';
import { axis, draw } from './plot.js';

// n values evenly from range[0] to range[1], ends included, as the report's grid is sampled.
function spread([lo, hi], n) {
  return Array.from({ length: n }, (_, i) => lo + ((hi - lo) * i) / (n - 1));
}

function drawMap(container, key, map, letter) {
  const element = el('div', { class: 'plot', id: `fig7-${key}` });
  container.append(element);
  const trace = {
    type: 'contour',
    // The grid's rows run over the duration, its columns over the length.
    x: spread(map.length_m, map.weight[0].length),
    y: spread(map.duration_s, map.weight.length),
    z: map.weight,
    colorscale: 'Viridis',
    contours: { coloring: 'heatmap', showlabels: true, labelfont: { color: '#fff', size: 11 } },
    line: { color: 'rgba(255,255,255,0.6)' },
    colorbar: { title: { text: 'weight (rad)', side: 'right' } },
    hovertemplate: 'length %{x:.2f} m<br>duration %{y:.2f} s<br>weight %{z:.3f} rad<extra></extra>',
  };
  return draw(element, [trace], {
    title: { text: `${letter}) ${NUMBERED[key] ?? key}`, x: 0, xanchor: 'left', font: { size: 14 } },
    xaxis: axis('step length (m)'),
    yaxis: axis('step duration (s)'),
    margin: { l: 70, r: 20, t: 50, b: 60 },
  });
}

export async function drawFig7(report) {
  const { output, maps } = report.figures.fig7;
  const keys = Object.keys(maps);
  reveal(
    'fig7',
    keys.length
      ? `Output: ${output}, over the range of lengths and durations the action was trained on.`
      : 'The report holds no LWLR map (neither normal nor adaptive steps were trained).',
  );
  const container = document.getElementById('fig7-plots');
  const drawn = await Promise.all(
    keys.map((key, i) => drawMap(container, key, maps[key], String.fromCharCode(97 + i))),
  );
  return drawn.reduce((sum, n) => sum + n, 0);
}
