// Writes the seed corpus of the mcap_reader fuzz target (tests/fuzz/corpus/mcap_reader/) with
// @mcap/core: tiny files of three messages, chunked (none, zstd, lz4 through the lz4
// command), unchunked, without summary, and one cut off inside its chunk.
//
//   node tests/recording/make_fuzz_seeds.mjs tests/fuzz/corpus/mcap_reader
import { execFileSync } from "node:child_process";
import { createRequire } from "node:module";
import fs from "node:fs";
import path from "node:path";

const require = createRequire(new URL("./node/package.json", import.meta.url));
const mcap = require("@mcap/core");
const zstd = require("@foxglove/wasm-zstd");
await zstd.isLoaded;
const out = process.argv[2];
fs.mkdirSync(out, { recursive: true });

async function write(options) {
  const parts = [];
  let size = 0n;
  const writable = {
    position: () => size,
    write: async (b) => {
      parts.push(Buffer.from(b));
      size += BigInt(b.byteLength);
    },
  };
  const w = new mcap.McapWriter({ writable, ...options });
  await w.start({ profile: "ros2", library: "seed" });
  const schemaId = await w.registerSchema({
    name: "std_msgs/msg/String", encoding: "ros2msg", data: new TextEncoder().encode("string data\n"),
  });
  const channelId = await w.registerChannel({
    topic: "/chatter", schemaId, messageEncoding: "cdr", metadata: new Map(),
  });
  for (let i = 0; i < 3; i++) {
    // CDR little-endian encapsulation, then a string of 3 characters and its NUL.
    const data = new Uint8Array([0, 1, 0, 0, 4, 0, 0, 0, 0x61 + i, 0x62, 0x63, 0]);
    await w.addMessage({ channelId, sequence: i, logTime: BigInt(1000 + i), publishTime: 0n, data });
  }
  await w.end();
  return Buffer.concat(parts);
}

const seeds = {
  "chunked_none.mcap": {},
  "chunked_zstd.mcap": { compressChunk: (d) => ({ compression: "zstd", compressedData: zstd.compress(d, 3) }) },
  "chunked_lz4.mcap": {
    compressChunk: (d) => ({ compression: "lz4", compressedData: new Uint8Array(execFileSync("lz4", ["-c", "-q"], { input: d })) }),
  },
  "unchunked.mcap": { useChunks: false },
  "no_summary.mcap": { useStatistics: false, repeatSchemas: false, repeatChannels: false, useSummaryOffsets: false, useChunkIndex: false, useMessageIndex: false },
};
for (const [name, options] of Object.entries(seeds)) {
  const bytes = await write(options);
  fs.writeFileSync(path.join(out, name), bytes);
  if (name === "chunked_zstd.mcap") fs.writeFileSync(path.join(out, "cut.mcap"), bytes.subarray(0, 120));
}
