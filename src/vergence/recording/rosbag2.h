// rosbag2 recordings: SQLite .db3 files (rosbag2's sqlite3 storage: tables topics, messages
// and, from Iron on, message_definitions), and rosbag2 folders: metadata.yaml
// (rosbag2_bagfile_information) naming its split files in order, .db3 or .mcap (read by
// mcap.h), whose topics are merged by name and type.
//
// A .db3 is read one row at a time in (timestamp, id) order through rosbag2's timestamp
// index; Message::offset is the row's id. A folder without metadata.yaml (rosbag2 writes it
// when a recording ends) is read from its recording files in the order of their split index
// ("_0", "_1", ...), with a Notice.
#pragma once

#include <memory>
#include <optional>
#include <string>

#include "vergence/recording/container.h"

namespace vergence::recording {

// The 16 bytes every SQLite 3 database starts with.
inline constexpr std::string_view kSqliteMagic{"SQLite format 3\0", 16};

std::unique_ptr<Container> OpenRosbag2Sqlite(const std::string& path, const OpenOptions& options);

// A rosbag2 folder (with or without metadata.yaml). Throws InputError naming metadata.yaml's
// field, or the split file that is missing or unreadable.
std::unique_ptr<Container> OpenRosbag2Folder(const std::string& folder, const OpenOptions& options);

// "rosbag2-sqlite" or "rosbag2-mcap" for a folder holding a rosbag2 recording (by its
// metadata.yaml's storage_identifier, or by the content of its recording files), else nullopt.
std::optional<std::string> Rosbag2FolderKind(const std::string& folder);

}  // namespace vergence::recording
