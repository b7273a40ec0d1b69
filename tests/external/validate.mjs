// SPDX-License-Identifier: GPL-3.0-or-later
// Runs the Khronos glTF-Validator on one .glb or .gltf file and prints a JSON summary:
//   {"file", "validator", "errors", "warnings", "infos", "hints", "messages": [{severity, code, pointer, message}]}
// Usage: node validate.mjs FILE [--all]   (--all lists infos and hints too; by default errors and warnings)
// Exit code: 0 no errors, 1 errors, 2 the file could not be read or parsed at all.
import fs from 'node:fs';
import path from 'node:path';
import validator from 'gltf-validator';

const args = process.argv.slice(2);
const file = args.find((a) => !a.startsWith('--'));
if (!file) {
  console.error('usage: node validate.mjs FILE.glb|FILE.gltf [--all]');
  process.exit(2);
}
const full = path.resolve(file);
let bytes;
try {
  bytes = new Uint8Array(fs.readFileSync(full));
} catch (e) {
  console.error(`validate.mjs: ${file}: ${e.message}`);
  process.exit(2);
}

const severities = ['error', 'warning', 'info', 'hint'];
const keep = args.includes('--all') ? 4 : 2;
// External buffers and images of a .gltf are resolved beside the file, as a viewer would.
const readBeside = (uri) => fs.promises.readFile(path.resolve(path.dirname(full), decodeURIComponent(uri)))
  .then((d) => new Uint8Array(d));

try {
  const report = await validator.validateBytes(bytes, {
    uri: path.basename(full),
    // Force GLB parsing for .glb so that a broken header is reported as such, not as "unknown format".
    format: /\.glb$/i.test(full) ? 'glb' : undefined,
    maxIssues: 0,
    writeTimestamp: false,
    externalResourceFunction: readBeside,
  });
  const issues = report.issues;
  const out = {
    file,
    validator: report.validatorVersion,
    errors: issues.numErrors,
    warnings: issues.numWarnings,
    infos: issues.numInfos,
    hints: issues.numHints,
    messages: issues.messages.filter((m) => m.severity < keep).map((m) => ({
      severity: severities[m.severity], code: m.code, pointer: m.pointer ?? m.offset ?? null, message: m.message,
    })),
  };
  console.log(JSON.stringify(out, null, 1));
  process.exit(out.errors > 0 ? 1 : 0);
} catch (e) {
  console.error(`validate.mjs: ${file}: validator rejected the file: ${e}`);
  process.exit(2);
}
