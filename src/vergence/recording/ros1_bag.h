// ROS 1 bag files, format 2.0 (http://wiki.ros.org/Bags/Format/2.0): the magic line
// "#ROSBAG V2.0\n", then records (uint32 header length, header fields "name=value" each with
// its uint32 length, uint32 data length, data). The bag header record gives the index
// position; chunk records hold connection and message records, uncompressed or compressed
// with bz2 or lz4 (roslz4: the LZ4 frame format); index data records follow each chunk; the
// index section at the end holds every connection and one chunk info per chunk.
//
// Topics and counts come from the index section. A bag without one (index_pos 0: a recording
// cut off before the writer closed it) is refused, unless allow_truncated, which scans every
// complete chunk for its connections and messages and adds a Notice saying where it stopped.
// Connections with the same topic and type (several publishers) are one Topic.
//
// Streaming: the reader holds one decompressed chunk, reading the compressed one in pieces of
// 1 MiB; messages come in file order, chunk by chunk. Message::offset is the file offset of
// the message record for an uncompressed chunk, that of its chunk record otherwise.
#pragma once

#include <memory>
#include <string>
#include <string_view>

#include "vergence/recording/container.h"

namespace vergence::recording {

inline constexpr std::string_view kRos1BagMagic = "#ROSBAG V2.0\n";

// Opens a ROS 1 bag (Kind() "ros1-bag"). Throws InputError naming the file, the byte offset
// and what was expected for a file that is not one, a corrupt record, a length past the end,
// an unknown compression or op, or a bag without an index (unless allow_truncated).
std::unique_ptr<Container> OpenRos1Bag(const std::string& path, const OpenOptions& options = {});

// The same reader over bytes in memory (they must outlive it); `name` stands for the file in
// messages. For tests and fuzzing.
std::unique_ptr<Container> OpenRos1BagBytes(std::string_view bytes, const std::string& name,
                                            const OpenOptions& options = {});

}  // namespace vergence::recording
