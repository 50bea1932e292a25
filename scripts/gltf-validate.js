#!/usr/bin/env node
// Validates glTF files with the Khronos glTF-Validator (npm `gltf-validator`) and prints
// one JSON line per file: errors, warnings and the first messages. Exits 1 when any file
// has errors. `.ci/run` installs the validator into target/gltf-validator; the tests set
// NODE_PATH to it.
//   NODE_PATH=target/gltf-validator/node_modules node scripts/gltf-validate.js A.glb B.gltf
const validator = require('gltf-validator');
const fs = require('fs');
const path = require('path');

async function main() {
  let failed = 0;
  for (const file of process.argv.slice(2)) {
    const data = new Uint8Array(fs.readFileSync(file));
    const resources = (uri) => new Promise((resolve, reject) => {
      try {
        resolve(new Uint8Array(fs.readFileSync(path.resolve(path.dirname(file), decodeURIComponent(uri)))));
      } catch (e) {
        reject(e.toString());
      }
    });
    const report = await validator.validateBytes(data, { uri: file, externalResourceFunction: resources });
    const issues = report.issues;
    const messages = issues.messages
      .filter((m) => m.severity <= 1)
      .slice(0, 10)
      .map((m) => `${m.severity === 0 ? 'error' : 'warning'} ${m.code} ${m.pointer || ''}: ${m.message}`);
    console.log(JSON.stringify({ file, errors: issues.numErrors, warnings: issues.numWarnings, messages }));
    if (issues.numErrors > 0) failed++;
  }
  process.exit(failed ? 1 : 0);
}

main().catch((e) => {
  console.error(e);
  process.exit(2);
});
