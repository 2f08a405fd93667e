// SPDX-License-Identifier: MIT
//
// The browser preview of primd: one character, or a crowd, streamed from a session and drawn
// with three.js; the mouse sets and drags the selected agent's goal. The modules under
// preview/ hold one concept each; preview/app.js wires them together.

import { Preview } from './preview/app.js';
import { readOptions } from './preview/config.js';
import { Panel } from './preview/panel.js';
import { View } from './preview/scene.js';

const panel = new Panel(document.getElementById('panel'));
let view = null;
try {
  view = new View(document.getElementById('view'));
} catch (err) {
  panel.set({ state: 'closed', message: `WebGL is not available here: ${err.message}` });
}
if (view) {
  const preview = new Preview(view, readOptions(location.search), panel);
  window.primPreview = preview.hooks();
  preview.connect().catch((err) => preview.say(err.message));
}
