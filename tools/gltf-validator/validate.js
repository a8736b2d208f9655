#!/usr/bin/env node
// Runs Khronos' glTF validator on one .gltf or .glb file.
// Usage: node validate.js <file>
// Prints the issue counts as JSON, then each error and warning on its own line.
// Exit status: 0 when the report has no errors, 1 when it has, 2 when the file cannot be read
// or the validator cannot be loaded (run tools/install-deps.sh).
"use strict";

const fs = require("fs");
const path = require("path");

function fail(message) {
  console.error(`validate.js: ${message}`);
  process.exit(2);
}

if (process.argv.length !== 3) fail("usage: node validate.js <file.gltf|file.glb>");
const file = process.argv[2];

let validator;
try {
  validator = require("gltf-validator");
} catch (e) {
  fail(`cannot load the gltf-validator package (${e.message}); run tools/install-deps.sh`);
}

let bytes;
try {
  bytes = new Uint8Array(fs.readFileSync(file));
} catch (e) {
  fail(`cannot read ${file}: ${e.message}`);
}

validator
  .validateBytes(bytes, {
    uri: path.basename(file),
    maxIssues: 100,
    externalResourceFunction: (uri) =>
      new Promise((resolve, reject) => {
        const resolved = path.resolve(path.dirname(file), decodeURIComponent(uri));
        fs.readFile(resolved, (err, data) => (err ? reject(err.toString()) : resolve(new Uint8Array(data))));
      }),
  })
  .then((report) => {
    const issues = report.issues;
    console.log(
      JSON.stringify({
        file,
        numErrors: issues.numErrors,
        numWarnings: issues.numWarnings,
        numInfos: issues.numInfos,
        numHints: issues.numHints,
      })
    );
    for (const m of issues.messages) {
      if (m.severity <= 1) {
        const kind = m.severity === 0 ? "error" : "warning";
        console.log(`${kind} ${m.code} at ${m.pointer || m.offset || ""}: ${m.message}`);
      }
    }
    process.exit(issues.numErrors > 0 ? 1 : 0);
  })
  .catch((e) => fail(`validation failed: ${e}`));
