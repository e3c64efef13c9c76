// Makes the Draco fixtures of the primitive modes other than indexed TRIANGLES
// (crates/loader/tests/compressed_draco_modes.rs), each beside its uncompressed original,
// with Google's own encoder (draco3dgltf 1.5.7, the build gltf-transform uses). No glTF
// writer compresses these modes (gltf-transform skips non-TRIANGLES and non-indexed
// primitives), so the files are written here by hand:
//
// - `points.glb`, a POINTS point cloud (POSITION, NORMAL, COLOR_0 as normalised u8), and
//   `points_draco_sequential.glb` / `points_draco_kdtree.glb`: the same as a Draco point
//   cloud (geometry type 0), encoded sequentially (speed 10, point order kept) and with
//   the k-d tree (speed 5, point order changed);
// - `strip.glb`, an indexed TRIANGLE_STRIP, and `strip_draco.glb`: its indices grouped
//   in threes as the faces of a sequentially encoded Draco mesh, which decodes them back
//   in order (the extension's "decoded accordingly": three.js, Babylon.js and CesiumJS
//   draw the decoded indices in the primitive's mode);
// - `unindexed.glb`, a non-indexed TRIANGLES grid whose triangles share corners, and
//   `unindexed_draco_sequential.glb` / `unindexed_draco_edgebreaker.glb`: faces
//   (3i, 3i+1, 3i+2), which the encoder welds into shared points; a reader un-indexes the
//   decoded faces again (one vertex a corner, in face order).
//
//   npm install --prefix node-tools draco3dgltf@1.5.7 draco3d@1.5.7
//   NODE_TOOLS=node-tools node crates/loader/tests/compressed/make_draco_modes.mjs
//
// `draco_modes_reference.json` holds what Google's decoder (draco3d 1.5.7) reads of each
// Draco file: every attribute's values point by point and the faces, the independent
// second path the tests compare draco-core's decoding with.
//
// The tests read only the committed outputs; npm is not needed to run them.
import { createRequire } from 'node:module';
import { fileURLToPath } from 'node:url';
import path from 'node:path';
import fs from 'node:fs';

const here = path.dirname(fileURLToPath(import.meta.url));
const repo = path.resolve(here, '../../../..');
const tools = path.resolve(process.env.NODE_TOOLS ?? path.join(repo, 'node-tools'));
const require = createRequire(path.join(tools, 'package.json'));
const draco3d = require('draco3dgltf');
const m = await draco3d.createEncoderModule();

const FLOAT = 5126, UBYTE = 5121, USHORT = 5123;
const sizes = { [FLOAT]: 4, [UBYTE]: 1, [USHORT]: 2 };
const comps = { SCALAR: 1, VEC3: 3, VEC4: 4 };

// One glTF with one mesh of one primitive. `attributes`: name → { type, componentType,
// normalized, data (typed array) }. `draco`: { bytes, ids } or undefined.
function glb(mode, attributes, indices, draco) {
  const chunks = [];
  let length = 0;
  const view = (bytes) => {
    const pad = (4 - (length % 4)) % 4;
    if (pad) { chunks.push(Buffer.alloc(pad)); length += pad; }
    chunks.push(Buffer.from(bytes.buffer, bytes.byteOffset, bytes.byteLength));
    json.bufferViews.push({ buffer: 0, byteOffset: length, byteLength: bytes.byteLength });
    length += bytes.byteLength;
    return json.bufferViews.length - 1;
  };
  const json = {
    asset: { version: '2.0', generator: 'armature make_draco_modes.mjs (draco3dgltf 1.5.7)' },
    scene: 0,
    scenes: [{ nodes: [0] }],
    nodes: [{ mesh: 0, name: 'shape' }],
    meshes: [{ primitives: [{ attributes: {}, mode }] }],
    accessors: [],
    bufferViews: [],
    buffers: [],
  };
  const prim = json.meshes[0].primitives[0];
  const accessor = (a, count) => {
    const def = { componentType: a.componentType, count, type: a.type };
    if (a.normalized) def.normalized = true;
    if (!draco) def.bufferView = view(a.data);
    json.accessors.push(def);
    return def;
  };
  for (const [name, a] of Object.entries(attributes)) {
    const def = accessor(a, a.data.length / comps[a.type]);
    if (name === 'POSITION') {
      def.min = [0, 1, 2].map((c) => Math.min(...a.data.filter((_, i) => i % 3 === c)));
      def.max = [0, 1, 2].map((c) => Math.max(...a.data.filter((_, i) => i % 3 === c)));
    }
    prim.attributes[name] = json.accessors.length - 1;
  }
  if (indices) {
    accessor({ componentType: USHORT, type: 'SCALAR', data: indices }, indices.length);
    prim.indices = json.accessors.length - 1;
  }
  if (draco) {
    prim.extensions = {
      KHR_draco_mesh_compression: { bufferView: view(draco.bytes), attributes: draco.ids },
    };
    json.extensionsUsed = ['KHR_draco_mesh_compression'];
    json.extensionsRequired = ['KHR_draco_mesh_compression'];
  }
  const pad = (4 - (length % 4)) % 4;
  if (pad) { chunks.push(Buffer.alloc(pad)); length += pad; }
  json.buffers.push({ byteLength: length });
  const bin = Buffer.concat(chunks);
  let text = Buffer.from(JSON.stringify(json));
  text = Buffer.concat([text, Buffer.alloc((4 - (text.length % 4)) % 4, 0x20)]);
  const header = Buffer.alloc(12);
  header.writeUInt32LE(0x46546c67, 0);
  header.writeUInt32LE(2, 4);
  header.writeUInt32LE(12 + 8 + text.length + 8 + bin.length, 8);
  const chunk = (type, data) => {
    const h = Buffer.alloc(8);
    h.writeUInt32LE(data.length, 0);
    h.writeUInt32LE(type, 4);
    return Buffer.concat([h, data]);
  };
  return Buffer.concat([header, chunk(0x4e4f534a, text), chunk(0x004e4942, bin)]);
}

const DRACO_TYPE = { POSITION: m.POSITION, NORMAL: m.NORMAL, COLOR_0: m.COLOR };

// Adds the attributes to a Draco mesh or point cloud; their glTF name → Draco unique id.
function addAttributes(builder, geometry, attributes, points) {
  const ids = {};
  for (const [name, a] of Object.entries(attributes)) {
    const n = comps[a.type];
    ids[name] = a.componentType === FLOAT
      ? builder.AddFloatAttribute(geometry, DRACO_TYPE[name], points, n, a.data)
      : builder.AddUInt8Attribute(geometry, DRACO_TYPE[name], points, n, a.data);
    if (a.normalized) builder.SetNormalizedFlagForAttribute(geometry, ids[name], true);
  }
  return ids;
}

function encode(geometry, isMesh, { speed, method }) {
  const encoder = new m.Encoder();
  encoder.SetAttributeQuantization(m.POSITION, 14);
  encoder.SetAttributeQuantization(m.NORMAL, 10);
  encoder.SetSpeedOptions(speed, speed);
  if (method !== undefined) encoder.SetEncodingMethod(method);
  const out = new m.DracoInt8Array();
  const len = isMesh
    ? encoder.EncodeMeshToDracoBuffer(geometry, out)
    : encoder.EncodePointCloudToDracoBuffer(geometry, false, out);
  if (!len) throw new Error('Draco encoding failed');
  const bytes = new Uint8Array(len);
  for (let i = 0; i < len; i++) bytes[i] = out.GetValue(i) & 0xff;
  m.destroy(out);
  m.destroy(encoder);
  return bytes;
}

const write = (name, bytes) => fs.writeFileSync(path.join(here, name), bytes);

// What Google's decoder reads of a Draco stream: geometry type, each glTF attribute's
// values point by point (floats, or the stored integers), the faces as a flat list.
// (draco3d, the full build: draco3dgltf's decoder has no point clouds, "Unsupported
// geometry type", so gltf-transform reads no Draco point cloud.)
const decoderModule = await require('draco3d').createDecoderModule();
const reference = {};
function decodeReference(name, bytes, attributes, ids) {
  const d = decoderModule;
  const decoder = new d.Decoder();
  const buffer = new d.DecoderBuffer();
  buffer.Init(new Int8Array(bytes.buffer, bytes.byteOffset, bytes.byteLength), bytes.byteLength);
  const type = decoder.GetEncodedGeometryType(buffer);
  const geometry = type === d.TRIANGULAR_MESH ? new d.Mesh() : new d.PointCloud();
  const status = type === d.TRIANGULAR_MESH
    ? decoder.DecodeBufferToMesh(buffer, geometry)
    : decoder.DecodeBufferToPointCloud(buffer, geometry);
  if (!status.ok()) throw new Error(`${name}: ${status.error_msg()}`);
  const points = geometry.num_points();
  const out = { geometry: type === d.TRIANGULAR_MESH ? 'mesh' : 'point_cloud', points, attributes: {} };
  for (const [semantic, a] of Object.entries(attributes)) {
    const attribute = decoder.GetAttributeByUniqueId(geometry, ids[semantic]);
    const n = points * comps[a.type];
    const float = a.componentType === FLOAT;
    const ptr = d._malloc(n * (float ? 4 : 1));
    decoder.GetAttributeDataArrayForAllPoints(
      geometry, attribute, float ? d.DT_FLOAT32 : d.DT_UINT8, n * (float ? 4 : 1), ptr);
    const values = float
      ? new Float32Array(d.HEAPF32.buffer, ptr, n).slice()
      : new Uint8Array(d.HEAPU8.buffer, ptr, n).slice();
    d._free(ptr);
    out.attributes[semantic] = Array.from(values);
  }
  if (type === d.TRIANGULAR_MESH) {
    const n = geometry.num_faces() * 3;
    const ptr = d._malloc(n * 4);
    decoder.GetTrianglesUInt32Array(geometry, n * 4, ptr);
    out.faces = Array.from(new Uint32Array(d.HEAPU32.buffer, ptr, n).slice());
    d._free(ptr);
  }
  reference[name] = out;
  d.destroy(geometry);
  d.destroy(buffer);
  d.destroy(decoder);
}
const header = (bytes) => `geometry ${bytes[7]}, method ${bytes[8]}`;

// --- POINTS: a point cloud on a spiral ------------------------------------------------
{
  const n = 240;
  const pos = new Float32Array(3 * n), nor = new Float32Array(3 * n), col = new Uint8Array(4 * n);
  for (let i = 0; i < n; i++) {
    const t = i / n, a = 12.0 * Math.PI * t, r = 0.2 + 0.8 * t;
    pos.set([r * Math.cos(a), 2.0 * t - 1.0, r * Math.sin(a)], 3 * i);
    const l = Math.hypot(Math.cos(a), 0.5, Math.sin(a));
    nor.set([Math.cos(a) / l, 0.5 / l, Math.sin(a) / l], 3 * i);
    col.set([i % 256, (7 * i) % 256, 255 - (i % 256), 128 + (i % 128)], 4 * i);
  }
  const attributes = {
    POSITION: { type: 'VEC3', componentType: FLOAT, data: pos },
    NORMAL: { type: 'VEC3', componentType: FLOAT, data: nor },
    COLOR_0: { type: 'VEC4', componentType: UBYTE, normalized: true, data: col },
  };
  write('points.glb', glb(0, attributes));
  for (const [name, speed] of [['points_draco_sequential.glb', 10], ['points_draco_kdtree.glb', 5]]) {
    const builder = new m.PointCloudBuilder();
    const cloud = new m.PointCloud();
    const ids = addAttributes(builder, cloud, attributes, n);
    const bytes = encode(cloud, false, { speed });
    console.log(name, header(bytes));
    decodeReference(name, bytes, attributes, ids);
    write(name, glb(0, attributes, undefined, { bytes, ids }));
    m.destroy(cloud);
    m.destroy(builder);
  }
}

// Encodes `faces` (a flat index list) over the attributes as a Draco mesh.
function encodeMesh(attributes, points, faces, options) {
  const builder = new m.MeshBuilder();
  const mesh = new m.Mesh();
  builder.AddFacesToMesh(mesh, faces.length / 3, faces);
  const ids = addAttributes(builder, mesh, attributes, points);
  const bytes = encode(mesh, true, options);
  m.destroy(mesh);
  m.destroy(builder);
  return { bytes, ids };
}

// --- TRIANGLE_STRIP: a zigzag of 9 vertices, 7 triangles -------------------------------
{
  const n = 9;
  const pos = new Float32Array(3 * n), nor = new Float32Array(3 * n);
  for (let i = 0; i < n; i++) {
    pos.set([0.5 * Math.floor(i / 2) + 0.01 * i, i % 2, 0.05 * i * i], 3 * i);
    nor.set([0, 0, 1], 3 * i);
  }
  const attributes = {
    POSITION: { type: 'VEC3', componentType: FLOAT, data: pos },
    NORMAL: { type: 'VEC3', componentType: FLOAT, data: nor },
  };
  const indices = new Uint16Array([0, 1, 2, 3, 4, 5, 6, 7, 8]);
  write('strip.glb', glb(5, attributes, indices));
  const draco = encodeMesh(attributes, n, new Uint32Array(indices), {
    speed: 10,
    method: m.MESH_SEQUENTIAL_ENCODING,
  });
  console.log('strip_draco.glb', header(draco.bytes));
  decodeReference('strip_draco.glb', draco.bytes, attributes, draco.ids);
  write('strip_draco.glb', glb(5, attributes, indices, draco));
}

// --- TRIANGLES without indices: a 4 × 3 grid of quads, 24 triangles, 72 corners --------
{
  const W = 4, H = 3;
  const corners = [];
  const at = (x, y) => [x * 0.5, y * 0.5, 0.1 * x * y];
  for (let y = 0; y < H; y++) for (let x = 0; x < W; x++) {
    corners.push(at(x, y), at(x + 1, y), at(x + 1, y + 1));
    corners.push(at(x, y), at(x + 1, y + 1), at(x, y + 1));
  }
  const n = corners.length;
  const pos = new Float32Array(corners.flat());
  const nor = new Float32Array(3 * n);
  for (let i = 0; i < n; i++) nor.set([0, 0, 1], 3 * i);
  const attributes = {
    POSITION: { type: 'VEC3', componentType: FLOAT, data: pos },
    NORMAL: { type: 'VEC3', componentType: FLOAT, data: nor },
  };
  write('unindexed.glb', glb(4, attributes));
  const faces = new Uint32Array(n).map((_, i) => i);
  for (const [name, method] of [
    ['unindexed_draco_sequential.glb', m.MESH_SEQUENTIAL_ENCODING],
    ['unindexed_draco_edgebreaker.glb', m.MESH_EDGEBREAKER_ENCODING],
  ]) {
    const draco = encodeMesh(attributes, n, faces, { speed: 5, method });
    console.log(name, header(draco.bytes));
    decodeReference(name, draco.bytes, attributes, draco.ids);
    write(name, glb(4, attributes, undefined, draco));
  }
}

fs.writeFileSync(path.join(here, 'draco_modes_reference.json'), JSON.stringify(reference) + '\n');
