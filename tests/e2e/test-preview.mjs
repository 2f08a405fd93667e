// SPDX-License-Identifier: MIT
//
// The preview client in Debian's chromium, driven by playwright-core, against a real primd:
//   node test-preview.mjs PRIMD SOURCE_ROOT WEB_ROOT OUTDIR
// The page loads without console errors and connects; the character moves between two
// screenshots; a click on the floor sends a goal and the character's root approaches it; a drag
// of the goal makes it replan; crowd mode renders 200 agents; the model inspector draws the
// report. Screenshots go to OUTDIR.
import { existsSync, mkdtempSync, readFileSync, rmSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { chromium } from 'playwright-core';
import { pixelDifference } from './png.mjs';
import { check, failed, startPrimd } from './primd.mjs';

const [primd, root, webRoot, out] = process.argv.slice(2);
const CHROMIUM = process.env.PRIM_CHROMIUM ?? '/usr/bin/chromium';
const sleep = (ms) => new Promise((resolve) => setTimeout(resolve, ms));
const distance2d = (p, q) => Math.hypot(p[0] - q[0], p[2] - q[2]);

// web/build-page.py leaves a stand-in page, marked, where it could not build the real one.
if (!existsSync(`${webRoot}/index.html`) || readFileSync(`${webRoot}/index.html`, 'utf8').includes('name="prim-preview" content="not built"')) {
  console.log(`FAIL the preview client is not built in ${webRoot}: npm ci --prefix web, then build again (bash tools/dev.sh test does both)`);
  process.exit(1);
}
const d = await startPrimd({ primd, model: `${root}/models/default.json`, webRoot, out });
const profile = mkdtempSync(`${tmpdir()}/prim-e2e-chromium-`);
const context = await chromium.launchPersistentContext(profile, {
  executablePath: CHROMIUM,
  headless: true,
  args: ['--no-sandbox', '--disable-gpu', '--disable-background-networking'],
  viewport: { width: 1024, height: 700 },
});
const problems = [];
const offsite = [];
context.on('request', (r) => {
  if (!r.url().startsWith(d.base) && !r.url().startsWith(`ws://127.0.0.1:${d.ws}/`)) offsite.push(r.url());
});

async function open(path) {
  const page = await context.newPage();
  page.on('console', (m) => {
    if (m.type() === 'error') problems.push(`${path}: console: ${m.text()}`);
  });
  page.on('pageerror', (e) => problems.push(`${path}: uncaught: ${e.message}`));
  await page.goto(`${d.base}${path}`);
  return page;
}

// Polls fn in the page until it returns something truthy; returns it, or null after timeoutMs.
async function until(page, fn, arg, timeoutMs) {
  try {
    return await (await page.waitForFunction(fn, arg, { timeout: timeoutMs, polling: 100 })).jsonValue();
  } catch {
    return null;
  }
}

try {
  const page = await open('/');
  const ready = await until(page, () => window.primPreview?.ready && window.primPreview.state === 'open', null, 15000);
  check(ready === true, 'the page connects and spawns its character');

  // It walks to its first goal by itself: two screenshots half a second apart differ.
  const walking = await until(page, () => {
    const p = window.primPreview;
    const r = p.root(p.selectedId);
    return r && Math.hypot(r[0], r[2]) > 0.3 ? r : null;
  }, null, 10000);
  check(walking !== null, `the character walks off on its own (root ${walking?.map((v) => v.toFixed(2))})`);
  const shot1 = await page.screenshot({ path: `${out}/preview-1.png` });
  const root1 = await page.evaluate(() => window.primPreview.root(window.primPreview.selectedId));
  await sleep(500);
  const shot2 = await page.screenshot({ path: `${out}/preview-2.png` });
  const root2 = await page.evaluate(() => window.primPreview.root(window.primPreview.selectedId));
  const changed = pixelDifference(shot1, shot2);
  check(changed > 0.002 && distance2d(root1, root2) > 0.1,
    `the character moves between two screenshots: ${(100 * changed).toFixed(1)} % of pixels, ${distance2d(root1, root2).toFixed(2)} m`);

  // Once it stands again, a click on the floor 2.5 m to its side sends it there.
  await until(page, () => {
    const p = window.primPreview;
    const f = p.client.lastFrame;
    const i = f ? f.indexOf(p.selectedId) : -1;
    return i >= 0 && f.actions[i] === 'stand' && p.lastGoal !== null;
  }, null, 20000);
  const here = await page.evaluate(() => window.primPreview.root(window.primPreview.selectedId));
  const spot = [here[0] + 2.5, 0, here[2] + 1];
  const [x, y] = await page.evaluate((p) => window.primPreview.worldToScreen(p), spot);
  await page.mouse.click(x, y);
  const goal = await until(page, (s) => {
    const g = window.primPreview.lastGoal;
    return g && Math.hypot(g[0] - s[0], g[2] - s[2]) < 0.2 ? g : null;
  }, spot, 3000);
  check(goal !== null, `a click on the floor at (${spot[0].toFixed(2)}, ${spot[2].toFixed(2)}) sends a goal there (${goal?.map((v) => v.toFixed(2))})`);
  await sleep(4000);
  const there = await page.evaluate(() => window.primPreview.root(window.primPreview.selectedId));
  await page.screenshot({ path: `${out}/preview-3-goal.png` });
  check(distance2d(there, spot) < distance2d(here, spot) - 1,
    `the root approaches it: ${distance2d(here, spot).toFixed(2)} m -> ${distance2d(there, spot).toFixed(2)} m`);

  // Dragging the goal 1.5 m on sends it again as it goes; the agent replans and heads there.
  // (The camera follows the agent meanwhile, so the floor under the pointer shifts: the goal
  // lands near, not at, the point aimed for.)
  await page.evaluate(() => {
    window.plansSeen = 0;
    window.primPreview.client.addEventListener('plan', () => window.plansSeen++);
  });
  const aim = [spot[0] + 1.5, 0, spot[2] + 0.5];
  const [gx, gy] = await page.evaluate((g) => window.primPreview.worldToScreen(g), goal);
  const [mx, my] = await page.evaluate((p) => window.primPreview.worldToScreen(p), aim);
  await page.mouse.move(gx, gy);
  await page.mouse.down();
  await page.mouse.move(mx, my, { steps: 20 });
  await page.mouse.up();
  const dragged = await until(page, (g0) => {
    const g = window.primPreview.lastGoal;
    return g && Math.hypot(g[0] - g0[0], g[2] - g0[2]) > 1 && window.plansSeen > 0 ? g : null;
  }, goal, 3000);
  const plans = await page.evaluate(() => window.plansSeen);
  check(dragged !== null, `dragging the goal moves it ${dragged ? distance2d(dragged, goal).toFixed(2) : 0} m and the agent replans (${plans} plans on the way)`);
  await sleep(3000);
  const later = await page.evaluate(() => window.primPreview.root(window.primPreview.selectedId));
  await page.screenshot({ path: `${out}/preview-3-dragged.png` });
  const target = dragged ?? goal;
  check(distance2d(later, target) < distance2d(there, target) - 0.5,
    `the root heads for the dragged goal: ${distance2d(there, target).toFixed(2)} m -> ${distance2d(later, target).toFixed(2)} m`);

  // Crowd mode: 200 agents, all drawn.
  await page.evaluate(() => window.primPreview.setCrowd(200));
  const crowd = await until(page, () => {
    const p = window.primPreview;
    return p.agentCount >= 200 && p.renderedAgents >= 200 ? p.renderedAgents : null;
  }, null, 30000);
  const f0 = await page.evaluate(() => window.primPreview.framesRendered);
  await sleep(2000);
  const f1 = await page.evaluate(() => window.primPreview.framesRendered);
  const poseMs = await page.evaluate(() => window.primPreview.poseMs);
  await page.screenshot({ path: `${out}/preview-4-crowd.png` });
  check(crowd >= 200 && f1 > f0, `crowd mode renders ${crowd} agents (${((f1 - f0) / 2).toFixed(0)} animation frames/s in this headless software-rendered chromium; the page's own work ${poseMs.toFixed(2)} ms a frame)`);
  await page.close();

  // The model inspector draws the report of the loaded model.
  const inspector = await open('/inspector.html');
  const figures = await until(inspector, () => window.primInspector?.ready && window.primInspector.figures, null, 20000);
  await inspector.screenshot({ path: `${out}/inspector.png`, fullPage: true });
  check(figures !== null && figures.fig4 >= 6 && figures.fig5 > 0 && figures.fig6 > 0 && figures.fig7 > 0,
    `the inspector draws Fig. 4 to 7 (${JSON.stringify(figures)})`);
  const likeForLike = await inspector.evaluate(() => window.primInspector.likeForLike);
  check(likeForLike >= 3, `the inspector draws the like-for-like table beside the paper's 95.6 % (${likeForLike} rows)`);
  await inspector.close();

  check(problems.length === 0, `no console errors or uncaught exceptions${problems.length ? `: ${problems.join('; ')}` : ''}`);
  check(offsite.length === 0, `no request leaves primd${offsite.length ? `: ${offsite.slice(0, 3).join(' ')}` : ''}`);
} finally {
  await context.close();
  rmSync(profile, { recursive: true, force: true });
  await d.stop();
}
writeFileSync(`${out}/README.txt`, 'Screenshots of tests/e2e/test-preview.mjs: preview-1 and -2 half a second apart, preview-3-goal after a click on the floor, preview-3-dragged after the goal was dragged, preview-4 crowd mode, inspector the model inspector.\n');
process.exit(failed() ? 1 : 0);
