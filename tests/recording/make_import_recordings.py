#!/usr/bin/env python3
"""The ROS 1 bag and rosbag2 SQLite recordings of the import test
(tests/cli/recording_cli_test.cc), written by the real writers.

    make_import_recordings.py --decode SPEC.json OUT_DIR
        the raw images of SPEC (messages with "raw_from": a JPEG) decoded by python3-opencv
        (cv2.imread, grey: libjpeg's own luminance) into OUT_DIR/raw/, and OUT_DIR/spec.json
        naming them ("raw": FILE), the input of make_import_mcap.mjs and of --bag
    make_import_recordings.py --bag OUT_DIR
        OUT_DIR/import.bag from OUT_DIR/spec.json by Debian's python3-rosbag (genpy messages
        of tf2_msgs, sensor_msgs), lz4 chunks
    make_import_recordings.py --db3 OUT_DIR
        OUT_DIR/import.db3 from OUT_DIR/stream.json (make_import_mcap.mjs's CDR bytes) by
        make_db3.py's write_db3 (Python's sqlite3 with rosbag2's schema), and the same as a
        rosbag2 folder OUT_DIR/import_rosbag2/ (metadata.yaml, two split files)
"""
import json
import os
import sys


def decode(spec_path, out):
    import cv2

    with open(spec_path) as f:
        spec = json.load(f)
    os.makedirs(os.path.join(out, "raw"), exist_ok=True)
    for k, m in enumerate(spec["messages"]):
        src = m.pop("raw_from", None)
        if src is None:
            continue
        grey = cv2.imread(src, cv2.IMREAD_GRAYSCALE)
        if grey is None:
            sys.exit(f"make_import_recordings.py: cannot decode {src}")
        path = os.path.join(out, "raw", f"{k}.grey")
        grey.tofile(path)
        m.update(raw=path, width=int(grey.shape[1]), height=int(grey.shape[0]), encoding="mono8")
    with open(os.path.join(out, "spec.json"), "w") as f:
        json.dump(spec, f)


def bag(out):
    import genpy
    import rosbag
    from geometry_msgs.msg import Pose, PoseStamped, Transform, TransformStamped
    from sensor_msgs.msg import CameraInfo, CompressedImage, Image
    from std_msgs.msg import Header
    from tf2_msgs.msg import TFMessage

    with open(os.path.join(out, "spec.json")) as f:
        spec = json.load(f)

    def time(ns):
        ns = int(ns)
        return genpy.Time(ns // 1000000000, ns % 1000000000)

    def header(m, frame=None):
        return Header(stamp=time(m.get("stamp", 0)), frame_id=frame or m.get("frame", ""))

    path = os.path.join(out, "import.bag")
    with rosbag.Bag(path, "w", compression=rosbag.Compression.LZ4) as b:
        for m in spec["messages"]:
            topic = spec["topics"][m["topic"]]["name"]
            if "tf" in m:
                msg = TFMessage()
                for e in m["tf"]:
                    ts = TransformStamped()
                    ts.header = Header(stamp=time(e["stamp"]), frame_id=e["parent"])
                    ts.child_frame_id = e["child"]
                    ts.transform = Transform()
                    ts.transform.translation.x, ts.transform.translation.y, \
                        ts.transform.translation.z = e["t"]
                    (ts.transform.rotation.w, ts.transform.rotation.x, ts.transform.rotation.y,
                     ts.transform.rotation.z) = e["q"]
                    msg.transforms.append(ts)
            elif "jpeg" in m:
                with open(m["jpeg"], "rb") as f:
                    msg = CompressedImage(header=header(m), format="jpeg", data=f.read())
            elif "raw" in m:
                with open(m["raw"], "rb") as f:
                    msg = Image(header=header(m), height=m["height"], width=m["width"],
                                encoding=m["encoding"], is_bigendian=0, step=m["width"],
                                data=f.read())
            elif "info" in m:
                K = m["info"]["K"]
                msg = CameraInfo(header=header(m), height=m["info"]["height"],
                                 width=m["info"]["width"], distortion_model="plumb_bob",
                                 D=m["info"]["D"], K=K, R=[1, 0, 0, 0, 1, 0, 0, 0, 1],
                                 P=[K[0], K[1], K[2], 0, K[3], K[4], K[5], 0, K[6], K[7], K[8],
                                    0])
            elif "pose" in m:
                msg = PoseStamped(header=header(m), pose=Pose())
                p, q = m["pose"]["t"], m["pose"]["q"]
                msg.pose.position.x, msg.pose.position.y, msg.pose.position.z = p
                (msg.pose.orientation.w, msg.pose.orientation.x, msg.pose.orientation.y,
                 msg.pose.orientation.z) = q
            else:
                sys.exit(f"make_import_recordings.py: a message of no known kind: {m}")
            b.write(topic, msg, time(m["log"]))
    # Read back by rosbag itself: every message there.
    with rosbag.Bag(path) as b:
        n = sum(1 for _ in b.read_messages())
    if n != len(spec["messages"]):
        sys.exit(f"make_import_recordings.py: import.bag reads {n} of {len(spec['messages'])}")


def db3(out):
    sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
    import make_db3

    with open(os.path.join(out, "stream.json")) as f:
        stream = json.load(f)
    make_db3.write_db3(os.path.join(out, "import.db3"), stream, stream["messages"])
    # The same as a rosbag2 folder: metadata.yaml and two split files.
    folder = os.path.join(out, "import_rosbag2")
    os.makedirs(folder, exist_ok=True)
    parts = make_db3.split(stream["messages"], 2)
    files = [f"import_rosbag2_{k}.db3" for k in range(len(parts))]
    for name, part in zip(files, parts):
        make_db3.write_db3(os.path.join(folder, name), stream, part)
    with open(os.path.join(folder, "metadata.yaml"), "w") as f:
        f.write(make_db3.metadata_yaml(stream, "sqlite3", files))


def main():
    if len(sys.argv) == 4 and sys.argv[1] == "--decode":
        decode(sys.argv[2], sys.argv[3])
    elif len(sys.argv) == 3 and sys.argv[1] == "--bag":
        bag(sys.argv[2])
    elif len(sys.argv) == 3 and sys.argv[1] == "--db3":
        db3(sys.argv[2])
    else:
        sys.exit(__doc__)


if __name__ == "__main__":
    main()
