// Compares two folders of PNG files with pixelmatch in one node process, as `wmr compare`
// compares them: the same relative names, pixelmatch's defaults (threshold 0.1, anti-aliased
// pixels excluded, checkerboard blending). Prints one JSON object: how many pairs, how many
// differ, and each pair's mismatch count, so benches/compare.rs can check that wmr counts the
// same.
//
// Usage: node pixelmatch_folders.mjs EXPECTED_DIR ACTUAL_DIR [THRESHOLD]
// pixelmatch and pngjs come from the node_modules folder named by WMR_BENCH_NODE_MODULES, or
// else from the one beside this script (`npm ci` here installs the versions package-lock.json
// pins: pixelmatch 7.2.0, pngjs 7.0.0).

import fs from 'node:fs';
import path from 'node:path';
import {createRequire} from 'node:module';
import {fileURLToPath, pathToFileURL} from 'node:url';

const here = path.dirname(fileURLToPath(import.meta.url));
const modules = process.env.WMR_BENCH_NODE_MODULES || path.join(here, 'node_modules');
const require = createRequire(path.join(path.resolve(modules), '..', 'resolve-from-here.js'));
const {PNG} = require('pngjs');
const pixelmatch = (await import(pathToFileURL(require.resolve('pixelmatch')).href)).default;

const [expected, actual, threshold = '0.1'] = process.argv.slice(2);
if (!expected || !actual) {
    console.error('usage: node pixelmatch_folders.mjs EXPECTED_DIR ACTUAL_DIR [THRESHOLD]');
    process.exit(2);
}
const names = fs.readdirSync(expected).filter(n => n.toLowerCase().endsWith('.png')).sort();
const counts = {};
let differ = 0;
for (const name of names) {
    const a = PNG.sync.read(fs.readFileSync(path.join(expected, name)));
    const b = PNG.sync.read(fs.readFileSync(path.join(actual, name)));
    if (a.width !== b.width || a.height !== b.height) throw new Error(`${name}: sizes differ`);
    const n = pixelmatch(a.data, b.data, null, a.width, a.height, {threshold: Number(threshold)});
    counts[name] = n;
    if (n > 0) differ++;
}
console.log(JSON.stringify({pairs: names.length, differ, counts}));
