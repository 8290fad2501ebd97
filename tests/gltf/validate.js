// Runs Khronos' glTF-Validator (npm package gltf-validator) on each file
// given; prints one line per file and every error and warning; exits 1 when
// a file has an error. External resources resolve from the file's folder.
//   node tests/gltf/validate.js FILE.gltf|FILE.glb ...
// (NODE_PATH, or tests/gltf/node_modules from install_validator.sh, must
// hold gltf-validator.)
"use strict";
const fs = require("fs");
const path = require("path");
const validator = require("gltf-validator");

async function main(files) {
  let bad = 0;
  for (const f of files) {
    const bytes = new Uint8Array(fs.readFileSync(f));
    const report = await validator.validateBytes(bytes, {
      uri: path.basename(f),
      externalResourceFunction: (uri) =>
        new Promise((resolve, reject) => {
          try {
            resolve(new Uint8Array(fs.readFileSync(path.resolve(path.dirname(f), decodeURIComponent(uri)))));
          } catch (e) {
            reject(e.toString());
          }
        }),
    });
    const i = report.issues;
    console.log(`${f}: ${i.numErrors} errors, ${i.numWarnings} warnings, ${i.numInfos} infos, ${i.numHints} hints`);
    for (const m of i.messages)
      if (m.severity <= 1)
        console.log(`  ${m.severity === 0 ? "error" : "warning"} ${m.code} ${m.pointer || ""}: ${m.message}`);
    if (i.numErrors > 0) ++bad;
  }
  return bad ? 1 : 0;
}

main(process.argv.slice(2)).then(
  (code) => process.exit(code),
  (e) => {
    console.error(`validate.js: ${e}`);
    process.exit(2);
  });
