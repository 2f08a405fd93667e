// The model inspector: draws the training report of the model primd has loaded (the paper's
// Fig. 4 to 7, the chosen model and how it was validated) from /v1/model and /v1/model/report.
import { fetchJson } from './inspector/api.js';
import { renderChosen } from './inspector/chosen.js';
import {renderLikeForLike} from './inspector/like-for-like.js';
import { reveal } from './inspector/dom.js';
import { drawFig4 } from './inspector/fig4.js';
import { drawFig5 } from './inspector/fig5.js';
import { drawFig6 } from './inspector/fig6.js';
import { drawFig7 } from './inspector/fig7.js';
import { renderLwlr } from './inspector/lwlr.js';
import { renderSummary } from './inspector/summary.js';
import { renderSvr } from './inspector/svr.js';
import { renderTakes } from './inspector/takes.js';
import { renderValidation } from './inspector/validation.js';

// The end-to-end tests' hook: ready once every figure is drawn, figures.figN its trace count,
// likeForLike the rows of that table.
const state = {
    ready : false,
    error : null,
    figures : {fig4 : 0, fig5 : 0, fig6 : 0, fig7 : 0},
    likeForLike : 0
};
window.primInspector = state;

const status = document.getElementById('status');

// The preview takes the same ?token=, so the way back keeps it.
document.getElementById('preview-link').href = `index.html${window.location.search}`;

async function main() {
  const [model, report] = await Promise.all([fetchJson('/v1/model'), fetchJson('/v1/model/report')]);
  try {
    renderSummary(model, report);
    renderChosen(report.chosen);
    state.likeForLike = renderLikeForLike(report.like_for_like);
    const [fig4, fig5, fig6, fig7] = await Promise.all([
      drawFig4(report),
      drawFig5(report),
      drawFig6(report),
      drawFig7(report),
    ]);
    state.figures = { fig4, fig5, fig6, fig7 };
    document
      .getElementById('details-body')
      .append(
        ...renderValidation(report),
        ...renderSvr(report.svr),
        ...renderLwlr(report.lwlr),
        ...renderTakes(report.takes),
      );
    reveal('details');
  } catch (error) {
    // A report of another shape than this page knows: say so rather than leave it half drawn.
    throw new Error(`The model's report could not be drawn: ${error.message}`);
  }
  status.hidden = true;
  state.ready = true;
}

main().catch((error) => {
  state.error = error.message;
  status.textContent = error.message;
  status.classList.add('error');
});
