// Plotly as every figure of the page uses it: nothing reaches beyond primd (no Chart Studio
// link, no MathJax, system fonts rather than Plotly's web font) and one look for all figures.
import Plotly from 'plotly.js-cartesian-dist-min';

const CONFIG = {
  displaylogo: false,
  showSendToCloud: false,
  plotlyServerURL: '',
  typesetMath: false,
  responsive: true,
};

const FONT = {
  family: 'system-ui, -apple-system, "Segoe UI", Roboto, "Helvetica Neue", Arial, sans-serif',
  size: 13,
  color: '#1d2330',
};

// One colour per thing drawn, the same wherever it appears on the page.
export const COLORS = {
  anechoic: '#1f77b4',
  constrained: '#9467bd',
  pca: '#2ca02c',
  chosen: '#d62728',
  paper: '#111111',
  step: '#e07b39',
  adapt: '#2a9d8f',
  reach: '#6a4c93',
  sources: ['#1f77b4', '#d62728', '#2ca02c', '#ff7f0e', '#8c564b', '#e377c2', '#17becf', '#7f7f7f'],
};

export function axis(title, extra = {}) {
  return {
    title: { text: title, standoff: 8 },
    showline: true,
    linecolor: '#888',
    ticks: 'outside',
    gridcolor: '#e6e8ec',
    zeroline: false,
    automargin: true,
    ...extra,
  };
}

// A panel title above a subplot, as Plotly has none of its own.
export function panelTitle(text, xaxis = 'x', yaxis = 'y') {
  return {
    text: `<b>${text}</b>`,
    xref: `${xaxis} domain`,
    yref: `${yaxis} domain`,
    x: 0,
    y: 1,
    yshift: 8,
    xanchor: 'left',
    yanchor: 'bottom',
    showarrow: false,
  };
}

// Draws traces into element; resolves to the number of traces drawn.
export async function draw(element, traces, layout) {
  await Plotly.newPlot(
    element,
    traces,
    {
      font: FONT,
      paper_bgcolor: '#fff',
      plot_bgcolor: '#fff',
      hoverlabel: { font: FONT },
      margin: { l: 70, r: 20, t: 40, b: 60 },
      ...layout,
    },
    CONFIG,
  );
  return traces.length;
}
