// SPDX-License-Identifier: MIT
//
// Enough of PNG to compare two screenshots pixel by pixel: 8-bit RGB or RGBA, not interlaced,
// which is what chromium writes.
import { inflateSync } from 'node:zlib';

export function decodePng(buffer) {
  let off = 8; // the signature
  let width = 0, height = 0, channels = 0;
  const idat = [];
  while (off < buffer.length) {
    const length = buffer.readUInt32BE(off);
    const type = buffer.toString('latin1', off + 4, off + 8);
    const data = buffer.subarray(off + 8, off + 8 + length);
    if (type === 'IHDR') {
      width = data.readUInt32BE(0);
      height = data.readUInt32BE(4);
      const [depth, colour, , , interlace] = data.subarray(8, 13);
      channels = { 2: 3, 6: 4 }[colour];
      if (depth !== 8 || !channels || interlace !== 0)
        throw new Error(`png: only 8-bit RGB(A) without interlace (depth ${depth}, colour ${colour})`);
    } else if (type === 'IDAT') {
      idat.push(data);
    }
    off += 12 + length;
  }
  const raw = inflateSync(Buffer.concat(idat));
  const stride = width * channels;
  const pixels = Buffer.alloc(stride * height);
  for (let y = 0; y < height; y++) {
    const filter = raw[y * (stride + 1)];
    const line = raw.subarray(y * (stride + 1) + 1, (y + 1) * (stride + 1));
    for (let x = 0; x < stride; x++) {
      const a = x >= channels ? pixels[y * stride + x - channels] : 0;
      const b = y > 0 ? pixels[(y - 1) * stride + x] : 0;
      const c = x >= channels && y > 0 ? pixels[(y - 1) * stride + x - channels] : 0;
      const p = a + b - c, pa = Math.abs(p - a), pb = Math.abs(p - b), pc = Math.abs(p - c);
      const predictor = [0, a, b, (a + b) >> 1, pa <= pb && pa <= pc ? a : pb <= pc ? b : c][filter];
      pixels[y * stride + x] = (line[x] + predictor) & 0xff;
    }
  }
  return { width, height, channels, pixels };
}

// The fraction of pixels whose colour differs by more than `threshold` in any channel.
export function pixelDifference(pngA, pngB, threshold = 16) {
  const a = decodePng(pngA), b = decodePng(pngB);
  if (a.width !== b.width || a.height !== b.height) return 1;
  let differ = 0;
  for (let i = 0; i < a.width * a.height; i++)
    for (let k = 0; k < 3; k++)
      if (Math.abs(a.pixels[i * a.channels + k] - b.pixels[i * b.channels + k]) > threshold) {
        differ++;
        break;
      }
  return differ / (a.width * a.height);
}
