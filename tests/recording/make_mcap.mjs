// Writes the MCAP test recordings with the real writers: @mcap/core's McapWriter (chunked and
// not, chunks uncompressed, zstd through @foxglove/wasm-zstd, LZ4 frames through the lz4
// command of the LZ4 project, with and without summary and indexes), messages serialised as ROS
// 2 CDR by @foxglove/rosmsg2-serialization from definitions parsed by @foxglove/rosmsg. Every
// file is read back by @mcap/core's own readers before it is kept.
//
//   node make_mcap.mjs OUT_DIR
//
// OUT_DIR/expected.json: the topics and messages (log time, bytes in hex) the writer wrote,
// and per file its chunks (offset, length, compression) from the chunk index; stream.json the
// same stream for make_db3.py. A truncated copy (cut inside a chunk) with the messages
// @mcap/core's stream reader reads from it.
import { execFileSync } from "node:child_process";
import fs from "node:fs";
import path from "node:path";
import { Buffered, DEFINITIONS, messageWriters, requirePackages, stamp } from "./ros2_messages.mjs";

const {
  "@mcap/core": mcap,
  "@foxglove/wasm-zstd": zstd,
  "@foxglove/wasm-lz4": lz4,
} = requirePackages("make_mcap.mjs", ["@mcap/core", "@foxglove/wasm-zstd", "@foxglove/wasm-lz4"]);
await zstd.isLoaded;
await lz4.isLoaded;

const out = process.argv[2];
if (!out) {
  console.error("usage: node make_mcap.mjs OUT_DIR");
  process.exit(2);
}
fs.mkdirSync(out, { recursive: true });

const writers = messageWriters();

// The topics: four ROS 2 CDR topics and one JSON topic (listed, not decoded).
const TOPICS = [
  { name: "/tf", type: "tf2_msgs/msg/TFMessage" },
  { name: "/left/image_raw", type: "sensor_msgs/msg/Image" },
  { name: "/left/camera_info", type: "sensor_msgs/msg/CameraInfo" },
  { name: "/right/image_raw/compressed", type: "sensor_msgs/msg/CompressedImage" },
  { name: "/diagnostics", type: "vergence_test/Diagnostics", json: true },
];

// A deterministic pseudo-random byte source (xorshift32).
let seed = 0x2545f491;
const rand = () => {
  seed ^= seed << 13;
  seed ^= seed >>> 17;
  seed ^= seed << 5;
  return (seed >>> 0) / 4294967296;
};
const T0 = 1700000000000000000n;

function makeStream() {
  const messages = [];
  for (let i = 0; i < 60; i++) {
    const t = T0 + BigInt(i) * 10000000n; // 100 Hz
    const header = (frame) => ({ stamp: stamp(t), frame_id: frame });
    const tf = (parent, child, k) => ({
      header: header(parent),
      child_frame_id: child,
      transform: {
        translation: { x: 0.1 * k + i * 1e-3, y: -0.2, z: 0.3 + rand() },
        rotation: { x: 0, y: 0, z: Math.sin(i * 0.01), w: Math.cos(i * 0.01) },
      },
    });
    messages.push({
      topic: 0,
      t,
      msg: { transforms: [tf("base_link", "tool0", 1), tf("world", "base_link", 2)] },
    });
    if (i % 10 === 3) {
      const width = 64, height = 48;
      const pixels = new Uint8Array(width * height).map(() => Math.floor(rand() * 256));
      const tc = t + 1000n;
      messages.push({
        topic: 1,
        t: tc,
        msg: {
          header: { stamp: stamp(tc), frame_id: "left" },
          height, width, encoding: "mono8", is_bigendian: 0, step: width, data: pixels,
        },
      });
      messages.push({
        topic: 2,
        t: tc + 1n,
        msg: {
          header: { stamp: stamp(tc), frame_id: "left" },
          height, width, distortion_model: "plumb_bob", d: [0.01, -0.02, 0, 0, 0.001],
          k: [500, 0, 32, 0, 500, 24, 0, 0, 1], r: [1, 0, 0, 0, 1, 0, 0, 0, 1],
          p: [500, 0, 32, 0, 0, 500, 24, 0, 0, 0, 1, 0], binning_x: 0, binning_y: 0,
          roi: { x_offset: 0, y_offset: 0, height: 0, width: 0, do_rectify: false },
        },
      });
      const jpeg = new Uint8Array(700 + i).map(() => Math.floor(rand() * 256));
      jpeg.set([0xff, 0xd8, 0xff, 0xe0]);
      messages.push({
        topic: 3,
        t: tc + 2n,
        msg: { header: { stamp: stamp(tc), frame_id: "right" }, format: "jpeg", data: jpeg },
      });
    }
    if (i % 25 === 0) {
      messages.push({
        topic: 4,
        t: t + 5n,
        data: new TextEncoder().encode(JSON.stringify({ level: 0, name: "cell", i })),
      });
    }
  }
  for (const m of messages) {
    if (!m.data) m.data = writers[TOPICS[m.topic].type].writeMessage(m.msg);
  }
  return messages;
}

const stream = makeStream();

const COMPRESSORS = {
  "": undefined,
  zstd: (data) => ({ compression: "zstd", compressedData: zstd.compress(data, 3) }),
  // The reference LZ4 command writes LZ4 frames (the format the MCAP spec names).
  lz4: (data) => ({
    compression: "lz4",
    compressedData: new Uint8Array(execFileSync("lz4", ["-c", "-q"], { input: data })),
  }),
};

async function writeMcap(messages, options, extras = true) {
  const sink = new Buffered();
  const writer = new mcap.McapWriter({ writable: sink, ...options });
  await writer.start({ profile: "ros2", library: "vergence test fixtures" });
  const channels = [];
  for (const topic of TOPICS) {
    const schemaId = topic.json
      ? await writer.registerSchema({
          name: topic.type,
          encoding: "jsonschema",
          data: new TextEncoder().encode('{"type": "object"}'),
        })
      : await writer.registerSchema({
          name: topic.type,
          encoding: "ros2msg",
          data: new TextEncoder().encode(DEFINITIONS[topic.type]),
        });
    channels.push(
      await writer.registerChannel({
        topic: topic.name,
        schemaId,
        messageEncoding: topic.json ? "json" : "cdr",
        metadata: new Map([["offered_qos_profiles", ""]]),
      }),
    );
  }
  let sequence = 0;
  for (const [k, m] of messages.entries()) {
    if (extras && k === 20) {
      await writer.addAttachment({
        logTime: m.t, createTime: m.t, name: "calibration.yaml", mediaType: "text/yaml",
        data: new TextEncoder().encode("camera_name: left\n"),
      });
      await writer.addMetadata({ name: "cell", metadata: new Map([["robot", "ur5e"]]) });
    }
    await writer.addMessage({
      channelId: channels[m.topic], sequence: sequence++, logTime: m.t, publishTime: m.t,
      data: m.data,
    });
  }
  await writer.end();
  return sink.bytes();
}

const decompressHandlers = {
  zstd: (buffer, size) => zstd.decompress(buffer, Number(size)),
  lz4: (buffer, size) => lz4(buffer, Number(size)),
};

// @mcap/core's stream reader over `bytes`: the messages it reads (file order) and whether it
// reached the footer.
function streamRead(bytes) {
  const reader = new mcap.McapStreamReader({ decompressHandlers });
  reader.append(bytes);
  const messages = [];
  const channelTopic = new Map();
  for (let r; (r = reader.nextRecord()); ) {
    if (r.type === "Channel") channelTopic.set(r.id, TOPICS.findIndex((t) => t.name === r.topic));
    if (r.type === "Message") {
      messages.push({ topic: channelTopic.get(r.channelId), t: r.logTime, data: r.data });
    }
  }
  return { messages, done: reader.done() };
}

async function chunkIndexes(bytes) {
  const readable = {
    size: async () => BigInt(bytes.length),
    read: async (offset, size) => bytes.subarray(Number(offset), Number(offset + size)),
  };
  const reader = await mcap.McapIndexedReader.Initialize({ readable, decompressHandlers });
  let n = 0;
  for await (const m of reader.readMessages()) n += m.data.length >= 0 ? 1 : 0;
  if (n !== stream.length) throw new Error(`indexed reader read ${n} of ${stream.length}`);
  return reader.chunkIndexes.map((c) => ({
    offset: Number(c.chunkStartOffset),
    length: Number(c.chunkLength),
    compression: c.compression,
  }));
}

function sameMessages(a, b, what) {
  const ok =
    a.length === b.length &&
    a.every((m, i) => m.topic === b[i].topic && m.t === b[i].t &&
      Buffer.compare(Buffer.from(m.data), Buffer.from(b[i].data)) === 0);
  if (!ok) throw new Error(`${what}: @mcap/core reads other messages than were written`);
}

const hex = (data) => Buffer.from(data).toString("hex");
const expected = {
  topics: TOPICS.map((t) => ({
    name: t.name,
    type: t.type,
    encoding: t.json ? "other" : "cdr",
    encoding_name: t.json ? "json/jsonschema" : "cdr/ros2msg",
    definition: t.json ? "" : DEFINITIONS[t.type],
    count: stream.filter((m) => m.topic === TOPICS.indexOf(t)).length,
  })),
  messages: stream.map((m) => ({ topic: m.topic, t: m.t.toString(), data: hex(m.data) })),
  files: {},
};

const INDEXED = [
  ["chunked_none.mcap", { chunkSize: 4096 }],
  ["chunked_zstd.mcap", { chunkSize: 4096, compressChunk: COMPRESSORS.zstd }],
  ["chunked_lz4.mcap", { chunkSize: 4096, compressChunk: COMPRESSORS.lz4 }],
  ["unchunked.mcap", { useChunks: false }],
  ["big_chunks_zstd.mcap", { compressChunk: COMPRESSORS.zstd }],
];
const UNINDEXED = [
  // No summary at all (summary_start 0): the reader's pre-pass finds the channels.
  ["no_summary_zstd.mcap", {
    chunkSize: 4096, compressChunk: COMPRESSORS.zstd, useStatistics: false,
    useSummaryOffsets: false, repeatSchemas: false, repeatChannels: false,
    useAttachmentIndex: false, useMetadataIndex: false, useMessageIndex: false,
    useChunkIndex: false,
  }],
  // Statistics and chunk indexes but no channels in the summary.
  ["summary_without_channels.mcap", { chunkSize: 4096, repeatSchemas: false, repeatChannels: false }],
  ["unchunked_no_summary.mcap", {
    useChunks: false, useStatistics: false, repeatSchemas: false, repeatChannels: false,
    useSummaryOffsets: false,
  }],
];
for (const [name, options] of [...INDEXED, ...UNINDEXED]) {
  const bytes = await writeMcap(stream, options);
  const back = streamRead(bytes);
  if (!back.done) throw new Error(`${name}: @mcap/core's stream reader did not reach the footer`);
  sameMessages(back.messages, stream, name);
  const entry = { size: bytes.length, summary: INDEXED.some(([n]) => n === name) };
  if (entry.summary && options.useChunks !== false) entry.chunks = await chunkIndexes(bytes);
  fs.writeFileSync(path.join(out, name), bytes);
  expected.files[name] = entry;
}

// Cut off while written: chunked_zstd.mcap cut in the middle of a chunk that is not the first.
{
  const whole = fs.readFileSync(path.join(out, "chunked_zstd.mcap"));
  const chunks = expected.files["chunked_zstd.mcap"].chunks;
  const victim = chunks[Math.floor(chunks.length / 2)];
  const cut = victim.offset + Math.floor(victim.length / 2);
  const bytes = whole.subarray(0, cut);
  const back = streamRead(bytes);
  if (back.done) throw new Error("truncated file: the stream reader found a footer");
  sameMessages(back.messages, stream.slice(0, back.messages.length), "truncated");
  fs.writeFileSync(path.join(out, "truncated_zstd.mcap"), bytes);
  expected.files["truncated_zstd.mcap"] = {
    size: cut, stop_offset: victim.offset, messages: back.messages.length,
  };
  // Cut right after the data section's last record: DataEnd, summary and footer missing.
  const dataEnd = chunks[chunks.length - 1];
  let end = dataEnd.offset + dataEnd.length;
  // step over the message indexes after the last chunk (opcode 0x07)
  while (whole[end] === 0x07) end += 9 + Number(whole.readBigUInt64LE(end + 1));
  const noTail = whole.subarray(0, end);
  fs.writeFileSync(path.join(out, "no_data_end_zstd.mcap"), noTail);
  expected.files["no_data_end_zstd.mcap"] = {
    size: end, stop_offset: end, messages: streamRead(noTail).messages.length,
  };
}

// A rosbag2 folder of two MCAP split files (rosbag2's mcap storage), split by time.
{
  const folder = path.join(out, "rosbag2_mcap");
  fs.mkdirSync(folder, { recursive: true });
  const half = Math.floor(stream.length / 2);
  const parts = [stream.slice(0, half), stream.slice(half)];
  for (const [i, part] of parts.entries()) {
    const bytes = await writeMcap(part, { chunkSize: 4096, compressChunk: COMPRESSORS.zstd }, false);
    fs.writeFileSync(path.join(folder, `rosbag2_mcap_${i}.mcap`), bytes);
  }
  const topicsYaml = TOPICS.filter((t) => !t.json).map((t) =>
    `    - topic_metadata:\n        name: ${t.name}\n        type: ${t.type}\n` +
    `        serialization_format: cdr\n        offered_qos_profiles: ""\n` +
    `      message_count: ${stream.filter((m) => TOPICS[m.topic] === t).length}\n`).join("");
  fs.writeFileSync(path.join(folder, "metadata.yaml"),
    "rosbag2_bagfile_information:\n  version: 5\n  storage_identifier: mcap\n" +
    `  duration:\n    nanoseconds: ${stream[stream.length - 1].t - stream[0].t}\n` +
    `  starting_time:\n    nanoseconds_since_epoch: ${stream[0].t}\n` +
    `  message_count: ${stream.length}\n  topics_with_message_count:\n${topicsYaml}` +
    '  compression_format: ""\n  compression_mode: ""\n  relative_file_paths:\n' +
    "    - rosbag2_mcap_0.mcap\n    - rosbag2_mcap_1.mcap\n");
}

// A ROS 1 topic in MCAP (what converting a ROS 1 bag gives): message encoding ros1, schema
// encoding ros1msg; the bytes are ROS 1's serialisation of std_msgs/String.
{
  const sink = new Buffered();
  const writer = new mcap.McapWriter({ writable: sink, chunkSize: 4096 });
  await writer.start({ profile: "ros1", library: "vergence test fixtures" });
  const schemaId = await writer.registerSchema({
    name: "std_msgs/String", encoding: "ros1msg", data: new TextEncoder().encode("string data\n"),
  });
  const channelId = await writer.registerChannel({
    topic: "/chatter", schemaId, messageEncoding: "ros1", metadata: new Map(),
  });
  const messages = [];
  for (let i = 0; i < 5; i++) {
    const text = new TextEncoder().encode(`hello ${i}`);
    const data = new Uint8Array(4 + text.length);
    new DataView(data.buffer).setUint32(0, text.length, true);
    data.set(text, 4);
    const t = T0 + BigInt(i) * 1000n;
    await writer.addMessage({ channelId, sequence: i, logTime: t, publishTime: t, data });
    messages.push({ t: t.toString(), data: hex(data) });
  }
  await writer.end();
  fs.writeFileSync(path.join(out, "ros1.mcap"), sink.bytes());
  expected.files["ros1.mcap"] = { size: sink.size.toString(), messages };
}

fs.writeFileSync(path.join(out, "expected.json"), JSON.stringify(expected, null, 1));
// For make_db3.py: the CDR topics and their messages (rosbag2 SQLite stores CDR only).
fs.writeFileSync(path.join(out, "stream.json"), JSON.stringify({
  topics: expected.topics.filter((t) => t.encoding === "cdr"),
  messages: expected.messages.filter((m) => !TOPICS[m.topic].json),
}, null, 1));
console.log(`make_mcap.mjs: ${Object.keys(expected.files).length} files, ${stream.length} messages`);
