#!/usr/bin/env python3
"""The small MCAP recordings of the hostile-input table (tests/reliability/hostile_inputs.py),
written by the real writer (@mcap/core, zstd chunks, through make_import_mcap.mjs) and
committed in tests/reliability/recordings/ (the table cuts and patches them itself):

    make_hostile_recordings.py         (needs `npm ci --prefix tests/recording/node`)

  base.mcap          /tf (mount -> tool at 100 Hz), /tf_static (base -> mount, and odom ->
                     wheel: a tree the tool is not in), /cam/image (mono8 4 x 4), /cam/camera_info
  bad_encoding.mcap  the same with the images' encoding "mono9"
  backwards.mcap     the same with the second image stamped before the first
"""
import json
import os
import subprocess
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
OUT = os.path.join(HERE, "..", "reliability", "recordings")
T0 = 1700000000 * 10**9


def spec(pixels, encoding="mono8", backwards=False):
    topics = [{"name": "/tf", "type": "tf2_msgs/msg/TFMessage"},
              {"name": "/tf_static", "type": "tf2_msgs/msg/TFMessage"},
              {"name": "/cam/image", "type": "sensor_msgs/msg/Image"},
              {"name": "/cam/camera_info", "type": "sensor_msgs/msg/CameraInfo"}]
    edge = lambda p, c, t, x: {"parent": p, "child": c, "stamp": str(t), "t": [x, 0, 0.5],
                               "q": [1, 0, 0, 0]}
    msgs = [(T0 - 1, {"topic": 1, "tf": [edge("base", "mount", T0, 0.1),
                                          edge("odom", "wheel", T0, 0.2)]}),
            (T0 - 1, {"topic": 3, "stamp": str(T0), "frame": "cam",
                      "info": {"width": 4, "height": 4, "K": [100, 0, 2, 0, 100, 2, 0, 0, 1],
                               "D": [0, 0, 0, 0, 0]}})]
    for k in range(6):
        t = T0 + k * 10**7
        msgs.append((t, {"topic": 0, "tf": [edge("mount", "tool", t, 0.01 * k)]}))
    for k, dt in enumerate([5 * 10**6, 25 * 10**6]):
        stamp = T0 + (dt if not backwards else [25 * 10**6, 5 * 10**6][k])
        msgs.append((T0 + dt + 10**6,
                     {"topic": 2, "stamp": str(stamp), "frame": "cam", "raw": pixels,
                      "width": 4, "height": 4, "encoding": encoding}))
    msgs.sort(key=lambda m: m[0])
    for log, m in msgs:
        m["log"] = str(log)
    return {"topics": topics, "messages": [m for _, m in msgs]}


def main():
    os.makedirs(OUT, exist_ok=True)
    with tempfile.TemporaryDirectory() as d:
        pixels = os.path.join(d, "pixels.grey")
        with open(pixels, "wb") as f:
            f.write(bytes(range(0, 256, 16)))
        for name, s in [("base", spec(pixels)), ("bad_encoding", spec(pixels, "mono9")),
                        ("backwards", spec(pixels, backwards=True))]:
            path = os.path.join(d, name + ".json")
            with open(path, "w") as f:
                json.dump(s, f)
            subprocess.run(["node", os.path.join(HERE, "make_import_mcap.mjs"), path,
                            os.path.join(d, name)], check=True)
            os.replace(os.path.join(d, name, "import.mcap"), os.path.join(OUT, name + ".mcap"))


if __name__ == "__main__":
    sys.exit(main())
