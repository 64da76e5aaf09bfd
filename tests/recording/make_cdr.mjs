// Writes ROS 2 CDR payloads with the real writers for tests/recording/decode_test.cc:
// little-endian ones by @foxglove/rosmsg2-serialization's MessageWriter from definitions parsed
// by @foxglove/rosmsg (parse(text, {ros2: true})), big-endian ones through @foxglove/cdr's
// CdrWriter (kind CDR_BE), field by field. The packages are pinned in node/package.json
// (npm ci --prefix tests/recording/node).
//
//   node make_cdr.mjs OUT_DIR
//
// OUT_DIR/NAME.cdr for each case and OUT_DIR/cases.json: per case its file, type, definition
// (ros2msg text as rosbag2 writes it) and the expected values.
import { createRequire } from "node:module";
import { mkdirSync, writeFileSync } from "node:fs";
import { join } from "node:path";

const require = createRequire(new URL("./node/package.json", import.meta.url));
const { parse } = require("@foxglove/rosmsg");
const { MessageWriter } = require("@foxglove/rosmsg2-serialization");
const { CdrWriter, EncapsulationKind } = require("@foxglove/cdr");

const SEP = "=".repeat(80) + "\n";
const TYPES = {
  "std_msgs/Header": "builtin_interfaces/Time stamp\nstring frame_id\n",
  "builtin_interfaces/Time": "int32 sec\nuint32 nanosec\n",
  "geometry_msgs/TransformStamped":
    "std_msgs/Header header\nstring child_frame_id\nTransform transform\n",
  "geometry_msgs/Transform": "Vector3 translation\nQuaternion rotation\n",
  "geometry_msgs/Vector3": "float64 x\nfloat64 y\nfloat64 z\n",
  "geometry_msgs/Quaternion": "float64 x 0\nfloat64 y 0\nfloat64 z 0\nfloat64 w 1\n",
  "geometry_msgs/Pose": "Point position\nQuaternion orientation\n",
  "geometry_msgs/Point": "float64 x\nfloat64 y\nfloat64 z\n",
  "sensor_msgs/RegionOfInterest":
    "uint32 x_offset\nuint32 y_offset\nuint32 height\nuint32 width\nbool do_rectify\n",
};
// A definition as rosbag2 writes it: the main type's text, then its dependencies.
function definition(main, deps) {
  return main + deps.map((d) => SEP + "MSG: " + d + "\n" + TYPES[d]).join("");
}
const TF_DEPS = ["geometry_msgs/TransformStamped", "std_msgs/Header", "builtin_interfaces/Time",
  "geometry_msgs/Transform", "geometry_msgs/Vector3", "geometry_msgs/Quaternion"];
const HEADER_DEPS = ["std_msgs/Header", "builtin_interfaces/Time"];
const POSE_DEPS = [...HEADER_DEPS, "geometry_msgs/Pose", "geometry_msgs/Point",
  "geometry_msgs/Quaternion"];

const stamp = (i) => ({ sec: 1700000000 + i, nanosec: 987654321 - 1000 * i });
const ns = (s) => (BigInt(s.sec) * 1000000000n + BigInt(s.nanosec)).toString();
function quat(i) {
  const a = 0.2 + 0.09 * i;
  return { x: Math.sin(a) * 0.36, y: -Math.sin(a) * 0.48, z: Math.sin(a) * 0.8, w: Math.cos(a) };
}
function transform(i, parent, child) {
  return { header: { stamp: stamp(i), frame_id: parent }, child_frame_id: child,
    transform: { translation: { x: 0.3 * i - 0.1, y: 1 / (i + 3), z: -2.5 + i / 7 }, rotation: quat(i) } };
}
const tfExpect = (ts) => ts.map((t) => ({ parent: t.header.frame_id, child: t.child_frame_id,
  stamp_ns: ns(t.header.stamp),
  translation: [t.transform.translation.x, t.transform.translation.y, t.transform.translation.z],
  rotation: [t.transform.rotation.w, t.transform.rotation.x, t.transform.rotation.y, t.transform.rotation.z] }));
const bytes = (n, seed) => Uint8Array.from({ length: n }, (_, i) => (i * 11 + seed * 5) % 256);
const hex = (b) => Buffer.from(b).toString("hex");

const cases = [];
function add(name, type, def, msg, expect, writeBigEndian) {
  const data = writeBigEndian ? writeBigEndian(msg) : new MessageWriter(parse(def, { ros2: true })).writeMessage(msg);
  writeFileSync(join(OUT, name + ".cdr"), data);
  cases.push({ name, type, definition: def, ...expect });
}

const OUT = process.argv[2];
mkdirSync(OUT, { recursive: true });

// tf2_msgs/TFMessage, and a TFMessage of another package with extra fields around the list.
const tfDef = definition("geometry_msgs/TransformStamped[] transforms\n", TF_DEPS);
const tfs = [transform(1, "base_link", "tool0"), transform(2, "world", "base_link"), transform(3, "tool0", "camera")];
add("tf", "tf2_msgs/msg/TFMessage", tfDef, { transforms: tfs }, { kind: "tf", transforms: tfExpect(tfs) });
const acmeDef = definition("uint8 VERSION=2\nuint8 version 2\ngeometry_msgs/TransformStamped[] transforms\n" +
  "string robot_name # the arm\nfloat64[] weights\n", TF_DEPS);
const acmeTfs = [transform(4, "flange", "marker")];
add("acme_tf", "acme_msgs/msg/TFMessage", acmeDef,
  { version: 2, transforms: acmeTfs, robot_name: "arm7", weights: [0.25, 0.5] },
  { kind: "tf", transforms: tfExpect(acmeTfs) });

// geometry_msgs/TransformStamped on its own (a tool pose topic).
const tsDef = definition("std_msgs/Header header\nstring child_frame_id\nTransform transform\n",
  TF_DEPS.slice(1));
const ts = transform(7, "base_link", "flange");
add("transform", "geometry_msgs/msg/TransformStamped", tsDef, ts, { kind: "transform", ...tfExpect([ts])[0] });

// sensor_msgs/Image (odd sizes: the fields after data are unaligned), CompressedImage.
const imageDef = definition("std_msgs/Header header\nuint32 height\nuint32 width\nstring encoding\n" +
  "uint8 is_bigendian\nuint32 step\nuint8[] data\n", HEADER_DEPS);
for (const [name, w, h, enc, ch] of [["image_mono", 5, 3, "mono8", 1], ["image_rgb", 33, 17, "rgb8", 3]]) {
  const data = bytes(w * h * ch, w);
  const s = stamp(w);
  add(name, "sensor_msgs/msg/Image", imageDef,
    { header: { stamp: s, frame_id: "left_camera" }, height: h, width: w, encoding: enc, is_bigendian: 0, step: w * ch, data },
    { kind: "image", stamp_ns: ns(s), frame_id: "left_camera", height: h, width: w, encoding: enc, step: w * ch, data: hex(data) });
}
const compressedDef = definition("std_msgs/Header header\nstring format\nuint8[] data\n", HEADER_DEPS);
{
  const data = bytes(257, 3);
  add("compressed", "sensor_msgs/msg/CompressedImage", compressedDef,
    { header: { stamp: stamp(9), frame_id: "right_camera" }, format: "png", data },
    { kind: "compressed", stamp_ns: ns(stamp(9)), frame_id: "right_camera", format: "png", data: hex(data) });
}

// sensor_msgs/CameraInfo, with five distortion coefficients and with none (an empty float64
// sequence: no alignment padding after its length).
const infoDef = definition("std_msgs/Header header\nuint32 height\nuint32 width\nstring distortion_model\n" +
  "float64[] d\nfloat64[9] k\nfloat64[9] r\nfloat64[12] p\nuint32 binning_x\nuint32 binning_y\n" +
  "RegionOfInterest roi\n", [...HEADER_DEPS, "sensor_msgs/RegionOfInterest"]);
function info(i, d) {
  return { header: { stamp: stamp(i), frame_id: "cam" }, height: 480, width: 640 + i, distortion_model: d.length ? "plumb_bob" : "",
    d, k: [500.5, 0, 320.25, 0, 501.75 + i, 240.125, 0, 0, 1], r: [1, 0, 0, 0, 1, 0, 0, 0, 1],
    p: [500.5, 0, 320.25, -30.1 * i, 0, 501.75 + i, 240.125, 0, 0, 0, 1, 0], binning_x: 0, binning_y: 0,
    roi: { x_offset: 0, y_offset: 0, height: 0, width: 0, do_rectify: false } };
}
const infoExpect = (m) => ({ kind: "camera_info", stamp_ns: ns(m.header.stamp), frame_id: m.header.frame_id,
  height: m.height, width: m.width, distortion_model: m.distortion_model, d: m.d, k: m.k, r: m.r, p: m.p });
for (const [name, i, d] of [["camera_info", 1, [-0.28, 0.07, 1e-4, -2e-4, 0.0125]], ["camera_info_no_d", 2, []]]) {
  const m = info(i, d);
  add(name, "sensor_msgs/msg/CameraInfo", infoDef, m, infoExpect(m));
}

// geometry_msgs/PoseStamped, and a PoseStamped of another package (a constant, a default, a
// field before the header).
const poseDef = definition("std_msgs/Header header\nPose pose\n", POSE_DEPS);
const pose = (i) => ({ header: { stamp: stamp(i), frame_id: "base_link" },
  pose: { position: { x: 0.5 + i / 8, y: -0.3, z: 0.75 - i * 1e-3 }, orientation: quat(i + 5) } });
const poseExpect = (m) => ({ kind: "pose", stamp_ns: ns(m.header.stamp), frame_id: m.header.frame_id,
  translation: [m.pose.position.x, m.pose.position.y, m.pose.position.z],
  rotation: [m.pose.orientation.w, m.pose.orientation.x, m.pose.orientation.y, m.pose.orientation.z] });
add("pose", "geometry_msgs/msg/PoseStamped", poseDef, pose(1), poseExpect(pose(1)));
const acmePoseDef = definition("int32 GOOD=1\nuint8 quality 1\nstd_msgs/Header header\n" +
  "geometry_msgs/Pose pose\nstring<=16 note\n", POSE_DEPS);
add("acme_pose", "acme_msgs/msg/PoseStamped", acmePoseDef, { quality: 1, ...pose(2), note: "ok" }, poseExpect(pose(2)));

// Big-endian (CDR_BE) through CdrWriter, the same layout MessageWriter writes.
function beWriter() { return new CdrWriter({ kind: EncapsulationKind.CDR_BE }); }
function beHeader(w, h) { w.int32(h.stamp.sec); w.uint32(h.stamp.nanosec); w.string(h.frame_id); }
function beQuat(w, q) { w.float64(q.x); w.float64(q.y); w.float64(q.z); w.float64(q.w); }
add("pose_be", "geometry_msgs/msg/PoseStamped", poseDef, pose(3), poseExpect(pose(3)), (m) => {
  const w = beWriter();
  beHeader(w, m.header);
  w.float64(m.pose.position.x); w.float64(m.pose.position.y); w.float64(m.pose.position.z);
  beQuat(w, m.pose.orientation);
  return w.data;
});
const tfsBe = [transform(5, "a", "b"), transform(6, "b", "c_frame")];
add("tf_be", "tf2_msgs/msg/TFMessage", tfDef, { transforms: tfsBe }, { kind: "tf", transforms: tfExpect(tfsBe) }, (m) => {
  const w = beWriter();
  w.sequenceLength(m.transforms.length);
  for (const t of m.transforms) {
    beHeader(w, t.header);
    w.string(t.child_frame_id);
    const tr = t.transform.translation;
    w.float64(tr.x); w.float64(tr.y); w.float64(tr.z);
    beQuat(w, t.transform.rotation);
  }
  return w.data;
});
const infoBe = info(3, [0.1, -0.05, 0.001, 0.002, -0.0003]);
add("camera_info_be", "sensor_msgs/msg/CameraInfo", infoDef, infoBe, infoExpect(infoBe), (m) => {
  const w = beWriter();
  beHeader(w, m.header);
  w.uint32(m.height); w.uint32(m.width); w.string(m.distortion_model);
  w.float64Array(m.d, true); w.float64Array(m.k, false); w.float64Array(m.r, false); w.float64Array(m.p, false);
  w.uint32(0); w.uint32(0);
  w.uint32(0); w.uint32(0); w.uint32(0); w.uint32(0); w.uint8(0);
  return w.data;
});

writeFileSync(join(OUT, "cases.json"), JSON.stringify(cases, null, 1));
