// Writes the large MCAP files of scripts/bench_recording.sh with @mcap/core's McapWriter
// (default 1 MiB chunks, the writer's default summary and indexes):
//   uncompressed.mcap  640x480 mono8 sensor_msgs/msg/Image at 30 Hz and tf2_msgs/msg/TFMessage
//                      at 300 Hz, chunks uncompressed
//   jpeg_zstd.mcap     sensor_msgs/msg/CompressedImage holding real JPEG files (data/real/images)
//                      and tf at 10 per image, chunks zstd-compressed (@foxglove/wasm-zstd)
//
//   node make_bench_mcap.mjs OUT_DIR MEGABYTES
import fs from "node:fs";
import path from "node:path";
import { DEFINITIONS, messageWriters, requirePackages, stamp } from "./ros2_messages.mjs";

const { "@mcap/core": mcap, "@foxglove/wasm-zstd": zstd } = requirePackages(
  "make_bench_mcap.mjs",
  ["@mcap/core", "@foxglove/wasm-zstd"],
);
await zstd.isLoaded;

const [out, megabytes] = [process.argv[2], Number(process.argv[3] ?? 600)];
const sourceDir = new URL("../..", import.meta.url).pathname;
const TYPES = { image: "sensor_msgs/msg/Image", compressed: "sensor_msgs/msg/CompressedImage", tf: "tf2_msgs/msg/TFMessage" };
const DEFS = Object.fromEntries(Object.entries(TYPES).map(([k, type]) => [k, DEFINITIONS[type]]));
const writers = messageWriters();
const writer = Object.fromEntries(Object.entries(TYPES).map(([k, type]) => [k, writers[type]]));

async function write(file, imageKind, images, compressChunk, tfPerImage, periodNs) {
  const fd = fs.openSync(file, "w");
  let position = 0n;
  const writable = {
    position: () => position,
    write: async (b) => {
      fs.writeSync(fd, b);
      position += BigInt(b.byteLength);
    },
  };
  const w = new mcap.McapWriter({ writable, compressChunk });
  await w.start({ profile: "ros2", library: "vergence bench" });
  const channel = {};
  for (const [key, topic] of [[imageKind, "/camera/image"], ["tf", "/tf"]]) {
    const schemaId = await w.registerSchema({ name: TYPES[key], encoding: "ros2msg", data: new TextEncoder().encode(DEFS[key]) });
    channel[key] = await w.registerChannel({ topic, schemaId, messageEncoding: "cdr", metadata: new Map() });
  }
  let t = 1700000000000000000n, seq = 0, bytes = 0;
  for (let i = 0; bytes < megabytes * 1e6; i++) {
    for (let k = 0; k < tfPerImage; k++) {
      const tf = writer.tf.writeMessage({ transforms: [{ header: { stamp: stamp(t), frame_id: "base" }, child_frame_id: "tool0",
        transform: { translation: { x: i, y: k, z: 0.5 }, rotation: { x: 0, y: 0, z: 0, w: 1 } } }] });
      await w.addMessage({ channelId: channel.tf, sequence: seq++, logTime: t, publishTime: t, data: tf });
      bytes += tf.length;
      t += periodNs / BigInt(tfPerImage);
    }
    const data = images[i % images.length];
    await w.addMessage({ channelId: channel[imageKind], sequence: seq++, logTime: t, publishTime: t, data });
    bytes += data.length;
  }
  await w.end();
  fs.closeSync(fd);
  console.log(`${file}: ${seq} messages, ${(Number(position) / 1e6).toFixed(1)} MB`);
}

fs.mkdirSync(out, { recursive: true });
let seed = 1;
const raw = Array.from({ length: 8 }, (_, k) => writer.image.writeMessage({
  header: { stamp: stamp(BigInt(k)), frame_id: "left" }, height: 480, width: 640, encoding: "mono8", is_bigendian: 0, step: 640,
  data: new Uint8Array(640 * 480).map(() => (seed = (seed * 1103515245 + 12345) >>> 0) >>> 24),
}));
await write(path.join(out, "uncompressed.mcap"), "image", raw, undefined, 10, 33333333n);
const jpegDir = path.join(sourceDir, "data/real/images");
const jpegs = fs.readdirSync(jpegDir).filter((f) => f.endsWith(".jpg")).sort().map((f, k) =>
  writer.compressed.writeMessage({ header: { stamp: stamp(BigInt(k)), frame_id: "left" }, format: "jpeg", data: fs.readFileSync(path.join(jpegDir, f)) }));
await write(path.join(out, "jpeg_zstd.mcap"), "compressed", jpegs,
  (d) => ({ compression: "zstd", compressedData: zstd.compress(d, 3) }), 10, 33333333n);
