// SPDX-License-Identifier: MIT
//
// Builds the preview client, which primd serves at / (its --web-root): the pages' HTML and CSS
// copied, their scripts bundled by esbuild with three.js and plotly from node_modules
// (installed by `npm ci` from package-lock.json), so that nothing is fetched at run time.
// prim-client.js is also copied on its own, unbundled, for other web code to import.
//
//   node build.mjs [OUTDIR [DEPFILE]]    default web/dist; meson passes its build folder and a
//                                        depfile naming every input, so edits rebuild the page
import { build } from 'esbuild';
import { copyFileSync, mkdirSync, writeFileSync } from 'node:fs';
import { resolve } from 'node:path';

const here = new URL('.', import.meta.url).pathname;
const outdir = resolve(process.argv[2] ?? `${here}dist`);
const depfile = process.argv[3];
const copied = ['index.html', 'style.css', 'inspector.html', 'inspector.css', 'src/prim-client.js'];

mkdirSync(outdir, { recursive: true });
for (const file of copied) copyFileSync(`${here}${file}`, `${outdir}/${file.split('/').pop()}`);

const result = await build({
  entryPoints: [`${here}src/preview.js`, `${here}src/inspector.js`],
  bundle: true,
  format: 'esm',
  target: 'es2022',
  minify: true,
  sourcemap: true,
  metafile: true,
  outdir,
  logLevel: 'warning',
});

if (depfile) {
  const inputs = [...Object.keys(result.metafile.inputs).map((p) => resolve(p)),
    ...copied.map((f) => `${here}${f}`)];
  const escape = (p) => p.replace(/ /g, '\\ ');
  writeFileSync(depfile, `${escape(`${outdir}/index.html`)}: ${inputs.map(escape).join(' ')}\n`);
}
