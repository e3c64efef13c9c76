// Runs the Khronos glTF-Validator (npm package `gltf-validator`) on each file named on
// the command line and prints one JSON line per file: {"file", "errors", "warnings",
// "messages": [first error/warning codes]}. Exit code 0 even when files have errors;
// the Rust test decides. Used by crates/loader/tests/roundtrip.rs.
const fs = require('fs');
const path = require('path');
const validator = require('gltf-validator');

async function main() {
  for (const file of process.argv.slice(2)) {
    const data = new Uint8Array(fs.readFileSync(file));
    const dir = path.dirname(file);
    const report = await validator.validateBytes(data, {
      uri: path.basename(file),
      maxIssues: 100,
      // External resources are read only from the file's own folder.
      externalResourceFunction: (uri) =>
        new Promise((resolve, reject) => {
          const p = path.join(dir, decodeURIComponent(uri));
          if (path.relative(dir, p).startsWith('..')) return reject(new Error('outside'));
          fs.readFile(p, (err, d) => (err ? reject(err) : resolve(new Uint8Array(d))));
        }),
    });
    const issues = report.issues;
    const messages = issues.messages
      .filter((m) => m.severity <= 1)
      .slice(0, 10)
      .map((m) => `${m.severity === 0 ? 'E' : 'W'} ${m.code} ${m.pointer || ''}: ${m.message}`);
    console.log(JSON.stringify({ file, errors: issues.numErrors, warnings: issues.numWarnings, messages }));
  }
}

main().catch((e) => {
  console.error(String(e));
  process.exit(2);
});
