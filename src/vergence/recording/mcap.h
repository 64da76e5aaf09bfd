// MCAP files (https://mcap.dev/spec, format version 0): the records of the data section in
// file order, chunks decompressed ("", "zstd", "lz4" frames) one at a time, every non-zero CRC
// checked (chunk uncompressed_crc, DataEnd data_section_crc, Footer summary_crc, Attachment
// crc), unknown opcodes skipped.
//
// Topics come from the summary section (its Schema, Channel and Statistics records) when the
// file has one with its channels; otherwise a first pass over the data section collects the
// Schema and Channel records and counts the messages (it decompresses every chunk once more),
// so that Topics() is complete before the first message either way.
//
// A file without its footer (cut off while it was written): with allow_truncated the reader
// hands out the messages of every complete record before the cut and adds a Notice naming
// the offset where it stops; without it, opening throws InputError naming that offset.
#pragma once

#include <memory>
#include <string>
#include <string_view>

#include "vergence/recording/container.h"

namespace vergence::recording {

// The 8 bytes every MCAP file starts (and ends) with: "\x89MCAP0\r\n".
inline constexpr std::string_view kMcapMagic{"\x89MCAP0\r\n", 8};

// Opens the MCAP file at `path`; `kind` is what Container::Kind() answers ("mcap", or
// "rosbag2-mcap" for the split files of a rosbag2 folder). Throws InputError naming the file
// and the byte offset for anything that is not a readable MCAP file.
std::unique_ptr<Container> OpenMcap(const std::string& path, const OpenOptions& options,
                                    const std::string& kind = "mcap");

}  // namespace vergence::recording
