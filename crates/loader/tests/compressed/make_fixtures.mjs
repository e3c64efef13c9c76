// Makes the compressed glTF fixtures of crates/loader/tests/compressed_*.rs from the
// samples in ../shared/gltf-samples, with gltf-transform 4.5.1 (the reference
// writer), draco3dgltf 1.5.7, sharp (WebP) and ktx2-encoder 0.6.0 (Basis Universal).
//
//   npm install --prefix node-tools @gltf-transform/cli@4.5.1 @gltf-transform/core@4.5.1 \
//     @gltf-transform/extensions@4.5.1 @gltf-transform/functions@4.5.1 draco3dgltf@1.5.7 \
//     ktx2-encoder@0.6.0 sharp
//   NODE_TOOLS=node-tools node crates/loader/tests/compressed/make_fixtures.mjs
//
// The tests read only the committed outputs; npm is not needed to run them.
import { createRequire } from 'node:module';
import { pathToFileURL, fileURLToPath } from 'node:url';
import path from 'node:path';
import fs from 'node:fs';

const here = path.dirname(fileURLToPath(import.meta.url));
const repo = path.resolve(here, '../../../..');
const tools = path.resolve(process.env.NODE_TOOLS ?? path.join(repo, 'node-tools'));
const samples = path.resolve(repo, '../shared/gltf-samples/glTF-Sample-Models');
const require = createRequire(path.join(tools, 'package.json'));
// The ES module build of each package (ktx2-encoder imports the ES build of
// @gltf-transform/core: mixing in its CommonJS build would make two Document classes).
const load = async (name) => {
  const dir = path.join(tools, 'node_modules', name);
  const pkg = JSON.parse(fs.readFileSync(path.join(dir, 'package.json'), 'utf8'));
  const entry = pkg.module ?? pkg.exports?.['.']?.import?.default;
  return import(pathToFileURL(entry ? path.join(dir, entry) : require.resolve(name)).href);
};

const { NodeIO } = await load('@gltf-transform/core');
const { ALL_EXTENSIONS } = await load('@gltf-transform/extensions');
const { draco, textureCompress } = await load('@gltf-transform/functions');
const draco3d = (await load('draco3dgltf')).default;
const sharp = (await load('sharp')).default;
// ktx2-encoder's gltf-transform entry is an export subpath.
const ktx2Entry = path.join(tools, 'node_modules/ktx2-encoder/dist/gltf-transform/index.js');
const { ktx2 } = await import(pathToFileURL(ktx2Entry).href);

const io = new NodeIO().registerExtensions(ALL_EXTENSIONS).registerDependencies({
  'draco3d.decoder': await draco3d.createDecoderModule(),
  'draco3d.encoder': await draco3d.createEncoderModule(),
});

const out = (name) => path.join(here, name);
const sample = (rel) => path.join(samples, rel);

// --- Draco -------------------------------------------------------------------------
// Edgebreaker (the default), gltf-transform's default quantization (14/10/12 bits).
for (const [src, name, method] of [
  ['2CylinderEngine/glTF-Binary/2CylinderEngine.glb', 'engine_draco_edgebreaker.glb', 'edgebreaker'],
  ['BoxTextured/glTF-Binary/BoxTextured.glb', 'box_draco_sequential.glb', 'sequential'],
  // Morph targets: gltf-transform encodes sequentially, without deduplication, and the
  // targets stay plain accessors.
  ['AnimatedMorphCube/glTF/AnimatedMorphCube.gltf', 'morph_cube_draco.glb', 'edgebreaker'],
]) {
  const doc = await io.read(sample(src));
  await doc.transform(draco({ method }));
  await io.write(out(name), doc);
}
// A sparse POSITION stays outside the Draco data.
{
  const doc = await io.read(sample('SimpleSparseAccessor/glTF-Embedded/SimpleSparseAccessor.gltf'));
  for (const a of doc.getRoot().listAccessors()) if (a.getSparse()) a.setSparse(true);
  await doc.transform(draco({ method: 'edgebreaker' }));
  await io.write(out('sparse_draco.glb'), doc);
}

// --- Textures ----------------------------------------------------------------------
// A 60×44 RGBA image (not a power of two, not a multiple of 4) with an alpha ramp, as
// PNG: the original every compressed texture is compared with.
const W = 60, H = 44;
const raw = Buffer.alloc(W * H * 4);
for (let y = 0; y < H; y++) for (let x = 0; x < W; x++) {
  const i = 4 * (y * W + x);
  raw[i] = Math.round((x / (W - 1)) * 255);
  raw[i + 1] = Math.round((y / (H - 1)) * 255);
  raw[i + 2] = ((x >> 3) + (y >> 3)) % 2 ? 200 : 40;
  raw[i + 3] = Math.round(((x + y) / (W + H - 2)) * 255);
}
const png = await sharp(raw, { raw: { width: W, height: H, channels: 4 } }).png().toBuffer();
fs.writeFileSync(out('rgba.png'), png);

async function boxWith(transform, name) {
  const doc = await io.read(sample('BoxTextured/glTF-Binary/BoxTextured.glb'));
  for (const t of doc.getRoot().listTextures()) t.setImage(new Uint8Array(png)).setMimeType('image/png');
  await doc.transform(transform);
  await io.write(out(name), doc);
}
await boxWith(textureCompress({ encoder: sharp, targetFormat: 'webp', quality: 90 }), 'box_webp_lossy.glb');
await boxWith(textureCompress({ encoder: sharp, targetFormat: 'webp', lossless: true }), 'box_webp_lossless.glb');

const imageDecoder = async (buffer) => {
  const { data, info } = await sharp(buffer).ensureAlpha().raw().toBuffer({ resolveWithObject: true });
  return { data: new Uint8Array(data), width: info.width, height: info.height };
};
const basis = { generateMipmap: true, isPerceptual: true, isSetKTX2SRGBTransferFunc: true, imageDecoder };
await boxWith(ktx2({ ...basis, isUASTC: false, qualityLevel: 200 }), 'box_ktx2_etc1s.glb');
await boxWith(ktx2({ ...basis, isUASTC: true, needSupercompression: true }), 'box_ktx2_uastc.glb');

for (const f of fs.readdirSync(here).sort()) {
  if (!f.endsWith('.mjs') && !f.endsWith('.md')) console.log(f, fs.statSync(out(f)).size);
}

// --- What Draco's own decoder (draco3dgltf, through gltf-transform) reads ------------
// Per Draco fixture, by mesh and primitive: vertices, triangles, and the sum and box of
// the decoded POSITION values; tests/compressed_draco.rs compares its decode with these.
const reference = {};
for (const name of ['engine_draco_edgebreaker.glb', 'box_draco_sequential.glb', 'morph_cube_draco.glb', 'sparse_draco.glb']) {
  const doc = await io.read(out(name));
  reference[name] = doc.getRoot().listMeshes().map((m) => m.listPrimitives().map((p) => {
    const pos = p.getAttribute('POSITION');
    const sum = [0, 0, 0];
    const v = [0, 0, 0];
    for (let i = 0; i < pos.getCount(); i++) {
      pos.getElement(i, v);
      for (let k = 0; k < 3; k++) sum[k] += v[k];
    }
    return {
      vertices: pos.getCount(),
      triangles: p.getIndices().getCount() / 3,
      position_sum: sum,
      position_min: pos.getMin([]),
      position_max: pos.getMax([]),
    };
  }));
}
fs.writeFileSync(out('draco_reference.json'), JSON.stringify(reference, null, 1) + '\n');

// --- What libwebp (through sharp) decodes of the lossy WebP --------------------------
// The independent decode tests/compressed_textures.rs compares image-webp's with.
{
  const doc = await io.read(out('box_webp_lossy.glb'));
  const webp = doc.getRoot().listTextures()[0].getImage();
  const { data, info } = await sharp(webp).ensureAlpha().raw().toBuffer({ resolveWithObject: true });
  const decoded = await sharp(data, { raw: { width: info.width, height: info.height, channels: 4 } }).png().toBuffer();
  fs.writeFileSync(out('webp_lossy_by_libwebp.png'), decoded);
}
