// The anchor of `cargo bench -p armature-loader --bench draco`: Draco's own decoder
// (draco3dgltf 1.5.7, Google's C++ compiled to WebAssembly, under node) decoding every
// Draco buffer view of tests/compressed/engine_draco_edgebreaker.glb, the same bytes the
// Rust bench decodes. Prints the median of ROUNDS rounds (each decodes every view), for
// the decode alone and with the attributes and indices copied out as three.js and
// gltf-transform do.
//
//   NODE_TOOLS=node-tools node crates/loader/benches/draco_anchor.mjs [ROUNDS]
import path from 'node:path';
import fs from 'node:fs';
import { fileURLToPath, pathToFileURL } from 'node:url';

const here = path.dirname(fileURLToPath(import.meta.url));
const repo = path.resolve(here, '../../..');
const tools = path.resolve(process.env.NODE_TOOLS ?? path.join(repo, 'node-tools'));
const draco3d = (await import(pathToFileURL(path.join(tools, 'node_modules/draco3dgltf/draco3dgltf.js')).href)).default;
const m = await draco3d.createDecoderModule();
const glb = fs.readFileSync(path.join(repo, 'crates/loader/tests/compressed/engine_draco_edgebreaker.glb'));
const jsonLen = glb.readUInt32LE(12);
const json = JSON.parse(glb.subarray(20, 20 + jsonLen).toString());
const at = 20 + jsonLen;
const bin = glb.subarray(at + 8, at + 8 + glb.readUInt32LE(at));
const views = [];
for (const mesh of json.meshes) for (const p of mesh.primitives) {
  const e = p.extensions?.KHR_draco_mesh_compression;
  if (!e) continue;
  const v = json.bufferViews[e.bufferView];
  views.push({ bytes: new Int8Array(bin.buffer, bin.byteOffset + (v.byteOffset ?? 0), v.byteLength), attributes: e.attributes });
}
const decoder = new m.Decoder();
function round(extract) {
  let n = 0;
  for (const v of views) {
    const mesh = new m.Mesh();
    const status = decoder.DecodeArrayToMesh(v.bytes, v.bytes.length, mesh);
    if (!status.ok()) throw new Error(status.error_msg());
    n += mesh.num_points() + mesh.num_faces();
    if (extract) {
      const faces = mesh.num_faces() * 3;
      const ptr = m._malloc(faces * 4);
      decoder.GetTrianglesUInt32Array(mesh, faces * 4, ptr);
      n += new Uint32Array(m.HEAPU32.buffer, ptr, faces).slice()[0] ?? 0;
      m._free(ptr);
      for (const id of Object.values(v.attributes)) {
        const att = decoder.GetAttributeByUniqueId(mesh, id);
        const count = mesh.num_points() * att.num_components();
        const bytes = count * 4;
        const p = m._malloc(bytes);
        decoder.GetAttributeDataArrayForAllPoints(mesh, att, m.DT_FLOAT32, bytes, p);
        n += new Float32Array(m.HEAPF32.buffer, p, count).slice().length;
        m._free(p);
      }
    }
    m.destroy(mesh);
  }
  return n;
}
const rounds = Number(process.argv[2] ?? 200);
for (const extract of [false, true]) {
  for (let i = 0; i < 20; i++) round(extract); // warm-up (JIT, WebAssembly tiers)
  const times = [];
  for (let i = 0; i < rounds; i++) {
    const t = process.hrtime.bigint();
    round(extract);
    times.push(Number(process.hrtime.bigint() - t) / 1e6);
  }
  times.sort((a, b) => a - b);
  const q = (p) => times[Math.round((times.length - 1) * p)];
  console.log(`draco3dgltf ${extract ? 'decode + copy out' : 'decode'}: median ${q(0.5).toFixed(3)} ms [${q(0.25).toFixed(3)}, ${q(0.75).toFixed(3)}] over ${rounds} rounds of ${views.length} views`);
}
