// What the MCAP test writers share: the npm packages they write with (loaded from node/, with
// one message naming the install command when they are missing), the ROS 2 message definitions
// in the form rosbag2 stores them (the type's own text, then each dependency after a line of 80
// '='), a CDR writer for each type parsed from its definition by @foxglove/rosmsg, and the
// builtin_interfaces/Time of a nanosecond count.
import { createRequire } from "node:module";

const require = createRequire(new URL("./node/package.json", import.meta.url));

// The named packages, by name; exits 3 with the install command when one is missing.
export function requirePackages(script, names) {
  try {
    return Object.fromEntries(names.map((name) => [name, require(name)]));
  } catch (e) {
    console.error(
      `${script}: the npm writers are not installed (${e.message}); run ` +
        "`npm ci --prefix tests/recording/node` (scripts/setup-deps.sh does)",
    );
    process.exit(3);
  }
}

const SEP = "=".repeat(80) + "\n";
const TIME = "int32 sec\nuint32 nanosec\n";
const HEADER = "builtin_interfaces/Time stamp\nstring frame_id\n";
const QUATERNION = "float64 x 0\nfloat64 y 0\nfloat64 z 0\nfloat64 w 1\n";
const deps = (...pairs) => pairs.map(([name, text]) => `${SEP}MSG: ${name}\n${text}`).join("");
const HEADER_DEPS = deps(["std_msgs/Header", HEADER], ["builtin_interfaces/Time", TIME]);

export const DEFINITIONS = {
  "tf2_msgs/msg/TFMessage":
    "geometry_msgs/TransformStamped[] transforms\n" +
    deps(
      [
        "geometry_msgs/TransformStamped",
        "std_msgs/Header header\nstring child_frame_id\nTransform transform\n",
      ],
      ["std_msgs/Header", HEADER],
      ["builtin_interfaces/Time", TIME],
      ["geometry_msgs/Transform", "Vector3 translation\nQuaternion rotation\n"],
      ["geometry_msgs/Vector3", "float64 x\nfloat64 y\nfloat64 z\n"],
      ["geometry_msgs/Quaternion", QUATERNION],
    ),
  "sensor_msgs/msg/Image":
    "std_msgs/Header header\nuint32 height\nuint32 width\nstring encoding\nuint8 is_bigendian\n" +
    "uint32 step\nuint8[] data\n" +
    HEADER_DEPS,
  "sensor_msgs/msg/CameraInfo":
    "std_msgs/Header header\nuint32 height\nuint32 width\nstring distortion_model\nfloat64[] d\n" +
    "float64[9] k\nfloat64[9] r\nfloat64[12] p\nuint32 binning_x\nuint32 binning_y\n" +
    "RegionOfInterest roi\n" +
    HEADER_DEPS +
    deps([
      "sensor_msgs/RegionOfInterest",
      "uint32 x_offset\nuint32 y_offset\nuint32 height\nuint32 width\nbool do_rectify\n",
    ]),
  "sensor_msgs/msg/CompressedImage":
    "std_msgs/Header header\nstring format\nuint8[] data\n" + HEADER_DEPS,
  "geometry_msgs/msg/PoseStamped":
    "std_msgs/Header header\nPose pose\n" +
    HEADER_DEPS +
    deps(
      ["geometry_msgs/Pose", "Point position\nQuaternion orientation\n"],
      ["geometry_msgs/Point", "float64 x\nfloat64 y\nfloat64 z\n"],
      ["geometry_msgs/Quaternion", QUATERNION],
    ),
};

// A CDR MessageWriter for each type of DEFINITIONS.
export function messageWriters() {
  const { "@foxglove/rosmsg": rosmsg, "@foxglove/rosmsg2-serialization": serialization } =
    requirePackages("ros2_messages.mjs", ["@foxglove/rosmsg", "@foxglove/rosmsg2-serialization"]);
  const writers = {};
  for (const [type, text] of Object.entries(DEFINITIONS)) {
    writers[type] = new serialization.MessageWriter(rosmsg.parse(text, { ros2: true }));
  }
  return writers;
}

// builtin_interfaces/Time of a nanosecond count (a BigInt, or a decimal string).
export const stamp = (ns) => {
  const t = BigInt(ns);
  return { sec: Number(t / 1000000000n), nanosec: Number(t % 1000000000n) };
};

// An in-memory IWritable for McapWriter: the bytes written, in order.
export class Buffered {
  chunks = [];
  size = 0n;
  position() {
    return this.size;
  }
  async write(buffer) {
    this.chunks.push(Buffer.from(buffer));
    this.size += BigInt(buffer.byteLength);
  }
  bytes() {
    return Buffer.concat(this.chunks);
  }
}
