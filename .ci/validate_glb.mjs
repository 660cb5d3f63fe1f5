// Independent checks of a fusemap .glb: the Khronos glTF validator must report zero errors,
// and three.js's GLTFLoader must turn the `points` mesh into THREE.Points with the expected
// number of vertices and fusemap's attributes.
// Usage: node validate_glb.mjs FILE.glb [EXPECTED_POINT_COUNT]
import fs from 'node:fs';
import validator from 'gltf-validator';
import { GLTFLoader } from 'three/examples/jsm/loaders/GLTFLoader.js';

const [file, expected] = process.argv.slice(2);
const bytes = new Uint8Array(fs.readFileSync(file));
const report = await validator.validateBytes(bytes, { maxIssues: 50 });
const { numErrors, numWarnings } = report.issues;
console.log(`gltf-validator ${report.validatorVersion}: ${file}: ${numErrors} errors, ${numWarnings} warnings`);
for (const m of report.issues.messages) {
  console.log(`  [${m.severity === 0 ? 'error' : 'note'}] ${m.code} ${m.pointer ?? ''}: ${m.message}`);
}
if (numErrors !== 0) process.exit(1);

const gltf = await new Promise((resolve, reject) =>
  new GLTFLoader().parse(bytes.buffer.slice(bytes.byteOffset, bytes.byteOffset + bytes.byteLength), '', resolve, reject));
let points = 0;
const attributes = new Set();
gltf.scene.traverse((o) => {
  if (o.isPoints) {
    points += o.geometry.attributes.position.count;
    Object.keys(o.geometry.attributes).forEach((a) => attributes.add(a));
  }
});
console.log(`three.js GLTFLoader: ${points} points, attributes ${[...attributes].sort().join(' ')}`);
for (const a of ['position', 'color', '_material', '_confidence', '_intensity', '_incidence', '_sensor']) {
  if (!attributes.has(a)) { console.log(`missing attribute ${a}`); process.exit(1); }
}
if (expected !== undefined && points !== Number(expected)) {
  console.log(`expected ${expected} points`);
  process.exit(1);
}
