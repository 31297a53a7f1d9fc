// Reads a KTX2 cube map written by sphmap with ktx-parse (an independent KTX 2.0 reader, pinned in
// package.json), checks its header, level index, Data Format Descriptor and key/value data, and
// writes every texel with the direction the Vulkan / OpenGL cube-map rule gives it, for test_chain
// to compare with sphmap's own cube. Run by test_chain from the build tree (tests/CMakeLists.txt
// installs ktx-parse there):
//   node check_ktx2.mjs FILE.ktx2 TEXELS.f32 > summary.json
// TEXELS.f32: float32 records (dx, dy, dz, r, g, b, a), levels 0.., faces +X −X +Y −Y +Z −Z, rows
// top to bottom, texels left to right. Any problem: a message on stderr and exit status 1.
import { readFileSync, writeFileSync } from 'node:fs';
import { read } from 'ktx-parse';

const [file, texelsOut] = process.argv.slice(2);
if (!file || !texelsOut) {
  console.error('usage: node check_ktx2.mjs FILE.ktx2 TEXELS.f32');
  process.exit(2);
}
const problems = [];
const expect = (ok, what) => { if (!ok) problems.push(what); };

const bytes = new Uint8Array(readFileSync(file));
const ktx = read(bytes);

// Header.
const formats = { 97: { name: 'VK_FORMAT_R16G16B16A16_SFLOAT', typeSize: 2 }, 109: { name: 'VK_FORMAT_R32G32B32A32_SFLOAT', typeSize: 4 } };
const format = formats[ktx.vkFormat];
expect(format !== undefined, `vkFormat ${ktx.vkFormat} is neither RGBA16F (97) nor RGBA32F (109)`);
const typeSize = format ? format.typeSize : 4;
const texelBytes = 4 * typeSize;
expect(ktx.typeSize === typeSize, `typeSize ${ktx.typeSize}, expected ${typeSize}`);
expect(ktx.pixelWidth > 0 && ktx.pixelHeight === ktx.pixelWidth, `a cube's faces are square: ${ktx.pixelWidth}×${ktx.pixelHeight}`);
expect(ktx.pixelDepth === 0, `pixelDepth ${ktx.pixelDepth}, expected 0`);
expect(ktx.layerCount === 0, `layerCount ${ktx.layerCount}, expected 0 (not an array)`);
expect(ktx.faceCount === 6, `faceCount ${ktx.faceCount}, expected 6`);
expect(ktx.supercompressionScheme === 0, `supercompressionScheme ${ktx.supercompressionScheme}, expected 0 (none)`);
expect(ktx.levelCount >= 1 && ktx.levels.length === ktx.levelCount, `levelCount ${ktx.levelCount}, ${ktx.levels.length} levels read`);
expect(ktx.levelCount <= Math.floor(Math.log2(ktx.pixelWidth)) + 1, `levelCount ${ktx.levelCount} exceeds the mip chain of ${ktx.pixelWidth}`);

// Level index: sizes, alignment to lcm(texel size, 4), the smallest level first in the file.
const levels = [];
for (let l = 0; l < ktx.levels.length; l++) {
  const n = Math.max(1, ktx.pixelWidth >> l);
  const level = ktx.levels[l];
  const offset = level.levelData.byteOffset - bytes.byteOffset;
  expect(level.levelData.byteLength === 6 * n * n * texelBytes, `level ${l}: ${level.levelData.byteLength} bytes, expected 6 faces of ${n}×${n}`);
  expect(level.uncompressedByteLength === level.levelData.byteLength, `level ${l}: uncompressedByteLength differs without supercompression`);
  expect(offset % texelBytes === 0, `level ${l}: offset ${offset} not aligned to ${texelBytes}`);
  expect(offset + level.levelData.byteLength <= bytes.byteLength, `level ${l}: past the end of the file`);
  if (l > 0) expect(offset + level.levelData.byteLength <= levels[l - 1].offset, `level ${l} is not stored before level ${l - 1}`);
  levels.push({ level: l, size: n, offset, byteLength: level.levelData.byteLength });
}

// Data Format Descriptor: one basic block, RGBSDA, BT.709, linear, four signed float samples.
const dfd = ktx.dataFormatDescriptor[0];
expect(ktx.dataFormatDescriptor.length === 1, `${ktx.dataFormatDescriptor.length} descriptor blocks, expected 1`);
expect(dfd.vendorId === 0 && dfd.descriptorType === 0, `descriptor vendor ${dfd.vendorId} type ${dfd.descriptorType}, expected the Khronos basic block`);
expect(dfd.versionNumber === 2, `descriptor version ${dfd.versionNumber}, expected 2`);
expect(dfd.colorModel === 1, `colorModel ${dfd.colorModel}, expected 1 (RGBSDA)`);
expect(dfd.colorPrimaries === 1, `colorPrimaries ${dfd.colorPrimaries}, expected 1 (BT.709)`);
expect(dfd.transferFunction === 1, `transferFunction ${dfd.transferFunction}, expected 1 (linear)`);
expect(dfd.texelBlockDimension.every((d) => d === 0), `texelBlockDimension ${dfd.texelBlockDimension}, expected 1×1×1×1`);
expect(dfd.bytesPlane[0] === texelBytes && dfd.bytesPlane.slice(1).every((b) => b === 0), `bytesPlane ${dfd.bytesPlane}`);
expect(dfd.samples.length === 4, `${dfd.samples.length} samples, expected 4`);
const channelIds = [0, 1, 2, 15];
const f32bits = (x) => { const b = new DataView(new ArrayBuffer(4)); b.setFloat32(0, x, true); return b.getInt32(0, true); };
dfd.samples.forEach((s, c) => {
  expect((s.channelType & 0x0f) === channelIds[c], `sample ${c}: channel ${s.channelType & 0x0f}, expected ${channelIds[c]}`);
  expect((s.channelType & 0xf0) === 0xc0, `sample ${c}: qualifiers 0x${(s.channelType & 0xf0).toString(16)}, expected float | signed`);
  expect(s.bitOffset === c * 8 * typeSize && s.bitLength === 8 * typeSize - 1, `sample ${c}: bits ${s.bitOffset}+${s.bitLength + 1}`);
  expect(s.samplePosition.every((p) => p === 0), `sample ${c}: position ${s.samplePosition}`);
  expect(s.sampleLower === f32bits(-1) && s.sampleUpper === f32bits(1), `sample ${c}: lower/upper ${s.sampleLower}/${s.sampleUpper}, expected -1.0/1.0`);
});

// Key/value data: sorted by key; values as text (sphmap writes NUL-terminated strings).
const keys = Object.keys(ktx.keyValue);
expect(keys.every((k, i) => i === 0 || Buffer.compare(Buffer.from(keys[i - 1]), Buffer.from(k)) < 0), `keys not sorted: ${keys}`);
const keyValue = {};
for (const k of keys) {
  const v = ktx.keyValue[k];
  keyValue[k] = typeof v === 'string' ? v : Buffer.from(v).toString('utf8').replace(/\0$/, '');
}
expect(typeof keyValue.KTXwriter === 'string' && keyValue.KTXwriter.length > 0, 'no KTXwriter');

// Texels, with the direction of each texel centre by the cube-map rule (Vulkan 16.5.4, OpenGL
// 8.13): face +X: (1, −tc, −sc), −X: (−1, −tc, sc), +Y: (sc, 1, tc), −Y: (sc, −1, −tc),
// +Z: (sc, −tc, 1), −Z: (−sc, −tc, −1), with sc = 2s − 1, tc = 2t − 1, t = 0 the first row.
function halfToFloat(h) {
  const s = h & 0x8000 ? -1 : 1, e = (h >> 10) & 0x1f, m = h & 0x3ff;
  if (e === 0) return s * m * 2 ** -24;
  if (e === 31) return m ? NaN : s * Infinity;
  return s * (1 + m / 1024) * 2 ** (e - 15);
}
const faceDir = [
  (sc, tc) => [1, -tc, -sc], (sc, tc) => [-1, -tc, sc], (sc, tc) => [sc, 1, tc],
  (sc, tc) => [sc, -1, -tc], (sc, tc) => [sc, -tc, 1], (sc, tc) => [-sc, -tc, -1],
];
let records = 0;
for (const l of levels) records += 6 * l.size * l.size;
const out = new Float32Array(records * 7);
let k = 0, nonFinite = 0;
for (const l of levels) {
  const data = ktx.levels[l.level].levelData;
  const view = new DataView(data.buffer, data.byteOffset, data.byteLength);
  const n = l.size;
  for (let f = 0; f < 6; f++)
    for (let j = 0; j < n; j++)
      for (let i = 0; i < n; i++) {
        const sc = (2 * (i + 0.5)) / n - 1, tc = (2 * (j + 0.5)) / n - 1;
        out.set(faceDir[f](sc, tc), k);
        const at = ((f * n + j) * n + i) * texelBytes;
        for (let c = 0; c < 4; c++) {
          const v = typeSize === 2 ? halfToFloat(view.getUint16(at + 2 * c, true)) : view.getFloat32(at + 4 * c, true);
          if (!Number.isFinite(v)) nonFinite++;
          out[k + 3 + c] = v;
        }
        k += 7;
      }
}
expect(nonFinite === 0, `${nonFinite} texel values are NaN or Inf`);
writeFileSync(texelsOut, Buffer.from(out.buffer));

console.log(JSON.stringify({
  reader: 'ktx-parse',
  vkFormat: ktx.vkFormat, format: format ? format.name : null, typeSize: ktx.typeSize,
  pixelWidth: ktx.pixelWidth, pixelHeight: ktx.pixelHeight, pixelDepth: ktx.pixelDepth,
  layerCount: ktx.layerCount, faceCount: ktx.faceCount, levelCount: ktx.levelCount,
  supercompressionScheme: ktx.supercompressionScheme,
  dfd: { colorModel: dfd.colorModel, colorPrimaries: dfd.colorPrimaries, transferFunction: dfd.transferFunction, samples: dfd.samples.length },
  keyValue, levels, records, problems,
}, null, 1));
if (problems.length) {
  for (const p of problems) console.error(`${file}: ${p}`);
  process.exit(1);
}
