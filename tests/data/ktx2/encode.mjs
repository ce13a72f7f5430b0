// node encode.mjs IN.png OUT.ktx2 etc1s|uastc: a KTX2 file of IN (sRGB, mipmapped) encoded by
// Basis Universal's WebAssembly encoder from the ktx2-encoder package (installed beside this
// script by make.sh).
import { readFile, writeFile } from "node:fs/promises";
import BASIS from "./node_modules/ktx2-encoder/dist/basis/basis_encoder.js";

const [, , input, output, mode] = process.argv;
const PNG_SOURCE = 1;
const basis = await BASIS();
basis.initializeBasis();
const encoder = new basis.BasisEncoder();
encoder.setCreateKTX2File(true);
encoder.setUASTC(mode === "uastc");
encoder.setKTX2SRGBTransferFunc(true);
encoder.setPerceptual(true);
encoder.setMipGen(true);
if (mode === "uastc") encoder.setKTX2UASTCSupercompression(true);
else encoder.setQualityLevel(128);
encoder.setDebug(false);
encoder.setSliceSourceImage(0, new Uint8Array(await readFile(input)), 0, 0, PNG_SOURCE);
const out = new Uint8Array(16 << 20);
const size = encoder.encode(out);
if (size === 0) throw new Error(`${input}: the encoder failed`);
await writeFile(output, out.subarray(0, size));
console.log(`${output}: ${size} bytes`);
