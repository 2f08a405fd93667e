// SPDX-License-Identifier: MIT
//
// validate-gltf.mjs - does a glTF binary written by prim pass the Khronos glTF-Validator?
//
//   node validate-gltf.mjs OUT.glb OUT.json
//
// OUT.glb and OUT.json come from run-check.py (export-expected --glb, or prim synth). The
// validator (npm gltf-validator, pinned in package-lock.json) reads the file with every
// check on and no limit on the messages; each message is printed. What must hold: no error
// and no warning (infos and hints are printed and allowed), and the report's summary shows
// what prim means to write: one animation, a skin, one draw call (the stick figure), and as
// many keyframes as OUT.json has frames in every sampler's input.
// Exits 1 when a check fails, 2 on bad usage.

import { readFileSync } from 'node:fs';
import validator from 'gltf-validator';

const { validateBytes, version } = validator;

const SEVERITY = ['error', 'warning', 'info', 'hint'];

async function main(argv) {
  if (argv.length !== 2) {
    console.error('usage: node validate-gltf.mjs OUT.glb OUT.json');
    return 2;
  }
  const [glbPath, jsonPath] = argv;
  const expected = JSON.parse(readFileSync(jsonPath, 'utf8'));
  const bytes = new Uint8Array(readFileSync(glbPath));
  let report;
  try {
    report = await validateBytes(bytes, { uri: glbPath, format: 'glb', maxIssues: 0, writeTimestamp: false });
  } catch (e) {
    console.log(`FAIL: the validator rejected ${glbPath}: ${e}`);
    return 1;
  }
  const { issues, info } = report;
  for (const m of issues.messages)
    console.log(`glTF-Validator ${SEVERITY[m.severity] ?? m.severity}: ${m.code} at ${m.pointer ?? m.offset ?? ''}: ${m.message}`);
  console.log(`glTF-Validator ${version()} ${glbPath}: ${issues.numErrors} errors, ${issues.numWarnings} warnings, ` +
    `${issues.numInfos} infos, ${issues.numHints} hints; ${info.animationCount} animation, skins ${info.hasSkins}, ` +
    `${info.drawCallCount} draw call, ${info.totalVertexCount} vertices, ${info.totalTriangleCount} triangles`);

  const failures = [];
  if (issues.numErrors !== 0) failures.push(`${issues.numErrors} errors`);
  if (issues.numWarnings !== 0) failures.push(`${issues.numWarnings} warnings`);
  if (issues.truncated) failures.push('the report was truncated');
  if (info.animationCount !== 1) failures.push(`${info.animationCount} animations, expected 1`);
  if (info.hasSkins !== true) failures.push('no skin');
  if (info.drawCallCount !== 1) failures.push(`${info.drawCallCount} draw calls, expected 1 (the stick figure)`);

  // The keyframe count, from the JSON chunk itself (the validator has checked its layout).
  const jsonLength = new DataView(bytes.buffer, bytes.byteOffset).getUint32(12, true);
  const gltf = JSON.parse(new TextDecoder().decode(bytes.subarray(20, 20 + jsonLength)));
  for (const sampler of gltf.animations[0].samplers) {
    const count = gltf.accessors[sampler.input].count;
    if (count !== expected.frames) failures.push(`a sampler has ${count} keyframes, expected ${expected.frames}`);
  }
  for (const f of failures) console.log(`FAIL: ${f}`);
  return failures.length ? 1 : 0;
}

process.exitCode = await main(process.argv.slice(2));
