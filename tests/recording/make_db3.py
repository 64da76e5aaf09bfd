#!/usr/bin/env python3
"""Writes the rosbag2 SQLite test recordings with Python's sqlite3, following rosbag2's own
schema (rosbag2_storage_sqlite3: schema version 4 of Iron/Jazzy with message_definitions, and
the older one of Foxy/Humble without), from the CDR messages make_mcap.mjs serialised with
@foxglove/rosmsg2-serialization (OUT_DIR/stream.json).

    make_db3.py OUT_DIR

Writes OUT_DIR/v4.db3 (rows inserted out of time order), old_schema.db3, no_index.db3, the
folders rosbag2_sqlite/ (metadata.yaml and two split files), rosbag2_missing/ (metadata.yaml
naming a split file that is not there) and rosbag2_no_metadata/ (eleven split files, no
metadata.yaml, so that "_10" sorts after "_9").
"""
import json
import os
import sqlite3
import sys

SCHEMA_V4 = """
CREATE TABLE schema(schema_version INTEGER PRIMARY KEY, ros_distro TEXT NOT NULL);
CREATE TABLE metadata(id INTEGER PRIMARY KEY, metadata_version INTEGER NOT NULL,
                      metadata TEXT NOT NULL);
CREATE TABLE topics(id INTEGER PRIMARY KEY, name TEXT NOT NULL, type TEXT NOT NULL,
                    serialization_format TEXT NOT NULL, offered_qos_profiles TEXT NOT NULL,
                    type_description_hash TEXT NOT NULL);
CREATE TABLE message_definitions(id INTEGER PRIMARY KEY, topic_type TEXT NOT NULL,
                                 encoding TEXT NOT NULL, encoded_message_definition TEXT NOT NULL,
                                 type_description_hash TEXT NOT NULL);
CREATE TABLE messages(id INTEGER PRIMARY KEY, topic_id INTEGER NOT NULL,
                      timestamp INTEGER NOT NULL, data BLOB NOT NULL);
CREATE INDEX timestamp_idx ON messages (timestamp ASC);
INSERT INTO schema(schema_version, ros_distro) VALUES (4, 'jazzy');
"""

SCHEMA_OLD = """
CREATE TABLE topics(id INTEGER PRIMARY KEY, name TEXT NOT NULL, type TEXT NOT NULL,
                    serialization_format TEXT NOT NULL, offered_qos_profiles TEXT NOT NULL);
CREATE TABLE messages(id INTEGER PRIMARY KEY, topic_id INTEGER NOT NULL,
                      timestamp INTEGER NOT NULL, data BLOB NOT NULL);
"""

QOS = "- history: 3\n  depth: 0\n  reliability: 1\n  durability: 2\n"


def write_db3(path, stream, messages, schema="v4", index=True, shuffle=False):
    """One .db3 with every topic of the stream (rosbag2 writes a file's topics as they are
    first seen; ids here start at 3 so that topic_id is not the stream's topic index)."""
    if os.path.exists(path):
        os.remove(path)
    db = sqlite3.connect(path)
    db.executescript(SCHEMA_V4 if schema == "v4" else SCHEMA_OLD)
    if index and schema != "v4":
        db.execute("CREATE INDEX timestamp_idx ON messages (timestamp ASC)")
    if not index and schema == "v4":
        db.execute("DROP INDEX timestamp_idx")
    for k, t in enumerate(stream["topics"]):
        row = (k + 3, t["name"], t["type"], "cdr", QOS)
        if schema == "v4":
            db.execute("INSERT INTO topics VALUES (?, ?, ?, ?, ?, ?)", row + ("RIHS01_00",))
            db.execute(
                "INSERT INTO message_definitions(topic_type, encoding, encoded_message_definition,"
                " type_description_hash) VALUES (?, 'ros2msg', ?, 'RIHS01_00')",
                (t["type"], t["definition"]))
        else:
            db.execute("INSERT INTO topics VALUES (?, ?, ?, ?, ?)", row)
    rows = [(m["topic"] + 3, int(m["t"]), bytes.fromhex(m["data"])) for m in messages]
    if shuffle:  # ids out of time order: the reader must still give (timestamp, id) order
        for i in range(0, len(rows) - 1, 2):
            rows[i], rows[i + 1] = rows[i + 1], rows[i]
    db.executemany("INSERT INTO messages(topic_id, timestamp, data) VALUES (?, ?, ?)", rows)
    db.commit()
    db.close()


def metadata_yaml(stream, storage, files):
    counts = {}
    for m in stream["messages"]:
        counts[m["topic"]] = counts.get(m["topic"], 0) + 1
    topics = "".join(
        f"    - topic_metadata:\n        name: {t['name']}\n        type: {t['type']}\n"
        f"        serialization_format: cdr\n        offered_qos_profiles: \"\"\n"
        f"      message_count: {counts.get(k, 0)}\n" for k, t in enumerate(stream["topics"]))
    paths = "".join(f"    - {f}\n" for f in files)
    first, last = int(stream["messages"][0]["t"]), int(stream["messages"][-1]["t"])
    return ("rosbag2_bagfile_information:\n  version: 5\n"
            f"  storage_identifier: {storage}\n  duration:\n    nanoseconds: {last - first}\n"
            f"  starting_time:\n    nanoseconds_since_epoch: {first}\n"
            f"  message_count: {len(stream['messages'])}\n"
            f"  topics_with_message_count:\n{topics}"
            "  compression_format: \"\"\n  compression_mode: \"\"\n"
            f"  relative_file_paths:\n{paths}")


def split(messages, n):
    return [messages[i * len(messages) // n:(i + 1) * len(messages) // n] for i in range(n)]


def main():
    out = sys.argv[1]
    with open(os.path.join(out, "stream.json")) as f:
        stream = json.load(f)
    messages = stream["messages"]
    write_db3(os.path.join(out, "v4.db3"), stream, messages, shuffle=True)
    write_db3(os.path.join(out, "old_schema.db3"), stream, messages, schema="old")
    write_db3(os.path.join(out, "no_index.db3"), stream, messages, index=False)
    for name, parts, meta in (("rosbag2_sqlite", 2, True), ("rosbag2_missing", 2, True),
                              ("rosbag2_no_metadata", 11, False)):
        folder = os.path.join(out, name)
        os.makedirs(folder, exist_ok=True)
        files = [f"{name}_{i}.db3" for i in range(parts)]
        for f, part in zip(files, split(messages, parts)):
            write_db3(os.path.join(folder, f), stream, part)
        if meta:
            with open(os.path.join(folder, "metadata.yaml"), "w") as f:
                f.write(metadata_yaml(stream, "sqlite3", files))
    os.remove(os.path.join(out, "rosbag2_missing", "rosbag2_missing_1.db3"))
    print(f"make_db3.py: {len(messages)} messages")


if __name__ == "__main__":
    main()
