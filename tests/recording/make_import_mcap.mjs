// Writes the MCAP recording of the import test (tests/cli/recording_cli_test.cc) with the real
// writers: @mcap/core's McapWriter (zstd chunks through @foxglove/wasm-zstd), messages
// serialised as ROS 2 CDR by @foxglove/rosmsg2-serialization from the definitions of
// make_mcap.mjs's kind (parsed by @foxglove/rosmsg). The file is read back by @mcap/core's
// stream reader before it is kept.
//
//   node make_import_mcap.mjs SPEC.json OUT_DIR
//
// SPEC.json (make_import_recordings.py --decode writes it): topics [{name, type}] and messages
// in log-time order [{topic, log, ...}] with times as decimal nanosecond strings, each one of
//   tf:   [{parent, child, stamp, t: [x, y, z], q: [w, x, y, z]}]   (tf2_msgs/msg/TFMessage)
//   jpeg: FILE, stamp, frame                                         (CompressedImage)
//   raw:  FILE, stamp, frame, width, height, encoding                (Image, step = width)
//   info: {width, height, K: [9], D: [5]}, stamp, frame              (CameraInfo, plumb_bob)
//   pose: {t: [x, y, z], q: [w, x, y, z]}, stamp, frame               (PoseStamped)
// Writes OUT_DIR/import.mcap and OUT_DIR/stream.json (the CDR bytes, for make_db3.py's
// write_db3: topics with their definitions, messages {topic, t, data hex}).
import fs from "node:fs";
import path from "node:path";
import { Buffered, DEFINITIONS, messageWriters, requirePackages, stamp } from "./ros2_messages.mjs";

const { "@mcap/core": mcap, "@foxglove/wasm-zstd": zstd } = requirePackages(
  "make_import_mcap.mjs",
  ["@mcap/core", "@foxglove/wasm-zstd"],
);
await zstd.isLoaded;

const [specPath, out] = process.argv.slice(2);
if (!specPath || !out) {
  console.error("usage: node make_import_mcap.mjs SPEC.json OUT_DIR");
  process.exit(2);
}
const spec = JSON.parse(fs.readFileSync(specPath, "utf8"));

const writers = messageWriters();

function message(m) {
  const header = { stamp: stamp(m.stamp ?? "0"), frame_id: m.frame ?? "" };
  if (m.tf) {
    return {
      transforms: m.tf.map((e) => ({
        header: { stamp: stamp(e.stamp), frame_id: e.parent },
        child_frame_id: e.child,
        transform: {
          translation: { x: e.t[0], y: e.t[1], z: e.t[2] },
          rotation: { w: e.q[0], x: e.q[1], y: e.q[2], z: e.q[3] },
        },
      })),
    };
  }
  if (m.jpeg) return { header, format: "jpeg", data: new Uint8Array(fs.readFileSync(m.jpeg)) };
  if (m.raw) {
    return {
      header, height: m.height, width: m.width, encoding: m.encoding, is_bigendian: 0,
      step: m.width, data: new Uint8Array(fs.readFileSync(m.raw)),
    };
  }
  if (m.info) {
    const K = m.info.K;
    return {
      header, height: m.info.height, width: m.info.width, distortion_model: "plumb_bob",
      d: m.info.D, k: K, r: [1, 0, 0, 0, 1, 0, 0, 0, 1],
      p: [K[0], K[1], K[2], 0, K[3], K[4], K[5], 0, K[6], K[7], K[8], 0],
      binning_x: 0, binning_y: 0,
      roi: { x_offset: 0, y_offset: 0, height: 0, width: 0, do_rectify: false },
    };
  }
  if (m.pose) {
    const { t, q } = m.pose;
    return {
      header,
      pose: {
        position: { x: t[0], y: t[1], z: t[2] },
        orientation: { w: q[0], x: q[1], y: q[2], z: q[3] },
      },
    };
  }
  throw new Error(`make_import_mcap.mjs: a message of no known kind: ${JSON.stringify(m)}`);
}

const sink = new Buffered();
const writer = new mcap.McapWriter({
  writable: sink,
  chunkSize: 256 * 1024,
  compressChunk: (data) => ({ compression: "zstd", compressedData: zstd.compress(data, 3) }),
});
await writer.start({ profile: "ros2", library: "vergence import test" });
const channels = [];
for (const topic of spec.topics) {
  const schemaId = await writer.registerSchema({
    name: topic.type,
    encoding: "ros2msg",
    data: new TextEncoder().encode(DEFINITIONS[topic.type]),
  });
  channels.push(
    await writer.registerChannel({
      topic: topic.name, schemaId, messageEncoding: "cdr", metadata: new Map(),
    }),
  );
}
const stream = [];
let sequence = 0;
for (const m of spec.messages) {
  const data = writers[spec.topics[m.topic].type].writeMessage(message(m));
  const t = BigInt(m.log);
  await writer.addMessage({
    channelId: channels[m.topic], sequence: sequence++, logTime: t, publishTime: t, data,
  });
  stream.push({ topic: m.topic, t: m.log, data: Buffer.from(data).toString("hex") });
}
await writer.end();
const bytes = sink.bytes();

// Read back with @mcap/core's own reader: every message, in order, byte for byte.
const reader = new mcap.McapStreamReader({
  decompressHandlers: { zstd: (buffer, size) => zstd.decompress(buffer, Number(size)) },
});
reader.append(bytes);
let k = 0;
for (let r; (r = reader.nextRecord()); ) {
  if (r.type !== "Message") continue;
  if (Buffer.from(r.data).toString("hex") !== stream[k].data) {
    throw new Error(`make_import_mcap.mjs: message ${k} reads back different`);
  }
  ++k;
}
if (k !== stream.length) throw new Error(`make_import_mcap.mjs: read ${k} of ${stream.length}`);
fs.mkdirSync(out, { recursive: true });
fs.writeFileSync(path.join(out, "import.mcap"), bytes);
fs.writeFileSync(
  path.join(out, "stream.json"),
  JSON.stringify({
    topics: spec.topics.map((t) => ({ ...t, definition: DEFINITIONS[t.type] })),
    messages: stream,
  }),
);
console.log(`make_import_mcap.mjs: ${stream.length} messages, ${bytes.length} bytes`);
