#!/usr/bin/env node
// Validates a .glb / .gltf file with the Khronos glTF validator (npm gltf-validator, installed
// by tools/setup.sh into .cache/npm). Prints one line: errors, warnings, infos, and the first
// errors' codes and JSON pointers; exits 1 when the file has errors, 2 when it cannot be read.
//
//   node tools/gltf_validate.js out.glb
const path = require('path');
const fs = require('fs');

const npmDir = process.env.ORATE_NPM_DIR || path.join(__dirname, '..', '.cache', 'npm');
let validator;
try {
  validator = require(path.join(npmDir, 'node_modules', 'gltf-validator'));
} catch (e) {
  console.error(`gltf_validate: gltf-validator is not installed in ${npmDir} (run tools/setup.sh)`);
  process.exit(2);
}
const file = process.argv[2];
if (!file) {
  console.error('usage: gltf_validate.js FILE.glb');
  process.exit(2);
}
let bytes;
try {
  bytes = new Uint8Array(fs.readFileSync(file));
} catch (e) {
  console.error(`gltf_validate: cannot read ${file}: ${e.message}`);
  process.exit(2);
}
validator.validateBytes(bytes, {maxIssues: 100}).then((report) => {
  const issues = report.issues;
  const errors = issues.messages.filter((m) => m.severity === 0).slice(0, 5)
      .map((m) => `${m.code} at ${m.pointer}`);
  console.log(`${file}: ${issues.numErrors} errors, ${issues.numWarnings} warnings, ` +
              `${issues.numInfos} infos${errors.length ? ': ' + errors.join('; ') : ''}`);
  process.exit(issues.numErrors > 0 ? 1 : 0);
}).catch((e) => {
  console.error(`gltf_validate: ${file}: ${e.message || e}`);
  process.exit(2);
});
