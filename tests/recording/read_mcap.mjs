// @mcap/core's streaming reader over a whole file, for scripts/bench_recording.sh: reads every
// message in file order (CRCs checked, chunks decompressed) and prints what it read and how
// long it took.
//
//   node read_mcap.mjs FILE
import { createRequire } from "node:module";
import fs from "node:fs";

const require = createRequire(new URL("./node/package.json", import.meta.url));
const mcap = require("@mcap/core");
const zstd = require("@foxglove/wasm-zstd");
const lz4 = require("@foxglove/wasm-lz4");
await zstd.isLoaded;
await lz4.isLoaded;

const file = process.argv[2];
const start = process.hrtime.bigint();
const reader = new mcap.McapStreamReader({
  decompressHandlers: {
    zstd: (b, size) => zstd.decompress(b, Number(size)),
    lz4: (b, size) => lz4(b, Number(size)),
  },
});
const fd = fs.openSync(file, "r");
const piece = Buffer.allocUnsafe(8 << 20);
let messages = 0, payload = 0, size = 0;
for (let n; (n = fs.readSync(fd, piece, 0, piece.length, null)) > 0; ) {
  reader.append(piece.subarray(0, n));
  size += n;
  for (let r; (r = reader.nextRecord()); ) {
    if (r.type === "Message") {
      messages++;
      payload += r.data.byteLength;
    }
  }
}
const seconds = Number(process.hrtime.bigint() - start) / 1e9;
if (!reader.done()) throw new Error("the reader did not reach the footer");
console.log(JSON.stringify({ reader: "@mcap/core", messages, payload_bytes: payload, seconds,
  file_mb_per_s: size / 1e6 / seconds }));
