#!/usr/bin/env python3
"""Writes the ROS 1 test bags with the real writer (Debian python3-rosbag, genpy messages) and
expected.json, every value the bags hold, for tests/recording/ros1_bag_test.cc.

    make_ros1_bag.py OUT_DIR
    make_ros1_bag.py --fuzz-seeds CORPUS_DIR    (tests/fuzz/corpus/: the fuzz seeds)

OUT_DIR/none.bag, bz2.bag, lz4.bag: the same messages, chunks of about 4 KiB (several per
bag), compression none, bz2 and lz4. OUT_DIR/live-none.bag, live-bz2.bag: copies of a bag
taken while the writer still had it open (no index, the last chunk being written), as a
recording cut off by a crash leaves it; expected.json says how many messages lie in their
complete chunks. tf/tfMessage is tf2_msgs/TFMessage's class under the name tf/tfMessage
(Debian has no python3-tf message module; the definition and md5sum are the same).
"""
import json
import os
import shutil
import sys

import genpy
import rosbag
import rospy
from genpy.dynamic import generate_dynamic
from geometry_msgs.msg import Pose, PoseStamped, Quaternion, Transform, TransformStamped, Vector3
from sensor_msgs.msg import CameraInfo, CompressedImage, Image
from tf2_msgs.msg import TFMessage


class TfMessage(TFMessage):
    _type = "tf/tfMessage"


# The ROS 1 message definitions as bags store them: the type's own text, then each dependency
# after a line of 80 '='.
SEP = "=" * 80 + "\n"
HEADER = "uint32 seq\ntime stamp\nstring frame_id\n"
VECTOR = "float64 x\nfloat64 y\nfloat64 z\n"
QUATERNION = VECTOR + "float64 w\n"


def definition(text, *deps):
    return text + "".join(f"{SEP}MSG: {name}\n{body}" for name, body in deps)


# A TFMessage of another package with an extra field, and a PoseStamped of a custom package.
CUSTOM = generate_dynamic("acme_msgs/TFMessage", definition(
    "geometry_msgs/TransformStamped[] transforms\nstring robot_name\n",
    ("geometry_msgs/TransformStamped", "Header header\nstring child_frame_id\nTransform transform\n"),
    ("std_msgs/Header", HEADER),
    ("geometry_msgs/Transform", "Vector3 translation\nQuaternion rotation\n"),
    ("geometry_msgs/Vector3", VECTOR),
    ("geometry_msgs/Quaternion", QUATERNION)))
CUSTOM.update(generate_dynamic("acme_msgs/PoseStamped", definition(
    "# the tool's pose, with a quality\nint32 QUALITY_GOOD=1\nHeader header\n"
    "geometry_msgs/Pose pose\nuint8 quality\n",
    ("std_msgs/Header", HEADER),
    ("geometry_msgs/Pose", "Point position\nQuaternion orientation\n"),
    ("geometry_msgs/Point", VECTOR),
    ("geometry_msgs/Quaternion", QUATERNION))))


def stamp(i):
    return rospy.Time(1700000000 + i, 123456789 - 1000 * i)


def ns(t):
    return t.secs * 1000000000 + t.nsecs


def quat(i):
    # A unit quaternion with every component nonzero (x, y, z, w as ROS writes them).
    import math
    a = 0.1 + 0.07 * i
    n = [math.sin(a) * 0.6, math.sin(a) * 0.48, math.sin(a) * 0.64, math.cos(a)]
    return n


def transform(i, parent, child):
    q = quat(i)
    t = TransformStamped()
    t.header.seq = i
    t.header.stamp = stamp(i)
    t.header.frame_id = parent
    t.child_frame_id = child
    t.transform.translation = Vector3(0.1 * i + 0.01, -0.25 + i / 3.0, 1.0 / (i + 7))
    t.transform.rotation = Quaternion(*q)
    return t


def tf_expect(ts):
    return [{"parent": t.header.frame_id, "child": t.child_frame_id, "stamp_ns": ns(t.header.stamp),
             "translation": [t.transform.translation.x, t.transform.translation.y,
                             t.transform.translation.z],
             "rotation": [t.transform.rotation.w, t.transform.rotation.x, t.transform.rotation.y,
                          t.transform.rotation.z]} for t in ts]


def image_bytes(n, seed):
    return bytes((i * 7 + seed * 13) % 256 for i in range(n))


def messages():
    """(topic, message, record time, expected) in write order."""
    out = []
    for i in range(6):
        t = stamp(i)
        ts = [transform(i, "base_link", "tool0"), transform(i + 10, "world", "base_link")]
        out.append(("/tf", TFMessage(transforms=ts), t, {"kind": "tf", "transforms": tf_expect(ts)}))
        old = [transform(i + 20, "map", "odom")]
        out.append(("/tf_old", TfMessage(transforms=old), t, {"kind": "tf", "transforms": tf_expect(old)}))
        custom = CUSTOM["acme_msgs/TFMessage"]()
        custom.transforms = [transform(i + 30, "flange", "marker")]
        custom.robot_name = "arm%d" % i
        out.append(("/acme/tf", custom, t, {"kind": "tf", "transforms": tf_expect(custom.transforms)}))
        w, h = (4, 3) if i % 2 == 0 else (64, 48)
        img = Image()
        img.header.seq = i
        img.header.stamp = stamp(i)
        img.header.frame_id = "left_camera"
        img.height, img.width = h, w
        img.encoding = "rgb8" if i % 2 else "mono8"
        img.is_bigendian = 0
        img.step = w * (3 if i % 2 else 1)
        img.data = image_bytes(img.step * h, i)
        out.append(("/left/image_raw", img, t,
                    {"kind": "image", "stamp_ns": ns(img.header.stamp), "frame_id": "left_camera",
                     "height": h, "width": w, "encoding": img.encoding, "step": img.step,
                     "data": img.data.hex()}))
        c = CompressedImage()
        c.header.stamp = stamp(i)
        c.header.frame_id = "right_camera"
        c.format = "jpeg"
        c.data = b"\xff\xd8\xff\xe0" + image_bytes(100 + i, i + 1) + b"\xff\xd9"
        out.append(("/right/image_raw/compressed", c, t,
                    {"kind": "compressed", "stamp_ns": ns(c.header.stamp), "frame_id": "right_camera",
                     "format": "jpeg", "data": c.data.hex()}))
        if i % 3 == 0:
            info = CameraInfo()
            info.header.stamp = stamp(i)
            info.header.frame_id = "left_camera"
            info.height, info.width = 480, 640
            info.distortion_model = "plumb_bob"
            info.D = [-0.28 + i * 0.01, 0.07, 1e-4, -2e-4, 0.0]
            info.K = [500.5 + i, 0, 320.25, 0, 501.75, 240.125, 0, 0, 1]
            info.R = [1, 0, 0, 0, 1, 0, 0, 0, 1]
            info.P = [500.5 + i, 0, 320.25, -30.1, 0, 501.75, 240.125, 0, 0, 0, 1, 0]
            out.append(("/left/camera_info", info, t,
                        {"kind": "camera_info", "stamp_ns": ns(info.header.stamp),
                         "frame_id": "left_camera", "height": 480, "width": 640,
                         "distortion_model": "plumb_bob", "d": list(info.D), "k": list(info.K),
                         "r": list(info.R), "p": list(info.P)}))
        q = quat(i + 40)
        p = PoseStamped()
        p.header.stamp = stamp(i)
        p.header.frame_id = "base_link"
        p.pose = Pose(position=Vector3(0.5 + i * 0.125, -0.3, 0.75 - i * 1e-3), orientation=Quaternion(*q))
        pose_expect = {"kind": "pose", "stamp_ns": ns(p.header.stamp), "frame_id": "base_link",
                       "translation": [p.pose.position.x, p.pose.position.y, p.pose.position.z],
                       "rotation": [q[3], q[0], q[1], q[2]]}
        out.append(("/tool_pose", p, t, pose_expect))
        ts = transform(i + 50, "base_link", "flange")
        out.append(("/tool_transform", ts, t, dict(tf_expect([ts])[0], kind="transform")))
        tool = CUSTOM["acme_msgs/PoseStamped"]()
        tool.header = p.header
        tool.pose = p.pose
        tool.quality = 1
        out.append(("/acme/tool_pose", tool, t, dict(pose_expect)))
    return out


def write(path, compression, msgs, live_copy=None, live_after=None):
    bag = rosbag.Bag(path, "w", compression=compression, chunk_threshold=4096)
    live = None
    for n, (topic, msg, t, _) in enumerate(msgs):
        bag.write(topic, msg, t)
        if live_copy and n == live_after:
            bag._file.flush()
            shutil.copyfile(path, live_copy)
            live = sum(sum(c.connection_counts.values()) for c in bag._chunks)
    bag.close()
    return live


def fuzz_seeds(corpus):
    """Small bags (tests/fuzz/corpus/ros1_bag_reader/) and ROS 1 payloads behind the selector
    byte of cdr_decoder_fuzz.cc (tests/fuzz/corpus/cdr_decoder/)."""
    import io
    bags = os.path.join(corpus, "ros1_bag_reader")
    payloads = os.path.join(corpus, "cdr_decoder")
    os.makedirs(bags, exist_ok=True)
    os.makedirs(payloads, exist_ok=True)
    msgs = [m for m in messages()[:9] if m[0] in ("/tf", "/left/image_raw", "/tool_pose", "/acme/tf")]
    for c in ("none", "bz2", "lz4"):
        live = os.path.join(bags, "live-%s.bag" % c) if c != "lz4" else None
        bag = rosbag.Bag(os.path.join(bags, c + ".bag"), "w", compression=c, chunk_threshold=300)
        for n, (topic, msg, t, _) in enumerate(msgs):
            bag.write(topic, msg, t)
            if live and n == 1:
                bag._file.flush()
                shutil.copyfile(os.path.join(bags, c + ".bag"), live)
        bag.close()
    kinds = {"tf2_msgs/TFMessage": 0, "sensor_msgs/Image": 1, "sensor_msgs/CompressedImage": 2,
             "sensor_msgs/CameraInfo": 3, "geometry_msgs/PoseStamped": 4}
    done = set()
    for topic, msg, t, _ in messages():
        k = kinds.get(msg._type)
        if k is None or k in done:
            continue
        done.add(k)
        b = io.BytesIO()
        msg.serialize(b)
        selector = 128 + (k - 128) % 5
        with open(os.path.join(payloads, "ros1-%s.bin" % msg._type.split("/")[1]), "wb") as f:
            f.write(bytes([selector]) + b.getvalue())


def main():
    if sys.argv[1] == "--fuzz-seeds":
        fuzz_seeds(sys.argv[2])
        return
    out = sys.argv[1]
    os.makedirs(out, exist_ok=True)
    msgs = messages()
    expected = {"messages": [], "live": {}}
    for topic, msg, t, e in msgs:
        e.update({"topic": topic, "type": msg._type, "time_ns": ns(t)})
        expected["messages"].append(e)
    for c in ("none", "bz2", "lz4"):
        live = None
        if c != "lz4":
            live = write(os.path.join(out, c + ".bag"), c, msgs, os.path.join(out, "live-%s.bag" % c),
                         len(msgs) * 2 // 3)
            expected["live"]["live-%s.bag" % c] = live
        else:
            write(os.path.join(out, c + ".bag"), c, msgs)
    # The real reader's view of the same bag: topics, types, counts, record times.
    with rosbag.Bag(os.path.join(out, "none.bag")) as bag:
        info = bag.get_type_and_topic_info()
        expected["topics"] = {k: {"type": v.msg_type, "count": v.message_count}
                              for k, v in info.topics.items()}
        expected["chunks"] = len(bag._chunks)
    with open(os.path.join(out, "expected.json"), "w") as f:
        json.dump(expected, f, indent=1)


if __name__ == "__main__":
    main()
